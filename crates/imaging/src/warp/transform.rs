//! Planar transforms: translation, similarity, affine, homography.
//!
//! All map a point `p = (x, y)` to `T(p)`, in `f64`. `a.compose(&b)` is the
//! transform `p -> a(b(p))` (apply `b` first). Each converts losslessly to the
//! more general ones (`Translation -> Similarity -> Affine -> Homography`).

/// A transform of the plane: apply, and view as a 3x3 homography matrix.
pub trait Transform2D {
    /// `T(x, y)`.
    fn apply(&self, x: f64, y: f64) -> (f64, f64);
    /// The transform as a 3x3 matrix `H` (row-major) with `T(p) ~ H [x y 1]^T`.
    fn to_homography(&self) -> Homography;
    /// The transform as a 2x3 affine matrix, if it is affine.
    fn to_affine(&self) -> Option<Affine>;
}

/// `p -> p + (tx, ty)`.
///
/// # Example
/// ```
/// use imaging::warp::{Transform2D, Translation};
/// let t = Translation::new(2.0, -1.0);
/// assert_eq!(t.apply(1.0, 1.0), (3.0, 0.0));
/// assert_eq!(t.inverse().apply(3.0, 0.0), (1.0, 1.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Translation {
    /// Shift along x.
    pub tx: f64,
    /// Shift along y.
    pub ty: f64,
}

impl Translation {
    /// A translation.
    pub const fn new(tx: f64, ty: f64) -> Self {
        Translation { tx, ty }
    }
    /// The inverse shift.
    pub fn inverse(&self) -> Self {
        Translation::new(-self.tx, -self.ty)
    }
    /// `p -> self(other(p))`.
    pub fn compose(&self, other: &Translation) -> Self {
        Translation::new(self.tx + other.tx, self.ty + other.ty)
    }
}

impl Transform2D for Translation {
    fn apply(&self, x: f64, y: f64) -> (f64, f64) {
        (x + self.tx, y + self.ty)
    }
    fn to_homography(&self) -> Homography {
        Affine::from(*self).to_homography()
    }
    fn to_affine(&self) -> Option<Affine> {
        Some(Affine::from(*self))
    }
}

/// `p -> s R(theta) p + t`: uniform scale `s`, rotation by `theta` radians
/// (counter-clockwise in x-right/y-up terms; with y down it turns clockwise on
/// screen, like OpenCV's `getRotationMatrix2D` with a negated angle), then shift.
///
/// # Example
/// ```
/// use imaging::warp::{Similarity, Transform2D};
/// let s = Similarity::new(2.0, std::f64::consts::FRAC_PI_2, 1.0, 0.0);
/// let (x, y) = s.apply(1.0, 0.0);
/// assert!((x - 1.0).abs() < 1e-12 && (y - 2.0).abs() < 1e-12);
/// let (u, v) = s.inverse().unwrap().apply(x, y);
/// assert!((u - 1.0).abs() < 1e-12 && v.abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Similarity {
    /// Scale factor (> 0 for a proper similarity).
    pub scale: f64,
    /// Rotation angle in radians.
    pub angle: f64,
    /// Shift along x.
    pub tx: f64,
    /// Shift along y.
    pub ty: f64,
}

impl Default for Similarity {
    fn default() -> Self {
        Similarity::new(1.0, 0.0, 0.0, 0.0)
    }
}

impl Similarity {
    /// A similarity.
    pub const fn new(scale: f64, angle: f64, tx: f64, ty: f64) -> Self {
        Similarity {
            scale,
            angle,
            tx,
            ty,
        }
    }
    /// Scale by `scale` and rotate by `angle` about the point `(cx, cy)`.
    pub fn about(cx: f64, cy: f64, scale: f64, angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        let (a, b) = (scale * c, scale * s);
        Similarity::new(scale, angle, cx - a * cx + b * cy, cy - b * cx - a * cy)
    }
    /// The inverse, or `None` if `scale` is 0 or not finite.
    pub fn inverse(&self) -> Option<Self> {
        if self.scale == 0.0 || !self.scale.is_finite() {
            return None;
        }
        let s = 1.0 / self.scale;
        let (sn, c) = (-self.angle).sin_cos();
        let tx = -s * (c * self.tx - sn * self.ty);
        let ty = -s * (sn * self.tx + c * self.ty);
        Some(Similarity::new(s, -self.angle, tx, ty))
    }
    /// `p -> self(other(p))`.
    pub fn compose(&self, other: &Similarity) -> Self {
        let (tx, ty) = self.apply(other.tx, other.ty);
        Similarity::new(self.scale * other.scale, self.angle + other.angle, tx, ty)
    }
}

