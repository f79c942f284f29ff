//! Integral images (summed-area tables, Crow 1984; Viola & Jones 2001) of sums
//! and squared sums, for O(1) box sums, means and variances (fast NCC
//! template matching, box filters, Haar-like features).
//!
//! Layout as `cv2.integral`: for a `w x h` image the tables are
//! `(w + 1) x (h + 1)` with a zero first row and column,
//! `S(x, y) = sum_{x' < x, y' < y} I(x', y')`, so the box `[x0, x1) x [y0, y1)`
//! sums to `S(x1, y1) - S(x0, y1) - S(x1, y0) + S(x0, y0)`.
//!
//! `u8` sums are `u32` (OpenCV's default `CV_32S` depth) and squared sums
//! `f64` (OpenCV's default `CV_64F`; integers, exact below 2^53, i.e. for any
//! image under 1.3e11 pixels).
//! The `u32` table wraps modulo 2^32 on very large images, but box sums are
//! computed with wrapping arithmetic, so any box of at most 16,843,009 pixels
//! (whose true sum is below 2^32) is still exact. Float images use `f64` tables.

use crate::error::Result;
use crate::geometry::Rect;
use crate::image::{Image, ImageMut, ImageRef};

/// Sum table of a `u8` image into `sum` (`(w + 1) x (h + 1)`), as `cv2.integral(src)`.
///
/// Row `y + 1` is the running sum of source row `y` plus row `y` of the
/// table, written straight into the output (nothing allocated); with AVX2
/// the running sum takes 8 pixels a step (an in-register prefix sum).
///
/// # Errors
/// [`ImagingError::SizeMismatch`](crate::ImagingError::SizeMismatch) if `sum` is not `(w + 1, h + 1)`.
pub fn integral_into(src: ImageRef<'_, u8>, mut sum: ImageMut<'_, u32>) -> Result<()> {
    let (w, h) = src.dims();
    sum.expect_dims((w + 1, h + 1), "integral sum")?;
    #[cfg(target_arch = "x86_64")]
    let avx2 = crate::simd::avx2();
    let mut rows = sum.rows_mut();
    let Some(mut prev) = rows.next() else {
        return Ok(());
    };
    prev.fill(0);
    for (y, out) in rows.enumerate() {
        out[0] = 0;
        let (s, o, p) = (src.row(y), &mut out[1..], &prev[1..]);
        #[cfg(target_arch = "x86_64")]
        if avx2 {
            // SAFETY: `simd::avx2()` checked that the CPU has AVX2.
            unsafe { simd::sum_row(s, p, o) };
            prev = out;
            continue;
        }
        sum_row(s, p, o);
        prev = out;
    }
    Ok(())
}

/// `out[x] = prev[x] + sum_{x' <= x} s[x']` (wrapping), the portable loop.
fn sum_row(s: &[u8], prev: &[u32], out: &mut [u32]) {
    sum_row_from(0, s, prev, out);
}

/// [`sum_row`] with the running sum starting at `acc`.
fn sum_row_from(mut acc: u32, s: &[u8], prev: &[u32], out: &mut [u32]) {
    for ((o, &u), &p) in out.iter_mut().zip(s).zip(prev) {
        acc = acc.wrapping_add(u as u32);
        *o = acc.wrapping_add(p);
    }
}

/// `out[x] = prev[x] + sum_{x' <= x} s[x']^2`, the portable loop (`f64`
/// holds these integers exactly).
fn sq_row(s: &[u8], prev: &[f64], out: &mut [f64]) {
    sq_row_from(0.0, s, prev, out);
}

/// [`sq_row`] with the running sum starting at `acc`.
fn sq_row_from(mut acc: f64, s: &[u8], prev: &[f64], out: &mut [f64]) {
    for ((o, &u), &p) in out.iter_mut().zip(s).zip(prev) {
        acc += (u as i32 * u as i32) as f64;
        *o = acc + p;
    }
}

