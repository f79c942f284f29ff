//! Rectangles (outline and filled, from [`Rect`] or [`BoxF`]) and circles
//! (midpoint algorithm, outline and filled).

use super::{PointI, fill_rect_i, hspan, stroke};
use crate::geometry::{BoxF, Rect};
use crate::image::ImageMut;
use crate::pixel::Pixel;

fn rect_corners(r: Rect) -> (i128, i128, i128, i128) {
    let (x, y) = (r.x as i128, r.y as i128);
    (x, y, x + r.width as i128 - 1, y + r.height as i128 - 1)
}

/// Inclusive pixel corners of a float box: the pixels whose centres lie in
/// `[x, x + w) x [y, y + h)` after rounding the edges to the nearest integer.
fn box_corners(b: BoxF) -> Option<(i128, i128, i128, i128)> {
    if !(b.x.is_finite() && b.y.is_finite() && b.w.is_finite() && b.h.is_finite()) {
        return None;
    }
    let r = |v: f32| (v.round() as f64 as i128).clamp(-(1 << 100), 1 << 100);
    Some((r(b.x), r(b.y), r(b.x + b.w) - 1, r(b.y + b.h) - 1))
}

fn outline<P: Pixel>(
    img: &mut ImageMut<'_, P>,
    (x0, y0, x1, y1): (i128, i128, i128, i128),
    c: P,
    t: u32,
) {
    if x1 < x0 || y1 < y0 {
        return;
    }
    let t = t.clamp(1, super::MAX_THICKNESS) as i128;
    if 2 * t > x1 - x0 || 2 * t > y1 - y0 {
        fill_rect_i(img, x0, y0, x1, y1, c);
        return;
    }
    fill_rect_i(img, x0, y0, x1, y0 + t - 1, c);
    fill_rect_i(img, x0, y1 - t + 1, x1, y1, c);
    fill_rect_i(img, x0, y0 + t, x0 + t - 1, y1 - t, c);
    fill_rect_i(img, x1 - t + 1, y0 + t, x1, y1 - t, c);
}

/// Draws the outline of `rect`, `thickness` pixels wide, inside the
/// rectangle (its outer edge is the rectangle's border, so a box drawn
/// around an object never covers more than the box). Clipped; a thickness
/// of half the side or more fills it.
///
/// # Example
/// ```
/// use imaging::{Image, Rect, draw::draw_rect};
/// let mut img = Image::<u8>::new(4, 4)?;
/// draw_rect(img.as_mut(), Rect::new(0, 0, 3, 3), 1, 1);
/// assert_eq!(img.row(1), &[1, 0, 1, 0]);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn draw_rect<P: Pixel>(mut img: ImageMut<'_, P>, rect: Rect, color: P, thickness: u32) {
    outline(&mut img, rect_corners(rect), color, thickness);
}

/// Fills `rect`, clipped.
pub fn fill_rect<P: Pixel>(mut img: ImageMut<'_, P>, rect: Rect, color: P) {
    let (x0, y0, x1, y1) = rect_corners(rect);
    fill_rect_i(&mut img, x0, y0, x1, y1, color);
}

/// Draws the outline of a float box (edges rounded to the nearest pixel:
/// columns `round(x) ..= round(x + w) - 1`), as [`draw_rect`]. Boxes with
/// non-finite values or non-positive size draw nothing.
pub fn draw_box<P: Pixel>(mut img: ImageMut<'_, P>, b: BoxF, color: P, thickness: u32) {
    if let Some(c) = box_corners(b) {
        outline(&mut img, c, color, thickness);
    }
}

/// Fills a float box (pixels as in [`draw_box`]), clipped.
pub fn fill_box<P: Pixel>(mut img: ImageMut<'_, P>, b: BoxF, color: P) {
    if let Some((x0, y0, x1, y1)) = box_corners(b) {
        fill_rect_i(&mut img, x0, y0, x1, y1, color);
    }
}

/// Radii above this many image sizes use the row-span rule instead of the
/// midpoint walk, so the work stays bounded by the image size.
fn midpoint_limit(w: usize, h: usize) -> i128 {
    4 * (w + h) as i128 + 64
}

/// Largest `d >= 0` with `4 d^2 < n`, or -1 when `n <= 0`.
fn max_half_width(n: i128) -> i128 {
    if n <= 0 {
        return -1;
    }
    let m = (n - 1) / 4; // d^2 <= m
    let mut d = (m as f64).sqrt() as i128;
    while d * d > m {
        d -= 1;
    }
    while (d + 1) * (d + 1) <= m {
        d += 1;
    }
    d
}

