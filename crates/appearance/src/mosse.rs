//! Correlation-filter trackers on gray patches: the naive filter (`h = x`),
//! UMACE and MOSSE (Bolme, Beveridge, Draper and Lui, "Visual Object
//! Tracking using Adaptive Correlation Filters", CVPR 2010).
//!
//! All three learn `H* = A / B` in the Fourier domain and find the target
//! at the peak of `g = F^-1(F_z . H*)`:
//! - naive: `A = G_delta . conj(F)`, `B = 1` (the template itself, w = x);
//! - UMACE: `A = mean G_delta . conj(F)`, `B = mean F . conj(F) + lambda`
//!   (a sharp peak from the averaged power spectrum);
//! - MOSSE (eq. 10-12): `A = sum G . conj(F)`, `B = sum F . conj(F) + lambda`
//!   with a Gaussian target `G`, trained on the first patch and
//!   `perturbations` seeded random affine warps of it, and updated with
//!   `A_i = eta G . conj(F_i) + (1 - eta) A_{i-1}` (same for `B`).
//!
//! Preprocessing (sec. 3.1): `log(x + 1)`, zero mean, unit norm, cosine window.
//! Failure detection (sec. 3.3): the peak-to-sidelobe ratio (11x11 window
//! excluded); under `psr_lost` the target is reported lost, the box stays
//! and the filter is not updated; under `psr_confident` it is uncertain.

use rustfft::num_complex::Complex32;

use crate::error::{AppearanceError, Result, positive};
use crate::fft::{RealFft2, nearest_fast_size};
use crate::patch::{
    delta_target, fast_ln, gaussian_target, gray_roi, hann, peak_psr, sample_affine_fast,
    sample_translated,
};
use crate::rng::SplitMix64;
use crate::tracker::{TrackResult, TrackState, Tracker, check_frame, clamp_to, clip_init_box};
use imaging::{BoxF, Image, ImageRef, Rgb8};

/// Which correlation filter is learnt.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FilterKind {
    /// `w = x`: the first patch as the filter (Bolme et al.'s baseline).
    Naive,
    /// Unconstrained minimum average correlation energy (Savvides and
    /// Kumar): delta target over the averaged power spectrum.
    Umace,
    /// Minimum output sum of squared error (Bolme et al. 2010).
    Mosse,
}

/// The knobs of [`CorrelationTracker`] (OpenCV hard-codes several of them:
/// learning rate 0.2, PSR threshold 5.7; here the paper's values are the
/// defaults and everything is exposed).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct MosseParams {
    /// The filter learnt.
    pub kind: FilterKind,
    /// `eta`, the running-average rate (paper: 0.125), in `[0, 1]`.
    pub learning_rate: f32,
    /// Standard deviation of the Gaussian target in pixels (paper: 2).
    pub sigma: f32,
    /// `lambda`, added to `B` (regularisation), `>= 0`.
    pub regularisation: f32,
    /// Under this PSR the target is lost (paper: about 7).
    pub psr_lost: f32,
    /// Under this PSR (and above `psr_lost`) the state is uncertain.
    pub psr_confident: f32,
    /// Random affine perturbations of the first patch for training (paper: 8).
    pub perturbations: usize,
    /// Amplitude of the perturbations: rotation in `+-amp` radians and each
    /// matrix entry `+-amp` (OpenCV's value, 0.1).
    pub perturbation_amplitude: f32,
    /// Seed of the perturbations.
    pub seed: u64,
    /// Search window = box size times this. The paper's window is the box
    /// (1); the default 2 was chosen on the synthetic translation scene of
    /// `tests/mosse.rs`, where the cosine window over the object itself
    /// biases every displacement toward zero and the box lags (mean IoU
    /// 0.8 with 1, over 0.9 with 2).
    pub padding: f32,
    /// Apply `log(x + 1)` before normalisation.
    pub log: bool,
    /// Apply the cosine window.
    pub window: bool,
    /// Half size of the window around the peak excluded from the sidelobe (paper: 5, 11x11).
    pub psr_exclusion: usize,
}

