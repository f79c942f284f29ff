//! Row kernels shared by warps and remaps: given the source position of every
//! pixel of one output row, gather and blend source pixels.
//!
//! Positions are `f32` values for interpolation (OpenCV 5 computes
//! `warpAffine`, `warpPerspective` and `remap` the same way, for `u8` too;
//! the warps' positions are fused multiply-adds, see `AffineCoords`),
//! blended in `f32` as `t = v00 + a (v10 - v00)`, `b = v01 + a (v11 - v01)`,
//! `t + b' (b - t)`, then rounded (ties to even) and saturated for integer
//! channels. Nearest neighbour takes integer positions.
//!
//! A row is processed in chunks of [`CHUNK`] pixels whose positions live in
//! stack arrays ([`CoordSource`] fills them), so the kernels allocate nothing.
//! One-channel `u8` bilinear, the hot case of flow warping and of
//! `warpAffine`-style use, has an AVX2 build: 8 pixels at a time, positions
//! split with `vroundps`; where the 8 cells lie within a 16 x 3 window (any
//! warp that does not shrink by more than about 2 along a row) the taps are
//! picked from three 16-byte row loads by byte shuffles, otherwise fetched
//! with two `vpgatherdd` (4 bytes at the top-left tap of each row: the two
//! taps of that row; gathers are slow on AMD Zen 3); then blended with the
//! same `f32` operations in the same order (no FMA) and rounded ties-to-even
//! as the portable code, so both produce identical bytes. Rows whose
//! positions are a line (affine warps: `CoordSource::row_step`) and whose
//! groups always fit the window test each 64-pixel chunk once, at its ends,
//! and skip the per-group window tests, and blend 32 pixels per step into
//! one 32-byte store (`cargo xtask bench warp_aff`, interleaved runs at
//! load 4-6: 8-pixel steps with per-group tests 0.653-0.656 ms, 16-pixel
//! steps 0.540-0.547, 32-pixel steps 0.476-0.481).

use super::{CoordSource, WarpBorder};
use crate::border::Border;
use crate::image::ImageRef;
use crate::pixel::{Pixel, channels, channels_mut};
use crate::sample::Interpolation;
use crate::sample::{Channel, cubic_weights, floor_i32};

/// Float positions are clamped to +-FAR so integer conversions stay exact
/// (and within the range of the fast rounding tricks); FAR is far outside any image.
pub(crate) const FAR: f32 = 4.0e6;

/// Maps a non-finite or huge float coordinate to a safe far-outside value.
#[inline(always)]
#[allow(clippy::manual_clamp)] // `clamp` keeps NaN; `max` maps it to -FAR as wanted.
pub(crate) fn sanitize(v: f32) -> f32 {
    // `max` returns the non-NaN operand: NaN -> -FAR.
    v.max(-FAR).min(FAR)
}

/// Channel index of tap `(ix, iy)` under `border`, or `None` (constant).
#[inline]
fn tap_index(
    ix: i64,
    iy: i64,
    w: usize,
    h: usize,
    border: &WarpBorder<impl Pixel>,
) -> Option<(usize, usize)> {
    let b = match border {
        WarpBorder::Constant(_) => Border::Zero,
        WarpBorder::Replicate => Border::Replicate,
        WarpBorder::Reflect101 => Border::Reflect101,
    };
    let cx = ix.clamp(-(1 << 40), 1 << 40) as isize;
    let cy = iy.clamp(-(1 << 40), 1 << 40) as isize;
    Some((b.index(cx, w)?, b.index(cy, h)?))
}

/// The channels of tap `(ix, iy)`: a source pixel or the constant.
#[inline]
fn tap<'a, P: Pixel>(
    src: ImageRef<'a, P>,
    cval: &'a [P::Channel],
    ix: i64,
    iy: i64,
    border: &WarpBorder<P>,
) -> &'a [P::Channel] {
    let cn = P::CHANNELS;
    match tap_index(ix, iy, src.width(), src.height(), border) {
        Some((sx, sy)) => &channels(src.row(sy))[sx * cn..sx * cn + cn],
        None => cval,
    }
}

fn constant<P: Pixel>(border: &WarpBorder<P>) -> P {
    match border {
        WarpBorder::Constant(p) => *p,
        _ => P::default(),
    }
}

/// Pixels per chunk of the row kernels (positions in stack arrays).
pub(crate) const CHUNK: usize = 64;

/// Computes one output row `y` of a warp: positions from `coords`, chunk by
/// chunk, then the interpolation kernel. Where the CPU has AVX2 and FMA the
/// whole row is compiled for them (the positions are fused multiply-adds,
/// see [`super::AffineCoords`]; without FMA, `f32::mul_add` is the exact
/// but slower software fma, so both builds give the same positions).
pub(crate) fn row<P: Pixel, G: CoordSource>(
    src: ImageRef<'_, P>,
    coords: &G,
    y: usize,
    out: &mut [P],
    interp: Interpolation,
    border: &WarpBorder<P>,
) where
    P::Channel: Channel,
{
    #[cfg(target_arch = "x86_64")]
    if crate::simd::avx2() {
        // SAFETY: `simd::avx2()` checked that the CPU has AVX2 and FMA.
        return unsafe { avx2::row(src, coords, y, out, interp, border) };
    }
    row_impl(src, coords, y, out, interp, border)
}

/// The body of [`row`].
#[inline(always)]
fn row_impl<P: Pixel, G: CoordSource>(
    src: ImageRef<'_, P>,
    coords: &G,
    y: usize,
    out: &mut [P],
    interp: Interpolation,
    border: &WarpBorder<P>,
) where
    P::Channel: Channel,
{
    match interp {
        Interpolation::Nearest => {
            let mut buf = [[0i32; 2]; CHUNK];
            for (i, oc) in out.chunks_mut(CHUNK).enumerate() {
                let b = &mut buf[..oc.len()];
                coords.nearest(y, i * CHUNK, b);
                row_nearest(src, b, oc, border);
            }
        }
        Interpolation::Bilinear => row_linear(src, coords, y, out, border),
        Interpolation::Bicubic { a } => {
            let (mut xs, mut ys) = ([0f32; CHUNK], [0f32; CHUNK]);
            for (i, oc) in out.chunks_mut(CHUNK).enumerate() {
                let n = oc.len();
                coords.float(y, i * CHUNK, &mut xs[..n], &mut ys[..n]);
                row_cubic_float(src, &xs[..n], &ys[..n], oc, border, a);
            }
        }
    }
}

/// Nearest neighbour from integer positions.
pub(crate) fn row_nearest<P: Pixel>(
    src: ImageRef<'_, P>,
    coords: &[[i32; 2]],
    out: &mut [P],
    border: &WarpBorder<P>,
) {
    let (w, h) = (src.width() as i32, src.height() as i32);
    let cval = constant(border);
    let cv = channels(std::slice::from_ref(&cval));
    for (o, &[x, y]) in out.iter_mut().zip(coords) {
        if x >= 0 && y >= 0 && x < w && y < h {
            *o = src.row(y as usize)[x as usize];
        } else {
            let t = tap(src, cv, x as i64, y as i64, border);
            *o = bytemuck::pod_read_unaligned(bytemuck::cast_slice(t));
        }
    }
}

