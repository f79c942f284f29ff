//! Separable 2-D correlation `dst(x, y) = sum_j sum_i ky[j] kx[i] src(x + i - rx, y + j - ry)`
//! (anchor at the kernel centre, as OpenCV's `sepFilter2D`), with explicit
//! [`Border`] handling.
//!
//! Each output row is computed by one task: the vertical pass first, over the
//! `2 ry + 1` source rows (border rows mapped with [`Border::index`]), into a
//! row buffer padded by `rx` pixels on each side; the padding is filled from
//! the interior by the same border rule (the vertical pass is linear and
//! column-wise, so this equals filtering the border-extended image); then the
//! horizontal pass runs over the padded buffer. Both passes are
//! multiply-accumulate loops over whole rows that the compiler vectorises
//! (with an AVX2 build selected at run time on x86-64), except the 8-bit
//! fixed-point horizontal pass, whose AVX2 build is written out in 16-bit
//! lanes (`avx2_fixed`: exact, so its results equal the plain loop's).

use crate::border::Border;
use crate::error::{ImagingError, Result};
use crate::image::{Image, ImageMut, ImageRef};
use crate::pixel::{Pixel, channels, channels_mut};
use rayon::prelude::*;

/// Images with at least this many pixels are processed with rayon.
pub(crate) const PAR_MIN_PIXELS: usize = 1 << 15;

use crate::scratch::{RowList, refill};
pub(crate) use crate::simd::dispatch_avx2;

/// Calls `f(scratch, (y, row))` for every row of `dst`: in parallel (rows
/// in chunks of at least 4 and of at least a quarter of each thread's share,
/// one `init()` scratch per rayon task; finer splits measured slower on
/// kernels of a few tens of microseconds, pyrDown 0.057 -> 0.038 ms on two
/// threads for 640x480) when the
/// image is large and the pool has more than one thread, else sequentially
/// with one scratch. Each row is written by one call, so the result does not
/// depend on the thread count. The one row driver of the crate.
pub(crate) fn for_each_pixel_row<P: Pixel, S>(
    mut dst: ImageMut<'_, P>,
    init: impl Fn() -> S + Sync + Send,
    f: impl Fn(&mut S, (usize, &mut [P])) + Sync + Send,
) {
    if dst.width() * dst.height() >= PAR_MIN_PIXELS && rayon::current_num_threads() > 1 {
        let min = (dst.height() / (4 * rayon::current_num_threads())).max(4);
        dst.par_rows_mut().with_min_len(min).for_each_init(init, f);
    } else {
        let mut s = init();
        for (y, row) in dst.rows_mut().enumerate() {
            f(&mut s, (y, row));
        }
    }
}

/// [`for_each_pixel_row`] with each row as channels: `f(scratch, y, row)`.
pub(crate) fn for_each_row<D: Pixel, S>(
    dst: ImageMut<'_, D>,
    init: impl Fn() -> S + Sync + Send,
    f: impl Fn(&mut S, usize, &mut [D::Channel]) + Sync + Send,
) {
    for_each_pixel_row(dst, init, |s, (y, row)| f(s, y, channels_mut(row)));
}

/// [`for_each_pixel_row`] with per-task scratch leased from the calling
/// thread's [`crate::scratch::Spares`] rather than made afresh: `fit` sizes
/// it for this call (no allocation once its capacity suffices), so a
/// streaming caller allocates nothing per frame in steady state, whichever
/// workers run the tasks.
pub(crate) fn for_each_pixel_row_pooled<P: Pixel, S: Default + Send + 'static>(
    dst: ImageMut<'_, P>,
    fit: impl Fn(&mut S) + Sync + Send,
    f: impl Fn(&mut S, (usize, &mut [P])) + Sync + Send,
) {
    let mut spares = crate::scratch::Pooled::<crate::scratch::Spares<S>>::take();
    spares.stock(rayon::current_num_threads().max(1), &fit);
    let spares = &*spares;
    for_each_pixel_row(
        dst,
        || {
            let mut s = spares.lease();
            fit(&mut s);
            s
        },
        |s, row| f(s, row),
    );
}

/// [`for_each_pixel_row_pooled`] with each row as channels.
pub(crate) fn for_each_row_pooled<D: Pixel, S: Default + Send + 'static>(
    dst: ImageMut<'_, D>,
    fit: impl Fn(&mut S) + Sync + Send,
    f: impl Fn(&mut S, usize, &mut [D::Channel]) + Sync + Send,
) {
    for_each_pixel_row_pooled(dst, fit, |s, (y, row)| f(s, y, channels_mut(row)));
}

