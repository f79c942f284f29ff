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
use imaging::{FlowVec, ImageRef};

/// `dst(P) = src(P + u(P))` per plane, bilinear; an origin outside the
/// image gives the background one-hot (last plane 1, objects 0: what was
/// outside the view holds no object). A bilinear mix of per-pixel
/// distributions is a distribution, so the planes still sum to 1.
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
/// let mut out = Planes::<f32>::new(4, 1, 2)?;
/// warp_probabilities(&p, back.as_ref(), &mut out)?;
/// assert_eq!(out.plane(0), &[0.0, 0.0, 1.0, 0.0]);
/// assert_eq!(out.get(1, 0, 0), 1.0); // came from outside: background
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn warp_probabilities(
    src: &Planes<f32>,
    flow_back: ImageRef<'_, FlowVec>,
    dst: &mut Planes<f32>,
) -> Result<()> {
    dst.expect_shape(src.dims(), src.count(), "compensated probability planes")?;
    check_flow(src.dims(), flow_back)?;
    let (w, h) = src.dims();
    let area = src.area();
    let k = src.count();
    let s = src.as_slice();
    let d = dst.as_mut_slice();
    let (wf, hf) = (w as f32 - 1.0, h as f32 - 1.0);
    for y in 0..h {
        let fr = flow_back.row(y);
        for (x, &[u, v]) in fr.iter().enumerate() {
            let i = y * w + x;
            let (ox, oy) = (x as f32 + u, y as f32 + v);
            // Half a pixel of slack at the border: clamp, as the flow itself
            // is only that precise there.
            if !(ox > -0.5 && oy > -0.5 && ox < wf + 0.5 && oy < hf + 0.5) {
                for c in 0..k - 1 {
                    d[c * area + i] = 0.0;
                }
                d[(k - 1) * area + i] = 1.0;
                continue;
            }
            let (ox, oy) = (ox.clamp(0.0, wf), oy.clamp(0.0, hf));
            let (x0, y0) = (ox.floor() as usize, oy.floor() as usize);
            let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
            let (fx, fy) = (ox - x0 as f32, oy - y0 as f32);
            let (a, b) = (y0 * w, y1 * w);
            for c in 0..k {
                let pl = &s[c * area..(c + 1) * area];
                let top = pl[a + x0] + fx * (pl[a + x1] - pl[a + x0]);
                let bot = pl[b + x0] + fx * (pl[b + x1] - pl[b + x0]);
                d[c * area + i] = top + fy * (bot - top);
            }
        }
    }
    Ok(())
}

/// `dst(P) = src(round(P + u(P)))` per plane (tracking images are 0/1);
/// 0 where the origin is outside the image.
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
/// let mut out = Planes::<u8>::new(4, 1, 1)?;
/// warp_tracks(&t, back.as_ref(), &mut out)?;
/// assert_eq!(out.plane(0), &[0, 0, 1, 1]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn warp_tracks(
    src: &Planes<u8>,
    flow_back: ImageRef<'_, FlowVec>,
    dst: &mut Planes<u8>,
) -> Result<()> {
    dst.expect_shape(src.dims(), src.count(), "compensated tracking planes")?;
    check_flow(src.dims(), flow_back)?;
    let (w, h) = src.dims();
    let area = src.area();
    let s = src.as_slice();
    let d = dst.as_mut_slice();
    for y in 0..h {
        for (x, &[u, v]) in flow_back.row(y).iter().enumerate() {
            let i = y * w + x;
            let (ox, oy) = ((x as f32 + u).round(), (y as f32 + v).round());
            let inside = ox >= 0.0 && oy >= 0.0 && ox < w as f32 && oy < h as f32;
            let o = if inside {
                oy as usize * w + ox as usize
            } else {
                usize::MAX
            };
            for c in 0..src.count() {
                d[c * area + i] = if inside { s[c * area + o] } else { 0 };
            }
        }
    }
    Ok(())
}

fn check_flow(dims: (usize, usize), flow: ImageRef<'_, FlowVec>) -> Result<()> {
    if flow.dims() != dims {
        return Err(crate::RecognizeTrackError::SizeMismatch {
            what: "backward flow",
            expected: dims,
            actual: flow.dims(),
        });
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
        let back = Image::<FlowVec>::filled(3, 2, [-0.5, 0.0]).unwrap();
        let mut out = Planes::<f32>::new(3, 2, 2).unwrap();
        warp_probabilities(&p, back.as_ref(), &mut out).unwrap();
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
        let back = Image::<FlowVec>::filled(2, 2, [0.0, 0.0]).unwrap();
        assert!(matches!(
            warp_tracks(&p, back.as_ref(), &mut out),
            Err(crate::RecognizeTrackError::SizeMismatch { .. })
        ));
    }
}
