//! Variational refinement of a dense flow: the energy of Brox, Bruhn,
//! Papenberg and Weickert ("High accuracy optical flow estimation based on
//! a theory for warping", ECCV 2004) with the normalised data terms of
//! Weinzaepfel et al. ("DeepFlow", ICCV 2013), linearised once around the
//! given flow `w` and minimised for the increment `dw` by lagged-weight
//! fixed-point iterations, each a few red-black SOR sweeps. This is the
//! last stage of each DIS level (Kroeger et al. 2016, section 2.3) and of
//! OpenCV's `VariationalRefinement`, whose defaults it keeps (`alpha` 20,
//! `gamma` 10, `delta` 5, `omega` 1.6, `zeta` 0.1, `epsilon` 0.001).
//!
//! With `I_z = I_1(x + w) - I_0`, derivatives taken on the average of `I_0`
//! and the warped `I_1`, `Psi(s^2) = sqrt(s^2 + epsilon^2)`:
//!
//! ```text
//! E(dw) = sum  delta/2 Psi((I_z + I_x du + I_y dv)^2 / (|grad I|^2 + zeta^2))
//!            + gamma/2 Psi((I_xz + I_xx du + I_xy dv)^2 / (I_xx^2 + I_xy^2 + zeta^2)
//!                        + (I_yz + I_xy du + I_yy dv)^2 / (I_yy^2 + I_xy^2 + zeta^2))
//!            + alpha/2 Psi(|grad (w + dw)|^2)
//! ```
//!
//! One difference from OpenCV, on purpose: its derivatives are
//! unnormalised `[-1, 0, 1]` differences (twice the derivative), so each
//! linearisation only moves half way to the data term's optimum; here they
//! are central differences, and `alpha` and the data weights were chosen
//! for that (see [`VariationalParams::default`]).

use super::planes::{PAR_MIN_PIXELS, Planes, Warper, central_gradient, for_rows2};
use super::require;
use crate::error::FlowError;
use imaging::Image;
use rayon::prelude::*;

/// Parameters of the refinement.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct VariationalParams {
    /// Smoothness weight.
    pub alpha: f32,
    /// Gradient-constancy weight.
    pub gamma: f32,
    /// Brightness-constancy weight.
    pub delta: f32,
    /// SOR relaxation factor, in (0, 2).
    pub omega: f32,
    /// Fixed-point iterations (robust weights re-evaluated each time);
    /// 0 turns the refinement off.
    pub fixed_point_iterations: usize,
    /// SOR sweeps per fixed-point iteration.
    pub sor_iterations: usize,
    /// Linearisations: each warps `I_1` by the flow so far and runs the
    /// fixed-point iterations for a new increment (OpenCV: 1).
    pub warps: usize,
    /// Image-edge weighting of the smoothness, DeepFlow's local weight
    /// `alpha(x) = alpha exp(-kappa |grad I(x)|)` (intensities 0..255; 0:
    /// uniform, OpenCV's), so motion edges may follow image edges.
    pub kappa: f32,
}

impl Default for VariationalParams {
    /// OpenCV's `VariationalRefinement` values: `alpha` 20, `gamma` 10,
    /// `delta` 5, `omega` 1.6, one linearisation of 5 fixed-point
    /// iterations of 5 SOR sweeps.
    fn default() -> Self {
        VariationalParams {
            alpha: 20.0,
            gamma: 10.0,
            delta: 5.0,
            omega: 1.6,
            fixed_point_iterations: 5,
            sor_iterations: 5,
            warps: 1,
            kappa: 0.0,
        }
    }
}

impl VariationalParams {
    pub(crate) fn validate(&self) -> Result<(), FlowError> {
        let nonneg = |v: f32| v.is_finite() && v >= 0.0;
        require(nonneg(self.alpha), "alpha", "must be finite and >= 0")?;
        require(nonneg(self.gamma), "gamma", "must be finite and >= 0")?;
        require(nonneg(self.delta), "delta", "must be finite and >= 0")?;
        require(
            self.omega.is_finite() && self.omega > 0.0 && self.omega < 2.0,
            "omega",
            "must be in (0, 2)",
        )?;
        require(
            self.sor_iterations > 0 || self.fixed_point_iterations == 0,
            "sor_iterations",
            "must be at least 1",
        )?;
        require((1..=32).contains(&self.warps), "warps", "must be 1..=32")?;
        Ok(())
    }
}

