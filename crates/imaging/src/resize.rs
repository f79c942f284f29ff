//! Bilinear resize with OpenCV's pixel-centre convention (`cv2.resize`,
//! `INTER_LINEAR`).
//!
//! Destination column `dx` reads source position `fx = (dx + 0.5) w_s / w_d - 0.5`
//! (pixel centres aligned), split as `sx = floor(fx)`, `a = fx - sx`; positions
//! left of the first centre clamp to it (`sx = 0, a = 0`) and right of the last
//! clamp to the last (`sx = w_s - 1, a = 0`); rows likewise. The output is
//! `(1-a)(1-b) I(sx,sy) + a(1-b) I(sx+1,sy) + (1-a)b I(sx,sy+1) + ab I(sx+1,sy+1)`.
//!
//! `u8` channels use OpenCV's fixed point: weights quantised to 1/2048
//! (`INTER_RESIZE_COEF_BITS = 11`), horizontal sums `r = a0 p0 + a1 p1` in
//! `i32`, and the vertical blend rounded as OpenCV's SIMD loop
//! (`VResizeLinearVec_32s8u`) does: `t_k = ((r_k >> 4) b_k) >> 16`,
//! `out = (t_0 + t_1 + 2) >> 2`, at most one level from the exact blend.
//! OpenCV rounds the last few columns of a row that its vectors do not
//! cover as `(b0 r0 + b1 r1 + 2^21) >> 22`; we use the vector rule
//! everywhere, so rows whose width is a multiple of 16 (e.g. 960) equal
//! `cv2.resize`, and others may differ by one level in a few pixels (the
//! agreement check of `cargo xtask compare` and `tests/opencv_geometry.rs`
//! measure it).
//! An exact 2x reduction is the mean of each 2x2 block rounded half up,
//! `(p00 + p10 + p01 + p11 + 2) >> 2`, which is what the weights above give
//! (all four are 1/2) and what OpenCV computes there (`INTER_LINEAR` at
//! scale 1/2 runs its `INTER_AREA` fast path); it has its own loop (AVX2
//! where available). Float channels use `f32` weights. Rows run in
//! parallel, each row by one task.

use crate::error::Result;
use crate::image::{Image, ImageMut, ImageRef};
use crate::pixel::{Pixel, channels, channels_mut};
use crate::sample::Channel;

const COEF_BITS: u32 = 11;
const COEF_SCALE: f32 = (1 << COEF_BITS) as f32;

/// Source index and fraction of each destination index (OpenCV's rule),
/// into `out` (its allocation reused).
fn taps(src_n: usize, dst_n: usize, out: &mut Vec<(usize, f32)>) {
    let scale = src_n as f64 / dst_n as f64;
    out.clear();
    out.extend((0..dst_n).map(|d| {
        let f = ((d as f64 + 0.5) * scale - 0.5) as f32;
        let s = f.floor();
        let (mut s, mut a) = (s as i64, f - s);
        if s < 0 {
            s = 0;
            a = 0.0;
        }
        if s >= src_n as i64 - 1 {
            s = src_n as i64 - 1;
            a = 0.0;
        }
        (s as usize, a)
    }));
}

/// The per-call tables of a resize (taps, offsets, fixed-point weights,
/// AVX2 groups), kept in the calling thread's pool so that a streaming
/// caller allocates nothing per frame; refilled on every call (`O(w + h)`).
#[derive(Default)]
struct Tables {
    xt: Vec<(usize, f32)>,
    yt: Vec<(usize, f32)>,
    xofs: Vec<(usize, usize)>,
    xw: Vec<[i32; 2]>,
    pairs: Vec<(usize, [i32; 2])>,
    #[cfg(target_arch = "x86_64")]
    groups: Vec<HGroup>,
}

/// The two most recent horizontally resized source rows, so consecutive
/// output rows sharing source rows do not redo the horizontal pass (each
/// task keeps its own cache; results do not depend on the split).
struct RowCache<T> {
    bufs: [Vec<T>; 2],
    ids: [usize; 2],
}

impl<T> Default for RowCache<T> {
    fn default() -> Self {
        RowCache {
            bufs: [Vec::new(), Vec::new()],
            ids: [usize::MAX; 2],
        }
    }
}

