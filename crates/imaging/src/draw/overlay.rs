//! Mask and label overlays with alpha blending, and the id palette.

use crate::error::{ImagingError, Result};
use crate::image::{ImageMut, ImageRef};
use crate::pixel::Rgb8;

/// Twenty distinct colours for ids (Tableau 10 followed by its light
/// variants, in the order of matplotlib's `tab20` pairs split dark-first),
/// chosen so neighbouring ids differ strongly.
pub const PALETTE: [Rgb8; 20] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
    [174, 199, 232],
    [255, 187, 120],
    [152, 223, 138],
    [255, 152, 150],
    [197, 176, 213],
    [196, 156, 148],
    [247, 182, 210],
    [199, 199, 199],
    [219, 219, 141],
    [158, 218, 229],
];

/// The colour of id `id`: [`PALETTE`]`[id % 20]` (stable across runs, so a
/// track keeps its colour).
pub fn palette_color(id: u32) -> Rgb8 {
    PALETTE[id as usize % PALETTE.len()]
}

fn check_alpha(alpha: f32) -> Result<()> {
    if !(0.0..=1.0).contains(&alpha) {
        return Err(ImagingError::param(
            "alpha",
            format!("must be in [0, 1], got {alpha}"),
        ));
    }
    Ok(())
}

#[inline]
fn blend(d: Rgb8, c: Rgb8, alpha: f32) -> Rgb8 {
    let mut o = [0u8; 3];
    for k in 0..3 {
        let v = d[k] as f32 + alpha * (c[k] as f32 - d[k] as f32);
        o[k] = (v + 0.5) as u8;
    }
    o
}

/// Blends `color` over `dst` where `mask` is non-zero:
/// `dst = round((1 - alpha) dst + alpha color)`; other pixels unchanged.
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if the mask size differs,
/// [`ImagingError::InvalidParameter`] if `alpha` is outside `[0, 1]`.
///
/// # Example
/// ```
/// use imaging::{Image, draw::overlay_mask};
/// let mut img = Image::filled(2, 1, [100u8, 100, 100])?;
/// let mask = Image::from_vec(2, 1, vec![255u8, 0])?;
/// overlay_mask(img.as_mut(), mask.as_ref(), [200, 0, 100], 0.5)?;
/// assert_eq!(img.as_slice(), &[[150, 50, 100], [100, 100, 100]]);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn overlay_mask(
    mut dst: ImageMut<'_, Rgb8>,
    mask: ImageRef<'_, u8>,
    color: Rgb8,
    alpha: f32,
) -> Result<()> {
    check_alpha(alpha)?;
    mask.expect_dims(dst.dims(), "mask")?;
    for (y, d) in dst.rows_mut().enumerate() {
        for (d, &m) in d.iter_mut().zip(mask.row(y)) {
            if m != 0 {
                *d = blend(*d, color, alpha);
            }
        }
    }
    Ok(())
}

/// Blends the [`palette_color`] of each non-zero label over `dst` (label 0
/// is background and left unchanged), as [`overlay_mask`] per label.
///
/// # Errors
/// As [`overlay_mask`].
pub fn overlay_labels(
    mut dst: ImageMut<'_, Rgb8>,
    labels: ImageRef<'_, u32>,
    alpha: f32,
) -> Result<()> {
    check_alpha(alpha)?;
    labels.expect_dims(dst.dims(), "labels")?;
    for (y, d) in dst.rows_mut().enumerate() {
        for (d, &l) in d.iter_mut().zip(labels.row(y)) {
            if l != 0 {
                *d = blend(*d, palette_color(l), alpha);
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Image;

    #[test]
    fn labels_blend_their_palette_colour() {
        let mut img = Image::filled(3, 1, [0u8, 0, 0]).unwrap();
        let labels = Image::from_vec(3, 1, vec![0u32, 1, 21]).unwrap();
        overlay_labels(img.as_mut(), labels.as_ref(), 1.0).unwrap();
        assert_eq!(img.as_slice(), &[[0, 0, 0], PALETTE[1], PALETTE[1]]);
        assert!(matches!(
            overlay_labels(img.as_mut(), labels.as_ref(), 1.5),
            Err(ImagingError::InvalidParameter { name: "alpha", .. })
        ));
        let small = Image::<u8>::new(2, 1).unwrap();
        assert!(matches!(
            overlay_mask(img.as_mut(), small.as_ref(), [1, 1, 1], 0.5),
            Err(ImagingError::SizeMismatch {
                expected: (3, 1),
                actual: (2, 1),
                what: "mask"
            })
        ));
    }

    #[test]
    fn palette_colours_are_distinct() {
        for (i, a) in PALETTE.iter().enumerate() {
            assert!(PALETTE[..i].iter().all(|b| b != a), "colour {i} repeats");
        }
    }
}