/// The source rows `y - r ..= y + r` (as channel slices), `None` where the
/// border is [`Border::Zero`] outside.
#[inline]
pub(crate) fn gather_rows<'a, P: Pixel>(
    src: ImageRef<'a, P>,
    y: usize,
    r: usize,
    border: Border,
    out: &mut Vec<Option<&'a [P::Channel]>>,
) {
    out.clear();
    for j in 0..2 * r + 1 {
        let yy = y as isize + j as isize - r as isize;
        out.push(border.index(yy, src.height()).map(|i| channels(src.row(i))));
    }
}

/// Fills the `rx`-pixel padding of `buf` (length `(w + 2 rx) cn`, interior at
/// `rx cn`) from the interior by the border rule. Always inlined: the row
/// kernels call it once per row from inside their AVX2 builds.
#[inline(always)]
pub(crate) fn fill_padding<B: Copy + Default>(
    buf: &mut [B],
    w: usize,
    cn: usize,
    rx: usize,
    border: Border,
) {
    for p in 0..rx {
        let left = p as isize - rx as isize;
        let right = (w + p) as isize;
        for (x, dpos) in [(left, p), (right, rx + w + p)] {
            match border.index(x, w) {
                Some(s) => buf.copy_within((rx + s) * cn..(rx + s + 1) * cn, dpos * cn),
                None => buf[dpos * cn..(dpos + 1) * cn].fill(B::default()),
            }
        }
    }
}

/// Copies a channel row into a padded buffer and fills its padding.
#[inline]
pub(crate) fn pad_row<T: Copy + Default>(
    row: &[T],
    buf: &mut [T],
    cn: usize,
    rx: usize,
    border: Border,
) {
    let w = row.len() / cn;
    buf[rx * cn..(rx + w) * cn].copy_from_slice(row);
    fill_padding(buf, w, cn, rx, border);
}

fn check_kernel<T>(k: &[T], name: &'static str) -> Result<usize> {
    if k.len().is_multiple_of(2) {
        return Err(ImagingError::param(name, "kernel length must be odd"));
    }
    Ok(k.len() / 2)
}

// ------------------------------------------------ multiply-accumulate core

/// Wrapping arithmetic for integer accumulators, plain for `f32`.
pub(crate) trait Mac: Copy + Default {
    fn wadd(self, o: Self) -> Self;
    fn wmul(self, o: Self) -> Self;
}
macro_rules! mac_int {
    ($($t:ty),*) => {$(
        impl Mac for $t {
            #[inline(always)]
            fn wadd(self, o: Self) -> Self { self.wrapping_add(o) }
            #[inline(always)]
            fn wmul(self, o: Self) -> Self { self.wrapping_mul(o) }
        }
    )*};
}
mac_int!(u16, u32, i16, i32);
impl Mac for f32 {
    #[inline(always)]
    fn wadd(self, o: Self) -> Self {
        self + o
    }
    #[inline(always)]
    fn wmul(self, o: Self) -> Self {
        self * o
    }
}

