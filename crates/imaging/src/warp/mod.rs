//! Geometric warps: transforms ([`Translation`], [`Similarity`], [`Affine`],
//! [`Homography`]), image warps by a transform ([`warp_into`]) and remapping
//! by per-pixel maps ([`remap_into`]).
//!
//! # Direction
//! [`warp_into`] takes the **forward** transform `T`, mapping *source*
//! coordinates to *destination* coordinates, like `cv2.warpAffine(src, M, size)`
//! / `cv2.warpPerspective` *without* `WARP_INVERSE_MAP`: it computes
//! `dst(q) = src(T^-1(q))` for every destination pixel `q`.
//! [`warp_inverse_into`] takes the map from *destination* to *source*
//! directly (OpenCV's `WARP_INVERSE_MAP` flag): `dst(q) = src(M(q))`.
//!
//! # Numerics
//! Source positions are computed in `f64` from the transform (or read from
//! the maps) and used exactly as `f32`; bilinear and bicubic blend in `f32`
//! and round to nearest for integer pixels. This is what OpenCV 5.1 does for
//! `u8` and `f32` images alike (checked against recorded `cv2` outputs:
//! identical for bilinear, bicubic and nearest). Older OpenCV (4.x) quantised
//! positions to 1/32 pixel (`INTER_BITS = 5`) with 15-bit integer weights;
//! exact positions are more accurate (no `|gradient| / 64` error), so we do
//! not reproduce that scheme. Nearest follows OpenCV's rounding: affine maps
//! through its `AB_BITS = 10` fixed-point increments (`floor(x + 1/2)` up to
//! 1/1024), perspective and remap positions by rounding half to even.
//!
//! Rows are computed in parallel (rayon), one task per row: results do not
//! depend on the thread count.

mod kernel;
pub mod remap;
pub mod transform;

pub use remap::{remap, remap_into, remap_xy, remap_xy_into};
pub use transform::{Affine, Homography, Similarity, Transform2D, Translation};

use crate::error::{ImagingError, Result};
use crate::image::{Image, ImageMut, ImageRef};
use crate::pixel::Pixel;
use crate::sample::{Channel, Interpolation};
use kernel::sanitize;

/// What a warp reads for source positions outside the image.
///
/// The default is `Constant(zero)`, OpenCV's default for `warpAffine`,
/// `warpPerspective` and `remap` (`BORDER_CONSTANT`, value 0).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum WarpBorder<P> {
    /// Outside taps read this value (OpenCV `BORDER_CONSTANT`).
    Constant(P),
    /// Outside taps read the nearest edge pixel (OpenCV `BORDER_REPLICATE`).
    Replicate,
    /// Outside taps mirror without repeating the edge (OpenCV `BORDER_REFLECT_101`).
    Reflect101,
}

impl<P: Default> Default for WarpBorder<P> {
    fn default() -> Self {
        WarpBorder::Constant(P::default())
    }
}

/// Source positions of the pixels `x0..x0 + n` of one destination row, in
/// the two formats of the kernels (filled chunk by chunk into stack arrays).
pub(crate) trait CoordSource: Sync {
    /// Nearest integer positions (OpenCV's rounding) into `out` (`n = out.len()`).
    fn nearest(&self, y: usize, x0: usize, out: &mut [[i32; 2]]);
    /// Exact float positions, sanitised (finite, within +-FAR), into `xs`
    /// and `ys` (`n = xs.len() = ys.len()`).
    fn float(&self, y: usize, x0: usize, xs: &mut [f32], ys: &mut [f32]);
    /// `Some((dx, dy))` when the float positions of a row are a line, `dx`
    /// and `dy` per pixel (up to the rounding of each position): every
    /// position of a run then lies between the run's first and last, which
    /// lets the `u8` kernel test a whole chunk at once. `None` (the
    /// default) for curved or arbitrary positions.
    fn row_step(&self) -> Option<(f32, f32)> {
        None
    }
}

pub(crate) use crate::filter::separable::for_each_pixel_row as for_each_row;

