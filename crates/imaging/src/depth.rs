//! Conversions between pixel depths: `u8` and `f32` (0..255 scale), gray
//! and RGB, with OpenCV's `convertTo` rounding and saturation.

use crate::error::Result;
use crate::image::{Image, ImageRef};
use crate::pixel::{Rgb8, RgbF32};

/// `u8` to `f32`, same 0..255 scale, into a caller-provided image.
///
/// # Errors
/// [`ImagingError::SizeMismatch`](crate::ImagingError::SizeMismatch).
pub fn u8_to_f32_into(src: ImageRef<'_, u8>, dst: &mut Image<f32>) -> Result<()> {
    dst.as_ref().expect_dims(src.dims(), "dst")?;
    let w = src.width();
    for (y, s) in src.rows().enumerate() {
        let d = &mut dst.as_mut_slice()[y * w..(y + 1) * w];
        for (d, &s) in d.iter_mut().zip(s) {
            *d = s as f32;
        }
    }
    Ok(())
}

/// `u8` to `f32`, same 0..255 scale.
pub fn u8_to_f32(src: ImageRef<'_, u8>) -> Image<f32> {
    src.map(|p| p as f32)
}

/// `f32` to `u8`: rounded to nearest and saturated to 0..255 (NaN becomes 0),
/// as OpenCV's `convertTo(CV_8U)`.
pub fn f32_to_u8(src: ImageRef<'_, f32>) -> Image<u8> {
    src.map(saturate_u8)
}

/// Rounds to nearest (ties to even, like `cvRound`) and saturates to 0..255.
#[inline]
pub fn saturate_u8(v: f32) -> u8 {
    // `as` saturates and maps NaN to 0.
    v.round_ties_even() as u8
}

/// RGB `u8` to RGB `f32` (0..255).
pub fn rgb8_to_f32(src: ImageRef<'_, Rgb8>) -> Image<RgbF32> {
    src.map(|p| [p[0] as f32, p[1] as f32, p[2] as f32])
}

/// RGB `f32` to RGB `u8`, rounded and saturated.
pub fn rgbf32_to_u8(src: ImageRef<'_, RgbF32>) -> Image<Rgb8> {
    src.map(|p| [saturate_u8(p[0]), saturate_u8(p[1]), saturate_u8(p[2])])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturation_and_rounding() {
        assert_eq!(saturate_u8(-3.0), 0);
        assert_eq!(saturate_u8(300.0), 255);
        assert_eq!(saturate_u8(2.5), 2);
        assert_eq!(saturate_u8(3.5), 4);
        assert_eq!(saturate_u8(f32::NAN), 0);
    }
}
