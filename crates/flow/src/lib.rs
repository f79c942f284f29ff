//! # flow: optical flow (layer 1, on `imaging`)
//!
//! Scope (filled by its own issue): Horn-Schunck (single scale and
//! coarse-to-fine), dense and pyramidal sparse Lucas-Kanade, Farneback,
//! TV-L1, DIS (dense inverse search with variational refinement; OpenCV's
//! presets and two of ours, see `dense::dis`), KLT tracklets, Lucas-Kanade image
//! alignment (forward additive and inverse compositional), and motion-form
//! analysis (focus of expansion, divergence, curl).
//!
//! Seams: a `DenseFlow` trait (two frames in, a flow field out, with warm
//! start from the previous pair) and a `SparseFlow` trait (points in, tracked
//! points with status and error out). Fields are `imaging::FlowField`.
#![deny(missing_docs)]

pub mod dense;
pub mod error;
pub mod field;
pub mod metrics;
pub mod motion_form;
pub mod sparse;

pub use error::FlowError;
