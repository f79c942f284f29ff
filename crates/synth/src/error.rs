//! The one error type of the synth crate.

use formats::FormatsError;
use imaging::ImagingError;

/// Everything that can go wrong building, rendering or writing a scene.
///
/// # Example
/// ```
/// use synth::{Preset, PresetOptions, SynthError};
/// let err = Preset::Translation
///     .scene(&PresetOptions::new().size(32, 24).frames(0))
///     .unwrap_err();
/// assert!(matches!(err, SynthError::InvalidParameter { name: "frames", .. }));
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SynthError {
    /// A scene parameter is out of its valid range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// Parameter name as the docs spell it.
        name: &'static str,
        /// What the valid range is.
        reason: String,
    },
    /// An image operation failed (zero size, size mismatch).
    #[error(transparent)]
    Imaging(#[from] ImagingError),
    /// Writing a benchmark layout failed.
    #[error(transparent)]
    Formats(#[from] FormatsError),
}

/// Result alias of the synth crate.
pub type Result<T, E = SynthError> = std::result::Result<T, E>;

impl SynthError {
    /// Shorthand for [`SynthError::InvalidParameter`].
    pub fn param(name: &'static str, reason: impl Into<String>) -> Self {
        SynthError::InvalidParameter {
            name,
            reason: reason.into(),
        }
    }
}