/// Runs the row kernels over `dst`, in parallel.
pub(crate) fn run<P: Pixel, G: CoordSource>(
    src: ImageRef<'_, P>,
    dst: ImageMut<'_, P>,
    coords: &G,
    interp: Interpolation,
    border: WarpBorder<P>,
) -> Result<()>
where
    P::Channel: Channel,
{
    if let Interpolation::Bicubic { a } = interp
        && !a.is_finite()
    {
        return Err(ImagingError::param(
            "interpolation",
            "bicubic `a` must be finite",
        ));
    }
    if dst.width() > i32::MAX as usize {
        return Err(ImagingError::param(
            "dst",
            "width must be below 2^31 (positions are computed from i32 columns)",
        ));
    }
    for_each_row(
        dst,
        || (),
        |_, (y, out)| kernel::row(src, coords, y, out, interp, &border),
    );
    Ok(())
}

/// cvRound of a double into i32, saturating (NaN -> i32::MIN, far outside).
#[inline(always)]
fn round_i32(v: f64) -> i32 {
    // 1.5 * 2^52: ties-to-even rounding without a libm call, exact for |v| < 2^51.
    const MAGIC: f64 = 6_755_399_441_055_744.0;
    if v.is_nan() {
        i32::MIN
    } else if v.abs() < (1u64 << 50) as f64 {
        ((v + MAGIC) - MAGIC) as i32
    } else {
        v as i32
    }
}

/// Inverse affine map (dst -> src); nearest uses OpenCV's fixed-point increments.
struct AffineCoords {
    m: [[f64; 3]; 2],
}

const AB_BITS: u32 = 10;
const AB_SCALE: f64 = (1 << AB_BITS) as f64;

impl CoordSource for AffineCoords {
    fn row_step(&self) -> Option<(f32, f32)> {
        Some((self.m[0][0] as f32, self.m[1][0] as f32))
    }
    fn nearest(&self, y: usize, x0: usize, out: &mut [[i32; 2]]) {
        let m = &self.m;
        let shift = AB_BITS;
        let round_delta = 1i32 << (shift - 1);
        let y = y as f64;
        let bx = round_i32((m[0][1] * y + m[0][2]) * AB_SCALE).wrapping_add(round_delta);
        let by = round_i32((m[1][1] * y + m[1][2]) * AB_SCALE).wrapping_add(round_delta);
        for (i, o) in out.iter_mut().enumerate() {
            // OpenCV's per-column increments `round(m00 x 1024)`, `round(m10 x 1024)`.
            let x = (x0 + i) as i32 as f64;
            let (a, b) = (
                round_i32(m[0][0] * x * AB_SCALE),
                round_i32(m[1][0] * x * AB_SCALE),
            );
            *o = [bx.wrapping_add(a) >> shift, by.wrapping_add(b) >> shift];
        }
    }
    /// OpenCV 5's positions: the row offsets `m01 y + m02`, `m11 y + m12` in
    /// `f64`, rounded to `f32` once per row, then per pixel the fused
    /// `fma(m00, x, bx)` in `f32` (8 lanes per AVX2 step).
    #[inline(always)]
    fn float(&self, y: usize, x0: usize, xs: &mut [f32], ys: &mut [f32]) {
        let m = &self.m;
        let yf = y as f64;
        let (bx, by) = (
            (m[0][1] * yf + m[0][2]) as f32,
            (m[1][1] * yf + m[1][2]) as f32,
        );
        let (a, c) = (m[0][0] as f32, m[1][0] as f32);
        // `x0 + i` fits i32 (`run` checks the width) and is exact in f32
        // below 2^24.
        for (i, (ox, oy)) in xs.iter_mut().zip(ys.iter_mut()).enumerate() {
            let x = (x0 + i) as i32 as f32;
            *ox = sanitize(a.mul_add(x, bx));
            *oy = sanitize(c.mul_add(x, by));
        }
    }
}

/// Inverse perspective map (dst -> src), OpenCV's per-pixel division.
struct PerspectiveCoords {
    m: [[f64; 3]; 3],
}

