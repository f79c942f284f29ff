//! Canny edge detector (J. Canny, "A computational approach to edge
//! detection", PAMI 1986), following `cv2.Canny` step by step so edge maps
//! agree with OpenCV: Sobel `dx`, `dy` (aperture 3, replicate border, `i16`),
//! magnitude `|dx| + |dy|` or `dx^2 + dy^2` (thresholds squared), non-maximum
//! suppression along the gradient quantised to 0/45/90/135 degrees with
//! `tan(22.5)` in 15-bit fixed point, then hysteresis: pixels with magnitude
//! `> high` seed edges that grow through 8-connected pixels `> low` that
//! survived suppression.

use super::derivative::{GradientNorm, sobel_into};
use crate::border::Border;
use crate::error::{ImagingError, Result};
use crate::image::{Image, ImageMut, ImageRef};

/// Parameters of [`canny`], named as `cv2.Canny(image, threshold1,
/// threshold2, apertureSize=3, L2gradient=false)`.
///
/// # Example
/// ```
/// use imaging::edges::{CannyParams, GradientNorm};
/// let p = CannyParams::new(50.0, 150.0).with_norm(GradientNorm::L2);
/// assert_eq!(p.high, 150.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct CannyParams {
    /// Lower hysteresis threshold (edges continue through magnitudes above it).
    pub low: f64,
    /// Upper hysteresis threshold (edges start at magnitudes above it).
    pub high: f64,
    /// Gradient norm; OpenCV's default is L1 (`L2gradient=false`).
    pub norm: GradientNorm,
}

impl Default for CannyParams {
    /// `low = 100`, `high = 200` (the values of OpenCV's tutorial), L1 norm.
    fn default() -> Self {
        Self::new(100.0, 200.0)
    }
}

impl CannyParams {
    /// Thresholds `low`, `high` (swapped if given in the wrong order), L1 norm.
    pub fn new(low: f64, high: f64) -> Self {
        CannyParams {
            low,
            high,
            norm: GradientNorm::L1,
        }
    }
    /// Sets the gradient norm.
    pub fn with_norm(mut self, norm: GradientNorm) -> Self {
        self.norm = norm;
        self
    }
}

const SHIFT: i32 = 15;
const TG22: i32 = 13573; // round(tan(22.5 deg) * 2^15)

/// Canny edges of an 8-bit gray image into `dst` (255 on edges, 0 elsewhere).
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `dst` differs in size,
/// [`ImagingError::InvalidParameter`] for NaN or negative thresholds.
pub fn canny_into(
    src: ImageRef<'_, u8>,
    mut dst: ImageMut<'_, u8>,
    params: &CannyParams,
) -> Result<()> {
    dst.expect_dims(src.dims(), "canny destination")?;
    let (mut low, mut high) = (params.low, params.high);
    if !(low >= 0.0 && high >= 0.0) {
        return Err(ImagingError::param(
            "low, high",
            "thresholds must be >= 0 and not NaN",
        ));
    }
    if low > high {
        std::mem::swap(&mut low, &mut high);
    }
    let l2 = params.norm == GradientNorm::L2;
    if l2 {
        low = low.min(32767.0);
        high = high.min(32767.0);
        low *= low;
        high *= high;
    }
    let (low, high) = (
        low.floor().min(i32::MAX as f64) as i32,
        high.floor().min(i32::MAX as f64) as i32,
    );
    let (w, h) = src.dims();
    let mut dx = Image::<i16>::zeros_like(src);
    let mut dy = Image::<i16>::zeros_like(src);
    sobel_into(src, dx.as_mut(), 1, 0, 3, Border::Replicate)?;
    sobel_into(src, dy.as_mut(), 0, 1, 3, Border::Replicate)?;

    // Magnitude with a zero frame of one pixel.
    let pw = w + 2;
    let mut mag = vec![0i32; pw * (h + 2)];
    for y in 0..h {
        let m = &mut mag[(y + 1) * pw + 1..(y + 1) * pw + 1 + w];
        for ((m, &a), &b) in m.iter_mut().zip(dx.row(y)).zip(dy.row(y)) {
            let (a, b) = (a as i32, b as i32);
            *m = if l2 { a * a + b * b } else { a.abs() + b.abs() };
        }
    }
    // map: 0 = candidate (weak), 1 = not an edge, 2 = edge; frame of 1.
    let mut map = vec![1u8; pw * (h + 2)];
    let mut stack: Vec<usize> = Vec::new();
    for y in 0..h {
        let (dxr, dyr) = (dx.row(y), dy.row(y));
        for x in 0..w {
            let j = (y + 1) * pw + x + 1;
            let m = mag[j];
            if m <= low {
                continue;
            }
            let (xs, ys) = (dxr[x] as i32, dyr[x] as i32);
            let ax = xs.abs();
            let ay = ys.abs() << SHIFT;
            let tg22x = ax * TG22;
            let is_max = if ay < tg22x {
                m > mag[j - 1] && m >= mag[j + 1]
            } else {
                let tg67x = tg22x + (ax << (SHIFT + 1));
                if ay > tg67x {
                    m > mag[j - pw] && m >= mag[j + pw]
                } else {
                    let s: isize = if (xs ^ ys) < 0 { -1 } else { 1 };
                    let jp = (j - pw) as isize - s;
                    let jn = (j + pw) as isize + s;
                    m > mag[jp as usize] && m > mag[jn as usize]
                }
            };
            if is_max {
                if m > high {
                    map[j] = 2;
                    stack.push(j);
                } else {
                    map[j] = 0;
                }
            }
        }
    }
    while let Some(j) = stack.pop() {
        for n in [
            j - pw - 1,
            j - pw,
            j - pw + 1,
            j - 1,
            j + 1,
            j + pw - 1,
            j + pw,
            j + pw + 1,
        ] {
            if map[n] == 0 {
                map[n] = 2;
                stack.push(n);
            }
        }
    }
    for (y, row) in dst.rows_mut().enumerate() {
        let mrow = &map[(y + 1) * pw + 1..(y + 1) * pw + 1 + w];
        for (o, &m) in row.iter_mut().zip(mrow) {
            *o = if m == 2 { 255 } else { 0 };
        }
    }
    Ok(())
}

/// Allocating form of [`canny_into`].
///
/// # Errors
/// As [`canny_into`].
///
/// # Example
/// ```
/// use imaging::{Image, edges::{canny, CannyParams}};
/// let img = Image::<u8>::from_fn(12, 8, |x, _| if x < 6 { 20 } else { 220 })?;
/// let e = canny(img.as_ref(), &CannyParams::new(50.0, 100.0))?;
/// assert!((0..8).all(|y| e.get(5, y) == 255 || e.get(6, y) == 255));
/// assert!(e.as_slice().iter().filter(|&&v| v == 255).count() <= 16);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn canny(src: ImageRef<'_, u8>, params: &CannyParams) -> Result<Image<u8>> {
    let mut dst = Image::zeros_like(src);
    canny_into(src, dst.as_mut(), params)?;
    Ok(dst)
}
