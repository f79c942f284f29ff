//! Image moments and Hu's seven invariants (region descriptors).
//!
//! Raw moments `m_pq = sum_x sum_y x^p y^q I(x, y)` for `p + q <= 3`, central
//! moments `mu_pq = sum (x - xc)^p (y - yc)^q I(x, y)` about the centroid
//! `(xc, yc) = (m10 / m00, m01 / m00)`, and normalised central moments
//! `nu_pq = mu_pq / m00^(1 + (p + q) / 2)`, named as `cv2.moments` names
//! them. For 8-bit images and pixel lists the raw sums are accumulated
//! exactly in integers (u64 per row, u128 in total), then converted to f64.
//! Central moments follow from the raw ones by the binomial expansion
//! (as OpenCV's `completeMomentState`).

use crate::image::ImageRef;

/// Raw, central and normalised central moments up to order 3 (the fields of
/// `cv2.moments`). All zero central / normalised moments when `m00 == 0`.
///
/// # Example
/// ```
/// use imaging::Image;
/// use imaging::moments::moments;
/// // A 3x2 block of ones at x = 1..4, y = 2..4.
/// let img = Image::<u8>::from_fn(5, 5, |x, y| u8::from((1..4).contains(&x) && (2..4).contains(&y)))?;
/// let m = moments(img.as_ref(), true);
/// assert_eq!((m.m00, m.m10, m.m01), (6.0, 12.0, 15.0));
/// // Central second moment of 3 columns: 2 * (1 + 0 + 1) = 4.
/// assert!((m.mu20 - 4.0).abs() < 1e-12);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Moments {
    pub m00: f64,
    pub m10: f64,
    pub m01: f64,
    pub m20: f64,
    pub m11: f64,
    pub m02: f64,
    pub m30: f64,
    pub m21: f64,
    pub m12: f64,
    pub m03: f64,
    pub mu20: f64,
    pub mu11: f64,
    pub mu02: f64,
    pub mu30: f64,
    pub mu21: f64,
    pub mu12: f64,
    pub mu03: f64,
    pub nu20: f64,
    pub nu11: f64,
    pub nu02: f64,
    pub nu30: f64,
    pub nu21: f64,
    pub nu12: f64,
    pub nu03: f64,
}

impl Moments {
    /// Completes the central and normalised moments from the raw ones
    /// `[m00, m10, m01, m20, m11, m02, m30, m21, m12, m03]`:
    /// `mu20 = m20 - xc m10`, `mu11 = m11 - yc m10`, `mu02 = m02 - yc m01`,
    /// `mu30 = m30 - 3 xc m20 + 2 xc^2 m10`,
    /// `mu21 = m21 - 2 xc m11 - yc m20 + 2 xc^2 m01`,
    /// `mu12 = m12 - 2 yc m11 - xc m02 + 2 yc^2 m10`,
    /// `mu03 = m03 - 3 yc m02 + 2 yc^2 m01`; `nu_pq = mu_pq / m00^(1 + (p+q)/2)`.
    pub fn from_raw(raw: [f64; 10]) -> Self {
        let [m00, m10, m01, m20, m11, m02, m30, m21, m12, m03] = raw;
        let mut m = Moments {
            m00,
            m10,
            m01,
            m20,
            m11,
            m02,
            m30,
            m21,
            m12,
            m03,
            ..Default::default()
        };
        if m00.abs() <= f64::EPSILON {
            return m;
        }
        let inv = 1.0 / m00;
        let (xc, yc) = (m10 * inv, m01 * inv);
        m.mu20 = m20 - m10 * xc;
        m.mu11 = m11 - m10 * yc;
        m.mu02 = m02 - m01 * yc;
        m.mu30 = m30 - xc * (3.0 * m.mu20 + xc * m10);
        m.mu21 = m21 - xc * (2.0 * m.mu11 + xc * m01) - yc * m.mu20;
        m.mu12 = m12 - yc * (2.0 * m.mu11 + yc * m10) - xc * m.mu02;
        m.mu03 = m03 - yc * (3.0 * m.mu02 + yc * m01);
        let s2 = inv * inv;
        let s3 = s2 * inv.abs().sqrt();
        m.nu20 = m.mu20 * s2;
        m.nu11 = m.mu11 * s2;
        m.nu02 = m.mu02 * s2;
        m.nu30 = m.mu30 * s3;
        m.nu21 = m.mu21 * s3;
        m.nu12 = m.mu12 * s3;
        m.nu03 = m.mu03 * s3;
        m
    }

