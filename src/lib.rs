//! # Pursuit
//!
//! Classical motion analysis and object tracking in pure Rust. This crate is
//! the facade: it re-exports the layer crates so one dependency brings the
//! whole toolbox, and it ships the `pursuit` command.
//!
//! | crate | layer | what |
//! |---|---|---|
//! | [`imaging`] | 0 | images, filters, edges, pyramids, warps, morphology, blobs, histograms, drawing, frame I/O |
//! | [`detection`] | 1 | motion detection and background models |
//! | [`flow`] | 1 | optical flow and image alignment |
//! | [`appearance`] | 1 | appearance trackers |
//! | [`estimation`] | 1 | Kalman family, Condensation, data association |
//! | [`recognize_track`] | 2 | the integrated recognition-and-tracking framework |
#![deny(missing_docs)]

pub use appearance;
pub use detection;
pub use estimation;
pub use flow;
pub use imaging;
pub use recognize_track;
