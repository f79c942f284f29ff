//! Image segmentation: Felzenszwalb-Huttenlocher graph-based segmentation
//! (the thesis segments median-filtered RGB frames with it, section 4.5),
//! mean-shift segmentation (thesis future work 5.1), and quality metrics.
//!
//! Every segmenter returns a [`Segmentation`]: a compact label image plus
//! per-region size, mass centre, box, mean colour and pixel list (ranges
//! into one shared index buffer). A [`Segmenter`] keeps the scratch buffers
//! so that a video can be segmented frame after frame without allocating.

mod felzenszwalb;
mod graph;
mod mean_shift;
pub mod metrics;
mod regions;

pub use felzenszwalb::{FelzenszwalbParams, Segmenter, felzenszwalb};
pub use mean_shift::{
    MeanShiftColor, MeanShiftParams, mean_shift_filter, mean_shift_filter_into, mean_shift_segment,
};
pub use regions::{ColorStats, Region, Segmentation};

/// Plain reference implementations, for tests and benches.
#[cfg(any(test, feature = "reference"))]
pub mod reference {
    pub use super::felzenszwalb::reference::felzenszwalb_ref;
    pub use super::mean_shift::reference::mean_shift_filter_ref;
}
