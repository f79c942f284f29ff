//! Motion compensation of the dynamic recognition's memory (ours, within
//! eq 7): the previous probabilities `p^{t-1}` and tracking images
//! `T^{t-1}` are carried along the backward dense flow before the update,
//! so eq 7 combines this frame's static recognition at `P` with the memory
//! of the point `P + u(P)` of frame `t-1` that moved to `P`, not with the
//! memory of whatever stood at `P` before. The thesis's eq 7 assumes the
//! objects move little between frames (its alpha discussion); with the
//! memory compensated the assumption is only needed of the flow's error.

use crate::error::Result;
use crate::planes::Planes;
use imaging::sample::{Channel, Interpolation};
use imaging::warp::{WarpBorder, remap_xy_into};
use imaging::{ImageMut, ImageRef, Pixel};

/// `dst(P) = src(P + u(P))` per plane, bilinear, where `positions` holds
/// `P + u(P)` for the backward flow `u` (`flow::field::flow_positions_into`,
/// built once for both warps). Outside the image the planes read the
/// background one-hot (last plane 1, objects 0: what was outside the view
/// holds no object), so a position near the edge blends with it. A
/// bilinear mix of per-pixel distributions is a distribution, so the
/// planes still sum to 1.
///
/// # Errors
/// [`crate::RecognizeTrackError::SizeMismatch`] when the shapes disagree.
///
/// # Example
/// ```
/// use recognize_track::{Planes, compensate::warp_probabilities};
/// use imaging::Image;
/// // One object at x = 1 of a 4 x 1 image; everything moved right by 1.
/// let mut p = Planes::<f32>::new(4, 1, 2)?;
/// p.plane_mut(0).copy_from_slice(&[0.0, 1.0, 0.0, 0.0]);
/// p.plane_mut(1).copy_from_slice(&[1.0, 0.0, 1.0, 1.0]);
/// let back = Image::<[f32; 2]>::filled(4, 1, [-1.0, 0.0])?;
/// let mut at = Image::new(1, 1)?;
/// flow::field::flow_positions_into(back.as_ref(), &mut at)?;
/// let mut out = Planes::<f32>::new(4, 1, 2)?;
/// warp_probabilities(&p, at.as_ref(), &mut out)?;
/// assert_eq!(out.plane(0), &[0.0, 0.0, 1.0, 0.0]);
/// assert_eq!(out.get(1, 0, 0), 1.0); // came from outside: background
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn warp_probabilities(
    src: &Planes<f32>,
    positions: ImageRef<'_, [f32; 2]>,
    dst: &mut Planes<f32>,
) -> Result<()> {
    let k = src.count();
    warp_planes(src, positions, dst, Interpolation::Bilinear, |c| {
        if c + 1 == k { 1.0 } else { 0.0 }
    })
}

/// `dst(P) = src(P + u(P))` per plane, nearest (tracking images are 0/1),
/// 0 where the position is outside the image; `positions` as for
/// [`warp_probabilities`].
///
/// # Errors
/// [`crate::RecognizeTrackError::SizeMismatch`] when the shapes disagree.
///
/// # Example
/// ```
/// use recognize_track::{Planes, compensate::warp_tracks};
/// use imaging::Image;
/// let mut t = Planes::<u8>::new(4, 1, 1)?;
/// t.plane_mut(0).copy_from_slice(&[1, 1, 0, 0]);
/// let back = Image::<[f32; 2]>::filled(4, 1, [-2.0, 0.0])?;
/// let mut at = Image::new(1, 1)?;
/// flow::field::flow_positions_into(back.as_ref(), &mut at)?;
/// let mut out = Planes::<u8>::new(4, 1, 1)?;
/// warp_tracks(&t, at.as_ref(), &mut out)?;
/// assert_eq!(out.plane(0), &[0, 0, 1, 1]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn warp_tracks(
    src: &Planes<u8>,
    positions: ImageRef<'_, [f32; 2]>,
    dst: &mut Planes<u8>,
) -> Result<()> {
    warp_planes(src, positions, dst, Interpolation::Nearest, |_| 0)
}

/// Each plane of `src` remapped to `positions` (`imaging::warp`'s remap,
/// rows in parallel), plane `c` reading `outside(c)` beyond the image.
fn warp_planes<T: Pixel<Channel = T> + Channel>(
    src: &Planes<T>,
    positions: ImageRef<'_, [f32; 2]>,
    dst: &mut Planes<T>,
    interp: Interpolation,
    outside: impl Fn(usize) -> T,
) -> Result<()> {
    dst.expect_shape(src.dims(), src.count(), "compensated planes")?;
    if positions.dims() != src.dims() {
        return Err(crate::RecognizeTrackError::SizeMismatch {
            what: "backward flow positions",
            expected: src.dims(),
            actual: positions.dims(),
        });
    }
    let (w, h) = src.dims();
    for c in 0..src.count() {
        remap_xy_into(
            ImageRef::from_slice(src.plane(c), w, h, w)?,
            ImageMut::from_slice(dst.plane_mut(c), w, h, w)?,
            positions,
            interp,
            WarpBorder::Constant(outside(c)),
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use imaging::Image;

    #[test]
    fn half_pixel_shift_mixes_neighbours_and_keeps_distributions() {
        // Object probability ramps 0, 1, 0.5 along x; moved right by half a pixel.
        let mut p = Planes::<f32>::new(3, 2, 2).unwrap();
        for y in 0..2 {
            p.plane_mut(0)[y * 3..y * 3 + 3].copy_from_slice(&[0.0, 1.0, 0.5]);
            p.plane_mut(1)[y * 3..y * 3 + 3].copy_from_slice(&[1.0, 0.0, 0.5]);
        }
        let back = Image::<[f32; 2]>::filled(3, 2, [-0.5, 0.0]).unwrap();
        let mut at = Image::new(1, 1).unwrap();
        flow::field::flow_positions_into(back.as_ref(), &mut at).unwrap();
        let mut out = Planes::<f32>::new(3, 2, 2).unwrap();
        warp_probabilities(&p, at.as_ref(), &mut out).unwrap();
        // Pixel 1 sees the midpoint of pixels 0 and 1; pixel 2 that of 1 and 2.
        assert!((out.get(0, 1, 1) - 0.5).abs() < 1e-6);
        assert!((out.get(0, 2, 0) - 0.75).abs() < 1e-6);
        for i in 0..6 {
            let s = out.as_slice()[i] + out.as_slice()[6 + i];
            assert!((s - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn wrong_flow_size_is_an_error() {
        let p = Planes::<u8>::new(3, 2, 1).unwrap();
        let mut out = Planes::<u8>::new(3, 2, 1).unwrap();
        let back = Image::<[f32; 2]>::filled(2, 2, [0.0, 0.0]).unwrap();
        assert!(matches!(
            warp_tracks(&p, back.as_ref(), &mut out),
            Err(crate::RecognizeTrackError::SizeMismatch { .. })
        ));
    }
}
