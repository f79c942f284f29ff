//! Farnebäck's two-frame motion estimation by polynomial expansion
//! (G. Farnebäck, "Two-frame motion estimation based on polynomial
//! expansion", SCIA 2003), organised as OpenCV's
//! `calcOpticalFlowFarneback` with its box-window (flags = 0) path, so the
//! same parameters give the same kind of field (parity target).
//!
//! 1. Polynomial expansion: each neighbourhood of `poly_n x poly_n` pixels
//!    is fitted, by least squares weighted with a Gaussian applicability of
//!    standard deviation `poly_sigma`, with `f(x) ~ x^T A x + b^T x + c`
//!    (basis `1, x, y, x^2, y^2, xy`); separable sums give the five
//!    coefficients `b_x, b_y, a_xx, a_yy, a_xy` (paper, section 2).
//! 2. For a displacement `d`, `A = (A_1(x) + A_2(x + d)) / 2` and
//!    `Delta b = -(b_2(x + d) - b_1(x)) / 2 + A d` (paper eqs. 7-9, with the
//!    prior displacement folded in as OpenCV does); `A d = Delta b` is
//!    solved in the least-squares sense over a `winsize x winsize` box:
//!    `d = (sum A^T A + 1e-3 I)^-1 sum A^T Delta b`, `iterations` times,
//!    re-sampling the second expansion at the new `d` each time.
//! 3. Coarse to fine over `levels` levels scaled by `pyr_scale`: each level
//!    blurs the frame with `sigma = (1/scale - 1)/2` (kernel
//!    `round(5 sigma) | 1`, at least 3) and resizes it bilinearly; levels
//!    under 32 pixels are skipped; the coarser flow is resized and divided
//!    by `pyr_scale`. Pixels within 5 of the border weigh less (OpenCV's
//!    border weights 0.14, 0.14, 0.4472, 0.4472, 0.4472).

use super::planes::{PAR_MIN_PIXELS, Planes, to_f32};
use super::{DenseFlow, check_inputs, require};
use crate::error::FlowError;
use imaging::filter::{GaussianParams, gaussian_blur_f32_into};
use imaging::resize::resize_bilinear_into;
use imaging::{FlowVec, Image, ImageMut, ImageRef};
use rayon::prelude::*;

/// Parameters of [`Farneback`]; the defaults are OpenCV's
/// `cv::FarnebackOpticalFlow::create()` defaults (5 levels, scale 0.5,
/// window 13, 10 iterations, `poly_n` 5, `poly_sigma` 1.1).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct FarnebackParams {
    /// Scale between pyramid levels, in (0, 1).
    pub pyr_scale: f64,
    /// Levels besides the full-resolution one (OpenCV's `levels`).
    pub levels: usize,
    /// Side of the averaging box (odd or even, at least 1).
    pub winsize: usize,
    /// Iterations per level.
    pub iterations: usize,
    /// Neighbourhood side of the polynomial expansion: 5 or 7.
    pub poly_n: usize,
    /// Standard deviation of the expansion's Gaussian applicability.
    pub poly_sigma: f64,
}

impl Default for FarnebackParams {
    fn default() -> Self {
        FarnebackParams {
            pyr_scale: 0.5,
            levels: 5,
            winsize: 13,
            iterations: 10,
            poly_n: 5,
            poly_sigma: 1.1,
        }
    }
}

impl FarnebackParams {
    fn validate(&self) -> Result<(), FlowError> {
        require(
            self.pyr_scale > 0.0 && self.pyr_scale < 1.0,
            "pyr_scale",
            "must be in (0, 1)",
        )?;
        require(self.levels <= 16, "levels", "must be at most 16")?;
        require(
            (1..=255).contains(&self.winsize),
            "winsize",
            "must be 1..=255",
        )?;
        require(self.iterations > 0, "iterations", "must be at least 1")?;
        require(
            self.poly_n == 5 || self.poly_n == 7,
            "poly_n",
            "must be 5 or 7",
        )?;
        require(
            self.poly_sigma.is_finite() && self.poly_sigma > 0.0,
            "poly_sigma",
            "must be finite and > 0",
        )?;
        Ok(())
    }
}