/// [`sum_row`] and [`sq_row`] in one pass over `s`.
fn both_row(s: &[u8], (ps, os): (&[u32], &mut [u32]), (pq, oq): (&[f64], &mut [f64])) {
    let (mut a, mut b) = (0u32, 0u32);
    let it = os.iter_mut().zip(oq.iter_mut()).zip(s).zip(ps).zip(pq);
    for ((((o, q), &u), &p), &r) in it {
        a = a.wrapping_add(u as u32);
        // Exact: the caller keeps rows under 33,025 pixels (sums below 2^31).
        b = b.wrapping_add(u as u32 * u as u32);
        *o = a.wrapping_add(p);
        *q = b as f64 + r;
    }
}

/// Sum and squared-sum tables of a `u8` image in one pass over it, as
/// `cv2.integral2(src, sdepth=CV_32S, sqdepth=CV_64F)`: the same tables
/// as [`integral_into`] and [`integral_sq_into`].
///
/// # Errors
/// As [`integral_into`], for either table.
pub fn integral2_into(
    src: ImageRef<'_, u8>,
    mut sum: ImageMut<'_, u32>,
    mut sq: ImageMut<'_, f64>,
) -> Result<()> {
    let (w, h) = src.dims();
    sum.expect_dims((w + 1, h + 1), "integral sum")?;
    sq.expect_dims((w + 1, h + 1), "integral sq")?;
    if w > (i32::MAX as usize) / (255 * 255) {
        integral_into(src, sum)?;
        return integral_sq_into(src, sq);
    }
    #[cfg(target_arch = "x86_64")]
    let avx2 = crate::simd::avx2();
    let (mut rs, mut rq) = (sum.rows_mut(), sq.rows_mut());
    let (Some(mut ps), Some(mut pq)) = (rs.next(), rq.next()) else {
        return Ok(());
    };
    ps.fill(0);
    pq.fill(0.0);
    for (y, (os, oq)) in rs.zip(rq).enumerate() {
        os[0] = 0;
        oq[0] = 0.0;
        let s = src.row(y);
        let a = (&ps[1..], &mut os[1..]);
        let b = (&pq[1..], &mut oq[1..]);
        #[cfg(target_arch = "x86_64")]
        if avx2 {
            // SAFETY: `simd::avx2()` checked that the CPU has AVX2.
            unsafe { simd::both_row(s, a, b) };
            (ps, pq) = (os, oq);
            continue;
        }
        both_row(s, a, b);
        (ps, pq) = (os, oq);
    }
    Ok(())
}

/// Squared-sum table of a `u8` image into `sq` (`(w + 1) x (h + 1)`), as the
/// `sqsum` output of `cv2.integral2` (`f64`, exact integers). With AVX2 the
/// running sum of squares is an integer prefix sum, 8 pixels a step, then
/// converted (exact: a row's sum of squares is below 2^31 for rows up to
/// 33,025 pixels; wider rows take the portable loop).
///
/// # Errors
/// As [`integral_into`].
pub fn integral_sq_into(src: ImageRef<'_, u8>, mut sq: ImageMut<'_, f64>) -> Result<()> {
    let (w, h) = src.dims();
    sq.expect_dims((w + 1, h + 1), "integral sq")?;
    #[cfg(target_arch = "x86_64")]
    let avx2 = crate::simd::avx2() && w <= (i32::MAX as usize) / (255 * 255);
    let mut rows = sq.rows_mut();
    let Some(mut prev) = rows.next() else {
        return Ok(());
    };
    prev.fill(0.0);
    for (y, out) in rows.enumerate() {
        out[0] = 0.0;
        let (s, o, p) = (src.row(y), &mut out[1..], &prev[1..]);
        #[cfg(target_arch = "x86_64")]
        if avx2 {
            // SAFETY: `simd::avx2()` checked that the CPU has AVX2.
            unsafe { simd::sq_row(s, p, o) };
            prev = out;
            continue;
        }
        sq_row(s, p, o);
        prev = out;
    }
    Ok(())
}