    /// The centroid `(m10 / m00, m01 / m00)`, `None` for an empty region.
    pub fn centroid(&self) -> Option<(f64, f64)> {
        (self.m00.abs() > f64::EPSILON).then(|| (self.m10 / self.m00, self.m01 / self.m00))
    }

    /// Hu's seven invariants of these moments; see [`hu_moments`].
    pub fn hu(&self) -> [f64; 7] {
        hu_moments(self)
    }
}

/// Exact integer raw-moment accumulator.
#[derive(Default)]
struct RawAcc([u128; 10]);

impl RawAcc {
    /// Adds a row's `(sum v, sum x v, sum x^2 v, sum x^3 v)` at row `y`.
    #[inline]
    fn add_row(&mut self, y: u128, s: [u128; 4]) {
        let (y2, y3) = (y * y, y * y * y);
        let m = &mut self.0;
        m[0] += s[0];
        m[1] += s[1];
        m[2] += y * s[0];
        m[3] += s[2];
        m[4] += y * s[1];
        m[5] += y2 * s[0];
        m[6] += s[3];
        m[7] += y * s[2];
        m[8] += y2 * s[1];
        m[9] += y3 * s[0];
    }
    fn finish(&self) -> Moments {
        Moments::from_raw(self.0.map(|v| v as f64))
    }
}

/// Row sums `(sum v, sum x v, sum x^2 v, sum x^3 v)`; u64 cannot overflow
/// for rows up to 16384 pixels of value <= 255.
#[inline]
fn row_sums(row: &[u8], binary: bool) -> [u128; 4] {
    if row.len() <= 16384 {
        let (mut s0, mut s1, mut s2, mut s3) = (0u64, 0u64, 0u64, 0u64);
        for (x, &p) in row.iter().enumerate() {
            let v = if binary {
                u64::from(p != 0)
            } else {
                u64::from(p)
            };
            let x = x as u64;
            let xv = x * v;
            s0 += v;
            s1 += xv;
            s2 += x * xv;
            s3 += x * x * xv;
        }
        [s0.into(), s1.into(), s2.into(), s3.into()]
    } else {
        let mut s = [0u128; 4];
        for (x, &p) in row.iter().enumerate() {
            let v = if binary {
                u128::from(p != 0)
            } else {
                u128::from(p)
            };
            let x = x as u128;
            s[0] += v;
            s[1] += x * v;
            s[2] += x * x * v;
            s[3] += x * x * x * v;
        }
        s
    }
}

/// Moments of an 8-bit image, as `cv2.moments(src, binaryImage=binary)`:
/// intensity-weighted, or with every nonzero pixel counted as 1 when
/// `binary` (the moments of a mask's shape).
pub fn moments(src: ImageRef<'_, u8>, binary: bool) -> Moments {
    let mut acc = RawAcc::default();
    for (y, row) in src.rows().enumerate() {
        acc.add_row(y as u128, row_sums(row, binary));
    }
    acc.finish()
}

