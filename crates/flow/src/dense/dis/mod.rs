//! DIS, dense inverse search: Kroeger, Timofte, Dai and Van Gool, "Fast
//! optical flow using dense inverse search" (ECCV 2016), in the form of
//! OpenCV's `DISOpticalFlow` (its presets and parameter names).
//!
//! Coarse to fine over a pyramid of 2x2 averages, from the coarsest scale
//! down to `finest_scale` (0 = full resolution), each scale:
//! 1. `search`: inverse-compositional Gauss-Newton per patch of a grid
//!    (`patch_size` pixels, `patch_stride` apart) with spatial propagation
//!    (Kroeger et al. section 2.1);
//! 2. `densify`: each pixel the photometrically weighted average of the
//!    patches covering it (section 2.2, eq. 3);
//! 3. variational refinement (section 2.3; [`super::variational`]);
//!
//! then the flow is upsampled to the next scale, and at the end to full
//! resolution.
//!
//! Where it differs from OpenCV, on purpose: the template gradients are
//! normalised (Sobel / 8) and the fraction of the Gauss-Newton step taken
//! is an explicit parameter, [`DisParams::step`] (OpenCV's unnormalised
//! Sobel makes each step an eighth of the Gauss-Newton step, silently;
//! that damping turns out to help, and 1/8 is also what the tuning pairs
//! pick); the Hessian is that of the mean-normalised residual (centred
//! gradients); and a step that makes the patch worse is undone. Images
//! are `f32` throughout (OpenCV: `u8` pyramids, `i16` gradients).
//!
//! Written by hand rather than bound: the patch kernels are the hot loop
//! (an 8-pixel patch row is one AVX2 register, compiled for the baseline
//! and for AVX2 with the same numbers), and every buffer lives in the
//! method value so a sequence allocates nothing per frame.

pub(crate) mod densify;
pub(crate) mod search;

use super::planes::{PAR_MIN_PIXELS, Planes, for_rows2, to_f32};
use super::variational::{Variational, VariationalParams};
use super::{DenseFlow, check_inputs, require};
use crate::error::FlowError;
use densify::{Grid, densify_row};
use imaging::{FlowVec, Image, ImageMut, ImageRef};
use rayon::prelude::*;
use search::{
    Extended, MAX_PATCH, Plane, SearchCfg, Starts, Template, Tensor, patch_tensors, search_stripe,
};

/// Stripes of grid rows searched independently (fixed, so the result does
/// not depend on the number of threads; OpenCV uses 8 as well).
const STRIPES: usize = 8;

/// Settings by name: OpenCV's three presets of `DISOpticalFlow::create`,
/// and two of ours that search down to full resolution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DisPreset {
    /// OpenCV's: finest scale 2, stride 4, 12 iterations, no refinement.
    UltraFast,
    /// OpenCV's: finest scale 2, stride 4, 16 iterations, 5 refinement
    /// iterations.
    Fast,
    /// OpenCV's: finest scale 1, stride 3, 25 iterations, 5 refinement
    /// iterations.
    Medium,
    /// Ours, the fast setting: full resolution, stride 5, 8 iterations, no
    /// refinement. Chosen on Middlebury Grove2 and RubberWhale (`cargo
    /// xtask flow-pairs --set preset=fine --set patch_stride=S --set
    /// iterations=N`, strides 4-6 and 8-16 iterations: EPE 0.2128 / 0.1511
    /// at stride 5 and 8 iterations, in about two thirds of the time of
    /// stride 4) to beat `Medium`'s error in less than its time.
    Fine,
    /// Ours, the accurate setting: full resolution, stride 3, 25
    /// iterations, then at each scale 5 linearisations of 3 fixed-point
    /// iterations (OpenCV: one of 5). Chosen on Middlebury Grove2 and
    /// RubberWhale (`cargo xtask flow-pairs --set preset=accurate --set
    /// warps=W --set refine_iterations=N`: EPE 0.1651 / 0.1083 with one
    /// linearisation of 5, 0.1473 / 0.0985 with 2, 0.1435 / 0.0944 with
    /// 5 of 3, 0.1441 / 0.0949 with 5 of 5).
    Accurate,
}