const ZETA2: f32 = 0.1 * 0.1;
const EPS2: f32 = 0.001 * 0.001;

/// The refinement with its workspace (every buffer sized on first use and
/// kept, so a sequence allocates nothing per frame).
#[derive(Debug, Clone)]
pub(crate) struct Variational {
    params: VariationalParams,
    warper: Warper,
    warped: Image<f32>,
    avg: Image<f32>,
    ix: Image<f32>,
    iy: Image<f32>,
    iz: Image<f32>,
    ixx: Image<f32>,
    ixy: Image<f32>,
    iyx: Image<f32>,
    iyy: Image<f32>,
    ixz: Image<f32>,
    iyz: Image<f32>,
    /// `omega / (A11 + sum of edge weights)`, then `A22`'s
    inv_u: Image<f32>,
    inv_v: Image<f32>,
    a12: Image<f32>,
    /// right-hand sides including the smoothness of `w`
    bu: Image<f32>,
    bv: Image<f32>,
    /// smoothness weight of each pixel's right and lower edges
    ws: Image<f32>,
    /// the local factor `exp(-kappa |grad I|)` of the smoothness weight
    local: Image<f32>,
    du: Planes,
    dn: Planes,
    zero_row: Vec<f32>,
}

impl Variational {
    pub fn new(params: VariationalParams) -> Result<Self, FlowError> {
        params.validate()?;
        let one = || Image::new(1, 1).expect("1x1 is not empty");
        Ok(Variational {
            params,
            warper: Warper::new(),
            warped: one(),
            avg: one(),
            ix: one(),
            iy: one(),
            iz: one(),
            ixx: one(),
            ixy: one(),
            iyx: one(),
            iyy: one(),
            ixz: one(),
            iyz: one(),
            inv_u: one(),
            inv_v: one(),
            a12: one(),
            bu: one(),
            bv: one(),
            ws: one(),
            local: one(),
            du: Planes::new(),
            dn: Planes::new(),
            zero_row: Vec::new(),
        })
    }

    /// Refines `flow` (from `i0` to `i1`, all of one size) in place.
    pub fn refine(
        &mut self,
        i0: &Image<f32>,
        i1: &Image<f32>,
        flow: &mut Planes,
        avx2: bool,
    ) -> Result<(), FlowError> {
        if self.params.fixed_point_iterations == 0 {
            return Ok(());
        }
        for _ in 0..self.params.warps {
            self.linearised(i0, i1, flow, avx2)?;
        }
        Ok(())
    }

    /// One linearisation: warp, then the fixed-point iterations for the
    /// increment, added to `flow`.
    fn linearised(
        &mut self,
        i0: &Image<f32>,
        i1: &Image<f32>,
        flow: &mut Planes,
        avx2: bool,
    ) -> Result<(), FlowError> {
        let p = self.params;
        let (w, h) = i0.dims();
        for b in [
            &mut self.warped,
            &mut self.avg,
            &mut self.ix,
            &mut self.iy,
            &mut self.iz,
            &mut self.ixx,
            &mut self.ixy,
            &mut self.iyx,
            &mut self.iyy,
            &mut self.ixz,
            &mut self.iyz,
            &mut self.inv_u,
            &mut self.inv_v,
            &mut self.a12,
            &mut self.bu,
            &mut self.bv,
            &mut self.ws,
            &mut self.local,
        ] {
            b.ensure_size(w, h)?;
        }
        self.du.ensure(w, h)?;
        self.dn.ensure(w, h)?;
        self.du.zero();
        self.zero_row.clear();
        self.zero_row.resize(w, 0.0);
        self.warper.set_flow(flow)?;
        self.warper.warp(i1, &mut self.warped)?;
        for ((a, z), (&x, &y)) in self
            .avg
            .as_mut_slice()
            .iter_mut()
            .zip(self.iz.as_mut_slice().iter_mut())
            .zip(i0.as_slice().iter().zip(self.warped.as_slice()))
        {
            *a = 0.5 * (x + y);
            *z = y - x;
        }
        central_gradient(&self.avg, &mut self.ix, &mut self.iy);
        central_gradient(&self.iz, &mut self.ixz, &mut self.iyz);
        central_gradient(&self.ix, &mut self.ixx, &mut self.ixy);
        central_gradient(&self.iy, &mut self.iyx, &mut self.iyy);
        let kappa = p.kappa;
        for ((l, &x), &y) in self
            .local
            .as_mut_slice()
            .iter_mut()
            .zip(self.ix.as_slice())
            .zip(self.iy.as_slice())
        {
            *l = if kappa > 0.0 {
                (-kappa * (x * x + y * y).sqrt()).exp()
            } else {
                1.0
            };
        }
        for _ in 0..p.fixed_point_iterations {
            self.data_and_smoothness(flow, avx2);
            for _ in 0..p.sor_iterations {
                for colour in [0, 1] {
                    let sys = System {
                        w,
                        h,
                        inv_u: self.inv_u.as_slice(),
                        inv_v: self.inv_v.as_slice(),
                        a12: self.a12.as_slice(),
                        bu: self.bu.as_slice(),
                        bv: self.bv.as_slice(),
                        ws: self.ws.as_slice(),
                        zero: &self.zero_row,
                        omega: p.omega,
                    };
                    sor_pass(&sys, &self.du, &mut self.dn, colour, avx2);
                    std::mem::swap(&mut self.du, &mut self.dn);
                }
            }
        }
        for (a, d) in flow.u.as_mut_slice().iter_mut().zip(self.du.u.as_slice()) {
            *a += d;
        }
        for (a, d) in flow.v.as_mut_slice().iter_mut().zip(self.du.v.as_slice()) {
            *a += d;
        }
        Ok(())
    }