impl<T: Copy> RowCache<T> {
    /// Sizes the buffers for rows of `len` channels and forgets the rows
    /// held (they belong to an earlier call's source).
    fn fit(&mut self, len: usize, zero: T) {
        for b in &mut self.bufs {
            crate::scratch::refill(b, len, zero);
        }
        self.ids = [usize::MAX; 2];
    }

    /// Buffers holding source rows `i0` and `i1`, computing missing ones with `fill`.
    fn rows(&mut self, i0: usize, i1: usize, fill: impl Fn(usize, &mut [T])) -> (&[T], &[T]) {
        if self.ids[0] != i0 {
            if self.ids[1] == i0 {
                self.bufs.swap(0, 1);
                self.ids.swap(0, 1);
            } else {
                fill(i0, &mut self.bufs[0]);
                self.ids[0] = i0;
            }
        }
        if self.ids[1] != i1 {
            fill(i1, &mut self.bufs[1]);
            self.ids[1] = i1;
        }
        (&self.bufs[0], &self.bufs[1])
    }
}

/// OpenCV's vertical blend of two horizontal sums, as its SIMD loop rounds:
/// `(((r0 >> 4) b0) >> 16 + ((r1 >> 4) b1) >> 16 + 2) >> 2`, saturated.
#[inline(always)]
fn vblend_simd(r0: i32, r1: i32, b0: i32, b1: i32) -> u8 {
    // `r >> 4` fits i16 (|r| <= 255 * 2048 / 16 < 2^15): OpenCV's `v_pack`
    // does not saturate here.
    let t = (((r0 >> 4) * b0) >> 16) + (((r1 >> 4) * b1) >> 16);
    ((t + 2) >> 2).clamp(0, 255) as u8
}

/// Eight consecutive output columns of the one-channel horizontal pass
/// whose taps lie in the 16 source bytes from `base`: a byte shuffle puts
/// each column's pair side by side and one `vpmaddwd` forms the eight sums.
#[cfg(target_arch = "x86_64")]
struct HGroup {
    base: usize,
    /// Whether the group fits (else its columns take the scalar loop).
    fits: bool,
    shuf: [u8; 16],
    w: [i16; 16],
}

/// The [`HGroup`]s of a row of `pairs` (column offset, weights), for a
/// source row of `sw` bytes.
#[cfg(target_arch = "x86_64")]
fn hgroups(pairs: &[(usize, [i32; 2])], sw: usize, out: &mut Vec<HGroup>) {
    out.clear();
    out.extend(pairs.chunks_exact(8).map(|g| {
        let base = g[0].0;
        let fits = g.iter().all(|&(o, _)| o >= base && o + 1 < base + 16) && base + 16 <= sw;
        let mut shuf = [0u8; 16];
        let mut w = [0i16; 16];
        if fits {
            for (k, &(o, [w0, w1])) in g.iter().enumerate() {
                shuf[2 * k] = (o - base) as u8;
                shuf[2 * k + 1] = (o - base + 1) as u8;
                w[2 * k] = w0 as i16;
                w[2 * k + 1] = w1 as i16;
            }
        }
        HGroup {
            base,
            fits,
            shuf,
            w,
        }
    }));
}

/// The one-channel horizontal pass with AVX2: per [`HGroup`], a 16-byte
/// load, `pshufb`, widening to 16-bit and `vpmaddwd` give the eight exact
/// sums `p0 w0 + p1 w1` (the scalar loop's integers); columns of groups that
/// do not fit, and the last `< 8`, take the scalar loop.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn hpass_gray_avx2(r: &[u8], groups: &[HGroup], pairs: &[(usize, [i32; 2])], buf: &mut [i32]) {
    use std::arch::x86_64::*;
    let scalar = |b: &mut [i32], p: &[(usize, [i32; 2])]| {
        for (b, &(o, [w0, w1])) in b.iter_mut().zip(p) {
            let q = &r[o..o + 2];
            *b = q[0] as i32 * w0 + q[1] as i32 * w1;
        }
    };
    for (k, g) in groups.iter().enumerate() {
        let out = &mut buf[8 * k..8 * k + 8];
        if !g.fits {
            scalar(out, &pairs[8 * k..8 * k + 8]);
            continue;
        }
        let src = &r[g.base..g.base + 16];
        // SAFETY: `src`, `shuf` hold 16 bytes, `w` 32 bytes; `out` holds 8 i32.
        unsafe {
            let v = _mm_loadu_si128(src.as_ptr() as *const __m128i);
            let sh = _mm_loadu_si128(g.shuf.as_ptr() as *const __m128i);
            let px = _mm256_cvtepu8_epi16(_mm_shuffle_epi8(v, sh));
            let w = _mm256_loadu_si256(g.w.as_ptr() as *const __m256i);
            _mm256_storeu_si256(out.as_mut_ptr() as *mut __m256i, _mm256_madd_epi16(px, w));
        }
    }
    let done = 8 * groups.len();
    scalar(&mut buf[done..], &pairs[done..]);
}

