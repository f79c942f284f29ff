//! The one error type of the formats crate.

use std::path::PathBuf;

use imaging::ImagingError;

/// Everything that can go wrong reading or writing frames and benchmark files.
///
/// Each variant says what was wrong in words a user can act on; the CLI
/// prints `Display` as its one-line message. Errors of the image operations
/// used on the way (a zero-size frame, a size mismatch) arrive as
/// [`FormatsError::Imaging`].
///
/// # Example
/// ```
/// use formats::{FormatsError, read_flo};
/// let err = read_flo("no/such/file.flo").unwrap_err();
/// assert!(matches!(err, FormatsError::Io { .. }));
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FormatsError {
    /// An image operation failed (zero size, size mismatch, a frame of another size...).
    #[error(transparent)]
    Imaging(#[from] ImagingError),
    /// A parameter is out of its valid range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// Parameter name as the docs spell it.
        name: &'static str,
        /// What the valid range is.
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A file could be read but not decoded (corrupt, truncated, unsupported).
    #[error("{}: cannot decode: {reason}", path.display())]
    Decode {
        /// The file concerned.
        path: PathBuf,
        /// What the decoder said.
        reason: String,
    },
    /// A file does not follow the format it claims (wrong magic, truncated body, bad header).
    #[error("{}: {reason}", path.display())]
    Format {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// Encoding an image failed.
    #[error("{}: cannot encode: {reason}", path.display())]
    Encode {
        /// The file concerned.
        path: PathBuf,
        /// What the encoder said.
        reason: String,
    },
    /// A sequence source holds no frames.
    #[error("{}: no frames found", path.display())]
    EmptySequence {
        /// The folder or pattern.
        path: PathBuf,
    },
    /// An external tool the operation needs is not installed.
    #[error(
        "`{tool}` is needed to {purpose} but was not found on PATH; install it (e.g. `apt-get install {tool}`) or convert the input to an image folder or .y4m"
    )]
    ToolMissing {
        /// The program name.
        tool: &'static str,
        /// What it was needed for.
        purpose: &'static str,
    },
}

/// Result alias of the formats crate.
pub type Result<T, E = FormatsError> = std::result::Result<T, E>;

impl FormatsError {
    /// Shorthand for [`FormatsError::InvalidParameter`].
    pub fn param(name: &'static str, reason: impl Into<String>) -> Self {
        FormatsError::InvalidParameter {
            name,
            reason: reason.into(),
        }
    }

    /// Shorthand for [`FormatsError::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        FormatsError::Io {
            path: path.into(),
            source,
        }
    }
}
