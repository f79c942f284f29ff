//! Patch sampling and the shared pieces of the correlation filters: an
//! affine-mapped bilinear patch with clamped borders, the Hann (cosine)
//! window, the Gaussian and delta targets, the peak with its sub-pixel
//! offset, and the peak-to-sidelobe ratio.

use imaging::{Image, ImageRef, Rect, Rgb8};

/// Samples `out` (`ow x oh`, row-major) from `src` at
/// `src(c + A (x - ow/2, y - oh/2))` with bilinear interpolation and
/// clamp-to-edge borders. Coordinates are pixel-index coordinates (the centre
/// of pixel `i` is at `i`); `a = [a00, a01, a10, a11]`.
pub(crate) fn sample_affine(
    src: ImageRef<'_, u8>,
    a: [f32; 4],
    c: (f32, f32),
    out: &mut [f32],
    ow: usize,
    oh: usize,
) {
    let (w, h) = src.dims();
    let (wm, hm) = ((w - 1) as f32, (h - 1) as f32);
    let (hx, hy) = (ow as f32 / 2.0, oh as f32 / 2.0);
    for (y, row) in out.chunks_exact_mut(ow).take(oh).enumerate() {
        let dy = y as f32 - hy;
        let bx = c.0 + a[1] * dy - a[0] * hx;
        let by = c.1 + a[3] * dy - a[2] * hx;
        for (x, o) in row.iter_mut().enumerate() {
            let sx = (bx + a[0] * x as f32).clamp(0.0, wm);
            let sy = (by + a[2] * x as f32).clamp(0.0, hm);
            let (x0, y0) = (sx as usize, sy as usize);
            let (fx, fy) = (sx - x0 as f32, sy - y0 as f32);
            let x1 = (x0 + 1).min(w - 1);
            let r0 = src.row(y0);
            let r1 = src.row((y0 + 1).min(h - 1));
            let top = r0[x0] as f32 + fx * (r0[x1] as f32 - r0[x0] as f32);
            let bot = r1[x0] as f32 + fx * (r1[x1] as f32 - r1[x0] as f32);
            *o = top + fy * (bot - top);
        }
    }
}

/// [`sample_affine`] on a contiguous gray image, faster: indices into the
/// pixel buffer instead of row look-ups, the four taps at fixed offsets.
/// The same numbers as [`sample_affine`].
pub(crate) fn sample_affine_fast(
    src: &Image<u8>,
    a: [f32; 4],
    c: (f32, f32),
    out: &mut [f32],
    ow: usize,
    oh: usize,
) {
    let (w, h) = src.dims();
    let data = src.as_slice();
    let (wm, hm) = ((w - 1) as f32, (h - 1) as f32);
    let (hx, hy) = (ow as f32 / 2.0, oh as f32 / 2.0);
    for (y, row) in out.chunks_exact_mut(ow).take(oh).enumerate() {
        let dy = y as f32 - hy;
        let bx = c.0 + a[1] * dy - a[0] * hx;
        let by = c.1 + a[3] * dy - a[2] * hx;
        for (x, o) in row.iter_mut().enumerate() {
            let sx = (bx + a[0] * x as f32).clamp(0.0, wm);
            let sy = (by + a[2] * x as f32).clamp(0.0, hm);
            let (x0, y0) = (sx as usize, sy as usize);
            let (fx, fy) = (sx - x0 as f32, sy - y0 as f32);
            let i = y0 * w + x0;
            let dx = usize::from(x0 + 1 < w);
            let dyo = if y0 + 1 < h { w } else { 0 };
            let (p00, p01) = (data[i] as f32, data[i + dx] as f32);
            let (p10, p11) = (data[i + dyo] as f32, data[i + dyo + dx] as f32);
            let top = p00 + fx * (p01 - p00);
            let bot = p10 + fx * (p11 - p10);
            *o = top + fy * (bot - top);
        }
    }
}

