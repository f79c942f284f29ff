//! Single image files: load as gray or RGB 8-bit through the `image` crate,
//! save PNG (gray 8/16-bit, RGB, palette) atomically through the `png` crate.

use std::io::Write;
use std::path::Path;

use crate::atomic::AtomicFile;
use crate::error::{FormatsError, Result};
use imaging::image::{Image, ImageRef};
use imaging::pixel::{Rgb8, channels};

/// The file opened for the `image` crate, its format guessed from the
/// content.
fn reader(path: &Path) -> Result<image::ImageReader<std::io::BufReader<std::fs::File>>> {
    image::ImageReader::open(path)
        .map_err(|e| FormatsError::io(path, e))?
        .with_guessed_format()
        .map_err(|e| FormatsError::io(path, e))
}

/// The `image` crate's error on `path` as [`FormatsError::Decode`].
fn decode_error(path: &Path) -> impl Fn(image::ImageError) -> FormatsError + '_ {
    move |e| FormatsError::Decode {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// `ZeroSize` for an image with no pixels.
fn nonzero(w: u32, h: u32) -> Result<(usize, usize)> {
    if w == 0 || h == 0 {
        return Err(imaging::ImagingError::ZeroSize {
            width: w as usize,
            height: h as usize,
        }
        .into());
    }
    Ok((w as usize, h as usize))
}

/// The file's decoder and its size, after the checks `ImageReader::decode`
/// makes before it allocates: the decoded image fits the `image` crate's
/// default allocation limit (512 MiB; a hostile header claiming a huge
/// size is a `Decode` error, not an allocation), and it has pixels.
fn decoder(path: &Path) -> Result<(impl image::ImageDecoder, (usize, usize))> {
    use image::ImageDecoder;
    let decoder = reader(path)?.into_decoder().map_err(decode_error(path))?;
    image::Limits::default()
        .reserve(decoder.total_bytes())
        .map_err(decode_error(path))?;
    let (w, h) = decoder.dimensions();
    Ok((decoder, nonzero(w, h)?))
}

/// Decodes any supported file (PNG, JPEG, BMP, TIFF, PNM, GIF) with the `image` crate.
fn decode(path: &Path) -> Result<image::DynamicImage> {
    let (decoder, _) = decoder(path)?;
    image::DynamicImage::from_decoder(decoder).map_err(decode_error(path))
}

/// Decodes a file to 8-bit RGB into `dst`, resized to the file's size once
/// `check` has accepted that size (the sequence readers reject a frame
/// whose size changed; [`load_rgb_into`] takes any). A file whose pixels
/// are 8-bit RGB already (a colour JPEG, an RGB PNG) is decoded straight
/// into `dst`'s buffer, with no image allocated, cleared and copied; any
/// other is decoded and converted.
pub(crate) fn decode_rgb8_into(
    path: &Path,
    dst: &mut Image<Rgb8>,
    check: impl FnOnce((usize, usize)) -> Result<()>,
) -> Result<()> {
    use image::ImageDecoder;
    let (decoder, (w, h)) = decoder(path)?;
    check((w, h))?;
    dst.ensure_size(w, h)?;
    let out = imaging::pixel::channels_mut(dst.as_mut_slice());
    if decoder.color_type() == image::ColorType::Rgb8 {
        decoder.read_image(out).map_err(decode_error(path))
    } else {
        let img = image::DynamicImage::from_decoder(decoder)
            .map_err(decode_error(path))?
            .into_rgb8();
        out.copy_from_slice(img.as_raw());
        Ok(())
    }
}

/// Width and height of an image file, read from its header only.
///
/// # Errors
/// [`FormatsError::Io`] if the file cannot be opened, [`FormatsError::Decode`]
/// if its header is not understood, [`ImagingError::ZeroSize`](imaging::ImagingError::ZeroSize).
pub fn image_dims(path: impl AsRef<Path>) -> Result<(usize, usize)> {
    let path = path.as_ref();
    let (w, h) = reader(path)?
        .into_dimensions()
        .map_err(decode_error(path))?;
    nonzero(w, h)
}

/// Loads an image file as 8-bit RGB into `dst`, resizing `dst` to the file's
/// size (its allocation is reused when the size is unchanged). Gray input is
/// replicated, alpha dropped, 16-bit input scaled to 8 bits.
///
/// # Errors
/// [`FormatsError::Io`] (missing or unreadable file), [`FormatsError::Decode`]
/// (corrupt, truncated or unsupported content), [`ImagingError::ZeroSize`](imaging::ImagingError::ZeroSize).
pub fn load_rgb_into(path: impl AsRef<Path>, dst: &mut Image<Rgb8>) -> Result<()> {
    decode_rgb8_into(path.as_ref(), dst, |_| Ok(()))
}

/// Loads an image file as 8-bit RGB.
///
/// # Errors
/// As [`load_rgb_into`].
pub fn load_rgb(path: impl AsRef<Path>) -> Result<Image<Rgb8>> {
    let img = decode(path.as_ref())?.into_rgb8();
    Ok(imaging::interop::from_rgb_buffer(&img)?)
}

/// Loads an image file as 8-bit gray. Gray files are taken as they are;
/// colour files are converted with the BT.601 luma weights in OpenCV's
/// fixed-point form of [`imaging::color::rgb_to_gray`] (bit-exact with
/// `cv2.cvtColor(.., COLOR_RGB2GRAY)` of OpenCV 5).
///
/// # Errors
/// As [`load_rgb_into`].
pub fn load_gray(path: impl AsRef<Path>) -> Result<Image<u8>> {
    match decode(path.as_ref())? {
        image::DynamicImage::ImageLuma8(g) => Ok(imaging::interop::from_gray_buffer(&g)?),
        other => {
            let rgb = imaging::interop::from_rgb_buffer(&other.into_rgb8())?;
            let mut gray = Image::zeros_like(rgb.as_ref());
            imaging::color::rgb_to_gray_into(rgb.as_ref(), gray.as_mut())?;
            Ok(gray)
        }
    }
}

/// PNG colour layout of a [`write_png_rows`] call.
#[derive(Debug, Clone, Copy)]
pub(crate) enum PngLayout<'a> {
    Gray8,
    Gray16,
    Rgb8,
    Rgb16,
    /// 8-bit indices with an RGB palette (3 bytes per entry).
    Indexed(&'a [u8]),
}

/// Writes a PNG atomically; `row(y, buf)` appends row `y`'s bytes to `buf`
/// (big-endian for 16-bit layouts).
pub(crate) fn write_png_rows(
    path: &Path,
    width: usize,
    height: usize,
    layout: PngLayout<'_>,
    mut row: impl FnMut(usize, &mut Vec<u8>),
) -> Result<()> {
    let too_large = || imaging::ImagingError::TooLarge { width, height };
    let w = u32::try_from(width).map_err(|_| too_large())?;
    let h = u32::try_from(height).map_err(|_| too_large())?;
    let mut file = AtomicFile::create(path)?;
    let encode_err = |e: png::EncodingError| match e {
        png::EncodingError::IoError(e) => FormatsError::io(path, e),
        other => FormatsError::Encode {
            path: path.to_path_buf(),
            reason: other.to_string(),
        },
    };
    {
        let mut enc = png::Encoder::new(file.writer(), w, h);
        let (color, depth) = match layout {
            PngLayout::Gray8 => (png::ColorType::Grayscale, png::BitDepth::Eight),
            PngLayout::Gray16 => (png::ColorType::Grayscale, png::BitDepth::Sixteen),
            PngLayout::Rgb8 => (png::ColorType::Rgb, png::BitDepth::Eight),
            PngLayout::Rgb16 => (png::ColorType::Rgb, png::BitDepth::Sixteen),
            PngLayout::Indexed(pal) => {
                enc.set_palette(pal.to_vec());
                (png::ColorType::Indexed, png::BitDepth::Eight)
            }
        };
        enc.set_color(color);
        enc.set_depth(depth);
        enc.set_compression(png::Compression::Fast);
        let mut writer = enc.write_header().map_err(encode_err)?;
        let mut stream = writer.stream_writer().map_err(encode_err)?;
        let mut buf = Vec::new();
        for y in 0..height {
            buf.clear();
            row(y, &mut buf);
            stream
                .write_all(&buf)
                .map_err(|e| FormatsError::io(path, e))?;
        }
        stream.finish().map_err(encode_err)?;
    }
    file.commit()
}

/// Saves a gray 8-bit image as PNG, atomically (temporary file + rename).
///
/// # Errors
/// [`FormatsError::Io`] if the folder is missing or not writable,
/// [`ImagingError::TooLarge`](imaging::ImagingError::TooLarge) for sides over `u32::MAX`.
pub fn save_png_gray(path: impl AsRef<Path>, img: ImageRef<'_, u8>) -> Result<()> {
    write_png_rows(
        path.as_ref(),
        img.width(),
        img.height(),
        PngLayout::Gray8,
        |y, b| b.extend_from_slice(img.row(y)),
    )
}

/// Saves a gray 16-bit image as PNG (full 16-bit precision), atomically.
///
/// # Errors
/// As [`save_png_gray`].
pub fn save_png_gray16(path: impl AsRef<Path>, img: ImageRef<'_, u16>) -> Result<()> {
    write_png_rows(
        path.as_ref(),
        img.width(),
        img.height(),
        PngLayout::Gray16,
        |y, b| b.extend(img.row(y).iter().flat_map(|v| v.to_be_bytes())),
    )
}

/// Saves an RGB 8-bit image as PNG, atomically.
///
/// # Errors
/// As [`save_png_gray`].
pub fn save_png_rgb(path: impl AsRef<Path>, img: ImageRef<'_, Rgb8>) -> Result<()> {
    write_png_rows(
        path.as_ref(),
        img.width(),
        img.height(),
        PngLayout::Rgb8,
        |y, b| b.extend_from_slice(channels(img.row(y))),
    )
}

/// Encodes an RGB 8-bit image as baseline JPEG at `quality` (1..=100,
/// libjpeg's scale; CDnet, OTB, MOTChallenge and DAVIS frames are JPEGs)
/// through the `image` crate, into memory, so one encoding can be written
/// to several files.
///
/// # Errors
/// [`FormatsError::InvalidParameter`] for a quality outside 1..=100,
/// [`ImagingError::TooLarge`](imaging::ImagingError::TooLarge) for sides over 65535 (the JPEG limit),
/// [`FormatsError::Encode`] if the encoder fails.
pub fn encode_jpeg_rgb(img: ImageRef<'_, Rgb8>, quality: u8) -> Result<Vec<u8>> {
    if !(1..=100).contains(&quality) {
        return Err(FormatsError::param(
            "quality",
            format!("JPEG quality must be in 1..=100, got {quality}"),
        ));
    }
    let (width, height) = (img.width(), img.height());
    if width > 65535 || height > 65535 {
        return Err(imaging::ImagingError::TooLarge { width, height }.into());
    }
    let mut raw = Vec::with_capacity(width * height * 3);
    for row in img.rows() {
        raw.extend_from_slice(channels(row));
    }
    let mut out = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, quality)
        .encode(
            &raw,
            width as u32,
            height as u32,
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| FormatsError::Encode {
            path: std::path::PathBuf::from("<jpeg>"),
            reason: e.to_string(),
        })?;
    Ok(out)
}