impl Default for MosseParams {
    fn default() -> Self {
        MosseParams {
            kind: FilterKind::Mosse,
            learning_rate: 0.125,
            sigma: 2.0,
            regularisation: 1e-5,
            psr_lost: 7.0,
            psr_confident: 10.0,
            perturbations: 8,
            perturbation_amplitude: 0.1,
            seed: 0,
            padding: 2.0,
            log: true,
            window: true,
            psr_exclusion: 5,
        }
    }
}

impl MosseParams {
    /// The parameters of `kind` with the other defaults.
    pub fn of(kind: FilterKind) -> Self {
        MosseParams {
            kind,
            ..Self::default()
        }
    }

    fn validate(&self) -> Result<()> {
        let bad = |name, reason: &str| Err(AppearanceError::param(name, reason));
        if !(0.0..=1.0).contains(&self.learning_rate) {
            return bad("learning_rate", "must be in [0, 1]");
        }
        if !positive(self.sigma) {
            return bad("sigma", "must be > 0");
        }
        if !(0.0..=f32::INFINITY).contains(&self.regularisation) {
            return bad("regularisation", "must be >= 0");
        }
        if !(self.padding >= 1.0 && self.padding <= 4.0) {
            return bad("padding", "must be in [1, 4]");
        }
        if !(self.perturbation_amplitude >= 0.0 && self.perturbation_amplitude < 0.5) {
            return bad("perturbation_amplitude", "must be in [0, 0.5)");
        }
        if self.psr_confident < self.psr_lost {
            return bad("psr_confident", "must be >= psr_lost");
        }
        Ok(())
    }
}

/// A naive, UMACE or MOSSE tracker (see the module docs).
///
/// # Example
/// ```
/// use appearance::{CorrelationTracker, MosseParams, Tracker};
/// use imaging::{BoxF, Image, Rgb8};
/// let frame = Image::<Rgb8>::from_fn(64, 48, |x, y| {
///     let v = ((x * 37 + y * 91) % 251) as u8;
///     [v, v, v]
/// })?;
/// let mut t = CorrelationTracker::new(MosseParams::default())?;
/// t.init(frame.as_ref(), BoxF::new(20.0, 14.0, 16.0, 16.0))?;
/// let r = t.update(frame.as_ref())?;
/// assert!(r.bbox.iou(&BoxF::new(20.0, 14.0, 16.0, 16.0)) > 0.9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct CorrelationTracker {
    params: MosseParams,
    state: Option<State>,
    gray: Image<u8>,
}

#[derive(Debug)]
struct State {
    frame: (usize, usize),
    /// Patch size (fast FFT lengths).
    pw: usize,
    ph: usize,
    /// Centre, pixel-index coordinates.
    cx: f32,
    cy: f32,
    /// Box size.
    bw: f32,
    bh: f32,
    /// Real 2-D FFT: every spectrum below is the transposed half spectrum
    /// (`RealFft2::spectrum_len` elements).
    fft: RealFft2,
    window: Vec<f32>,
    /// Target spectrum.
    g: Vec<Complex32>,
    a: Vec<Complex32>,
    /// `B` is real (a sum of power spectra plus lambda).
    b: Vec<f32>,
    /// The filter `H* = A / B`, solved after every update of A and B.
    h: Vec<Complex32>,
    /// The preprocessed patch (before its `1 / norm` factor).
    patch: Vec<f32>,
    spec: Vec<Complex32>,
    resp: Vec<f32>,
}

