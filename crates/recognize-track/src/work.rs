//! Work resolution: the framework can run on frames downscaled by an
//! integer factor `f` and give its id images at the input size.
//!
//! Frames go down bilinearly to `(w / f, h / f)`
//! ([`imaging::resize::resize_bilinear_into`], OpenCV's `INTER_LINEAR`;
//! at `f = 2` the exact 2x2 mean), masks by sampling each block's pixel
//! `(f x + f / 2, f y + f / 2)`, and the id images come back up by nearest
//! neighbour (`x_src = x * w_small / w`). Every module's cost is linear in
//! the pixel count, so `f = 2` is about four times faster; the static
//! recogniser's spots, the flow's patches and the decision's tolerances
//! all work in pixels of the work resolution.
//!
//! [`Variant::Best`](crate::Variant::Best) picks the smallest `f` that
//! brings the frame to at most [`BEST_MAX_WORK_PIXELS`] pixels
//! ([`work_factor`]): `f = 2` on DAVIS's 854x480 (427x240) and on 512x512
//! (256x256), `f = 1` on the synthetic battery's 160x120. Those are the
//! resolutions its scores in the crate docs were measured at.

use crate::error::{Result, param};
use imaging::resize::resize_bilinear_into;
use imaging::{Image, ImageMut, ImageRef, Rgb8};

/// The work-pixel budget of [`Variant::Best`](crate::Variant::Best):
/// `2^17` = 131072, which puts 854x480 and 512x512 frames at factor 2,
/// 1280x720 at 3 (426x240) and 1920x1080 at 4 (480x270).
pub const BEST_MAX_WORK_PIXELS: usize = 1 << 17;

/// The smallest integer factor `f >= 1` with `(w / f) * (h / f) <=
/// max_pixels`, never so large that a side becomes 0.
///
/// # Example
/// ```
/// use recognize_track::work::{work_factor, BEST_MAX_WORK_PIXELS};
/// assert_eq!(work_factor(854, 480, BEST_MAX_WORK_PIXELS), 2);
/// assert_eq!(work_factor(160, 120, BEST_MAX_WORK_PIXELS), 1);
/// assert_eq!(work_factor(1920, 1080, BEST_MAX_WORK_PIXELS), 4);
/// ```
pub fn work_factor(w: usize, h: usize, max_pixels: usize) -> usize {
    let limit = w.min(h).max(1);
    (1..=limit)
        .find(|&f| (w / f) * (h / f) <= max_pixels)
        .unwrap_or(limit)
}

/// The work size of a `(w, h)` frame at `factor`.
///
/// # Errors
/// [`crate::RecognizeTrackError::InvalidParameter`] for a factor of 0 or
/// one that leaves a side of 0 pixels.
pub fn work_dims((w, h): (usize, usize), factor: usize) -> Result<(usize, usize)> {
    if factor == 0 {
        return Err(param("work factor", "must be at least 1"));
    }
    if w / factor == 0 || h / factor == 0 {
        return Err(param(
            "work factor",
            format!("{factor} leaves no pixel of a {w}x{h} frame"),
        ));
    }
    Ok((w / factor, h / factor))
}

/// Downscales a frame by `factor` into `dst` (resized to the work size).
///
/// # Errors
/// As [`work_dims`].
pub fn downscale_frame_into(
    src: ImageRef<'_, Rgb8>,
    factor: usize,
    dst: &mut Image<Rgb8>,
) -> Result<()> {
    let (w, h) = work_dims(src.dims(), factor)?;
    dst.ensure_size(w, h)?;
    resize_bilinear_into(src, dst.as_mut())?;
    Ok(())
}

/// Downscales an id mask by `factor` into `dst`: pixel `(x, y)` takes the
/// id at `(f x + f / 2, f y + f / 2)` (clamped), so ids are never mixed.
///
/// # Errors
/// As [`work_dims`].
pub fn downscale_ids_into(
    src: ImageRef<'_, u16>,
    factor: usize,
    dst: &mut Image<u16>,
) -> Result<()> {
    let (sw, sh) = src.dims();
    let (w, h) = work_dims((sw, sh), factor)?;
    dst.ensure_size(w, h)?;
    for y in 0..h {
        let row = src.row((factor * y + factor / 2).min(sh - 1));
        for (x, o) in dst.row_mut(y).iter_mut().enumerate() {
            *o = row[(factor * x + factor / 2).min(sw - 1)];
        }
    }
    Ok(())
}

/// Upscales an id image into `dst` (any size) by nearest neighbour:
/// `dst(x, y) = src(x * sw / dw, y * sh / dh)`.
pub fn upscale_ids_into(src: ImageRef<'_, u16>, mut dst: ImageMut<'_, u16>) {
    let (sw, sh) = src.dims();
    let (dw, dh) = dst.dims();
    for y in 0..dh {
        let row = src.row((y * sh / dh).min(sh - 1));
        for (x, o) in dst.row_mut(y).iter_mut().enumerate() {
            *o = row[(x * sw / dw).min(sw - 1)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factor_meets_the_budget_and_is_smallest() {
        for (w, h) in [
            (854, 480),
            (512, 512),
            (1280, 720),
            (1920, 1080),
            (160, 120),
        ] {
            let f = work_factor(w, h, BEST_MAX_WORK_PIXELS);
            assert!((w / f) * (h / f) <= BEST_MAX_WORK_PIXELS, "{w}x{h}");
            if f > 1 {
                let g = f - 1;
                assert!((w / g) * (h / g) > BEST_MAX_WORK_PIXELS, "{w}x{h}");
            }
        }
        assert_eq!(work_factor(1280, 720, BEST_MAX_WORK_PIXELS), 3);
        // A budget under one pixel per side stops at the smaller side.
        assert_eq!(work_factor(5, 3, 0), 3);
    }

    #[test]
    fn ids_round_trip_through_the_work_size() {
        // Blocks of 2x2 with one id each survive a down-up round trip.
        let m = Image::<u16>::from_fn(8, 6, |x, y| ((x / 2) + 4 * (y / 2)) as u16).unwrap();
        let mut small = Image::new(1, 1).unwrap();
        downscale_ids_into(m.as_ref(), 2, &mut small).unwrap();
        assert_eq!(small.dims(), (4, 3));
        assert_eq!(small.get(3, 2), 3 + 8);
        let mut back = Image::new(8, 6).unwrap();
        upscale_ids_into(small.as_ref(), back.as_mut());
        assert_eq!(back.as_slice(), m.as_slice());
    }

    #[test]
    fn bad_factors_are_errors() {
        assert!(work_dims((10, 10), 0).is_err());
        assert!(work_dims((10, 3), 4).is_err());
        let f = Image::<Rgb8>::filled(6, 4, [9, 9, 9]).unwrap();
        let mut d = Image::new(1, 1).unwrap();
        downscale_frame_into(f.as_ref(), 2, &mut d).unwrap();
        assert_eq!((d.dims(), d.get(1, 1)), ((3, 2), [9, 9, 9]));
    }
}
