//! Conversion to and from the `image` crate's buffers (the `image` feature,
//! on by default; no codec is pulled in: decoding lives in `formats`).
//! Conversions between pixel depths are in [`crate::depth`].

use crate::error::{ImagingError, Result};
use crate::image::{Image, ImageRef};
use crate::pixel::Rgb8;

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_through_image_crate() {
        let img = Image::<Rgb8>::from_fn(3, 2, |x, y| [x as u8, y as u8, 7]).unwrap();
        let buf = to_rgb_buffer(img.as_ref()).unwrap();
        assert_eq!(buf.get_pixel(2, 1).0, [2, 1, 7]);
        assert_eq!(from_rgb_buffer(&buf).unwrap(), img);
    }
}
