//! Dense flow files: Middlebury `.flo` (read and write) and KITTI flow PNGs
//! (read and write).
//!
//! `.flo` layout (Baker et al., IJCV 2011, `flowIO.cpp`): the float
//! 202021.25 (bytes `PIEH`), `i32` width, `i32` height, then
//! `width * height` pairs of `f32` `(u, v)`, row-major, all little-endian.
//! Ground truth marks unknown flow with a component of magnitude above 1e9
//! ([`imaging::flow_field::is_unknown`], the one definition every crate uses).

use std::io::Write;
use std::path::Path;

use crate::atomic::AtomicFile;
use crate::error::{FormatsError, Result};
use crate::image_file::{PngLayout, read_png_raw, write_png_rows};
use imaging::FlowField;
use imaging::flow_field::is_unknown;
use imaging::image::{Image, ImageRef};
use imaging::pixel::FlowVec;

/// The `.flo` magic: the float 202021.25, whose little-endian bytes spell `PIEH`.
pub const FLO_MAGIC: f32 = 202021.25;

/// The marker written for unknown flow (Middlebury's `UNKNOWN_FLOW`, 1e10).
pub const FLOW_UNKNOWN: f32 = 1e10;

/// Largest side accepted when reading, to reject corrupt headers early.
const MAX_SIDE: i64 = 1 << 20;

fn format_err(path: &Path, reason: impl Into<String>) -> FormatsError {
    FormatsError::Format {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// Parses the bytes of a `.flo` file; `path` only names it in errors.
///
/// # Errors
/// [`FormatsError::Format`] for a wrong magic, a non-positive or absurd size,
/// or a body that is shorter or longer than `width * height * 8` bytes.
pub fn parse_flo(bytes: &[u8], path: &Path) -> Result<FlowField> {
    if bytes.len() < 12 {
        return Err(format_err(
            path,
            format!("not a .flo file: only {} bytes", bytes.len()),
        ));
    }
    if bytes[0..4] != FLO_MAGIC.to_le_bytes() {
        return Err(format_err(
            path,
            format!(
                "not a .flo file: magic {:?} is not \"PIEH\" (202021.25)",
                &bytes[0..4]
            ),
        ));
    }
    let w = i32::from_le_bytes(bytes[4..8].try_into().expect("4 bytes")) as i64;
    let h = i32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes")) as i64;
    if !(1..=MAX_SIDE).contains(&w) || !(1..=MAX_SIDE).contains(&h) {
        return Err(format_err(path, format!("invalid .flo size {w}x{h}")));
    }
    let expected = (w * h * 8) as u64;
    let body = &bytes[12..];
    if body.len() as u64 != expected {
        let what = if (body.len() as u64) < expected {
            "truncated"
        } else {
            "trailing data"
        };
        return Err(format_err(
            path,
            format!(
                "{what}: a {w}x{h} .flo needs {expected} data bytes, found {}",
                body.len()
            ),
        ));
    }
    let data: Vec<FlowVec> = body
        .chunks_exact(8)
        .map(|c| {
            [
                f32::from_le_bytes([c[0], c[1], c[2], c[3]]),
                f32::from_le_bytes([c[4], c[5], c[6], c[7]]),
            ]
        })
        .collect();
    Ok(Image::from_vec(w as usize, h as usize, data)?)
}

/// Reads a Middlebury `.flo` file. Unknown-flow markers are kept as they are
/// (test them with [`imaging::flow_field::is_unknown`]).
///
/// # Errors
/// [`FormatsError::Io`] if it cannot be read; otherwise as [`parse_flo`].
pub fn read_flo(path: impl AsRef<Path>) -> Result<FlowField> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| FormatsError::io(path, e))?;
    parse_flo(&bytes, path)
}