/// AVX2 rows of the tables, 16 pixels a step: the running sum as an
/// in-register prefix sum plus the carry of the previous steps, plus the
/// row above. The carry advances by the block total (one add per step on
/// the loop-carried chain; the prefix sums of successive blocks are
/// independent). Pixel sums run in `u16` lanes ([`sum16`]: a block of 16
/// sums to at most 4,080), squares as pair sums of `vpmaddwd` ([`sq16`]),
/// each one prefix per 16 pixels where `u32` lanes took two; measured on a
/// 640x480 table (`cargo xtask compare --kernels-only integral`): sums
/// 0.148 -> 0.115 ms, sums and squares 0.360 -> 0.291 ms. Integer sums are
/// exact, so the results equal the portable loops'.
#[cfg(target_arch = "x86_64")]
mod simd {
    use std::arch::x86_64::*;

    /// Inclusive prefix sum of 8 `i32` lanes.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn prefix8(v: __m256i) -> __m256i {
        let v = _mm256_add_epi32(v, _mm256_slli_si256::<4>(v));
        let v = _mm256_add_epi32(v, _mm256_slli_si256::<8>(v));
        // Lane 1 += last element of lane 0.
        let low = _mm256_permute2x128_si256::<0x08>(v, v);
        _mm256_add_epi32(v, _mm256_shuffle_epi32::<0xFF>(low))
    }

    /// Stores `v + prev[x..x + 8]` to `out[x..x + 8]`.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn store_sum(v: __m256i, prev: &[u32], out: &mut [u32], x: usize) {
        let (p, o) = (&prev[x..x + 8], &mut out[x..x + 8]);
        // SAFETY: `p` and `o` hold 8 u32 each (sliced just above).
        unsafe {
            let u = _mm256_loadu_si256(p.as_ptr() as *const __m256i);
            _mm256_storeu_si256(o.as_mut_ptr() as *mut __m256i, _mm256_add_epi32(v, u));
        }
    }

    /// Pixels `x..x + 16` of `s` as 16 `u16` lanes (`x + 16 <= s.len()`).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn pixels16(s: &[u8], x: usize) -> __m256i {
        let b = &s[x..x + 16];
        // SAFETY: `b` holds 16 bytes.
        _mm256_cvtepu8_epi16(unsafe { _mm_loadu_si128(b.as_ptr() as *const __m128i) })
    }

    /// Running sums of pixels `x..x + 16` of `s` plus `carry` (broadcast),
    /// as two vectors of 8 `u32` lanes; advances `carry` by the block's
    /// total. The prefix runs in `u16` lanes, three in-lane shifts and adds
    /// (each 128-bit lane sums its own 8 pixels, at most 2,040), then the
    /// first lane's total is added to the second lane's `u32` sums.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn sum16(s: &[u8], x: usize, carry: &mut __m256i) -> (__m256i, __m256i, __m256i) {
        let w0 = pixels16(s, x);
        let w = _mm256_add_epi16(w0, _mm256_slli_si256::<2>(w0));
        let w = _mm256_add_epi16(w, _mm256_slli_si256::<4>(w));
        let w = _mm256_add_epi16(w, _mm256_slli_si256::<8>(w));
        let lo = _mm256_cvtepu16_epi32(_mm256_castsi256_si128(w));
        let hi = _mm256_cvtepu16_epi32(_mm256_extracti128_si256::<1>(w));
        // Broadcast of the last lane of `v`: its upper half, then its top dword.
        let last =
            |v: __m256i| _mm256_shuffle_epi32::<0xFF>(_mm256_permute2x128_si256::<0x11>(v, v));
        let a = _mm256_add_epi32(lo, *carry);
        let b = _mm256_add_epi32(hi, _mm256_add_epi32(*carry, last(lo)));
        *carry = last(b);
        (a, b, w0)
    }

    /// Running sums of squares of 16 pixels (`w0`, `u16` lanes, as
    /// [`sum16`] returns them) plus `carry`; advances `carry`. One 8-lane
    /// prefix instead of two: `vpmaddwd` sums the squares of each pair of
    /// pixels `2k, 2k + 1` (at most 130,050, exact in `i32`), whose prefix
    /// is the running sum through pixel `2k + 1`; minus pixel `2k + 1`'s
    /// square it is the running sum through pixel `2k`. Returned interleaved
    /// as `vpunpck{l,h}dq` leave them: pixels 0-3 | 8-11 and 4-7 | 12-15
    /// (for [`store_sq16`]).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn sq16(w0: __m256i, carry: &mut __m256i) -> (__m256i, __m256i) {
        let pairs = _mm256_madd_epi16(w0, w0);
        // The high `u16` of each dword of the squares: the odd pixel's.
        let odd = _mm256_srli_epi32::<16>(_mm256_mullo_epi16(w0, w0));
        let p = prefix8(pairs);
        let c = *carry;
        *carry = _mm256_add_epi32(c, _mm256_permutevar8x32_epi32(p, _mm256_set1_epi32(7)));
        let po = _mm256_add_epi32(p, c);
        let pe = _mm256_sub_epi32(po, odd);
        (_mm256_unpacklo_epi32(pe, po), _mm256_unpackhi_epi32(pe, po))
    }

    /// Stores [`sq16`]'s sums as `f64` plus `prev[x..x + 16]` to `out[x..x + 16]`.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn store_sq16(lo: __m256i, hi: __m256i, prev: &[f64], out: &mut [f64], x: usize) {
        let q = [
            _mm256_cvtepi32_pd(_mm256_castsi256_si128(lo)),
            _mm256_cvtepi32_pd(_mm256_castsi256_si128(hi)),
            _mm256_cvtepi32_pd(_mm256_extracti128_si256::<1>(lo)),
            _mm256_cvtepi32_pd(_mm256_extracti128_si256::<1>(hi)),
        ];
        let (p, o) = (&prev[x..x + 16], &mut out[x..x + 16]);
        for (k, q) in q.into_iter().enumerate() {
            // SAFETY: `p` and `o` hold 16 f64 each (sliced just above).
            unsafe {
                let u = _mm256_loadu_pd(p.as_ptr().add(4 * k));
                _mm256_storeu_pd(o.as_mut_ptr().add(4 * k), _mm256_add_pd(q, u));
            }
        }
    }

    /// [`super::sum_row`] with AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) fn sum_row(s: &[u8], prev: &[u32], out: &mut [u32]) {
        let n = out.len();
        let mut carry = _mm256_setzero_si256();
        let mut x = 0;
        while x + 16 <= n {
            let (a, b, _) = sum16(s, x, &mut carry);
            store_sum(a, prev, out, x);
            store_sum(b, prev, out, x + 8);
            x += 16;
        }
        let acc = _mm256_cvtsi256_si32(carry) as u32;
        super::sum_row_from(acc, &s[x..n], &prev[x..], &mut out[x..]);
    }

    /// [`super::sq_row`] with AVX2 (row sums of squares below 2^31: the caller checks the width).
    #[target_feature(enable = "avx2")]
    pub(super) fn sq_row(s: &[u8], prev: &[f64], out: &mut [f64]) {
        let n = out.len();
        let mut carry = _mm256_setzero_si256();
        let mut x = 0;
        while x + 16 <= n {
            let (lo, hi) = sq16(pixels16(s, x), &mut carry);
            store_sq16(lo, hi, prev, out, x);
            x += 16;
        }
        let acc = _mm256_cvtsi256_si32(carry) as f64;
        super::sq_row_from(acc, &s[x..n], &prev[x..], &mut out[x..]);
    }

    /// [`super::both_row`] with AVX2 (width checked as for [`sq_row`]).
    #[target_feature(enable = "avx2")]
    pub(super) fn both_row(
        s: &[u8],
        (ps, os): (&[u32], &mut [u32]),
        (pq, oq): (&[f64], &mut [f64]),
    ) {
        let n = os.len();
        let (mut cs, mut cq) = (_mm256_setzero_si256(), _mm256_setzero_si256());
        let mut x = 0;
        while x + 16 <= n {
            let (a, b, w) = sum16(s, x, &mut cs);
            let (lo, hi) = sq16(w, &mut cq);
            store_sum(a, ps, os, x);
            store_sum(b, ps, os, x + 8);
            store_sq16(lo, hi, pq, oq, x);
            x += 16;
        }
        let acc = _mm256_cvtsi256_si32(cs) as u32;
        super::sum_row_from(acc, &s[x..n], &ps[x..], &mut os[x..]);
        let acc = _mm256_cvtsi256_si32(cq) as f64;
        super::sq_row_from(acc, &s[x..n], &pq[x..], &mut oq[x..]);
    }
}

