//! Frame sequences streamed one frame at a time: the [`FrameSource`] trait,
//! image folders, and [`open_sequence`], which picks the right source for a
//! folder, a printf pattern, a `.y4m` file or any other video.
//!
//! Memory stays bounded: a source holds one decoded frame at most, and the
//! caller's frame buffer is reused from frame to frame.

use std::path::{Path, PathBuf};

use crate::error::{FormatsError, Result};
use crate::image_file::{decode_rgb8_into, image_dims};
use imaging::image::Image;
use imaging::pixel::Rgb8;

/// File extensions (lower case) read as frames from a folder.
pub const IMAGE_EXTENSIONS: &[&str] = &["png", "jpg", "jpeg", "bmp", "tif", "tiff", "ppm", "pgm"];

/// What a source says about the frame it just produced.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameMeta {
    /// Zero-based position in the stream (0 for the first frame delivered).
    pub index: usize,
    /// The frame's own number, when the source has one: the trailing digits
    /// of a file name (`in000470.jpg` -> 470) or the index of a printf
    /// pattern. Outputs use it to be numbered like the input frames.
    pub number: Option<u64>,
    /// Where the frame came from: the file name, or `<video>#<index>`.
    pub name: String,
}

impl FrameMeta {
    /// The frame's number, or its stream index when it has none.
    pub fn number_or_index(&self) -> u64 {
        self.number.unwrap_or(self.index as u64)
    }
}

/// A stream of equally sized RGB frames, pulled one at a time.
///
/// # Example
/// ```
/// use formats::{FrameSource, open_sequence, save_png_rgb};
/// use imaging::Image;
/// let dir = tempfile::tempdir().unwrap();
/// for i in 1..=3u8 {
///     let img = Image::filled(4, 2, [i, 0, 0]).unwrap();
///     save_png_rgb(dir.path().join(format!("in{i:06}.png")), img.as_ref()).unwrap();
/// }
/// let mut src = open_sequence(dir.path()).unwrap();
/// assert_eq!(src.dims(), (4, 2));
/// let mut frame = Image::new(1, 1).unwrap();
/// let mut numbers = vec![];
/// while let Some(meta) = src.next_into(&mut frame).unwrap() {
///     numbers.push(meta.number.unwrap());
/// }
/// assert_eq!(numbers, [1, 2, 3]);
/// ```
pub trait FrameSource {
    /// Width and height of every frame, known before the first frame is read.
    fn dims(&self) -> (usize, usize);

    /// How many frames the source expects to deliver, if known.
    fn len_hint(&self) -> Option<usize>;

    /// Reads the next frame into `frame` (resized to [`FrameSource::dims`] if
    /// needed, reusing its allocation), or returns `None` at the end.
    ///
    /// # Errors
    /// [`ImagingError::FrameSizeChanged`](imaging::ImagingError::FrameSizeChanged) if a frame differs in size from the
    /// first; I/O and decoding errors of the underlying files.
    fn next_into(&mut self, frame: &mut Image<Rgb8>) -> Result<Option<FrameMeta>>;

    /// Reads the next frame as BT.601 gray (see
    /// [`imaging::color::rgb_to_gray_into`]), decoding through `scratch`.
    ///
    /// # Errors
    /// As [`FrameSource::next_into`].
    fn next_gray_into(
        &mut self,
        gray: &mut Image<u8>,
        scratch: &mut Image<Rgb8>,
    ) -> Result<Option<FrameMeta>> {
        let Some(meta) = self.next_into(scratch)? else {
            return Ok(None);
        };
        gray.ensure_size(scratch.width(), scratch.height())?;
        imaging::color::rgb_to_gray_into(scratch.as_ref(), gray.as_mut())?;
        Ok(Some(meta))
    }
}

impl<S: FrameSource + ?Sized> FrameSource for Box<S> {
    fn dims(&self) -> (usize, usize) {
        (**self).dims()
    }
    fn len_hint(&self) -> Option<usize> {
        (**self).len_hint()
    }
    fn next_into(&mut self, frame: &mut Image<Rgb8>) -> Result<Option<FrameMeta>> {
        (**self).next_into(frame)
    }
}

