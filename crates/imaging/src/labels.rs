//! Label values of 8-bit masks that several crates must agree on: the
//! motion masks detectors produce and the CDnet 2014 ground truth they are
//! scored against.
//!
//! They are defined here, the lowest crate that both `detection` (which
//! produces and scores masks) and `formats` (which reads and writes them)
//! depend on, so a writer, a detector and the metric cannot drift apart.

/// Motion mask value of a foreground pixel.
pub const FOREGROUND: u8 = 255;
/// Motion mask value of a shadow pixel (OpenCV MOG2's default
/// `shadowValue`, which CDnet result files keep).
pub const SHADOW: u8 = 127;
/// Motion mask value of a background pixel.
pub const BACKGROUND: u8 = 0;

/// CDnet ground truth: static background.
pub const CDNET_STATIC: u8 = 0;
/// CDnet ground truth: hard shadow (scored as background).
pub const CDNET_SHADOW: u8 = 50;
/// CDnet ground truth: outside the region of interest (not scored).
pub const CDNET_OUTSIDE_ROI: u8 = 85;
/// CDnet ground truth: unknown motion, usually object borders (not scored).
pub const CDNET_UNKNOWN: u8 = 170;
/// CDnet ground truth: moving object.
pub const CDNET_MOTION: u8 = 255;