    /// The linear system of one fixed-point iteration at the current
    /// increment: robust data weights into `inv_u`, `inv_v`, `a12`, `bu`,
    /// `bv`, smoothness weights into `ws`.
    fn data_and_smoothness(&mut self, flow: &Planes, avx2: bool) {
        let p = self.params;
        let (w, h) = self.ws.dims();
        let (u0, v0) = (flow.u.as_slice(), flow.v.as_slice());
        let (du, dv) = (self.du.u.as_slice(), self.du.v.as_slice());
        let local = self.local.as_slice();
        // smoothness weight from forward differences of w + dw
        {
            let a2 = 0.5 * p.alpha;
            let body = |y: usize, row: &mut [f32]| {
                smooth_row_dispatch(a2, w, h, y, [u0, v0, du, dv, local], row, avx2);
            };
            let s = self.ws.as_mut_slice();
            if w * h >= PAR_MIN_PIXELS {
                s.par_chunks_mut(w)
                    .enumerate()
                    .for_each(|(y, r)| body(y, r));
            } else {
                s.chunks_mut(w).enumerate().for_each(|(y, r)| body(y, r));
            }
        }
        let d = Derivs {
            ix: self.ix.as_slice(),
            iy: self.iy.as_slice(),
            iz: self.iz.as_slice(),
            ixx: self.ixx.as_slice(),
            ixy: self.ixy.as_slice(),
            iyy: self.iyy.as_slice(),
            ixz: self.ixz.as_slice(),
            iyz: self.iyz.as_slice(),
        };
        let ws = self.ws.as_slice();
        let (d2, g2) = (0.5 * p.delta, 0.5 * p.gamma);
        let omega = p.omega;
        let inp = RowInputs {
            w,
            h,
            d,
            u0,
            v0,
            du,
            dv,
            ws,
            d2,
            g2,
            omega,
        };
        let body = |y: usize,
                    iu: &mut [f32],
                    iv: &mut [f32],
                    a12: &mut [f32],
                    bu: &mut [f32],
                    bv: &mut [f32]| {
            system_row_dispatch(&inp, y, [iu, iv, a12, bu, bv], avx2);
        };
        let (iu, iv, a12, bu, bv) = (
            self.inv_u.as_mut_slice(),
            self.inv_v.as_mut_slice(),
            self.a12.as_mut_slice(),
            self.bu.as_mut_slice(),
            self.bv.as_mut_slice(),
        );
        if w * h >= PAR_MIN_PIXELS {
            iu.par_chunks_mut(w)
                .zip(iv.par_chunks_mut(w))
                .zip(a12.par_chunks_mut(w))
                .zip(bu.par_chunks_mut(w).zip(bv.par_chunks_mut(w)))
                .enumerate()
                .for_each(|(y, (((a, b), c), (e, f)))| body(y, a, b, c, e, f));
        } else {
            for (y, (((a, b), c), (e, f))) in iu
                .chunks_mut(w)
                .zip(iv.chunks_mut(w))
                .zip(a12.chunks_mut(w))
                .zip(bu.chunks_mut(w).zip(bv.chunks_mut(w)))
                .enumerate()
            {
                body(y, a, b, c, e, f);
            }
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn smooth_row_dispatch(
    a2: f32,
    w: usize,
    h: usize,
    y: usize,
    f: [&[f32]; 5],
    out: &mut [f32],
    avx2: bool,
) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2,fma")]
        fn fast(a2: f32, w: usize, h: usize, y: usize, f: [&[f32]; 5], out: &mut [f32]) {
            smooth_row(a2, w, h, y, f, out)
        }
        if avx2 {
            // SAFETY: `avx2` is true only where the CPU has AVX2 and FMA.
            return unsafe { fast(a2, w, h, y, f, out) };
        }
    }
    let _ = avx2;
    smooth_row(a2, w, h, y, f, out)
}

/// Row `y` of the smoothness weights `alpha/2 / sqrt(|grad (w + dw)|^2 +
/// epsilon^2)` times the local factor, forward differences (zero past the
/// last column and row); `f` = `[u0, v0, du, dv, local]`.
#[inline(always)]
fn smooth_row(a2: f32, w: usize, h: usize, y: usize, f: [&[f32]; 5], out: &mut [f32]) {
    let [u0, v0, du, dv, local] = f;
    let local = row(local, y, w);
    let yn = if y + 1 < h { y + 1 } else { y };
    let (cu0, cv0, cdu, cdv) = (row(u0, y, w), row(v0, y, w), row(du, y, w), row(dv, y, w));
    let (nu0, nv0, ndu, ndv) = (
        row(u0, yn, w),
        row(v0, yn, w),
        row(du, yn, w),
        row(dv, yn, w),
    );
    for x in 0..w {
        let xr = if x + 1 < w { x + 1 } else { x };
        let (uc, vc) = (cu0[x] + cdu[x], cv0[x] + cdv[x]);
        let ux = cu0[xr] + cdu[xr] - uc;
        let vx = cv0[xr] + cdv[xr] - vc;
        let uy = nu0[x] + ndu[x] - uc;
        let vy = nv0[x] + ndv[x] - vc;
        out[x] = a2 * local[x] / (ux * ux + uy * uy + vx * vx + vy * vy + EPS2).sqrt();
    }
}

/// What [`system_row`] reads.
struct RowInputs<'a> {
    w: usize,
    h: usize,
    d: Derivs<'a>,
    u0: &'a [f32],
    v0: &'a [f32],
    du: &'a [f32],
    dv: &'a [f32],
    ws: &'a [f32],
    d2: f32,
    g2: f32,
    omega: f32,
}