/// Sum and squared-sum tables of an `f32` image, accumulated in `f64`.
///
/// # Errors
/// As [`integral_into`].
pub fn integral_f64_into(
    src: ImageRef<'_, f32>,
    mut sum: ImageMut<'_, f64>,
    mut sq: ImageMut<'_, f64>,
) -> Result<()> {
    let (w, h) = src.dims();
    sum.expect_dims((w + 1, h + 1), "integral sum")?;
    sq.expect_dims((w + 1, h + 1), "integral sq")?;
    sum.row_mut(0).fill(0.0);
    sq.row_mut(0).fill(0.0);
    let mut prev_s = vec![0f64; w + 1];
    let mut prev_q = vec![0f64; w + 1];
    for y in 0..h {
        let (mut a, mut b) = (0f64, 0f64);
        let os = sum.row_mut(y + 1);
        os[0] = 0.0;
        for ((o, &p), &u) in os[1..].iter_mut().zip(src.row(y)).zip(&prev_s[1..]) {
            a += p as f64;
            *o = a + u;
        }
        prev_s.copy_from_slice(os);
        let oq = sq.row_mut(y + 1);
        oq[0] = 0.0;
        for ((o, &p), &u) in oq[1..].iter_mut().zip(src.row(y)).zip(&prev_q[1..]) {
            b += p as f64 * p as f64;
            *o = b + u;
        }
        prev_q.copy_from_slice(oq);
    }
    Ok(())
}