/// The vertical pass of one `u8` output row ([`vblend_simd`] per channel),
/// compiled for AVX2 where available (same integer operations, so the same
/// bytes).
fn vpass(b0: &[i32], b1: &[i32], out: &mut [u8], w0: i32, w1: i32) {
    #[cfg(target_arch = "x86_64")]
    if crate::simd::avx2() {
        // SAFETY: `simd::avx2()` checked that the CPU has AVX2.
        return unsafe { vpass_avx2(b0, b1, out, w0, w1) };
    }
    vpass_portable(b0, b1, out, w0, w1)
}

/// Portable [`vpass`].
#[inline(always)]
fn vpass_portable(b0: &[i32], b1: &[i32], out: &mut [u8], w0: i32, w1: i32) {
    for ((o, &r0), &r1) in out.iter_mut().zip(b0).zip(b1) {
        *o = vblend_simd(r0, r1, w0, w1);
    }
}

/// [`vpass_portable`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn vpass_avx2(b0: &[i32], b1: &[i32], out: &mut [u8], w0: i32, w1: i32) {
    vpass_portable(b0, b1, out, w0, w1)
}

/// The exact 2x reduction of one output row: `(a + b + c + d + 2) >> 2` per
/// channel over each 2x2 block of source rows `r0`, `r1`.
fn half_row(r0: &[u8], r1: &[u8], out: &mut [u8], cn: usize) {
    #[cfg(target_arch = "x86_64")]
    if cn == 1 && crate::simd::avx2() {
        // SAFETY: `simd::avx2()` checked that the CPU has AVX2.
        return unsafe { half_row_gray_avx2(r0, r1, out) };
    }
    half_row_portable(r0, r1, out, cn)
}

/// Portable [`half_row`].
fn half_row_portable(r0: &[u8], r1: &[u8], out: &mut [u8], cn: usize) {
    let (a, b) = (&r0[..2 * out.len()], &r1[..2 * out.len()]);
    for ((o, a), b) in out
        .chunks_exact_mut(cn)
        .zip(a.chunks_exact(2 * cn))
        .zip(b.chunks_exact(2 * cn))
    {
        for c in 0..cn {
            let s = a[c] as u16 + a[cn + c] as u16 + b[c] as u16 + b[cn + c] as u16;
            o[c] = ((s + 2) >> 2) as u8;
        }
    }
}