/// Writes a Middlebury `.flo` file, atomically. Values are written bit for
/// bit, so unknown markers (e.g. [`FLOW_UNKNOWN`]) survive.
///
/// # Errors
/// [`FormatsError::Io`]; [`ImagingError::TooLarge`](imaging::ImagingError::TooLarge) for sides over `i32::MAX`.
pub fn write_flo(path: impl AsRef<Path>, flow: ImageRef<'_, FlowVec>) -> Result<()> {
    let path = path.as_ref();
    let too_large = imaging::ImagingError::TooLarge {
        width: flow.width(),
        height: flow.height(),
    };
    let w = i32::try_from(flow.width()).map_err(|_| too_large)?;
    let h = i32::try_from(flow.height()).map_err(|_| imaging::ImagingError::TooLarge {
        width: flow.width(),
        height: flow.height(),
    })?;
    let mut file = AtomicFile::create(path)?;
    let mut header = [0u8; 12];
    header[0..4].copy_from_slice(&FLO_MAGIC.to_le_bytes());
    header[4..8].copy_from_slice(&w.to_le_bytes());
    header[8..12].copy_from_slice(&h.to_le_bytes());
    let mut buf = Vec::with_capacity(flow.width() * 8);
    let res: std::io::Result<()> = (|| {
        file.writer().write_all(&header)?;
        for row in flow.rows() {
            buf.clear();
            for p in row {
                buf.extend_from_slice(&p[0].to_le_bytes());
                buf.extend_from_slice(&p[1].to_le_bytes());
            }
            file.writer().write_all(&buf)?;
        }
        Ok(())
    })();
    res.map_err(|e| file.io_error(e))?;
    file.commit()
}

/// Reads a KITTI flow PNG (16-bit RGB): `u = (R - 2^15) / 64`,
/// `v = (G - 2^15) / 64`, valid where `B != 0` (KITTI devkit
/// `readme.txt`). Invalid pixels become `[FLOW_UNKNOWN; 2]`, so `.flo` and
/// KITTI ground truth are scored alike.
///
/// # Errors
/// [`FormatsError::Io`], [`FormatsError::Decode`], or
/// [`FormatsError::Format`] if the PNG is not 16-bit RGB.
pub fn read_kitti_flow(path: impl AsRef<Path>) -> Result<FlowField> {
    let path = path.as_ref();
    let raw = read_png_raw(path)?;
    if raw.color != png::ColorType::Rgb || raw.depth != png::BitDepth::Sixteen {
        return Err(format_err(
            path,
            format!(
                "a KITTI flow PNG is 16-bit RGB, this one is {:?} {}-bit",
                raw.color, raw.depth as u8
            ),
        ));
    }
    let data: Vec<FlowVec> = raw
        .samples
        .chunks_exact(3)
        .map(|p| {
            if p[2] == 0 {
                [FLOW_UNKNOWN, FLOW_UNKNOWN]
            } else {
                [
                    (p[0] as f32 - 32768.0) / 64.0,
                    (p[1] as f32 - 32768.0) / 64.0,
                ]
            }
        })
        .collect();
    Ok(Image::from_vec(raw.width, raw.height, data)?)
}

/// Writes a KITTI flow PNG, atomically: known vectors (not [`is_unknown`])
/// as `round(64 u + 2^15)` saturated to 16 bits with `B = 1`, unknown ones
/// as `(0, 0, 0)`. Precision is 1/64 pixel, range about ±512 pixels.
///
/// # Errors
/// As [`crate::save_png_gray`].
pub fn write_kitti_flow(path: impl AsRef<Path>, flow: ImageRef<'_, FlowVec>) -> Result<()> {
    let enc = |c: f32| (c * 64.0 + 32768.0).round().clamp(0.0, 65535.0) as u16;
    write_png_rows(
        path.as_ref(),
        flow.width(),
        flow.height(),
        PngLayout::Rgb16,
        |y, b| {
            for &p in flow.row(y) {
                let px = if !is_unknown(p) {
                    [enc(p[0]), enc(p[1]), 1]
                } else {
                    [0, 0, 0]
                };
                for c in px {
                    b.extend_from_slice(&c.to_be_bytes());
                }
            }
        },
    )
}
