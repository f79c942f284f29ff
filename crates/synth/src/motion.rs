//! Motions: similarity transforms as functions of time, and deformations.

use std::f64::consts::TAU;

/// A 2-D similarity `p' = [a -b; b a] p + (tx, ty)`, i.e. scale
/// `sqrt(a^2 + b^2)`, rotation `atan2(b, a)`, then translation.
///
/// # Example
/// ```
/// use synth::Similarity;
/// let s = Similarity::new(2.0, std::f64::consts::FRAC_PI_2, 1.0, 0.0);
/// let p = s.apply([1.0, 0.0]);
/// assert!((p[0] - 1.0).abs() < 1e-12 && (p[1] - 2.0).abs() < 1e-12);
/// let q = s.inverse().apply(p);
/// assert!((q[0] - 1.0).abs() < 1e-12 && q[1].abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Similarity {
    /// `scale * cos(angle)`.
    pub a: f64,
    /// `scale * sin(angle)`.
    pub b: f64,
    /// Translation x.
    pub tx: f64,
    /// Translation y.
    pub ty: f64,
}

impl Similarity {
    /// The identity.
    pub const IDENTITY: Similarity = Similarity {
        a: 1.0,
        b: 0.0,
        tx: 0.0,
        ty: 0.0,
    };
    /// Scale, rotation (radians, counter-clockwise in x-right/y-up terms,
    /// clockwise on screen since y points down), then translation.
    pub fn new(scale: f64, angle: f64, tx: f64, ty: f64) -> Self {
        Similarity {
            a: scale * angle.cos(),
            b: scale * angle.sin(),
            tx,
            ty,
        }
    }
    /// The transformed point.
    #[inline]
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        [
            self.a * p[0] - self.b * p[1] + self.tx,
            self.b * p[0] + self.a * p[1] + self.ty,
        ]
    }
    /// The scale factor.
    pub fn scale(&self) -> f64 {
        self.a.hypot(self.b)
    }
    /// The inverse transform (the scale must be non-zero).
    pub fn inverse(&self) -> Similarity {
        let d = self.a * self.a + self.b * self.b;
        let (a, b) = (self.a / d, -self.b / d);
        Similarity {
            a,
            b,
            tx: -(a * self.tx - b * self.ty),
            ty: -(b * self.tx + a * self.ty),
        }
    }
    /// `self ∘ other`: apply `other` first.
    pub fn then_after(&self, other: &Similarity) -> Similarity {
        Similarity {
            a: self.a * other.a - self.b * other.b,
            b: self.b * other.a + self.a * other.b,
            tx: self.a * other.tx - self.b * other.ty + self.tx,
            ty: self.b * other.tx + self.a * other.ty + self.ty,
        }
    }
}

/// A rigid-plus-scale motion over time `t` (in frames):
///
/// - position `p(t) = p0 + v t + a t^2 / 2 + (sx sin(w t), sy sin(2 w t))`
///   with `w = 2 pi / sway_period` (a figure-of-eight sway, off when the
///   amplitudes are 0),
/// - angle `theta(t) = theta0 + spin t` (radians),
/// - scale `s(t) = s0 + scale_rate t` (must stay positive over the sequence).
///
/// The pose at `t` maps the object's material frame to the world:
/// `x_world = s(t) R(theta(t)) x + p(t)`. For a camera the same fields give
/// the world point seen at the image anchor, the view rotation and the zoom.
///
/// # Example
/// ```
/// use synth::Motion;
/// let m = Motion::at(10.0, 20.0).velocity(0.5, -0.25);
/// assert_eq!(m.position_at(4.0), [12.0, 19.0]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Position at `t = 0`.
    pub position: [f64; 2],
    /// Velocity (units per frame).
    pub velocity: [f64; 2],
    /// Acceleration (units per frame squared).
    pub acceleration: [f64; 2],
    /// Sway amplitudes `(sx, sy)`.
    pub sway: [f64; 2],
    /// Sway period in frames.
    pub sway_period: f64,
    /// Angle at `t = 0` (radians).
    pub angle: f64,
    /// Angular velocity (radians per frame).
    pub spin: f64,
    /// Scale at `t = 0`.
    pub scale: f64,
    /// Scale change per frame.
    pub scale_rate: f64,
}