/// Allocating [`integral_into`].
///
/// # Errors
/// [`ImagingError::TooLarge`](crate::ImagingError::TooLarge) if `(w + 1)(h + 1)` overflows.
pub fn integral(src: ImageRef<'_, u8>) -> Result<Image<u32>> {
    let mut sum = Image::new(src.width() + 1, src.height() + 1)?;
    integral_into(src, sum.as_mut())?;
    Ok(sum)
}

/// Sum and squared-sum integral images of a `u8` image with O(1) box queries.
/// Buffers are reused across [`IntegralImage::compute`] calls of one size.
///
/// # Example
/// ```
/// use imaging::{Image, Rect, integral::IntegralImage};
/// let img = Image::<u8>::from_fn(4, 3, |x, y| (x + 4 * y) as u8)?;
/// let mut ii = IntegralImage::new();
/// ii.compute(img.as_ref())?;
/// // Box x 1..3, y 1..3: 5 + 6 + 9 + 10 = 30.
/// assert_eq!(ii.box_sum(Rect::new(1, 1, 2, 2)), Some(30));
/// assert_eq!(ii.box_mean(Rect::new(1, 1, 2, 2)), Some(7.5));
/// assert_eq!(ii.box_variance(Rect::new(1, 1, 2, 2)), Some(4.25));
/// # Ok::<(), imaging::ImagingError>(())
/// ```
#[derive(Debug, Clone)]
pub struct IntegralImage {
    sum: Image<u32>,
    sq: Image<f64>,
}

impl Default for IntegralImage {
    fn default() -> Self {
        Self::new()
    }
}

impl IntegralImage {
    /// Empty tables (for a 0x0 image: every box query returns `None`).
    pub fn new() -> Self {
        let sum = Image::<u32>::filled(1, 1, 0).unwrap_or_else(|_| unreachable!("1x1"));
        let sq = Image::<f64>::zeros_like(sum.as_ref());
        IntegralImage { sum, sq }
    }

