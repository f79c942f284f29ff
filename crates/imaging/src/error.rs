//! The one error type of the imaging crate.

/// Everything that can go wrong in `imaging`.
///
/// Each variant says what was wrong with the input in words a user can act on;
/// the CLI prints `Display` as its one-line message.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ImagingError {
    /// An image or view of zero width or height was asked for or given.
    #[error("zero-size image ({width}x{height}): images must be at least 1x1")]
    ZeroSize {
        /// Requested width.
        width: usize,
        /// Requested height.
        height: usize,
    },
    /// The pixel count overflows `usize`.
    #[error("image of {width}x{height} is too large")]
    TooLarge {
        /// Requested width.
        width: usize,
        /// Requested height.
        height: usize,
    },
    /// A buffer does not hold `width * height` pixels at the given stride.
    #[error("buffer of {len} pixels cannot hold a {width}x{height} image with stride {stride}")]
    BufferSize {
        /// Buffer length in pixels.
        len: usize,
        /// Width in pixels.
        width: usize,
        /// Height in pixels.
        height: usize,
        /// Row stride in pixels.
        stride: usize,
    },
    /// Two images that must have the same size do not.
    #[error("size mismatch: expected {expected:?}, got {actual:?} ({what})")]
    SizeMismatch {
        /// Expected (width, height).
        expected: (usize, usize),
        /// Actual (width, height).
        actual: (usize, usize),
        /// Which argument was wrong.
        what: &'static str,
    },
    /// A region of interest does not lie inside the image.
    #[error("region {x},{y} {width}x{height} is outside the {image_width}x{image_height} image")]
    RoiOutOfBounds {
        /// Left edge.
        x: i64,
        /// Top edge.
        y: i64,
        /// Width.
        width: i64,
        /// Height.
        height: i64,
        /// Image width.
        image_width: usize,
        /// Image height.
        image_height: usize,
    },
    /// A parameter is out of its valid range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// Parameter name as the docs spell it.
        name: &'static str,
        /// What the valid range is.
        reason: String,
    },
    /// A frame in a sequence differs in size from the first frame.
    #[error("frame {index} is {actual:?} but the sequence started at {expected:?}")]
    FrameSizeChanged {
        /// Zero-based index of the offending frame.
        index: usize,
        /// Size of the first frame.
        expected: (usize, usize),
        /// Size of this frame.
        actual: (usize, usize),
    },
}

/// Result alias of the imaging crate.
pub type Result<T, E = ImagingError> = std::result::Result<T, E>;

impl ImagingError {
    /// Shorthand for [`ImagingError::InvalidParameter`].
    pub fn param(name: &'static str, reason: impl Into<String>) -> Self {
        ImagingError::InvalidParameter {
            name,
            reason: reason.into(),
        }
    }
}