/// Shared 4x4 blend (interior fast path, border slow path).
#[allow(clippy::too_many_arguments)]
#[inline]
fn cubic_blend<P: Pixel>(
    src: ImageRef<'_, P>,
    cv: &[P::Channel],
    ix: i64,
    iy: i64,
    wx: &[f32; 4],
    wy: &[f32; 4],
    w: i32,
    h: i32,
    o: &mut [P::Channel],
    border: &WarpBorder<P>,
) where
    P::Channel: Channel,
{
    let cn = P::CHANNELS;
    if ix >= 1 && iy >= 1 && ix + 2 < w as i64 && iy + 2 < h as i64 {
        let b = (ix as usize - 1) * cn;
        let rows: [&[P::Channel]; 4] =
            std::array::from_fn(|j| &channels(src.row(iy as usize + j - 1))[b..b + 4 * cn]);
        for (c, o) in o.iter_mut().enumerate() {
            let mut s = 0.0;
            for (r, wyj) in rows.iter().zip(wy) {
                let v = r[c].to_f32() * wx[0]
                    + r[cn + c].to_f32() * wx[1]
                    + r[2 * cn + c].to_f32() * wx[2]
                    + r[3 * cn + c].to_f32() * wx[3];
                s += wyj * v;
            }
            *o = P::Channel::from_f32(s);
        }
    } else {
        let t: [[&[P::Channel]; 4]; 4] = std::array::from_fn(|j| {
            std::array::from_fn(|i| tap(src, cv, ix + i as i64 - 1, iy + j as i64 - 1, border))
        });
        for (c, o) in o.iter_mut().enumerate() {
            let mut s = 0.0;
            for (t, wyj) in t.iter().zip(wy) {
                let v = t[0][c].to_f32() * wx[0]
                    + t[1][c].to_f32() * wx[1]
                    + t[2][c].to_f32() * wx[2]
                    + t[3][c].to_f32() * wx[3];
                s += wyj * v;
            }
            *o = P::Channel::from_f32(s);
        }
    }
}

/// Bilinear row: picks the one-channel `u8` AVX2 build, the one-channel
/// loop (compiled for AVX2 where available) or the multi-channel loop.
fn row_linear<P: Pixel, G: CoordSource>(
    src: ImageRef<'_, P>,
    coords: &G,
    y: usize,
    out: &mut [P],
    border: &WarpBorder<P>,
) where
    P::Channel: Channel,
{
    if P::CHANNELS == 1 {
        #[cfg(target_arch = "x86_64")]
        if crate::simd::avx2() {
            if let Some((s8, b8)) = as_gray_u8(src, border) {
                let o8: &mut [u8] = bytemuck::cast_slice_mut(channels_mut(out));
                // SAFETY: `simd::avx2()` checked that the CPU has AVX2.
                return unsafe { avx2::row_linear_u8(s8, coords, y, o8, &b8) };
            }
            // SAFETY: as above.
            return unsafe { avx2::row_linear_gray(src, coords, y, out, border) };
        }
        return row_linear_gray(src, coords, y, out, border);
    }
    let (mut xs, mut ys) = ([0f32; CHUNK], [0f32; CHUNK]);
    for (i, oc) in out.chunks_mut(CHUNK).enumerate() {
        let n = oc.len();
        coords.float(y, i * CHUNK, &mut xs[..n], &mut ys[..n]);
        row_linear_multi(src, &xs[..n], &ys[..n], oc, border);
    }
}