/// [`sample_affine`] with the identity map (a translated patch), faster:
/// the bilinear weights are the same for every pixel of the patch, so away
/// from the borders a row is two source rows blended with constant
/// weights; rows or columns that reach a border take the clamped path.
/// The same numbers as [`sample_affine`] up to float rounding.
pub(crate) fn sample_translated(
    src: ImageRef<'_, u8>,
    c: (f32, f32),
    out: &mut [f32],
    ow: usize,
    oh: usize,
) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2,fma")]
        fn avx2(src: ImageRef<'_, u8>, c: (f32, f32), out: &mut [f32], ow: usize, oh: usize) {
            translated_body(src, c, out, ow, oh)
        }
        // `avx2_enabled`: the CPU has AVX2 and FMA and no test pinned the
        // portable build (imaging's one switch).
        if imaging::simd::avx2_enabled() {
            // SAFETY: the CPU has AVX2 and FMA, checked just above.
            return unsafe { avx2(src, c, out, ow, oh) };
        }
    }
    translated_body(src, c, out, ow, oh)
}

/// The body of [`sample_translated`], compiled for the baseline and AVX2.
#[inline(always)]
fn translated_body(src: ImageRef<'_, u8>, c: (f32, f32), out: &mut [f32], ow: usize, oh: usize) {
    let (w, h) = src.dims();
    let (wm, hm) = ((w - 1) as f32, (h - 1) as f32);
    let (hx, hy) = (ow as f32 / 2.0, oh as f32 / 2.0);
    let bx = c.0 - hx;
    // interior in x: every sample in [0, w - 1) so x0 + 1 is inside
    let inside_x = bx >= 0.0 && bx + ((ow - 1) as f32) < wm;
    let (x0b, fx) = if inside_x {
        let f = bx.floor();
        (f as usize, bx - f)
    } else {
        (0, 0.0)
    };
    for (y, row) in out.chunks_exact_mut(ow).take(oh).enumerate() {
        let sy = (c.1 + y as f32 - hy).clamp(0.0, hm);
        let y0 = sy as usize;
        let fy = sy - y0 as f32;
        let r0 = src.row(y0);
        let r1 = src.row((y0 + 1).min(h - 1));
        if inside_x {
            let (l0, q0) = (&r0[x0b..x0b + ow], &r0[x0b + 1..x0b + ow + 1]);
            let (l1, q1) = (&r1[x0b..x0b + ow], &r1[x0b + 1..x0b + ow + 1]);
            for ((((o, &p00), &p01), &p10), &p11) in row.iter_mut().zip(l0).zip(q0).zip(l1).zip(q1)
            {
                let (p00, p01, p10, p11) = (p00 as f32, p01 as f32, p10 as f32, p11 as f32);
                let top = p00 + fx * (p01 - p00);
                let bot = p10 + fx * (p11 - p10);
                *o = top + fy * (bot - top);
            }
        } else {
            for (x, o) in row.iter_mut().enumerate() {
                let sx = (bx + x as f32).clamp(0.0, wm);
                let x0 = sx as usize;
                let fx = sx - x0 as f32;
                let x1 = (x0 + 1).min(w - 1);
                let top = r0[x0] as f32 + fx * (r0[x1] as f32 - r0[x0] as f32);
                let bot = r1[x0] as f32 + fx * (r1[x1] as f32 - r1[x0] as f32);
                *o = top + fy * (bot - top);
            }
        }
    }
}

/// Converts to gray only the part of `frame` that a patch centred on `c`
/// (pixel-index coordinates) reaching `r = (rx, ry)` pixels either side
/// reads (bilinear: up to `floor(c + r) + 1`), into the full-size `gray`
/// (which must have the frame's size); the rest of `gray` is left as it
/// was.
pub(crate) fn gray_roi(
    frame: ImageRef<'_, Rgb8>,
    gray: &mut Image<u8>,
    c: (f32, f32),
    r: (f32, f32),
) -> crate::Result<()> {
    let (w, h) = frame.dims();
    // one pixel of margin either side for rounding
    let span = |c: f32, r: f32, n: usize| {
        let lo = ((c - r).floor() - 1.0).clamp(0.0, (n - 1) as f32) as usize;
        let hi = ((c + r).floor() + 3.0).clamp(1.0, n as f32) as usize;
        (lo, hi.max(lo + 1))
    };
    let (x0, x1) = span(c.0, r.0, w);
    let (y0, y1) = span(c.1, r.1, h);
    let rect = Rect::new(x0, y0, x1 - x0, y1 - y0);
    imaging::color::rgb_to_gray_into(frame.view(rect)?, gray.view_mut(rect)?)?;
    Ok(())
}

