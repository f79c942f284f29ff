//! Running-average background: B <- (1 - a) B + a F.

use crate::Detector;
use crate::error::{Result, param};
use crate::frame::{Frame, FrameBuf, SequenceGuard, rows_per_task};
use imaging::ImageMut;
use rayon::prelude::*;

/// Parameters of [`RunningAverage`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct RunningAverageParams {
    /// a, the weight of the new frame, in [0, 1]. Default 0.004: the survey's
    /// "beta usually 0.004", read as the weight of the new frame (read the
    /// other way the background would be the last frame).
    pub learning_rate: f32,
    /// T: foreground if max over channels |F - B| >= T. Default 25.
    pub threshold: f32,
    /// Selective update: only background pixels update B, so objects are not
    /// blended in (but a wrong initial background is never corrected). Default false.
    pub selective: bool,
}

impl Default for RunningAverageParams {
    fn default() -> Self {
        RunningAverageParams {
            learning_rate: 0.004,
            threshold: 25.0,
            selective: false,
        }
    }
}

impl RunningAverageParams {
    /// Learning rate `a`, threshold `t`, selective update or not.
    pub fn new(learning_rate: f32, threshold: f32, selective: bool) -> Self {
        RunningAverageParams {
            learning_rate,
            threshold,
            selective,
        }
    }
}

/// Running-average background (exponential forgetting), initialised with the
/// first frame; mask = max_c |F_c - B_c| >= T, then
/// B <- (1 - a) B + a F (everywhere, or only where the mask is 0).
///
/// # Example
/// ```
/// use detection::{Detector, RunningAverage, running_average::RunningAverageParams};
/// let mut d = RunningAverage::new(RunningAverageParams::new(0.5, 10.0, false))?;
/// let a = imaging::Image::<u8>::filled(3, 3, 0)?;
/// let b = imaging::Image::<u8>::filled(3, 3, 100)?;
/// d.apply_new((&a).into())?;
/// assert!(d.apply_new((&b).into())?.as_slice().iter().all(|&m| m == 255));
/// let mut bg = detection::FrameBuf::default();
/// assert!(d.background_into(&mut bg)?);
/// assert_eq!(bg, detection::FrameBuf::Gray(imaging::Image::filled(3, 3, 50)?));
/// # Ok::<(), detection::DetectionError>(())
/// ```
#[derive(Debug, Clone)]
pub struct RunningAverage {
    params: RunningAverageParams,
    guard: SequenceGuard,
    bg: Vec<f32>,
}

impl RunningAverage {
    /// A running-average model.
    ///
    /// # Errors
    /// `InvalidParameter` if the learning rate is outside [0, 1] (e.g.
    /// negative) or the threshold is not positive and finite.
    pub fn new(params: RunningAverageParams) -> Result<Self> {
        if !(0.0..=1.0).contains(&params.learning_rate) {
            return Err(param(
                "learning_rate",
                format!("must be in [0, 1], got {}", params.learning_rate),
            ));
        }
        if !(params.threshold.is_finite() && params.threshold > 0.0) {
            return Err(param("threshold", "must be finite and > 0"));
        }
        Ok(RunningAverage {
            params,
            guard: SequenceGuard::default(),
            bg: Vec::new(),
        })
    }
}

impl Detector for RunningAverage {
    fn name(&self) -> &'static str {
        "running_average"
    }

    fn apply(&mut self, frame: Frame<'_>, mut mask: ImageMut<'_, u8>) -> Result<()> {
        let (w, cn) = (frame.width(), frame.channels());
        if self.guard.check(frame, &mask)? {
            self.bg.clear();
            for y in 0..frame.height() {
                self.bg.extend(frame.row(y).iter().map(|&v| v as f32));
            }
        }
        let RunningAverageParams {
            learning_rate: a,
            threshold: t,
            selective,
        } = self.params;
        mask.par_rows_mut()
            .zip(self.bg.par_chunks_mut(w * cn))
            .with_min_len(rows_per_task(w))
            .for_each(|((y, m), b)| {
                let src = frame.row(y);
                for ((mv, px), bp) in m
                    .iter_mut()
                    .zip(src.chunks_exact(cn))
                    .zip(b.chunks_exact_mut(cn))
                {
                    let d = px
                        .iter()
                        .zip(bp.iter())
                        .fold(0f32, |d, (&f, &b)| d.max((f as f32 - b).abs()));
                    let fg = d >= t;
                    *mv = if fg { 255 } else { 0 };
                    if !(selective && fg) {
                        for (bv, &f) in bp.iter_mut().zip(px) {
                            *bv = (1.0 - a) * *bv + a * f as f32;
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
        dst.fill_rows(w, h, cn, |y, out| {
            for (o, &b) in out.iter_mut().zip(&self.bg[y * w * cn..(y + 1) * w * cn]) {
                *o = imaging::interop::saturate_u8(b);
            }
        })?;
        Ok(true)
    }

    fn reset(&mut self) {
        self.guard.reset();
    }
}