/// [`half_row`] for one channel with AVX2: 64 source bytes of each row per
/// step (32 outputs), pair sums with `vpmaddubsw` (weights 1),
/// `(s + 2) >> 2`, packed and stored as one 32-byte vector.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn half_row_gray_avx2(r0: &[u8], r1: &[u8], out: &mut [u8]) {
    use std::arch::x86_64::*;
    let n = out.len();
    let ones = _mm256_set1_epi8(1);
    let two = _mm256_set1_epi16(2);
    // 32 source bytes of each row -> 16 u16 means in 0..=255.
    let means = |a: &[u8], b: &[u8]| {
        // SAFETY: `a` and `b` hold at least 32 bytes each (sliced by the caller).
        let (va, vb) = unsafe {
            (
                _mm256_loadu_si256(a.as_ptr() as *const __m256i),
                _mm256_loadu_si256(b.as_ptr() as *const __m256i),
            )
        };
        let s = _mm256_add_epi16(
            _mm256_maddubs_epi16(va, ones),
            _mm256_maddubs_epi16(vb, ones),
        );
        _mm256_srli_epi16::<2>(_mm256_add_epi16(s, two))
    };
    let mut x = 0;
    while x + 32 <= n {
        let (a, b) = (&r0[2 * x..2 * x + 64], &r1[2 * x..2 * x + 64]);
        let (s0, s1) = (means(&a[..32], &b[..32]), means(&a[32..], &b[32..]));
        // packus interleaves the 128-bit lanes: s0.lo s1.lo s0.hi s1.hi -> reorder.
        let p = _mm256_permute4x64_epi64::<0b11_01_10_00>(_mm256_packus_epi16(s0, s1));
        let o = &mut out[x..x + 32];
        // SAFETY: `o` holds 32 bytes (sliced just above).
        unsafe { _mm256_storeu_si256(o.as_mut_ptr() as *mut __m256i, p) };
        x += 32;
    }
    if x + 16 <= n {
        let (a, b) = (&r0[2 * x..2 * x + 32], &r1[2 * x..2 * x + 32]);
        let s = means(a, b);
        let p = _mm256_permute4x64_epi64::<0b1000>(_mm256_packus_epi16(s, s));
        let o = &mut out[x..x + 16];
        // SAFETY: `o` holds 16 bytes (sliced just above).
        unsafe { _mm_storeu_si128(o.as_mut_ptr() as *mut __m128i, _mm256_castsi256_si128(p)) };
        x += 16;
    }
    half_row_portable(&r0[2 * x..], &r1[2 * x..], &mut out[x..], 1);
}

