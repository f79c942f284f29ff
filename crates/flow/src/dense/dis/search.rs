//! The inverse search of DIS (Kroeger et al. 2016, section 2.1): for each
//! patch of a regular grid on `I_0`, Gauss-Newton steps of the inverse
//! compositional Lucas-Kanade (Baker and Matthews 2004) on the
//! mean-normalised patch SSD, started from the best of the current
//! estimate, the warm-start candidate and the already-searched neighbour
//! patches (spatial propagation, raster order then reverse order).
//!
//! Inverse compositional: the Hessian `H = sum grad T grad T^T` of the
//! template patch `T` of `I_0` is the same at every step, so it is
//! computed once per patch ([`patch_tensors`]); each step samples `I_1`
//! bilinearly at the patch's current displacement `u`, forms the residual
//! `d = I_1(x + u) - T(x)` (minus its mean, the mean normalisation) and
//! moves `u <- u - H^-1 sum grad T d`.
//!
//! The patch kernels are written over contiguous patch rows with
//! per-lane accumulators, so an 8-pixel row is one AVX2 register; the
//! module is compiled twice (baseline and AVX2, the same code and the
//! same numbers) and [`search_stripe`] picks the build.

/// Widest patch row the kernels hold in their per-lane accumulators.
pub(crate) const MAX_PATCH: usize = 16;

/// A float plane as the kernels read it: `data[y * stride + x]`.
#[derive(Clone, Copy)]
pub(crate) struct Plane<'a> {
    pub data: &'a [f32],
    pub stride: usize,
}

/// `I_1` with a replicated border of `border` pixels on each side, and the
/// size of the image inside.
#[derive(Clone, Copy)]
pub(crate) struct Extended<'a> {
    pub plane: Plane<'a>,
    pub border: usize,
    pub w: usize,
    pub h: usize,
}

/// Where a displaced patch reads the extended `I_1`: the top-left integer
/// corner and the bilinear weights (one set for the whole patch).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sample {
    pub x0: usize,
    pub y0: usize,
    pub w00: f32,
    pub w01: f32,
    pub w10: f32,
    pub w11: f32,
}

impl Extended<'_> {
    /// The sample of a patch whose top-left pixel is `(j, i)` in `I_0`,
    /// displaced by `(ux, uy)`; positions are clamped so the patch (and
    /// its bilinear neighbours) stays within one patch of the image, which
    /// the border covers.
    #[inline(always)]
    pub fn sample(&self, p: usize, j: usize, i: usize, ux: f32, uy: f32) -> Sample {
        let b = self.border as f32;
        let lo = b - p as f32 + 1.0;
        let xf = (j as f32 + ux + b).clamp(lo, b + self.w as f32 - 1.0);
        let yf = (i as f32 + uy + b).clamp(lo, b + self.h as f32 - 1.0);
        let (fx0, fy0) = (xf.floor(), yf.floor());
        let (fx, fy) = (xf - fx0, yf - fy0);
        Sample {
            x0: fx0 as usize,
            y0: fy0 as usize,
            w00: (1.0 - fx) * (1.0 - fy),
            w01: fx * (1.0 - fy),
            w10: (1.0 - fx) * fy,
            w11: fx * fy,
        }
    }

    /// Row `r` of the bilinearly sampled patch: `out[k] = I_1(x0 + k + f)`.
    #[inline(always)]
    pub fn row_into(&self, s: &Sample, r: usize, out: &mut [f32]) {
        let st = self.plane.stride;
        let n = out.len();
        let a = &self.plane.data[(s.y0 + r) * st + s.x0..][..n + 1];
        let b = &self.plane.data[(s.y0 + r + 1) * st + s.x0..][..n + 1];
        for (k, o) in out.iter_mut().enumerate() {
            *o = s.w00 * a[k] + s.w01 * a[k + 1] + s.w10 * b[k] + s.w11 * b[k + 1];
        }
    }
}

/// The template side of a patch search: `I_0` and its gradients.
#[derive(Clone, Copy)]
pub(crate) struct Template<'a> {
    pub i0: Plane<'a>,
    pub gx: Plane<'a>,
    pub gy: Plane<'a>,
}

/// Per patch: the inverse of the (mean-normalised) Hessian `(i11, i12,
/// i22)` and the gradient sums `(sx, sy)` the mean normalisation needs.
pub(crate) type Tensor = [f32; 5];