impl CoordSource for PerspectiveCoords {
    fn nearest(&self, y: usize, x0: usize, out: &mut [[i32; 2]]) {
        let m = &self.m;
        let y = y as f64;
        let (bx, by, bw) = (
            m[0][1] * y + m[0][2],
            m[1][1] * y + m[1][2],
            m[2][1] * y + m[2][2],
        );
        let lim = |v: f64| v.clamp(i32::MIN as f64, i32::MAX as f64);
        for (i, o) in out.iter_mut().enumerate() {
            let x = (x0 + i) as i32 as f64;
            let w = bw + m[2][0] * x;
            let w = if w != 0.0 { 1.0 / w } else { 0.0 };
            *o = [
                round_i32(lim((bx + m[0][0] * x) * w)),
                round_i32(lim((by + m[1][0] * x) * w)),
            ];
        }
    }
    /// As the affine positions: row offsets in `f64` rounded to `f32`, then
    /// `w = fma(m20, x, bw)`, `fma(m00, x, bx) / w`, `fma(m10, x, by) / w`
    /// in `f32` (a zero `w` gives a position far outside).
    #[inline(always)]
    fn float(&self, y: usize, x0: usize, xs: &mut [f32], ys: &mut [f32]) {
        let m = &self.m;
        let yf = y as f64;
        let (bx, by, bw) = (
            (m[0][1] * yf + m[0][2]) as f32,
            (m[1][1] * yf + m[1][2]) as f32,
            (m[2][1] * yf + m[2][2]) as f32,
        );
        let (a, c, e) = (m[0][0] as f32, m[1][0] as f32, m[2][0] as f32);
        for (i, (ox, oy)) in xs.iter_mut().zip(ys.iter_mut()).enumerate() {
            let x = (x0 + i) as i32 as f32;
            let w = e.mul_add(x, bw);
            let inv = if w != 0.0 { 1.0 / w } else { f32::NAN };
            *ox = sanitize(a.mul_add(x, bx) * inv);
            *oy = sanitize(c.mul_add(x, by) * inv);
        }
    }
}

/// Warps `src` into `dst` by the map `inverse` from destination to source
/// coordinates: `dst(q) = src(inverse(q))` (OpenCV's `WARP_INVERSE_MAP`).
/// Affine maps take OpenCV's `warpAffine` path, others `warpPerspective`'s.
///
/// # Errors
/// [`ImagingError::InvalidParameter`] for a non-finite map or bicubic parameter.
pub fn warp_inverse_into<P: Pixel, T: Transform2D>(
    src: ImageRef<'_, P>,
    dst: ImageMut<'_, P>,
    inverse: &T,
    interp: Interpolation,
    border: WarpBorder<P>,
) -> Result<()>
where
    P::Channel: Channel,
{
    let h = inverse.to_homography();
    if h.m.iter().flatten().any(|v| !v.is_finite()) {
        return Err(ImagingError::param(
            "transform",
            "matrix entries must be finite",
        ));
    }
    match inverse.to_affine() {
        Some(a) => run(src, dst, &AffineCoords { m: a.m }, interp, border),
        None => run(src, dst, &PerspectiveCoords { m: h.m }, interp, border),
    }
}

/// Warps `src` into `dst` by the **forward** transform `t` (source ->
/// destination): `dst(q) = src(t^-1(q))`, as `cv2.warpAffine(src, M, dsize)`
/// or `cv2.warpPerspective(src, H, dsize)` with default flags. The inverse is
/// computed in `f64` (OpenCV's `invertAffineTransform` formulas for affine maps).
///
/// # Errors
/// [`ImagingError::InvalidParameter`] if `t` is not invertible or not finite.
///
/// # Example
/// ```
/// use imaging::{Image, sample::Interpolation, warp::{warp_into, Translation, WarpBorder}};
/// let src = Image::<u8>::from_fn(4, 1, |x, _| 10 * x as u8)?;
/// let mut dst = Image::<u8>::new(4, 1)?;
/// // Shift right by one pixel: dst(x) = src(x - 1).
/// warp_into(src.as_ref(), dst.as_mut(), &Translation::new(1.0, 0.0),
///           Interpolation::Bilinear, WarpBorder::Constant(0))?;
/// assert_eq!(dst.row(0), &[0, 0, 10, 20]);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn warp_into<P: Pixel, T: Transform2D>(
    src: ImageRef<'_, P>,
    dst: ImageMut<'_, P>,
    t: &T,
    interp: Interpolation,
    border: WarpBorder<P>,
) -> Result<()>
where
    P::Channel: Channel,
{
    let not_invertible = || ImagingError::param("transform", "must be invertible");
    match t.to_affine() {
        Some(a) => {
            let inv = a.inverse().ok_or_else(not_invertible)?;
            warp_inverse_into(src, dst, &inv, interp, border)
        }
        None => {
            let inv = t.to_homography().inverse().ok_or_else(not_invertible)?;
            warp_inverse_into(src, dst, &inv, interp, border)
        }
    }
}

