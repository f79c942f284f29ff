//! Frames in: gray or colour 8-bit views, and the guard that keeps a
//! sequence consistent (same size, same channel count).

use crate::error::{DetectionError, Result};
use imaging::{Image, ImageMut, ImageRef, ImagingError, Rgb8};

/// One input frame: an 8-bit gray or RGB view.
///
/// Detectors read it as rows of interleaved channels ([`Frame::row`]), so one
/// code path serves both; the channel count must not change within a
/// sequence.
///
/// # Example
/// ```
/// use detection::Frame;
/// let img = imaging::Image::<imaging::Rgb8>::filled(4, 2, [1, 2, 3])?;
/// let f = Frame::from(&img);
/// assert_eq!((f.dims(), f.channels()), ((4, 2), 3));
/// assert_eq!(&f.row(1)[..3], &[1, 2, 3]);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub enum Frame<'a> {
    /// One channel.
    Gray(ImageRef<'a, u8>),
    /// Three channels, R, G, B.
    Rgb(ImageRef<'a, Rgb8>),
}

impl<'a> Frame<'a> {
    /// `(width, height)`.
    pub fn dims(&self) -> (usize, usize) {
        match self {
            Frame::Gray(v) => v.dims(),
            Frame::Rgb(v) => v.dims(),
        }
    }
    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.dims().0
    }
    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.dims().1
    }
    /// 1 (gray) or 3 (RGB).
    pub fn channels(&self) -> usize {
        match self {
            Frame::Gray(_) => 1,
            Frame::Rgb(_) => 3,
        }
    }
    /// Row `y` as `width * channels` interleaved channel values.
    #[inline]
    pub fn row(&self, y: usize) -> &'a [u8] {
        match self {
            Frame::Gray(v) => v.row(y),
            Frame::Rgb(v) => imaging::pixel::channels(v.row(y)),
        }
    }
}

impl<'a> From<ImageRef<'a, u8>> for Frame<'a> {
    fn from(v: ImageRef<'a, u8>) -> Self {
        Frame::Gray(v)
    }
}
impl<'a> From<ImageRef<'a, Rgb8>> for Frame<'a> {
    fn from(v: ImageRef<'a, Rgb8>) -> Self {
        Frame::Rgb(v)
    }
}
impl<'a> From<&'a Image<u8>> for Frame<'a> {
    fn from(v: &'a Image<u8>) -> Self {
        Frame::Gray(v.as_ref())
    }
}
impl<'a> From<&'a Image<Rgb8>> for Frame<'a> {
    fn from(v: &'a Image<Rgb8>) -> Self {
        Frame::Rgb(v.as_ref())
    }
}

/// An owned gray or RGB image: what [`crate::Detector::background_into`]
/// writes (same channel count as the input frames).
#[derive(Debug, Clone, PartialEq)]
pub enum FrameBuf {
    /// One channel.
    Gray(Image<u8>),
    /// Three channels.
    Rgb(Image<Rgb8>),
}

impl Default for FrameBuf {
    fn default() -> Self {
        FrameBuf::Gray(Image::filled(1, 1, 0).expect("1x1 is valid"))
    }
}

impl FrameBuf {
    /// Makes this a `width x height` buffer with `channels` (1 or 3) channels,
    /// reusing the allocation where it can.
    pub(crate) fn ensure(&mut self, width: usize, height: usize, channels: usize) -> Result<()> {
        match (channels, &mut *self) {
            (1, FrameBuf::Gray(img)) => img.ensure_size(width, height)?,
            (3, FrameBuf::Rgb(img)) => img.ensure_size(width, height)?,
            (1, _) => *self = FrameBuf::Gray(Image::new(width, height)?),
            _ => *self = FrameBuf::Rgb(Image::new(width, height)?),
        }
        Ok(())
    }
    /// The buffer as a frame view.
    pub fn as_frame(&self) -> Frame<'_> {
        match self {
            FrameBuf::Gray(i) => Frame::Gray(i.as_ref()),
            FrameBuf::Rgb(i) => Frame::Rgb(i.as_ref()),
        }
    }
    /// Row `y` as interleaved channels, mutable.
    pub(crate) fn row_mut(&mut self, y: usize) -> &mut [u8] {
        match self {
            FrameBuf::Gray(i) => i.row_mut(y),
            FrameBuf::Rgb(i) => imaging::pixel::channels_mut(i.row_mut(y)),
        }
    }
    /// Writes `f(channel_index_in_row)` for every channel value, row by row.
    pub(crate) fn fill_rows(
        &mut self,
        width: usize,
        height: usize,
        channels: usize,
        mut f: impl FnMut(usize, &mut [u8]),
    ) -> Result<()> {
        self.ensure(width, height, channels)?;
        for y in 0..height {
            f(y, self.row_mut(y));
        }
        Ok(())
    }
}

/// Remembers the size and channel count of a sequence's first frame and
/// rejects frames (and masks) that do not match, with typed errors.
#[derive(Debug, Clone, Default)]
pub struct SequenceGuard {
    shape: Option<(usize, usize, usize)>,
    index: usize,
}

impl SequenceGuard {
    /// Checks `frame` and `mask` against the sequence. Returns `true` for the
    /// first frame (the model must be initialised).
    ///
    /// # Errors
    /// [`ImagingError::FrameSizeChanged`], [`DetectionError::ChannelsChanged`],
    /// or [`ImagingError::SizeMismatch`] if the mask is not the frame's size.
    pub fn check(&mut self, frame: Frame<'_>, mask: &ImageMut<'_, u8>) -> Result<bool> {
        let (w, h) = frame.dims();
        let cn = frame.channels();
        mask.expect_dims((w, h), "foreground mask")?;
        let first = match self.shape {
            None => {
                self.shape = Some((w, h, cn));
                true
            }
            Some((ew, eh, ec)) => {
                if (ew, eh) != (w, h) {
                    return Err(ImagingError::FrameSizeChanged {
                        index: self.index,
                        expected: (ew, eh),
                        actual: (w, h),
                    }
                    .into());
                }
                if ec != cn {
                    return Err(DetectionError::ChannelsChanged {
                        index: self.index,
                        expected: ec,
                        actual: cn,
                    });
                }
                false
            }
        };
        self.index += 1;
        Ok(first)
    }
    /// `(width, height, channels)` of the sequence, once a frame was seen.
    pub fn shape(&self) -> Option<(usize, usize, usize)> {
        self.shape
    }
    /// Frames accepted so far.
    pub fn frames(&self) -> usize {
        self.index
    }
    /// Forgets the sequence.
    pub fn reset(&mut self) {
        *self = Self::default();
    }
}

/// Rows per rayon task so that a task holds about 16k pixels: enough work to
/// amortise scheduling, small enough to balance two or more threads.
pub(crate) fn rows_per_task(width: usize) -> usize {
    (16384 / width.max(1)).max(1)
}