/// `acc[i] += sum_t k_t s_t[i]` over the taps yielded by `taps`, four taps per
/// pass over the row so the accumulator makes few round trips to memory.
/// `acc` is cleared first.
#[inline(always)]
pub(crate) fn mac_row<'s, S: Copy + 's, A: Mac>(
    acc: &mut [A],
    taps: impl Iterator<Item = (&'s [S], A)>,
    conv: impl Fn(S) -> A + Copy,
) {
    let n = acc.len();
    let mut taps = taps.peekable();
    let mut first = true;
    // One loop per (group size, first pass) pair, so each is a plain
    // vectorisable loop without a branch inside.
    macro_rules! pass {
        ($first:expr, $($s:ident $k:ident),+) => {{
            $(let $s = &$s[..n];)+
            if $first {
                for i in 0..n {
                    acc[i] = A::default()$(.wadd($k.wmul(conv($s[i]))))+;
                }
            } else {
                for i in 0..n {
                    acc[i] = acc[i]$(.wadd($k.wmul(conv($s[i]))))+;
                }
            }
        }};
    }
    while taps.peek().is_some() {
        let mut g: [(&[S], A); 4] = [(&[], A::default()); 4];
        let mut c = 0;
        while c < 4 {
            match taps.next() {
                Some(t) => {
                    g[c] = t;
                    c += 1;
                }
                None => break,
            }
        }
        let [(s0, k0), (s1, k1), (s2, k2), (s3, k3)] = g;
        match c {
            4 => pass!(first, s0 k0, s1 k1, s2 k2, s3 k3),
            3 => pass!(first, s0 k0, s1 k1, s2 k2),
            2 => pass!(first, s0 k0, s1 k1),
            _ => pass!(first, s0 k0),
        }
        first = false;
    }
    if first {
        acc.fill(A::default());
    }
}

#[inline(always)]
fn vert_taps<'s, S, A: Copy>(
    rows: &'s [Option<&'s [S]>],
    k: &'s [A],
) -> impl Iterator<Item = (&'s [S], A)> + 's {
    rows.iter().zip(k).filter_map(|(r, &k)| r.map(|r| (r, k)))
}

#[inline(always)]
fn horiz_taps<'s, S, A: Copy>(
    buf: &'s [S],
    k: &'s [A],
    cn: usize,
    n: usize,
) -> impl Iterator<Item = (&'s [S], A)> + 's {
    k.iter()
        .enumerate()
        .map(move |(t, &k)| (&buf[t * cn..t * cn + n], k))
}

// ---------------------------------------------------------------- f32 passes

#[inline(always)]
fn vert_f32_impl(rows: &[Option<&[f32]>], k: &[f32], out: &mut [f32]) {
    mac_row(out, vert_taps(rows, k), |v| v);
}
dispatch_avx2!(fn vert_f32(rows: &[Option<&[f32]>], k: &[f32], out: &mut [f32]) => vert_f32_impl);

#[inline(always)]
fn horiz_f32_impl(buf: &[f32], k: &[f32], cn: usize, out: &mut [f32]) {
    let n = out.len();
    mac_row(out, horiz_taps(buf, k, cn, n), |v| v);
}
dispatch_avx2!(fn horiz_f32(buf: &[f32], k: &[f32], cn: usize, out: &mut [f32]) => horiz_f32_impl);

/// Separable correlation of a float image (any channel count, channels
/// filtered independently): `dst = sum ky[j] kx[i] src(x+i-rx, y+j-ry)` with
/// `rx = kx.len()/2`, `ry = ky.len()/2`, in `f32` (vertical pass first).
/// Output has the size of `src`.
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `dst` differs in size,
/// [`ImagingError::InvalidParameter`] if a kernel has even length.
///
/// # Example
/// ```
/// use imaging::{Border, Image, filter::sep_filter};
/// let img = Image::<f32>::from_fn(5, 4, |x, _| x as f32)?;
/// let out = sep_filter(img.as_ref(), &[0.25, 0.5, 0.25], &[1.0], Border::Reflect101)?;
/// assert_eq!(out.row(0), &[0.5, 1.0, 2.0, 3.0, 3.5]);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn sep_filter_into<P: Pixel<Channel = f32>>(
    src: ImageRef<'_, P>,
    dst: ImageMut<'_, P>,
    kx: &[f32],
    ky: &[f32],
    border: Border,
) -> Result<()> {
    dst.expect_dims(src.dims(), "sep_filter destination")?;
    let rx = check_kernel(kx, "kx")?;
    let ry = check_kernel(ky, "ky")?;
    let (w, cn) = (src.width(), P::CHANNELS);
    for_each_row_pooled(
        dst,
        |(rows, buf): &mut (RowList<f32>, Vec<f32>)| {
            rows.reserve(2 * ry + 1);
            refill(buf, (w + 2 * rx) * cn, 0.0)
        },
        |(rows, buf), y, out| {
            rows.with(|rows| {
                gather_rows(src, y, ry, border, rows);
                vert_f32(rows, ky, &mut buf[rx * cn..(rx + w) * cn]);
            });
            fill_padding(buf, w, cn, rx, border);
            horiz_f32(buf, kx, cn, out);
        },
    );
    Ok(())
}

/// Allocating form of [`sep_filter_into`].
///
/// # Errors
/// As [`sep_filter_into`].
pub fn sep_filter<P: Pixel<Channel = f32>>(
    src: ImageRef<'_, P>,
    kx: &[f32],
    ky: &[f32],
    border: Border,
) -> Result<Image<P>> {
    let mut dst = Image::zeros_like(src);
    sep_filter_into(src, dst.as_mut(), kx, ky, border)?;
    Ok(dst)
}

// ------------------------------------------------------- u8 fixed-point path

#[inline(always)]
fn vert_u8_impl(rows: &[Option<&[u8]>], k: &[u16], out: &mut [u16]) {
    mac_row(out, vert_taps(rows, k), |v| v as u16);
}
dispatch_avx2!(fn vert_u8(rows: &[Option<&[u8]>], k: &[u16], out: &mut [u16]) => vert_u8_impl);

#[inline(always)]
fn horiz_u16_impl(buf: &[u16], k: &[u32], cn: usize, acc: &mut [u32], out: &mut [u8]) {
    let n = out.len();
    let acc = &mut acc[..n];
    mac_row(acc, horiz_taps(buf, k, cn, n), |v| v as u32);
    for (o, &a) in out.iter_mut().zip(acc.iter()) {
        *o = ((a + (1 << 15)) >> 16).min(255) as u8;
    }
}

