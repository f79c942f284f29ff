//! Sampling an image at sub-pixel positions: nearest, bilinear and bicubic.
//!
//! Pixel centres sit at integer coordinates. Bilinear interpolation at
//! `(x, y) = (x0 + a, y0 + b)`, `a, b in [0, 1)`:
//! `(1-a)(1-b) I(x0,y0) + a(1-b) I(x0+1,y0) + (1-a)b I(x0,y0+1) + ab I(x0+1,y0+1)`.
//!
//! Bicubic uses Keys' cubic convolution kernel (Keys 1981, "Cubic convolution
//! interpolation for digital image processing"), separable over the 4x4
//! neighbourhood `x0-1..=x0+2`:
//! `W(t) = (A+2)|t|^3 - (A+3)|t|^2 + 1` for `|t| <= 1`,
//! `W(t) = A|t|^3 - 5A|t|^2 + 8A|t| - 4A` for `1 < |t| < 2`.
//! Keys' third-order accurate choice is `A = -0.5`; OpenCV's `INTER_CUBIC` uses
//! `A = -0.75` (sharper, slight overshoot). [`Interpolation::bicubic`] uses
//! OpenCV's `-0.75` so outputs compare with `cv2`; [`Interpolation::bicubic_keys`]
//! gives `-0.5`.
//!
//! Sampling works on any pixel whose channel type implements [`Channel`]
//! (`u8`, `u16`, `f32`, and arrays of them): interpolation is computed in `f32`
//! per channel and converted back (rounded and saturated for integers).
//! Outside the image, [`sample`] reads through a [`Border`] (with
//! [`Border::Zero`] meaning zero outside); [`sample_checked`] returns `None`
//! for positions outside `[0, w-1] x [0, h-1]`.

use crate::border::Border;
use crate::image::ImageRef;
use crate::pixel::{Pixel, channels};

/// A channel type that can be interpolated: converts to and from `f32`, and
/// says whether [`resize`](crate::resize) uses OpenCV's 8-bit fixed-point scheme for it.
pub trait Channel: bytemuck::Pod + Default + Send + Sync + 'static {
    /// `true` for `u8`: bilinear resize blends in integers with 11-bit
    /// weights, as OpenCV's 8-bit `resize`. (Warps and remaps use exact `f32`
    /// positions for every type, as OpenCV 5 does.)
    const FIXED_POINT: bool;
    /// The value as `f32`.
    fn to_f32(self) -> f32;
    /// From `f32`: rounded to nearest (ties to even) and saturated for integer types.
    fn from_f32(v: f32) -> Self;
    /// The value as `i32` (exact for integer channels; truncating for floats).
    fn to_i32(self) -> i32;
    /// From a fixed-point blend result already in range (integers only).
    fn from_i32(v: i32) -> Self;
}

/// `round_ties_even(v)` for `|v| < 2^22` without a libm call: adding and
/// subtracting `1.5 * 2^23` rounds in the FPU's default (ties-to-even) mode.
/// On baseline x86-64 `f32::round_ties_even` is a function call, 10x slower.
#[inline(always)]
pub(crate) fn round_small(v: f32) -> f32 {
    const MAGIC: f32 = 12_582_912.0;
    (v + MAGIC) - MAGIC
}

/// `floor(v)` as `i32` for `|v| < 2^31` without a libm call.
#[inline(always)]
pub(crate) fn floor_i32(v: f32) -> i32 {
    let t = v as i32;
    t - ((v < t as f32) as i32)
}

impl Channel for u8 {
    const FIXED_POINT: bool = true;
    #[inline(always)]
    fn to_f32(self) -> f32 {
        self as f32
    }
    #[inline(always)]
    #[allow(clippy::manual_clamp)] // `clamp` keeps NaN; `max` maps it to 0 as wanted.
    fn from_f32(v: f32) -> Self {
        // `max` maps NaN to 0. After adding 1.5 * 2^23 to a value in
        // 0..=255 the low mantissa byte is the rounded (ties-to-even)
        // integer: pure bit operations, which vectorise.
        const MAGIC: f32 = 12_582_912.0;
        ((v.max(0.0).min(255.0) + MAGIC).to_bits() & 0xFF) as u8
    }
    #[inline(always)]
    fn to_i32(self) -> i32 {
        self as i32
    }
    #[inline(always)]
    fn from_i32(v: i32) -> Self {
        v.clamp(0, 255) as u8
    }
}