/// Ring rule: pixels with `(ri - 1/2)^2 <= dx^2 + dy^2 < (ro + 1/2)^2`,
/// drawn as row spans over the image rows only.
fn ring<P: Pixel>(img: &mut ImageMut<'_, P>, cx: i128, cy: i128, ri: i128, ro: i128, c: P) {
    let h = img.height() as i128;
    let (ya, yb) = ((cy - ro).max(0), (cy + ro).min(h - 1));
    for y in ya..=yb {
        let dy2 = 4 * (y - cy) * (y - cy);
        let xo = max_half_width((2 * ro + 1) * (2 * ro + 1) - dy2);
        if xo < 0 {
            continue;
        }
        let xi = if ri > 0 {
            max_half_width((2 * ri - 1) * (2 * ri - 1) - dy2)
        } else {
            -1
        };
        if xi < 0 {
            hspan(img, y, cx - xo, cx + xo, c);
        } else {
            hspan(img, y, cx - xo, cx - xi - 1, c);
            hspan(img, y, cx + xi + 1, cx + xo, c);
        }
    }
}

/// Walks the midpoint circle (Bresenham's circle algorithm) of radius `r`,
/// calling `f(x, y)` for each first-octant point `(x >= y)`.
fn midpoint(r: i128, mut f: impl FnMut(i128, i128)) {
    let (mut x, mut y, mut err) = (r, 0i128, 1 - r);
    while x >= y {
        f(x, y);
        y += 1;
        if err < 0 {
            err += 2 * y + 1;
        } else {
            x -= 1;
            err += 2 * (y - x) + 1;
        }
    }
}

fn outside(img: &ImageMut<'_, impl Pixel>, cx: i128, cy: i128, r: i128) -> bool {
    let (w, h) = (img.width() as i128, img.height() as i128);
    cx + r < 0 || cy + r < 0 || cx - r >= w || cy - r >= h
}

/// Draws a circle of `radius` around `center`. Thickness 1 uses the
/// midpoint algorithm (8-way symmetric, so radius 1 is the 4 neighbours and
/// radius 0 the centre); thicker outlines paint the ring of pixels with
/// `(r_in - 1/2)^2 <= d^2 < (r_out + 1/2)^2`, `r_in = r - (t-1)/2`,
/// `r_out = r + t/2`. Clipped; the work is bounded by the image size
/// (radii beyond a few image sizes use the ring rule at any thickness).
///
/// # Example
/// ```
/// use imaging::{Image, draw::draw_circle};
/// let mut img = Image::<u8>::new(3, 3)?;
/// draw_circle(img.as_mut(), (1, 1), 1, 9, 1);
/// assert_eq!(img.as_slice(), &[0, 9, 0, 9, 0, 9, 0, 9, 0]);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn draw_circle<P: Pixel>(
    mut img: ImageMut<'_, P>,
    center: PointI,
    radius: u32,
    color: P,
    thickness: u32,
) {
    let (cx, cy, r) = (center.0 as i128, center.1 as i128, radius as i128);
    let (lo, hi) = stroke(thickness);
    if outside(&img, cx, cy, r + hi) {
        return;
    }
    if thickness > 1 || r > midpoint_limit(img.width(), img.height()) {
        ring(&mut img, cx, cy, (r + lo).max(0), r + hi, color);
        return;
    }
    let (w, h) = (img.width() as i128, img.height() as i128);
    midpoint(r, |x, y| {
        for (dx, dy) in [
            (x, y),
            (y, x),
            (-y, x),
            (-x, y),
            (-x, -y),
            (-y, -x),
            (y, -x),
            (x, -y),
        ] {
            let (px, py) = (cx + dx, cy + dy);
            if px >= 0 && py >= 0 && px < w && py < h {
                img.row_mut(py as usize)[px as usize] = color;
            }
        }
    });
}

/// Fills the disc bounded by the midpoint circle of `radius` around
/// `center` (row spans between the symmetric midpoint points; radius 0 is
/// one pixel). Clipped and bounded as [`draw_circle`].
pub fn fill_circle<P: Pixel>(mut img: ImageMut<'_, P>, center: PointI, radius: u32, color: P) {
    let (cx, cy, r) = (center.0 as i128, center.1 as i128, radius as i128);
    if outside(&img, cx, cy, r) {
        return;
    }
    if r > midpoint_limit(img.width(), img.height()) {
        ring(&mut img, cx, cy, 0, r, color);
        return;
    }
    midpoint(r, |x, y| {
        hspan(&mut img, cy + y, cx - x, cx + x, color);
        hspan(&mut img, cy - y, cx - x, cx + x, color);
        hspan(&mut img, cy + x, cx - y, cx + y, color);
        hspan(&mut img, cy - x, cx - y, cx + y, color);
    });
}