impl DisPreset {
    /// Every preset, in order of cost.
    pub const ALL: [DisPreset; 5] = [
        DisPreset::UltraFast,
        DisPreset::Fast,
        DisPreset::Medium,
        DisPreset::Fine,
        DisPreset::Accurate,
    ];

    /// The preset's name (`ultrafast`, `fast`, `medium`, `fine`, `accurate`).
    pub fn name(self) -> &'static str {
        match self {
            DisPreset::UltraFast => "ultrafast",
            DisPreset::Fast => "fast",
            DisPreset::Medium => "medium",
            DisPreset::Fine => "fine",
            DisPreset::Accurate => "accurate",
        }
    }

    /// The preset called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        DisPreset::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// Parameters of [`Dis`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct DisParams {
    /// Finest pyramid scale searched (0 = full resolution); the flow is
    /// upsampled from there.
    pub finest_scale: usize,
    /// Coarsest scale; `None` picks OpenCV's: the largest motion searched
    /// is about a quarter of the image, and the coarsest image is at least
    /// one patch.
    pub coarsest_scale: Option<usize>,
    /// Patch side in pixels (4..=16).
    pub patch_size: usize,
    /// Distance between patches (1..=patch_size).
    pub patch_stride: usize,
    /// Gauss-Newton iterations per patch (split over the two passes when
    /// propagating).
    pub iterations: usize,
    /// The fraction of each Gauss-Newton step taken, in (0, 1]. Damped
    /// steps keep a patch near its propagated start unless the evidence
    /// is consistent over several steps; see [`DisParams::preset`].
    pub step: f32,
    /// Subtract each patch's mean residual (robust to brightness change).
    pub mean_normalization: bool,
    /// Try the neighbours' displacements before each search.
    pub spatial_propagation: bool,
    /// The variational refinement at each scale (0 fixed-point iterations:
    /// none).
    pub refine: VariationalParams,
}

impl DisParams {
    /// The settings of `preset` (all with OpenCV's patch size 8, mean
    /// normalisation and spatial propagation on, refinement `gamma` 10,
    /// `delta` 5), a refinement smoothness `alpha` 30 weighted down at
    /// image edges with `kappa` 0.04 (OpenCV: a uniform 20; chosen on the
    /// same two pairs, `--set kappa=K --set alpha=A` with the accurate
    /// preset: EPE 0.1435 / 0.0944 uniform, 0.1366 / 0.0909 at kappa 0.02,
    /// 0.1325 / 0.0891 at 0.03 and alpha 30, 0.1324 / 0.0888 at 0.04 and
    /// 30, 0.1322 / 0.0894 at 0.04 and 40; it also helps `fast` and
    /// `medium` there), and a step of 1/8 of the Gauss-Newton
    /// step: what OpenCV's unnormalised Sobel gradients amount to, and
    /// chosen here on Middlebury Grove2 and RubberWhale (`cargo xtask
    /// flow-pairs --set preset=medium --set step=S`: EPE 0.3362 / 0.2065 at
    /// 1/4, 0.3329 / 0.2064 at 1/8, 0.3316 / 0.2069 at 1/16; the full step
    /// 0.3554 / 0.2091), the other pairs being validation.
    pub fn preset(preset: DisPreset) -> Self {
        let (finest, stride, iters, refine) = match preset {
            DisPreset::UltraFast => (2, 4, 12, 0),
            DisPreset::Fast => (2, 4, 16, 5),
            DisPreset::Medium => (1, 3, 25, 5),
            DisPreset::Fine => (0, 5, 8, 0),
            DisPreset::Accurate => (0, 3, 25, 3),
        };
        let warps = if preset == DisPreset::Accurate { 5 } else { 1 };
        DisParams {
            finest_scale: finest,
            coarsest_scale: None,
            patch_size: 8,
            patch_stride: stride,
            iterations: iters,
            step: 0.125,
            mean_normalization: true,
            spatial_propagation: true,
            refine: VariationalParams {
                fixed_point_iterations: refine,
                warps,
                alpha: 30.0,
                kappa: 0.04,
                ..VariationalParams::default()
            },
        }
    }

