//! The error type of the detection crate.

use imaging::ImagingError;

/// Everything that can go wrong in `detection`.
///
/// Parameter errors and size errors come from `imaging`
/// ([`ImagingError::InvalidParameter`], [`ImagingError::SizeMismatch`],
/// [`ImagingError::FrameSizeChanged`]) wrapped in [`DetectionError::Imaging`];
/// what only a frame sequence can get wrong has its own variant.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DetectionError {
    /// An image-level error: bad parameter, mask of the wrong size, frame
    /// size changed mid-sequence.
    #[error(transparent)]
    Imaging(#[from] ImagingError),
    /// A frame has a different channel count (gray vs colour) from the first
    /// frame of the sequence.
    #[error("frame {index} has {actual} channel(s) but the sequence started with {expected}")]
    ChannelsChanged {
        /// Zero-based index of the offending frame.
        index: usize,
        /// Channels of the first frame.
        expected: usize,
        /// Channels of this frame.
        actual: usize,
    },
}

/// Result alias of the detection crate.
pub type Result<T, E = DetectionError> = std::result::Result<T, E>;

/// Shorthand for an [`ImagingError::InvalidParameter`] wrapped in [`DetectionError`].
pub(crate) fn param(name: &'static str, reason: impl Into<String>) -> DetectionError {
    DetectionError::Imaging(ImagingError::param(name, reason))
}
