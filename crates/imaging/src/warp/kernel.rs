//! Row kernels shared by warps and remaps: given the source position of every
//! pixel of one output row, gather and blend source pixels.
//!
//! Positions are exact `f32` values for interpolation (OpenCV 5 computes
//! `warpAffine`, `warpPerspective` and `remap` the same way, for `u8` too),
//! blended in `f32` as `t = v00 + a (v10 - v00)`, `b = v01 + a (v11 - v01)`,
//! `t + b' (b - t)`, then rounded (ties to even) and saturated for integer
//! channels. Nearest neighbour takes integer positions.

use super::WarpBorder;
use crate::border::Border;
use crate::image::ImageRef;
use crate::pixel::{Pixel, channels, channels_mut};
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

/// Bilinear from exact float positions (float channels).
pub(crate) fn row_linear_float<P: Pixel>(
    src: ImageRef<'_, P>,
    coords: &[[f32; 2]],
    out: &mut [P],
    border: &WarpBorder<P>,
) where
    P::Channel: Channel,
{
    if P::CHANNELS == 1 {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            unsafe { row_linear_gray_avx2(src, coords, out, border) };
            return;
        }
        return row_linear_gray(src, coords, out, border);
    }
    row_linear_multi(src, coords, out, border)
}

/// [`row_linear_gray`] compiled for AVX2 (8-wide position and blend passes);
/// same operations, so the same results.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn row_linear_gray_avx2<P: Pixel>(
    src: ImageRef<'_, P>,
    coords: &[[f32; 2]],
    out: &mut [P],
    border: &WarpBorder<P>,
) where
    P::Channel: Channel,
{
    row_linear_gray(src, coords, out, border)
}

/// The per-pixel bilinear loop for any channel count.
fn row_linear_multi<P: Pixel>(
    src: ImageRef<'_, P>,
    coords: &[[f32; 2]],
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
    for (o, &[x, y]) in oc.chunks_exact_mut(cn).zip(coords) {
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

/// The whole pixel buffer of a view: `(h - 1) * stride + w` pixels from the
/// first pixel, so pixel `(x, y)` is at `y * stride + x`.
fn whole<'a, P: Pixel>(src: ImageRef<'a, P>) -> &'a [P] {
    let len = (src.height() - 1) * src.stride() + src.width();
    let first = src.row(0);
    // SAFETY: an `ImageRef` is built (`from_slice`, `view`) only over a slice
    // holding at least `(h - 1) * stride + w` pixels starting at its first
    // pixel, all borrowed for `'a`; rows are sub-slices of that one slice.
    unsafe { std::slice::from_raw_parts(first.as_ptr(), len) }
}

/// One-channel bilinear in three passes over chunks of the row, so the
/// position split and the blend vectorise and only the gather is scalar:
/// (1) `floor` and fractions, (2) gather the four taps (border taps through
/// the border rule), (3) blend, round and store. Same arithmetic as the
/// multi-channel loop, so results are identical.
#[inline(always)]
fn row_linear_gray<P: Pixel>(
    src: ImageRef<'_, P>,
    coords: &[[f32; 2]],
    out: &mut [P],
    border: &WarpBorder<P>,
) where
    P::Channel: Channel,
{
    const N: usize = 64;
    let (w, h) = (src.width() as i32, src.height() as i32);
    let cval = constant(border);
    let cv = channels(std::slice::from_ref(&cval));
    let oc = channels_mut(out);
    let data = channels(whole(src));
    let stride = src.stride();
    if data.len() >= u32::MAX as usize {
        // Offsets would not fit the u32 fast path: use the general loop.
        return row_linear_multi(src, coords, out, border);
    }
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
    for (cc, oo) in coords.chunks(N).zip(oc.chunks_mut(N)) {
        let n = cc.len();
        for ((((&[x, y], xi), yi), a), b) in cc
            .iter()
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
                debug_assert!(o + stride + 1 < data.len());
                // SAFETY: `ok[i]` means 0 <= x < w - 1 and 0 <= y < h - 1, so
                // the largest index o + stride + 1 = (y + 1) stride + x + 1 is
                // at most (h - 1) stride + w - 1 < data.len() (and fits u32,
                // checked when entering the function).
                unsafe {
                    v00[i] = *data.get_unchecked(o);
                    v10[i] = *data.get_unchecked(o + 1);
                    v01[i] = *data.get_unchecked(o + stride);
                    v11[i] = *data.get_unchecked(o + stride + 1);
                }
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

/// Bicubic from exact float positions.
pub(crate) fn row_cubic_float<P: Pixel>(
    src: ImageRef<'_, P>,
    coords: &[[f32; 2]],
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
    for (o, &[x, y]) in oc.chunks_exact_mut(cn).zip(coords) {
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

    #[test]
    fn gray_fast_path_equals_general_loop() {
        let big = Image::<u8>::from_fn(40, 30, |x, y| ((x * 73 + y * 151) % 251) as u8).unwrap();
        let src = big.view(Rect::new(3, 2, 33, 21)).unwrap();
        let mut s = 99u32;
        let coords: Vec<[f32; 2]> = (0..150)
            .map(|_| {
                s = s.wrapping_mul(1664525).wrapping_add(1013904223);
                let x = (s >> 8) as f32 / (1 << 24) as f32 * 40.0 - 4.0;
                s = s.wrapping_mul(1664525).wrapping_add(1013904223);
                let y = (s >> 8) as f32 / (1 << 24) as f32 * 28.0 - 4.0;
                [sanitize(x), sanitize(y)]
            })
            .chain(
                [[f32::NAN, 1.0], [1e30, -1e30], [32.0, 20.0], [0.0, 0.0]]
                    .map(|[x, y]| [sanitize(x), sanitize(y)]),
            )
            .collect();
        for border in [
            WarpBorder::Constant(7),
            WarpBorder::Replicate,
            WarpBorder::Reflect101,
        ] {
            let mut a = vec![0u8; coords.len()];
            let mut b = vec![0u8; coords.len()];
            row_linear_float(src, &coords, &mut a, &border);
            row_linear_multi(src, &coords, &mut b, &border);
            assert_eq!(a, b);
            let mut c = vec![0u8; coords.len()];
            row_linear_gray(src, &coords, &mut c, &border);
            assert_eq!(a, c);
        }
    }
}
