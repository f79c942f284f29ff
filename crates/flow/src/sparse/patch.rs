//! Square patches sampled bilinearly at a sub-pixel offset (the KLT
//! residual checks use [`sample_patch`]), and the scalar lane sums that
//! are the referees of the tracker's vector kernels (`lanes`, tested to be
//! bit-identical to these; compiled for tests only).
//!
//! A window whose top-left corner is `(x0, y0) = (ix + a, iy + b)` (`a, b`
//! in `[0, 1)`) has the same bilinear weights `(1-a)(1-b), a(1-b), (1-a)b,
//! ab` at every pixel, so a patch row is four shifted row slices combined
//! with four constants: contiguous, and vectorised by the compiler. Windows
//! that cross the image edge take a per-pixel path with an explicit border
//! rule (reflect-101 for intensities and zero for gradients, the borders
//! OpenCV pads its pyramid levels and derivative images with).

use imaging::sample::bilinear_f32;
use imaging::{Border, Image};

/// Lanes of the accumulators: wide enough for AVX (8 x f32), and a fixed
/// summation order, so every build sums in the same order.
const LANES: usize = 8;

/// Samples the `win x win` patch whose top-left sample is at `(x0, y0)`
/// (interior coordinates) of an image stored with a border of `pad`
/// pixels (interior pixel `(x, y)` at `(x + pad, y + pad)` of `img`) into
/// `out`: `win` rows of `stride >= win` values, the `stride - win` values
/// past each row's end set to 0 (so a patch row is whole vectors of
/// [`LANES`] when `stride` is a multiple of it, and the zero tail adds
/// nothing to the sums). Windows inside the padded buffer read it
/// directly; beyond it, pixels follow `border` on the interior
/// (`Border::Zero` reads 0).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn sample_patch(
    img: &Image<f32>,
    pad: usize,
    x0: f32,
    y0: f32,
    win: usize,
    stride: usize,
    border: Border,
    out: &mut [f32],
) {
    debug_assert!(stride >= win && out.len() == win * stride);
    let (pw, ph) = img.dims();
    let (fx, fy) = (x0.floor() + pad as f32, y0.floor() + pad as f32);
    let (a, b) = (x0 - x0.floor(), y0 - y0.floor());
    if fx >= 0.0 && fy >= 0.0 && (fx as usize) + stride < pw && (fy as usize) + win < ph {
        // Whole rows of `stride` samples (vectorised), then the tail zeroed.
        let (ix, iy) = (fx as usize, fy as usize);
        let (w00, w01, w10, w11) = ((1.0 - a) * (1.0 - b), a * (1.0 - b), (1.0 - a) * b, a * b);
        for (j, o) in out.chunks_exact_mut(stride).enumerate() {
            let r0 = &img.row(iy + j)[ix..ix + stride + 1];
            let r1 = &img.row(iy + j + 1)[ix..ix + stride + 1];
            for (i, o) in o.iter_mut().enumerate() {
                *o = w00 * r0[i] + w01 * r0[i + 1] + w10 * r1[i] + w11 * r1[i + 1];
            }
            o[win..].fill(0.0);
        }
    } else {
        let (w, h) = (pw - 2 * pad, ph - 2 * pad);
        let interior = img
            .view(imaging::Rect::new(pad, pad, w, h))
            .expect("the interior lies inside the padded buffer");
        for (j, o) in out.chunks_exact_mut(stride).enumerate() {
            let (o, tail) = o.split_at_mut(win);
            for (i, o) in o.iter_mut().enumerate() {
                *o = bilinear_f32(interior, x0 + i as f32, y0 + j as f32, border);
            }
            tail.fill(0.0);
        }
    }
}

/// The patch row stride for a window side: `win` rounded up to whole
/// vectors of [`LANES`].
pub(crate) fn padded_stride(win: usize) -> usize {
    win.div_ceil(LANES) * LANES
}

/// `(sum gx^2, sum gx gy, sum gy^2)`: the spatial-gradient matrix of a window.
#[cfg(test)]
#[inline(always)]
pub(crate) fn gradient_matrix(gx: &[f32], gy: &[f32]) -> (f32, f32, f32) {
    let (mut xx, mut xy, mut yy) = ([0f32; LANES], [0f32; LANES], [0f32; LANES]);
    let (cx, cy) = (gx.chunks_exact(LANES), gy.chunks_exact(LANES));
    let (rx, ry) = (cx.remainder(), cy.remainder());
    for (x, y) in cx.zip(cy) {
        for k in 0..LANES {
            xx[k] += x[k] * x[k];
            xy[k] += x[k] * y[k];
            yy[k] += y[k] * y[k];
        }
    }
    for (k, (&x, &y)) in rx.iter().zip(ry).enumerate() {
        xx[k] += x * x;
        xy[k] += x * y;
        yy[k] += y * y;
    }
    (hsum(&xx), hsum(&xy), hsum(&yy))
}