/// The horizontal pass of the fixed-point path: the AVX2 build of
/// [`avx2_fixed::horiz_u16`] for the 16-pixel blocks of the row (kernels of
/// up to `2 avx2_fixed::PAIRS` taps), the plain loop for the rest.
fn horiz_u16(buf: &[u16], k: &[u32], cn: usize, acc: &mut [u32], out: &mut [u8]) {
    #[cfg(target_arch = "x86_64")]
    if crate::simd::avx2() && k.len() <= 2 * avx2_fixed::PAIRS {
        // SAFETY: the CPU supports AVX2, checked just above.
        let done = unsafe { avx2_fixed::horiz_u16(buf, k, cn, out) };
        if done < out.len() {
            horiz_u16_impl(&buf[done..], k, cn, acc, &mut out[done..]);
        }
        return;
    }
    horiz_u16_impl(buf, k, cn, acc, out)
}

/// AVX2 horizontal pass of the 8-bit fixed-point path, in 16-bit lanes.
///
/// The vertical sums `b` (at most `255 * 256`) do not fit `i16`, so they are
/// biased, `b - 2^15` (a flip of the top bit), and two taps at a time are
/// multiplied and added in 32 bits by `vpmaddwd` on the interleaved biased
/// values of taps `2p` and `2p + 1` with the pair `(k_2p, k_2p+1)`; the bias
/// comes back as the constant `2^15 sum k`. Every sum is exact, so the
/// result equals the plain loop's `(sum k b + 2^15) >> 16` (saturated to
/// 255 by the packs), 16 outputs per step instead of 8 per `vpmulld` pass.
#[cfg(target_arch = "x86_64")]
mod avx2_fixed {
    use std::arch::x86_64::*;

    /// Tap pairs held in registers (kernels up to 32 taps).
    pub(super) const PAIRS: usize = 16;

    /// Writes the outputs of the whole 16-pixel blocks of `out` (from `buf`,
    /// padded by `k.len() / 2` pixels of `cn` channels on each side, as
    /// [`super::horiz_u16_impl`] reads it) and returns how many it wrote.
    #[target_feature(enable = "avx2")]
    pub(super) fn horiz_u16(buf: &[u16], k: &[u32], cn: usize, out: &mut [u8]) -> usize {
        let n = out.len();
        let kt = k.len();
        debug_assert!(kt <= 2 * PAIRS);
        // Tap t reads buf[x + t cn ..][..16]; the last one ends at
        // x + (kt - 1) cn + 16 <= n + (kt - 1) cn <= buf.len().
        if kt == 0 || buf.len() < n + (kt - 1) * cn {
            return 0;
        }
        let np = kt.div_ceil(2);
        let mut kp = [_mm256_setzero_si256(); PAIRS];
        for (p, v) in kp.iter_mut().enumerate().take(np) {
            let lo = k[2 * p] as i32;
            let hi = k.get(2 * p + 1).map_or(0, |&v| v as i32);
            *v = _mm256_set1_epi32(lo | (hi << 16));
        }
        let sum: i32 = k.iter().map(|&v| v as i32).sum();
        // Bias back and the rounding half: 2^15 sum k + 2^15.
        let c = _mm256_set1_epi32((sum << 15) + (1 << 15));
        // The common short kernels with the pair loop unrolled (pairs in
        // registers), the rest with it as a loop.
        // SAFETY (all arms): `buf` holds n + (kt - 1) cn values, checked above.
        unsafe {
            match np {
                1 => blocks::<1>(buf, &kp, kt, cn, c, out),
                2 => blocks::<2>(buf, &kp, kt, cn, c, out),
                3 => blocks::<3>(buf, &kp, kt, cn, c, out),
                4 => blocks::<4>(buf, &kp, kt, cn, c, out),
                5 => blocks::<5>(buf, &kp, kt, cn, c, out),
                _ => blocks::<PAIRS>(buf, &kp, kt, cn, c, out),
            }
        }
    }