impl Motion {
    /// At rest at `(x, y)`, unit scale, no rotation.
    pub fn at(x: f64, y: f64) -> Self {
        Motion {
            position: [x, y],
            velocity: [0.0; 2],
            acceleration: [0.0; 2],
            sway: [0.0; 2],
            sway_period: 1.0,
            angle: 0.0,
            spin: 0.0,
            scale: 1.0,
            scale_rate: 0.0,
        }
    }
    /// With velocity `(vx, vy)` per frame.
    pub fn velocity(mut self, vx: f64, vy: f64) -> Self {
        self.velocity = [vx, vy];
        self
    }
    /// With acceleration `(ax, ay)` per frame squared.
    pub fn acceleration(mut self, ax: f64, ay: f64) -> Self {
        self.acceleration = [ax, ay];
        self
    }
    /// With a figure-of-eight sway of amplitudes `(sx, sy)` and `period` frames.
    pub fn sway(mut self, sx: f64, sy: f64, period: f64) -> Self {
        self.sway = [sx, sy];
        self.sway_period = period;
        self
    }
    /// With initial angle `angle` and angular velocity `spin` (radians, per frame).
    pub fn rotation(mut self, angle: f64, spin: f64) -> Self {
        self.angle = angle;
        self.spin = spin;
        self
    }
    /// With initial scale `scale` changing by `rate` per frame.
    pub fn scaling(mut self, scale: f64, rate: f64) -> Self {
        self.scale = scale;
        self.scale_rate = rate;
        self
    }
    /// Position at time `t`.
    pub fn position_at(&self, t: f64) -> [f64; 2] {
        let w = TAU / self.sway_period;
        let (sx, sy) = if self.sway == [0.0; 2] {
            (0.0, 0.0)
        } else {
            (
                self.sway[0] * (w * t).sin(),
                self.sway[1] * (2.0 * w * t).sin(),
            )
        };
        [
            self.position[0] + self.velocity[0] * t + 0.5 * self.acceleration[0] * t * t + sx,
            self.position[1] + self.velocity[1] * t + 0.5 * self.acceleration[1] * t * t + sy,
        ]
    }
    /// Angle at time `t`.
    pub fn angle_at(&self, t: f64) -> f64 {
        self.angle + self.spin * t
    }
    /// Scale at time `t`.
    pub fn scale_at(&self, t: f64) -> f64 {
        self.scale + self.scale_rate * t
    }
    /// The material-to-world similarity at time `t`.
    pub fn pose_at(&self, t: f64) -> Similarity {
        let p = self.position_at(t);
        Similarity::new(self.scale_at(t), self.angle_at(t), p[0], p[1])
    }
    /// Whether every field is finite, the sway period positive, and the scale
    /// positive at `t = 0` and `t = last` (it is linear in `t`).
    pub(crate) fn is_valid(&self, last: f64) -> bool {
        let finite = self
            .position
            .iter()
            .chain(&self.velocity)
            .chain(&self.acceleration)
            .chain(&self.sway)
            .chain(&[
                self.sway_period,
                self.angle,
                self.spin,
                self.scale,
                self.scale_rate,
            ])
            .all(|v| v.is_finite());
        finite && self.sway_period > 0.0 && self.scale_at(0.0) > 0.0 && self.scale_at(last) > 0.0
    }
}

/// A non-rigid, exactly invertible, area-preserving deformation of the
/// material frame: two shears,
/// `q1 = (m.x + a(t) sin(k m.y), m.y)`, then `q = (q1.x, q1.y + b(t) sin(k q1.x))`
/// (`sin` evaluated by [`wave`], identical on every platform),
/// with `k = 2 pi / wavelength`, `a(t) = amplitude sin(2 pi t / period + phase)`
/// and `b(t) = amplitude cos(2 pi t / period + phase)`. Each shear has unit
/// Jacobian determinant and a closed-form inverse, so ground-truth flow and
/// areas stay exact for a wobbling ("deformable") object.
///
/// # Example
/// ```
/// use synth::Deform;
/// let d = Deform::new(2.0, 30.0, 20.0);
/// let q = d.apply([3.0, 4.0], 5.0);
/// let m = d.invert(q, 5.0);
/// assert!((m[0] - 3.0).abs() < 1e-12 && (m[1] - 4.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deform {
    /// Shear amplitude (material units).
    pub amplitude: f64,
    /// Spatial wavelength of the shear (material units).
    pub wavelength: f64,
    /// Temporal period (frames).
    pub period: f64,
    /// Temporal phase (radians).
    pub phase: f64,
}

