//! Lines (Bresenham), polylines, arrows and markers.

use super::{PointI, fill_rect_i, hspan, stroke, vspan};
use crate::image::ImageMut;
use crate::pixel::Pixel;

/// `floor(a / b)` for `b > 0`.
#[inline]
fn floor_div(a: i128, b: i128) -> i128 {
    a.div_euclid(b)
}

/// Draws the segment `p0`-`p1` with Bresenham's rule: along the major axis
/// every integer position gets the pixel nearest the ideal line (ties
/// toward the larger minor coordinate), so the pixels do not depend on the
/// endpoint order. A thickness `t > 1` widens each pixel into a span of `t`
/// pixels across the major axis (offsets `-(t-1)/2 ..= t/2`). Clipped to
/// the image; the work is bounded by the image width or height whatever the
/// coordinates (endpoints beyond +-2^31 are first clipped to that square
/// and rounded). A zero-length segment paints a `t x t` square.
///
/// # Example
/// ```
/// use imaging::{Image, draw::draw_line};
/// let mut img = Image::<u8>::new(5, 3)?;
/// draw_line(img.as_mut(), (0, 0), (4, 2), 1, 1);
/// assert_eq!(img.as_slice(), &[1, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 0, 1, 1]);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn draw_line<P: Pixel>(
    mut img: ImageMut<'_, P>,
    p0: PointI,
    p1: PointI,
    color: P,
    thickness: u32,
) {
    line_i(&mut img, p0, p1, color, thickness);
}

/// Coordinates beyond this magnitude are first clipped to the square
/// `[-FAR, FAR]^2` (in f64, endpoints rounded), which keeps the exact
/// integer arithmetic below from overflowing.
const FAR: i64 = 1 << 31;

/// Liang-Barsky clip of a segment to `[-FAR, FAR]^2`; `None` if it misses.
fn clip_far(p0: PointI, p1: PointI) -> Option<(PointI, PointI)> {
    let (x0, y0) = (p0.0 as f64, p0.1 as f64);
    let (dx, dy) = (p1.0 as f64 - x0, p1.1 as f64 - y0);
    let far = FAR as f64;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, x0 + far),
        (dx, far - x0),
        (-dy, y0 + far),
        (dy, far - y0),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| ((x0 + t * dx).round() as i64, (y0 + t * dy).round() as i64);
    Some((at(t0), at(t1)))
}

pub(crate) fn line_i<P: Pixel>(
    img: &mut ImageMut<'_, P>,
    p0: PointI,
    p1: PointI,
    c: P,
    thickness: u32,
) {
    let (lo, hi) = stroke(thickness);
    let (p0, p1) = if [p0.0, p0.1, p1.0, p1.1]
        .iter()
        .any(|v| v.unsigned_abs() > FAR as u64)
    {
        match clip_far(p0, p1) {
            Some(s) => s,
            None => return,
        }
    } else {
        (p0, p1)
    };
    let (mut x0, mut y0, mut x1, mut y1) = (p0.0 as i128, p0.1 as i128, p1.0 as i128, p1.1 as i128);
    let (w, h) = (img.width() as i128, img.height() as i128);
    if x0 == x1 && y0 == y1 {
        fill_rect_i(img, x0 + lo, y0 + lo, x0 + hi, y0 + hi, c);
        return;
    }
    if (x1 - x0).abs() >= (y1 - y0).abs() {
        if x1 < x0 {
            std::mem::swap(&mut x0, &mut x1);
            std::mem::swap(&mut y0, &mut y1);
        }
        let (dx, dy) = (x1 - x0, y1 - y0);
        for x in x0.max(0)..=x1.min(w - 1) {
            let y = y0 + floor_div(2 * (x - x0) * dy + dx, 2 * dx);
            vspan(img, x, y + lo, y + hi, c);
        }
    } else {
        if y1 < y0 {
            std::mem::swap(&mut x0, &mut x1);
            std::mem::swap(&mut y0, &mut y1);
        }
        let (dx, dy) = (x1 - x0, y1 - y0);
        for y in y0.max(0)..=y1.min(h - 1) {
            let x = x0 + floor_div(2 * (y - y0) * dx + dy, 2 * dy);
            hspan(img, y, x + lo, x + hi, c);
        }
    }
}

/// Draws segments through `points` in order, and back to the first when
/// `closed`. Fewer than two points: a single point is drawn as a dot, none
/// draws nothing.
pub fn draw_polyline<P: Pixel>(
    mut img: ImageMut<'_, P>,
    points: &[PointI],
    closed: bool,
    color: P,
    thickness: u32,
) {
    match points {
        [] => {}
        [p] => line_i(&mut img, *p, *p, color, thickness),
        _ => {
            for s in points.windows(2) {
                line_i(&mut img, s[0], s[1], color, thickness);
            }
            if closed {
                line_i(
                    &mut img,
                    points[points.len() - 1],
                    points[0],
                    color,
                    thickness,
                );
            }
        }
    }
}

fn to_i64(v: f64) -> i64 {
    // `as` saturates and maps NaN to 0.
    v.round() as i64
}