fn system_row_dispatch(inp: &RowInputs<'_>, y: usize, out: [&mut [f32]; 5], avx2: bool) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2,fma")]
        fn fast(inp: &RowInputs<'_>, y: usize, out: [&mut [f32]; 5]) {
            system_row(inp, y, out)
        }
        if avx2 {
            // SAFETY: `avx2` is true only where the CPU has AVX2 and FMA.
            return unsafe { fast(inp, y, out) };
        }
    }
    let _ = avx2;
    system_row(inp, y, out)
}

/// Row `y` of the linear system: the data terms' `A` and `b`, then the
/// smoothness edges folded in (`out` = `omega / (A11 + sum w)`, `omega /
/// (A22 + sum w)`, `A12`, `b1 + sum w (u0_n - u0)`, `b2 + ...`).
#[inline(always)]
fn system_row(inp: &RowInputs<'_>, y: usize, out: [&mut [f32]; 5]) {
    let RowInputs {
        w,
        h,
        ref d,
        u0,
        v0,
        du,
        dv,
        ws,
        d2,
        g2,
        omega,
    } = *inp;
    let [iu, iv, a12, bu, bv] = out;
    let o = y * w;
    let r = o..o + w;
    let (ix, iy, iz) = (&d.ix[r.clone()], &d.iy[r.clone()], &d.iz[r.clone()]);
    let (ixx, ixy, iyy) = (&d.ixx[r.clone()], &d.ixy[r.clone()], &d.iyy[r.clone()]);
    let (ixz, iyz) = (&d.ixz[r.clone()], &d.iyz[r.clone()]);
    let (du, dv) = (&du[r.clone()], &dv[r.clone()]);
    // the data terms (branch-free over the row, so it vectorises):
    // A11 into iu, A22 into iv until the smoothness is added
    for x in 0..w {
        let (ix, iy, iz) = (ix[x], iy[x], iz[x]);
        let (ddu, ddv) = (du[x], dv[x]);
        // brightness constancy, normalised
        let norm = ix * ix + iy * iy + ZETA2;
        let rr = iz + ix * ddu + iy * ddv;
        let wd = d2 / (rr * rr / norm + EPS2).sqrt() / norm;
        // gradient constancy, normalised per component
        let (ixx, ixy, iyy) = (ixx[x], ixy[x], iyy[x]);
        let (ixz, iyz) = (ixz[x], iyz[x]);
        let nx = ixx * ixx + ixy * ixy + ZETA2;
        let ny = iyy * iyy + ixy * ixy + ZETA2;
        let rx = ixz + ixx * ddu + ixy * ddv;
        let ry = iyz + ixy * ddu + iyy * ddv;
        let wg = g2 / (rx * rx / nx + ry * ry / ny + EPS2).sqrt();
        let (gx, gy) = (wg / nx, wg / ny);
        iu[x] = wd * ix * ix + ZETA2 + gx * ixx * ixx + gy * ixy * ixy;
        a12[x] = wd * ix * iy + gx * ixx * ixy + gy * ixy * iyy;
        iv[x] = wd * iy * iy + ZETA2 + gx * ixy * ixy + gy * iyy * iyy;
        bu[x] = -wd * iz * ix - gx * ixx * ixz - gy * ixy * iyz;
        bv[x] = -wd * iz * iy - gx * ixy * ixz - gy * iyy * iyz;
    }
    // smoothness: edges right, down (this pixel's weight), left, up
    let (u0r, v0r) = (&u0[r.clone()], &v0[r.clone()]);
    let wsr = &ws[r.clone()];
    let up = if y > 0 { Some(o - w) } else { None };
    let dn = if y + 1 < h { Some(o + w) } else { None };
    let edge_sums = |x: usize| -> (f32, f32, f32) {
        let (uc, vc) = (u0r[x], v0r[x]);
        let (mut sw, mut su, mut sv) = (0f32, 0f32, 0f32);
        if x + 1 < w {
            sw += wsr[x];
            su += wsr[x] * (u0r[x + 1] - uc);
            sv += wsr[x] * (v0r[x + 1] - vc);
        }
        if x > 0 {
            sw += wsr[x - 1];
            su += wsr[x - 1] * (u0r[x - 1] - uc);
            sv += wsr[x - 1] * (v0r[x - 1] - vc);
        }
        (sw, su, sv)
    };
    for x in 0..w {
        let (mut sw, mut su, mut sv) = if x == 0 || x + 1 == w {
            edge_sums(x)
        } else {
            let (uc, vc) = (u0r[x], v0r[x]);
            (
                wsr[x] + wsr[x - 1],
                wsr[x] * (u0r[x + 1] - uc) + wsr[x - 1] * (u0r[x - 1] - uc),
                wsr[x] * (v0r[x + 1] - vc) + wsr[x - 1] * (v0r[x - 1] - vc),
            )
        };
        let (uc, vc) = (u0r[x], v0r[x]);
        if let Some(q) = dn {
            let e = wsr[x];
            sw += e;
            su += e * (u0[q + x] - uc);
            sv += e * (v0[q + x] - vc);
        }
        if let Some(q) = up {
            let e = ws[q + x];
            sw += e;
            su += e * (u0[q + x] - uc);
            sv += e * (v0[q + x] - vc);
        }
        iu[x] = omega / (iu[x] + sw);
        iv[x] = omega / (iv[x] + sw);
        bu[x] += su;
        bv[x] += sv;
    }
}