    /// Computes both tables for `src`, reusing buffers when the size is unchanged.
    ///
    /// # Errors
    /// [`ImagingError::TooLarge`](crate::ImagingError::TooLarge) if `(w + 1)(h + 1)` overflows.
    pub fn compute(&mut self, src: ImageRef<'_, u8>) -> Result<()> {
        let (w, h) = (src.width() + 1, src.height() + 1);
        self.sum.ensure_size(w, h)?;
        self.sq.ensure_size(w, h)?;
        integral2_into(src, self.sum.as_mut(), self.sq.as_mut())
    }

    /// The sum table (`(w + 1) x (h + 1)`).
    pub fn sum_table(&self) -> &Image<u32> {
        &self.sum
    }

    /// The squared-sum table (`(w + 1) x (h + 1)`).
    pub fn sq_table(&self) -> &Image<f64> {
        &self.sq
    }

    #[inline]
    fn corners(&self, r: Rect) -> Option<(usize, usize, usize, usize)> {
        let (x1, y1) = (r.x.checked_add(r.width)?, r.y.checked_add(r.height)?);
        (r.width > 0 && r.height > 0 && x1 < self.sum.width() && y1 < self.sum.height())
            .then_some((r.x, r.y, x1, y1))
    }

    /// Sum of the pixels in `rect`, or `None` if `rect` is empty or leaves the image.
    #[inline]
    pub fn box_sum(&self, rect: Rect) -> Option<u64> {
        let (x0, y0, x1, y1) = self.corners(rect)?;
        let s = &self.sum;
        let v = s
            .get(x1, y1)
            .wrapping_sub(s.get(x0, y1))
            .wrapping_sub(s.get(x1, y0))
            .wrapping_add(s.get(x0, y0));
        Some(v as u64)
    }

    /// Sum of squared pixels in `rect`, or `None` as [`IntegralImage::box_sum`].
    #[inline]
    pub fn box_sq_sum(&self, rect: Rect) -> Option<u64> {
        let (x0, y0, x1, y1) = self.corners(rect)?;
        let s = &self.sq;
        Some((s.get(x1, y1) + s.get(x0, y0) - s.get(x0, y1) - s.get(x1, y0)) as u64)
    }

    /// Mean of the pixels in `rect`.
    #[inline]
    pub fn box_mean(&self, rect: Rect) -> Option<f64> {
        Some(self.box_sum(rect)? as f64 / rect.area() as f64)
    }