impl Transform2D for Similarity {
    fn apply(&self, x: f64, y: f64) -> (f64, f64) {
        let (s, c) = self.angle.sin_cos();
        let (a, b) = (self.scale * c, self.scale * s);
        (a * x - b * y + self.tx, b * x + a * y + self.ty)
    }
    fn to_homography(&self) -> Homography {
        Affine::from(*self).to_homography()
    }
    fn to_affine(&self) -> Option<Affine> {
        Some(Affine::from(*self))
    }
}

/// `p -> A p + b` with the 2x3 matrix `m = [[a11 a12 b1] [a21 a22 b2]]`
/// (OpenCV's `warpAffine` layout).
///
/// # Example
/// ```
/// use imaging::warp::{Affine, Transform2D};
/// let a = Affine::new([[2.0, 0.0, 1.0], [0.0, 3.0, -1.0]]);
/// assert_eq!(a.apply(1.0, 1.0), (3.0, 2.0));
/// assert_eq!(a.inverse().unwrap().apply(3.0, 2.0), (1.0, 1.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Affine {
    /// Row-major 2x3 matrix.
    pub m: [[f64; 3]; 2],
}

impl Default for Affine {
    fn default() -> Self {
        Affine::IDENTITY
    }
}

impl Affine {
    /// The identity.
    pub const IDENTITY: Affine = Affine {
        m: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
    };
    /// From the 2x3 matrix.
    pub const fn new(m: [[f64; 3]; 2]) -> Self {
        Affine { m }
    }
    /// The inverse (OpenCV's `invertAffineTransform` formulas), or `None` if
    /// the linear part is singular or not finite.
    pub fn inverse(&self) -> Option<Self> {
        let [[a, b, c], [d, e, f]] = self.m;
        let det = a * e - b * d;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let r = 1.0 / det;
        let (a11, a22, a12, a21) = (e * r, a * r, -b * r, -d * r);
        let b1 = -a11 * c - a12 * f;
        let b2 = -a21 * c - a22 * f;
        Some(Affine::new([[a11, a12, b1], [a21, a22, b2]]))
    }
    /// `p -> self(other(p))`.
    pub fn compose(&self, other: &Affine) -> Self {
        let [[a, b, c], [d, e, f]] = self.m;
        let [[p, q, r], [s, t, u]] = other.m;
        Affine::new([
            [a * p + b * s, a * q + b * t, a * r + b * u + c],
            [d * p + e * s, d * q + e * t, d * r + e * u + f],
        ])
    }
}

impl From<Translation> for Affine {
    fn from(t: Translation) -> Self {
        Affine::new([[1.0, 0.0, t.tx], [0.0, 1.0, t.ty]])
    }
}

impl From<Similarity> for Affine {
    fn from(s: Similarity) -> Self {
        let (sn, c) = s.angle.sin_cos();
        let (a, b) = (s.scale * c, s.scale * sn);
        Affine::new([[a, -b, s.tx], [b, a, s.ty]])
    }
}

impl Transform2D for Affine {
    fn apply(&self, x: f64, y: f64) -> (f64, f64) {
        let [[a, b, c], [d, e, f]] = self.m;
        (a * x + b * y + c, d * x + e * y + f)
    }
    fn to_homography(&self) -> Homography {
        let [r0, r1] = self.m;
        Homography::new([r0, r1, [0.0, 0.0, 1.0]])
    }
    fn to_affine(&self) -> Option<Affine> {
        Some(*self)
    }
}

/// `p -> (H [x y 1]^T)` dehomogenised: `((h00 x + h01 y + h02) / w, (h10 x + h11 y + h12) / w)`,
/// `w = h20 x + h21 y + h22` (OpenCV's `warpPerspective` layout). A point
/// mapped to `w = 0` goes to `(inf, inf)`-like values; warps treat it as outside.
///
/// # Example
/// ```
/// use imaging::warp::{Homography, Transform2D};
/// let h = Homography::new([[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]]);
/// assert_eq!(h.apply(3.0, 4.0), (3.0, 4.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Homography {
    /// Row-major 3x3 matrix.
    pub m: [[f64; 3]; 3],
}

