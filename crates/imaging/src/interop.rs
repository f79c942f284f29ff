//! Conversion to and from the `image` crate's buffers, and between pixel depths.

use crate::error::{ImagingError, Result};
use crate::image::{Image, ImageRef};
use crate::pixel::{Rgb8, RgbF32};

/// Gray 8-bit image from an `image::GrayImage`.
///
/// # Errors
/// [`ImagingError::ZeroSize`] for an empty buffer.
pub fn from_gray_buffer(buf: &image::GrayImage) -> Result<Image<u8>> {
    Image::from_vec(
        buf.width() as usize,
        buf.height() as usize,
        buf.as_raw().clone(),
    )
}

/// RGB 8-bit image from an `image::RgbImage`.
///
/// # Errors
/// [`ImagingError::ZeroSize`] for an empty buffer.
pub fn from_rgb_buffer(buf: &image::RgbImage) -> Result<Image<Rgb8>> {
    Image::from_vec(
        buf.width() as usize,
        buf.height() as usize,
        bytemuck::cast_slice(buf.as_raw()).to_vec(),
    )
}

/// Any decoded image as 8-bit RGB (gray is replicated, alpha dropped, 16-bit scaled).
///
/// # Errors
/// [`ImagingError::ZeroSize`] for an empty image.
pub fn from_dynamic_rgb(img: &image::DynamicImage) -> Result<Image<Rgb8>> {
    from_rgb_buffer(&img.to_rgb8())
}

/// Any decoded image as 8-bit gray, with the `image` crate's luma weights
/// (Rec. 709). For OpenCV-compatible BT.601 gray use `io::load_gray` or
/// `color::rgb_to_gray`.
///
/// # Errors
/// [`ImagingError::ZeroSize`] for an empty image.
pub fn from_dynamic_gray(img: &image::DynamicImage) -> Result<Image<u8>> {
    from_gray_buffer(&img.to_luma8())
}

fn dim32(n: usize) -> Result<u32> {
    u32::try_from(n).map_err(|_| ImagingError::TooLarge {
        width: n,
        height: 1,
    })
}

/// An `image::GrayImage` copy of a gray view.
///
/// # Errors
/// [`ImagingError::TooLarge`] if a side exceeds `u32`.
pub fn to_gray_buffer(img: ImageRef<'_, u8>) -> Result<image::GrayImage> {
    let raw: Vec<u8> = img.to_image().into_vec();
    image::GrayImage::from_raw(dim32(img.width())?, dim32(img.height())?, raw).ok_or(
        ImagingError::TooLarge {
            width: img.width(),
            height: img.height(),
        },
    )
}

/// An `image::RgbImage` copy of an RGB view.
///
/// # Errors
/// [`ImagingError::TooLarge`] if a side exceeds `u32`.
pub fn to_rgb_buffer(img: ImageRef<'_, Rgb8>) -> Result<image::RgbImage> {
    let raw: Vec<u8> = bytemuck::cast_vec(img.to_image().into_vec());
    image::RgbImage::from_raw(dim32(img.width())?, dim32(img.height())?, raw).ok_or(
        ImagingError::TooLarge {
            width: img.width(),
            height: img.height(),
        },
    )
}

/// `u8` to `f32`, same 0..255 scale, into a caller-provided image.
///
/// # Errors
/// [`ImagingError::SizeMismatch`].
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

    #[test]
    fn round_trip_through_image_crate() {
        let img = Image::<Rgb8>::from_fn(3, 2, |x, y| [x as u8, y as u8, 7]).unwrap();
        let buf = to_rgb_buffer(img.as_ref()).unwrap();
        assert_eq!(buf.get_pixel(2, 1).0, [2, 1, 7]);
        assert_eq!(from_rgb_buffer(&buf).unwrap(), img);
    }
}