/// Expansion coefficients `[b_x, b_y, a_xx, a_yy, a_xy]` per pixel.
type Poly = [f32; 5];

/// Filter taps of the expansion and the entries of the inverse Gram
/// matrix it needs.
#[derive(Debug, Clone)]
struct Taps {
    n: usize,
    g: Vec<f32>,
    xg: Vec<f32>,
    xxg: Vec<f32>,
    ig11: f32,
    ig03: f32,
    ig33: f32,
    ig55: f32,
}

impl Taps {
    fn new(poly_n: usize, sigma: f64) -> Taps {
        let n = poly_n / 2;
        let gs: Vec<f64> = (-(n as i64)..=n as i64)
            .map(|x| (-(x * x) as f64 / (2.0 * sigma * sigma)).exp())
            .collect();
        let s: f64 = gs.iter().sum();
        let g: Vec<f64> = gs.iter().map(|v| v / s).collect();
        let xs = || (-(n as i64)..=n as i64).map(|x| x as f64);
        // moments of the separable applicability
        let m2: f64 = xs().zip(&g).map(|(x, g)| g * x * x).sum();
        let m4: f64 = xs().zip(&g).map(|(x, g)| g * x * x * x * x).sum();
        let m22 = m2 * m2;
        // inverse of the (c, a_xx, a_yy) block [[1, m2, m2], [m2, m4, m22], [m2, m22, m4]]
        let (a, b, c, d) = (1.0, m2, m4, m22);
        let det = a * (c * c - d * d) - b * (b * c - d * b) + b * (b * d - c * b);
        let i03 = (b * d - b * c) / det; // cofactor(0, 1) / det
        let i33 = (a * c - b * b) / det; // cofactor(1, 1) / det
        Taps {
            n,
            g: g.iter().map(|&v| v as f32).collect(),
            xg: xs().zip(&g).map(|(x, g)| (x * g) as f32).collect(),
            xxg: xs().zip(&g).map(|(x, g)| (x * x * g) as f32).collect(),
            ig11: (1.0 / m2) as f32,
            ig03: i03 as f32,
            ig33: i33 as f32,
            ig55: (1.0 / m22) as f32,
        }
    }
}

/// Polynomial expansion of `src` into `dst` (same size): a vertical pass
/// into `vt` (`sum g f`, `sum y g f`, `sum y^2 g f`), then a horizontal one,
/// borders replicated.
fn poly_exp(src: &Image<f32>, vt: &mut Image<[f32; 3]>, dst: &mut Image<Poly>, t: &Taps) {
    let (w, h) = src.dims();
    let n = t.n as i64;
    let s = src.as_slice();
    let vert = |y: usize, row: &mut [[f32; 3]]| {
        row.fill([0.0; 3]);
        for k in -n..=n {
            let yy = (y as i64 + k).clamp(0, h as i64 - 1) as usize;
            let i = (k + n) as usize;
            let (g, xg, xxg) = (t.g[i], t.xg[i], t.xxg[i]);
            for (o, &f) in row.iter_mut().zip(&s[yy * w..(yy + 1) * w]) {
                o[0] += g * f;
                o[1] += xg * f;
                o[2] += xxg * f;
            }
        }
    };
    par_rows(vt.as_mut_slice(), w, h, vert);
    let vs = vt.as_slice();
    let horiz = |y: usize, row: &mut [Poly]| {
        let r = &vs[y * w..(y + 1) * w];
        for (x, o) in row.iter_mut().enumerate() {
            let (mut b1, mut b2, mut b3, mut b4, mut b5, mut b6) =
                (0f32, 0f32, 0f32, 0f32, 0f32, 0f32);
            for k in -n..=n {
                let xx = (x as i64 + k).clamp(0, w as i64 - 1) as usize;
                let i = (k + n) as usize;
                let [v0, v1, v2] = r[xx];
                b1 += t.g[i] * v0; // sum f
                b2 += t.xg[i] * v0; // sum x f
                b4 += t.xxg[i] * v0; // sum x^2 f
                b3 += t.g[i] * v1; // sum y f
                b6 += t.xg[i] * v1; // sum x y f
                b5 += t.g[i] * v2; // sum y^2 f
            }
            *o = [
                b2 * t.ig11,
                b3 * t.ig11,
                b1 * t.ig03 + b4 * t.ig33,
                b1 * t.ig03 + b5 * t.ig33,
                b6 * t.ig55,
            ];
        }
    };
    par_rows(dst.as_mut_slice(), w, h, horiz);
}

