//! # estimation: state estimation and data association (layer 1, no image code)
//!
//! Scope (filled by its own issue): the Kalman filter with constant-velocity
//! and constant-acceleration models, skipped updates when there is no
//! observation, gating, extended and unscented variants, an RTS smoother,
//! Condensation (particle filtering) and multi-target data association
//! (Hungarian assignment, track life cycle).
//!
//! Seam: a `MotionModel` trait (state transition and noise) that the
//! filters and the trackers of upper layers share. Invariant: this crate
//! depends on no image code, only `nalgebra` (and `faer` where large).
#![deny(missing_docs)]