/// The mismatch vector of one step, `(sum (J(x0 + x) - i) gx, sum (J(x0 +
/// x) - i) gy)`, sampling `J` bilinearly on the fly (no patch written)
/// when the window (rows of `stride` samples) lies in the padded buffer;
/// `None` otherwise (the caller then samples with [`sample_patch`] and
/// uses [`mismatch`]). `i`, `gx`, `gy` are patches of `win` rows of
/// `stride` (a multiple of [`LANES`]) with zero tails: the tail samples of
/// `J` are multiplied by zero gradients, so the sums are those over the
/// window, in whole vectors, lane `k` holding the columns `= k mod LANES`
/// as [`mismatch`] does.
#[cfg(test)]
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn mismatch_fused(
    img: &Image<f32>,
    pad: usize,
    x0: f32,
    y0: f32,
    win: usize,
    stride: usize,
    i: &[f32],
    gx: &[f32],
    gy: &[f32],
) -> Option<(f32, f32)> {
    debug_assert!(stride.is_multiple_of(LANES) && i.len() == win * stride);
    let (pw, ph) = img.dims();
    let (fx, fy) = (x0.floor() + pad as f32, y0.floor() + pad as f32);
    if !(fx >= 0.0 && fy >= 0.0 && (fx as usize) + stride < pw && (fy as usize) + win < ph) {
        return None;
    }
    let (a, b) = (x0 - x0.floor(), y0 - y0.floor());
    let (w00, w01, w10, w11) = ((1.0 - a) * (1.0 - b), a * (1.0 - b), (1.0 - a) * b, a * b);
    let (ix, iy) = (fx as usize, fy as usize);
    let (mut bx, mut by) = ([0f32; LANES], [0f32; LANES]);
    for j in 0..win {
        let r0 = &img.row(iy + j)[ix..ix + stride + 1];
        let r1 = &img.row(iy + j + 1)[ix..ix + stride + 1];
        let o = j * stride;
        let (ir, xr, yr) = (&i[o..o + stride], &gx[o..o + stride], &gy[o..o + stride]);
        let mut c = 0;
        while c < stride {
            let (a0, a1) = (&r0[c..c + LANES + 1], &r1[c..c + LANES + 1]);
            let (ic, xc, yc) = (&ir[c..c + LANES], &xr[c..c + LANES], &yr[c..c + LANES]);
            for k in 0..LANES {
                let jv = w00 * a0[k] + w01 * a0[k + 1] + w10 * a1[k] + w11 * a1[k + 1];
                let d = jv - ic[k];
                bx[k] += d * xc[k];
                by[k] += d * yc[k];
            }
            c += LANES;
        }
    }
    Some((hsum(&bx), hsum(&by)))
}

/// `(sum (j - i) gx, sum (j - i) gy)`: the mismatch vector of one step.
#[cfg(test)]
#[inline(always)]
pub(crate) fn mismatch(j: &[f32], i: &[f32], gx: &[f32], gy: &[f32]) -> (f32, f32) {
    let (mut bx, mut by) = ([0f32; LANES], [0f32; LANES]);
    let n = j.len() - j.len() % LANES;
    let mut c = 0;
    while c < n {
        let (jc, ic) = (&j[c..c + LANES], &i[c..c + LANES]);
        let (xc, yc) = (&gx[c..c + LANES], &gy[c..c + LANES]);
        for k in 0..LANES {
            let d = jc[k] - ic[k];
            bx[k] += d * xc[k];
            by[k] += d * yc[k];
        }
        c += LANES;
    }
    for k in 0..j.len() - n {
        let d = j[n + k] - i[n + k];
        bx[k] += d * gx[n + k];
        by[k] += d * gy[n + k];
    }
    (hsum(&bx), hsum(&by))
}

/// `sum |j - i|`.
#[cfg(test)]
#[inline(always)]
pub(crate) fn abs_diff_sum(j: &[f32], i: &[f32]) -> f32 {
    let mut s = [0f32; LANES];
    let (cj, ci) = (j.chunks_exact(LANES), i.chunks_exact(LANES));
    let (rj, ri) = (cj.remainder(), ci.remainder());
    for (a, b) in cj.zip(ci) {
        for k in 0..LANES {
            s[k] += (a[k] - b[k]).abs();
        }
    }
    for (k, (&a, &b)) in rj.iter().zip(ri).enumerate() {
        s[k] += (a - b).abs();
    }
    hsum(&s)
}