    fn validate(&self) -> Result<(), FlowError> {
        require(
            (4..=MAX_PATCH).contains(&self.patch_size),
            "patch_size",
            "must be 4..=16",
        )?;
        require(
            (1..=self.patch_size).contains(&self.patch_stride),
            "patch_stride",
            "must be 1..=patch_size",
        )?;
        require(self.finest_scale <= 10, "finest_scale", "must be 0..=10")?;
        if let Some(c) = self.coarsest_scale {
            require(
                (self.finest_scale..=16).contains(&c),
                "coarsest_scale",
                "must be finest_scale..=16",
            )?;
        }
        require(self.iterations > 0, "iterations", "must be at least 1")?;
        require(
            self.step.is_finite() && self.step > 0.0 && self.step <= 1.0,
            "step",
            "must be in (0, 1]",
        )?;
        self.refine.validate()
    }
}

impl Default for DisParams {
    /// OpenCV's `medium` preset.
    fn default() -> Self {
        DisParams::preset(DisPreset::Medium)
    }
}

/// DIS dense flow with its workspace (see the module docs).
///
/// # Example
/// ```
/// use flow::dense::{DenseFlow, Dis, DisParams};
/// use imaging::Image;
/// let f = |dx: f32| Image::<u8>::from_fn(96, 80, |x, y| {
///     (128.0 + 60.0 * ((x as f32 - dx) * 0.3).sin() * (y as f32 * 0.25).cos()) as u8
/// });
/// let (a, b) = (f(0.0)?, f(1.5)?);
/// let mut dis = Dis::new(DisParams::default())?;
/// let flow = dis.compute(a.as_ref(), b.as_ref())?;
/// assert!((flow.get(48, 40)[0] - 1.5).abs() < 0.2, "{:?}", flow.get(48, 40));
/// # Ok::<(), flow::FlowError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Dis {
    params: DisParams,
    refine: Variational,
    /// the pyramids, scale 0 (full resolution) first
    pyr0: Vec<Image<f32>>,
    pyr1: Vec<Image<f32>>,
    gx: Image<f32>,
    gy: Image<f32>,
    ext: Image<f32>,
    sx: Vec<f32>,
    sy: Vec<f32>,
    tensors: Vec<Tensor>,
    acc: Image<f32>,
    flow: Planes,
    coarse: Planes,
    init_full: Planes,
    init_level: Planes,
    full: Planes,
}

/// The border of the extended `I_1`: a clamped patch, its bilinear
/// neighbour and the last grid column's run to the edge stay inside.
fn border_for(p: usize) -> usize {
    2 * p + 2
}