/// Resizes `src` into `dst` (any size) bilinearly, as `cv2.resize(src, (dw, dh),
/// interpolation=cv2.INTER_LINEAR)`.
///
/// # Errors
/// None for valid views (both are non-empty by construction); kept for uniformity.
///
/// # Example
/// ```
/// use imaging::{Image, resize::resize_bilinear};
/// let src = Image::<f32>::from_vec(2, 1, vec![0.0, 8.0])?;
/// let dst = resize_bilinear(src.as_ref(), 4, 1)?;
/// assert_eq!(dst.row(0), &[0.0, 2.0, 6.0, 8.0]);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn resize_bilinear_into<P: Pixel>(src: ImageRef<'_, P>, mut dst: ImageMut<'_, P>) -> Result<()>
where
    P::Channel: Channel,
{
    let cn = P::CHANNELS;
    let (sw, sh) = src.dims();
    let (dw, dh) = dst.dims();
    if P::Channel::FIXED_POINT && size_of::<P::Channel>() == 1 && sw == 2 * dw && sh == 2 * dh {
        // FIXED_POINT one-byte channels are `u8`. No tables: the exact half
        // needs none (building them is O(w + h) work per call).
        crate::warp::for_each_row(
            dst.rb(),
            || (),
            |_, (y, out)| {
                let r0: &[u8] = bytemuck::cast_slice(channels(src.row(2 * y)));
                let r1: &[u8] = bytemuck::cast_slice(channels(src.row(2 * y + 1)));
                half_row(r0, r1, bytemuck::cast_slice_mut(channels_mut(out)), cn);
            },
        );
        return Ok(());
    }
    let mut tables = crate::scratch::Pooled::<Tables>::take();
    let t = &mut *tables;
    taps(sw, dw, &mut t.xt);
    taps(sh, dh, &mut t.yt);
    // Channel offsets of the two horizontal taps (the second clamps at the edge).
    t.xofs.clear();
    t.xofs.extend(
        t.xt.iter()
            .map(|&(s, _)| (s * cn, (s + 1).min(sw - 1) * cn)),
    );
    if P::Channel::FIXED_POINT {
        t.xw.clear();
        t.xw.extend(t.xt.iter().map(|&(_, a)| {
            let a1 = (a * COEF_SCALE).round_ties_even() as i32;
            let a0 = ((1.0 - a) * COEF_SCALE).round_ties_even() as i32;
            [a0, a1]
        }));
        // One channel: the pair (o, o + 1) for every column, moving an edge
        // column's zero-weight tap inside (p[w-2] * 0 + p[w-1] * 2048 is the
        // same sum), so each column is one two-byte read.
        t.pairs.clear();
        if cn == 1 && sw >= 2 {
            t.pairs
                .extend(t.xofs.iter().zip(&t.xw).map(|(&(o0, o1), &[w0, w1])| {
                    if o0 + 1 == sw {
                        debug_assert!(o1 == o0 && w1 == 0);
                        (o0 - 1, [0, w0])
                    } else {
                        (o0, [w0, w1])
                    }
                }));
        }
        #[cfg(target_arch = "x86_64")]
        {
            t.groups.clear();
            if crate::simd::avx2() {
                hgroups(&t.pairs, sw, &mut t.groups);
            }
        }
        let (xofs, xw, pairs, yt) = (&t.xofs[..], &t.xw[..], &t.pairs[..], &t.yt[..]);
        #[cfg(target_arch = "x86_64")]
        let groups = &t.groups[..];
        let hpass = |row: &[P], buf: &mut [i32]| {
            let r = channels(row);
            #[cfg(target_arch = "x86_64")]
            if !groups.is_empty() {
                // SAFETY: `groups` is non-empty only when `simd::avx2()` held.
                return unsafe { hpass_gray_avx2(bytemuck::cast_slice(r), groups, pairs, buf) };
            }
            if !pairs.is_empty() {
                for (b, &(o, [w0, w1])) in buf.iter_mut().zip(pairs) {
                    let p = &r[o..o + 2];
                    *b = p[0].to_i32() * w0 + p[1].to_i32() * w1;
                }
                return;
            }
            for ((b, &(o0, o1)), w) in buf.chunks_exact_mut(cn).zip(xofs).zip(xw) {
                for c in 0..cn {
                    b[c] = r[o0 + c].to_i32() * w[0] + r[o1 + c].to_i32() * w[1];
                }
            }
        };
        crate::filter::separable::for_each_pixel_row_pooled(
            dst.rb(),
            |cache: &mut RowCache<i32>| cache.fit(dw * cn, 0),
            |cache, (y, out)| {
                let (sy, fy) = yt[y];
                let wy1 = (fy * COEF_SCALE).round_ties_even() as i32;
                let wy0 = ((1.0 - fy) * COEF_SCALE).round_ties_even() as i32;
                let (b0, b1) = cache.rows(sy, (sy + 1).min(sh - 1), |i, b| hpass(src.row(i), b));
                let oc = channels_mut(out);
                if size_of::<P::Channel>() == 1 {
                    // FIXED_POINT one-byte channels are `u8`.
                    vpass(b0, b1, bytemuck::cast_slice_mut(oc), wy0, wy1);
                } else {
                    for ((o, &r0), &r1) in oc.iter_mut().zip(b0.iter()).zip(b1.iter()) {
                        *o = P::Channel::from_i32(vblend_simd(r0, r1, wy0, wy1) as i32);
                    }
                }
            },
        );
    } else {
        let (xofs, xt, yt) = (&t.xofs[..], &t.xt[..], &t.yt[..]);
        let hpass = |row: &[P], buf: &mut [f32]| {
            let r = channels(row);
            for ((b, &(o0, o1)), &(_, a)) in buf.chunks_exact_mut(cn).zip(xofs).zip(xt) {
                for c in 0..cn {
                    b[c] = r[o0 + c].to_f32() * (1.0 - a) + r[o1 + c].to_f32() * a;
                }
            }
        };
        crate::filter::separable::for_each_pixel_row_pooled(
            dst.rb(),
            |cache: &mut RowCache<f32>| cache.fit(dw * cn, 0.0),
            |cache, (y, out)| {
                let (sy, fy) = yt[y];
                let (b0, b1) = cache.rows(sy, (sy + 1).min(sh - 1), |i, b| hpass(src.row(i), b));
                for ((o, &r0), &r1) in channels_mut(out).iter_mut().zip(b0.iter()).zip(b1.iter()) {
                    *o = P::Channel::from_f32(r0 * (1.0 - fy) + r1 * fy);
                }
            },
        );
    }
    Ok(())
}