struct Derivs<'a> {
    ix: &'a [f32],
    iy: &'a [f32],
    iz: &'a [f32],
    ixx: &'a [f32],
    ixy: &'a [f32],
    iyy: &'a [f32],
    ixz: &'a [f32],
    iyz: &'a [f32],
}

/// The linear system of one fixed-point iteration, as the SOR sweeps read it.
pub(crate) struct System<'a> {
    pub w: usize,
    pub h: usize,
    pub inv_u: &'a [f32],
    pub inv_v: &'a [f32],
    pub a12: &'a [f32],
    pub bu: &'a [f32],
    pub bv: &'a [f32],
    pub ws: &'a [f32],
    pub zero: &'a [f32],
    pub omega: f32,
}

/// One red-black half sweep: the pixels with `(x + y) % 2 == colour` get
/// their SOR update from `src` (whose other-colour pixels they read), the
/// rest are copied, all into `dst`. Rows are independent, so the rows run
/// in parallel with the same result as in sequence; each row computes every
/// pixel (contiguous, vectorisable) and keeps its colour's lanes.
pub(crate) fn sor_pass(
    sys: &System<'_>,
    src: &Planes,
    dst: &mut Planes,
    colour: usize,
    avx2: bool,
) {
    let (su, sv) = (src.u.as_slice(), src.v.as_slice());
    let run = |y: usize, du: &mut [f32], dv: &mut [f32]| {
        sor_row_dispatch(sys, su, sv, y, colour, du, dv, avx2);
    };
    for_rows2(&mut dst.u, &mut dst.v, run);
}

