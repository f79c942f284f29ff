//! # recognize-track: integrated recognition and tracking (layer 2)
//!
//! The framework of the thesis "A general framework for integrated object
//! recognition and tracking" (`seeds/003`): for `N` objects (classes
//! `1..N`, class `N+1` the background; here planes `0..N-1` and `N`),
//! three modules run per frame `t`, each behind a trait so any one can be
//! swapped:
//!
//! 1. static recognition `Q^t = r(I^t)` ([`StaticRecogniser`]):
//!    [`SpotRecogniser`] (median filter, Felzenszwalb-Huttenlocher spots,
//!    spot features, a two-layer perceptron trained with faer, eq 28
//!    reclassification) and [`GaborRecogniser`] (a Gabor bank on the
//!    unsegmented image, dilated and subsampled, with colour), mixable
//!    with [`Combined`];
//! 2. dynamic recognition `p^t = f(p^{t-1}, Q^t, T^{t-1})`
//!    ([`DynamicRecognition`]): eq 7 ([`Eq7`]) or the possibility images
//!    of Table 1 ([`Possibility`]);
//! 3. tracking decision `T^t = d(p^t, T^{t-1}, T^{t-2})`
//!    ([`TrackingDecision`]): bounding box plus seed ([`BoxSeed`], 4.4.1)
//!    or the predictive model ([`Predictive`], 4.4.2, eqs 9-17) with
//!    constant-rate, similarity, affine, Kalman or dense-flow motion
//!    ([`MotionModel`]).
//!
//! [`RecognizeTrack`] runs them frame by frame, with presence control
//! ([`PresenceControl`]: visible / occluded / exited, re-acquisition,
//! objects entering) and automatic initialisation from static recognition
//! as options. [`metrics`] scores object masks (J, precision, recall,
//! boundary F); [`viz`] draws the thesis's figure 18.
//!
//! The thesis's own configuration: [`Eq7`] with `alpha = 0.5` and
//! [`Predictive`] with `eps = 1`, `delta = 0.25`, `theta = 0.4`
//! ([`PredictiveParams::default`]).
//!
//! ## Measured on the shared VOS sequences
//!
//! `cargo run --release -p xtask -- eval --data ../shared/datasets --only
//! objects` (frames downscaled by 2, DAVIS frames 1..T-2, 35 s on the
//! loaded 2 cores), J per sequence; [`Variant::Best`]'s settings were
//! chosen on the synthetic battery and the tuning sequences blackswan and
//! car-shadow; libby, gold-fish and kid-football are validation only.
//! "Best (Farneback)" is best with the Farneback flow it used before its
//! flow became DIS ([`variants::best_flow_params`], issue 12):
//!
//! | sequence | copy | flow (Farneback) | colour + flow | thesis | best before | best (Farneback) | best |
//! |---|---|---|---|---|---|---|---|
//! | blackswan (tuning) | 0.540 | 0.748 | 0.520 | 0.386 | 0.453 | 0.795 | **0.801** |
//! | car-shadow (tuning) | 0.409 | 0.622 | 0.336 | 0.305 | 0.472 | 0.638 | **0.642** |
//! | libby | 0.301 | 0.264 | **0.328** | 0.227 | 0.443 | 0.288 | 0.238 |
//! | gold-fish | 0.313 | 0.542 | 0.486 | 0.281 | 0.346 | 0.536 | **0.559** |
//! | kid-football | 0.302 | 0.497 | 0.508 | 0.393 | 0.495 | 0.531 | **0.535** |
//! | mean | 0.373 | 0.535 | 0.436 | 0.318 | 0.442 | 0.558 | 0.555 |
//!
//! Boundary F of best: 0.734, 0.557, 0.496, 0.527, 0.587 (mean 0.580;
//! 0.574 with Farneback, 0.401 before). "Best before" is the variant
//! without motion compensation, flow hold and object-versus-background
//! support, at theta 0.4. Best beats every baseline on blackswan,
//! car-shadow, gold-fish and kid-football and loses on libby (a small dog
//! moving fast: the flow misses it, more often with DIS than with
//! Farneback, and theta 0.6 lets no pixel outside the compensated track
//! in), so the target (mean J 0.65, every baseline beaten on
//! every sequence) is not met. The flow baseline stays Farneback: DIS
//! propagation scores mean J 0.465 (ultrafast), 0.400 (fast), 0.447
//! (medium) and 0.535 (best's settings, libby 0.169 against 0.264).
//!
//! Speed (`cargo bench -p recognize-track --bench speed -- 10`, 854x480,
//! three objects, 2 cores shared with another engineer's builds; medians
//! per column of 3 runs, each running the rows in turn): one thread,
//! thesis 11.8 fps (static recognition 73.9 ms, dynamic 2.8 ms, decision
//! 7.1 ms per frame), best 7.1 fps (static 71.3 ms, DIS flow 45.1 ms,
//! dynamic with the two compensation warps 15.5 ms, decision 6.0 ms,
//! presence 3.2 ms), best with Farneback 2.6 fps (its flow 275 ms); both
//! threads, best 7.6 fps (static 66.1 ms, flow 43.3 ms) and with
//! Farneback 2.9 fps (the second core was busy with the other builds).
//! Against best with Farneback in the same runs, best is 2.8 times faster
//! on one thread (the runs' ratios 3.0, 2.6, 2.8) and 2.5 on both (2.3,
//! 2.5, 2.6); against best before issue 12's work (Farneback and the
//! whole-image decision scan, 2.6 fps on one thread and both, measured an
//! hour earlier the same way) 2.7 and 2.9 times. Static recognition is
//! now the largest part and 25 fps is not reached. The flow was already
//! computed for best's motion model before the compensation; the
//! compensation reuses it.
#![deny(missing_docs)]

pub mod compensate;
pub mod decision;
pub mod dynamic;
pub mod error;
pub mod features;
pub mod gabor;
pub mod metrics;
pub mod mlp;
pub mod pipeline;
pub mod planes;
pub mod presence;
pub mod reclassify;
pub mod recogniser;
pub mod spots;
pub mod study;
pub mod variants;
pub mod viz;
pub mod work;

pub use decision::{
    Acceptance, BoxSeed, BoxSeedParams, DecisionInput, MotionModel, Predictive, PredictiveParams,
    TrackingDecision,
};
pub use dynamic::{DynamicRecognition, Eq7, Possibility};
pub use error::{RecognizeTrackError, Result};
pub use features::FeatureSet;
pub use gabor::{GaborParams, GaborRecogniser};
pub use pipeline::{ModuleTimes, RecognizeTrack};
pub use planes::Planes;
pub use presence::{ObjectPresence, PresenceControl, PresenceParams, PresenceState};
pub use recogniser::{Combined, StaticRecogniser};
pub use spots::{ReclassGain, SpotParams, SpotRecogniser, SpotSamples};
pub use variants::Variant;