    /// The 16-pixel blocks of [`horiz_u16`]: `NP` tap pairs of `kp` when
    /// `NP < PAIRS` (a constant trip count, so the pair loop unrolls and the
    /// pairs stay in registers), `kt.div_ceil(2)` pairs for `NP = PAIRS`.
    /// Returns how many outputs it wrote.
    ///
    /// # Safety
    /// `kt >= 1`, `buf.len() >= out.len() + (kt - 1) cn`, and
    /// `NP = kt.div_ceil(2)` unless `NP = PAIRS`.
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn blocks<const NP: usize>(
        buf: &[u16],
        kp: &[__m256i; PAIRS],
        kt: usize,
        cn: usize,
        c: __m256i,
        out: &mut [u8],
    ) -> usize {
        let n = out.len();
        let np = if NP == PAIRS { kt.div_ceil(2) } else { NP };
        let bias = _mm256_set1_epi16(i16::MIN);
        let zero = _mm256_setzero_si256();
        let p = buf.as_ptr();
        let mut x = 0;
        while x + 16 <= n {
            let (mut lo, mut hi) = (zero, zero);
            for (q, kq) in kp.iter().enumerate().take(np) {
                let t = 2 * q;
                // SAFETY: tap t < kt reads 16 values from x + t cn, within
                // `buf` (the caller's contract); loads need no alignment.
                let a = unsafe { _mm256_loadu_si256(p.add(x + t * cn) as *const __m256i) };
                let b = if t + 1 < kt {
                    // SAFETY: as above, for tap t + 1 < kt.
                    unsafe { _mm256_loadu_si256(p.add(x + (t + 1) * cn) as *const __m256i) }
                } else {
                    bias
                };
                let (a, b) = (_mm256_xor_si256(a, bias), _mm256_xor_si256(b, bias));
                lo = _mm256_add_epi32(lo, _mm256_madd_epi16(_mm256_unpacklo_epi16(a, b), *kq));
                hi = _mm256_add_epi32(hi, _mm256_madd_epi16(_mm256_unpackhi_epi16(a, b), *kq));
            }
            // Pixels 0-3, 8-11 in `lo` and 4-7, 12-15 in `hi`: the packs put
            // them back in order within each 128-bit half.
            let lo = _mm256_srli_epi32::<16>(_mm256_add_epi32(lo, c));
            let hi = _mm256_srli_epi32::<16>(_mm256_add_epi32(hi, c));
            let w = _mm256_packus_epi32(lo, hi);
            let b8 = _mm256_packus_epi16(w, w);
            let b8 = _mm256_permute4x64_epi64::<0b00_00_10_00>(b8);
            // SAFETY: x + 16 <= n = out.len().
            unsafe {
                _mm_storeu_si128(
                    out.as_mut_ptr().add(x) as *mut __m128i,
                    _mm256_castsi256_si128(b8),
                )
            };
            x += 16;
        }
        x
    }
}

/// Separable correlation of an 8-bit image in fixed point, as OpenCV's
/// bit-exact 8-bit `GaussianBlur`: kernels are non-negative integers in units
/// of 1/256 (each must sum to at most 256), and
/// `dst = (sum ky[j] kx[i] src(..) + 2^15) >> 16`, saturated to 255. The
/// integer sum is exact, so the result does not depend on the pass order.
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `dst` differs in size,
/// [`ImagingError::InvalidParameter`] if a kernel has even length or sums past 256.
pub fn sep_filter_u8_fixed_into<P: Pixel<Channel = u8>>(
    src: ImageRef<'_, P>,
    dst: ImageMut<'_, P>,
    kx: &[u16],
    ky: &[u16],
    border: Border,
) -> Result<()> {
    dst.expect_dims(src.dims(), "sep_filter_u8_fixed destination")?;
    let rx = check_kernel(kx, "kx")?;
    let ry = check_kernel(ky, "ky")?;
    for (k, name) in [(kx, "kx"), (ky, "ky")] {
        if k.iter().map(|&v| v as u32).sum::<u32>() > 256 {
            return Err(ImagingError::param(
                name,
                "fixed-point kernel must sum to at most 256",
            ));
        }
    }
    let mut kx32 = crate::scratch::Pooled::<Vec<u32>>::take();
    kx32.clear();
    kx32.extend(kx.iter().map(|&v| v as u32));
    let kx32 = &kx32[..];
    let (w, cn) = (src.width(), P::CHANNELS);
    for_each_row_pooled(
        dst,
        |(rows, buf, acc): &mut (RowList<u8>, Vec<u16>, Vec<u32>)| {
            rows.reserve(2 * ry + 1);
            refill(buf, (w + 2 * rx) * cn, 0);
            refill(acc, w * cn, 0);
        },
        |(rows, buf, acc), y, out| {
            rows.with(|rows| {
                gather_rows(src, y, ry, border, rows);
                vert_u8(rows, ky, &mut buf[rx * cn..(rx + w) * cn]);
            });
            fill_padding(buf, w, cn, rx, border);
            horiz_u16(buf, kx32, cn, acc, out);
        },
    );
    Ok(())
}

// ------------------------------------------------------ u8 -> i16 integer path