/// Pairwise sum of the lanes (fixed order).
#[inline(always)]
pub(crate) fn hsum(v: &[f32; LANES]) -> f32 {
    ((v[0] + v[4]) + (v[1] + v[5])) + ((v[2] + v[6]) + (v[3] + v[7]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_and_border_paths_agree_with_bilinear_sampling() {
        // A patch inside the image takes the row path; one over the edge the
        // per-pixel path; both must equal `bilinear_f32` at every sample.
        let img = Image::<f32>::from_fn(20, 16, |x, y| ((x * 7 + y * 13) % 31) as f32).unwrap();
        let win = 5;
        let stride = padded_stride(win);
        assert_eq!(stride, 8);
        let mut out = vec![f32::NAN; win * stride];
        for &(x0, y0) in &[(3.25f32, 4.5f32), (-1.75, 2.125), (16.5, 12.75)] {
            sample_patch(&img, 0, x0, y0, win, stride, Border::Reflect101, &mut out);
            for j in 0..win {
                // The tail past the window is zero.
                assert!(
                    out[j * stride + win..(j + 1) * stride]
                        .iter()
                        .all(|&v| v == 0.0)
                );
                for i in 0..win {
                    let want = bilinear_f32(
                        img.as_ref(),
                        x0 + i as f32,
                        y0 + j as f32,
                        Border::Reflect101,
                    );
                    assert!(
                        (out[j * stride + i] - want).abs() < 1e-4,
                        "({x0},{y0}) {i},{j}"
                    );
                }
            }
        }
    }

    #[test]
    fn fused_mismatch_equals_sampling_then_summing() {
        let img = Image::<f32>::from_fn(40, 30, |x, y| ((x * 7 + y * 13) % 31) as f32).unwrap();
        let win = 11;
        let stride = padded_stride(win);
        let n = win * stride;
        // Patches with zero tails, as the tracker samples them.
        let tail = |k: usize, v: f32| if k % stride < win { v } else { 0.0 };
        // Small-integer patches and a dyadic offset: every sum is exact.
        let i: Vec<f32> = (0..n).map(|k| tail(k, (k % 5) as f32)).collect();
        let gx: Vec<f32> = (0..n).map(|k| tail(k, (k % 3) as f32 - 1.0)).collect();
        let gy: Vec<f32> = (0..n).map(|k| tail(k, (k % 7) as f32 - 3.0)).collect();
        let mut j = vec![0.0; n];
        let (x0, y0) = (6.25, 4.5);
        sample_patch(&img, 2, x0, y0, win, stride, Border::Reflect101, &mut j);
        let want = mismatch(&j, &i, &gx, &gy);
        assert_eq!(
            mismatch_fused(&img, 2, x0, y0, win, stride, &i, &gx, &gy),
            Some(want)
        );
        // The same sums written plainly over the window only.
        let mut px = 0.0;
        let mut py = 0.0;
        for r in 0..win {
            for c in 0..win {
                let k = r * stride + c;
                let jv = imaging::sample::bilinear_f32(
                    img.view(imaging::Rect::new(2, 2, 36, 26)).unwrap(),
                    x0 + c as f32,
                    y0 + r as f32,
                    Border::Reflect101,
                );
                px += (jv - i[k]) * gx[k];
                py += (jv - i[k]) * gy[k];
            }
        }
        assert_eq!(want, (px, py));
        // Beyond the buffer: the caller's fallback.
        assert_eq!(
            mismatch_fused(&img, 2, 35.0 - 2.0, 4.0, win, stride, &i, &gx, &gy),
            None
        );
    }

    #[test]
    fn lane_sums_equal_plain_sums() {
        let n = 21 * 21;
        let gx: Vec<f32> = (0..n).map(|k| ((k * 37) % 11) as f32 - 5.0).collect();
        let gy: Vec<f32> = (0..n).map(|k| ((k * 17) % 7) as f32 - 3.0).collect();
        let j: Vec<f32> = (0..n).map(|k| ((k * 5) % 13) as f32).collect();
        let i: Vec<f32> = (0..n).map(|k| ((k * 3) % 9) as f32).collect();
        // Small integers: every partial sum is exact in f32, so the lane
        // order cannot change the result.
        let (a, b, c) = gradient_matrix(&gx, &gy);
        let pa: f32 = gx.iter().map(|v| v * v).sum();
        let pb: f32 = gx.iter().zip(&gy).map(|(a, b)| a * b).sum();
        let pc: f32 = gy.iter().map(|v| v * v).sum();
        assert_eq!((a, b, c), (pa, pb, pc));
        let (bx, by) = mismatch(&j, &i, &gx, &gy);
        let px: f32 = (0..n).map(|k| (j[k] - i[k]) * gx[k]).sum();
        let py: f32 = (0..n).map(|k| (j[k] - i[k]) * gy[k]).sum();
        assert_eq!((bx, by), (px, py));
        let pe: f32 = (0..n).map(|k| (j[k] - i[k]).abs()).sum();
        assert_eq!(abs_diff_sum(&j, &i), pe);
    }
}
