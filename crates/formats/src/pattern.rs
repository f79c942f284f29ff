//! printf-style frame patterns such as `img/%04d.jpg` or `in%06d.jpg`.

use std::path::PathBuf;

use crate::error::{FormatsError, Result};
use crate::image_file::image_dims;
use crate::sequence::{FrameMeta, FrameSource, read_frame_checked};
use imaging::image::Image;
use imaging::pixel::Rgb8;

/// Indices scanned for the first existing frame: `0..=PATTERN_SCAN_LIMIT`.
pub const PATTERN_SCAN_LIMIT: u64 = 1000;

/// A parsed printf pattern with exactly one integer conversion:
/// `%d`, `%Nd` (space padded) or `%0Nd` (zero padded); `%%` is a literal `%`.
///
/// # Example
/// ```
/// let p = formats::FramePattern::parse("img/in%06d.jpg").unwrap();
/// assert_eq!(p.path(470).to_str(), Some("img/in000470.jpg"));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FramePattern {
    prefix: String,
    suffix: String,
    width: usize,
    zero_pad: bool,
}

impl FramePattern {
    /// Parses a pattern.
    ///
    /// # Errors
    /// [`FormatsError::InvalidParameter`] (`pattern`) unless there is exactly
    /// one `%d`-style conversion.
    pub fn parse(pattern: &str) -> Result<Self> {
        let bad = |why: &str| FormatsError::param("pattern", format!("`{pattern}`: {why}"));
        let mut prefix = String::new();
        let mut suffix = String::new();
        let mut conv: Option<(usize, bool)> = None;
        let mut chars = pattern.chars().peekable();
        while let Some(c) = chars.next() {
            let out = if conv.is_some() {
                &mut suffix
            } else {
                &mut prefix
            };
            if c != '%' {
                out.push(c);
                continue;
            }
            if chars.peek() == Some(&'%') {
                chars.next();
                out.push('%');
                continue;
            }
            if conv.is_some() {
                return Err(bad("more than one % conversion"));
            }
            let zero_pad = chars.peek() == Some(&'0');
            let mut digits = String::new();
            while let Some(&d) = chars.peek().filter(|d| d.is_ascii_digit()) {
                digits.push(d);
                chars.next();
            }
            if chars.next() != Some('d') {
                return Err(bad("only %d, %Nd and %0Nd conversions are supported"));
            }
            let width = if digits.is_empty() {
                0
            } else {
                digits.parse().map_err(|_| bad("bad field width"))?
            };
            if width > 32 {
                return Err(bad("field width over 32"));
            }
            conv = Some((width, zero_pad));
        }
        let (width, zero_pad) = conv.ok_or_else(|| bad("no %d conversion"))?;
        Ok(FramePattern {
            prefix,
            suffix,
            width,
            zero_pad,
        })
    }

    /// The file name of frame `index`.
    pub fn path(&self, index: u64) -> PathBuf {
        let w = self.width;
        let num = if self.zero_pad {
            format!("{index:0w$}")
        } else {
            format!("{index:w$}")
        };
        PathBuf::from(format!("{}{num}{}", self.prefix, self.suffix))
    }

    /// The first index in `0..=PATTERN_SCAN_LIMIT` whose file exists
    /// (0 or 1 for most sequences; DAVIS clips may start later).
    pub fn first_index(&self) -> Option<u64> {
        (0..=PATTERN_SCAN_LIMIT).find(|&i| self.path(i).is_file())
    }
}

/// Frames `pattern(first)`, `pattern(first + 1)`, ... up to the first missing index.
#[derive(Debug)]
pub struct PatternSource {
    pattern: FramePattern,
    next: u64,
    index: usize,
    count: usize,
    dims: (usize, usize),
}

impl PatternSource {
    /// Opens a pattern, detecting the first index with
    /// [`FramePattern::first_index`].
    ///
    /// # Errors
    /// [`FormatsError::InvalidParameter`] for a bad pattern,
    /// [`FormatsError::EmptySequence`] if no index in the scan range exists,
    /// header errors of the first file.
    pub fn open(pattern: &str) -> Result<Self> {
        let parsed = FramePattern::parse(pattern)?;
        let first = parsed
            .first_index()
            .ok_or_else(|| FormatsError::EmptySequence {
                path: PathBuf::from(pattern),
            })?;
        Self::with_start(parsed, first)
    }

    /// Opens a pattern starting at a given index.
    ///
    /// # Errors
    /// [`FormatsError::EmptySequence`] if that frame does not exist; header
    /// errors of the first file.
    pub fn with_start(pattern: FramePattern, first: u64) -> Result<Self> {
        let first_path = pattern.path(first);
        if !first_path.is_file() {
            return Err(FormatsError::EmptySequence { path: first_path });
        }
        let dims = image_dims(&first_path)?;
        let count = (first..).take_while(|&i| pattern.path(i).is_file()).count();
        Ok(PatternSource {
            pattern,
            next: first,
            index: 0,
            count,
            dims,
        })
    }

    /// The index the next frame will have.
    pub fn next_number(&self) -> u64 {
        self.next
    }
}

impl FrameSource for PatternSource {
    fn dims(&self) -> (usize, usize) {
        self.dims
    }

    fn len_hint(&self) -> Option<usize> {
        Some(self.count)
    }

    fn next_into(&mut self, frame: &mut Image<Rgb8>) -> Result<Option<FrameMeta>> {
        let path = self.pattern.path(self.next);
        if !path.is_file() {
            return Ok(None);
        }
        read_frame_checked(&path, frame, self.dims, self.index)?;
        let meta = FrameMeta {
            index: self.index,
            number: Some(self.next),
            name: path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
        };
        self.index += 1;
        self.next += 1;
        Ok(Some(meta))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_conversions() {
        let p = FramePattern::parse("a/%04d.png").unwrap();
        assert_eq!(p.path(7), PathBuf::from("a/0007.png"));
        let p = FramePattern::parse("f%d_%%.png").unwrap();
        assert_eq!(p.path(12), PathBuf::from("f12_%.png"));
        let p = FramePattern::parse("f%3d.png").unwrap();
        assert_eq!(p.path(5), PathBuf::from("f  5.png"));
        // No conversion, two conversions, a conversion other than `%d`.
        for bad in ["no.png", "%d%d", "%s.png"] {
            assert!(
                matches!(
                    FramePattern::parse(bad),
                    Err(FormatsError::InvalidParameter {
                        name: "pattern",
                        ..
                    })
                ),
                "{bad}"
            );
        }
    }
}