fn par_rows<T: Send>(
    data: &mut [T],
    w: usize,
    h: usize,
    body: impl Fn(usize, &mut [T]) + Sync + Send,
) {
    par_chunks(data, w, 1, h, body)
}

/// Runs `body(first_row, rows)` over chunks of `rows` rows (`w` wide), in
/// parallel for large images, each chunk compiled for AVX2 where the CPU
/// has it (`imaging::simd::avx2_enabled`; the same operations, so the same
/// numbers: no fused multiply-adds are formed).
fn par_chunks<T: Send>(
    data: &mut [T],
    w: usize,
    rows: usize,
    h: usize,
    body: impl Fn(usize, &mut [T]) + Sync + Send,
) {
    let avx2 = imaging::simd::avx2_enabled();
    let run = |k: usize, r: &mut [T]| {
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2,fma")]
            fn fast<T>(body: &impl Fn(usize, &mut [T]), y: usize, r: &mut [T]) {
                body(y, r)
            }
            if avx2 {
                // SAFETY: the CPU has AVX2 and FMA, checked by avx2_enabled.
                return unsafe { fast(&body, k * rows, r) };
            }
        }
        body(k * rows, r)
    };
    if w * h >= PAR_MIN_PIXELS {
        data.par_chunks_mut(w * rows)
            .enumerate()
            .for_each(|(k, r)| run(k, r));
    } else {
        data.chunks_mut(w * rows)
            .enumerate()
            .for_each(|(k, r)| run(k, r));
    }
}

/// Rows per band of the vertical running sum: long enough that the direct
/// sum starting each band is a small share, short enough for parallel work.
const VERT_BAND: usize = 16;

/// OpenCV's weights of the 5 pixels nearest each border.
const BORDER_W: [f32; 5] = [0.14, 0.14, 0.4472, 0.4472, 0.4472];

/// The five entries `[G11, G12, G22, h1, h2]` of the normal equations at
/// each pixel for the current flow.
fn update_matrices(r0: &Image<Poly>, r1: &Image<Poly>, flow: &Planes, m: &mut Image<Poly>) {
    let (w, h) = r0.dims();
    let (a0, a1) = (r0.as_slice(), r1.as_slice());
    let (fu, fv) = (flow.u.as_slice(), flow.v.as_slice());
    let body = |y: usize, row: &mut [Poly]| {
        for (x, o) in row.iter_mut().enumerate() {
            let q = y * w + x;
            let (dx, dy) = (fu[q], fv[q]);
            let (fx, fy) = (x as f32 + dx, y as f32 + dy);
            let (x1, y1) = (fx.floor(), fy.floor());
            let (xi, yi) = (x1 as i64, y1 as i64);
            let p0 = a0[q];
            let (mut r2, mut r3, r4, r5, r6);
            if xi >= 0 && yi >= 0 && xi < w as i64 - 1 && yi < h as i64 - 1 {
                let (ax, ay) = (fx - x1, fy - y1);
                let (w00, w01, w10, w11) = (
                    (1.0 - ax) * (1.0 - ay),
                    ax * (1.0 - ay),
                    (1.0 - ax) * ay,
                    ax * ay,
                );
                let b = yi as usize * w + xi as usize;
                let (p00, p01, p10, p11) = (a1[b], a1[b + 1], a1[b + w], a1[b + w + 1]);
                let s = |c: usize| w00 * p00[c] + w01 * p01[c] + w10 * p10[c] + w11 * p11[c];
                r2 = s(0);
                r3 = s(1);
                r4 = (p0[2] + s(2)) * 0.5;
                r5 = (p0[3] + s(3)) * 0.5;
                r6 = (p0[4] + s(4)) * 0.25;
            } else {
                r2 = 0.0;
                r3 = 0.0;
                r4 = p0[2];
                r5 = p0[3];
                r6 = p0[4] * 0.5;
            }
            r2 = (p0[0] - r2) * 0.5 + r4 * dx + r6 * dy;
            r3 = (p0[1] - r3) * 0.5 + r6 * dx + r5 * dy;
            let (mut r4, mut r5, mut r6) = (r4, r5, r6);
            let bw = |i: usize, n: usize| {
                if i < 5 {
                    BORDER_W[i]
                } else if n - 1 - i < 5 {
                    BORDER_W[n - 1 - i]
                } else {
                    1.0
                }
            };
            let scale = bw(x, w) * bw(y, h);
            if scale != 1.0 {
                r2 *= scale;
                r3 *= scale;
                r4 *= scale;
                r5 *= scale;
                r6 *= scale;
            }
            *o = [
                r4 * r4 + r6 * r6,
                (r4 + r5) * r6,
                r5 * r5 + r6 * r6,
                r4 * r2 + r6 * r3,
                r6 * r2 + r5 * r3,
            ];
        }
    };
    par_rows(m.as_mut_slice(), w, h, body);
}

