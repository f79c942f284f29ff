//! Densification (Kroeger et al. 2016, section 2.2, eq. 3): each pixel's
//! flow is the average of the displacements of the patches that cover it,
//! weighted by how well each explains that pixel,
//! `lambda = 1 / max(1, |I_1(x + u_patch) - I_0(x)|)`.
//!
//! Written per output row: for each patch that covers the row, its one
//! set of bilinear weights samples a contiguous run of `I_1`, so the inner
//! loop is straight-line over the patch's pixels. Pixels right of (below)
//! the last patch column (row) take that column's (row's) patches, so the
//! whole image is covered. Rows are independent (parallel, same result).

use super::search::{Extended, MAX_PATCH, Plane};

/// The grid geometry: patch side `p`, `stride`, grid `ws x hs`.
#[derive(Clone, Copy)]
pub(crate) struct Grid {
    pub p: usize,
    pub stride: usize,
    pub ws: usize,
    pub hs: usize,
}

impl Grid {
    /// The grid rows (or columns, with `n = ws`) whose patches cover pixel
    /// row `y` of an image `len` pixels high, as an inclusive range.
    #[inline]
    pub fn covering(&self, y: usize, n: usize) -> (usize, usize) {
        let hi = (y / self.stride).min(n - 1);
        let lo = if y + 1 >= self.p {
            (y + 1 - self.p).div_ceil(self.stride)
        } else {
            0
        };
        if lo > hi { (n - 1, n - 1) } else { (lo, hi) }
    }
}

/// Densifies into one output row `y`: `u`, `v` and the weight sums `acc`
/// (all `w` long, overwritten).
#[allow(clippy::too_many_arguments)]
pub(crate) fn densify_row(
    g: &Grid,
    i0: Plane<'_>,
    e: &Extended<'_>,
    sx: &[f32],
    sy: &[f32],
    y: usize,
    u: &mut [f32],
    v: &mut [f32],
    acc: &mut [f32],
    avx2: bool,
) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2,fma")]
        #[allow(clippy::too_many_arguments)]
        fn fast(
            g: &Grid,
            i0: Plane<'_>,
            e: &Extended<'_>,
            sx: &[f32],
            sy: &[f32],
            y: usize,
            u: &mut [f32],
            v: &mut [f32],
            acc: &mut [f32],
        ) {
            row_body(g, i0, e, sx, sy, y, u, v, acc)
        }
        if avx2 {
            // SAFETY: `avx2` is true only where the CPU has AVX2 and FMA.
            return unsafe { fast(g, i0, e, sx, sy, y, u, v, acc) };
        }
    }
    let _ = avx2;
    row_body(g, i0, e, sx, sy, y, u, v, acc)
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn row_body(
    g: &Grid,
    i0: Plane<'_>,
    e: &Extended<'_>,
    sx: &[f32],
    sy: &[f32],
    y: usize,
    u: &mut [f32],
    v: &mut [f32],
    acc: &mut [f32],
) {
    let w = u.len();
    u.fill(0.0);
    v.fill(0.0);
    acc.fill(0.0);
    let t0 = &i0.data[y * i0.stride..][..w];
    let (is_lo, is_hi) = g.covering(y, g.hs);
    // a run of up to 2p - 1 pixels (the last column's patches reach the edge)
    let mut run = [0f32; 2 * MAX_PATCH];
    for is in is_lo..=is_hi {
        let i = is * g.stride;
        let r = y - i;
        for js in 0..g.ws {
            let j = js * g.stride;
            let end = if js + 1 == g.ws { w } else { j + g.p };
            let n = end - j;
            let k = is * g.ws + js;
            let (fx, fy) = (sx[k], sy[k]);
            let s = e.sample(g.p, j, i, fx, fy);
            let run = &mut run[..n];
            e.row_into(&s, r, run);
            for ((((su, sv), sa), &t), &b) in u[j..end]
                .iter_mut()
                .zip(v[j..end].iter_mut())
                .zip(acc[j..end].iter_mut())
                .zip(&t0[j..end])
                .zip(run.iter())
            {
                let c = 1.0 / (b - t).abs().max(1.0);
                *su += c * fx;
                *sv += c * fy;
                *sa += c;
            }
        }
    }
    for ((u, v), &a) in u.iter_mut().zip(v.iter_mut()).zip(acc.iter()) {
        let inv = 1.0 / a;
        *u *= inv;
        *v *= inv;
    }
}

/// The same average pixel by pixel, gathering the covering patches and
/// sampling `I_1` with the patch's clamped position (what [`densify_row`]
/// is tested against).
#[cfg(test)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn densify_reference(
    g: &Grid,
    i0: Plane<'_>,
    e: &Extended<'_>,
    sx: &[f32],
    sy: &[f32],
    w: usize,
    h: usize,
    u: &mut [f32],
    v: &mut [f32],
) {
    for y in 0..h {
        let (is_lo, is_hi) = g.covering(y, g.hs);
        for x in 0..w {
            let (js_lo, js_hi) = g.covering(x, g.ws);
            let (mut su, mut sv, mut sa) = (0f64, 0f64, 0f64);
            for is in is_lo..=is_hi {
                for js in js_lo..=js_hi {
                    let k = is * g.ws + js;
                    let (i, j) = (is * g.stride, js * g.stride);
                    let s = e.sample(g.p, j, i, sx[k], sy[k]);
                    let st = e.plane.stride;
                    let (xa, ya) = (s.x0 + (x - j), s.y0 + (y - i));
                    let d = e.plane.data;
                    let b = s.w00 as f64 * d[ya * st + xa] as f64
                        + s.w01 as f64 * d[ya * st + xa + 1] as f64
                        + s.w10 as f64 * d[(ya + 1) * st + xa] as f64
                        + s.w11 as f64 * d[(ya + 1) * st + xa + 1] as f64;
                    let c = 1.0 / (b - i0.data[y * i0.stride + x] as f64).abs().max(1.0);
                    su += c * sx[k] as f64;
                    sv += c * sy[k] as f64;
                    sa += c;
                }
            }
            u[y * w + x] = (su / sa) as f32;
            v[y * w + x] = (sv / sa) as f32;
        }
    }
}