/// Allocating [`resize_bilinear_into`] to `width x height`.
///
/// # Errors
/// [`ImagingError::ZeroSize`](crate::ImagingError::ZeroSize) if a side is 0.
pub fn resize_bilinear<P: Pixel>(
    src: ImageRef<'_, P>,
    width: usize,
    height: usize,
) -> Result<Image<P>>
where
    P::Channel: Channel,
{
    let mut dst = Image::new(width, height)?;
    resize_bilinear_into(src, dst.as_mut())?;
    Ok(dst)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Rect;

    #[test]
    fn fixed_point_is_within_one_level_of_float_definition() {
        let big = Image::<u8>::from_fn(40, 30, |x, y| ((x * 37 + y * 91) % 256) as u8).unwrap();
        let v = big.view(Rect::new(3, 2, 29, 17)).unwrap();
        let vf = v.map(|p| p as f32);
        for &(dw, dh) in &[
            (1, 1),
            (13, 40),
            (58, 34),
            (7, 3),
            (29, 17),
            (43, 25),
            (20, 9),
            (87, 5),
        ] {
            let a = resize_bilinear(v, dw, dh).unwrap();
            let portable = crate::simd::with_portable(|| resize_bilinear(v, dw, dh)).unwrap();
            assert_eq!(a, portable, "{dw}x{dh}: dispatched vs portable");
            let b = resize_bilinear(vf.as_ref(), dw, dh).unwrap();
            for (p, q) in a.as_slice().iter().zip(b.as_slice()) {
                assert!((*p as f32 - q).abs() <= 1.0, "{dw}x{dh}: {p} vs {q}");
            }
        }
        // Same size is the identity.
        assert_eq!(resize_bilinear(v, 29, 17).unwrap(), v.to_image());
    }

    #[test]
    fn exact_half_is_the_rounded_block_mean_on_every_path() {
        let big =
            Image::<u8>::from_fn(130, 20, |x, y| ((x * 97 + y * 31 + x * y) % 256) as u8).unwrap();
        let rgb = big.map(|p| [p, 255 - p, p / 3]);
        // Output widths cover the 32-wide and 16-wide AVX2 steps and the tail.
        for &(x0, w, h) in &[
            (1, 2, 2),
            (3, 66, 18),
            (0, 90, 18),
            (5, 34, 4),
            (7, 78, 6),
            (1, 100, 4),
            (2, 128, 2),
            (0, 130, 6),
        ] {
            let v = big.view(Rect::new(x0, 1, w, h)).unwrap();
            let want = Image::<u8>::from_fn(w / 2, h / 2, |x, y| {
                let s: u32 = [(0, 0), (1, 0), (0, 1), (1, 1)]
                    .iter()
                    .map(|&(dx, dy)| v.get(2 * x + dx, 2 * y + dy) as u32)
                    .sum();
                ((s + 2) / 4) as u8
            })
            .unwrap();
            let fast = resize_bilinear(v, w / 2, h / 2).unwrap();
            let portable = crate::simd::with_portable(|| resize_bilinear(v, w / 2, h / 2)).unwrap();
            assert_eq!(fast, want, "{w}x{h}");
            assert_eq!(portable, want, "{w}x{h}");
            let rv = rgb.view(Rect::new(x0, 1, w, h)).unwrap();
            let r = resize_bilinear(rv, w / 2, h / 2).unwrap();
            assert_eq!(r.map(|p| p[0]), want, "{w}x{h} rgb");
        }
    }

    #[test]
    fn hand_derived_upscale_and_downscale() {
        // 4 -> 2: positions 0.5 and 2.5: means of pairs.
        let s = Image::<u8>::from_vec(4, 1, vec![0, 10, 20, 30]).unwrap();
        assert_eq!(resize_bilinear(s.as_ref(), 2, 1).unwrap().row(0), &[5, 25]);
        let rgb = Image::<[f32; 2]>::from_vec(2, 1, vec![[0.0, 4.0], [8.0, 0.0]]).unwrap();
        let r = resize_bilinear(rgb.as_ref(), 4, 1).unwrap();
        assert_eq!(r.row(0), &[[0.0, 4.0], [2.0, 3.0], [6.0, 1.0], [8.0, 0.0]]);
    }
}