#[cfg(test)]
mod tests {
    use super::super::test_util::ascii;
    use super::*;
    use crate::Image;

    #[test]
    fn rect_outline_fill_and_thickness() {
        let mut img = Image::<u8>::new(6, 5).unwrap();
        draw_rect(img.as_mut(), Rect::new(1, 0, 4, 4), 1, 1);
        assert_eq!(
            ascii(&img),
            [".####.", ".#..#.", ".#..#.", ".####.", "......"]
        );
        let mut img = Image::<u8>::new(6, 6).unwrap();
        draw_rect(img.as_mut(), Rect::new(0, 0, 6, 6), 1, 2);
        assert_eq!(
            ascii(&img),
            ["######", "######", "##..##", "##..##", "######", "######"]
        );
        let mut img = Image::<u8>::new(4, 3).unwrap();
        fill_rect(img.as_mut(), Rect::new(2, 1, 100, 100), 1);
        assert_eq!(ascii(&img), ["....", "..##", "..##"]);
    }

    #[test]
    fn float_boxes_round_and_clip() {
        let mut img = Image::<u8>::new(5, 4).unwrap();
        // x: round(-1.4) = -1 .. round(2.6) - 1 = 2; y: round(0.6) = 1 .. round(2.4) - 1 = 1
        fill_box(img.as_mut(), BoxF::new(-1.4, 0.6, 4.0, 1.8), 1);
        assert_eq!(ascii(&img), [".....", "###..", ".....", "....."]);
        draw_box(img.as_mut(), BoxF::new(f32::NAN, 0.0, 1.0, 1.0), 1, 1);
        draw_box(img.as_mut(), BoxF::new(1.0, 1.0, -3.0, 1.0), 1, 1);
        draw_box(img.as_mut(), BoxF::new(-1e30, -1e30, 2e30, 2e30), 2, 1);
        assert_eq!(
            img.get(4, 3),
            0,
            "outline of a huge box is outside the image"
        );
    }

    #[test]
    fn midpoint_circle_radius_two() {
        let mut img = Image::<u8>::new(5, 5).unwrap();
        draw_circle(img.as_mut(), (2, 2), 2, 1, 1);
        // first octant: (2, 0), (2, 1); symmetric images of those.
        assert_eq!(ascii(&img), [".###.", "#...#", "#...#", "#...#", ".###."]);
        let mut img = Image::<u8>::new(5, 5).unwrap();
        fill_circle(img.as_mut(), (2, 2), 2, 1);
        assert_eq!(ascii(&img), [".###.", "#####", "#####", "#####", ".###."]);
        let mut img = Image::<u8>::new(3, 3).unwrap();
        fill_circle(img.as_mut(), (1, 1), 0, 1);
        assert_eq!(ascii(&img), ["...", ".#.", "..."]);
    }

    #[test]
    fn thick_circle_ring_rule() {
        // r = 2, t = 3: ri = 1, ro = 3: 0.25 <= d^2 < 12.25, i.e. 1 <= d^2 <= 12 on integers.
        let mut img = Image::<u8>::new(7, 7).unwrap();
        draw_circle(img.as_mut(), (3, 3), 2, 1, 3);
        let exp: Vec<String> = (0..7)
            .map(|y| {
                (0..7)
                    .map(|x| {
                        let d2 = (x - 3) * (x - 3) + (y - 3) * (y - 3);
                        if (1..=12).contains(&d2) { '#' } else { '.' }
                    })
                    .collect()
            })
            .collect();
        assert_eq!(ascii(&img), exp);
    }

    #[test]
    fn huge_and_far_circles_are_clipped_quickly() {
        let mut img = Image::<u8>::new(8, 8).unwrap();
        draw_circle(img.as_mut(), (i64::MAX, i64::MIN), u32::MAX, 1, u32::MAX);
        fill_circle(img.as_mut(), (i64::MIN, 0), u32::MAX, 1);
        assert!(img.as_slice().iter().all(|&p| p == 0));
        // a disc covering the whole image
        fill_circle(img.as_mut(), (4, 4), u32::MAX, 1);
        assert!(img.as_slice().iter().all(|&p| p == 1));
    }
}