/// `ln x` for positive normal `x`, branch-free (vectorises): `x = 2^e m`
/// with `m` in `[sqrt(1/2), sqrt 2)`, `ln m = 2 atanh t`, `t = (m - 1) /
/// (m + 1)`, by its series to `t^9` (`|t| < 0.172`: the next term is under
/// `3e-9`). Within a few ulps of `f32::ln` (tested).
#[inline(always)]
pub(crate) fn fast_ln(x: f32) -> f32 {
    const SQRT_HALF_BITS: u32 = 0x3f35_04f3;
    let ix = x.to_bits().wrapping_sub(SQRT_HALF_BITS);
    let e = (ix as i32 >> 23) as f32;
    let m = f32::from_bits((ix & 0x007f_ffff).wrapping_add(SQRT_HALF_BITS));
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    let poly = 1.0 + t2 * (1.0 / 3.0 + t2 * (0.2 + t2 * (1.0 / 7.0 + t2 * (1.0 / 9.0))));
    e * std::f32::consts::LN_2 + 2.0 * t * poly
}

/// [`peak`] and [`psr`] in one pass over the response: the sub-pixel peak
/// `(x, y)` and the peak-to-sidelobe ratio at the integer maximum. The
/// sidelobe sums are the whole response's minus the excluded window's.
pub(crate) fn peak_psr(r: &[f32], w: usize, h: usize, half: usize) -> (f32, f32, f32) {
    let (mut s, mut s2) = (0.0f64, 0.0f64);
    let (mut bi, mut bv) = (0usize, f32::NEG_INFINITY);
    for (y, row) in r.chunks_exact(w).take(h).enumerate() {
        let (mut rs, mut rs2) = (0.0f32, 0.0f32);
        let (mut ri, mut rv) = (0usize, f32::NEG_INFINITY);
        for (x, &v) in row.iter().enumerate() {
            rs += v;
            rs2 += v * v;
            if v > rv {
                rv = v;
                ri = x;
            }
        }
        s += rs as f64;
        s2 += rs2 as f64;
        if rv > bv {
            bv = rv;
            bi = y * w + ri;
        }
    }
    let (px, py) = (bi % w, bi / w);
    let (mut n, mut ws, mut ws2) = (w * h, 0.0f64, 0.0f64);
    for y in py.saturating_sub(half)..(py + half + 1).min(h) {
        for &v in &r[y * w + px.saturating_sub(half)..y * w + (px + half + 1).min(w)] {
            ws += v as f64;
            ws2 += (v as f64) * (v as f64);
            n -= 1;
        }
    }
    let score = if n < 2 {
        0.0
    } else {
        let mean = (s - ws) / n as f64;
        let var = ((s2 - ws2) / n as f64 - mean * mean).max(1e-12);
        ((bv as f64 - mean) / var.sqrt()) as f32
    };
    let (ox, oy) = subpixel(r, w, h, px, py, bv);
    (px as f32 + ox, py as f32 + oy, score)
}

/// Parabolic sub-pixel offsets of the maximum `c` at `(px, py)` along each
/// axis (neighbours taken circularly).
fn subpixel(r: &[f32], w: usize, h: usize, px: usize, py: usize, c: f32) -> (f32, f32) {
    let para = |l: f32, c: f32, rr: f32| {
        let d = l - 2.0 * c + rr;
        if d.abs() < 1e-12 {
            0.0
        } else {
            (0.5 * (l - rr) / d).clamp(-0.5, 0.5)
        }
    };
    let at = |x: usize, y: usize| r[y * w + x];
    let ox = if w >= 3 {
        para(at((px + w - 1) % w, py), c, at((px + 1) % w, py))
    } else {
        0.0
    };
    let oy = if h >= 3 {
        para(at(px, (py + h - 1) % h), c, at(px, (py + 1) % h))
    } else {
        0.0
    };
    (ox, oy)
}

/// Samples an axis-aligned patch at scale `s` (source pixels per patch pixel).
pub(crate) fn sample_scaled(
    src: ImageRef<'_, u8>,
    c: (f32, f32),
    s: (f32, f32),
    out: &mut [f32],
    ow: usize,
    oh: usize,
) {
    sample_affine(src, [s.0, 0.0, 0.0, s.1], c, out, ow, oh);
}

/// The separable Hann window `w(x, y) = h_W(x) h_H(y)`,
/// `h_N(i) = 0.5 (1 - cos(2 pi i / (N - 1)))` (Bolme et al. 2010, sec. 3.1).
pub(crate) fn hann(w: usize, h: usize) -> Vec<f32> {
    let f = |i: usize, n: usize| {
        if n < 2 {
            1.0
        } else {
            0.5 * (1.0 - (2.0 * std::f32::consts::PI * i as f32 / (n - 1) as f32).cos())
        }
    };
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            out.push(f(x, w) * f(y, h));
        }
    }
    out
}