impl Channel for u16 {
    const FIXED_POINT: bool = false;
    #[inline(always)]
    fn to_f32(self) -> f32 {
        self as f32
    }
    #[inline(always)]
    fn from_f32(v: f32) -> Self {
        round_small(v.clamp(0.0, 65535.0)) as u16
    }
    #[inline(always)]
    fn to_i32(self) -> i32 {
        self as i32
    }
    #[inline(always)]
    fn from_i32(v: i32) -> Self {
        v.clamp(0, u16::MAX as i32) as u16
    }
}

impl Channel for f32 {
    const FIXED_POINT: bool = false;
    #[inline(always)]
    fn to_f32(self) -> f32 {
        self
    }
    #[inline(always)]
    fn from_f32(v: f32) -> Self {
        v
    }
    #[inline(always)]
    fn to_i32(self) -> i32 {
        self as i32
    }
    #[inline(always)]
    fn from_i32(v: i32) -> Self {
        v as f32
    }
}

/// How to interpolate between pixel centres.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub enum Interpolation {
    /// Nearest neighbour (OpenCV `INTER_NEAREST`; positions rounded half to even).
    Nearest,
    /// Bilinear (OpenCV `INTER_LINEAR`, the default of `cv2.warpAffine` / `cv2.resize`).
    #[default]
    Bilinear,
    /// Bicubic over 4x4 pixels with Keys' kernel parameter `a`
    /// (OpenCV `INTER_CUBIC` is `a = -0.75`; Keys recommends `-0.5`).
    Bicubic {
        /// Kernel parameter `A` of the cubic convolution kernel.
        a: f32,
    },
}

/// OpenCV's `INTER_CUBIC` kernel parameter.
pub const OPENCV_CUBIC_A: f32 = -0.75;

impl Interpolation {
    /// Bicubic with OpenCV's `a = -0.75` (matches `cv2.INTER_CUBIC`).
    pub const fn bicubic() -> Self {
        Interpolation::Bicubic { a: OPENCV_CUBIC_A }
    }
    /// Bicubic with Keys' `a = -0.5` (third-order accurate; less ringing).
    pub const fn bicubic_keys() -> Self {
        Interpolation::Bicubic { a: -0.5 }
    }
}

/// The four cubic weights for taps at offsets `-1, 0, 1, 2` from `floor(x)`,
/// with `t = x - floor(x)` (OpenCV's `interpolateCubic` formulas). They sum to 1.
#[inline]
pub fn cubic_weights(t: f32, a: f32) -> [f32; 4] {
    let w0 = ((a * (t + 1.0) - 5.0 * a) * (t + 1.0) + 8.0 * a) * (t + 1.0) - 4.0 * a;
    let w1 = ((a + 2.0) * t - (a + 3.0)) * t * t + 1.0;
    let u = 1.0 - t;
    let w2 = ((a + 2.0) * u - (a + 3.0)) * u * u + 1.0;
    [w0, w1, w2, 1.0 - w0 - w1 - w2]
}

/// Per-channel interpolation, generic over the tap lookup.
#[inline]
fn interpolate<P: Pixel>(
    img: ImageRef<'_, P>,
    x: f32,
    y: f32,
    interp: Interpolation,
    fetch: impl Fn(isize, isize) -> Option<(usize, usize)>,
) -> P
where
    P::Channel: Channel,
{
    let cn = P::CHANNELS;
    let mut out = P::default();
    let oc: &mut [P::Channel] = bytemuck::cast_slice_mut(std::slice::from_mut(&mut out));
    let tap = |ix: isize, iy: isize, c: usize| -> f32 {
        match fetch(ix, iy) {
            Some((sx, sy)) => channels(img.row(sy))[sx * cn + c].to_f32(),
            None => 0.0,
        }
    };
    match interp {
        Interpolation::Nearest => {
            let ix = x.round_ties_even() as isize;
            let iy = y.round_ties_even() as isize;
            for (c, o) in oc.iter_mut().enumerate() {
                *o = P::Channel::from_f32(tap(ix, iy, c));
            }
        }
        Interpolation::Bilinear => {
            let (fx, fy) = (x.floor(), y.floor());
            let (a, b) = (x - fx, y - fy);
            let (ix, iy) = (fx as isize, fy as isize);
            for (c, o) in oc.iter_mut().enumerate() {
                let top = tap(ix, iy, c) * (1.0 - a) + tap(ix + 1, iy, c) * a;
                let bot = tap(ix, iy + 1, c) * (1.0 - a) + tap(ix + 1, iy + 1, c) * a;
                *o = P::Channel::from_f32(top * (1.0 - b) + bot * b);
            }
        }
        Interpolation::Bicubic { a: k } => {
            let (fx, fy) = (x.floor(), y.floor());
            let wx = cubic_weights(x - fx, k);
            let wy = cubic_weights(y - fy, k);
            let (ix, iy) = (fx as isize, fy as isize);
            for (c, o) in oc.iter_mut().enumerate() {
                let mut s = 0.0;
                for (j, wyj) in wy.iter().enumerate() {
                    let mut r = 0.0;
                    for (i, wxi) in wx.iter().enumerate() {
                        r += wxi * tap(ix + i as isize - 1, iy + j as isize - 1, c);
                    }
                    s += wyj * r;
                }
                *o = P::Channel::from_f32(s);
            }
        }
    }
    out
}

