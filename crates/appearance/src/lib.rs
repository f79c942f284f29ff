//! # appearance: single-object appearance trackers (layer 1, on `imaging` and `estimation`)
//!
//! Scope (filled by its own issue): mean-shift and CamShift on
//! kernel-weighted colour histograms, template matching (NCC, SSD, SAD, with
//! FFT and integral-image normalisation), correlation filters (naive, UMACE,
//! MOSSE, with scale estimation and a kernelised variant), feature-point
//! tracking, and contour tracking with Kalman or Condensation.
//!
//! Seam: one `Tracker` trait: initialise with a frame and a box; update with
//! each next frame, giving a box, a confidence and a found/lost state.
#![deny(missing_docs)]