/// `src` and `border` seen as one-channel `u8` when `P` is `u8`.
#[cfg(target_arch = "x86_64")]
fn as_gray_u8<'a, P: Pixel>(
    src: ImageRef<'a, P>,
    border: &WarpBorder<P>,
) -> Option<(ImageRef<'a, u8>, WarpBorder<u8>)>
where
    P::Channel: Channel,
{
    if P::CHANNELS != 1 || !P::Channel::FIXED_POINT || size_of::<P::Channel>() != 1 {
        return None;
    }
    // FIXED_POINT one-byte channels are `u8`: the bytes are the values.
    let bytes: &[u8] = bytemuck::cast_slice(channels(src.buffer()));
    let s8 = ImageRef::from_slice(bytes, src.width(), src.height(), src.stride()).ok()?;
    let b8 = match border {
        WarpBorder::Constant(p) => {
            WarpBorder::Constant(bytemuck::cast_slice::<P, u8>(std::slice::from_ref(p))[0])
        }
        WarpBorder::Replicate => WarpBorder::Replicate,
        WarpBorder::Reflect101 => WarpBorder::Reflect101,
    };
    Some((s8, b8))
}

/// The per-pixel bilinear loop for any channel count.
fn row_linear_multi<P: Pixel>(
    src: ImageRef<'_, P>,
    xs: &[f32],
    ys: &[f32],
    out: &mut [P],
    border: &WarpBorder<P>,
) where
    P::Channel: Channel,
{
    let cn = P::CHANNELS;
    let (w, h) = (src.width() as i32, src.height() as i32);
    let cval = constant(border);
    let cv = channels(std::slice::from_ref(&cval));
    let oc = channels_mut(out);
    for ((o, &x), &y) in oc.chunks_exact_mut(cn).zip(xs).zip(ys) {
        let (ix, iy) = (floor_i32(x), floor_i32(y));
        let (a, b) = (x - ix as f32, y - iy as f32);
        if ix >= 0 && iy >= 0 && ix < w - 1 && iy < h - 1 {
            let s = ix as usize * cn;
            let r0 = &channels(src.row(iy as usize))[s..s + 2 * cn];
            let r1 = &channels(src.row(iy as usize + 1))[s..s + 2 * cn];
            for c in 0..cn {
                let top = r0[c].to_f32() + a * (r0[cn + c].to_f32() - r0[c].to_f32());
                let bot = r1[c].to_f32() + a * (r1[cn + c].to_f32() - r1[c].to_f32());
                o[c] = P::Channel::from_f32(top + b * (bot - top));
            }
        } else {
            let (ix, iy) = (ix as i64, iy as i64);
            let t00 = tap(src, cv, ix, iy, border);
            let t10 = tap(src, cv, ix + 1, iy, border);
            let t01 = tap(src, cv, ix, iy + 1, border);
            let t11 = tap(src, cv, ix + 1, iy + 1, border);
            for c in 0..cn {
                let (v00, v10) = (t00[c].to_f32(), t10[c].to_f32());
                let (v01, v11) = (t01[c].to_f32(), t11[c].to_f32());
                let top = v00 + a * (v10 - v00);
                let bot = v01 + a * (v11 - v01);
                o[c] = P::Channel::from_f32(top + b * (bot - top));
            }
        }
    }
}

const MAGIC: f32 = 12_582_912.0; // 1.5 * 2^23

/// `floor(v)` for finite `|v| < 2^22`, as an integral `f32`.
#[inline(always)]
fn floor_small(v: f32) -> f32 {
    let r = (v + MAGIC) - MAGIC; // round to nearest, ties to even
    r - if r > v { 1.0 } else { 0.0 }
}

/// An integral `f32` with `|v| < 2^22` as `i32` (exact).
#[inline(always)]
fn small_to_i32(v: f32) -> i32 {
    ((v + MAGIC).to_bits() as i32) - 0x4B40_0000
}

/// One bilinear one-channel pixel at sanitised `(x, y)` through the border
/// rule: the same operations as the chunk loops, for their edge pixels.
#[inline]
fn pixel_linear_gray<P: Pixel>(
    src: ImageRef<'_, P>,
    cv: &[P::Channel],
    x: f32,
    y: f32,
    border: &WarpBorder<P>,
) -> P::Channel
where
    P::Channel: Channel,
{
    let (fx, fy) = (floor_small(x), floor_small(y));
    let (ix, iy) = (small_to_i32(fx) as i64, small_to_i32(fy) as i64);
    let (a, b) = (x - fx, y - fy);
    let p00 = tap(src, cv, ix, iy, border)[0].to_f32();
    let p10 = tap(src, cv, ix + 1, iy, border)[0].to_f32();
    let p01 = tap(src, cv, ix, iy + 1, border)[0].to_f32();
    let p11 = tap(src, cv, ix + 1, iy + 1, border)[0].to_f32();
    let top = p00 + a * (p10 - p00);
    let bot = p01 + a * (p11 - p01);
    P::Channel::from_f32(top + b * (bot - top))
}

/// One-channel bilinear row, chunk by chunk, in three passes over each chunk
/// so the position split and the blend vectorise and only the gather is
/// scalar: (1) `floor` and fractions, (2) gather the four taps (border taps
/// through the border rule), (3) blend, round and store. Same arithmetic as
/// the multi-channel loop, so results are identical.
#[inline(always)]
fn row_linear_gray<P: Pixel, G: CoordSource>(
    src: ImageRef<'_, P>,
    coords: &G,
    y: usize,
    out: &mut [P],
    border: &WarpBorder<P>,
) where
    P::Channel: Channel,
{
    const N: usize = CHUNK;
    let (w, h) = (src.width() as i32, src.height() as i32);
    let cval = constant(border);
    let cv = channels(std::slice::from_ref(&cval));
    let data = channels(src.buffer());
    let stride = src.stride();
    let (mut xs, mut ys) = ([0f32; N], [0f32; N]);
    if data.len() >= u32::MAX as usize {
        // Offsets would not fit the u32 fast path: use the general loop.
        for (i, oo) in out.chunks_mut(N).enumerate() {
            let n = oo.len();
            coords.float(y, i * N, &mut xs[..n], &mut ys[..n]);
            row_linear_multi(src, &xs[..n], &ys[..n], oo, border);
        }
        return;
    }
    let oc = channels_mut(out);
    let mut off = [0u32; N];
    let mut ok = [false; N];
    let mut ix = [0i32; N];
    let mut iy = [0i32; N];
    let mut fa = [0f32; N];
    let mut fb = [0f32; N];
    // Taps stay in the channel type until the (vectorised) blend pass.
    let zero = P::Channel::default();
    let mut v00 = [zero; N];
    let mut v10 = [zero; N];
    let mut v01 = [zero; N];
    let mut v11 = [zero; N];
    for (ci, oo) in oc.chunks_mut(N).enumerate() {
        let n = oo.len();
        coords.float(y, ci * N, &mut xs[..n], &mut ys[..n]);
        for (((((&x, &y), xi), yi), a), b) in xs[..n]
            .iter()
            .zip(&ys[..n])
            .zip(&mut ix[..n])
            .zip(&mut iy[..n])
            .zip(&mut fa[..n])
            .zip(&mut fb[..n])
        {
            // Positions come sanitised (finite, |v| <= FAR < 2^22), so floor and
            // the integer conversion can use the 1.5 * 2^23 trick: pure float
            // adds and bit operations, which vectorise (`as i32` does not).
            let (fx, fy) = (floor_small(x), floor_small(y));
            *xi = small_to_i32(fx);
            *yi = small_to_i32(fy);
            *a = x - fx;
            *b = y - fy;
        }
        // Interior test and buffer offset, branch-free (vectorises).
        for (((&x, &y), o), k) in ix[..n]
            .iter()
            .zip(&iy[..n])
            .zip(&mut off[..n])
            .zip(&mut ok[..n])
        {
            let inside = (x >= 0) & (y >= 0) & (x < w - 1) & (y < h - 1);
            *k = inside;
            *o = if inside {
                y as u32 * stride as u32 + x as u32
            } else {
                0
            };
        }
        for i in 0..n {
            if ok[i] {
                let o = off[i] as usize;
                // `ok[i]` means 0 <= x < w - 1 and 0 <= y < h - 1, so the largest
                // index o + stride + 1 = (y + 1) stride + x + 1 is at most
                // (h - 1) stride + w - 1 < data.len(): the optimiser sees the
                // four loads through one bounds check.
                let r = &data[o..o + stride + 2];
                v00[i] = r[0];
                v10[i] = r[1];
                v01[i] = r[stride];
                v11[i] = r[stride + 1];
            } else {
                let (x, y) = (ix[i] as i64, iy[i] as i64);
                v00[i] = tap(src, cv, x, y, border)[0];
                v10[i] = tap(src, cv, x + 1, y, border)[0];
                v01[i] = tap(src, cv, x, y + 1, border)[0];
                v11[i] = tap(src, cv, x + 1, y + 1, border)[0];
            }
        }
        for i in 0..n {
            let (p00, p10) = (v00[i].to_f32(), v10[i].to_f32());
            let (p01, p11) = (v01[i].to_f32(), v11[i].to_f32());
            let top = p00 + fa[i] * (p10 - p00);
            let bot = p01 + fa[i] * (p11 - p01);
            oo[i] = P::Channel::from_f32(top + fb[i] * (bot - top));
        }
    }
}

/// The AVX2 builds of the bilinear rows.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::*;
    use std::arch::x86_64::*;

    /// [`super::row`] compiled for AVX2 and FMA.
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn row<P: Pixel, G: CoordSource>(
        src: ImageRef<'_, P>,
        coords: &G,
        y: usize,
        out: &mut [P],
        interp: Interpolation,
        border: &WarpBorder<P>,
    ) where
        P::Channel: Channel,
    {
        super::row_impl(src, coords, y, out, interp, border)
    }

    /// [`super::row_linear_gray`] compiled for AVX2 (8-wide position and
    /// blend passes); same operations, so the same results.
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn row_linear_gray<P: Pixel, G: CoordSource>(
        src: ImageRef<'_, P>,
        coords: &G,
        y: usize,
        out: &mut [P],
        border: &WarpBorder<P>,
    ) where
        P::Channel: Channel,
    {
        super::row_linear_gray(src, coords, y, out, border)
    }

    /// One-channel `u8` bilinear, 8 pixels per step: floor and fractions in
    /// `f32` vectors, the shuffled taps of [`local_taps`] where the cells lie
    /// close together, else an interior test and two 4-byte gathers per 8 pixels
    /// (bytes `v00 v10` of the top row and `v01 v11` of the bottom row in the
    /// low half of each lane), the blend `t + b (u - t)` with
    /// `t = v00 + a (v10 - v00)`, `u = v01 + a (v11 - v01)` as separate
    /// multiplies and adds, rounding ties-to-even (`vcvtps2dq` in the default
    /// rounding mode) and saturation. With a constant border, lanes whose
    /// four taps all fall outside take the constant in the vector (what the
    /// blend of four copies of it gives); other lanes outside the interior
    /// (their gathers are masked off) and the last `< 8` pixels go through
    /// [`pixel_linear_gray`]: the same operations, so the output equals the
    /// portable loop's.
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn row_linear_u8<G: CoordSource>(
        src: ImageRef<'_, u8>,
        coords: &G,
        y: usize,
        out: &mut [u8],
        border: &WarpBorder<u8>,
    ) {
        let data = src.buffer();
        let stride = src.stride();
        let (w, h) = (src.width(), src.height());
        // The gathers read bytes o..o + 4 and o + stride..o + stride + 4.
        let Some(lim) = data.len().checked_sub(stride + 4) else {
            return super::row_linear_gray(src, coords, y, out, border);
        };
        if data.len() > i32::MAX as usize {
            return super::row_linear_gray(src, coords, y, out, border);
        }
        let cval = constant(border);
        let cvec = match border {
            WarpBorder::Constant(_) => Some(_mm256_set1_epi32(cval as i32)),
            _ => None,
        };
        let (wf, hf) = (w as f32, h as f32);
        let (mut xs, mut ys) = ([0f32; CHUNK], [0f32; CHUNK]);
        let wm1 = _mm256_set1_epi32(w as i32 - 1);
        let hm1 = _mm256_set1_epi32(h as i32 - 1);
        let vlim = _mm256_set1_epi32(lim as i32 + 1);
        let vstride = _mm256_set1_epi32(stride as i32);
        let neg1 = _mm256_set1_epi32(-1);
        let bytes = _mm256_set1_epi32(0xFF);
        let order = _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7);
        // Rows along a line whose 8-pixel groups always fit `local_taps`'
        // window: 7 |dx| < 13 and 7 |dy| < 0.99 bound the spread of the
        // floors of 8 consecutive positions by 14 columns and 1 row.
        let linear = coords
            .row_step()
            .is_some_and(|(dx, dy)| 7.0 * dx.abs() < 13.0 && 7.0 * dy.abs() < 0.99);
        for (ci, oc) in out.chunks_mut(CHUNK).enumerate() {
            let n = oc.len();
            coords.float(y, ci * CHUNK, &mut xs[..n], &mut ys[..n]);
            let mut i = 0;
            if linear && n >= 8 {
                // Every position of the chunk lies between its first and last
                // (a line), so one test of the ends, with a pixel of margin
                // for the rounding of each position, puts every group's
                // window (columns bx..bx + 16, rows by..by + 3) inside.
                let (x0, x1, y0, y1) = (xs[0], xs[n - 1], ys[0], ys[n - 1]);
                let inside = x0.min(x1) >= 1.0
                    && x0.max(x1) + 17.0 <= w as f32
                    && y0.min(y1) >= 1.0
                    && y0.max(y1) + 4.0 <= h as f32;
                if inside {
                    // One group of 8 as rounded i32 lanes.
                    let group = |i: usize| {
                        let (ix, iy, a, b) = cells8(&xs[i..i + 8], &ys[i..i + 8]);
                        let (d, bx, by) = window_base(ix, iy);
                        // SAFETY: the chunk test above: 0 <= bx, bx + 16 <= w,
                        // 0 <= by, by + 3 <= h, and (`linear`) every lane within
                        // 14 columns and 1 row of (bx, by).
                        let (p00, d0, p01, d1) = unsafe { window_taps(data, stride, bx, by, d) };
                        blend_i32(p00, d0, p01, d1, a, b)
                    };
                    while i + 32 <= n {
                        let (r0, r1, r2, r3) =
                            (group(i), group(i + 8), group(i + 16), group(i + 24));
                        // SAFETY: i + 32 <= n = oc.len(): 32 bytes of `oc`.
                        unsafe { store32(oc.as_mut_ptr().add(i), r0, r1, r2, r3, order) };
                        i += 32;
                    }
                    while i + 8 <= n {
                        let v = pack8(group(i), order);
                        oc[i..i + 8].copy_from_slice(&v.to_le_bytes());
                        i += 8;
                    }
                }
            }
            // The lanes of a group that `local_taps` does not cover: the
            // interior ones by gathers, with their mask.
            let gathered = |ix: __m256i, iy: __m256i, a: __m256, b: __m256| -> (__m256i, i32) {
                let (p00, d0, p01, d1, mask) = {
                    let off = _mm256_add_epi32(_mm256_mullo_epi32(iy, vstride), ix);
                    // 0 <= ix < w - 1, 0 <= iy < h - 1, off <= lim.
                    let inside = _mm256_and_si256(
                        _mm256_and_si256(_mm256_cmpgt_epi32(ix, neg1), _mm256_cmpgt_epi32(wm1, ix)),
                        _mm256_and_si256(
                            _mm256_and_si256(
                                _mm256_cmpgt_epi32(iy, neg1),
                                _mm256_cmpgt_epi32(hm1, iy),
                            ),
                            _mm256_cmpgt_epi32(vlim, off),
                        ),
                    );
                    let mask = _mm256_movemask_ps(_mm256_castsi256_ps(inside));
                    if mask == 0 {
                        return (_mm256_setzero_si256(), 0);
                    }
                    let (g0, g1) = {
                        // SAFETY: the gathers read only lanes whose `inside` bit is set
                        // (masked lanes keep 0 and touch no memory); for those
                        // 0 <= off and off + stride + 4 <= data.len() (off <= lim), so
                        // both read only bytes of `data` (gathers need no alignment).
                        // (Scalar two-byte loads instead measured 10% slower here.)
                        unsafe {
                            let base = data.as_ptr() as *const i32;
                            let z = _mm256_setzero_si256();
                            (
                                _mm256_mask_i32gather_epi32::<1>(z, base, off, inside),
                                _mm256_mask_i32gather_epi32::<1>(
                                    z,
                                    base,
                                    _mm256_add_epi32(off, vstride),
                                    inside,
                                ),
                            )
                        }
                    };
                    let (q00, q01) = (_mm256_and_si256(g0, bytes), _mm256_and_si256(g1, bytes));
                    let q10 = _mm256_and_si256(_mm256_srli_epi32::<8>(g0), bytes);
                    let q11 = _mm256_and_si256(_mm256_srli_epi32::<8>(g1), bytes);
                    (
                        _mm256_cvtepi32_ps(q00),
                        _mm256_cvtepi32_ps(_mm256_sub_epi32(q10, q00)),
                        _mm256_cvtepi32_ps(q01),
                        _mm256_cvtepi32_ps(_mm256_sub_epi32(q11, q01)),
                        mask,
                    )
                };
                (blend_i32(p00, d0, p01, d1, a, b), mask)
            };
            // One group of 8: the rounded lanes and the mask of the lanes
            // they hold (the others take the border rule afterwards; mask 0:
            // no lane reads the interior, e.g. a constant border around a warp).
            let group = |i: usize| -> (__m256i, i32) {
                let (ix, iy, a, b) = cells8(&xs[i..i + 8], &ys[i..i + 8]);
                let (p00, d0, p01, d1, mask) =
                    if let Some((p00, d0, p01, d1)) = local_taps(data, stride, w, h, ix, iy) {
                        (p00, d0, p01, d1, 0xFF)
                    } else {
                        // Lanes wholly outside a constant border blend four
                        // copies of the constant: the constant, set here in the
                        // vector rather than one by one afterwards.
                        let far = far_lanes(&xs[i..i + 8], &ys[i..i + 8], wf, hf);
                        if let Some(cv) = cvec
                            && _mm256_movemask_ps(far) == 0xFF
                        {
                            return (cv, 0xFF);
                        }
                        let (r, mask) = gathered(ix, iy, a, b);
                        return match cvec {
                            Some(cv) => {
                                let far = _mm256_castps_si256(far);
                                let r = _mm256_blendv_epi8(r, cv, far);
                                (r, mask | _mm256_movemask_ps(_mm256_castsi256_ps(far)))
                            }
                            None => (r, mask),
                        };
                    };
                (blend_i32(p00, d0, p01, d1, a, b), mask)
            };
            // Lanes at or beyond the edge: the border rule, one by one.
            let fix = |oc: &mut [u8], i: usize, mask: i32| {
                if mask != 0xFF {
                    for k in (0..8).filter(|k| mask & (1 << k) == 0) {
                        oc[i + k] = edge_pixel_u8(src, cval, xs[i + k], ys[i + k], border);
                    }
                }
            };
            // Four groups per 32-byte store, then their border lanes.
            while i + 32 <= n {
                let (g0, g1, g2, g3) = (group(i), group(i + 8), group(i + 16), group(i + 24));
                // SAFETY: i + 32 <= n = oc.len(): 32 bytes of `oc`.
                unsafe { store32(oc.as_mut_ptr().add(i), g0.0, g1.0, g2.0, g3.0, order) };
                for (k, mask) in [g0.1, g1.1, g2.1, g3.1].into_iter().enumerate() {
                    fix(oc, i + 8 * k, mask);
                }
                i += 32;
            }
            while i + 8 <= n {
                let (r, mask) = group(i);
                oc[i..i + 8].copy_from_slice(&pack8(r, order).to_le_bytes());
                fix(oc, i, mask);
                i += 8;
            }
            for k in i..n {
                oc[k] = edge_pixel_u8(src, cval, xs[k], ys[k], border);
            }
        }
    }

    /// The taps of 8 pixels whose cells lie close together, without a
    /// gather, as `(p00, p10 - p00, p01, p11 - p01)` in `f32`: when every
    /// `ix` is within `bx..=bx + 14` and every `iy` within `by..=by + 1`
    /// (`bx`, `by` the smaller of lanes 0 and 7, as in any warp that does not
    /// shrink the image by more than about 2 along the row) and the window is
    /// interior (`0 <= bx`, `bx + 16 <= w`, `0 <= by`, `by + 3 <= h`, so
    /// every lane is), the taps are bytes of three 16-byte loads at column
    /// `bx` of rows `by`, `by + 1`, `by + 2`: one byte shuffle per row picks
    /// each pixel's pair `(v(ix), v(ix + 1))`, a blend picks its row. The
    /// same bytes as the gathers, so the same results. `None` (the caller
    /// tests each lane and gathers) otherwise.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn local_taps(
        data: &[u8],
        stride: usize,
        w: usize,
        h: usize,
        ix: __m256i,
        iy: __m256i,
    ) -> Option<(__m256, __m256, __m256, __m256)> {
        let (d, bx, by) = window_base(ix, iy);
        // With `data` the view's buffer, `(h - 1) * stride + w` bytes,
        // these two put the three rows' 16 bytes in it too:
        // `(by + 2) * stride + bx + 16 <= (h - 1) * stride + w`.
        if bx + 16 > w || by + 3 > h {
            return None;
        }
        debug_assert!((by + 2) * stride + bx + 16 <= data.len());
        let lim = _mm256_setr_epi16(14, 14, 14, 14, 1, 1, 1, 1, 14, 14, 14, 14, 1, 1, 1, 1);
        // Unsigned 0 <= dx <= 14 and 0 <= dy <= 1.
        if _mm256_movemask_epi8(_mm256_cmpeq_epi16(_mm256_max_epu16(d, lim), lim)) != -1 {
            return None;
        }
        // SAFETY: checked just above: the window lies in the image and in
        // `data`, and every lane within 14 columns and 1 row of (bx, by).
        Some(unsafe { window_taps(data, stride, bx, by, d) })
    }

    /// The lanes of 8 positions whose four taps all fall outside a `w x h`
    /// image: `!(x >= -1 && x < w && y >= -1 && y < h)` (all bits set), the
    /// test of [`edge_pixel_u8`]'s shortcut.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn far_lanes(xs: &[f32], ys: &[f32], w: f32, h: f32) -> __m256 {
        assert!(xs.len() >= 8 && ys.len() >= 8);
        // SAFETY: both slices hold at least 8 floats (asserted).
        let (x, y) = unsafe { (_mm256_loadu_ps(xs.as_ptr()), _mm256_loadu_ps(ys.as_ptr())) };
        let m1 = _mm256_set1_ps(-1.0);
        let inside = _mm256_and_ps(
            _mm256_and_ps(
                _mm256_cmp_ps::<_CMP_GE_OQ>(x, m1),
                _mm256_cmp_ps::<_CMP_LT_OQ>(x, _mm256_set1_ps(w)),
            ),
            _mm256_and_ps(
                _mm256_cmp_ps::<_CMP_GE_OQ>(y, m1),
                _mm256_cmp_ps::<_CMP_LT_OQ>(y, _mm256_set1_ps(h)),
            ),
        );
        _mm256_xor_ps(inside, _mm256_castsi256_ps(_mm256_set1_epi32(-1)))
    }

    /// The cells of 8 positions: `(floor x, floor y)` as `i32` lanes and
    /// the fractions `(x - floor x, y - floor y)`.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn cells8(xs: &[f32], ys: &[f32]) -> (__m256i, __m256i, __m256, __m256) {
        assert!(xs.len() >= 8 && ys.len() >= 8);
        // SAFETY: both slices hold at least 8 floats (asserted).
        let (x, y) = unsafe { (_mm256_loadu_ps(xs.as_ptr()), _mm256_loadu_ps(ys.as_ptr())) };
        let (fx, fy) = (_mm256_floor_ps(x), _mm256_floor_ps(y));
        (
            _mm256_cvtps_epi32(fx),
            _mm256_cvtps_epi32(fy),
            _mm256_sub_ps(x, fx),
            _mm256_sub_ps(y, fy),
        )
    }

    /// The window corner of 8 cells, `bx`, `by`: the smaller of lanes 0
    /// and 7 of `ix` and `iy` (the row's ends; negative values become huge,
    /// so they fail any window test), and the lanes' offsets from it as
    /// `i16` lanes (per 128-bit half: dx of 4 pixels, then dy of the same
    /// 4; saturated, so anything out of range stays out of range).
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn window_base(ix: __m256i, iy: __m256i) -> (__m256i, usize, usize) {
        let (l0, l7) = (_mm256_setzero_si256(), _mm256_set1_epi32(7));
        let bxv = _mm256_min_epi32(
            _mm256_permutevar8x32_epi32(ix, l0),
            _mm256_permutevar8x32_epi32(ix, l7),
        );
        let byv = _mm256_min_epi32(
            _mm256_permutevar8x32_epi32(iy, l0),
            _mm256_permutevar8x32_epi32(iy, l7),
        );
        (
            _mm256_packs_epi32(_mm256_sub_epi32(ix, bxv), _mm256_sub_epi32(iy, byv)),
            _mm256_cvtsi256_si32(bxv) as u32 as usize,
            _mm256_cvtsi256_si32(byv) as u32 as usize,
        )
    }

    /// The taps of [`local_taps`] once its window is known to be valid.
    ///
    /// # Safety
    /// `d` is [`window_base`]'s offsets for the corner `(bx, by)`;
    /// `bx + 16 <= stride`, `(by + 2) * stride + bx + 16 <= data.len()`,
    /// and every lane's `ix - bx` is in `0..=14` and `iy - by` in `0..=1`
    /// (the bytes read are three 16-byte loads at column `bx` of rows
    /// `by..by + 3`).
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn window_taps(
        data: &[u8],
        stride: usize,
        bx: usize,
        by: usize,
        d: __m256i,
    ) -> (__m256, __m256, __m256, __m256) {
        let (o0, o2) = (by * stride + bx, (by + 2) * stride + bx);
        debug_assert!(o2 + 16 <= data.len());
        // Quarters dx0-3, dy0-3, dx4-7, dy4-7 -> dx0-7 | dy0-7.
        let d = _mm256_permute4x64_epi64::<0b11_01_10_00>(d);
        let (dx16, dy16) = (_mm256_castsi256_si128(d), _mm256_extracti128_si256::<1>(d));
        let one = _mm_set1_epi16(1);
        // Bytes 2k, 2k + 1: dx_k, dx_k + 1 (at most 15).
        let idx = _mm_or_si128(dx16, _mm_slli_epi16::<8>(_mm_add_epi16(dx16, one)));
        let sel = _mm_cmpeq_epi16(dy16, one);
        // SAFETY: o0 < o0 + stride < o2 and o2 + 16 <= data.len() (the
        // caller's contract), so the three 16-byte unaligned loads read
        // bytes of `data`.
        let (r0, r1, r2) = unsafe {
            let p = data.as_ptr();
            (
                _mm_loadu_si128(p.add(o0) as *const __m128i),
                _mm_loadu_si128(p.add(o0 + stride) as *const __m128i),
                _mm_loadu_si128(p.add(o2) as *const __m128i),
            )
        };
        let (t0, t1, t2) = (
            _mm_shuffle_epi8(r0, idx),
            _mm_shuffle_epi8(r1, idx),
            _mm_shuffle_epi8(r2, idx),
        );
        // Per pixel: u16 lanes (v00, v10) of its top row, (v01, v11) of the bottom.
        let g0 = _mm256_cvtepu8_epi16(_mm_blendv_epi8(t0, t1, sel));
        let g1 = _mm256_cvtepu8_epi16(_mm_blendv_epi8(t1, t2, sel));
        let lo = _mm256_set1_epi32(0xFFFF);
        // `vpmaddwd` with (-1, 1): the high u16 minus the low one.
        let diff = _mm256_set1_epi32(0x0001_FFFF);
        (
            _mm256_cvtepi32_ps(_mm256_and_si256(g0, lo)),
            _mm256_cvtepi32_ps(_mm256_madd_epi16(g0, diff)),
            _mm256_cvtepi32_ps(_mm256_and_si256(g1, lo)),
            _mm256_cvtepi32_ps(_mm256_madd_epi16(g1, diff)),
        )
    }

    /// The blend `t + b (u - t)`, `t = p00 + a d0`, `u = p01 + a d1`,
    /// rounded ties-to-even to `i32` lanes in 0..=255. `d0 = p10 - p00` is
    /// exact in `f32` for bytes, so it is the portable loop's difference of
    /// the converted taps.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn blend_i32(
        p00: __m256,
        d0: __m256,
        p01: __m256,
        d1: __m256,
        a: __m256,
        b: __m256,
    ) -> __m256i {
        let t = _mm256_add_ps(p00, _mm256_mul_ps(a, d0));
        let u = _mm256_add_ps(p01, _mm256_mul_ps(a, d1));
        let r = _mm256_add_ps(t, _mm256_mul_ps(b, _mm256_sub_ps(u, t)));
        // A convex blend of bytes, rounded monotonically, lies in
        // 0..=255: no clamp before the conversion (and the packs saturate).
        _mm256_cvtps_epi32(r)
    }

    /// 4 groups of 8 `i32` lanes in 0..=255 as 32 bytes at `dst`: after
    /// the packs, dwords 0, 4, 1, 5, 2, 6, 3, 7 (`order`) hold the 32
    /// pixels in order.
    ///
    /// # Safety
    /// `dst` is valid for writes of 32 bytes.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn store32(
        dst: *mut u8,
        r0: __m256i,
        r1: __m256i,
        r2: __m256i,
        r3: __m256i,
        order: __m256i,
    ) {
        let p = _mm256_packus_epi16(_mm256_packus_epi32(r0, r1), _mm256_packus_epi32(r2, r3));
        let p = _mm256_permutevar8x32_epi32(p, order);
        // SAFETY: the caller's contract (unaligned store).
        unsafe { _mm256_storeu_si256(dst as *mut __m256i, p) };
    }

    /// 8 `i32` lanes in 0..=255 as 8 bytes: after the two packs, lane 0
    /// holds r0..r3 in its low dword and lane 1 r4..r7; `order` gathers them.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn pack8(r: __m256i, order: __m256i) -> u64 {
        let p = _mm256_packus_epi16(_mm256_packus_epi32(r, r), _mm256_setzero_si256());
        let p = _mm256_permutevar8x32_epi32(p, order);
        _mm256_extract_epi64::<0>(p) as u64
    }

    /// [`pixel_linear_gray`] with a shortcut for a constant border: a position
    /// whose four taps all fall outside blends four copies of the constant,
    /// which gives the constant exactly.
    #[inline]
    fn edge_pixel_u8(
        src: ImageRef<'_, u8>,
        cval: u8,
        x: f32,
        y: f32,
        border: &WarpBorder<u8>,
    ) -> u8 {
        if let WarpBorder::Constant(_) = border {
            let (w, h) = (src.width() as f32, src.height() as f32);
            if !(x >= -1.0 && x < w && y >= -1.0 && y < h) {
                return cval;
            }
        }
        pixel_linear_gray(src, std::slice::from_ref(&cval), x, y, border)
    }
}

