//! Sparse optical flow and image alignment (issue 9): pyramidal
//! Lucas-Kanade point tracking ([`PyramidLk`], OpenCV
//! `calcOpticalFlowPyrLK` parity), KLT tracklets ([`KltTracker`]) and
//! Lucas-Kanade image alignment ([`align`]: forward additive and inverse
//! compositional, translation / similarity / affine, Huber option).
//!
//! The seam is [`SparseFlow`]: frames are pushed one at a time (each is
//! prepared once, its pyramid and gradients kept for the next pair), points
//! of the previous frame go in, [`TrackedPoint`]s with a [`PointStatus`] and
//! an error come out.

pub mod align;
mod frame_pyramid;
pub mod klt;
mod lanes;
mod params;
mod patch;
mod pyr_lk;
#[cfg(any(test, feature = "reference"))]
pub mod reference;
mod types;

pub use align::{AlignMethod, AlignParams, Aligner, Alignment, Loss, WarpModel};
pub use frame_pyramid::{FramePyramid, LkLevel};
pub use klt::{KillCounts, KltParams, KltPoint, KltTracker, Residual, Tracklet, TrackletEnd};
pub use params::LkParams;
pub use pyr_lk::PyramidLk;
pub use types::{PointStatus, SparseFlow, TrackedPoint};