/// Moments of a float image (intensity-weighted, accumulated in f64), as
/// `cv2.moments` of a `float32` array.
pub fn moments_f32(src: ImageRef<'_, f32>) -> Moments {
    let mut m = [0f64; 10];
    for (y, row) in src.rows().enumerate() {
        let (mut s0, mut s1, mut s2, mut s3) = (0f64, 0f64, 0f64, 0f64);
        for (x, &p) in row.iter().enumerate() {
            let (x, v) = (x as f64, f64::from(p));
            let xv = x * v;
            s0 += v;
            s1 += xv;
            s2 += x * xv;
            s3 += x * x * xv;
        }
        let y = y as f64;
        let (y2, y3) = (y * y, y * y * y);
        let add = [
            s0,
            s1,
            y * s0,
            s2,
            y * s1,
            y2 * s0,
            s3,
            y * s2,
            y2 * s1,
            y3 * s0,
        ];
        for (a, b) in m.iter_mut().zip(add) {
            *a += b;
        }
    }
    Moments::from_raw(m)
}

/// Moments of a set of pixels `(x, y)`, each of weight 1 (a blob given as a
/// pixel list, e.g. a segmentation region); equal to [`moments`] of the mask
/// holding exactly those pixels (duplicates count twice).
pub fn moments_of_points(points: impl IntoIterator<Item = (usize, usize)>) -> Moments {
    let mut acc = RawAcc::default();
    for (x, y) in points {
        let x = x as u128;
        acc.add_row(y as u128, [1, x, x * x, x * x * x]);
    }
    acc.finish()
}

