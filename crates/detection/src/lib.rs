//! # detection: motion detection (layer 1, on `imaging`)
//!
//! Frame differencing (two- and three-frame), the cumulative difference
//! image, moving edges, the running-average and median backgrounds,
//! Stauffer-Grimson MOG and Zivkovic's MOG2 with shadows, the Horprasert
//! brightness/chromaticity model, a sample-based consensus model beyond the
//! OpenCV set ([`SampleConsensus`]), and the CDnet metrics ([`metrics`]).
//!
//! Seam: one [`Detector`] trait, frames in order in, a foreground mask per
//! frame out (plus the background image where the model has one). A new
//! detector is a new module implementing it; a post-processing stage
//! ([`MaskStage`]) wraps any detector through [`Pipeline`], so the CLI, eval
//! and blob stage work with any implementation unchanged.
//!
//! Masks are 0 (background) / 255 (foreground), and [`SHADOW`] (127, as
//! OpenCV) where a model labels shadows (MOG2, Horprasert).
//!
//! Measured on the CDnet videos of `../shared/datasets` (frames with ground
//! truth only: highway 470-600, traffic 950-1050), F-measure highway /
//! traffic, by `cargo xtask eval --only detection` (ours) and
//! `cargo xtask compare --detection-only` (OpenCV 5.1.0 beside ours, same
//! frames):
//! - [`Mog2`] raw 0.443 / 0.465; cv2 MOG2 (500, 16, shadows) 0.444 / 0.465,
//!   per-pixel mask agreement 0.99995 / 0.99999.
//! - [`Mog`] raw 0.260 / 0.680; cv2 bgsegm MOG 0.261 / 0.680.
//! - The default of `pursuit detect` (the registry's `sample-consensus`:
//!   [`SampleConsensus`] inside [`stabilise::Stabilised`], then
//!   [`postprocess::PostProcess`] with `PostParams::default()`): 0.986 /
//!   0.736. OpenCV's best on each, after a 5x5 median: GSOC 0.971 on
//!   highway, bgsegm MOG 0.720 on traffic. The post-processing defaults
//!   (5x5 closing, hole filling) were chosen on these two videos.
//!
//! Per-pixel models run over rows in parallel with rayon; each row is owned
//! by one task, so the output is the same at any thread count.
#![deny(missing_docs)]

pub mod differencing;
pub mod error;
pub mod frame;
pub mod horprasert;
pub mod median;
pub mod metrics;
pub mod mog;
pub mod mog2;
pub mod postprocess;
pub mod registry;
pub mod running_average;
pub mod sample_consensus;
pub mod stabilise;
mod util;

pub use differencing::{CumulativeDifference, FrameDifference, MovingEdges};
pub use error::{DetectionError, Result};
pub use frame::{Frame, FrameBuf, SequenceGuard};
pub use horprasert::Horprasert;
pub use sample_consensus::SampleConsensus;

pub use median::MedianBackground;
pub use mog::Mog;
pub use mog2::Mog2;
pub use running_average::RunningAverage;

use imaging::{Image, ImageMut};

/// Mask values (255 foreground, 127 shadow as OpenCV's MOG2 `shadowValue`,
/// 0 background): one definition, in `imaging::labels`, shared with the
/// writers of `formats` and the metric.
pub use imaging::labels::{BACKGROUND, FOREGROUND, SHADOW};

/// A motion detector: frames of one sequence in order in, one mask per frame out.
///
/// Every implementation checks that frames keep their size and channel count
/// ([`SequenceGuard`]) and that the mask has the frame's size, and returns a
/// typed error otherwise; [`Detector::reset`] starts a new sequence.
///
/// # Example
/// ```
/// use detection::{Detector, FrameDifference};
/// use imaging::Image;
/// let mut det = FrameDifference::new(Default::default())?;
/// let a = Image::<u8>::filled(8, 8, 10)?;
/// let mut b = a.clone();
/// b.set(3, 4, 200);
/// let mut mask = Image::<u8>::new(8, 8)?;
/// det.apply((&a).into(), mask.as_mut())?;
/// det.apply((&b).into(), mask.as_mut())?;
/// assert_eq!(mask.get(3, 4), 255);
/// assert_eq!(mask.as_slice().iter().filter(|&&m| m == 255).count(), 1);
/// # Ok::<(), detection::DetectionError>(())
/// ```
pub trait Detector: Send + std::fmt::Debug {
    /// Short name of the method (for logs and reports).
    fn name(&self) -> &'static str;