/// Draws an arrow from `from` to `to` (for flow vectors and motion): the
/// shaft, and two head strokes of length `tip_fraction * |to - from|` at
/// +-45 degrees from the reversed shaft, as OpenCV's `arrowedLine` (whose
/// default `tipLength` is 0.1). A zero-length arrow is a dot.
pub fn draw_arrow<P: Pixel>(
    mut img: ImageMut<'_, P>,
    from: PointI,
    to: PointI,
    color: P,
    thickness: u32,
    tip_fraction: f32,
) {
    line_i(&mut img, from, to, color, thickness);
    let (dx, dy) = (
        (from.0 as f64) - (to.0 as f64),
        (from.1 as f64) - (to.1 as f64),
    );
    let len = dx.hypot(dy);
    let tip = len * (tip_fraction as f64).clamp(0.0, 1.0);
    if tip.is_nan() || tip <= 0.0 || !tip.is_finite() {
        return;
    }
    let angle = dy.atan2(dx);
    for s in [std::f64::consts::FRAC_PI_4, -std::f64::consts::FRAC_PI_4] {
        let p = (
            to_i64(to.0 as f64 + tip * (angle + s).cos()),
            to_i64(to.1 as f64 + tip * (angle + s).sin()),
        );
        line_i(&mut img, to, p, color, thickness);
    }
}

/// Shape of a marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum MarkerKind {
    /// `+`.
    #[default]
    Cross,
    /// `x`.
    TiltedCross,
    /// Square outline.
    Square,
}

/// Draws a marker of `size` pixels (span of the arms; half-size `size / 2`)
/// centred on `center`, as OpenCV's `drawMarker` (default size 20).
pub fn draw_marker<P: Pixel>(
    mut img: ImageMut<'_, P>,
    center: PointI,
    kind: MarkerKind,
    size: u32,
    color: P,
    thickness: u32,
) {
    let r = (size / 2) as i64;
    let (x, y) = center;
    let p = |dx: i64, dy: i64| (x.saturating_add(dx), y.saturating_add(dy));
    match kind {
        MarkerKind::Cross => {
            line_i(&mut img, p(-r, 0), p(r, 0), color, thickness);
            line_i(&mut img, p(0, -r), p(0, r), color, thickness);
        }
        MarkerKind::TiltedCross => {
            line_i(&mut img, p(-r, -r), p(r, r), color, thickness);
            line_i(&mut img, p(-r, r), p(r, -r), color, thickness);
        }
        MarkerKind::Square => {
            let pts = [p(-r, -r), p(r, -r), p(r, r), p(-r, r)];
            draw_polyline(img, &pts, true, color, thickness);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::ascii;
    use super::*;
    use crate::Image;

    #[test]
    fn steep_line_and_reverse_order_give_same_pixels() {
        let mut a = Image::<u8>::new(3, 5).unwrap();
        draw_line(a.as_mut(), (0, 0), (2, 4), 1, 1);
        // y-major: x = round-half-up(y / 2): 0, 1, 1, 2, 2
        assert_eq!(ascii(&a), ["#..", ".#.", ".#.", "..#", "..#"]);
        let mut b = Image::<u8>::new(3, 5).unwrap();
        draw_line(b.as_mut(), (2, 4), (0, 0), 1, 1);
        assert_eq!(a, b);
    }

    #[test]
    fn thick_horizontal_line_and_clipping() {
        let mut img = Image::<u8>::new(6, 5).unwrap();
        draw_line(img.as_mut(), (-10, 2), (3, 2), 1, 3);
        assert_eq!(
            ascii(&img),
            ["......", "####..", "####..", "####..", "......"]
        );
        let mut img = Image::<u8>::new(4, 4).unwrap();
        draw_line(img.as_mut(), (-5, -5), (-1, -9), 1, 1);
        assert!(img.as_slice().iter().all(|&p| p == 0));
        // diagonal through the image from far outside
        draw_line(img.as_mut(), (-100, -100), (100, 100), 1, 1);
        assert_eq!(ascii(&img), ["#...", ".#..", "..#.", "...#"]);
    }

    #[test]
    fn degenerate_segments_and_closed_polyline() {
        let mut img = Image::<u8>::new(4, 4).unwrap();
        draw_line(img.as_mut(), (1, 1), (1, 1), 1, 2);
        assert_eq!(ascii(&img), ["....", ".##.", ".##.", "...."]);
        let mut img = Image::<u8>::new(4, 4).unwrap();
        draw_polyline(img.as_mut(), &[(0, 0), (3, 0), (3, 3), (0, 3)], true, 1, 1);
        assert_eq!(ascii(&img), ["####", "#..#", "#..#", "####"]);
        let mut img = Image::<u8>::new(4, 4).unwrap();
        draw_polyline(img.as_mut(), &[], true, 1, 1);
        draw_arrow(img.as_mut(), (2, 2), (2, 2), 1, 1, 0.5);
        assert_eq!(img.as_slice().iter().filter(|&&p| p != 0).count(), 1);
    }

    #[test]
    fn arrow_head_and_markers() {
        let mut img = Image::<u8>::new(11, 11).unwrap();
        draw_arrow(img.as_mut(), (0, 5), (10, 5), 1, 1, 0.3);
        // head strokes from (10, 5) to (10 - 3 cos 45, 5 +- 3 sin 45) = (8, 3) and (8, 7)
        assert_eq!(img.get(8, 3), 1);
        assert_eq!(img.get(8, 7), 1);
        assert_eq!(img.get(9, 4), 1);
        let mut m = Image::<u8>::new(5, 5).unwrap();
        draw_marker(m.as_mut(), (2, 2), MarkerKind::Cross, 4, 1, 1);
        assert_eq!(ascii(&m), ["..#..", "..#..", "#####", "..#..", "..#.."]);
        let mut m = Image::<u8>::new(5, 5).unwrap();
        draw_marker(m.as_mut(), (2, 2), MarkerKind::TiltedCross, 2, 1, 1);
        assert_eq!(ascii(&m), [".....", ".#.#.", "..#..", ".#.#.", "....."]);
    }
}
