//! Operations on flow fields: warping an image by a flow and the
//! forward-backward consistency check that marks occlusions. Colour coding
//! is `imaging::flow_color` (Middlebury's wheel) and `.flo` I/O is
//! `formats::flo`; neither is repeated here.

use crate::error::FlowError;
use imaging::flow_field::is_unknown;
use imaging::sample::{Channel, Interpolation};
use imaging::warp::{WarpBorder, remap_xy_into};
use imaging::{FlowVec, Image, ImageMut, ImageRef, Pixel};

/// Backward warp: `dst(x, y) = src(x + u(x, y), y + v(x, y))`, bilinear,
/// with `border` outside `src`. With the flow from frame 1 to frame 2 and
/// `src` = frame 2, `dst` is frame 2 brought back onto frame 1 (what the
/// variational methods linearise about). `map` is a caller-kept buffer of
/// positions (resized as needed), so a sequence allocates nothing.
///
/// # Errors
/// [`FlowError::Imaging`] when `flow` and `dst` differ in size.
///
/// # Example
/// ```
/// use imaging::{Image, warp::WarpBorder};
/// let src = Image::<f32>::from_fn(4, 1, |x, _| x as f32 * 10.0)?;
/// let f = Image::<[f32; 2]>::filled(4, 1, [0.5, 0.0])?;
/// let mut dst = Image::<f32>::new(4, 1)?;
/// let mut map = Image::new(1, 1)?;
/// flow::field::warp_by_flow_into(src.as_ref(), f.as_ref(), dst.as_mut(), &mut map, WarpBorder::Replicate)?;
/// assert_eq!(dst.row(0), &[5.0, 15.0, 25.0, 30.0]);
/// # Ok::<(), flow::FlowError>(())
/// ```
pub fn warp_by_flow_into<P: Pixel>(
    src: ImageRef<'_, P>,
    flow: ImageRef<'_, FlowVec>,
    dst: ImageMut<'_, P>,
    map: &mut Image<[f32; 2]>,
    border: WarpBorder<P>,
) -> Result<(), FlowError>
where
    P::Channel: Channel,
{
    dst.expect_dims(flow.dims(), "warp output")?;
    flow_positions_into(flow, map)?;
    remap_xy_into(src, dst, map.as_ref(), Interpolation::Bilinear, border)?;
    Ok(())
}

/// The positions `(x + u(x, y), y + v(x, y))` a flow points to, into `map`
/// (resized as needed): the map [`warp_by_flow_into`] remaps with, for
/// callers that warp several images by one flow
/// (`imaging::warp::remap_xy_into` with this map, once per image).
///
/// # Errors
/// [`FlowError::Imaging`] if `map` cannot take the flow's size.
///
/// # Example
/// ```
/// use imaging::Image;
/// let f = Image::<[f32; 2]>::filled(3, 1, [0.5, -1.0])?;
/// let mut map = Image::new(1, 1)?;
/// flow::field::flow_positions_into(f.as_ref(), &mut map)?;
/// assert_eq!(map.row(0), &[[0.5, -1.0], [1.5, -1.0], [2.5, -1.0]]);
/// # Ok::<(), flow::FlowError>(())
/// ```
pub fn flow_positions_into(
    flow: ImageRef<'_, FlowVec>,
    map: &mut Image<[f32; 2]>,
) -> Result<(), FlowError> {
    let (w, h) = flow.dims();
    map.ensure_size(w, h)?;
    for y in 0..h {
        for (x, (m, f)) in map.row_mut(y).iter_mut().zip(flow.row(y)).enumerate() {
            *m = [x as f32 + f[0], y as f32 + f[1]];
        }
    }
    Ok(())
}

/// Parameters of [`forward_backward_check`]: a pixel is consistent when
/// `|f(x) + b(x + f(x))|^2 <= alpha (|f(x)|^2 + |b(x + f(x))|^2) + beta`
/// (Sundaram, Brox and Keutzer, "Dense point trajectories by GPU-accelerated
/// large displacement optical flow", ECCV 2010, whose 0.01 and 0.5 are the
/// defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct ConsistencyParams {
    /// Relative tolerance.
    pub alpha: f32,
    /// Absolute tolerance (px^2).
    pub beta: f32,
}

impl Default for ConsistencyParams {
    fn default() -> Self {
        ConsistencyParams {
            alpha: 0.01,
            beta: 0.5,
        }
    }
}

/// Forward-backward consistency: writes 255 into `mask` where the forward
/// flow `fwd` (frame 1 to 2) and the backward flow `bwd` (2 to 1), sampled
/// bilinearly at `x + fwd(x)`, cancel within [`ConsistencyParams`], and 0
/// (occluded or wrong) elsewhere, including where `x + fwd(x)` leaves the
/// image or either vector is unknown. Returns the number of consistent pixels.
///
/// # Errors
/// [`FlowError::Imaging`] when the sizes differ.
///
/// # Example
/// ```
/// use imaging::Image;
/// let f = Image::<[f32; 2]>::filled(8, 8, [1.0, 0.0])?;
/// let b = Image::<[f32; 2]>::filled(8, 8, [-1.0, 0.0])?;
/// let mut m = Image::<u8>::new(8, 8)?;
/// let n = flow::field::forward_backward_check(f.as_ref(), b.as_ref(), m.as_mut(), &Default::default())?;
/// assert_eq!(n, 56); // the last column maps outside the image
/// assert_eq!(m.get(7, 0), 0);
/// # Ok::<(), flow::FlowError>(())
/// ```
pub fn forward_backward_check(
    fwd: ImageRef<'_, FlowVec>,
    bwd: ImageRef<'_, FlowVec>,
    mut mask: ImageMut<'_, u8>,
    params: &ConsistencyParams,
) -> Result<usize, FlowError> {
    bwd.expect_dims(fwd.dims(), "backward flow")?;
    mask.expect_dims(fwd.dims(), "consistency mask")?;
    let (w, h) = fwd.dims();
    let mut n = 0;
    for y in 0..h {
        for (x, (m, &f)) in mask.row_mut(y).iter_mut().zip(fwd.row(y)).enumerate() {
            *m = 0;
            if is_unknown(f) {
                continue;
            }
            let (px, py) = (x as f32 + f[0], y as f32 + f[1]);
            if !(px >= 0.0 && py >= 0.0 && px <= (w - 1) as f32 && py <= (h - 1) as f32) {
                continue;
            }
            let (x0, y0) = (px.floor() as usize, py.floor() as usize);
            let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
            let (ax, ay) = (px - x0 as f32, py - y0 as f32);
            let taps = [
                bwd.get(x0, y0),
                bwd.get(x1, y0),
                bwd.get(x0, y1),
                bwd.get(x1, y1),
            ];
            if taps.iter().any(|t| is_unknown(*t)) {
                continue;
            }
            let wts = [
                (1.0 - ax) * (1.0 - ay),
                ax * (1.0 - ay),
                (1.0 - ax) * ay,
                ax * ay,
            ];
            let mut b = [0f32; 2];
            for (t, wt) in taps.iter().zip(wts) {
                b[0] += wt * t[0];
                b[1] += wt * t[1];
            }
            let d = (f[0] + b[0]).powi(2) + (f[1] + b[1]).powi(2);
            let s = f[0] * f[0] + f[1] * f[1] + b[0] * b[0] + b[1] * b[1];
            if d <= params.alpha * s + params.beta {
                *m = 255;
                n += 1;
            }
        }
    }
    Ok(n)
}
