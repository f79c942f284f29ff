//! Named configurations of the framework: the thesis's own and the
//! variants of its future work, built the same way by the command, the
//! evaluation and the tests (semi-supervised: the recogniser is trained on
//! the labelled frames given, typically the first frame with its mask).

use crate::decision::{
    BoxSeed, BoxSeedParams, MotionModel, Predictive, PredictiveParams, TrackingDecision,
};
use crate::dynamic::{DynamicRecognition, Eq7, Possibility};
use crate::error::{Result, param};
use crate::gabor::{GaborParams, GaborRecogniser};
use crate::mlp::TrainParams;
use crate::pipeline::RecognizeTrack;
use crate::presence::PresenceParams;
use crate::recogniser::{Combined, StaticRecogniser};
use crate::spots::{SpotParams, SpotRecogniser};
use flow::dense::{DenseFlow, Dis, DisParams, DisPreset};
use imaging::{ImageRef, Rgb8};

/// The acceptance level of [`Variant::Best`]. With the memory motion
/// compensated, eq 7 at alpha 0.5 gives a pixel outside the previous track
/// at most `p = 1/2` (the background's memory is 1 there), so 0.6 accepts
/// only pixels the compensated track held and static recognition supports
/// (`Q_c` of about 0.2 or more): growth comes from the flow, removal from
/// the recogniser. Chosen on the tuning sequences with the Farneback flow
/// best used then (blackswan and car-shadow: J 0.755 / 0.592 with argmax
/// acceptance, 0.755 / 0.592 at 0.5, 0.795 / 0.638 at 0.6, 0.799 / 0.639
/// at 0.7; 0.6 keeps more recall) and checked again with the DIS flow
/// ([`best_flow_params`]): 0.764 / 0.595 at 0.5, 0.801 / 0.642 at 0.6,
/// 0.805 / 0.635 at 0.7, battery mean 0.860, 0.873, 0.855.
pub const BEST_THETA: f32 = 0.6;

/// The dense flow of [`Variant::Best`] (its flow motion model and the
/// motion compensation of its memory): DIS
/// ([`flow::dense::Dis`]) at OpenCV's ultrafast preset (patch 8, stride 4,
/// 12 iterations, no variational refinement) but searched down to full
/// resolution (`finest_scale` 0 instead of 2). Chosen on the synthetic
/// battery and the tuning sequences blackswan and car-shadow (`cargo
/// xtask eval --only objects`, frames downscaled by 2), J of best with each
/// flow:
///
/// | flow | blackswan | car-shadow | battery mean (6 cases) |
/// |---|---|---|---|
/// | Farneback (before) | 0.795 | 0.638 | 0.835 |
/// | DIS ultrafast | 0.695 | 0.636 | 0.832 |
/// | DIS fast | 0.549 | 0.625 | |
/// | DIS medium | 0.608 | 0.638 | |
/// | DIS medium, no refinement | 0.765 | 0.638 | |
/// | DIS ultrafast, finest scale 1 | 0.772 | 0.637 | |
/// | **DIS ultrafast, finest scale 0** | **0.801** | **0.642** | **0.873** |
///
/// The variational refinement costs J here (it smooths the flow across
/// the object boundaries the memory is carried over) and the coarser
/// finest scales lose the small, fast parts; patch 6 / stride 3,
/// stride 2, 3 or 6, 6 or 25 iterations all gave 0.785-0.804 on
/// blackswan and 0.639-0.644 on car-shadow, so the preset's values stay.
/// The patches take the full Gauss-Newton step (`step` 1; the flow
/// presets take 1/8, chosen for Middlebury's end-point error): with 1/8,
/// J 0.780 on blackswan and 0.639 on car-shadow, against 0.801 and 0.642.
pub fn best_flow_params() -> DisParams {
    let mut p = DisParams::preset(DisPreset::UltraFast);
    p.finest_scale = 0;
    p.step = 1.0;
    p
}

/// A named configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variant {
    /// The thesis: spots + perceptron (size, mean, variance; eq 28), eq 7
    /// with alpha 0.5, predictive decision eps 1, delta 0.25, theta 0.4.
    Thesis,
    /// The thesis with the bounding-box + seed decision (4.4.1).
    BoxSeed,
    /// The thesis with the possibility images of Table 1.
    Possibility,
    /// The thesis plus presence control.
    Presence,
    /// Presence control + similarity motion.
    Similarity,
    /// Presence control + affine motion.
    Affine,
    /// Presence control + Kalman prediction.
    Kalman,
    /// Presence control + Gabor local features combined with colour spots.
    Gabor,
    /// Static recognition by the colour spots and the Gabor cells
    /// combined (as [`Variant::Gabor`]), at the work resolution of
    /// [`Variant::work_factor`] (427x240 for DAVIS frames), presence
    /// control + dense-flow motion (eps 2, delta 0: the flow
    /// carries the scale), the memory of eq 7 motion
    /// compensated by the same backward DIS flow ([`best_flow_params`])
    /// ([`RecognizeTrack::with_motion_compensation`]), acceptance at
    /// [`BEST_THETA`], the flow-propagated track held where static
    /// recognition does not say background
    /// ([`RecognizeTrack::with_flow_hold`] at 0.5), presence support
    /// measured as object-versus-background evidence
    /// ([`PresenceParams::support_any_object`]). Chosen on the synthetic
    /// battery and two named tuning sequences (blackswan, car-shadow);
    /// libby, gold-fish and kid-football are the validation set (numbers
    /// in the crate docs).
    Best,
}

