//! The brightness / chromaticity distortion model of Horprasert, Harwood
//! and Davis, *A statistical approach for real-time robust background
//! subtraction and shadow detection*, ICCV Frame-Rate Workshop 1999.
//!
//! Per pixel i and channel c, over the first `training_frames` frames: the
//! expected colour E_i, the standard deviation s_i (floored at `min_sigma`).
//! For a colour I, the brightness distortion
//! alpha = sum_c (I_c E_c / s_c²) / sum_c (E_c / s_c)² (the scale of E closest
//! to I) and the chromaticity distortion CD = sqrt(sum_c ((I_c - alpha E_c) / s_c)²);
//! a_i = RMS(alpha - 1) and b_i = RMS(CD) over the training frames
//! normalise them: alpha^ = (alpha - 1) / a_i, CD^ = CD / b_i. Classes:
//! foreground if CD^ > tau_CD, alpha^ < tau_alo or alpha < `min_shadow_brightness`; else background if
//! tau_a2 < alpha^ < tau_a1; else shadow if alpha^ < 0; else highlight.
//! Gray input has no chromaticity (CD = 0): there, a pixel brighter than
//! `highlight_max` (alpha^ > tau_ahi) is foreground too.
//!
//! Mask: foreground 255, shadow [`crate::SHADOW`], background and
//! highlight 0 (a highlight is lit background); [`Horprasert::classes`]
//! gives the four classes. During training the mask is all 0. After it,
//! background pixels keep adapting E and s with `learning_rate`.

use crate::error::{Result, param};
use crate::frame::{Frame, FrameBuf, SequenceGuard, rows_per_task};
use crate::{Detector, SHADOW};
use imaging::{Image, ImageMut, ImageRef};
use rayon::prelude::*;

/// Class code in [`Horprasert::classes`]: original background.
pub const CLASS_BACKGROUND: u8 = 0;
/// Class code: shaded background (shadow).
pub const CLASS_SHADOW: u8 = 1;
/// Class code: highlighted background.
pub const CLASS_HIGHLIGHT: u8 = 2;
/// Class code: moving foreground.
pub const CLASS_FOREGROUND: u8 = 3;

/// Parameters of [`Horprasert`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct HorprasertParams {
    /// Frames used to estimate E, s, a, b (>= 2). Default 30.
    pub training_frames: usize,
    /// tau_CD on CD^. Default 8.
    pub tau_cd: f32,
    /// tau_a1 (upper bound of background on alpha^). Default 6.
    pub tau_a1: f32,
    /// tau_a2 (lower bound of background on alpha^). Default -6.
    pub tau_a2: f32,
    /// tau_alo: darker than this is foreground, not shadow. Default -40.
    pub tau_alo: f32,
    /// Gray input only: brighter than this is foreground, not highlight. Default 40.
    pub tau_ahi: f32,
    /// Unnormalised lower bound on alpha for a shadow (a shadow keeps at
    /// least this fraction of the brightness; darker is foreground), as
    /// MOG2's tau. Default 0.5.
    pub min_shadow_brightness: f32,
    /// Floor of s (gray levels), for flat, noiseless pixels. Default 2.
    pub min_sigma: f32,
    /// Floors of a and b, so that pixels without variation in training do
    /// not become infinitely sensitive. Default 0.01 and 0.5.
    pub min_a: f32,
    /// See `min_a`.
    pub min_b: f32,
    /// Adaptation rate of E and s² at background pixels, in [0, 1]. Default 0.005.
    pub learning_rate: f32,
}

impl Default for HorprasertParams {
    fn default() -> Self {
        HorprasertParams {
            training_frames: 30,
            tau_cd: 8.0,
            tau_a1: 6.0,
            tau_a2: -6.0,
            tau_alo: -40.0,
            tau_ahi: 40.0,
            min_shadow_brightness: 0.5,
            min_sigma: 2.0,
            min_a: 0.01,
            min_b: 0.5,
            learning_rate: 0.005,
        }
    }
}