/// Bicubic from exact float positions.
pub(crate) fn row_cubic_float<P: Pixel>(
    src: ImageRef<'_, P>,
    xs: &[f32],
    ys: &[f32],
    out: &mut [P],
    border: &WarpBorder<P>,
    a: f32,
) where
    P::Channel: Channel,
{
    let cn = P::CHANNELS;
    let (w, h) = (src.width() as i32, src.height() as i32);
    let cval = constant(border);
    let cv = channels(std::slice::from_ref(&cval));
    let oc = channels_mut(out);
    for ((o, &x), &y) in oc.chunks_exact_mut(cn).zip(xs).zip(ys) {
        let (ix, iy) = (floor_i32(x), floor_i32(y));
        let wx = cubic_weights(x - ix as f32, a);
        let wy = cubic_weights(y - iy as f32, a);
        cubic_blend(src, cv, ix as i64, iy as i64, &wx, &wy, w, h, o, border);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Rect;
    use crate::image::Image;

    #[test]
    fn small_floor_and_conversion_are_exact() {
        for v in [
            -FAR,
            -3.5,
            -3.0,
            -2.75,
            -0.5,
            -0.0,
            0.0,
            0.25,
            0.5,
            1.0,
            2.5,
            3.999,
            FAR,
            4_194_303.0,
        ] {
            assert_eq!(floor_small(v), v.floor(), "{v}");
            assert_eq!(small_to_i32(floor_small(v)), v.floor() as i32, "{v}");
        }
    }

    /// Positions of row 0 from a list (sanitised as the real sources do).
    struct List(Vec<[f32; 2]>);

    impl CoordSource for List {
        fn nearest(&self, _: usize, x0: usize, out: &mut [[i32; 2]]) {
            for (o, p) in out.iter_mut().zip(&self.0[x0..]) {
                *o = [floor_i32(sanitize(p[0])), floor_i32(sanitize(p[1]))];
            }
        }
        fn float(&self, _: usize, x0: usize, xs: &mut [f32], ys: &mut [f32]) {
            for ((ox, oy), p) in xs.iter_mut().zip(ys.iter_mut()).zip(&self.0[x0..]) {
                *ox = sanitize(p[0]);
                *oy = sanitize(p[1]);
            }
        }
    }

    fn positions(n: usize, w: f32, h: f32, seed: u32) -> Vec<[f32; 2]> {
        let mut s = seed;
        let mut rnd = || {
            s = s.wrapping_mul(1664525).wrapping_add(1013904223);
            (s >> 8) as f32 / (1 << 24) as f32
        };
        let mut v: Vec<[f32; 2]> = (0..n)
            .map(|_| [rnd() * (w + 6.0) - 3.0, rnd() * (h + 6.0) - 3.0])
            .collect();
        // Specials: NaN, huge, exact edges, -0.0, the last interior cell.
        let specials = [
            [f32::NAN, 1.0],
            [1e30, -1e30],
            [w - 1.0, h - 1.0],
            [0.0, 0.0],
            [-0.0, 0.5],
            [w - 1.5, h - 1.5],
            [w - 2.0, h - 2.0],
            [-1.0, -1.0],
        ];
        for (k, p) in specials.into_iter().enumerate() {
            if k * 7 < v.len() {
                v[k * 7] = p;
            }
        }
        v
    }

    /// Straight from the definition, in f64 (the plain reference).
    fn plain(src: ImageRef<'_, u8>, p: [f32; 2], border: &WarpBorder<u8>) -> u8 {
        let cv = [constant(border)];
        let (x, y) = (sanitize(p[0]) as f64, sanitize(p[1]) as f64);
        let (ix, iy) = (x.floor(), y.floor());
        let (a, b) = (x - ix, y - iy);
        let (ix, iy) = (ix as i64, iy as i64);
        let t = |dx, dy| tap(src, &cv, ix + dx, iy + dy, border)[0] as f64;
        let v = (1.0 - a) * (1.0 - b) * t(0, 0)
            + a * (1.0 - b) * t(1, 0)
            + (1.0 - a) * b * t(0, 1)
            + a * b * t(1, 1);
        v.round_ties_even() as u8
    }

    #[test]
    fn every_bilinear_path_equals_the_general_loop_and_the_definition() {
        let big = Image::<u8>::from_fn(40, 30, |x, y| ((x * 73 + y * 151) % 251) as u8).unwrap();
        let views = [
            big.view(Rect::new(3, 2, 33, 21)).unwrap(), // stride > width
            big.view(Rect::new(39, 29, 1, 1)).unwrap(), // 1x1 at the buffer's end
            big.view(Rect::new(0, 0, 2, 2)).unwrap(),
            big.view(Rect::new(5, 3, 1, 9)).unwrap(),
            big.view(Rect::new(5, 3, 11, 1)).unwrap(),
            big.view(Rect::new(30, 20, 10, 10)).unwrap(), // ends at the buffer's end
            big.as_ref(),
        ];
        for (vi, src) in views.into_iter().enumerate() {
            let (w, h) = (src.width() as f32, src.height() as f32);
            for n in [0, 1, 7, 8, 9, 63, 64, 65, 150] {
                let list = List(positions(n, w, h, 99 + n as u32 + 1000 * vi as u32));
                let (xs, ys): (Vec<f32>, Vec<f32>) = list
                    .0
                    .iter()
                    .map(|p| (sanitize(p[0]), sanitize(p[1])))
                    .unzip();
                for border in [
                    WarpBorder::Constant(7),
                    WarpBorder::Replicate,
                    WarpBorder::Reflect101,
                ] {
                    let mut general = vec![0u8; n];
                    row_linear_multi(src, &xs, &ys, &mut general, &border);
                    let mut auto = vec![0u8; n];
                    row(src, &list, 0, &mut auto, Interpolation::Bilinear, &border);
                    assert_eq!(auto, general, "view {vi}, n {n}, {border:?}");
                    let mut portable = vec![0u8; n];
                    crate::simd::with_portable(|| {
                        row(
                            src,
                            &list,
                            0,
                            &mut portable,
                            Interpolation::Bilinear,
                            &border,
                        )
                    });
                    assert_eq!(portable, general, "view {vi}, n {n}, {border:?}");
                    #[cfg(target_arch = "x86_64")]
                    if crate::simd::avx2_available() {
                        let mut v = vec![0u8; n];
                        // SAFETY: the CPU has AVX2 (checked just above).
                        unsafe { avx2::row_linear_u8(src, &list, 0, &mut v, &border) };
                        assert_eq!(v, general, "avx2 u8: view {vi}, n {n}, {border:?}");
                        let mut g = vec![0u8; n];
                        // SAFETY: as above.
                        unsafe { avx2::row_linear_gray(src, &list, 0, &mut g, &border) };
                        assert_eq!(g, general, "avx2 gray: view {vi}, n {n}, {border:?}");
                    }
                    // f32 blending vs f64: a rounding tie may flip, nothing more.
                    let mut flips = 0;
                    for (p, &g) in list.0.iter().zip(&general) {
                        let d = (plain(src, *p, &border) as i32 - g as i32).abs();
                        assert!(d <= 1, "view {vi}, {p:?}, {border:?}");
                        flips += d as usize;
                    }
                    assert!(flips * 20 <= n.max(20), "view {vi}: {flips} of {n}");
                }
            }
        }
    }

    /// Positions along a line, as an affine warp's row gives them: the
    /// shuffle taps of the AVX2 row (cells close together) take most blocks.
    #[test]
    fn warp_like_rows_equal_the_general_loop() {
        let big = Image::<u8>::from_fn(70, 40, |x, y| ((x * 73 + y * 151) % 251) as u8).unwrap();
        let views = [
            big.as_ref(),
            big.view(Rect::new(3, 2, 60, 30)).unwrap(),
            big.view(Rect::new(50, 30, 20, 10)).unwrap(), // ends at the buffer's end
            big.view(Rect::new(0, 38, 70, 2)).unwrap(),
        ];
        for (vi, src) in views.into_iter().enumerate() {
            let (w, h) = (src.width() as f32, src.height() as f32);
            for (k, &(step, angle)) in [
                (1.0f32, 0.0f32),
                (0.9045, -0.1),
                (1.1, 0.3),
                (-0.95, 0.05),
                (1.9, 0.2),
                (2.5, 0.0),
                (0.5, 1.2),
                (1.0, 3.0),
            ]
            .iter()
            .enumerate()
            {
                for start in 0..12 {
                    let (x0, y0) = (
                        -3.0 + (start as f32 * 7.3) % (w + 3.0),
                        -1.5 + (start as f32 * 3.7 + k as f32) % (h + 2.0),
                    );
                    let (dx, dy) = (step * angle.cos(), step * angle.sin());
                    let pts: Vec<[f32; 2]> = (0..130)
                        .map(|i| [x0 + dx * i as f32, y0 + dy * i as f32])
                        .collect();
                    let (xs, ys): (Vec<f32>, Vec<f32>) = pts.iter().map(|p| (p[0], p[1])).unzip();
                    let list = List(pts);
                    for border in [WarpBorder::Constant(7), WarpBorder::Replicate] {
                        let mut general = vec![0u8; 130];
                        row_linear_multi(src, &xs, &ys, &mut general, &border);
                        for path in crate::simd::paths() {
                            let _pinned = crate::simd::force(path);
                            let mut auto = vec![0u8; 130];
                            row(src, &list, 0, &mut auto, Interpolation::Bilinear, &border);
                            assert_eq!(auto, general, "{path:?} view {vi}, line {k}/{start}");
                        }
                    }
                }
            }
        }
    }

    /// Rows of real affine and perspective sources (positions along lines
    /// and curves, as the warps give them): equal to the general loop on
    /// the positions the sources' `float` gives, on every path, for maps that
    /// zoom, shrink, rotate and leave the image (edge lanes, blocks wholly
    /// outside, the last `< 8` pixels, a perspective row through `w = 0`).
    #[test]
    fn affine_and_perspective_rows_equal_the_general_loop_on_every_path() {
        let affine = [
            [[0.9045, -0.0903, 3.25], [0.0903, 0.9045, -2.5]],
            [[1.0, 0.0, -0.5], [0.0, 1.0, 0.25]],
            [[-1.3, 0.2, 95.0], [0.05, 1.1, -4.0]],
            [[2.7, 0.3, -20.0], [0.6, 0.4, 1.0]],
            [[0.31, 0.0, 1e9], [0.0, 0.31, 0.0]],
        ];
        for (mi, m) in affine.into_iter().enumerate() {
            rows_equal_the_general_loop(&super::super::AffineCoords { m }, mi);
        }
        let perspective = [
            [
                [1.02, 0.05, -8.0],
                [-0.03, 0.98, 6.0],
                [6.0e-4, -4.0e-4, 1.0],
            ],
            [[0.9, 0.0, 2.0], [0.1, 1.1, -3.0], [0.0, 0.0, 1.0]],
            // w = 1 - x / 32 is 0 at column 32 of every row.
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0 / 32.0, 0.0, 1.0]],
        ];
        for (mi, m) in perspective.into_iter().enumerate() {
            rows_equal_the_general_loop(&super::super::PerspectiveCoords { m }, 10 + mi);
        }
    }

    fn rows_equal_the_general_loop<G: CoordSource>(coords: &G, mi: usize) {
        let big = Image::<u8>::from_fn(90, 40, |x, y| ((x * 73 + y * 151) % 251) as u8).unwrap();
        let src = big.view(Rect::new(4, 3, 80, 33)).unwrap();
        for n in [0usize, 5, 8, 64, 71, 130] {
            for y in [0usize, 7, 30] {
                let (mut xs, mut ys) = (vec![0f32; n], vec![0f32; n]);
                coords.float(y, 0, &mut xs, &mut ys);
                for border in [WarpBorder::Constant(7), WarpBorder::Replicate] {
                    let mut general = vec![0u8; n];
                    row_linear_multi(src, &xs, &ys, &mut general, &border);
                    for path in crate::simd::paths() {
                        let _pinned = crate::simd::force(path);
                        let mut got = vec![0u8; n];
                        row(src, coords, y, &mut got, Interpolation::Bilinear, &border);
                        assert_eq!(got, general, "{path:?} map {mi}, n {n}, y {y}");
                    }
                }
            }
        }
    }

    #[test]
    fn float_images_take_the_same_path_results() {
        let big =
            Image::<f32>::from_fn(20, 15, |x, y| ((x * 37 + y * 11) % 97) as f32 * 0.5).unwrap();
        let src = big.view(Rect::new(2, 1, 17, 13)).unwrap();
        let list = List(positions(100, 17.0, 13.0, 5));
        let (xs, ys): (Vec<f32>, Vec<f32>) = list
            .0
            .iter()
            .map(|p| (sanitize(p[0]), sanitize(p[1])))
            .unzip();
        let border = WarpBorder::Constant(-1.0);
        let mut general = vec![0f32; 100];
        row_linear_multi(src, &xs, &ys, &mut general, &border);
        let mut auto = vec![0f32; 100];
        row(src, &list, 0, &mut auto, Interpolation::Bilinear, &border);
        let mut portable = vec![0f32; 100];
        crate::simd::with_portable(|| {
            row(
                src,
                &list,
                0,
                &mut portable,
                Interpolation::Bilinear,
                &border,
            )
        });
        assert_eq!(auto, general);
        assert_eq!(portable, general);
    }
}