/// The pixel at the sub-pixel position `(x, y)`, reading outside the image
/// through `border` ([`Border::Zero`]: zero outside). Channels are interpolated
/// independently in `f32` and converted back to `P` (rounded and saturated
/// for integer channels). Non-finite positions give the value at the border
/// mapping of a saturated index.
///
/// # Example
/// ```
/// use imaging::{Border, Image, sample::{sample, Interpolation}};
/// let img = Image::<f32>::from_vec(2, 2, vec![0.0, 10.0, 20.0, 30.0])?;
/// assert_eq!(sample(img.as_ref(), 0.5, 0.5, Interpolation::Bilinear, Border::Replicate), 15.0);
/// assert_eq!(sample(img.as_ref(), 0.25, 0.0, Interpolation::Bilinear, Border::Replicate), 2.5);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn sample<P: Pixel>(
    img: ImageRef<'_, P>,
    x: f32,
    y: f32,
    interp: Interpolation,
    border: Border,
) -> P
where
    P::Channel: Channel,
{
    let (w, h) = img.dims();
    interpolate(img, x, y, interp, |ix, iy| {
        Some((border.index(ix, w)?, border.index(iy, h)?))
    })
}

/// The pixel at `(x, y)` if the position lies inside `[0, w-1] x [0, h-1]`,
/// else `None` (a tracker asks this to drop points that left the frame).
/// Taps beyond the edge that the kernel still touches (zero-weight bilinear
/// taps on the last row/column, the outer ring of bicubic) replicate the edge.
pub fn sample_checked<P: Pixel>(
    img: ImageRef<'_, P>,
    x: f32,
    y: f32,
    interp: Interpolation,
) -> Option<P>
where
    P::Channel: Channel,
{
    let (w, h) = img.dims();
    if !(x >= 0.0 && y >= 0.0 && x <= (w - 1) as f32 && y <= (h - 1) as f32) {
        return None;
    }
    Some(sample(img, x, y, interp, Border::Replicate))
}