impl CorrelationTracker {
    /// A tracker with `params`.
    ///
    /// # Errors
    /// [`AppearanceError::InvalidParameter`] for an out-of-range knob.
    pub fn new(params: MosseParams) -> Result<Self> {
        params.validate()?;
        Ok(CorrelationTracker {
            params,
            state: None,
            gray: Image::new(1, 1)?,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &MosseParams {
        &self.params
    }
}

/// Preprocessing (Bolme et al. sec. 3.1) of `patch` into the complex
/// buffer: the plain reference of [`preprocess_fast`].
#[cfg(test)]
fn preprocess(p: &MosseParams, patch: &mut [f32], window: &[f32], out: &mut [Complex32]) {
    if p.log {
        for v in patch.iter_mut() {
            *v = (*v + 1.0).ln();
        }
    }
    let n = patch.len() as f32;
    let mean = patch.iter().sum::<f32>() / n;
    let mut norm = 0.0f32;
    for v in patch.iter_mut() {
        *v -= mean;
        norm += *v * *v;
    }
    let inv = 1.0 / norm.sqrt().max(1e-6);
    for ((o, &v), &w) in out.iter_mut().zip(patch.iter()).zip(window) {
        let x = v * inv;
        *o = Complex32::new(if p.window { x * w } else { x }, 0.0);
    }
}

/// Preprocessing in place for the real FFT: `log(x + 1)` (when asked; a
/// polynomial `ln`, [`fast_ln`]), zero mean, cosine window; returns the
/// `1 / norm` factor of the unit-norm step instead of applying it (the
/// transforms are linear: callers scale the spectrum products). The same
/// numbers as [`preprocess`] times the returned factor.
fn preprocess_fast(p: &MosseParams, patch: &mut [f32], window: &[f32]) -> f32 {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2,fma")]
        fn avx2(log: bool, win: bool, patch: &mut [f32], window: &[f32]) -> f32 {
            preprocess_body(log, win, patch, window)
        }
        // `avx2_enabled`: the CPU has AVX2 and FMA and no test pinned the
        // portable build (imaging's one switch).
        if imaging::simd::avx2_enabled() {
            // SAFETY: the CPU has AVX2 and FMA, checked just above.
            return unsafe { avx2(p.log, p.window, patch, window) };
        }
    }
    preprocess_body(p.log, p.window, patch, window)
}

/// Lanes of the vectorised reductions (independent partial sums).
const LANES: usize = 8;

/// The body of [`preprocess_fast`], compiled twice (baseline and AVX2):
/// reductions in [`LANES`] partial sums so they vectorise.
#[inline(always)]
fn preprocess_body(log: bool, win: bool, patch: &mut [f32], window: &[f32]) -> f32 {
    let n = patch.len();
    if log {
        for v in patch.iter_mut() {
            *v = fast_ln(*v + 1.0);
        }
    }
    let mut acc = [0.0f32; LANES];
    let mut it = patch.chunks_exact(LANES);
    for c in &mut it {
        for i in 0..LANES {
            acc[i] += c[i];
        }
    }
    for (i, v) in it.remainder().iter().enumerate() {
        acc[i] += *v;
    }
    let mean = acc.iter().sum::<f32>() / n as f32;
    let mut acc = [0.0f32; LANES];
    let full = n / LANES * LANES;
    let (head, tail) = patch.split_at_mut(full);
    if win {
        let (wh, wt) = window.split_at(full);
        for (c, w) in head
            .as_chunks_mut::<LANES>()
            .0
            .iter_mut()
            .zip(wh.as_chunks::<LANES>().0)
        {
            for i in 0..LANES {
                let d = c[i] - mean;
                acc[i] += d * d;
                c[i] = d * w[i];
            }
        }
        for (i, (v, &w)) in tail.iter_mut().zip(wt).enumerate() {
            let d = *v - mean;
            acc[i] += d * d;
            *v = d * w;
        }
    } else {
        for c in head.as_chunks_mut::<LANES>().0.iter_mut() {
            for i in 0..LANES {
                let d = c[i] - mean;
                acc[i] += d * d;
                c[i] = d;
            }
        }
        for (i, v) in tail.iter_mut().enumerate() {
            let d = *v - mean;
            acc[i] += d * d;
            *v = d;
        }
    }
    1.0 / acc.iter().sum::<f32>().sqrt().max(1e-6)
}

impl State {
    /// Half extents of the (unwarped) patch.
    fn half(&self) -> (f32, f32) {
        (self.pw as f32 / 2.0, self.ph as f32 / 2.0)
    }

    /// Samples, preprocesses and transforms the patch at the current centre
    /// under the affine map `a` (the identity through the fast translated
    /// sampler) into `spec`; returns the `1 / norm` factor of the patch.
    fn spectrum(&mut self, p: &MosseParams, gray: &Image<u8>, a: Option<[f32; 4]>) -> f32 {
        let c = (self.cx, self.cy);
        match a {
            Some(a) => sample_affine_fast(gray, a, c, &mut self.patch, self.pw, self.ph),
            None => sample_translated(gray.as_ref(), c, &mut self.patch, self.pw, self.ph),
        }
        let inv = preprocess_fast(p, &mut self.patch, &self.window);
        self.fft.forward(&self.patch, &mut self.spec);
        inv
    }

    /// Scales A and B by `keep`, adds `rate * (G conj F)` to A and
    /// `rate * F conj F + reg` to B (`F` the spectrum times `inv`), and
    /// solves `H = A / B`.
    fn learn(&mut self, kind: FilterKind, keep: f32, rate: f32, inv: f32, reg: f32) {
        let (ri, ri2) = (rate * inv, rate * inv * inv);
        for ((((a, b), h), &f), &g) in self
            .a
            .iter_mut()
            .zip(self.b.iter_mut())
            .zip(self.h.iter_mut())
            .zip(&self.spec)
            .zip(&self.g)
        {
            *a = *a * keep + g * f.conj() * ri;
            let e = if kind == FilterKind::Naive {
                rate
            } else {
                f.norm_sqr() * ri2
            };
            *b = *b * keep + e + reg;
            *h = *a / *b;
        }
    }
}

impl Tracker for CorrelationTracker {
    fn name(&self) -> &'static str {
        match self.params.kind {
            FilterKind::Naive => "naive",
            FilterKind::Umace => "umace",
            FilterKind::Mosse => "mosse",
        }
    }

    fn init(&mut self, frame: ImageRef<'_, Rgb8>, bbox: BoxF) -> Result<BoxF> {
        let (w, h) = frame.dims();
        let b = clip_init_box(bbox, w, h)?;
        self.gray.ensure_size(w, h)?;
        let p = self.params.clone();
        // the window is about `padding` boxes, at a fast length, never
        // under the box itself
        let pw = nearest_fast_size(b.w * p.padding, b.w.ceil() as usize);
        let ph = nearest_fast_size(b.h * p.padding, b.h.ceil() as usize);
        // the perturbed patches reach at most (1 + amp) of a half side plus
        // 2 amp of the other (|sin| <= amp, each entry moved by <= amp)
        let (amp, hx, hy) = (p.perturbation_amplitude, pw as f32 / 2.0, ph as f32 / 2.0);
        let reach = (
            (1.0 + amp) * hx + 2.0 * amp * hy,
            2.0 * amp * hx + (1.0 + amp) * hy,
        );
        let (cx, cy) = b.center();
        gray_roi(frame, &mut self.gray, (cx - 0.5, cy - 0.5), reach)?;
        let n = pw * ph;
        let mut fft = RealFft2::new(pw, ph)?;
        let m = fft.spectrum_len();
        let target = match p.kind {
            FilterKind::Mosse => gaussian_target(pw, ph, p.sigma),
            _ => delta_target(pw, ph),
        };
        let mut g = vec![Complex32::default(); m];
        fft.forward(&target, &mut g);
        let mut st = State {
            frame: (w, h),
            pw,
            ph,
            cx: cx - 0.5,
            cy: cy - 0.5,
            bw: b.w,
            bh: b.h,
            fft,
            window: hann(pw, ph),
            g,
            a: vec![Complex32::default(); m],
            b: vec![0.0; m],
            h: vec![Complex32::default(); m],
            patch: vec![0.0; n],
            spec: vec![Complex32::default(); m],
            resp: vec![0.0; n],
        };
        // Training set: the patch itself and (except for the naive filter,
        // which is the template alone) seeded affine perturbations of it.
        let mut rng = SplitMix64::new(p.seed);
        let extra = if p.kind == FilterKind::Naive {
            0
        } else {
            p.perturbations
        };
        for i in 0..=extra {
            let a = if i == 0 {
                [1.0, 0.0, 0.0, 1.0]
            } else {
                let ang = rng.uniform(-amp, amp);
                let (s, c) = ang.sin_cos();
                [
                    c + rng.uniform(-amp, amp),
                    -s + rng.uniform(-amp, amp),
                    s + rng.uniform(-amp, amp),
                    c + rng.uniform(-amp, amp),
                ]
            };
            let inv = st.spectrum(&p, &self.gray, Some(a));
            // lambda once per training sample, added with the last one
            let reg = if i == extra {
                p.regularisation * (extra + 1) as f32
            } else {
                0.0
            };
            st.learn(p.kind, 1.0, 1.0, inv, reg);
        }
        self.state = Some(st);
        Ok(b)
    }

    fn relocate(&mut self, center: (f32, f32)) -> bool {
        match self.state.as_mut() {
            Some(st) => {
                st.cx = clamp_to(center.0 - 0.5, st.frame.0);
                st.cy = clamp_to(center.1 - 0.5, st.frame.1);
                true
            }
            None => false,
        }
    }

    fn update(&mut self, frame: ImageRef<'_, Rgb8>) -> Result<TrackResult> {
        let p = &self.params;
        let st = self.state.as_mut().ok_or(AppearanceError::NotInitialised {
            tracker: match p.kind {
                FilterKind::Naive => "naive",
                FilterKind::Umace => "umace",
                FilterKind::Mosse => "mosse",
            },
        })?;
        check_frame(st.frame, frame.dims())?;
        // only the pixels the patch reads are converted to gray
        gray_roi(frame, &mut self.gray, (st.cx, st.cy), st.half())?;
        let inv = st.spectrum(p, &self.gray, None);
        for (s, h) in st.spec.iter_mut().zip(&st.h) {
            *s = *s * *h * inv;
        }
        st.fft.inverse(&mut st.spec, &mut st.resp);
        let (px, py, score) = peak_psr(&st.resp, st.pw, st.ph, p.psr_exclusion);
        let state = if score < p.psr_lost {
            TrackState::Lost
        } else if score < p.psr_confident {
            TrackState::Uncertain
        } else {
            TrackState::Tracking
        };
        if state != TrackState::Lost {
            let (w, h) = st.frame;
            st.cx = (st.cx + px - (st.pw / 2) as f32).clamp(0.0, (w - 1) as f32);
            st.cy = (st.cy + py - (st.ph / 2) as f32).clamp(0.0, (h - 1) as f32);
            if p.learning_rate > 0.0 {
                gray_roi(frame, &mut self.gray, (st.cx, st.cy), st.half())?;
                let inv = st.spectrum(p, &self.gray, None);
                let rate = p.learning_rate;
                st.learn(p.kind, 1.0 - rate, rate, inv, p.regularisation * rate);
            }
        }
        Ok(TrackResult {
            bbox: BoxF::from_center(st.cx + 0.5, st.cy + 0.5, st.bw, st.bh),
            confidence: score,
            state,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fused in-place preprocessing against the plain one, with and
    /// without the log and the window.
    #[test]
    fn fast_preprocessing_matches_the_reference() {
        let (w, h) = (20, 15);
        let window = hann(w, h);
        let src: Vec<f32> = (0..w * h)
            .map(|i| ((i * 37 + 11) % 255) as f32 + 0.25)
            .collect();
        for (log, win) in [(true, true), (false, true), (true, false)] {
            let p = MosseParams {
                log,
                window: win,
                ..MosseParams::default()
            };
            let mut a = src.clone();
            let mut out = vec![Complex32::default(); w * h];
            preprocess(&p, &mut a, &window, &mut out);
            let mut b = src.clone();
            let inv = preprocess_fast(&p, &mut b, &window);
            for (r, &f) in out.iter().zip(&b) {
                assert!(
                    (r.re - f * inv).abs() < 1e-5,
                    "log {log} window {win}: {} vs {}",
                    r.re,
                    f * inv
                );
            }
        }
    }
}

#[cfg(test)]
mod timing {
    use super::*;
    use crate::patch::sample_translated;
    use std::time::Instant;

    /// Per-stage timings of one update's kernels at the OTB-sized patch
    /// (48 x 128, a 25 x 62 box): `cargo test --release -p appearance --lib stage_timings -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn stage_timings() {
        let (pw, ph) = (48, 128);
        let frame = Image::<Rgb8>::from_fn(360, 240, |x, y| {
            let v = ((x * 13 + y * 7 + (x * y) % 17) % 250) as u8;
            [v, v / 2, 255 - v]
        })
        .unwrap();
        let mut gray = Image::<u8>::new(360, 240).unwrap();
        let window = hann(pw, ph);
        let mut patch = vec![0.0; pw * ph];
        let mut fft = RealFft2::new(pw, ph).unwrap();
        let mut spec = vec![Complex32::default(); fft.spectrum_len()];
        let mut resp = vec![0.0; pw * ph];
        let p = MosseParams::default();
        let n = 2000;
        let time = |name: &str, f: &mut dyn FnMut()| {
            let s = Instant::now();
            for _ in 0..n {
                f();
            }
            println!(
                "{name}: {:.2} us",
                s.elapsed().as_secs_f64() / n as f32 as f64 * 1e6
            );
        };
        time("gray roi", &mut || {
            gray_roi(frame.as_ref(), &mut gray, (180.3, 120.6), (25.0, 62.5)).unwrap()
        });
        time("sample", &mut || {
            sample_translated(gray.as_ref(), (180.3, 120.6), &mut patch, pw, ph)
        });
        time("sample+preprocess", &mut || {
            sample_translated(gray.as_ref(), (180.3, 120.6), &mut patch, pw, ph);
            preprocess_fast(&p, &mut patch, &window);
        });
        time("forward", &mut || fft.forward(&patch, &mut spec));
        time("inverse", &mut || {
            fft.inverse(&mut spec, &mut resp);
        });
        time("peak_psr", &mut || {
            std::hint::black_box(crate::patch::peak_psr(&resp, pw, ph, 5));
        });
        let mut c = crate::fft::Fft2::new(pw, ph).unwrap();
        let mut full = vec![Complex32::default(); pw * ph];
        time("complex forward", &mut || c.forward(&mut full));
    }
}

#[cfg(test)]
mod fft_sizes {
    use crate::fft::RealFft2;
    use rustfft::num_complex::Complex32;
    use std::time::Instant;

    #[test]
    #[ignore]
    fn fft_size_timings() {
        for (w, h) in [
            (50, 125),
            (50, 128),
            (64, 128),
            (48, 128),
            (54, 125),
            (60, 120),
            (50, 120),
            (128, 50),
            (125, 50),
        ] {
            let mut fft = RealFft2::new(w, h).unwrap();
            let data: Vec<f32> = (0..w * h).map(|i| (i % 7) as f32).collect();
            let mut spec = vec![Complex32::default(); fft.spectrum_len()];
            let n = 2000;
            let s = Instant::now();
            for _ in 0..n {
                fft.forward(&data, &mut spec);
            }
            let t = s.elapsed().as_secs_f64() / n as f64 * 1e6;
            println!("{w}x{h}: {t:.2} us, {:.2} ns/px", t * 1e3 / (w * h) as f64);
        }
    }
}