/// Box-averages `m` over `win x win` (borders replicated) and solves each
/// pixel's 2x2 system into `flow`: a vertical pass of direct sums over the
/// window's rows (row-parallel, streaming contiguous rows), then per row a
/// horizontal running sum and the solve.
fn update_flow(m: &Image<Poly>, tmp: &mut Image<Poly>, win: usize, flow: &mut Planes) {
    let (w, h) = m.dims();
    let (lo, hi) = ((win - 1) / 2, win / 2);
    let ms = m.as_slice();
    // bands of rows: the band's first row summed directly, the next ones
    // by adding the row entering the window and removing the one leaving
    let clamp = |yy: i64| yy.clamp(0, h as i64 - 1) as usize;
    let vert = |y0: usize, band: &mut [Poly]| {
        let (first, rest) = band.split_at_mut(w);
        first.fill([0.0; 5]);
        for yy in y0 as i64 - lo as i64..=(y0 + hi) as i64 {
            let r = clamp(yy);
            for (o, p) in first.iter_mut().zip(&ms[r * w..(r + 1) * w]) {
                for c in 0..5 {
                    o[c] += p[c];
                }
            }
        }
        let mut prev: &[Poly] = first;
        for (k, row) in rest.chunks_exact_mut(w).enumerate() {
            let y = y0 + 1 + k;
            let (add, sub) = (clamp((y + hi) as i64), clamp(y as i64 - 1 - lo as i64));
            let (add, sub) = (&ms[add * w..(add + 1) * w], &ms[sub * w..(sub + 1) * w]);
            for (((o, p), a), s) in row.iter_mut().zip(prev).zip(add).zip(sub) {
                for c in 0..5 {
                    o[c] = p[c] + (a[c] - s[c]);
                }
            }
            prev = row;
        }
    };
    par_chunks(tmp.as_mut_slice(), w, VERT_BAND, h, vert);
    let ts = tmp.as_slice();
    let norm = 1.0 / (win * win) as f32;
    let horiz = |y: usize, u: &mut [f32], v: &mut [f32]| {
        let r = &ts[y * w..(y + 1) * w];
        let at = |x: i64| r[x.clamp(0, w as i64 - 1) as usize];
        let mut s = [0f32; 5];
        for x in -(lo as i64)..=hi as i64 {
            let p = at(x);
            for c in 0..5 {
                s[c] += p[c];
            }
        }
        for x in 0..w {
            let (g11, g12, g22, h1, h2) = (
                (s[0] * norm) as f64,
                (s[1] * norm) as f64,
                (s[2] * norm) as f64,
                (s[3] * norm) as f64,
                (s[4] * norm) as f64,
            );
            let idet = 1.0 / (g11 * g22 - g12 * g12 + 1e-3);
            u[x] = ((g22 * h1 - g12 * h2) * idet) as f32;
            v[x] = ((g11 * h2 - g12 * h1) * idet) as f32;
            let (add, sub) = (at(x as i64 + hi as i64 + 1), at(x as i64 - lo as i64));
            for c in 0..5 {
                s[c] += add[c] - sub[c];
            }
        }
    };
    super::planes::for_rows2(&mut flow.u, &mut flow.v, horiz);
}