/// The mean-normalised sums of one patch at one displacement: `ssd =
/// sum (d - mean d)^2`, `bx = sum gx (d - mean d)` and `by` likewise
/// (`d = I_1(x + u) - I_0(x)`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn patch_eval(
    p: usize,
    t: &Template<'_>,
    e: &Extended<'_>,
    j: usize,
    i: usize,
    s: &Sample,
    tensor: &Tensor,
    mean_norm: bool,
) -> (f32, f32, f32) {
    let mut ad = [0f32; MAX_PATCH];
    let mut a2 = [0f32; MAX_PATCH];
    let mut ax = [0f32; MAX_PATCH];
    let mut ay = [0f32; MAX_PATCH];
    let mut row = [0f32; MAX_PATCH];
    let row = &mut row[..p];
    for r in 0..p {
        e.row_into(s, r, row);
        let o = (i + r) * t.i0.stride + j;
        let t0 = &t.i0.data[o..o + p];
        let gx = &t.gx.data[o..o + p];
        let gy = &t.gy.data[o..o + p];
        for k in 0..p {
            let d = row[k] - t0[k];
            ad[k] += d;
            a2[k] += d * d;
            ax[k] += d * gx[k];
            ay[k] += d * gy[k];
        }
    }
    let (mut sd, mut s2, mut sx, mut sy) = (0f32, 0f32, 0f32, 0f32);
    for k in 0..p {
        sd += ad[k];
        s2 += a2[k];
        sx += ax[k];
        sy += ay[k];
    }
    if mean_norm {
        let n = (p * p) as f32;
        let m = sd / n;
        (s2 - sd * m, sx - m * tensor[3], sy - m * tensor[4])
    } else {
        (s2, sx, sy)
    }
}

/// The per-patch tensors of the grid rows `rows` (grid `ws` wide, patches
/// `p` pixels, `stride` apart) into `out` (those rows' entries).
pub(crate) fn patch_tensors(
    p: usize,
    stride: usize,
    ws: usize,
    t: &Template<'_>,
    mean_norm: bool,
    is: usize,
    out: &mut [Tensor],
) {
    let n = (p * p) as f32;
    for (js, o) in out.iter_mut().enumerate().take(ws) {
        let (i, j) = (is * stride, js * stride);
        let (mut xx, mut xy, mut yy, mut sx, mut sy) = (0f32, 0f32, 0f32, 0f32, 0f32);
        for r in 0..p {
            let q = (i + r) * t.gx.stride + j;
            for (&gx, &gy) in t.gx.data[q..q + p].iter().zip(&t.gy.data[q..q + p]) {
                xx += gx * gx;
                xy += gx * gy;
                yy += gy * gy;
                sx += gx;
                sy += gy;
            }
        }
        if mean_norm {
            // the Hessian of the mean-normalised residual: centred gradients
            xx -= sx * sx / n;
            xy -= sx * sy / n;
            yy -= sy * sy / n;
        }
        let mut det = xx * yy - xy * xy;
        // a flat or one-dimensional patch: a tiny determinant gives a huge
        // step that the SSD check and the displacement limit then reject
        if det.abs() < 1e-3 {
            det = 1e-3;
        }
        *o = [yy / det, -xy / det, xx / det, sx, sy];
    }
}

/// A Gauss-Newton step shorter than this (squared, in pixels) ends a
/// patch's search: the patch has converged.
const MIN_STEP2: f32 = 1e-6;

/// The settings of one search.
#[derive(Clone, Copy)]
pub(crate) struct SearchCfg {
    pub p: usize,
    pub stride: usize,
    pub ws: usize,
    /// Gauss-Newton steps per pass.
    pub steps: usize,
    /// The fraction of each Gauss-Newton step taken.
    pub step: f32,
    /// Passes: 2 with spatial propagation (forward then backward), else 1.
    pub passes: usize,
    pub propagate: bool,
    pub mean_norm: bool,
}

/// The dense flow of the level the patches start from (its value at each
/// patch centre) and the warm-start candidate, if any.
#[derive(Clone, Copy)]
pub(crate) struct Starts<'a> {
    pub u: Plane<'a>,
    pub v: Plane<'a>,
    pub init: Option<(Plane<'a>, Plane<'a>)>,
}