/// Saves an RGB 8-bit image as JPEG at `quality` (see [`encode_jpeg_rgb`]), atomically.
///
/// # Errors
/// As [`encode_jpeg_rgb`] and [`save_png_gray`].
pub fn save_jpeg_rgb(path: impl AsRef<Path>, img: ImageRef<'_, Rgb8>, quality: u8) -> Result<()> {
    let path = path.as_ref();
    let bytes = encode_jpeg_rgb(img, quality).map_err(|e| match e {
        FormatsError::Encode { reason, .. } => FormatsError::Encode {
            path: path.to_path_buf(),
            reason,
        },
        other => other,
    })?;
    crate::atomic::write_atomic_io(path, |w| w.write_all(&bytes))
}

/// Saves a gray 8-bit image as an 8-bit palette BMP with a gray palette (the
/// form of CDnet's `ROI.bmp`), atomically.
///
/// # Errors
/// As [`save_png_gray`]; [`FormatsError::Encode`] if the encoder fails.
pub fn save_bmp_gray(path: impl AsRef<Path>, img: ImageRef<'_, u8>) -> Result<()> {
    let path = path.as_ref();
    let (width, height) = (img.width(), img.height());
    let w = u32::try_from(width).map_err(|_| imaging::ImagingError::TooLarge { width, height })?;
    let h = u32::try_from(height).map_err(|_| imaging::ImagingError::TooLarge { width, height })?;
    let mut raw = Vec::with_capacity(width * height);
    for row in img.rows() {
        raw.extend_from_slice(row);
    }
    let mut file = AtomicFile::create(path)?;
    image::codecs::bmp::BmpEncoder::new(file.writer())
        .encode(&raw, w, h, image::ExtendedColorType::L8)
        .map_err(|e| match e {
            image::ImageError::IoError(e) => FormatsError::io(path, e),
            other => FormatsError::Encode {
                path: path.to_path_buf(),
                reason: other.to_string(),
            },
        })?;
    file.commit()
}