#[inline(always)]
fn vert_i16_impl(rows: &[Option<&[u8]>], k: &[i16], out: &mut [i16]) {
    mac_row(out, vert_taps(rows, k).filter(|t| t.1 != 0), |v| v as i16);
}
dispatch_avx2!(fn vert_i16(rows: &[Option<&[u8]>], k: &[i16], out: &mut [i16]) => vert_i16_impl);

#[inline(always)]
fn horiz_i16_impl(buf: &[i16], k: &[i16], cn: usize, out: &mut [i16]) {
    let n = out.len();
    mac_row(out, horiz_taps(buf, k, cn, n).filter(|t| t.1 != 0), |v| v);
}
dispatch_avx2!(fn horiz_i16(buf: &[i16], k: &[i16], cn: usize, out: &mut [i16]) => horiz_i16_impl);

#[inline(always)]
fn vert_i32_impl(rows: &[Option<&[u8]>], k: &[i32], out: &mut [i32]) {
    mac_row(out, vert_taps(rows, k).filter(|t| t.1 != 0), |v| v as i32);
}
dispatch_avx2!(fn vert_i32(rows: &[Option<&[u8]>], k: &[i32], out: &mut [i32]) => vert_i32_impl);

#[inline(always)]
fn horiz_i32_impl(buf: &[i32], k: &[i32], cn: usize, acc: &mut [i32], out: &mut [i16]) {
    let n = out.len();
    let acc = &mut acc[..n];
    mac_row(acc, horiz_taps(buf, k, cn, n).filter(|t| t.1 != 0), |v| v);
    for (o, &a) in out.iter_mut().zip(acc.iter()) {
        *o = a.clamp(i16::MIN as i32, i16::MAX as i32) as i16;
    }
}
dispatch_avx2!(fn horiz_i32(buf: &[i32], k: &[i32], cn: usize, acc: &mut [i32], out: &mut [i16]) => horiz_i32_impl);

/// Separable correlation of an 8-bit image with integer kernels into `i16`
/// (as `cv2.sepFilter2D(src, CV_16S, kx, ky)` with integer kernels): the sum
/// is exact and saturated to `i16`. When `255 sum|kx| sum|ky|` fits in `i16`
/// both passes run in 16-bit arithmetic, otherwise in 32-bit.
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `dst` differs in size,
/// [`ImagingError::InvalidParameter`] if a kernel has even length, a kernel
/// tap is outside `-2^15..2^15`, or the channel counts differ.
pub fn sep_filter_i16_into<P: Pixel<Channel = u8>, Q: Pixel<Channel = i16>>(
    src: ImageRef<'_, P>,
    dst: ImageMut<'_, Q>,
    kx: &[i32],
    ky: &[i32],
    border: Border,
) -> Result<()> {
    dst.expect_dims(src.dims(), "sep_filter_i16 destination")?;
    if P::CHANNELS != Q::CHANNELS {
        return Err(ImagingError::param(
            "dst",
            "channel count must match the source",
        ));
    }
    let rx = check_kernel(kx, "kx")?;
    let ry = check_kernel(ky, "ky")?;
    let l1 = |k: &[i32]| k.iter().map(|&v| (v as i64).abs()).sum::<i64>();
    if kx.iter().chain(ky).any(|&v| v.unsigned_abs() >= 1 << 15) {
        return Err(ImagingError::param(
            "kernel",
            "taps must lie in -32767..32767",
        ));
    }
    let (w, cn) = (src.width(), P::CHANNELS);
    let pw = (w + 2 * rx) * cn;
    if 255 * l1(kx) * l1(ky) <= i16::MAX as i64 {
        // The taps narrowed to i16 on the stack (kernels up to
        // `STACK_TAPS` long; longer ones, rare, on the heap): no per-call
        // allocation, whichever pool thread makes the call.
        const STACK_TAPS: usize = 64;
        let (mut sx, mut sy) = ([0i16; STACK_TAPS], [0i16; STACK_TAPS]);
        let (hx, hy): (Vec<i16>, Vec<i16>);
        let kx16: &[i16] = if kx.len() <= STACK_TAPS {
            sx.iter_mut().zip(kx).for_each(|(d, &v)| *d = v as i16);
            &sx[..kx.len()]
        } else {
            hx = kx.iter().map(|&v| v as i16).collect();
            &hx
        };
        let ky16: &[i16] = if ky.len() <= STACK_TAPS {
            sy.iter_mut().zip(ky).for_each(|(d, &v)| *d = v as i16);
            &sy[..ky.len()]
        } else {
            hy = ky.iter().map(|&v| v as i16).collect();
            &hy
        };
        for_each_row_pooled(
            dst,
            |(rows, buf): &mut (RowList<u8>, Vec<i16>)| {
                rows.reserve(2 * ry + 1);
                refill(buf, pw, 0)
            },
            |(rows, buf), y, out| {
                rows.with(|rows| {
                    gather_rows(src, y, ry, border, rows);
                    vert_i16(rows, ky16, &mut buf[rx * cn..(rx + w) * cn]);
                });
                fill_padding(buf, w, cn, rx, border);
                horiz_i16(buf, kx16, cn, out);
            },
        );
    } else {
        if 255 * l1(kx) * l1(ky) > i32::MAX as i64 {
            return Err(ImagingError::param(
                "kernel",
                "kernel sums too large for 32-bit accumulation",
            ));
        }
        for_each_row_pooled(
            dst,
            |(rows, buf, acc): &mut (RowList<u8>, Vec<i32>, Vec<i32>)| {
                rows.reserve(2 * ry + 1);
                refill(buf, pw, 0);
                refill(acc, w * cn, 0);
            },
            |(rows, buf, acc), y, out| {
                rows.with(|rows| {
                    gather_rows(src, y, ry, border, rows);
                    vert_i32(rows, ky, &mut buf[rx * cn..(rx + w) * cn]);
                });
                fill_padding(buf, w, cn, rx, border);
                horiz_i32(buf, kx, cn, acc, out);
            },
        );
    }
    Ok(())
}

