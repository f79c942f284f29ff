//! Golden outputs and how they are compared with their truths.

use anyhow::{Context, Result};
use imaging::{Image, Rgb8};
use std::fmt::Write as _;
use std::path::Path;

/// What a case produces.
#[derive(Debug)]
pub enum Output {
    /// A text snapshot, compared exactly (round floats when producing it).
    Text(String),
    /// A gray image, compared with a tolerance.
    Gray(Image<u8>),
    /// A colour image, compared with a tolerance.
    Rgb(Image<Rgb8>),
}

impl Output {
    /// File extension of the truth file.
    pub fn extension(&self) -> &'static str {
        match self {
            Output::Text(_) => "txt",
            Output::Gray(_) | Output::Rgb(_) => "png",
        }
    }

    /// Writes the output (text or PNG).
    pub fn write(&self, path: &Path) -> Result<()> {
        match self {
            Output::Text(t) => {
                std::fs::write(path, t).with_context(|| format!("writing {}", path.display()))
            }
            Output::Gray(img) => Ok(formats::image_file::save_png_gray(path, img.as_ref())?),
            Output::Rgb(img) => Ok(formats::image_file::save_png_rgb(path, img.as_ref())?),
        }
    }
}

/// `None` when `output` matches the truth file within `tolerance`, else a
/// message saying what changed.
pub fn compare(output: &Output, truth: &Path, tolerance: u8) -> Result<Option<String>> {
    match output {
        Output::Text(got) => {
            let want = std::fs::read_to_string(truth)
                .with_context(|| format!("reading {}", truth.display()))?;
            Ok((want != *got).then(|| text_diff(&want, got)))
        }
        Output::Gray(img) => {
            let want = formats::image_file::load_gray(truth)?;
            Ok(image_diff(
                want.dims(),
                img.dims(),
                want.as_slice(),
                img.as_slice(),
                1,
                tolerance,
            ))
        }
        Output::Rgb(img) => {
            let want = formats::image_file::load_rgb(truth)?;
            Ok(image_diff(
                want.dims(),
                img.dims(),
                flat(want.as_slice()),
                flat(img.as_slice()),
                3,
                tolerance,
            ))
        }
    }
}

fn flat(s: &[Rgb8]) -> &[u8] {
    imaging::pixel::channels(s)
}

fn image_diff(
    want_dims: (usize, usize),
    got_dims: (usize, usize),
    want: &[u8],
    got: &[u8],
    channels: usize,
    tolerance: u8,
) -> Option<String> {
    if want_dims != got_dims {
        return Some(format!("size changed from {want_dims:?} to {got_dims:?}"));
    }
    let mut worst = (0u8, 0usize);
    let mut over = 0usize;
    for (i, (&a, &b)) in want.iter().zip(got).enumerate() {
        let d = a.abs_diff(b);
        if d > tolerance {
            over += 1;
        }
        if d > worst.0 {
            worst = (d, i);
        }
    }
    (over > 0).then(|| {
        let px = worst.1 / channels;
        format!(
            "{over} channel values differ by more than {tolerance}; largest difference {} at ({}, {})",
            worst.0,
            px % want_dims.0,
            px / want_dims.0
        )
    })
}

/// A line diff of two texts: the changed lines, with their numbers.
fn text_diff(want: &str, got: &str) -> String {
    let (a, b): (Vec<&str>, Vec<&str>) = (want.lines().collect(), got.lines().collect());
    let mut out = String::new();
    let n = a.len().max(b.len());
    let mut shown = 0;
    for i in 0..n {
        let (x, y) = (a.get(i), b.get(i));
        if x != y {
            if shown < 20 {
                let _ = writeln!(out, "  line {}:", i + 1);
                if let Some(x) = x {
                    let _ = writeln!(out, "  - {x}");
                }
                if let Some(y) = y {
                    let _ = writeln!(out, "  + {y}");
                }
            }
            shown += 1;
        }
    }
    if shown > 20 {
        let _ = writeln!(out, "  ... and {} more changed lines", shown - 20);
    }
    format!("text changed ({shown} lines):\n{out}")
}

/// Describes a pending file against its truth, for `review`.
pub fn describe(pending: &Path, truth: &Path) -> Result<String> {
    if !truth.exists() {
        let what = if pending.extension().is_some_and(|e| e == "txt") {
            std::fs::read_to_string(pending)?
        } else {
            format!("new image {}", pending.display())
        };
        return Ok(format!("(no truth yet)\n{what}"));
    }
    if pending.extension().is_some_and(|e| e == "txt") {
        Ok(text_diff(
            &std::fs::read_to_string(truth)?,
            &std::fs::read_to_string(pending)?,
        ))
    } else {
        let a = formats::image_file::load_rgb(truth)?;
        let b = formats::image_file::load_rgb(pending)?;
        Ok(image_diff(
            a.dims(),
            b.dims(),
            flat(a.as_slice()),
            flat(b.as_slice()),
            3,
            0,
        )
        .unwrap_or_else(|| "identical".into())
            + &format!(
                "\n  truth: {}\n  got:   {}",
                truth.display(),
                pending.display()
            ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_diff_reports_the_worst_pixel() {
        let want = [0u8, 0, 0, 0, 10, 0];
        let got = [0u8, 0, 0, 0, 13, 1];
        assert_eq!(image_diff((3, 2), (3, 2), &want, &got, 1, 3), None);
        let msg = image_diff((3, 2), (3, 2), &want, &got, 1, 0).unwrap();
        assert!(
            msg.contains("2 channel values") && msg.contains("(1, 1)"),
            "{msg}"
        );
        assert!(
            image_diff((3, 2), (2, 3), &want, &got, 1, 0)
                .unwrap()
                .contains("size")
        );
    }

    #[test]
    fn text_diff_names_changed_lines() {
        let d = text_diff("a\nb\nc\n", "a\nB\nc\nd\n");
        assert!(
            d.contains("line 2") && d.contains("- b") && d.contains("+ B") && d.contains("+ d"),
            "{d}"
        );
    }
}