/// Horprasert et al.'s statistical background model (see the module docs).
///
/// # Example
/// ```
/// use detection::{Detector, Horprasert, horprasert::{HorprasertParams, CLASS_SHADOW}};
/// let mut p = HorprasertParams::default();
/// p.training_frames = 4;
/// let mut d = Horprasert::new(p)?;
/// for i in 0..4u8 {
///     let f = imaging::Image::<imaging::Rgb8>::filled(3, 3, [100 + i, 120 - i, 80 + i])?;
///     d.apply_new((&f).into())?;
/// }
/// let dark = imaging::Image::<imaging::Rgb8>::filled(3, 3, [81, 95, 65])?; // 0.8 x the mean
/// let m = d.apply_new((&dark).into())?;
/// assert_eq!(m.get(1, 1), detection::SHADOW);
/// assert_eq!(d.classes().unwrap().get(0, 0), CLASS_SHADOW);
/// # Ok::<(), detection::DetectionError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Horprasert {
    p: HorprasertParams,
    guard: SequenceGuard,
    /// Training frames until the model is built.
    training: Vec<Vec<u8>>,
    /// Per pixel: E[cn], s2[cn], a, b (stride 2 cn + 2).
    model: Vec<f32>,
    classes: Option<Image<u8>>,
}

impl Horprasert {
    /// A Horprasert model.
    ///
    /// # Errors
    /// `InvalidParameter` if `training_frames < 2`, a threshold or floor is
    /// not finite, `tau_a2 >= tau_a1`, a floor is not positive, or the
    /// learning rate is outside [0, 1].
    pub fn new(p: HorprasertParams) -> Result<Self> {
        if p.training_frames < 2 {
            return Err(param("training_frames", "must be at least 2"));
        }
        let all = [
            p.tau_cd,
            p.tau_a1,
            p.tau_a2,
            p.tau_alo,
            p.tau_ahi,
            p.min_sigma,
            p.min_a,
            p.min_b,
        ];
        if all.iter().any(|v| !v.is_finite()) {
            return Err(param("tau", "thresholds must be finite"));
        }
        if p.tau_a2 >= p.tau_a1 {
            return Err(param("tau_a2", "must be below tau_a1"));
        }
        if p.min_sigma <= 0.0 || p.min_a <= 0.0 || p.min_b <= 0.0 {
            return Err(param("min_sigma", "floors must be > 0"));
        }
        if !(0.0..=1.0).contains(&p.learning_rate) {
            return Err(param(
                "learning_rate",
                format!("must be in [0, 1], got {}", p.learning_rate),
            ));
        }
        Ok(Horprasert {
            p,
            guard: SequenceGuard::default(),
            training: Vec::new(),
            model: Vec::new(),
            classes: None,
        })
    }

    /// The four-class map of the last frame ([`CLASS_BACKGROUND`],
    /// [`CLASS_SHADOW`], [`CLASS_HIGHLIGHT`], [`CLASS_FOREGROUND`]), once trained.
    pub fn classes(&self) -> Option<ImageRef<'_, u8>> {
        self.classes.as_ref().map(|c| c.as_ref())
    }

    fn build(&mut self, cn: usize) {
        let n = self.training.len() as f32;
        let npx = self.training[0].len() / cn;
        let st = 2 * cn + 2;
        let min_s2 = self.p.min_sigma * self.p.min_sigma;
        self.model = vec![0.0; npx * st];
        for i in 0..npx {
            let m = &mut self.model[i * st..(i + 1) * st];
            for c in 0..cn {
                let (mut s, mut s2) = (0f64, 0f64);
                for f in &self.training {
                    let v = f[i * cn + c] as f64;
                    s += v;
                    s2 += v * v;
                }
                let mean = s / n as f64;
                m[c] = mean as f32;
                m[cn + c] = ((s2 / n as f64 - mean * mean).max(0.0) as f32).max(min_s2);
            }
            let (mut sa, mut sb) = (0f32, 0f32);
            for f in &self.training {
                let (al, cd) = distortion(&f[i * cn..(i + 1) * cn], &m[..cn], &m[cn..2 * cn]);
                sa += (al - 1.0) * (al - 1.0);
                sb += cd * cd;
            }
            m[2 * cn] = (sa / n).sqrt().max(self.p.min_a);
            m[2 * cn + 1] = (sb / n).sqrt().max(self.p.min_b);
        }
        self.training.clear();
    }
}