impl Variant {
    /// Every variant, in table order.
    pub const ALL: [Variant; 9] = [
        Variant::Thesis,
        Variant::BoxSeed,
        Variant::Possibility,
        Variant::Presence,
        Variant::Similarity,
        Variant::Affine,
        Variant::Kalman,
        Variant::Gabor,
        Variant::Best,
    ];
    /// Command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Thesis => "thesis",
            Variant::BoxSeed => "box-seed",
            Variant::Possibility => "possibility",
            Variant::Presence => "presence",
            Variant::Similarity => "similarity",
            Variant::Affine => "affine",
            Variant::Kalman => "kalman",
            Variant::Gabor => "gabor",
            Variant::Best => "best",
        }
    }
    /// The variant called `name`.
    ///
    /// # Errors
    /// [`crate::RecognizeTrackError::InvalidParameter`] naming the valid names.
    pub fn from_name(name: &str) -> Result<Variant> {
        Self::ALL
            .into_iter()
            .find(|v| v.name() == name)
            .ok_or_else(|| {
                let names: Vec<_> = Self::ALL.iter().map(|v| v.name()).collect();
                param(
                    "variant",
                    format!("unknown `{name}`; valid: {}", names.join(", ")),
                )
            })
    }

    /// Spot settings of this variant: the thesis's features (size, mean
    /// and variance RGB) for every variant. Best used the spot position as
    /// well until its work resolution was measured (`cargo run --release
    /// -- recognize-track --variant best` on each VOS sequence, scored by
    /// `pursuit eval objects`, J with position / without): blackswan
    /// 0.801 / 0.795 and car-shadow 0.642 / 0.723 (tuning), libby 0.238 /
    /// 0.238, gold-fish 0.559 / 0.604, kid-football 0.535 / 0.505
    /// (validation). An absolute position learned on the first frame
    /// votes against an object once it has moved away from where it was
    /// trained, which is why car-shadow (a car crossing the frame) gains
    /// most.
    pub fn spot_params(self) -> SpotParams {
        SpotParams::default()
    }

    /// Training settings of this variant (seeded).
    pub fn train_params(self, seed: u64) -> TrainParams {
        TrainParams {
            seed,
            learning_rate: 0.003,
            ..TrainParams::default()
        }
    }

    /// The decision of this variant.
    ///
    /// # Errors
    /// None for the built-in settings.
    pub fn decision(self) -> Result<Box<dyn TrackingDecision>> {
        let thesis = PredictiveParams::default();
        Ok(match self {
            Variant::BoxSeed => Box::new(BoxSeed::new(BoxSeedParams::default())?),
            Variant::Similarity => Box::new(Predictive::new(PredictiveParams {
                motion: MotionModel::Similarity,
                ..thesis
            })?),
            Variant::Affine => Box::new(Predictive::new(PredictiveParams {
                motion: MotionModel::Affine,
                ..thesis
            })?),
            Variant::Kalman => Box::new(Predictive::new(PredictiveParams {
                motion: MotionModel::Kalman { q: 0.5, r: 1.0 },
                ..thesis
            })?),
            Variant::Best => Box::new(Predictive::new(PredictiveParams {
                motion: MotionModel::DenseFlow,
                eps: 2.0,
                delta: 0.0,
                accept: crate::Acceptance::Theta(BEST_THETA),
                ..thesis
            })?),
            _ => Box::new(Predictive::new(thesis)?),
        })
    }

    /// The dynamic recognition of this variant.
    ///
    /// # Errors
    /// None for the built-in settings.
    pub fn dynamic(self) -> Result<Box<dyn DynamicRecognition>> {
        Ok(match self {
            Variant::Possibility => Box::new(Possibility::new()),
            _ => Box::new(Eq7::new(0.5)?),
        })
    }

    /// Whether presence control is on.
    pub fn presence(self) -> bool {
        !matches!(
            self,
            Variant::Thesis | Variant::BoxSeed | Variant::Possibility
        )
    }

    /// The work-resolution factor [`Variant::build`] uses for `w x h`
    /// frames ([`crate::work`]): [`Variant::Best`] works on at most
    /// [`crate::work::BEST_MAX_WORK_PIXELS`] pixels (factor 2 on DAVIS's
    /// 854x480, the resolution its scores were measured at); the thesis
    /// and the other variants work at the input size, as the thesis did.
    pub fn work_factor(self, w: usize, h: usize) -> usize {
        match self {
            Variant::Best => crate::work::work_factor(w, h, crate::work::BEST_MAX_WORK_PIXELS),
            _ => 1,
        }
    }

    /// Trains the recogniser on `frames` (`(frame, id mask)` pairs) for
    /// `ids` and builds the tracker, at the work resolution of
    /// [`Variant::work_factor`] for the first frame's size (the training
    /// frames are downscaled to it, and the tracker runs at it).
    ///
    /// # Errors
    /// As [`SpotRecogniser::train`], [`GaborRecogniser::train`] and
    /// [`RecognizeTrack::new`].
    pub fn build(
        self,
        frames: &[(ImageRef<'_, Rgb8>, ImageRef<'_, u16>)],
        ids: &[u16],
        seed: u64,
    ) -> Result<RecognizeTrack> {
        let factor = frames
            .first()
            .map_or(1, |(f, _)| self.work_factor(f.width(), f.height()));
        self.build_at(frames, ids, seed, factor)
    }

    /// [`Variant::build`] at a given work-resolution `factor` (1: the
    /// frames' own size).
    ///
    /// # Errors
    /// As [`Variant::build`], and
    /// [`crate::RecognizeTrackError::InvalidParameter`] for a factor of 0
    /// or one that leaves no pixel.
    pub fn build_at(
        self,
        frames: &[(ImageRef<'_, Rgb8>, ImageRef<'_, u16>)],
        ids: &[u16],
        seed: u64,
        factor: usize,
    ) -> Result<RecognizeTrack> {
        if factor == 0 {
            return Err(param("work factor", "must be at least 1"));
        }
        if factor == 1 {
            return self.train_and_build(frames, ids, seed);
        }
        let mut small = Vec::with_capacity(frames.len());
        for (f, m) in frames {
            if m.dims() != f.dims() {
                return Err(crate::RecognizeTrackError::SizeMismatch {
                    what: "training mask",
                    expected: f.dims(),
                    actual: m.dims(),
                });
            }
            let mut sf = imaging::Image::new(1, 1)?;
            let mut sm = imaging::Image::new(1, 1)?;
            crate::work::downscale_frame_into(*f, factor, &mut sf)?;
            crate::work::downscale_ids_into(*m, factor, &mut sm)?;
            small.push((sf, sm));
        }
        let views: Vec<_> = small
            .iter()
            .map(|(f, m)| (f.as_ref(), m.as_ref()))
            .collect();
        self.train_and_build(&views, ids, seed)?
            .with_work_factor(factor)
    }

    /// [`Variant::build`] at the frames' own size.
    fn train_and_build(
        self,
        frames: &[(ImageRef<'_, Rgb8>, ImageRef<'_, u16>)],
        ids: &[u16],
        seed: u64,
    ) -> Result<RecognizeTrack> {
        let tp = self.train_params(seed);
        let (spots, _) = SpotRecogniser::train(frames, ids, self.spot_params(), &tp)?;
        let recogniser: Box<dyn StaticRecogniser> =
            if matches!(self, Variant::Gabor | Variant::Best) {
                let gp = TrainParams { hidden: 32, ..tp };
                let (g, _) = GaborRecogniser::train(frames, ids, GaborParams::default(), &gp)?;
                Box::new(Combined::new(spots, g, 0.5)?)
            } else {
                Box::new(spots)
            };
        self.build_with(recogniser, ids)
    }

    /// Builds the tracker around a given (e.g. loaded) recogniser.
    ///
    /// # Errors
    /// As [`RecognizeTrack::new`].
    pub fn build_with(
        self,
        recogniser: Box<dyn StaticRecogniser>,
        ids: &[u16],
    ) -> Result<RecognizeTrack> {
        let decision = self.decision()?;
        let needs_flow = decision.needs_flow();
        let mut rt = RecognizeTrack::new(recogniser, self.dynamic()?, decision, ids.to_vec())?;
        if self.presence() {
            rt = rt.with_presence(PresenceParams {
                support_any_object: self == Variant::Best,
                ..PresenceParams::default()
            });
        }
        if needs_flow {
            let f: Box<dyn DenseFlow + Send> = Box::new(Dis::new(best_flow_params())?);
            rt = rt.with_flow(f);
            if self == Variant::Best {
                rt = rt.with_motion_compensation().with_flow_hold(0.5);
            }
        }
        Ok(rt)
    }
}