/// The Gaussian target `g(x, y) = exp(-((x - w/2)^2 + (y - h/2)^2) / (2 sigma^2))`
/// peaked at the patch centre.
pub(crate) fn gaussian_target(w: usize, h: usize, sigma: f32) -> Vec<f32> {
    let (cx, cy) = ((w / 2) as f32, (h / 2) as f32);
    let k = -0.5 / (sigma * sigma);
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let d2 = (x as f32 - cx).powi(2) + (y as f32 - cy).powi(2);
            out.push((k * d2).exp());
        }
    }
    out
}

/// The delta target (1 at the patch centre, 0 elsewhere): UMACE's and the
/// naive filter's desired output.
pub(crate) fn delta_target(w: usize, h: usize) -> Vec<f32> {
    let mut out = vec![0.0; w * h];
    out[(h / 2) * w + w / 2] = 1.0;
    out
}

/// The maximum of a `w x h` response: `(x, y, value)` with a parabolic
/// sub-pixel refinement along each axis (neighbours taken circularly).
pub(crate) fn peak(r: &[f32], w: usize, h: usize) -> (f32, f32, f32) {
    let mut best = (0usize, f32::NEG_INFINITY);
    for (i, &v) in r.iter().enumerate() {
        if v > best.1 {
            best = (i, v);
        }
    }
    let (px, py) = (best.0 % w, best.0 / w);
    let (ox, oy) = subpixel(r, w, h, px, py, best.1);
    (px as f32 + ox, py as f32 + oy, best.1)
}

/// Peak-to-sidelobe ratio (Bolme et al. 2010, sec. 3.3):
/// `(g_max - mu_sl) / sigma_sl` over the response without the
/// `(2 half + 1)^2` window around the peak at `(px, py)`.
#[cfg(test)]
pub(crate) fn psr(r: &[f32], w: usize, h: usize, px: usize, py: usize, half: usize) -> f32 {
    let (mut s, mut s2, mut n) = (0.0f64, 0.0f64, 0usize);
    let mut peak = f32::NEG_INFINITY;
    for y in 0..h {
        let dy = y.abs_diff(py);
        let row = &r[y * w..(y + 1) * w];
        for (x, &v) in row.iter().enumerate() {
            if x == px && y == py {
                peak = v;
            }
            if dy <= half && x.abs_diff(px) <= half {
                continue;
            }
            s += v as f64;
            s2 += (v as f64) * (v as f64);
            n += 1;
        }
    }
    if n < 2 {
        return 0.0;
    }
    let mean = s / n as f64;
    let var = (s2 / n as f64 - mean * mean).max(1e-12);
    ((peak as f64 - mean) / var.sqrt()) as f32
}

#[cfg(test)]
mod tests {
    use super::*;
    use imaging::Image;

    #[test]
    fn identity_sampling_reproduces_the_image_and_shifts_by_whole_pixels() {
        let img = Image::<u8>::from_fn(20, 10, |x, y| (x * 7 + y * 13) as u8).unwrap();
        let mut out = vec![0.0; 8 * 4];
        // centre (10, 5): patch pixel (x, y) reads source (10 + x - 4, 5 + y - 2)
        sample_scaled(img.as_ref(), (10.0, 5.0), (1.0, 1.0), &mut out, 8, 4);
        for y in 0..4 {
            for x in 0..8 {
                assert_eq!(out[y * 8 + x], img.get(6 + x, 3 + y) as f32);
            }
        }
        // half-pixel shift: the mean of two neighbours
        sample_scaled(img.as_ref(), (10.5, 5.0), (1.0, 1.0), &mut out, 8, 4);
        assert!((out[0] - 0.5 * (img.get(6, 3) as f32 + img.get(7, 3) as f32)).abs() < 1e-4);
    }