impl Dis {
    /// A method value with validated parameters and empty buffers.
    ///
    /// # Errors
    /// [`FlowError::InvalidParameter`] for a parameter out of range.
    pub fn new(params: DisParams) -> Result<Self, FlowError> {
        params.validate()?;
        let one = || Image::new(1, 1).expect("1x1 is not empty");
        Ok(Dis {
            params,
            refine: Variational::new(params.refine)?,
            pyr0: Vec::new(),
            pyr1: Vec::new(),
            gx: one(),
            gy: one(),
            ext: one(),
            sx: Vec::new(),
            sy: Vec::new(),
            tensors: Vec::new(),
            acc: one(),
            flow: Planes::new(),
            coarse: Planes::new(),
            init_full: Planes::new(),
            init_level: Planes::new(),
            full: Planes::new(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &DisParams {
        &self.params
    }

    /// The scales searched for a `w x h` image: `(finest, coarsest)`.
    fn scales(&self, w: usize, h: usize) -> (usize, usize) {
        let p = self.params.patch_size as f64;
        let coarsest = self.params.coarsest_scale.unwrap_or_else(|| {
            let by_motion = ((w.max(h) as f64 / (4.0 * p)).log2() + 0.5).floor();
            let by_size = (w.min(h) as f64 / p).log2().floor();
            by_motion.min(by_size).max(0.0) as usize
        });
        // never a scale smaller than two pixels a side
        let mut deepest = 0;
        while (w >> (deepest + 1)) >= 2 && (h >> (deepest + 1)) >= 2 {
            deepest += 1;
        }
        let coarsest = coarsest.min(deepest);
        (self.params.finest_scale.min(coarsest), coarsest)
    }

    fn build_pyramids(
        &mut self,
        prev: ImageRef<'_, u8>,
        next: ImageRef<'_, u8>,
        coarsest: usize,
    ) -> Result<(), FlowError> {
        let one = || Image::new(1, 1).expect("1x1 is not empty");
        for pyr in [&mut self.pyr0, &mut self.pyr1] {
            while pyr.len() <= coarsest {
                pyr.push(one());
            }
        }
        to_f32(prev, &mut self.pyr0[0])?;
        to_f32(next, &mut self.pyr1[0])?;
        for pyr in [&mut self.pyr0, &mut self.pyr1] {
            for s in 1..=coarsest {
                let (done, rest) = pyr.split_at_mut(s);
                halve(&done[s - 1], &mut rest[0])?;
            }
        }
        Ok(())
    }

    /// One scale: search, densify, refine (into `self.flow`, which holds
    /// the upsampled flow of the coarser scale on entry).
    fn scale(&mut self, s: usize, has_init: bool, avx2: bool) -> Result<(), FlowError> {
        let pr = self.params;
        let (w, h) = self.pyr0[s].dims();
        let p = pr.patch_size.min(w).min(h);
        let stride = pr.patch_stride.min(p);
        let ws = 1 + (w - p) / stride;
        let hs = 1 + (h - p) / stride;
        self.gx.ensure_size(w, h)?;
        self.gy.ensure_size(w, h)?;
        sobel(&self.pyr0[s], &mut self.gx, &mut self.gy);
        let b = border_for(pr.patch_size);
        extend(&self.pyr1[s], b, &mut self.ext)?;
        self.sx.resize(ws * hs, 0.0);
        self.sy.resize(ws * hs, 0.0);
        self.tensors.resize(ws * hs, [0.0; 5]);
        let t = Template {
            i0: Plane {
                data: self.pyr0[s].as_slice(),
                stride: w,
            },
            gx: Plane {
                data: self.gx.as_slice(),
                stride: w,
            },
            gy: Plane {
                data: self.gy.as_slice(),
                stride: w,
            },
        };
        let e = Extended {
            plane: Plane {
                data: self.ext.as_slice(),
                stride: w + 2 * b,
            },
            border: b,
            w,
            h,
        };
        let mean_norm = pr.mean_normalization;
        let big = w * h >= PAR_MIN_PIXELS;
        if big {
            self.tensors
                .par_chunks_mut(ws)
                .enumerate()
                .for_each(|(is, o)| patch_tensors(p, stride, ws, &t, mean_norm, is, o));
        } else {
            for (is, o) in self.tensors.chunks_mut(ws).enumerate() {
                patch_tensors(p, stride, ws, &t, mean_norm, is, o);
            }
        }
        let propagate = pr.spatial_propagation;
        let passes = if propagate { 2 } else { 1 };
        let cfg = SearchCfg {
            p,
            stride,
            ws,
            steps: (pr.iterations / passes).max(1),
            step: pr.step,
            passes,
            propagate,
            mean_norm,
        };
        let starts = Starts {
            u: Plane {
                data: self.flow.u.as_slice(),
                stride: w,
            },
            v: Plane {
                data: self.flow.v.as_slice(),
                stride: w,
            },
            init: has_init.then(|| {
                (
                    Plane {
                        data: self.init_level.u.as_slice(),
                        stride: w,
                    },
                    Plane {
                        data: self.init_level.v.as_slice(),
                        stride: w,
                    },
                )
            }),
        };
        let stripe_rows = hs.div_ceil(STRIPES).max(1);
        let tensors = &self.tensors;
        let run = |n: usize, a: &mut [f32], c: &mut [f32]| {
            let r0 = n * stripe_rows;
            let r1 = (r0 + stripe_rows).min(hs);
            search_stripe(&cfg, &t, &e, &starts, tensors, r0..r1, a, c, avx2);
        };
        let chunk = stripe_rows * ws;
        if big {
            self.sx
                .par_chunks_mut(chunk)
                .zip(self.sy.par_chunks_mut(chunk))
                .enumerate()
                .for_each(|(n, (a, c))| run(n, a, c));
        } else {
            for (n, (a, c)) in self
                .sx
                .chunks_mut(chunk)
                .zip(self.sy.chunks_mut(chunk))
                .enumerate()
            {
                run(n, a, c);
            }
        }
        // densify into the flow planes
        let g = Grid { p, stride, ws, hs };
        self.acc.ensure_size(w, h)?;
        let (sx, sy) = (&self.sx[..], &self.sy[..]);
        let body = |y: usize, u: &mut [f32], v: &mut [f32], a: &mut [f32]| {
            densify_row(&g, t.i0, &e, sx, sy, y, u, v, a, avx2);
        };
        let (us, vs, acc) = (
            self.flow.u.as_mut_slice(),
            self.flow.v.as_mut_slice(),
            self.acc.as_mut_slice(),
        );
        if big {
            us.par_chunks_mut(w)
                .zip(vs.par_chunks_mut(w))
                .zip(acc.par_chunks_mut(w))
                .enumerate()
                .for_each(|(y, ((u, v), a))| body(y, u, v, a));
        } else {
            for (y, ((u, v), a)) in us
                .chunks_mut(w)
                .zip(vs.chunks_mut(w))
                .zip(acc.chunks_mut(w))
                .enumerate()
            {
                body(y, u, v, a);
            }
        }
        self.refine
            .refine(&self.pyr0[s], &self.pyr1[s], &mut self.flow, avx2)
    }
}

/// `dst` = `src` halved by 2x2 averages (odd last row / column dropped:
/// OpenCV's `INTER_AREA` at an exact factor of 2).
fn halve(src: &Image<f32>, dst: &mut Image<f32>) -> Result<(), FlowError> {
    let (w, h) = (src.width() / 2, src.height() / 2);
    dst.ensure_size(w, h)?;
    for y in 0..h {
        let (a, b) = (src.row(2 * y), src.row(2 * y + 1));
        for (x, o) in dst.row_mut(y).iter_mut().enumerate() {
            *o = 0.25 * (a[2 * x] + a[2 * x + 1] + b[2 * x] + b[2 * x + 1]);
        }
    }
    Ok(())
}

/// Sobel derivatives divided by 8 (the derivative of a linear ramp is its
/// slope), border replicated.
fn sobel(src: &Image<f32>, gx: &mut Image<f32>, gy: &mut Image<f32>) {
    let (w, h) = src.dims();
    let s = src.as_slice();
    let body = |y: usize, ox: &mut [f32], oy: &mut [f32]| {
        let up = &s[y.saturating_sub(1) * w..][..w];
        let mid = &s[y * w..][..w];
        let dn = &s[(y + 1).min(h - 1) * w..][..w];
        for x in 0..w {
            let (l, r) = (x.saturating_sub(1), (x + 1).min(w - 1));
            ox[x] = ((up[r] - up[l]) + 2.0 * (mid[r] - mid[l]) + (dn[r] - dn[l])) * 0.125;
            oy[x] = ((dn[l] - up[l]) + 2.0 * (dn[x] - up[x]) + (dn[r] - up[r])) * 0.125;
        }
    };
    for_rows2(gx, gy, body);
}

/// `dst` = `src` with `b` replicated pixels on every side.
fn extend(src: &Image<f32>, b: usize, dst: &mut Image<f32>) -> Result<(), FlowError> {
    let (w, h) = src.dims();
    let (we, he) = (w + 2 * b, h + 2 * b);
    dst.ensure_size(we, he)?;
    for y in 0..he {
        let sr = src.row(y.saturating_sub(b).min(h - 1));
        let row = dst.row_mut(y);
        row[..b].fill(sr[0]);
        row[b..b + w].copy_from_slice(sr);
        row[b + w..].fill(sr[w - 1]);
    }
    Ok(())
}

impl DenseFlow for Dis {
    fn name(&self) -> &'static str {
        "dis"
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
        let (finest, coarsest) = self.scales(w, h);
        self.build_pyramids(prev, next, coarsest)?;
        let avx2 = imaging::simd::avx2_enabled();
        if let Some(f) = init {
            self.init_full.ensure(w, h)?;
            self.init_full.load(f);
        }
        let d = self.pyr0[coarsest].dims();
        self.flow.ensure(d.0, d.1)?;
        self.flow.zero();
        for s in (finest..=coarsest).rev() {
            let d = self.pyr0[s].dims();
            if s < coarsest {
                self.flow.refine(&mut self.coarse, d)?;
            }
            if init.is_some() {
                self.init_level.ensure(d.0, d.1)?;
                self.init_level.rescale_from(&self.init_full)?;
            }
            self.scale(s, init.is_some(), avx2)?;
        }
        if finest == 0 {
            self.flow.store(flow.rb());
        } else {
            self.full.ensure(w, h)?;
            self.full.rescale_from(&self.flow)?;
            self.full.store(flow.rb());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::densify::densify_reference;
    use super::search::{Sample, patch_eval};
    use super::*;

    fn xorshift(s: &mut u32) -> f32 {
        *s ^= *s << 13;
        *s ^= *s >> 17;
        *s ^= *s << 5;
        *s as f32 / u32::MAX as f32
    }

    fn noise(w: usize, h: usize, seed: u32) -> Image<f32> {
        let mut s = seed;
        let mut img = Image::<f32>::new(w, h).unwrap();
        for v in img.as_mut_slice() {
            *v = 255.0 * xorshift(&mut s);
        }
        img
    }

    /// The patch kernel against the sums written out in f64 from the
    /// sampled values, for the 8x8 patch and an odd size, both builds.
    #[test]
    fn patch_eval_matches_the_plain_sums() {
        let (w, h) = (40, 36);
        let i0 = noise(w, h, 3);
        let i1 = noise(w, h, 9);
        let (gx, gy) = (noise(w, h, 5), noise(w, h, 11));
        for p in [8usize, 5] {
            let b = border_for(p);
            let mut ext = Image::new(1, 1).unwrap();
            extend(&i1, b, &mut ext).unwrap();
            let t = Template {
                i0: Plane {
                    data: i0.as_slice(),
                    stride: w,
                },
                gx: Plane {
                    data: gx.as_slice(),
                    stride: w,
                },
                gy: Plane {
                    data: gy.as_slice(),
                    stride: w,
                },
            };
            let e = Extended {
                plane: Plane {
                    data: ext.as_slice(),
                    stride: w + 2 * b,
                },
                border: b,
                w,
                h,
            };
            let (j, i, ux, uy) = (9usize, 7usize, 2.3f32, -1.6f32);
            let s: Sample = e.sample(p, j, i, ux, uy);
            let tensor = [0.0, 0.0, 0.0, 17.0, -5.0];
            // f64 sums
            let (mut sd, mut s2, mut sx, mut sy) = (0f64, 0f64, 0f64, 0f64);
            let st = w + 2 * b;
            let d = ext.as_slice();
            for r in 0..p {
                for k in 0..p {
                    let (xa, ya) = (s.x0 + k, s.y0 + r);
                    let v = s.w00 as f64 * d[ya * st + xa] as f64
                        + s.w01 as f64 * d[ya * st + xa + 1] as f64
                        + s.w10 as f64 * d[(ya + 1) * st + xa] as f64
                        + s.w11 as f64 * d[(ya + 1) * st + xa + 1] as f64;
                    let q = (i + r) * w + j + k;
                    let diff = v - i0.as_slice()[q] as f64;
                    sd += diff;
                    s2 += diff * diff;
                    sx += diff * gx.as_slice()[q] as f64;
                    sy += diff * gy.as_slice()[q] as f64;
                }
            }
            let n = (p * p) as f64;
            let want = (s2 - sd * sd / n, sx - sd / n * 17.0, sy + sd / n * 5.0);
            let got = patch_eval(p, &t, &e, j, i, &s, &tensor, true);
            let close = |a: f32, b: f64| ((a as f64) - b).abs() <= 1e-4 * b.abs().max(1.0);
            assert!(
                close(got.0, want.0) && close(got.1, want.1) && close(got.2, want.2),
                "p {p}: {got:?} vs {want:?}"
            );
            // the sample is where the displacement says
            assert!((s.x0 as f32 + s.w01 + s.w11 - (j as f32 + ux + b as f32)).abs() < 1e-4);
        }
    }

    /// Row-wise densification equals the per-pixel gather (f64) within
    /// float rounding, and both builds give the same numbers.
    #[test]
    fn densify_matches_the_per_pixel_reference() {
        for (w, h, p, stride) in [
            (37usize, 29usize, 8usize, 3usize),
            (32, 24, 8, 4),
            (23, 19, 6, 5),
        ] {
            let i0 = noise(w, h, 21);
            let i1 = noise(w, h, 22);
            let b = border_for(p);
            let mut ext = Image::new(1, 1).unwrap();
            extend(&i1, b, &mut ext).unwrap();
            let e = Extended {
                plane: Plane {
                    data: ext.as_slice(),
                    stride: w + 2 * b,
                },
                border: b,
                w,
                h,
            };
            let ws = 1 + (w - p) / stride;
            let hs = 1 + (h - p) / stride;
            let mut s = 5u32;
            let sx: Vec<f32> = (0..ws * hs).map(|_| 6.0 * xorshift(&mut s) - 3.0).collect();
            let sy: Vec<f32> = (0..ws * hs).map(|_| 6.0 * xorshift(&mut s) - 3.0).collect();
            let g = Grid { p, stride, ws, hs };
            let i0p = Plane {
                data: i0.as_slice(),
                stride: w,
            };
            let (mut ru, mut rv) = (vec![0.0; w * h], vec![0.0; w * h]);
            densify_reference(&g, i0p, &e, &sx, &sy, w, h, &mut ru, &mut rv);
            let mut first: Option<Vec<f32>> = None;
            for avx2 in [false, imaging::simd::avx2_available()] {
                let (mut u, mut v, mut a) = (vec![0.0; w], vec![0.0; w], vec![0.0; w]);
                let mut all = Vec::new();
                for y in 0..h {
                    densify_row(&g, i0p, &e, &sx, &sy, y, &mut u, &mut v, &mut a, avx2);
                    for x in 0..w {
                        let q = y * w + x;
                        assert!(
                            (u[x] - ru[q]).abs() < 1e-4 && (v[x] - rv[q]).abs() < 1e-4,
                            "{w}x{h} p {p} s {stride} at ({x}, {y}): {} {} vs {} {}",
                            u[x],
                            v[x],
                            ru[q],
                            rv[q]
                        );
                    }
                    all.extend_from_slice(&u);
                    all.extend_from_slice(&v);
                }
                match &first {
                    None => first = Some(all),
                    Some(f) => assert_eq!(f, &all, "AVX2 and portable differ"),
                }
            }
        }
    }

    /// The whole method gives the same field on both builds and for any
    /// thread count.
    #[test]
    fn builds_and_thread_counts_agree() {
        let (w, h) = (200, 150);
        let a = Image::<u8>::from_fn(w, h, |x, y| {
            (128.0 + 80.0 * ((x as f32) * 0.13).sin() * ((y as f32) * 0.11).cos()) as u8
        })
        .unwrap();
        let b = Image::<u8>::from_fn(w, h, |x, y| {
            (128.0 + 80.0 * ((x as f32 - 2.5) * 0.13).sin() * ((y as f32 + 1.2) * 0.11).cos()) as u8
        })
        .unwrap();
        let run = |threads: usize, portable: bool| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let _g = portable.then(|| imaging::simd::force(imaging::simd::Path::Portable));
                let mut d = Dis::new(DisParams::default()).unwrap();
                d.compute(a.as_ref(), b.as_ref()).unwrap()
            })
        };
        let one = run(1, false);
        assert_eq!(one.as_slice(), run(3, false).as_slice());
        assert_eq!(one.as_slice(), run(2, true).as_slice());
        let f = one.get(100, 75);
        assert!(
            (f[0] - 2.5).abs() < 0.3 && (f[1] + 1.2).abs() < 0.3,
            "{f:?}"
        );
    }
}