/// Allocating [`warp_into`] with a destination of `dst_size = (width, height)`.
///
/// # Errors
/// As [`warp_into`], plus [`ImagingError::ZeroSize`] for an empty `dst_size`.
pub fn warp<P: Pixel, T: Transform2D>(
    src: ImageRef<'_, P>,
    t: &T,
    dst_size: (usize, usize),
    interp: Interpolation,
    border: WarpBorder<P>,
) -> Result<Image<P>>
where
    P::Channel: Channel,
{
    let mut dst = Image::new(dst_size.0, dst_size.1)?;
    warp_into(src, dst.as_mut(), t, interp, border)?;
    Ok(dst)
}

/// Plain per-pixel reference of the warps (referee of the row kernels).
#[cfg(any(test, feature = "reference"))]
pub mod reference {
    use super::*;

    /// `dst(q) = src(inverse(q))` for one-channel `u8`, straight from the
    /// definition, in `f64`, with a constant border.
    pub fn warp_inverse_bilinear_u8<T: Transform2D>(
        src: ImageRef<'_, u8>,
        dst_size: (usize, usize),
        inverse: &T,
        cval: u8,
    ) -> Image<u8> {
        let (w, h) = src.dims();
        let get = |x: i64, y: i64| -> f64 {
            if x < 0 || y < 0 || x >= w as i64 || y >= h as i64 {
                cval as f64
            } else {
                src.get(x as usize, y as usize) as f64
            }
        };
        Image::from_fn(dst_size.0, dst_size.1, |x, y| {
            let (sx, sy) = inverse.apply(x as f64, y as f64);
            let (ix, iy) = (sx.floor(), sy.floor());
            let (a, b) = (sx - ix, sy - iy);
            let (ix, iy) = (ix as i64, iy as i64);
            let v = (1.0 - a) * (1.0 - b) * get(ix, iy)
                + a * (1.0 - b) * get(ix + 1, iy)
                + (1.0 - a) * b * get(ix, iy + 1)
                + a * b * get(ix + 1, iy + 1);
            v.round_ties_even() as u8
        })
        .unwrap_or_else(|_| unreachable!("non-empty"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Rect;
    use proptest::prelude::*;

    fn noise(w: usize, h: usize, seed: u32) -> Image<u8> {
        crate::test_util::noise_u8(w, h, seed)
    }

    #[test]
    fn fast_warps_match_reference_on_odd_sizes() {
        let maps = [
            Affine::from(Similarity::about(3.0, 2.0, 1.1, 0.3)),
            // Generic coefficients: rational ones would put many values on rounding ties.
            Affine::new([[0.7131, 0.2173, 1.3377], [-0.1093, 1.2191, -0.6149]]),
        ];
        for &(w, h) in &[(1, 1), (1, 9), (9, 1), (7, 5), (23, 17)] {
            let big = noise(w + 2, h + 3, (w * 7 + h) as u32);
            let v = big.view(Rect::new(1, 2, w, h)).unwrap();
            for m in &maps {
                let mut dst = Image::new(w + 1, h).unwrap();
                warp_inverse_into(
                    v,
                    dst.as_mut(),
                    m,
                    Interpolation::Bilinear,
                    WarpBorder::Constant(9),
                )
                .unwrap();
                let mut portable = Image::new(w + 1, h).unwrap();
                crate::simd::with_portable(|| {
                    warp_inverse_into(
                        v,
                        portable.as_mut(),
                        m,
                        Interpolation::Bilinear,
                        WarpBorder::Constant(9),
                    )
                })
                .unwrap();
                assert_eq!(portable, dst, "{w}x{h}: portable vs dispatched");
                let r = reference::warp_inverse_bilinear_u8(v, (w + 1, h), m, 9);
                // f32 positions and blending vs f64: a rounding tie may flip, nothing more.
                let diff: Vec<i32> = dst
                    .as_slice()
                    .iter()
                    .zip(r.as_slice())
                    .map(|(a, b)| (*a as i32 - *b as i32).abs())
                    .collect();
                assert!(diff.iter().all(|&d| d <= 1), "{w}x{h}");
                let n = diff.iter().filter(|&&d| d > 0).count();
                assert!(
                    n * 50 <= diff.len().max(50),
                    "{w}x{h}: {n} of {}",
                    diff.len()
                );
                // The perspective path computes the same positions for an affine map.
                let mut dp = Image::new(w + 1, h).unwrap();
                let hm = m.to_homography();
                run(
                    v,
                    dp.as_mut(),
                    &PerspectiveCoords { m: hm.m },
                    Interpolation::Bilinear,
                    WarpBorder::Constant(9),
                )
                .unwrap();
                assert_eq!(dp, dst, "{w}x{h}");
            }
        }
    }

    #[test]
    fn parallel_rows_equal_sequential_rows_on_large_images() {
        let src = noise(300, 220, 9);
        let m = Affine::from(Similarity::about(150.0, 110.0, 1.07, 0.09));
        let go = || {
            (
                warp(
                    src.as_ref(),
                    &m,
                    (300, 220),
                    Interpolation::Bilinear,
                    WarpBorder::Replicate,
                )
                .unwrap(),
                crate::pyramid::pyr_down(src.as_ref()).unwrap(),
                crate::resize::resize_bilinear(src.as_ref(), 251, 199).unwrap(),
            )
        };
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let a = one.install(go);
        let b = two.install(go);
        assert_eq!(a, b);
        assert_eq!(b.1, crate::pyramid::reference::pyr_down_u8(src.as_ref()));
        // Rows computed in parallel equal the small-image (sequential) path row by row.
        let top = src.view(crate::Rect::new(0, 0, 300, 100)).unwrap();
        let mut d = Image::new(300, 1).unwrap();
        warp_inverse_into(
            top,
            d.as_mut(),
            &m.inverse().unwrap(),
            Interpolation::Bilinear,
            WarpBorder::Replicate,
        )
        .unwrap();
        assert_eq!(d.row(0), a.0.row(0));
    }

    #[test]
    fn float_warp_matches_sample() {
        let src = noise(11, 8, 5).map(|p| p as f32);
        let m = Affine::new([[0.9, 0.1, 0.41], [-0.2, 1.1, 0.33]]);
        for interp in [
            Interpolation::Bilinear,
            Interpolation::bicubic(),
            Interpolation::Nearest,
        ] {
            let mut dst = Image::new(11, 8).unwrap();
            warp_inverse_into(
                src.as_ref(),
                dst.as_mut(),
                &m,
                interp,
                WarpBorder::Replicate,
            )
            .unwrap();
            for y in 0..8 {
                for x in 0..11 {
                    let (sx, sy) = m.apply(x as f64, y as f64);
                    let e = crate::sample::sample(
                        src.as_ref(),
                        sx as f32,
                        sy as f32,
                        interp,
                        crate::Border::Replicate,
                    );
                    assert!((dst.get(x, y) - e).abs() < 1e-3, "{interp:?} {x},{y}");
                }
            }
        }
    }

    #[test]
    fn singular_or_nan_transforms_are_errors() {
        let src = noise(4, 4, 1);
        let mut dst = Image::new(4, 4).unwrap();
        let sing = Affine::new([[1.0, 2.0, 0.0], [2.0, 4.0, 0.0]]);
        assert!(matches!(
            warp_into(
                src.as_ref(),
                dst.as_mut(),
                &sing,
                Interpolation::Bilinear,
                WarpBorder::Replicate
            ),
            Err(ImagingError::InvalidParameter { .. })
        ));
        let nan = Affine::new([[f64::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        assert!(matches!(
            warp_inverse_into(
                src.as_ref(),
                dst.as_mut(),
                &nan,
                Interpolation::Bilinear,
                WarpBorder::Replicate
            ),
            Err(ImagingError::InvalidParameter { .. })
        ));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn integer_translation_and_identity_are_exact(w in 1usize..12, h in 1usize..12, tx in -3i32..4, ty in -3i32..4, seed in 0u32..1000) {
            let src = noise(w, h, seed);
            let srcf = src.map(|p| p as f32);
            for interp in [Interpolation::Nearest, Interpolation::Bilinear, Interpolation::bicubic()] {
                let t = Translation::new(tx as f64, ty as f64);
                let d = warp(src.as_ref(), &t, (w, h), interp, WarpBorder::Constant(0)).unwrap();
                let df = warp(srcf.as_ref(), &t, (w, h), interp, WarpBorder::Constant(0.0)).unwrap();
                for y in 0..h {
                    for x in 0..w {
                        let (sx, sy) = (x as i64 - tx as i64, y as i64 - ty as i64);
                        let e = src.as_ref().try_get(sx, sy).unwrap_or(0);
                        prop_assert_eq!(d.get(x, y), e);
                        prop_assert_eq!(df.get(x, y), e as f32);
                    }
                }
            }
        }
    }
}
