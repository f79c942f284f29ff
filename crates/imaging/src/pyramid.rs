//! Gaussian pyramids: 2x down- and up-sampling with the 5-tap binomial
//! kernel `[1 4 6 4 1] / 16`, as OpenCV's `pyrDown` / `pyrUp` (Burt & Adelson
//! 1983, "The Laplacian pyramid as a compact image code").
//!
//! - [`pyr_down_into`]: `dst(x, y) = sum_{i,j} k_i k_j src(2x + i, 2y + j)`,
//!   `i, j in -2..=2`, `k = [1 4 6 4 1] / 16`, reflect-101 border, output
//!   `((w + 1) / 2, (h + 1) / 2)`. For `u8` the sum is exact in integers and
//!   rounded as `(s + 128) >> 8`, so the result equals `cv2.pyrDown` bit for bit.
//! - [`pyr_up_into`]: zero insertion then the same kernel times 4, output
//!   `(2w, 2h)`: even outputs `(s[i-1] + 6 s[i] + s[i+1]) / 8`, odd outputs
//!   `(s[i] + s[i+1]) / 2` per axis. Like `cv2.pyrUp`, the left/top border
//!   reflects (`s[-1] = s[1]`) and the right/bottom border replicates
//!   (`s[n] = s[n-1]`); `u8` rounds `(s + 32) >> 6`, equal to `cv2.pyrUp`.
//! - [`GaussianPyramid`]: N levels in reusable buffers.
//!
//! Rows are computed in parallel (rayon), one task per output row, so results
//! do not depend on the thread count.

use crate::error::{ImagingError, Result};
use crate::image::{Image, ImageMut, ImageRef};
use crate::pixel::Pixel;

/// Output size of [`pyr_down_into`] for a `w x h` input: `((w + 1) / 2, (h + 1) / 2)`.
pub fn pyr_down_size(width: usize, height: usize) -> (usize, usize) {
    (width.div_ceil(2), height.div_ceil(2))
}

/// A pixel type the pyramid kernels support (`u8` and `f32`).
///
/// `u8` accumulates in `u16` (exact, then rounded like OpenCV), `f32` in `f32`.
/// Sealed: the tap arithmetic lives in a crate-private supertrait, so it is
/// not part of the public API.
pub trait PyramidPixel: Pixel + Copy + sealed::PyramidTaps {}

impl PyramidPixel for u8 {}
impl PyramidPixel for f32 {}

mod sealed {
    /// The arithmetic of the 5-tap binomial kernel `[1 4 6 4 1]` per pixel type.
    pub trait PyramidTaps: Sized {
        /// Accumulator of the separable passes.
        type Acc: Copy + Default + Send + Sync + 'static;
        /// Widens a pixel to the accumulator.
        fn acc(self) -> Self::Acc;
        /// `a + b + 6c + 4(d + e)` style taps: `k0 * (a + e) + 4 (b + d) + 6 c`.
        fn taps5(a: Self::Acc, b: Self::Acc, c: Self::Acc, d: Self::Acc, e: Self::Acc)
        -> Self::Acc;
        /// `a + 6 b + c`.
        fn taps3(a: Self::Acc, b: Self::Acc, c: Self::Acc) -> Self::Acc;
        /// `4 (a + b)`.
        fn taps2(a: Self::Acc, b: Self::Acc) -> Self::Acc;
        /// Normalises a pyrDown sum (weight 256).
        fn down_out(s: Self::Acc) -> Self;
        /// Normalises a pyrUp sum (weight 64).
        fn up_out(s: Self::Acc) -> Self;
        /// One pyrDown row by a hand-vectorised kernel when this type and
        /// CPU have one (`tmp` holds at least `w + 6` accumulators); `false`
        /// leaves the row to the generic loop.
        #[inline(always)]
        fn down_row_simd(_rows: &[&[Self]; 5], _tmp: &mut [Self::Acc], _out: &mut [Self]) -> bool {
            false
        }
    }
}