    #[test]
    fn psr_of_a_single_spike_on_noise_is_large_and_of_flat_noise_small() {
        let (w, h) = (32, 32);
        let mut r: Vec<f32> = (0..w * h)
            .map(|i| (((i * 7919) % 101) as f32 / 101.0) - 0.5)
            .collect();
        let flat = {
            let (x, y, _) = peak(&r, w, h);
            psr(&r, w, h, x.round() as usize, y.round() as usize, 5)
        };
        r[10 * w + 20] = 20.0;
        let (x, y, v) = peak(&r, w, h);
        assert_eq!((x.round(), y.round(), v), (20.0, 10.0, 20.0));
        let spike = psr(&r, w, h, 20, 10, 5);
        // uniform noise of std ~0.29: a peak of 20 is ~70 sigmas; the
        // noise maximum is under 2 sigmas from its mean
        assert!(spike > 50.0 && flat < 3.0, "{spike} {flat}");
    }

    #[test]
    fn translated_sampling_matches_the_affine_sampler_inside_and_at_borders() {
        let img =
            Image::<u8>::from_fn(40, 30, |x, y| ((x * 37 + y * 91 + x * y) % 251) as u8).unwrap();
        let (ow, oh) = (12, 10);
        let mut a = vec![0.0; ow * oh];
        let mut b = vec![0.0; ow * oh];
        for c in [
            (20.3, 15.7),
            (6.0, 5.0),
            (1.2, 2.9),
            (38.6, 28.1),
            (33.9, 14.25),
            (20.0, 0.0),
        ] {
            sample_affine(img.as_ref(), [1.0, 0.0, 0.0, 1.0], c, &mut a, ow, oh);
            sample_translated(img.as_ref(), c, &mut b, ow, oh);
            for (p, q) in a.iter().zip(&b) {
                assert!((p - q).abs() < 1e-3, "{c:?}: {p} vs {q}");
            }
        }
    }

    #[test]
    fn fast_affine_sampling_matches_the_reference() {
        let img =
            Image::<u8>::from_fn(40, 30, |x, y| ((x * 37 + y * 91 + x * y) % 251) as u8).unwrap();
        let (ow, oh) = (12, 10);
        let mut a = vec![0.0; ow * oh];
        let mut b = vec![0.0; ow * oh];
        for m in [
            [1.0, 0.0, 0.0, 1.0],
            [1.05, -0.12, 0.08, 0.93],
            [0.5, 0.3, -0.2, 1.7],
        ] {
            for c in [(20.3, 15.7), (1.2, 2.9), (38.6, 28.1), (39.0, 29.0)] {
                sample_affine(img.as_ref(), m, c, &mut a, ow, oh);
                sample_affine_fast(&img, m, c, &mut b, ow, oh);
                assert_eq!(a, b, "{m:?} {c:?}");
            }
        }
    }

    #[test]
    fn fast_ln_agrees_with_the_library_ln() {
        let mut worst = 0.0f64;
        let mut x = 1.0f32;
        while x <= 257.0 {
            let e = (fast_ln(x) as f64 - (x as f64).ln()).abs();
            worst = worst.max(e);
            x += 0.013;
        }
        for x in [
            1e-3f32,
            0.5,
            std::f32::consts::FRAC_1_SQRT_2,
            std::f32::consts::FRAC_1_SQRT_2.next_up(),
            std::f32::consts::SQRT_2.next_down(),
            std::f32::consts::SQRT_2,
            2.0,
            1e6,
        ] {
            worst = worst
                .max((fast_ln(x) as f64 - (x as f64).ln()).abs() / (x as f64).ln().abs().max(1.0));
        }
        assert!(worst < 2e-6, "worst error {worst}");
    }

    #[test]
    fn fused_peak_and_psr_match_the_two_pass_functions() {
        let (w, h) = (37, 23);
        let r: Vec<f32> = (0..w * h)
            .map(|i| (((i * 7919) % 101) as f32 / 101.0) - 0.5)
            .collect();
        for (pk, half) in [((20, 10), 5), ((1, 2), 5), ((36, 22), 3), ((0, 0), 0)] {
            let mut r = r.clone();
            r[pk.1 * w + pk.0] = 9.0;
            r[pk.1 * w + (pk.0 + 1) % w] = 4.0;
            let (x, y, v) = peak(&r, w, h);
            let (fx, fy, s) = peak_psr(&r, w, h, half);
            assert_eq!(v, 9.0);
            assert!(
                (x - fx).abs() < 1e-6 && (y - fy).abs() < 1e-6,
                "{x},{y} vs {fx},{fy}"
            );
            let reference = psr(&r, w, h, pk.0, pk.1, half);
            assert!(
                (s - reference).abs() < 1e-3 * reference.abs(),
                "{s} vs {reference}"
            );
        }
    }
}