/// Hu's seven moment invariants (Hu 1962, "Visual pattern recognition by
/// moment invariants"), from the normalised central moments `n_pq`:
///
/// - `I1 = n20 + n02`
/// - `I2 = (n20 - n02)^2 + 4 n11^2`
/// - `I3 = (n30 - 3 n12)^2 + (3 n21 - n03)^2`
/// - `I4 = (n30 + n12)^2 + (n21 + n03)^2`
/// - `I5 = (n30 - 3 n12)(n30 + n12)[(n30 + n12)^2 - 3 (n21 + n03)^2]
///   + (3 n21 - n03)(n21 + n03)[3 (n30 + n12)^2 - (n21 + n03)^2]`
/// - `I6 = (n20 - n02)[(n30 + n12)^2 - (n21 + n03)^2] + 4 n11 (n30 + n12)(n21 + n03)`
/// - `I7 = (3 n21 - n03)(n30 + n12)[(n30 + n12)^2 - 3 (n21 + n03)^2]
///   - (n30 - 3 n12)(n21 + n03)[3 (n30 + n12)^2 - (n21 + n03)^2]`
///
/// I1..I6 are invariant to translation, scale and rotation; I7 also, but
/// changes sign under reflection. The thesis (eqs 18-27) prints I6's first
/// bracket wrongly; this is the standard form, as `cv2.HuMoments`.
///
/// # Example
/// ```
/// use imaging::Image;
/// use imaging::moments::{hu_moments, moments};
/// let img = Image::<u8>::from_fn(9, 9, |x, y| u8::from(x > 2 && x < 7 && y > 1))?;
/// let hu = hu_moments(&moments(img.as_ref(), true));
/// assert!(hu[0] > 0.0 && hu[1] >= 0.0);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn hu_moments(m: &Moments) -> [f64; 7] {
    let (n20, n11, n02) = (m.nu20, m.nu11, m.nu02);
    let (n30, n21, n12, n03) = (m.nu30, m.nu21, m.nu12, m.nu03);
    let a = n30 + n12;
    let b = n21 + n03;
    let c = n30 - 3.0 * n12;
    let d = 3.0 * n21 - n03;
    let (a2, b2) = (a * a, b * b);
    [
        n20 + n02,
        (n20 - n02) * (n20 - n02) + 4.0 * n11 * n11,
        c * c + d * d,
        a2 + b2,
        c * a * (a2 - 3.0 * b2) + d * b * (3.0 * a2 - b2),
        (n20 - n02) * (a2 - b2) + 4.0 * n11 * a * b,
        d * a * (a2 - 3.0 * b2) - c * b * (3.0 * a2 - b2),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::Image;
    use proptest::prelude::*;

    #[test]
    fn hand_derived_rectangle() {
        // Solid w x h rectangle of ones at the origin: mu20 = m00 (w^2 - 1) / 12.
        let (w, h) = (6usize, 4usize);
        let img = Image::<u8>::filled(w, h, 1).unwrap();
        let m = moments(img.as_ref(), false);
        let n = (w * h) as f64;
        assert_eq!(m.m00, n);
        assert_eq!(m.m10, n * 2.5);
        assert_eq!(m.m01, n * 1.5);
        assert!((m.mu20 - n * 35.0 / 12.0).abs() < 1e-9);
        assert!((m.mu02 - n * 15.0 / 12.0).abs() < 1e-9);
        assert!(m.mu11.abs() < 1e-9 && m.mu30.abs() < 1e-9 && m.mu03.abs() < 1e-9);
        assert!((m.nu20 - 35.0 / 12.0 / n).abs() < 1e-12);
        let hu = m.hu();
        assert!((hu[0] - 50.0 / 12.0 / n).abs() < 1e-12);
        assert!((hu[1] - (20.0 / 12.0 / n).powi(2)).abs() < 1e-12);
        assert!(hu[2..].iter().all(|v| v.abs() < 1e-12));
    }

    #[test]
    fn gray_weighting_binary_flag_and_points_agree() {
        let img =
            Image::<u8>::from_fn(9, 7, |x, y| if (x + 2 * y) % 3 == 0 { 5 } else { 0 }).unwrap();
        let g = moments(img.as_ref(), false);
        let b = moments(img.as_ref(), true);
        assert_eq!(g.m00, 5.0 * b.m00);
        assert_eq!(g.m21, 5.0 * b.m21);
        // nu_pq scales with the weight as w / w^(1 + (p + q) / 2).
        assert!((g.nu12 * 5f64.powf(1.5) - b.nu12).abs() < 1e-12);
        assert!((g.nu20 * 5.0 - b.nu20).abs() < 1e-12);
        let pts: Vec<(usize, usize)> = (0..7)
            .flat_map(|y| (0..9).map(move |x| (x, y)))
            .filter(|&(x, y)| (x + 2 * y) % 3 == 0)
            .collect();
        assert_eq!(moments_of_points(pts), b);
        let f = moments_f32(img.map(f32::from).as_ref());
        assert!((f.mu21 - g.mu21).abs() < 1e-9 && (f.m03 - g.m03).abs() < 1e-6);
        assert_eq!(
            moments(Image::<u8>::new(3, 3).unwrap().as_ref(), false),
            Moments::default()
        );
    }

    fn blob() -> impl Strategy<Value = Vec<(usize, usize)>> {
        proptest::collection::vec((0usize..12, 0usize..12), 3..40)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn hu_invariant_to_translation_and_quarter_turns(pts in blob(), dx in 0usize..30, dy in 0usize..30) {
            let mut pts = pts;
            pts.sort_unstable();
            pts.dedup();
            let mask = |p: &[(usize, usize)], w, h| {
                let mut m = Image::<u8>::new(w, h).unwrap();
                for &(x, y) in p { m.set(x, y, 255); }
                m
            };
            let base = hu_moments(&moments(mask(&pts, 12, 12).as_ref(), true));
            let moved: Vec<_> = pts.iter().map(|&(x, y)| (x + dx, y + dy)).collect();
            let turned: Vec<_> = pts.iter().map(|&(x, y)| (11 - y, x)).collect();
            for other in [
                hu_moments(&moments(mask(&moved, 42, 42).as_ref(), true)),
                hu_moments(&moments(mask(&turned, 12, 12).as_ref(), true)),
            ] {
                for k in 0..7 {
                    let tol = 1e-9 * base[0].powi(k.min(3) as i32 + 1).max(1e-300) + 1e-6 * base[k].abs();
                    prop_assert!((other[k] - base[k]).abs() <= tol, "I{}: {} vs {}", k + 1, other[k], base[k]);
                }
            }
        }
    }
}