impl sealed::PyramidTaps for u8 {
    type Acc = u16;
    #[inline(always)]
    fn acc(self) -> u16 {
        self as u16
    }
    #[inline(always)]
    fn taps5(a: u16, b: u16, c: u16, d: u16, e: u16) -> u16 {
        // Max 16 * 4080 = 65280: fits u16.
        a.wrapping_add(e)
            .wrapping_add(b.wrapping_add(d).wrapping_mul(4))
            .wrapping_add(c.wrapping_mul(6))
    }
    #[inline(always)]
    fn taps3(a: u16, b: u16, c: u16) -> u16 {
        a.wrapping_add(c).wrapping_add(b.wrapping_mul(6))
    }
    #[inline(always)]
    fn taps2(a: u16, b: u16) -> u16 {
        a.wrapping_add(b).wrapping_mul(4)
    }
    #[inline(always)]
    fn down_out(s: u16) -> u8 {
        ((s as u32 + 128) >> 8) as u8
    }
    #[inline(always)]
    fn up_out(s: u16) -> u8 {
        ((s as u32 + 32) >> 6) as u8
    }
    #[inline(always)]
    fn down_row_simd(rows: &[&[u8]; 5], tmp: &mut [u16], out: &mut [u8]) -> bool {
        #[cfg(target_arch = "x86_64")]
        if crate::simd::avx2() && rows[0].len() >= 64 {
            // SAFETY: the CPU supports AVX2 (checked just above).
            unsafe { down_avx2::down_row_u8(rows, tmp, out) };
            return true;
        }
        let _ = (rows, tmp, out);
        false
    }
}

/// The `u8` pyrDown row with AVX2, the generic loop's sums in another order.
///
/// The vertical pass splits each 32-byte load of the five source rows into
/// its even and odd columns for free (`u16` lanes: the low byte masked, the
/// high byte shifted down), so the horizontal pass with stride 2 needs no
/// shuffle: with `E[k]`, `O[k]` the vertical sums of columns `2k`, `2k + 1`,
/// `out[x] = E[x-1] + 4 O[x-1] + 6 E[x] + 4 O[x] + E[x+1]`, five unaligned
/// loads per 16 outputs. Every sum is the generic loop's exact integer
/// (vertical sums at most 4,080, horizontal at most 65,280 < 2^16), so the
/// output is identical.
#[cfg(target_arch = "x86_64")]
mod down_avx2 {
    use super::sealed::PyramidTaps;
    use std::arch::x86_64::*;

    /// `a + 4 (b + d) + 6 c + e` in `u16` lanes.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn taps5(a: __m256i, b: __m256i, c: __m256i, d: __m256i, e: __m256i) -> __m256i {
        let bd = _mm256_slli_epi16::<2>(_mm256_add_epi16(b, d));
        let c6 = _mm256_add_epi16(_mm256_slli_epi16::<2>(c), _mm256_slli_epi16::<1>(c));
        _mm256_add_epi16(_mm256_add_epi16(a, e), _mm256_add_epi16(bd, c6))
    }

    /// The scalar vertical sum of column `c` (reflect-101 into `0..w`).
    fn column(rows: &[&[u8]; 5], c: isize) -> u16 {
        let c = super::reflect101(c, rows[0].len());
        let t = |k: usize| rows[k][c] as u16;
        u8::taps5(t(0), t(1), t(2), t(3), t(4))
    }

    /// One output row (`rows[0].len() >= 64`, `tmp.len() >= w + 6`).
    #[target_feature(enable = "avx2")]
    pub(super) fn down_row_u8(rows: &[&[u8]; 5], tmp: &mut [u16], out: &mut [u8]) {
        let w = rows[0].len();
        let ne = w.div_ceil(2);
        assert!(w >= 64 && out.len() == ne && tmp.len() >= 2 * ne + 4);
        // `ev[k + 1] = E[k]` for k in -1..=ne, `od[k + 1] = O[k]` for k in -1..ne.
        let (ev, od) = tmp.split_at_mut(ne + 2);
        let (ev, od) = (&mut ev[..ne + 2], &mut od[..ne + 1]);
        let lo = _mm256_set1_epi16(0xFF);
        let mut x = 0;
        while x + 32 <= w {
            let ld = |k: usize| {
                let r = &rows[k][x..x + 32];
                // SAFETY: `r` holds 32 bytes.
                unsafe { _mm256_loadu_si256(r.as_ptr() as *const __m256i) }
            };
            let v = [ld(0), ld(1), ld(2), ld(3), ld(4)];
            let e = v.map(|v| _mm256_and_si256(v, lo));
            let o = v.map(|v| _mm256_srli_epi16::<8>(v));
            let (se, so) = (
                taps5(e[0], e[1], e[2], e[3], e[4]),
                taps5(o[0], o[1], o[2], o[3], o[4]),
            );
            let k = x / 2 + 1;
            let (de, dd) = (&mut ev[k..k + 16], &mut od[k..k + 16]);
            // SAFETY: `de` and `dd` hold 16 u16 each.
            unsafe {
                _mm256_storeu_si256(de.as_mut_ptr() as *mut __m256i, se);
                _mm256_storeu_si256(dd.as_mut_ptr() as *mut __m256i, so);
            }
            x += 32;
        }
        for c in x..w {
            let v = column(rows, c as isize);
            if c % 2 == 0 {
                ev[c / 2 + 1] = v;
            } else {
                od[c / 2 + 1] = v;
            }
        }
        // Border cells: columns -2, -1, 2 ne, and 2 ne - 1 when w is odd.
        ev[0] = column(rows, -2);
        od[0] = column(rows, -1);
        ev[ne + 1] = column(rows, 2 * ne as isize);
        od[ne] = column(rows, 2 * ne as isize - 1);
        let ld = |s: &[u16], k: usize| {
            let r = &s[k..k + 16];
            // SAFETY: `r` holds 16 u16.
            unsafe { _mm256_loadu_si256(r.as_ptr() as *const __m256i) }
        };
        let half = _mm256_set1_epi16(128);
        let row16 = |x: usize| {
            let s = taps5(
                ld(ev, x),
                ld(od, x),
                ld(ev, x + 1),
                ld(od, x + 1),
                ld(ev, x + 2),
            );
            // (s + 128) >> 8: s <= 65,280, so the add does not wrap.
            _mm256_srli_epi16::<8>(_mm256_add_epi16(s, half))
        };
        let mut x = 0;
        while x + 32 <= ne {
            let p = _mm256_packus_epi16(row16(x), row16(x + 16));
            let p = _mm256_permute4x64_epi64::<0b11_01_10_00>(p);
            let o = &mut out[x..x + 32];
            // SAFETY: `o` holds 32 bytes.
            unsafe { _mm256_storeu_si256(o.as_mut_ptr() as *mut __m256i, p) };
            x += 32;
        }
        for (x, o) in out.iter_mut().enumerate().skip(x) {
            *o = u8::down_out(u8::taps5(ev[x], od[x], ev[x + 1], od[x + 1], ev[x + 2]));
        }
    }
}