#[allow(clippy::too_many_arguments)]
fn sor_row_dispatch(
    sys: &System<'_>,
    su: &[f32],
    sv: &[f32],
    y: usize,
    colour: usize,
    du: &mut [f32],
    dv: &mut [f32],
    avx2: bool,
) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2,fma")]
        #[allow(clippy::too_many_arguments)]
        fn fast(
            sys: &System<'_>,
            su: &[f32],
            sv: &[f32],
            y: usize,
            colour: usize,
            du: &mut [f32],
            dv: &mut [f32],
        ) {
            sor_row(sys, su, sv, y, colour, du, dv)
        }
        if avx2 {
            // SAFETY: the caller passes `avx2` true only where the CPU has
            // AVX2 and FMA (`imaging::simd::avx2_enabled`).
            return unsafe { fast(sys, su, sv, y, colour, du, dv) };
        }
    }
    let _ = avx2;
    sor_row(sys, su, sv, y, colour, du, dv)
}

/// Row `k` of a plane `w` wide.
#[inline(always)]
fn row(s: &[f32], k: usize, w: usize) -> &[f32] {
    &s[k * w..(k + 1) * w]
}

/// The SOR update of row `y` (see [`sor_pass`]):
/// `du = (1 - omega) du + omega (bu - a12 dv + sum_n w_n du_n) / (A11 + sum_n w_n)`,
/// then `dv` likewise with the new `du`.
#[inline(always)]
fn sor_row(
    sys: &System<'_>,
    su: &[f32],
    sv: &[f32],
    y: usize,
    colour: usize,
    du: &mut [f32],
    dv: &mut [f32],
) {
    let (w, h) = (sys.w, sys.h);
    let o = y * w;
    let (cu, cv) = (row(su, y, w), row(sv, y, w));
    // rows above and below, with zero edge weights past the border
    let (uu, uv, wu) = if y > 0 {
        (row(su, y - 1, w), row(sv, y - 1, w), row(sys.ws, y - 1, w))
    } else {
        (cu, cv, sys.zero)
    };
    let (lu, lv) = if y + 1 < h {
        (row(su, y + 1, w), row(sv, y + 1, w))
    } else {
        (cu, cv)
    };
    let wd = if y + 1 < h {
        row(sys.ws, y, w)
    } else {
        sys.zero
    };
    let wr = row(sys.ws, y, w);
    let (iu, iv, a12) = (
        &sys.inv_u[o..o + w],
        &sys.inv_v[o..o + w],
        &sys.a12[o..o + w],
    );
    let (bu, bv) = (&sys.bu[o..o + w], &sys.bv[o..o + w]);
    let keep = 1.0 - sys.omega;
    let first = (colour + y) % 2;
    // one pixel, with its left and right neighbours' (weight, u, v)
    let at = |x: usize, l: (f32, f32, f32), r: (f32, f32, f32)| {
        update(
            keep,
            [l.0, r.0, wu[x], wd[x]],
            [l.1, r.1, uu[x], lu[x]],
            [l.2, r.2, uv[x], lv[x]],
            (cu[x], cv[x]),
            (iu[x], iv[x], a12[x], bu[x], bv[x]),
        )
    };
    if w == 1 {
        du[0] = cu[0];
        dv[0] = cv[0];
        if first == 0 {
            (du[0], dv[0]) = at(0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0));
        }
        return;
    }
    // the border columns
    du[0] = cu[0];
    dv[0] = cv[0];
    if first == 0 {
        (du[0], dv[0]) = at(0, (0.0, 0.0, 0.0), (wr[0], cu[1], cv[1]));
    }
    let x = w - 1;
    du[x] = cu[x];
    dv[x] = cv[x];
    if x % 2 == first {
        (du[x], dv[x]) = at(x, (wr[x - 1], cu[x - 1], cv[x - 1]), (0.0, 0.0, 0.0));
    }
    // the interior, every pixel computed (equal-length slices, so the loop
    // vectorises) and the colour's lanes kept
    let n = w - 2;
    let (wl, wc) = (&wr[..n], &wr[1..n + 1]);
    let (ul, uc, ur) = (&cu[..n], &cu[1..n + 1], &cu[2..n + 2]);
    let (vl, vc, vr) = (&cv[..n], &cv[1..n + 1], &cv[2..n + 2]);
    let (wu, wd) = (&wu[1..n + 1], &wd[1..n + 1]);
    let (uu, uv, lu, lv) = (&uu[1..n + 1], &uv[1..n + 1], &lu[1..n + 1], &lv[1..n + 1]);
    let (iu, iv, a12) = (&iu[1..n + 1], &iv[1..n + 1], &a12[1..n + 1]);
    let (bu, bv) = (&bu[1..n + 1], &bv[1..n + 1]);
    let (du, dv) = (&mut du[1..n + 1], &mut dv[1..n + 1]);
    for k in 0..n {
        let (u, v) = update(
            keep,
            [wl[k], wc[k], wu[k], wd[k]],
            [ul[k], ur[k], uu[k], lu[k]],
            [vl[k], vr[k], uv[k], lv[k]],
            (uc[k], vc[k]),
            (iu[k], iv[k], a12[k], bu[k], bv[k]),
        );
        let mine = (k + 1) % 2 == first;
        du[k] = if mine { u } else { uc[k] };
        dv[k] = if mine { v } else { vc[k] };
    }
}

