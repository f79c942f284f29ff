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
    /// [`crate::registry::by_name`] got a method name it does not know.
    #[error("unknown detection method `{name}` (valid: {valid})")]
    UnknownMethod {
        /// The name asked for.
        name: String,
        /// The valid names, comma separated.
        valid: String,
    },
    /// A setting names a key the method does not have.
    #[error("method `{method}` has no parameter `{key}` (valid: {valid})")]
    UnknownKey {
        /// The method.
        method: &'static str,
        /// The key asked for.
        key: String,
        /// The method's keys, comma separated.
        valid: String,
    },
    /// A setting's value does not parse for its key.
    #[error("method `{method}`: bad value `{value}` for `{key}`: {reason}")]
    BadValue {
        /// The method.
        method: &'static str,
        /// The key.
        key: String,
        /// The value given.
        value: String,
        /// What was expected.
        reason: String,
    },
}

/// Result alias of the detection crate.
pub type Result<T, E = DetectionError> = std::result::Result<T, E>;

/// Shorthand for an [`ImagingError::InvalidParameter`] wrapped in [`DetectionError`].
pub(crate) fn param(name: &'static str, reason: impl Into<String>) -> DetectionError {
    DetectionError::Imaging(ImagingError::param(name, reason))
}