impl sealed::PyramidTaps for f32 {
    type Acc = f32;
    #[inline(always)]
    fn acc(self) -> f32 {
        self
    }
    #[inline(always)]
    fn taps5(a: f32, b: f32, c: f32, d: f32, e: f32) -> f32 {
        a + e + (b + d) * 4.0 + c * 6.0
    }
    #[inline(always)]
    fn taps3(a: f32, b: f32, c: f32) -> f32 {
        a + c + b * 6.0
    }
    #[inline(always)]
    fn taps2(a: f32, b: f32) -> f32 {
        (a + b) * 4.0
    }
    #[inline(always)]
    fn down_out(s: f32) -> f32 {
        s * (1.0 / 256.0)
    }
    #[inline(always)]
    fn up_out(s: f32) -> f32 {
        s * (1.0 / 64.0)
    }
}

/// Reflect-101 index for the pyramid (n >= 1).
#[inline]
fn reflect101(i: isize, n: usize) -> usize {
    crate::border::Border::Reflect101
        .index(i, n)
        .unwrap_or_default()
}

/// Halves `src` into `dst` (size [`pyr_down_size`]) with the 5x5 binomial
/// kernel and reflect-101 border, as `cv2.pyrDown` (exact for `u8`).
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `dst` is not `((w + 1) / 2, (h + 1) / 2)`.
pub fn pyr_down_into<P: PyramidPixel>(
    src: ImageRef<'_, P>,
    mut dst: ImageMut<'_, P>,
) -> Result<()> {
    let (w, h) = src.dims();
    dst.expect_dims(pyr_down_size(w, h), "pyr_down dst")?;
    let dw = dst.width();
    // Padded vertical-pass row: index i + 2 holds column i, i in -2..w+2.
    crate::filter::separable::for_each_pixel_row_pooled(
        dst.rb(),
        |tmp: &mut Vec<P::Acc>| crate::scratch::refill(tmp, w + 6, P::Acc::default()),
        |tmp, (y, out)| {
            let rows: [&[P]; 5] =
                std::array::from_fn(|k| src.row(reflect101(2 * y as isize + k as isize - 2, h)));
            if P::down_row_simd(&rows, tmp, &mut out[..dw]) {
                return;
            }
            #[cfg(target_arch = "x86_64")]
            if crate::simd::avx2() {
                // SAFETY: the CPU supports AVX2 (checked just above).
                unsafe { down_row_avx2(&rows, tmp, &mut out[..dw]) };
                return;
            }
            down_row(&rows, tmp, &mut out[..dw]);
        },
    );
    Ok(())
}

