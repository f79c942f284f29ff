//! Flow colour coding with the Middlebury colour wheel (Baker, Scharstein,
//! Lewis, Roth, Black and Szeliski, "A database and evaluation methodology
//! for optical flow", IJCV 2011; reference `colorcode.cpp`): hue encodes the
//! flow direction, saturation its magnitude relative to a maximum.

use crate::error::{ImagingError, Result};
use crate::flow_field::is_unknown;
use crate::image::{Image, ImageMut, ImageRef};
use crate::pixel::{FlowVec, Rgb8};
use rayon::prelude::*;

/// Segment lengths of the wheel: red-yellow, yellow-green, green-cyan,
/// cyan-blue, blue-magenta, magenta-red (Baker et al.'s choice, which makes
/// perceptually similar steps).
const SEGMENTS: [usize; 6] = [15, 6, 4, 11, 13, 6];
/// Number of wheel colours (55).
pub const WHEEL_LEN: usize = 55;

/// The 55 RGB colours of the Middlebury wheel, built as `makecolorwheel()`
/// (integer arithmetic): red to yellow in 15 steps, yellow to green in 6, ...
pub fn color_wheel() -> [Rgb8; WHEEL_LEN] {
    let mut w = [[0u8; 3]; WHEEL_LEN];
    let mut k = 0;
    let ramp = |i: usize, n: usize| (255 * i / n) as u8;
    for i in 0..SEGMENTS[0] {
        w[k] = [255, ramp(i, SEGMENTS[0]), 0];
        k += 1;
    }
    for i in 0..SEGMENTS[1] {
        w[k] = [255 - ramp(i, SEGMENTS[1]), 255, 0];
        k += 1;
    }
    for i in 0..SEGMENTS[2] {
        w[k] = [0, 255, ramp(i, SEGMENTS[2])];
        k += 1;
    }
    for i in 0..SEGMENTS[3] {
        w[k] = [0, 255 - ramp(i, SEGMENTS[3]), 255];
        k += 1;
    }
    for i in 0..SEGMENTS[4] {
        w[k] = [ramp(i, SEGMENTS[4]), 0, 255];
        k += 1;
    }
    for i in 0..SEGMENTS[5] {
        w[k] = [255, 0, 255 - ramp(i, SEGMENTS[5])];
        k += 1;
    }
    w
}

/// Colour of one normalised flow vector `(fx, fy)` (`computeColor`):
/// angle `atan2(-fy, -fx) / pi` picks a position on the wheel (linear
/// interpolation between neighbours), radius `rad <= 1` blends from white
/// (`col = 1 - rad (1 - col)`), `rad > 1` is darkened to 75 %.
#[inline]
pub fn flow_vector_color(wheel: &[Rgb8; WHEEL_LEN], fx: f32, fy: f32) -> Rgb8 {
    let rad = (fx * fx + fy * fy).sqrt();
    let a = ((-fy).atan2(-fx) as f64 / std::f64::consts::PI) as f32;
    let fk = ((a as f64 + 1.0) / 2.0 * (WHEEL_LEN - 1) as f64) as f32;
    let k0 = (fk as usize).min(WHEEL_LEN - 1);
    let k1 = (k0 + 1) % WHEEL_LEN;
    let f = fk - k0 as f32;
    let mut out = [0u8; 3];
    for (b, o) in out.iter_mut().enumerate() {
        let col0 = (wheel[k0][b] as f64 / 255.0) as f32;
        let col1 = (wheel[k1][b] as f64 / 255.0) as f32;
        let mut col = (1.0 - f) * col0 + f * col1;
        if rad <= 1.0 {
            col = 1.0 - rad * (1.0 - col);
        } else {
            col = (col as f64 * 0.75) as f32;
        }
        *o = (255.0 * col as f64) as u8;
    }
    out
}

/// Largest flow magnitude over known pixels (0 if none).
pub fn max_flow_magnitude(flow: ImageRef<'_, FlowVec>) -> f32 {
    flow.rows()
        .flat_map(|r| r.iter())
        .filter(|f| !is_unknown(**f))
        .map(|f| (f[0] * f[0] + f[1] * f[1]).sqrt())
        .fold(0.0, f32::max)
}

/// Middlebury colour coding of a flow field into `dst` (`MotionToColor`):
/// each known vector is divided by `max_magnitude` (or, when `None`, by the
/// largest magnitude over known pixels; 1 if that is 0) and coloured by
/// [`flow_vector_color`]; unknown pixels ([`is_unknown`]) are black.
/// Pure rightward flow is red, downward yellow-orange, leftward cyan-blue,
/// upward violet. Output has the size of `flow`.
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `dst` differs in size,
/// [`ImagingError::InvalidParameter`] if `max_magnitude` is not finite and > 0.
pub fn flow_to_color_into(
    flow: ImageRef<'_, FlowVec>,
    max_magnitude: Option<f32>,
    mut dst: ImageMut<'_, Rgb8>,
) -> Result<()> {
    dst.expect_dims(flow.dims(), "dst")?;
    let maxrad = match max_magnitude {
        Some(m) if !(m > 0.0 && m.is_finite()) => {
            return Err(ImagingError::param(
                "max_magnitude",
                "must be finite and > 0",
            ));
        }
        Some(m) => m,
        None => {
            let m = max_flow_magnitude(flow);
            if m > 0.0 { m } else { 1.0 }
        }
    };
    let wheel = color_wheel();
    dst.par_rows_mut().for_each(|(y, d)| {
        for (d, &f) in d.iter_mut().zip(flow.row(y)) {
            *d = if is_unknown(f) {
                [0, 0, 0]
            } else {
                flow_vector_color(&wheel, f[0] / maxrad, f[1] / maxrad)
            };
        }
    });
    Ok(())
}