/// A PNG decoded without any transformation by the `png` crate: palette
/// indices stay indices, 16-bit samples stay 16-bit.
#[derive(Debug)]
pub(crate) struct RawPng {
    pub width: usize,
    pub height: usize,
    pub color: png::ColorType,
    pub depth: png::BitDepth,
    /// Row-major samples, one `u16` per channel sample (indices for palettes).
    pub samples: Vec<u16>,
}

/// Decodes a PNG with no transformations, unpacking sub-byte depths.
pub(crate) fn read_png_raw(path: &Path) -> Result<RawPng> {
    let file = std::fs::File::open(path).map_err(|e| FormatsError::io(path, e))?;
    let decode_err = |e: png::DecodingError| match e {
        png::DecodingError::IoError(e) if e.kind() != std::io::ErrorKind::UnexpectedEof => {
            FormatsError::io(path, e)
        }
        other => FormatsError::Decode {
            path: path.to_path_buf(),
            reason: other.to_string(),
        },
    };
    let mut dec = png::Decoder::new(std::io::BufReader::new(file));
    dec.set_transformations(png::Transformations::IDENTITY);
    let mut reader = dec.read_info().map_err(decode_err)?;
    let (color, depth) = reader.output_color_type();
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| FormatsError::Decode {
            path: path.to_path_buf(),
            reason: "image too large".into(),
        })?;
    let mut buf = vec![0u8; size];
    let info = reader.next_frame(&mut buf).map_err(decode_err)?;
    let (width, height) = (info.width as usize, info.height as usize);
    if width == 0 || height == 0 {
        return Err(imaging::ImagingError::ZeroSize { width, height }.into());
    }
    let spp = color.samples();
    let bits = depth as usize;
    let mut samples = Vec::with_capacity(width * height * spp);
    for y in 0..height {
        let line = &buf[y * info.line_size..(y + 1) * info.line_size];
        match bits {
            16 => samples.extend(
                line.chunks_exact(2)
                    .take(width * spp)
                    .map(|c| u16::from_be_bytes([c[0], c[1]])),
            ),
            8 => samples.extend(line[..width * spp].iter().map(|&v| v as u16)),
            _ => {
                let per_byte = 8 / bits;
                let mask = (1u16 << bits) - 1;
                samples.extend((0..width * spp).map(|i| {
                    let byte = line[i / per_byte] as u16;
                    let shift = 8 - bits * (i % per_byte + 1);
                    (byte >> shift) & mask
                }));
            }
        }
    }
    Ok(RawPng {
        width,
        height,
        color,
        depth,
        samples,
    })
}
