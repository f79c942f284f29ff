//! The inputs shared by `bench` and `compare`: a natural-looking frame from
//! the synthetic scene generator, its gray version, a binary mask with many
//! blobs, remap maps for a small rotation and zoom, and the forward matrices
//! of the affine and perspective warp cases.

use anyhow::{Context, Result, anyhow};
use imaging::{Image, Rgb8};
use std::path::Path;

/// Parses `WIDTHxHEIGHT`.
pub fn parse_size(s: &str) -> Result<(usize, usize)> {
    let (w, h) = s
        .split_once('x')
        .ok_or_else(|| anyhow!("size `{s}`: expected WIDTHxHEIGHT"))?;
    let (w, h): (usize, usize) = (w.parse()?, h.parse()?);
    if w < 16 || h < 16 {
        return Err(anyhow!("size `{s}`: at least 16x16"));
    }
    Ok((w, h))
}

/// The benchmark inputs.
#[derive(Debug)]
pub struct Inputs {
    /// Colour frame.
    pub rgb: Image<Rgb8>,
    /// Its gray version (BT.601).
    pub gray: Image<u8>,
    /// A binary mask (0 / 255) with many blobs of many sizes.
    pub mask: Image<u8>,
    /// Remap source x coordinate per destination pixel.
    pub map_x: Image<f32>,
    /// Remap source y coordinate per destination pixel.
    pub map_y: Image<f32>,
    /// Forward affine warp (source -> destination, as `cv2.warpAffine`'s `M`):
    /// rotation by 0.1 rad and scale 1.1 about the centre, then a shift.
    pub affine: [[f64; 3]; 2],
    /// Forward homography (as `cv2.warpPerspective`'s `M`): a mild
    /// perspective tilt with a shift and shear.
    pub homography: [[f64; 3]; 3],
}

impl Inputs {
    /// Generates the inputs at `w x h`, deterministically.
    pub fn generate(w: usize, h: usize) -> Result<Inputs> {
        let rgb = crate::compare::cases::natural_frame(w, h)?;
        let gray = imaging::color::rgb_to_gray(rgb.as_ref());
        let mask = crate::compare::cases::blob_mask(gray.as_ref())?;
        let (cx, cy) = (w as f32 / 2.0, h as f32 / 2.0);
        let (c, s, k) = (0.05f32.cos(), 0.05f32.sin(), 1.05f32);
        let map_x = Image::from_fn(w, h, |x, y| {
            let (dx, dy) = (x as f32 - cx, y as f32 - cy);
            cx + (c * dx - s * dy) / k
        })?;
        let map_y = Image::from_fn(w, h, |x, y| {
            let (dx, dy) = (x as f32 - cx, y as f32 - cy);
            cy + (s * dx + c * dy) / k
        })?;
        let (wf, hf) = (w as f64, h as f64);
        let (ca, sa) = (0.1f64.cos() * 1.1, 0.1f64.sin() * 1.1);
        let (cxd, cyd) = (wf / 2.0, hf / 2.0);
        let affine = [
            [ca, -sa, cxd - ca * cxd + sa * cyd + 7.25],
            [sa, ca, cyd - sa * cxd - ca * cyd - 4.5],
        ];
        let homography = [
            [1.02, 0.05, -0.0125 * wf],
            [-0.03, 0.98, 0.0125 * hf],
            [6.0e-5, -4.0e-5, 1.0],
        ];
        Ok(Inputs {
            rgb,
            gray,
            mask,
            map_x,
            map_y,
            affine,
            homography,
        })
    }

    /// Writes the inputs for the OpenCV side: PNGs and raw little-endian f32 maps.
    pub fn write(&self, dir: &Path) -> Result<()> {
        formats::image_file::save_png_rgb(dir.join("rgb.png"), self.rgb.as_ref())?;
        formats::image_file::save_png_gray(dir.join("gray.png"), self.gray.as_ref())?;
        formats::image_file::save_png_gray(dir.join("mask.png"), self.mask.as_ref())?;
        for (name, m) in [("map_x.f32", &self.map_x), ("map_y.f32", &self.map_y)] {
            let bytes: Vec<u8> = m.as_slice().iter().flat_map(|v| v.to_le_bytes()).collect();
            std::fs::write(dir.join(name), bytes).with_context(|| format!("writing {name}"))?;
        }
        // serde_json writes f64 so that it reads back to the same value.
        let warps = serde_json::json!({"affine": self.affine, "homography": self.homography});
        std::fs::write(dir.join("warps.json"), warps.to_string()).context("writing warps.json")?;
        Ok(())
    }
}