/// Allocating [`flow_to_color_into`].
///
/// # Example
/// ```
/// use imaging::{Image, flow_color::flow_to_color};
/// let flow = Image::from_vec(2, 1, vec![[1.0f32, 0.0], [0.0, 0.0]])?;
/// let c = flow_to_color(flow.as_ref(), None)?;
/// assert_eq!(c.as_slice(), &[[255, 0, 0], [255, 255, 255]]); // right = red, zero = white
/// # Ok::<(), imaging::ImagingError>(())
/// ```
///
/// # Errors
/// As [`flow_to_color_into`].
pub fn flow_to_color(
    flow: ImageRef<'_, FlowVec>,
    max_magnitude: Option<f32>,
) -> Result<Image<Rgb8>> {
    let mut dst = Image::zeros_like(flow);
    flow_to_color_into(flow, max_magnitude, dst.as_mut())?;
    Ok(dst)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wheel_entries_by_hand() {
        let w = color_wheel();
        assert_eq!(w[0], [255, 0, 0]);
        assert_eq!(w[14], [255, 238, 0]); // 255 * 14 / 15 = 238
        assert_eq!(w[15], [255, 255, 0]);
        assert_eq!(w[21], [0, 255, 0]);
        assert_eq!(w[25], [0, 255, 255]);
        assert_eq!(w[27], [0, 209, 255]); // 255 - 255 * 2 / 11 = 255 - 46
        assert_eq!(w[36], [0, 0, 255]);
        assert_eq!(w[49], [255, 0, 255]);
        assert_eq!(w[54], [255, 0, 43]); // 255 - 255 * 5 / 6 = 255 - 212
    }

    fn near(a: Rgb8, b: Rgb8) -> bool {
        a.iter()
            .zip(&b)
            .all(|(&x, &y)| (x as i32 - y as i32).abs() <= 1)
    }

    #[test]
    fn directions_follow_the_reference_wheel() {
        let w = color_wheel();
        // right: atan2(-0, -1) / pi = -1 -> fk = 0 -> wheel[0], red.
        assert_eq!(flow_vector_color(&w, 1.0, 0.0), [255, 0, 0]);
        // left: atan2(-0, 1) = -0 -> fk = 27 -> wheel[27].
        assert!(near(flow_vector_color(&w, -1.0, 0.0), [0, 209, 255]));
        // down (fy = 1): a = -1/2 -> fk = 13.5: halfway wheel[13] (255,221,0) and wheel[14] (255,238,0).
        assert!(near(flow_vector_color(&w, 0.0, 1.0), [255, 229, 0]));
        // up: a = 1/2 -> fk = 40.5: halfway wheel[40] (78,0,255) and wheel[41] (98,0,255).
        assert!(near(flow_vector_color(&w, 0.0, -1.0), [88, 0, 255]));
        // half magnitude right: 1 - 0.5 (1 - c) -> (255, 127.5, 127.5) truncated.
        assert!(near(flow_vector_color(&w, 0.5, 0.0), [255, 127, 127]));
        // beyond the maximum: 0.75 * 255 = 191.25.
        assert_eq!(flow_vector_color(&w, 2.0, 0.0), [191, 0, 0]);
    }

    #[test]
    fn unknown_is_black_and_max_is_over_known_pixels() {
        let flow = Image::from_vec(3, 1, vec![[2.0f32, 0.0], [1e10, 0.0], [1.0, 0.0]]).unwrap();
        let c = flow_to_color(flow.as_ref(), None).unwrap();
        assert_eq!(c.get(0, 0), [255, 0, 0]);
        assert_eq!(c.get(1, 0), [0, 0, 0]);
        assert!(near(c.get(2, 0), [255, 127, 127]));
        let c = flow_to_color(flow.as_ref(), Some(1.0)).unwrap();
        assert_eq!(c.get(0, 0), [191, 0, 0]);
        assert!(matches!(
            flow_to_color(flow.as_ref(), Some(0.0)),
            Err(ImagingError::InvalidParameter {
                name: "max_magnitude",
                ..
            })
        ));
        let nan = Image::from_vec(1, 1, vec![[f32::NAN, 0.0]]).unwrap();
        assert_eq!(
            flow_to_color(nan.as_ref(), None).unwrap().get(0, 0),
            [0, 0, 0]
        );
    }
}