/// Searches the grid rows `rows.start .. rows.end` (a stripe: spatial
/// propagation stays inside it, so stripes are independent and the result
/// does not depend on the thread count). `sx`, `sy` hold the stripe's
/// patch displacements, `tensors` the whole grid's.
#[allow(clippy::too_many_arguments)]
pub(crate) fn search_stripe(
    cfg: &SearchCfg,
    t: &Template<'_>,
    e: &Extended<'_>,
    starts: &Starts<'_>,
    tensors: &[Tensor],
    rows: std::ops::Range<usize>,
    sx: &mut [f32],
    sy: &mut [f32],
    avx2: bool,
) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2,fma")]
        #[allow(clippy::too_many_arguments)]
        fn fast(
            cfg: &SearchCfg,
            t: &Template<'_>,
            e: &Extended<'_>,
            starts: &Starts<'_>,
            tensors: &[Tensor],
            rows: std::ops::Range<usize>,
            sx: &mut [f32],
            sy: &mut [f32],
        ) {
            stripe_body(cfg, t, e, starts, tensors, rows, sx, sy)
        }
        if avx2 {
            // SAFETY: the caller passes `avx2` true only where the CPU has
            // AVX2 and FMA (`imaging::simd::avx2_enabled`).
            return unsafe { fast(cfg, t, e, starts, tensors, rows, sx, sy) };
        }
    }
    let _ = avx2;
    stripe_body(cfg, t, e, starts, tensors, rows, sx, sy)
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn stripe_body(
    cfg: &SearchCfg,
    t: &Template<'_>,
    e: &Extended<'_>,
    starts: &Starts<'_>,
    tensors: &[Tensor],
    rows: std::ops::Range<usize>,
    sx: &mut [f32],
    sy: &mut [f32],
) {
    // the common 8x8 patch gets its own copy with the size a constant
    if cfg.p == 8 {
        let c = SearchCfg { p: 8, ..*cfg };
        stripe_impl(&c, 8, t, e, starts, tensors, rows, sx, sy)
    } else {
        stripe_impl(cfg, cfg.p, t, e, starts, tensors, rows, sx, sy)
    }
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn stripe_impl(
    cfg: &SearchCfg,
    p: usize,
    t: &Template<'_>,
    e: &Extended<'_>,
    starts: &Starts<'_>,
    tensors: &[Tensor],
    rows: std::ops::Range<usize>,
    sx: &mut [f32],
    sy: &mut [f32],
) {
    let ws = cfg.ws;
    let (r0, r1) = (rows.start, rows.end);
    let half = p / 2;
    let limit2 = (p * p) as f32;
    let needs_ssd = cfg.propagate || starts.init.is_some();
    for pass in 0..cfg.passes {
        let forward = pass % 2 == 0;
        for n in 0..(r1 - r0) {
            let is = if forward { r0 + n } else { r1 - 1 - n };
            let i = is * cfg.stride;
            for m in 0..ws {
                let js = if forward { m } else { ws - 1 - m };
                let j = js * cfg.stride;
                let k = (is - r0) * ws + js;
                let tn = &tensors[is * ws + js];
                if pass == 0 {
                    let c = (i + half) * starts.u.stride + j + half;
                    sx[k] = starts.u.data[c];
                    sy[k] = starts.v.data[c];
                }
                let mut known = None;
                if needs_ssd {
                    // the candidates: warm start, then the neighbour searched
                    // just before in this row, then in the previous row
                    let mut cand = [(0f32, 0f32); 3];
                    let mut nc = 0;
                    if let Some((iu, iv)) = starts.init {
                        let c = (i + half) * iu.stride + j + half;
                        cand[nc] = (iu.data[c], iv.data[c]);
                        nc += 1;
                    }
                    if cfg.propagate {
                        let side = if forward { js > 0 } else { js + 1 < ws };
                        if side {
                            let q = if forward { k - 1 } else { k + 1 };
                            cand[nc] = (sx[q], sy[q]);
                            nc += 1;
                        }
                        let vert = if forward { is > r0 } else { is + 1 < r1 };
                        if vert {
                            let q = if forward { k - ws } else { k + ws };
                            cand[nc] = (sx[q], sy[q]);
                            nc += 1;
                        }
                    }
                    let s0 = e.sample(p, j, i, sx[k], sy[k]);
                    let mut best = patch_eval(p, t, e, j, i, &s0, tn, cfg.mean_norm);
                    for &(cx, cy) in &cand[..nc] {
                        let s = e.sample(p, j, i, cx, cy);
                        let c = patch_eval(p, t, e, j, i, &s, tn, cfg.mean_norm);
                        if c.0 < best.0 {
                            best = c;
                            sx[k] = cx;
                            sy[k] = cy;
                        }
                    }
                    known = Some(best);
                }
                // Gauss-Newton from the chosen start (its sums already known
                // when candidates were compared); a step that made the SSD
                // worse is undone and ends the search, the last step is kept
                // unchecked (as in OpenCV: it saves an evaluation)
                let (x0, y0) = (sx[k], sy[k]);
                let (mut ux, mut uy) = (x0, y0);
                let mut prev = f32::INFINITY;
                for _ in 0..cfg.steps {
                    let (c, bx, by) = match known.take() {
                        Some(v) => v,
                        None => {
                            let s = e.sample(p, j, i, ux, uy);
                            patch_eval(p, t, e, j, i, &s, tn, cfg.mean_norm)
                        }
                    };
                    if c >= prev {
                        (ux, uy) = (sx[k], sy[k]);
                        break;
                    }
                    prev = c;
                    sx[k] = ux;
                    sy[k] = uy;
                    let dx = cfg.step * (tn[0] * bx + tn[1] * by);
                    let dy = cfg.step * (tn[1] * bx + tn[2] * by);
                    if !(dx.is_finite() && dy.is_finite()) {
                        break;
                    }
                    ux -= dx;
                    uy -= dy;
                    if dx * dx + dy * dy < MIN_STEP2 {
                        break;
                    }
                }
                // far from the start (more than a patch side): not trusted
                let (ddx, ddy) = (ux - x0, uy - y0);
                (sx[k], sy[k]) = if ddx * ddx + ddy * ddy > limit2 {
                    (x0, y0)
                } else {
                    (ux, uy)
                };
            }
        }
    }
}