/// Plain per-pixel reference implementations (double sums over the 2-D
/// kernel with [`Border::index`] per tap) for tests and benchmarks.
#[cfg(any(test, feature = "reference"))]
pub mod reference {
    use super::*;

    /// Sum `ky[j] kx[i] src(x+i-rx, y+j-ry)` per channel in `f64`.
    pub fn sep_sum<P: Pixel>(
        src: ImageRef<'_, P>,
        kx: &[f64],
        ky: &[f64],
        border: Border,
        to_f64: impl Fn(P::Channel) -> f64,
    ) -> Vec<f64> {
        let (w, h, cn) = (src.width(), src.height(), P::CHANNELS);
        let (rx, ry) = (kx.len() / 2, ky.len() / 2);
        let mut out = vec![0.0; w * h * cn];
        for y in 0..h {
            for x in 0..w {
                for c in 0..cn {
                    let mut s = 0.0;
                    for (j, &b) in ky.iter().enumerate() {
                        let Some(yy) = border.index(y as isize + j as isize - ry as isize, h)
                        else {
                            continue;
                        };
                        let row = channels(src.row(yy));
                        for (i, &a) in kx.iter().enumerate() {
                            if let Some(xx) = border.index(x as isize + i as isize - rx as isize, w)
                            {
                                s += a * b * to_f64(row[xx * cn + c]);
                            }
                        }
                    }
                    out[(y * w + x) * cn + c] = s;
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Rect;

    fn lcg(seed: &mut u64) -> u32 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 33) as u32
    }

    const BORDERS: [Border; 4] = [
        Border::Replicate,
        Border::Reflect101,
        Border::Reflect,
        Border::Zero,
    ];

    #[test]
    fn optimised_matches_reference_on_odd_sizes_and_views_on_every_path() {
        for path in crate::simd::paths() {
            let _pinned = crate::simd::force(path);
            let mut seed = 7;
            for &(w, h) in &[
                (1, 9),
                (9, 1),
                (1, 1),
                (23, 17),
                (40, 3),
                (2, 31),
                (16, 2),
                (71, 4),
            ] {
                let big = Image::<u8>::from_fn(w + 5, h + 3, |_, _| lcg(&mut seed) as u8).unwrap();
                let view = big.view(Rect::new(3, 2, w, h)).unwrap();
                assert!(view.stride() != view.width());
                for &b in &BORDERS {
                    // fixed point
                    let kx = [16u16, 64, 96, 64, 16];
                    let ky = [2u16, 9, 27, 54, 72, 54, 27, 9, 2];
                    let mut out = Image::<u8>::new(w, h).unwrap();
                    sep_filter_u8_fixed_into(view, out.as_mut(), &kx, &ky, b).unwrap();
                    let r = reference::sep_sum(
                        view,
                        &kx.map(|v| v as f64),
                        &ky.map(|v| v as f64),
                        b,
                        |v| v as f64,
                    );
                    for (o, s) in out.as_slice().iter().zip(&r) {
                        assert_eq!(
                            *o as u32,
                            ((*s as u32) + (1 << 15)) >> 16,
                            "{path:?} {w}x{h} {b:?}"
                        );
                    }
                    // integer, both accumulators
                    for (kx, ky) in [
                        (vec![-1, 0, 1], vec![1, 2, 1]),
                        (vec![1, 4, 6, 4, 1], vec![-1, -4, -5, 0, 5, 4, 1]),
                    ] {
                        let mut out = Image::<i16>::new(w, h).unwrap();
                        sep_filter_i16_into(view, out.as_mut(), &kx, &ky, b).unwrap();
                        let kxf: Vec<f64> = kx.iter().map(|&v| v as f64).collect();
                        let kyf: Vec<f64> = ky.iter().map(|&v| v as f64).collect();
                        let r = reference::sep_sum(view, &kxf, &kyf, b, |v| v as f64);
                        for (o, s) in out.as_slice().iter().zip(&r) {
                            assert_eq!(*o as f64, s.clamp(-32768.0, 32767.0));
                        }
                    }
                    // float
                    let fv = big.map(|v| v as f32 / 7.0);
                    let fview = fv.view(Rect::new(3, 2, w, h)).unwrap();
                    let kx = [0.1f32, 0.2, 0.4, 0.2, 0.1];
                    let ky = [0.3f32, 0.4, 0.3];
                    let out = sep_filter(fview, &kx, &ky, b).unwrap();
                    let r = reference::sep_sum(
                        fview,
                        &kx.map(|v| v as f64),
                        &ky.map(|v| v as f64),
                        b,
                        |v| v as f64,
                    );
                    for (o, s) in out.as_slice().iter().zip(&r) {
                        assert!((*o as f64 - s).abs() < 1e-4);
                    }
                }
            }
        }
    }

    /// The fixed-point path on colour rows (tap offsets of 3 channels) and
    /// kernels of every length the AVX2 pairs take, odd and even pair counts,
    /// against the definition, on every path.
    #[test]
    fn fixed_point_colour_and_kernel_lengths_match_reference_on_every_path() {
        let mut seed = 11;
        let big = Image::<[u8; 3]>::from_fn(53, 7, |_, _| {
            let v = lcg(&mut seed);
            [v as u8, (v >> 8) as u8, (v >> 16) as u8]
        })
        .unwrap();
        let view = big.view(Rect::new(2, 1, 45, 5)).unwrap();
        for path in crate::simd::paths() {
            let _pinned = crate::simd::force(path);
            for kx in [
                vec![256u16],
                vec![64, 128, 64],
                vec![17, 63, 96, 63, 17],
                vec![1, 6, 15, 20, 172, 20, 15, 6, 1],
                vec![4, 30, 60, 80, 60, 20, 2],
                vec![19u16; 13],
                vec![8u16; 31],
                vec![0, 0, 255, 0, 0],
            ] {
                for &b in &BORDERS {
                    let ky = [60u16, 136, 60];
                    let mut out = Image::<[u8; 3]>::new(45, 5).unwrap();
                    sep_filter_u8_fixed_into(view, out.as_mut(), &kx, &ky, b).unwrap();
                    let kxf: Vec<f64> = kx.iter().map(|&v| v as f64).collect();
                    let r = reference::sep_sum(view, &kxf, &ky.map(|v| v as f64), b, |v| v as f64);
                    let got: &[u8] = bytemuck::cast_slice(out.as_slice());
                    for (o, s) in got.iter().zip(&r) {
                        let want = ((*s as u32 + (1 << 15)) >> 16).min(255);
                        assert_eq!(*o as u32, want, "{path:?} {} taps {b:?}", kx.len());
                    }
                }
            }
        }
    }

    #[test]
    fn colour_channels_are_filtered_independently() {
        let img =
            Image::<[u8; 3]>::from_fn(7, 5, |x, y| [x as u8 * 10, y as u8 * 20, 200]).unwrap();
        let mut out = Image::<[u8; 3]>::new(7, 5).unwrap();
        sep_filter_u8_fixed_into(
            img.as_ref(),
            out.as_mut(),
            &[64, 128, 64],
            &[64, 128, 64],
            Border::Reflect101,
        )
        .unwrap();
        // a linear ramp is preserved by a symmetric kernel in the interior
        assert_eq!(out.get(3, 2), [30, 40, 200]);
        // Reflect101 at x = 0: (10 + 2*0 + 10)/4 = 5
        assert_eq!(out.get(0, 2)[0], 5);
    }

    #[test]
    fn even_kernel_and_wrong_size_are_errors() {
        let img = Image::<f32>::new(4, 4).unwrap();
        assert!(matches!(
            sep_filter(img.as_ref(), &[0.5, 0.5], &[1.0], Border::Zero),
            Err(ImagingError::InvalidParameter { name: "kx", .. })
        ));
        let mut small = Image::<f32>::new(3, 4).unwrap();
        assert!(matches!(
            sep_filter_into(img.as_ref(), small.as_mut(), &[1.0], &[1.0], Border::Zero),
            Err(ImagingError::SizeMismatch {
                expected: (4, 4),
                actual: (3, 4),
                ..
            })
        ));
    }
}