impl Deform {
    /// A deformation with the given amplitude, wavelength and period (phase 0).
    pub fn new(amplitude: f64, wavelength: f64, period: f64) -> Self {
        Deform {
            amplitude,
            wavelength,
            period,
            phase: 0.0,
        }
    }
    /// `(a(t), b(t), k)`.
    pub(crate) fn coefficients(&self, t: f64) -> [f64; 3] {
        let w = TAU * t / self.period + self.phase;
        [
            self.amplitude * w.sin(),
            self.amplitude * w.cos(),
            TAU / self.wavelength,
        ]
    }
    /// Material point to deformed point at time `t`.
    pub fn apply(&self, m: [f64; 2], t: f64) -> [f64; 2] {
        apply_coeffs(self.coefficients(t), m)
    }
    /// Deformed point to material point at time `t` (exact inverse of [`Deform::apply`]).
    pub fn invert(&self, q: [f64; 2], t: f64) -> [f64; 2] {
        invert_coeffs(self.coefficients(t), q)
    }
    pub(crate) fn is_valid(&self) -> bool {
        self.amplitude.is_finite()
            && self.wavelength.is_finite()
            && self.wavelength > 0.0
            && self.period.is_finite()
            && self.period > 0.0
            && self.phase.is_finite()
    }
}

/// `sin(x)` by range reduction and an odd Taylor polynomial of degree 13
/// (absolute error below 1e-9). Pure arithmetic, hence identical on every
/// platform (libm's `sin` is not guaranteed to be) and inlined into the
/// per-sample deformation.
#[inline]
pub fn wave(x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    let q = x * (1.0 / TAU) + 0.5;
    let k = q as i64;
    let k = if (k as f64) > q { k - 1 } else { k };
    let mut r = x - k as f64 * TAU;
    if r > FRAC_PI_2 {
        r = PI - r;
    } else if r < -FRAC_PI_2 {
        r = -PI - r;
    }
    let r2 = r * r;
    let mut p = 1.0 / 6_227_020_800.0;
    for d in [
        -1.0 / 39_916_800.0,
        1.0 / 362_880.0,
        -1.0 / 5040.0,
        1.0 / 120.0,
        -1.0 / 6.0,
        1.0,
    ] {
        p = p * r2 + d;
    }
    p * r
}

#[inline]
pub(crate) fn apply_coeffs(c: [f64; 3], m: [f64; 2]) -> [f64; 2] {
    let x = m[0] + c[0] * wave(c[2] * m[1]);
    [x, m[1] + c[1] * wave(c[2] * x)]
}

#[inline]
pub(crate) fn invert_coeffs(c: [f64; 3], q: [f64; 2]) -> [f64; 2] {
    let y = q[1] - c[1] * wave(c[2] * q[0]);
    [q[0] - c[0] * wave(c[2] * y), y]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn composition_and_inverse() {
        let s = Similarity::new(1.5, 0.3, 2.0, -1.0);
        let r = Similarity::new(0.5, -1.1, 0.0, 4.0);
        let p = [3.0, 7.0];
        let a = s.then_after(&r).apply(p);
        let b = s.apply(r.apply(p));
        assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
        let i = s.then_after(&s.inverse());
        assert!((i.a - 1.0).abs() < 1e-12 && i.b.abs() < 1e-12 && i.tx.abs() < 1e-12);
        assert!((s.scale() - 1.5).abs() < 1e-12);
    }

    #[test]
    fn deformation_preserves_area() {
        // Jacobian determinant by central differences.
        let d = Deform::new(3.0, 25.0, 17.0);
        for &(x, y, t) in &[(1.0, 2.0, 0.5), (-7.0, 4.0, 3.0), (10.0, -9.0, 11.0)] {
            let h = 1e-5;
            let px = d.apply([x + h, y], t);
            let mx = d.apply([x - h, y], t);
            let py = d.apply([x, y + h], t);
            let my = d.apply([x, y - h], t);
            let j = ((px[0] - mx[0]) * (py[1] - my[1]) - (px[1] - mx[1]) * (py[0] - my[0]))
                / (4.0 * h * h);
            assert!((j - 1.0).abs() < 1e-6, "det {j}");
        }
    }

    #[test]
    fn wave_is_sine() {
        for i in -2000..2000 {
            let x = i as f64 * 0.0137;
            assert!((wave(x) - x.sin()).abs() < 1e-9, "{x}");
        }
        assert!((wave(1e4) - 1e4f64.sin()).abs() < 1e-9);
    }

    #[test]
    fn motion_terms() {
        let m = Motion::at(1.0, 2.0)
            .acceleration(2.0, 0.0)
            .rotation(0.1, 0.2)
            .scaling(1.0, 0.5);
        assert_eq!(m.position_at(2.0), [5.0, 2.0]);
        assert!((m.angle_at(3.0) - 0.7).abs() < 1e-12);
        assert_eq!(m.scale_at(2.0), 2.0);
        assert!(m.is_valid(10.0));
        assert!(!Motion::at(0.0, 0.0).scaling(1.0, -0.5).is_valid(10.0));
    }
}