    /// Feeds the next frame, updates the model, and writes the mask of this
    /// frame into `mask` (same size as the frame): 0, 255, or [`SHADOW`].
    ///
    /// # Errors
    /// [`DetectionError::ChannelsChanged`], `ImagingError::FrameSizeChanged`
    /// or `ImagingError::SizeMismatch` (wrapped in [`DetectionError::Imaging`]).
    fn apply(&mut self, frame: Frame<'_>, mask: ImageMut<'_, u8>) -> Result<()>;

    /// Writes the model's current background image (same size and channels
    /// as the frames) into `dst` and returns `true`, or returns `false` if
    /// the model has no background image (differencing) or no frame was seen.
    ///
    /// # Errors
    /// Allocation-size errors only.
    fn background_into(&self, dst: &mut FrameBuf) -> Result<bool> {
        let _ = dst;
        Ok(false)
    }

    /// Forgets everything: the next frame starts a new sequence.
    fn reset(&mut self);

    /// Allocating convenience: [`Detector::apply`] into a new mask.
    ///
    /// # Errors
    /// As [`Detector::apply`].
    fn apply_new(&mut self, frame: Frame<'_>) -> Result<Image<u8>> {
        let (w, h) = frame.dims();
        let mut mask = Image::new(w, h)?;
        self.apply(frame, mask.as_mut())?;
        Ok(mask)
    }
}

impl<D: Detector + ?Sized> Detector for Box<D> {
    fn name(&self) -> &'static str {
        (**self).name()
    }
    fn apply(&mut self, frame: Frame<'_>, mask: ImageMut<'_, u8>) -> Result<()> {
        (**self).apply(frame, mask)
    }
    fn background_into(&self, dst: &mut FrameBuf) -> Result<bool> {
        (**self).background_into(dst)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

/// A post-processing step on a detector's mask (median filter, opening,
/// closing, minimum blob area, hole filling...), run in place after each
/// frame. It may keep scratch buffers between frames.
pub trait MaskStage: Send + std::fmt::Debug {
    /// Rewrites `mask` in place.
    ///
    /// # Errors
    /// Whatever the stage's kernels report (sizes, parameters).
    fn process(&mut self, mask: ImageMut<'_, u8>) -> Result<()>;
}

/// Any detector followed by a post-processing stage; itself a [`Detector`].
///
/// # Example
/// ```
/// use detection::{Detector, FrameDifference, MaskStage, Pipeline};
/// #[derive(Debug)]
/// struct Clear;
/// impl MaskStage for Clear {
///     fn process(&mut self, mut m: imaging::ImageMut<'_, u8>) -> detection::Result<()> {
///         m.fill(0);
///         Ok(())
///     }
/// }
/// let mut p = Pipeline::new(FrameDifference::new(Default::default())?, Clear);
/// let img = imaging::Image::<u8>::filled(4, 4, 9)?;
/// assert!(p.apply_new((&img).into())?.as_slice().iter().all(|&m| m == 0));
/// # Ok::<(), detection::DetectionError>(())
/// ```
#[derive(Debug)]
pub struct Pipeline<D, S> {
    /// The detector.
    pub detector: D,
    /// The stage run on its masks.
    pub stage: S,
}

impl<D: Detector, S: MaskStage> Pipeline<D, S> {
    /// `detector`, then `stage` on every mask.
    pub fn new(detector: D, stage: S) -> Self {
        Pipeline { detector, stage }
    }
}

impl<D: Detector, S: MaskStage> Detector for Pipeline<D, S> {
    fn name(&self) -> &'static str {
        self.detector.name()
    }
    fn apply(&mut self, frame: Frame<'_>, mut mask: ImageMut<'_, u8>) -> Result<()> {
        self.detector.apply(frame, mask.rb())?;
        self.stage.process(mask)
    }
    fn background_into(&self, dst: &mut FrameBuf) -> Result<bool> {
        self.detector.background_into(dst)
    }
    fn reset(&mut self) {
        self.detector.reset()
    }
}