/// One pyrDown output row from its five source rows: vertical 5-tap pass
/// into `tmp` (padded by 2 each side, reflect-101), then horizontal 5-tap
/// with stride 2.
#[inline(always)]
fn down_row<P: PyramidPixel>(rows: &[&[P]; 5], tmp: &mut [P::Acc], out: &mut [P]) {
    let w = rows[0].len();
    let mid = &mut tmp[2..w + 2];
    for (i, t) in mid.iter_mut().enumerate() {
        *t = P::taps5(
            rows[0][i].acc(),
            rows[1][i].acc(),
            rows[2][i].acc(),
            rows[3][i].acc(),
            rows[4][i].acc(),
        );
    }
    for k in [-2isize, -1, w as isize, w as isize + 1] {
        tmp[(k + 2) as usize] = tmp[reflect101(k, w) + 2];
    }
    let tmp = &tmp[..];
    for (x, o) in out.iter_mut().enumerate() {
        let t = &tmp[2 * x..2 * x + 5];
        *o = P::down_out(P::taps5(t[0], t[1], t[2], t[3], t[4]));
    }
}

/// [`down_row`] compiled for AVX2 (integer results are identical; float
/// results too, as no fused multiply-add is enabled).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn down_row_avx2<P: PyramidPixel>(rows: &[&[P]; 5], tmp: &mut [P::Acc], out: &mut [P]) {
    down_row(rows, tmp, out)
}

/// Allocating [`pyr_down_into`].
///
/// # Errors
/// None in practice (the output size is always valid); kept for API uniformity.
pub fn pyr_down<P: PyramidPixel>(src: ImageRef<'_, P>) -> Result<Image<P>> {
    let (dw, dh) = pyr_down_size(src.width(), src.height());
    let mut dst = Image::new(dw, dh)?;
    pyr_down_into(src, dst.as_mut())?;
    Ok(dst)
}

/// Doubles `src` into `dst` (`2w x 2h`) as `cv2.pyrUp` (exact for `u8`):
/// zero insertion, then the binomial kernel times 4; left/top border
/// reflect-101, right/bottom border replicate (OpenCV's behaviour).
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `dst` is not `(2w, 2h)`.
pub fn pyr_up_into<P: PyramidPixel>(src: ImageRef<'_, P>, mut dst: ImageMut<'_, P>) -> Result<()> {
    let (w, h) = src.dims();
    dst.expect_dims((2 * w, 2 * h), "pyr_up dst")?;
    let up_index = |i: isize, n: usize| -> usize {
        if i < 0 {
            if n > 1 { 1 } else { 0 }
        } else {
            (i as usize).min(n - 1)
        }
    };
    crate::filter::separable::for_each_pixel_row_pooled(
        dst.rb(),
        |tmp: &mut Vec<P::Acc>| crate::scratch::refill(tmp, w + 2, P::Acc::default()),
        |tmp, (y, out)| {
            let sy = (y / 2) as isize;
            let mid = &mut tmp[1..w + 1];
            if y % 2 == 0 {
                let r0 = src.row(up_index(sy - 1, h));
                let r1 = src.row(sy as usize);
                let r2 = src.row(up_index(sy + 1, h));
                for (i, t) in mid.iter_mut().enumerate() {
                    *t = P::taps3(r0[i].acc(), r1[i].acc(), r2[i].acc());
                }
            } else {
                let r1 = src.row(sy as usize);
                let r2 = src.row(up_index(sy + 1, h));
                for (i, t) in mid.iter_mut().enumerate() {
                    *t = P::taps2(r1[i].acc(), r2[i].acc());
                }
            }
            tmp[0] = tmp[up_index(-1, w) + 1];
            tmp[w + 1] = tmp[w];
            let tmp = &tmp[..];
            for (x, o) in out.chunks_exact_mut(2).enumerate() {
                let t = &tmp[x..x + 3];
                o[0] = P::up_out(P::taps3(t[0], t[1], t[2]));
                o[1] = P::up_out(P::taps2(t[1], t[2]));
            }
        },
    );
    Ok(())
}