/// Farnebäck dense flow with its workspace (see the module docs).
///
/// # Example
/// ```
/// use flow::dense::{DenseFlow, Farneback, FarnebackParams};
/// use imaging::Image;
/// let f = |dx: f32| Image::<u8>::from_fn(64, 64, |x, y| {
///     (128.0 + 60.0 * ((x as f32 - dx) * 0.3).sin() * (y as f32 * 0.25).cos()) as u8
/// });
/// let (a, b) = (f(0.0)?, f(1.0)?);
/// let mut fb = Farneback::new(FarnebackParams::default())?;
/// let flow = fb.compute(a.as_ref(), b.as_ref())?;
/// assert!((flow.get(32, 32)[0] - 1.0).abs() < 0.2);
/// # Ok::<(), flow::FlowError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Farneback {
    params: FarnebackParams,
    taps: Taps,
    f: [Image<f32>; 2],
    blurred: Image<f32>,
    level: Image<f32>,
    vt: Image<[f32; 3]>,
    r: [Image<Poly>; 2],
    m: Image<Poly>,
    tmp: Image<Poly>,
    flow: Planes,
    coarse: Planes,
}

impl Farneback {
    /// A method value with validated parameters and empty buffers.
    ///
    /// # Errors
    /// [`FlowError::InvalidParameter`] for a parameter out of range.
    pub fn new(params: FarnebackParams) -> Result<Self, FlowError> {
        params.validate()?;
        let one = || Image::new(1, 1).expect("1x1 is not empty");
        Ok(Farneback {
            params,
            taps: Taps::new(params.poly_n, params.poly_sigma),
            f: [one(), one()],
            blurred: one(),
            level: one(),
            vt: Image::new(1, 1)?,
            r: [Image::new(1, 1)?, Image::new(1, 1)?],
            m: Image::new(1, 1)?,
            tmp: Image::new(1, 1)?,
            flow: Planes::new(),
            coarse: Planes::new(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &FarnebackParams {
        &self.params
    }
}

impl DenseFlow for Farneback {
    fn name(&self) -> &'static str {
        "farneback"
    }

    fn compute_into(
        &mut self,
        prev: ImageRef<'_, u8>,
        next: ImageRef<'_, u8>,
        init: Option<ImageRef<'_, FlowVec>>,
        mut flow: ImageMut<'_, FlowVec>,
    ) -> Result<(), FlowError> {
        check_inputs(prev, next, init, &flow)?;
        let (w, h) = prev.dims();
        let p = self.params;
        to_f32(prev, &mut self.f[0])?;
        to_f32(next, &mut self.f[1])?;
        self.blurred.ensure_size(w, h)?;
        // OpenCV: levels whose smaller side would fall under 32 are skipped
        let mut levels = 0;
        let mut scale = 1.0;
        while levels < p.levels {
            scale *= p.pyr_scale;
            if (w as f64) * scale < 32.0 || (h as f64) * scale < 32.0 {
                break;
            }
            levels += 1;
        }
        for k in (0..=levels).rev() {
            let scale = p.pyr_scale.powi(k as i32);
            let sigma = (1.0 / scale - 1.0) * 0.5;
            let ks = (((sigma * 5.0).round_ties_even() as usize) | 1).max(3);
            let lw = ((w as f64 * scale).round_ties_even() as usize).max(1);
            let lh = ((h as f64 * scale).round_ties_even() as usize).max(1);
            if k == levels {
                self.flow.start(&mut self.coarse, (lw, lh), init)?;
            } else {
                std::mem::swap(&mut self.flow, &mut self.coarse);
                self.flow.ensure(lw, lh)?;
                resize_bilinear_into(self.coarse.u.as_ref(), self.flow.u.as_mut())?;
                resize_bilinear_into(self.coarse.v.as_ref(), self.flow.v.as_mut())?;
                let s = (1.0 / p.pyr_scale) as f32;
                self.flow.u.as_mut_slice().iter_mut().for_each(|a| *a *= s);
                self.flow.v.as_mut_slice().iter_mut().for_each(|a| *a *= s);
            }
            self.level.ensure_size(lw, lh)?;
            self.vt.ensure_size(lw, lh)?;
            self.m.ensure_size(lw, lh)?;
            self.tmp.ensure_size(lw, lh)?;
            for i in 0..2 {
                let g = GaussianParams::new(sigma).with_ksize(ks, ks);
                gaussian_blur_f32_into(self.f[i].as_ref(), self.blurred.as_mut(), &g)?;
                resize_bilinear_into(self.blurred.as_ref(), self.level.as_mut())?;
                self.r[i].ensure_size(lw, lh)?;
                poly_exp(&self.level, &mut self.vt, &mut self.r[i], &self.taps);
            }
            update_matrices(&self.r[0], &self.r[1], &self.flow, &mut self.m);
            for it in 0..p.iterations {
                update_flow(&self.m, &mut self.tmp, p.winsize, &mut self.flow);
                if it + 1 < p.iterations {
                    update_matrices(&self.r[0], &self.r[1], &self.flow, &mut self.m);
                }
            }
        }
        self.flow.store(flow.rb());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The banded running box sum and the solve against direct f64 sums
    /// of every window (replicated borders), on sizes with a short last
    /// band, both builds.
    #[test]
    fn update_flow_matches_direct_window_sums() {
        for (w, h, win) in [(23usize, 37usize, 13usize), (40, 16, 5), (9, 50, 7)] {
            let mut s = 12345u32;
            let mut next = || {
                s ^= s << 13;
                s ^= s >> 17;
                s ^= s << 5;
                s as f32 / u32::MAX as f32
            };
            let mut m = Image::<Poly>::new(w, h).unwrap();
            for p in m.as_mut_slice() {
                // a positive-definite G and any h
                let (a, b) = (1.0 + next(), 1.0 + next());
                *p = [a, 0.3 * next(), b, next() - 0.5, next() - 0.5];
            }
            let (lo, hi) = ((win - 1) / 2, win / 2);
            let at = |x: i64, y: i64| {
                m.as_slice()
                    [y.clamp(0, h as i64 - 1) as usize * w + x.clamp(0, w as i64 - 1) as usize]
            };
            let mut results = Vec::new();
            for portable in [true, false] {
                let _g = portable.then(|| imaging::simd::force(imaging::simd::Path::Portable));
                let mut tmp = Image::<Poly>::new(1, 1).unwrap();
                tmp.ensure_size(w, h).unwrap();
                let mut flow = Planes::new();
                flow.ensure(w, h).unwrap();
                update_flow(&m, &mut tmp, win, &mut flow);
                for y in 0..h {
                    for x in 0..w {
                        let mut g = [0f64; 5];
                        for yy in y as i64 - lo as i64..=(y + hi) as i64 {
                            for xx in x as i64 - lo as i64..=(x + hi) as i64 {
                                let p = at(xx, yy);
                                for c in 0..5 {
                                    g[c] += p[c] as f64;
                                }
                            }
                        }
                        let n = (win * win) as f64;
                        let g = g.map(|v| v / n);
                        let idet = 1.0 / (g[0] * g[2] - g[1] * g[1] + 1e-3);
                        let u = (g[2] * g[3] - g[1] * g[4]) * idet;
                        let v = (g[0] * g[4] - g[1] * g[3]) * idet;
                        let (fu, fv) = (flow.u.row(y)[x] as f64, flow.v.row(y)[x] as f64);
                        assert!(
                            (fu - u).abs() < 1e-4 && (fv - v).abs() < 1e-4,
                            "{w}x{h} win {win} at ({x}, {y}): {fu} {fv} vs {u} {v}"
                        );
                    }
                }
                results.push((flow.u.as_slice().to_vec(), flow.v.as_slice().to_vec()));
            }
            assert_eq!(results[0], results[1], "portable and AVX2 differ");
        }
    }
}