impl Default for Homography {
    fn default() -> Self {
        Affine::IDENTITY.to_homography()
    }
}

impl Homography {
    /// From the 3x3 matrix.
    pub const fn new(m: [[f64; 3]; 3]) -> Self {
        Homography { m }
    }
    /// The inverse (adjugate over determinant), or `None` if singular.
    pub fn inverse(&self) -> Option<Self> {
        let m = self.m;
        let c = |r0: usize, c0: usize, r1: usize, c1: usize| {
            m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]
        };
        let adj = [
            [c(1, 1, 2, 2), -c(0, 1, 2, 2), c(0, 1, 1, 2)],
            [-c(1, 0, 2, 2), c(0, 0, 2, 2), -c(0, 0, 1, 2)],
            [c(1, 0, 2, 1), -c(0, 0, 2, 1), c(0, 0, 1, 1)],
        ];
        let det = m[0][0] * adj[0][0] + m[0][1] * adj[1][0] + m[0][2] * adj[2][0];
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let r = 1.0 / det;
        Some(Homography::new(adj.map(|row| row.map(|v| v * r))))
    }
    /// `p -> self(other(p))` (matrix product `self.m * other.m`).
    pub fn compose(&self, other: &Homography) -> Self {
        let (a, b) = (self.m, other.m);
        Homography::new(std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum())
        }))
    }
}

impl Transform2D for Homography {
    fn apply(&self, x: f64, y: f64) -> (f64, f64) {
        let m = self.m;
        let w = m[2][0] * x + m[2][1] * y + m[2][2];
        (
            (m[0][0] * x + m[0][1] * y + m[0][2]) / w,
            (m[1][0] * x + m[1][1] * y + m[1][2]) / w,
        )
    }
    fn to_homography(&self) -> Homography {
        *self
    }
    fn to_affine(&self) -> Option<Affine> {
        let m = self.m;
        (m[2][0] == 0.0 && m[2][1] == 0.0 && m[2][2] == 1.0).then(|| Affine::new([m[0], m[1]]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: (f64, f64), b: (f64, f64)) -> bool {
        (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9
    }

    #[test]
    fn inverse_and_compose_agree_across_types() {
        let s = Similarity::new(1.3, 0.4, 5.0, -2.0);
        let t = Translation::new(-1.5, 2.5);
        let a = Affine::new([[1.1, 0.2, 3.0], [-0.3, 0.9, 1.0]]);
        let h = Homography::new([[1.0, 0.1, 2.0], [0.05, 0.95, -1.0], [0.001, -0.002, 1.0]]);
        let p = (3.0, 7.0);
        for (x, y) in [p, (0.0, 0.0), (-4.0, 10.0)] {
            let (u, v) = s.apply(x, y);
            assert!(close(s.inverse().unwrap().apply(u, v), (x, y)));
            assert!(close(Affine::from(s).apply(x, y), (u, v)));
            assert!(close(s.to_homography().apply(x, y), (u, v)));
            assert!(close(s.compose(&s.inverse().unwrap()).apply(x, y), (x, y)));
            let st = Similarity::new(1.0, 0.0, t.tx, t.ty);
            assert!(close(s.compose(&st).apply(x, y), s.apply(x - 1.5, y + 2.5)));
            let (u, v) = a.apply(x, y);
            assert!(close(a.inverse().unwrap().apply(u, v), (x, y)));
            let (u, v) = h.apply(x, y);
            assert!(close(h.inverse().unwrap().apply(u, v), (x, y)));
            let ha = h.compose(&a.to_homography());
            let (ax, ay) = a.apply(x, y);
            assert!(close(ha.apply(x, y), h.apply(ax, ay)));
            assert!(close(a.compose(&a.inverse().unwrap()).apply(x, y), (x, y)));
        }
        assert!(
            Affine::new([[1.0, 2.0, 0.0], [2.0, 4.0, 0.0]])
                .inverse()
                .is_none()
        );
        assert!(Similarity::new(0.0, 1.0, 0.0, 0.0).inverse().is_none());
        assert_eq!(h.to_affine(), None);
        assert_eq!(a.to_homography().to_affine(), Some(a));
    }

    #[test]
    fn rotation_about_a_point_fixes_it() {
        let s = Similarity::about(10.0, 20.0, 1.5, 0.7);
        assert!(close(s.apply(10.0, 20.0), (10.0, 20.0)));
    }
}
