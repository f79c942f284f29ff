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
                if cn == 3 {
                    update_row::<3>(src, b, m, a, t, selective);
                } else {
                    update_row::<1>(src, b, m, a, t, selective);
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
                *o = imaging::depth::saturate_u8(b);
            }
        })?;
        Ok(true)
    }

    fn reset(&mut self) {
        self.guard.reset();
    }
}

/// One row: `m = 255` where max_c |f - b| >= t, then `b = (1 - a) b + a f`
/// (where `m == 0` only, if `selective`). Blocks of 16 pixels with
/// branch-free selects so the compiler vectorises; the same f32 operations
/// as [`reference_row`].
#[inline]
fn update_row<const CN: usize>(
    f: &[u8],
    b: &mut [f32],
    m: &mut [u8],
    a: f32,
    t: f32,
    selective: bool,
) {
    const N: usize = 16;
    let mut fc = f.chunks_exact(CN * N);
    let mut bc = b.chunks_exact_mut(CN * N);
    let mut mc = m.chunks_exact_mut(N);
    for ((f, b), m) in (&mut fc).zip(&mut bc).zip(&mut mc) {
        let mut fg = [false; N];
        for (j, (fg, m)) in fg.iter_mut().zip(m.iter_mut()).enumerate() {
            let mut d = 0f32;
            for c in 0..CN {
                d = d.max((f[j * CN + c] as f32 - b[j * CN + c]).abs());
            }
            *fg = d >= t;
            *m = (*fg as u8).wrapping_neg();
        }
        for i in 0..CN * N {
            let new = (1.0 - a) * b[i] + a * f[i] as f32;
            b[i] = if selective && fg[i / CN] { b[i] } else { new };
        }
    }
    reference_row::<CN>(
        fc.remainder(),
        bc.into_remainder(),
        mc.into_remainder(),
        a,
        t,
        selective,
    );
}

/// Plain per-pixel form of [`update_row`] (also its tail of < 16 pixels).
pub(crate) fn reference_row<const CN: usize>(
    f: &[u8],
    b: &mut [f32],
    m: &mut [u8],
    a: f32,
    t: f32,
    selective: bool,
) {
    for ((mv, px), bp) in m
        .iter_mut()
        .zip(f.chunks_exact(CN))
        .zip(b.chunks_exact_mut(CN))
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// The blocked row kernel leaves the same mask and background (bit
        /// for bit) as the per-pixel reference, gray and colour. Rows have
        /// 1 to 7 full blocks of 16 pixels, so the blocked kernel runs, and an
        /// odd tail of 1 to 15 pixels, which it hands to the reference (a
        /// row shorter than a block would compare the reference with itself).
        #[test]
        fn blocked_equals_reference(
            blocks in 1usize..8,
            tail in (0usize..8).prop_map(|k| 2 * k + 1),
            px in proptest::collection::vec(any::<u8>(), 127),
            // Whole-number backgrounds and thresholds too, so that some
            // differences equal the threshold exactly (the `>=` boundary).
            seed in proptest::collection::vec(
                prop_oneof![0f32..255.0, (0u8..=255).prop_map(f32::from)], 127 * 3),
            a in 0f32..=1.0,
            t in prop_oneof![1f32..60.0, (1u8..60).prop_map(f32::from)],
            selective: bool, colour: bool,
        ) {
            let cn = if colour { 3 } else { 1 };
            let n = 16 * blocks + tail;
            let f: Vec<u8> = (0..n * cn).map(|i| px[i / cn].wrapping_add((i % cn) as u8 * 40)).collect();
            let mut b1 = seed[..n * cn].to_vec();
            let mut b2 = b1.clone();
            let (mut m1, mut m2) = (vec![7u8; n], vec![7u8; n]);
            if colour {
                update_row::<3>(&f, &mut b1, &mut m1, a, t, selective);
                reference_row::<3>(&f, &mut b2, &mut m2, a, t, selective);
            } else {
                update_row::<1>(&f, &mut b1, &mut m1, a, t, selective);
                reference_row::<1>(&f, &mut b2, &mut m2, a, t, selective);
            }
            prop_assert_eq!(m1, m2);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(bits(&b1), bits(&b2));
        }
    }
}