/// (alpha, CD) of colour `x` against expected colour `e` with variances `s2`.
#[inline]
fn distortion(x: &[u8], e: &[f32], s2: &[f32]) -> (f32, f32) {
    let (mut num, mut den) = (0f32, 0f32);
    for c in 0..x.len() {
        num += x[c] as f32 * e[c] / s2[c];
        den += e[c] * e[c] / s2[c];
    }
    let alpha = if den > 0.0 { num / den } else { 1.0 };
    let mut cd = 0f32;
    for c in 0..x.len() {
        let d = x[c] as f32 - alpha * e[c];
        cd += d * d / s2[c];
    }
    (alpha, cd.sqrt())
}

impl Detector for Horprasert {
    fn name(&self) -> &'static str {
        "horprasert"
    }

    fn apply(&mut self, frame: Frame<'_>, mut mask: ImageMut<'_, u8>) -> Result<()> {
        let (w, h) = frame.dims();
        let cn = frame.channels();
        if self.guard.check(frame, &mask)? {
            self.training.clear();
            self.model.clear();
            self.classes = None;
        }
        if self.model.is_empty() {
            let mut buf = Vec::with_capacity(w * h * cn);
            crate::util::copy_frame(frame, &mut buf);
            self.training.push(buf);
            if self.training.len() == self.p.training_frames {
                self.build(cn);
            }
            mask.fill(0);
            return Ok(());
        }
        let classes = self
            .classes
            .get_or_insert_with(|| Image::zeros_like(mask.as_ref()));
        let p = &self.p;
        let st = 2 * cn + 2;
        mask.par_rows_mut()
            .zip(classes.as_mut().par_rows_mut())
            .zip(self.model.par_chunks_mut(w * st))
            .with_min_len(rows_per_task(w))
            .for_each(|(((y, m), (_, cls)), model)| {
                let src = frame.row(y);
                for (x, (mv, cl)) in m.iter_mut().zip(cls.iter_mut()).enumerate() {
                    let px = &src[x * cn..(x + 1) * cn];
                    let md = &mut model[x * st..(x + 1) * st];
                    let (al, cd) = distortion(px, &md[..cn], &md[cn..2 * cn]);
                    let ah = (al - 1.0) / md[2 * cn];
                    let cdh = cd / md[2 * cn + 1];
                    let class = if cdh > p.tau_cd
                        || ah < p.tau_alo
                        || al < p.min_shadow_brightness
                        || (cn == 1 && ah > p.tau_ahi)
                    {
                        CLASS_FOREGROUND
                    } else if ah < p.tau_a1 && ah > p.tau_a2 {
                        CLASS_BACKGROUND
                    } else if ah < 0.0 {
                        CLASS_SHADOW
                    } else {
                        CLASS_HIGHLIGHT
                    };
                    *cl = class;
                    *mv = match class {
                        CLASS_FOREGROUND => 255,
                        CLASS_SHADOW => SHADOW,
                        _ => 0,
                    };
                    if class == CLASS_BACKGROUND && p.learning_rate > 0.0 {
                        let a = p.learning_rate;
                        for c in 0..cn {
                            let v = px[c] as f32;
                            let d = v - md[c];
                            md[c] += a * d;
                            md[cn + c] =
                                ((1.0 - a) * md[cn + c] + a * d * d).max(p.min_sigma * p.min_sigma);
                        }
                    }
                }
            });
        Ok(())
    }

    fn background_into(&self, dst: &mut FrameBuf) -> Result<bool> {
        let Some((w, h, cn)) = self.guard.shape() else {
            return Ok(false);
        };
        if self.model.is_empty() {
            return Ok(false);
        }
        let st = 2 * cn + 2;
        dst.fill_rows(w, h, cn, |y, out| {
            for x in 0..w {
                let md = &self.model[(y * w + x) * st..];
                for c in 0..cn {
                    out[x * cn + c] = imaging::depth::saturate_u8(md[c]);
                }
            }
        })?;
        Ok(true)
    }

    fn reset(&mut self) {
        self.guard.reset();
    }
}