/// Allocating [`pyr_up_into`].
///
/// # Errors
/// [`ImagingError::TooLarge`] if `2w x 2h` overflows.
pub fn pyr_up<P: PyramidPixel>(src: ImageRef<'_, P>) -> Result<Image<P>> {
    let mut dst = Image::new(2 * src.width(), 2 * src.height())?;
    pyr_up_into(src, dst.as_mut())?;
    Ok(dst)
}

/// A Gaussian pyramid: level 0 is a copy of the input, level `k + 1` is
/// [`pyr_down`] of level `k`. Levels stop at `max_levels` or before a level
/// would have a side smaller than `min_size`.
///
/// Buffers are kept across [`GaussianPyramid::build`] calls: rebuilding for
/// frames of the same size allocates nothing (optical flow rebuilds one per frame).
///
/// # Example
/// ```
/// use imaging::{Image, pyramid::GaussianPyramid};
/// let img = Image::<f32>::filled(64, 48, 10.0)?;
/// let mut pyr = GaussianPyramid::<f32>::new();
/// pyr.build(img.as_ref(), 4, 8)?;
/// assert_eq!(pyr.len(), 3); // 64x48, 32x24, 16x12 (8x6 would be under 8)
/// assert_eq!(pyr.level(2).dims(), (16, 12));
/// assert_eq!(pyr.level(2).get(3, 3), 10.0);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct GaussianPyramid<P: PyramidPixel> {
    levels: Vec<Image<P>>,
    len: usize,
}

impl<P: PyramidPixel> GaussianPyramid<P> {
    /// An empty pyramid (no buffers yet).
    pub fn new() -> Self {
        GaussianPyramid {
            levels: Vec::new(),
            len: 0,
        }
    }

    /// Rebuilds the pyramid from `src`: at most `max_levels` levels (level 0
    /// included); a level is added only if both its sides are at least
    /// `min_size` (level 0 is always kept).
    ///
    /// # Errors
    /// [`ImagingError::InvalidParameter`] if `max_levels` is 0.
    pub fn build(
        &mut self,
        src: ImageRef<'_, P>,
        max_levels: usize,
        min_size: usize,
    ) -> Result<()> {
        if max_levels == 0 {
            return Err(ImagingError::param("max_levels", "must be at least 1"));
        }
        // Count the levels first (no allocation), then size and fill them.
        let mut n = 1;
        let (mut w, mut h) = src.dims();
        while n < max_levels {
            let (nw, nh) = pyr_down_size(w, h);
            if nw < min_size || nh < min_size || (nw, nh) == (w, h) {
                break;
            }
            (w, h) = (nw, nh);
            n += 1;
        }
        while self.levels.len() < n {
            self.levels.push(Image::new(1, 1)?);
        }
        let (w0, h0) = src.dims();
        self.levels[0].ensure_size(w0, h0)?;
        self.levels[0].as_mut().copy_from(src)?;
        for k in 1..n {
            let (lo, hi) = self.levels.split_at_mut(k);
            let (pw, ph) = pyr_down_size(lo[k - 1].width(), lo[k - 1].height());
            hi[0].ensure_size(pw, ph)?;
            pyr_down_into(lo[k - 1].as_ref(), hi[0].as_mut())?;
        }
        self.len = n;
        Ok(())
    }

    /// Number of levels built.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing has been built yet.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Level `k` (0 = full resolution). Panics if `k >= len()` (an indexing bug).
    pub fn level(&self, k: usize) -> &Image<P> {
        assert!(k < self.len, "pyramid level {k} of {}", self.len);
        &self.levels[k]
    }

    /// The built levels, finest first.
    pub fn levels(&self) -> &[Image<P>] {
        &self.levels[..self.len]
    }
}

/// Plain per-pixel implementations, the referees of the fast kernels.
#[cfg(any(test, feature = "reference"))]
pub mod reference {
    use super::*;

    /// `cv2.pyrDown` by the definition, in `i64` / `f64`.
    pub fn pyr_down_u8(src: ImageRef<'_, u8>) -> Image<u8> {
        let (w, h) = src.dims();
        let (dw, dh) = pyr_down_size(w, h);
        let k = [1i64, 4, 6, 4, 1];
        Image::from_fn(dw, dh, |x, y| {
            let mut s = 0i64;
            for (j, kj) in k.iter().enumerate() {
                let sy = reflect101(2 * y as isize + j as isize - 2, h);
                for (i, ki) in k.iter().enumerate() {
                    let sx = reflect101(2 * x as isize + i as isize - 2, w);
                    s += kj * ki * src.get(sx, sy) as i64;
                }
            }
            ((s + 128) >> 8) as u8
        })
        .unwrap_or_else(|_| unreachable!("non-empty"))
    }