/// Bilinear value of a one-channel image at `(x, y)` as `f32`, without
/// rounding (for `u8` images feeding float pipelines). Outside reads follow `border`.
///
/// # Example
/// ```
/// use imaging::{Border, Image, sample::bilinear_f32};
/// let img = Image::<u8>::from_vec(2, 1, vec![0, 1])?;
/// assert_eq!(bilinear_f32(img.as_ref(), 0.5, 0.0, Border::Replicate), 0.5);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn bilinear_f32<T>(img: ImageRef<'_, T>, x: f32, y: f32, border: Border) -> f32
where
    T: Pixel<Channel = T> + Channel,
{
    let (w, h) = img.dims();
    let (ix, iy) = (floor_i32(x) as isize, floor_i32(y) as isize);
    let (a, b) = (x - ix as f32, y - iy as f32);
    if ix >= 0 && iy >= 0 && (ix as usize) + 1 < w && (iy as usize) + 1 < h {
        let (ix, iy) = (ix as usize, iy as usize);
        let r0 = &img.row(iy)[ix..ix + 2];
        let r1 = &img.row(iy + 1)[ix..ix + 2];
        let top = r0[0].to_f32() * (1.0 - a) + r0[1].to_f32() * a;
        let bot = r1[0].to_f32() * (1.0 - a) + r1[1].to_f32() * a;
        return top * (1.0 - b) + bot * b;
    }
    let tap = |ix: isize, iy: isize| -> f32 {
        match (border.index(ix, w), border.index(iy, h)) {
            (Some(sx), Some(sy)) => img.row(sy)[sx].to_f32(),
            _ => 0.0,
        }
    };
    let top = tap(ix, iy) * (1.0 - a) + tap(ix + 1, iy) * a;
    let bot = tap(ix, iy + 1) * (1.0 - a) + tap(ix + 1, iy + 1) * a;
    top * (1.0 - b) + bot * b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::Image;

    #[test]
    fn bilinear_at_hand_derived_positions() {
        // 3x2 image:  0 10 20 / 40 50 60
        let img = Image::<f32>::from_vec(3, 2, vec![0., 10., 20., 40., 50., 60.]).unwrap();
        let s = |x, y| {
            sample(
                img.as_ref(),
                x,
                y,
                Interpolation::Bilinear,
                Border::Replicate,
            )
        };
        assert_eq!(s(1.0, 0.0), 10.0);
        assert_eq!(s(1.5, 0.0), 15.0);
        assert_eq!(s(0.0, 0.25), 10.0);
        // (0.25, 0.5): top 2.5, bottom 42.5 -> 22.5
        assert_eq!(s(0.25, 0.5), 22.5);
        // Replicate beyond the right edge.
        assert_eq!(s(3.5, 1.0), 60.0);
        // Zero border: half of the edge value.
        let z = sample(
            img.as_ref(),
            2.5,
            1.0,
            Interpolation::Bilinear,
            Border::Zero,
        );
        assert_eq!(z, 30.0);
        assert_eq!(
            sample_checked(img.as_ref(), 2.01, 0.0, Interpolation::Bilinear),
            None
        );
        assert_eq!(
            sample_checked(img.as_ref(), 2.0, 1.0, Interpolation::Bilinear),
            Some(60.0)
        );
    }

    #[test]
    fn u8_conversion_rounds_half_to_even_and_saturates() {
        let got: Vec<u8> = [
            -3.0f32,
            0.5,
            1.5,
            2.5,
            254.5,
            300.0,
            f32::NAN,
            f32::INFINITY,
        ]
        .iter()
        .map(|&v| u8::from_f32(v))
        .collect();
        assert_eq!(got, vec![0, 0, 2, 2, 254, 255, 0, 255]);
    }

    #[test]
    fn multichannel_u8_rounds_per_channel() {
        let img = Image::<[u8; 3]>::from_vec(2, 1, vec![[0, 100, 255], [1, 200, 0]]).unwrap();
        let p = sample(
            img.as_ref(),
            0.5,
            0.0,
            Interpolation::Bilinear,
            Border::Replicate,
        );
        assert_eq!(p, [0, 150, 128]); // 0.5 -> 0 (ties to even), 127.5 -> 128
    }

    #[test]
    fn cubic_weights_interpolate_and_sum_to_one() {
        for a in [-0.5f32, -0.75] {
            assert_eq!(cubic_weights(0.0, a), [0.0, 1.0, 0.0, 0.0]);
            for t in [0.1f32, 0.5, 0.9] {
                let w = cubic_weights(t, a);
                assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-6);
            }
        }
        // Keys a = -0.5 reproduces quadratics exactly: f(x) = x^2 at x = 1.5.
        let img = Image::<f32>::from_fn(5, 1, |x, _| (x * x) as f32).unwrap();
        let v = sample(
            img.as_ref(),
            1.5,
            0.0,
            Interpolation::bicubic_keys(),
            Border::Replicate,
        );
        assert!((v - 2.25).abs() < 1e-5, "{v}");
        // Hand value with a = -0.75 at t = 0.5: weights (-3/32, 19/32, 19/32, -3/32).
        let w = cubic_weights(0.5, -0.75);
        assert!((w[0] + 3.0 / 32.0).abs() < 1e-6 && (w[1] - 19.0 / 32.0).abs() < 1e-6);
    }

    #[test]
    fn bilinear_f32_matches_generic_sample() {
        let img = Image::<u8>::from_fn(7, 5, |x, y| (x * 37 + y * 11) as u8).unwrap();
        for &(x, y) in &[(0.3f32, 0.7f32), (5.9, 3.2), (-0.5, 2.0), (6.5, 4.5)] {
            let a = bilinear_f32(img.as_ref(), x, y, Border::Replicate);
            let f = img.map(|p| p as f32);
            let b = sample(f.as_ref(), x, y, Interpolation::Bilinear, Border::Replicate);
            assert!((a - b).abs() < 1e-4);
        }
    }
}