/// The SOR update of one pixel from its neighbours' weights `wn` and
/// increments `un`, `vn` (left, right, up, down), its own increment `c`
/// and its system row `(omega / a11', omega / a22', a12, bu, bv)`.
#[inline(always)]
fn update(
    keep: f32,
    wn: [f32; 4],
    un: [f32; 4],
    vn: [f32; 4],
    c: (f32, f32),
    sys: (f32, f32, f32, f32, f32),
) -> (f32, f32) {
    let nu = wn[0] * un[0] + wn[1] * un[1] + wn[2] * un[2] + wn[3] * un[3];
    let nv = wn[0] * vn[0] + wn[1] * vn[1] + wn[2] * vn[2] + wn[3] * vn[3];
    let u = keep * c.0 + sys.0 * (sys.3 - sys.2 * c.1 + nu);
    let v = keep * c.1 + sys.1 * (sys.4 - sys.2 * u + nv);
    (u, v)
}

/// Plain in-place red-black SOR with the same update, pixel by pixel: the
/// reference [`sor_pass`] is tested against (same arithmetic, so the same
/// numbers).
#[cfg(test)]
pub(crate) fn sor_reference(sys: &System<'_>, d: &mut Planes, colour: usize) {
    let (w, h) = (sys.w, sys.h);
    let keep = 1.0 - sys.omega;
    for y in 0..h {
        for x in 0..w {
            if (x + y) % 2 != colour {
                continue;
            }
            let q = y * w + x;
            let (u, v) = (d.u.as_slice(), d.v.as_slice());
            let (wl, ul, vl) = if x > 0 {
                (sys.ws[q - 1], u[q - 1], v[q - 1])
            } else {
                (0.0, 0.0, 0.0)
            };
            let (wr, ur, vr) = if x + 1 < w {
                (sys.ws[q], u[q + 1], v[q + 1])
            } else {
                (0.0, 0.0, 0.0)
            };
            let (wu, uu, vu) = if y > 0 {
                (sys.ws[q - w], u[q - w], v[q - w])
            } else {
                (0.0, u[q], v[q])
            };
            let (wd, ud, vd) = if y + 1 < h {
                (sys.ws[q], u[q + w], v[q + w])
            } else {
                (0.0, u[q], v[q])
            };
            let nu = wl * ul + wr * ur + wu * uu + wd * ud;
            let nv = wl * vl + wr * vr + wu * vu + wd * vd;
            let nu_ = keep * u[q] + sys.inv_u[q] * (sys.bu[q] - sys.a12[q] * v[q] + nu);
            let nv_ = keep * v[q] + sys.inv_v[q] * (sys.bv[q] - sys.a12[q] * nu_ + nv);
            d.u.as_mut_slice()[q] = nu_;
            d.v.as_mut_slice()[q] = nv_;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn xorshift(s: &mut u32) -> f32 {
        *s ^= *s << 13;
        *s ^= *s >> 17;
        *s ^= *s << 5;
        (*s as f32 / u32::MAX as f32) - 0.5
    }

    /// The row-parallel two-buffer sweep equals the in-place pixel-by-pixel
    /// red-black sweep bit for bit, on both builds, on sizes with odd and
    /// even widths and a one-column image.
    #[test]
    fn sor_pass_matches_the_in_place_reference() {
        for (w, h) in [(17, 9), (16, 8), (1, 5), (5, 1), (130, 140)] {
            let n = w * h;
            let mut s = 7u32;
            let mut make = |scale: f32, off: f32| -> Vec<f32> {
                (0..n).map(|_| off + scale * xorshift(&mut s)).collect()
            };
            let (iu, iv, a12, bu, bv, ws) = (
                make(0.2, 0.3),
                make(0.2, 0.3),
                make(1.0, 0.0),
                make(4.0, 0.0),
                make(4.0, 0.0),
                make(1.0, 1.0),
            );
            let zero = vec![0.0; w];
            let sys = System {
                w,
                h,
                inv_u: &iu,
                inv_v: &iv,
                a12: &a12,
                bu: &bu,
                bv: &bv,
                ws: &ws,
                zero: &zero,
                omega: 1.6,
            };
            let mut start = Planes::new();
            start.ensure(w, h).unwrap();
            for (a, b) in start.u.as_mut_slice().iter_mut().zip(make(1.0, 0.0)) {
                *a = b;
            }
            for (a, b) in start.v.as_mut_slice().iter_mut().zip(make(1.0, 0.0)) {
                *a = b;
            }
            let mut reference = start.clone();
            for colour in [0, 1, 0, 1] {
                sor_reference(&sys, &mut reference, colour);
            }
            for avx2 in [false, imaging::simd::avx2_available()] {
                let mut a = start.clone();
                let mut b = start.clone();
                for colour in [0, 1, 0, 1] {
                    sor_pass(&sys, &a, &mut b, colour, avx2);
                    std::mem::swap(&mut a, &mut b);
                }
                assert_eq!(
                    a.u.as_slice(),
                    reference.u.as_slice(),
                    "{w}x{h} avx2 {avx2}"
                );
                assert_eq!(
                    a.v.as_slice(),
                    reference.v.as_slice(),
                    "{w}x{h} avx2 {avx2}"
                );
            }
        }
    }

    /// A smooth pattern displaced by a known shift, started from the shift
    /// plus a ripple of 0.3 px (what the patch stage leaves): the
    /// refinement removes most of the ripple.
    #[test]
    fn refinement_removes_a_ripple_from_a_shift() {
        let (w, h) = (64, 48);
        let f = |dx: f32, dy: f32| {
            Image::<f32>::from_fn(w, h, |x, y| {
                let (x, y) = (x as f32 - dx, y as f32 - dy);
                128.0 + 50.0 * (x * 0.21).sin() * (y * 0.17).cos() + 30.0 * ((x + y) * 0.09).cos()
            })
            .unwrap()
        };
        let (a, b) = (f(0.0, 0.0), f(1.4, -0.8));
        let mut flow = Planes::new();
        flow.ensure(w, h).unwrap();
        for y in 0..h {
            for x in 0..w {
                let r = 0.3 * (x as f32 * 0.4).sin() * (y as f32 * 0.3).cos();
                flow.u.row_mut(y)[x] = 1.4 + r;
                flow.v.row_mut(y)[x] = -0.8 - r;
            }
        }
        let err = |flow: &Planes| {
            let (mut e, mut n) = (0.0, 0.0);
            for y in 8..h - 8 {
                for x in 8..w - 8 {
                    let (du, dv) = (flow.u.row(y)[x] - 1.4, flow.v.row(y)[x] + 0.8);
                    e += (du * du + dv * dv).sqrt();
                    n += 1.0;
                }
            }
            e / n
        };
        let before = err(&flow);
        let mut v = Variational::new(VariationalParams::default()).unwrap();
        v.refine(&a, &b, &mut flow, imaging::simd::avx2_enabled())
            .unwrap();
        let after = err(&flow);
        assert!(after < 0.4 * before, "mean EPE {before} -> {after}");
    }
}