    /// `cv2.pyrUp` by the definition (zero insertion + 5x5 kernel x 4).
    pub fn pyr_up_u8(src: ImageRef<'_, u8>) -> Image<u8> {
        let (w, h) = src.dims();
        let k = [1i64, 4, 6, 4, 1];
        // Upsampled (zero-inserted) value at position p of 2n samples, with
        // OpenCV's border: p < 0 mirrors (p -> -p), p >= 2n replicates the
        // last source sample at 2(n-1).
        let up = |p: isize, n: usize| -> Option<usize> {
            let p = if p < 0 { -p } else { p };
            let p = if p == 2 * n as isize {
                2 * (n as isize - 1)
            } else {
                p
            };
            if p % 2 == 0 && p < 2 * n as isize {
                Some((p / 2) as usize)
            } else {
                None
            }
        };
        Image::from_fn(2 * w, 2 * h, |x, y| {
            let mut s = 0i64;
            for (j, kj) in k.iter().enumerate() {
                let Some(sy) = up(y as isize + j as isize - 2, h) else {
                    continue;
                };
                for (i, ki) in k.iter().enumerate() {
                    if let Some(sx) = up(x as isize + i as isize - 2, w) {
                        s += kj * ki * src.get(sx, sy) as i64;
                    }
                }
            }
            ((s * 4 + 128) >> 8) as u8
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
    fn down_and_up_match_reference_on_odd_sizes_and_views_on_every_path() {
        for path in crate::simd::paths() {
            let _pinned = crate::simd::force(path);
            // Widths from 64 take the AVX2 kernel: even and odd, with
            // and without a tail after the 32-column steps.
            for &(w, h) in &[
                (1, 1),
                (1, 7),
                (7, 1),
                (2, 2),
                (5, 3),
                (13, 9),
                (64, 31),
                (65, 4),
                (127, 5),
                (130, 6),
            ] {
                let big = noise(w + 3, h + 2, (w * 31 + h) as u32);
                let v = big.view(Rect::new(2, 1, w, h)).unwrap();
                assert_eq!(
                    pyr_down(v).unwrap(),
                    reference::pyr_down_u8(v),
                    "{path:?} {w}x{h}"
                );
                assert_eq!(
                    pyr_up(v).unwrap(),
                    reference::pyr_up_u8(v),
                    "{path:?} {w}x{h}"
                );
                let vf = v.map(|p| p as f32);
                let df = pyr_down(vf.as_ref()).unwrap();
                let du = reference::pyr_down_u8(v);
                // Float sums are exact integers times 1/256: rounding agrees with u8 up to ties.
                for (a, b) in df.as_slice().iter().zip(du.as_slice()) {
                    assert!((a - *b as f32).abs() <= 0.5 + 1e-4);
                }
            }
        }
    }

    #[test]
    fn pyramid_reuses_buffers_and_stops_at_min_size() {
        let img = noise(40, 30, 3);
        let mut p = GaussianPyramid::<u8>::new();
        p.build(img.as_ref(), 10, 5).unwrap();
        let dims: Vec<_> = p.levels().iter().map(|l| l.dims()).collect();
        assert_eq!(
            dims,
            vec![(40, 30), (20, 15), (10, 8), (5, 4)][..3].to_vec()
        );
        let ptr = p.level(1).as_slice().as_ptr();
        p.build(img.as_ref(), 10, 5).unwrap();
        assert_eq!(p.level(1).as_slice().as_ptr(), ptr);
        assert_eq!(*p.level(1), pyr_down(img.as_ref()).unwrap());
        assert!(matches!(
            p.build(img.as_ref(), 0, 5),
            Err(ImagingError::InvalidParameter {
                name: "max_levels",
                ..
            })
        ));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn down_and_up_of_constant_is_constant(w in 1usize..140, h in 1usize..20, v in 0u8..=255) {
            let img = Image::filled(w, h, v).unwrap();
            prop_assert!(pyr_down(img.as_ref()).unwrap().as_slice().iter().all(|&p| p == v));
            prop_assert!(pyr_up(img.as_ref()).unwrap().as_slice().iter().all(|&p| p == v));
        }
    }
}