/// Trailing decimal digits of a file stem: `in000470` -> 470, `frame` -> None.
pub fn trailing_number(stem: &str) -> Option<u64> {
    let digits = stem.len() - stem.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    stem[stem.len() - digits..].parse().ok()
}

fn is_image_file(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| IMAGE_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// Decodes `path` into `frame` after checking its size against `expected`.
pub(crate) fn read_frame_checked(
    path: &Path,
    frame: &mut Image<Rgb8>,
    expected: (usize, usize),
    index: usize,
) -> Result<()> {
    decode_rgb8_into(path, frame, |actual| {
        if actual == expected {
            Ok(())
        } else {
            Err(imaging::ImagingError::FrameSizeChanged {
                index,
                expected,
                actual,
            }
            .into())
        }
    })
}

/// A list of image files read in order, e.g. a folder sorted by name.
#[derive(Debug)]
pub struct FileListSource {
    files: Vec<PathBuf>,
    pos: usize,
    dims: (usize, usize),
}

impl FileListSource {
    /// All image files of a folder (extensions in [`IMAGE_EXTENSIONS`], any
    /// case), sorted by file name (byte order, so zero-padded numbers sort
    /// numerically). Sub-folders and other files are ignored.
    ///
    /// # Errors
    /// [`FormatsError::Io`] if the folder cannot be listed,
    /// [`FormatsError::EmptySequence`] if it holds no image file, and the
    /// header-reading errors of [`crate::image_dims`] for the first file.
    pub fn folder(dir: impl AsRef<Path>) -> Result<Self> {
        let dir = dir.as_ref();
        let mut files = Vec::new();
        for entry in std::fs::read_dir(dir).map_err(|e| FormatsError::io(dir, e))? {
            let path = entry.map_err(|e| FormatsError::io(dir, e))?.path();
            if path.is_file() && is_image_file(&path) {
                files.push(path);
            }
        }
        files.sort_by(|a, b| a.file_name().cmp(&b.file_name()));
        if files.is_empty() {
            return Err(FormatsError::EmptySequence {
                path: dir.to_path_buf(),
            });
        }
        Self::from_files(files)
    }

    /// An explicit list of files, read in the given order.
    ///
    /// # Errors
    /// [`FormatsError::EmptySequence`] for an empty list; the header errors of
    /// [`crate::image_dims`] for the first file.
    pub fn from_files(files: Vec<PathBuf>) -> Result<Self> {
        let first = files.first().ok_or_else(|| FormatsError::EmptySequence {
            path: PathBuf::new(),
        })?;
        let dims = image_dims(first)?;
        Ok(FileListSource {
            files,
            pos: 0,
            dims,
        })
    }

    /// The files, in reading order.
    pub fn files(&self) -> &[PathBuf] {
        &self.files
    }
}

impl FrameSource for FileListSource {
    fn dims(&self) -> (usize, usize) {
        self.dims
    }

    fn len_hint(&self) -> Option<usize> {
        Some(self.files.len())
    }

    fn next_into(&mut self, frame: &mut Image<Rgb8>) -> Result<Option<FrameMeta>> {
        let Some(path) = self.files.get(self.pos) else {
            return Ok(None);
        };
        read_frame_checked(path, frame, self.dims, self.pos)?;
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let number = path
            .file_stem()
            .and_then(|s| s.to_str())
            .and_then(trailing_number);
        let meta = FrameMeta {
            index: self.pos,
            number,
            name,
        };
        self.pos += 1;
        Ok(Some(meta))
    }
}

/// Opens a frame sequence, choosing the source from the argument:
/// - a string with a printf conversion (`img/%04d.jpg`, `in%06d.jpg`) that
///   is not itself an existing path: [`crate::PatternSource`];
/// - a folder: [`FileListSource::folder`];
/// - a `.y4m` file: [`crate::Y4mSource`];
/// - a single image file: a one-frame [`FileListSource`];
/// - any other file: [`crate::FfmpegSource`] (needs `ffmpeg` installed).
///
/// # Errors
/// [`FormatsError::Io`] if the path does not exist; otherwise the errors of
/// the chosen source ([`FormatsError::EmptySequence`],
/// [`FormatsError::ToolMissing`], ...).
pub fn open_sequence(path_or_pattern: impl AsRef<Path>) -> Result<Box<dyn FrameSource + Send>> {
    let p = path_or_pattern.as_ref();
    let s = p.to_string_lossy();
    if !p.exists() && s.contains('%') {
        return Ok(Box::new(crate::PatternSource::open(&s)?));
    }
    let meta = std::fs::metadata(p).map_err(|e| FormatsError::io(p, e))?;
    if meta.is_dir() {
        return Ok(Box::new(FileListSource::folder(p)?));
    }
    let ext = p
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    if ext.as_deref() == Some("y4m") {
        return Ok(Box::new(crate::Y4mSource::open(p)?));
    }
    if is_image_file(p) {
        return Ok(Box::new(FileListSource::from_files(vec![p.to_path_buf()])?));
    }
    Ok(Box::new(crate::FfmpegSource::open(p)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trailing_numbers() {
        assert_eq!(trailing_number("in000470"), Some(470));
        assert_eq!(trailing_number("00054"), Some(54));
        assert_eq!(trailing_number("frame"), None);
        assert_eq!(trailing_number("a1b"), None);
    }

    /// A folder of RGB JPEG, RGB PNG, gray PNG and 16-bit gray PNG frames
    /// reads as the files load one by one (the direct decode into the
    /// frame for 8-bit RGB, the converting path for the others), and a
    /// frame of another size is a typed error naming it.
    #[test]
    fn frames_decode_as_their_files_load() {
        let dir = tempfile::tempdir().unwrap();
        let (w, h) = (13, 7);
        let rgb =
            Image::<Rgb8>::from_fn(w, h, |x, y| [(x * 19) as u8, (y * 31) as u8, (x * y) as u8])
                .unwrap();
        let gray = Image::<u8>::from_fn(w, h, |x, y| (x * 7 + y * 11) as u8).unwrap();
        let gray16 = Image::<u16>::from_fn(w, h, |x, y| (x * 3000 + y * 500) as u16).unwrap();
        let d = dir.path();
        crate::save_jpeg_rgb(d.join("f1.jpg"), rgb.as_ref(), 90).unwrap();
        crate::save_png_rgb(d.join("f2.png"), rgb.as_ref()).unwrap();
        crate::save_png_gray(d.join("f3.png"), gray.as_ref()).unwrap();
        crate::save_png_gray16(d.join("f4.png"), gray16.as_ref()).unwrap();
        let mut src = open_sequence(d).unwrap();
        let mut frame = Image::<Rgb8>::new(1, 1).unwrap();
        for name in ["f1.jpg", "f2.png", "f3.png", "f4.png"] {
            assert!(src.next_into(&mut frame).unwrap().is_some(), "{name}");
            let want = crate::load_rgb(d.join(name)).unwrap();
            assert_eq!(frame.as_slice(), want.as_slice(), "{name}");
        }
        // A fifth frame one column wider.
        crate::save_png_rgb(
            d.join("f5.png"),
            Image::<Rgb8>::new(w + 1, h).unwrap().as_ref(),
        )
        .unwrap();
        let mut src = open_sequence(d).unwrap();
        for _ in 0..4 {
            src.next_into(&mut frame).unwrap();
        }
        assert!(matches!(
            src.next_into(&mut frame),
            Err(FormatsError::Imaging(
                imaging::ImagingError::FrameSizeChanged { index: 4, .. }
            ))
        ));
    }

    /// A header claiming 40000 x 40000 RGB pixels (4.8 GB) and no data is
    /// a `Decode` error from the allocation limit, before any buffer is
    /// made, on the single-file and the sequence paths.
    #[test]
    fn a_huge_claimed_size_is_refused_before_allocating() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("huge.ppm");
        std::fs::write(&f, b"P6\n40000 40000\n255\n\x01\x02\x03").unwrap();
        let mut frame = Image::<Rgb8>::new(1, 1).unwrap();
        let r = crate::load_rgb_into(&f, &mut frame);
        assert!(matches!(r, Err(FormatsError::Decode { .. })), "{r:?}");
        let r = read_frame_checked(&f, &mut frame, (40000, 40000), 0);
        assert!(matches!(r, Err(FormatsError::Decode { .. })), "{r:?}");
        assert_eq!(frame.dims(), (1, 1));
    }
}