    /// Population variance `E[I^2] - E[I]^2` of the pixels in `rect`,
    /// computed exactly in integers as `(n sum(I^2) - sum(I)^2) / n^2`.
    #[inline]
    pub fn box_variance(&self, rect: Rect) -> Option<f64> {
        let s = self.box_sum(rect)? as u128;
        let q = self.box_sq_sum(rect)? as u128;
        let n = rect.area() as u128;
        Some((n * q - s * s) as f64 / (n * n) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn img(w: usize, h: usize, seed: u32) -> Image<u8> {
        crate::test_util::noise_u8(w, h, seed)
    }

    #[test]
    fn hand_table_and_f64_agree() {
        let a = Image::<u8>::from_vec(2, 2, vec![1, 2, 3, 4]).unwrap();
        assert_eq!(
            integral(a.as_ref()).unwrap().as_slice(),
            &[0, 0, 0, 0, 1, 3, 0, 4, 10]
        );
        let f = a.map(|p| p as f32);
        let mut s = Image::<f64>::new(3, 3).unwrap();
        let mut q = Image::<f64>::new(3, 3).unwrap();
        integral_f64_into(f.as_ref(), s.as_mut(), q.as_mut()).unwrap();
        assert_eq!(s.as_slice(), &[0., 0., 0., 0., 1., 3., 0., 4., 10.]);
        assert_eq!(q.get(2, 2), 30.0);
        let mut bad = Image::<u32>::new(2, 3).unwrap();
        assert!(matches!(
            integral_into(a.as_ref(), bad.as_mut()),
            Err(crate::ImagingError::SizeMismatch { .. })
        ));
        let mut ii = IntegralImage::new();
        assert_eq!(ii.box_sum(Rect::new(0, 0, 1, 1)), None);
        ii.compute(a.as_ref()).unwrap();
        assert_eq!(ii.box_sum(Rect::new(0, 0, 2, 2)), Some(10));
        assert_eq!(ii.box_sum(Rect::new(1, 0, 2, 1)), None);
    }

    #[test]
    fn every_path_equals_brute_force_on_views() {
        // Noise, and white (the largest block sums the u16 prefix holds).
        for big in [img(47, 13, 77), Image::<u8>::filled(47, 13, 255).unwrap()] {
            for &(x0, w, h) in &[
                (0, 1, 1),
                (2, 7, 3),
                (1, 8, 5),
                (3, 9, 13 - 1),
                (0, 47, 13),
                (5, 33, 2),
            ] {
                let v = big.view(Rect::new(x0, 0, w, h)).unwrap();
                let want_s = Image::<u32>::from_fn(w + 1, h + 1, |x, y| {
                    (0..y)
                        .flat_map(|j| (0..x).map(move |i| (i, j)))
                        .map(|(i, j)| v.get(i, j) as u32)
                        .sum()
                })
                .unwrap();
                let want_q = Image::<f64>::from_fn(w + 1, h + 1, |x, y| {
                    (0..y)
                        .flat_map(|j| (0..x).map(move |i| (i, j)))
                        .map(|(i, j)| (v.get(i, j) as f64).powi(2))
                        .sum()
                })
                .unwrap();
                for portable in [false, true] {
                    let go = || {
                        let mut s = Image::<u32>::new(w + 1, h + 1).unwrap();
                        let mut q = Image::<f64>::new(w + 1, h + 1).unwrap();
                        s.fill(9);
                        q.fill(9.0);
                        integral_into(v, s.as_mut()).unwrap();
                        integral_sq_into(v, q.as_mut()).unwrap();
                        let mut s2 = Image::<u32>::new(w + 1, h + 1).unwrap();
                        let mut q2 = Image::<f64>::new(w + 1, h + 1).unwrap();
                        s2.fill(7);
                        q2.fill(7.0);
                        integral2_into(v, s2.as_mut(), q2.as_mut()).unwrap();
                        assert_eq!((&s, &q), (&s2, &q2), "integral2 {w}x{h}");
                        (s, q)
                    };
                    let (s, q) = if portable {
                        crate::simd::with_portable(go)
                    } else {
                        go()
                    };
                    assert_eq!(s, want_s, "{w}x{h} portable={portable}");
                    assert_eq!(q, want_q, "{w}x{h} portable={portable}");
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn box_queries_equal_brute_force(w in 1usize..15, h in 1usize..15, seed in 0u32..1000,
                                          a in 0usize..15, b in 0usize..15, c in 1usize..15, d in 1usize..15) {
            let im = img(w, h, seed);
            let mut ii = IntegralImage::new();
            ii.compute(im.as_ref()).unwrap();
            let (x, y) = (a % w, b % h);
            let r = Rect::new(x, y, 1 + (c - 1) % (w - x), 1 + (d - 1) % (h - y));
            let mut s = 0u64;
            let mut q = 0u64;
            for yy in r.y..r.y + r.height {
                for xx in r.x..r.x + r.width {
                    let p = im.get(xx, yy) as u64;
                    s += p;
                    q += p * p;
                }
            }
            prop_assert_eq!(ii.box_sum(r), Some(s));
            prop_assert_eq!(ii.box_sq_sum(r), Some(q));
            let n = r.area() as f64;
            let var = q as f64 / n - (s as f64 / n).powi(2);
            prop_assert!((ii.box_variance(r).unwrap() - var).abs() < 1e-6);
        }
    }
}
