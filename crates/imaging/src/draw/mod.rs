//! Drawing for annotation: lines, polylines, arrows, markers, rectangles,
//! circles, text labels, mask and label overlays, and a palette of distinct
//! colours for ids.
//!
//! Every primitive is generic over the pixel type where it can be, takes
//! integer pixel coordinates (`i64`, any value: shapes partly or wholly
//! outside are clipped, never a panic, and the work is bounded by the image
//! size, not the shape size), and paints opaque pixels. A thickness of 0 is
//! drawn as 1.

mod line;
mod overlay;
mod shapes;
mod text;

pub use line::{MarkerKind, draw_arrow, draw_line, draw_marker, draw_polyline};
pub use overlay::{PALETTE, overlay_labels, overlay_mask, palette_color};
pub use shapes::{draw_box, draw_circle, draw_rect, fill_box, fill_circle, fill_rect};
pub use text::{draw_text, text_size};

use crate::image::ImageMut;
use crate::pixel::Pixel;

/// An integer point `(x, y)` in pixels (x right, y down).
pub type PointI = (i64, i64);

/// Largest thickness honoured (more covers any image anyway).
const MAX_THICKNESS: u32 = 1 << 20;

/// Span offsets `(lo, hi)` of a stroke of thickness `t` around its centre:
/// `t = 1 -> (0, 0)`, `t = 2 -> (0, 1)`, `t = 3 -> (-1, 1)`.
pub(crate) fn stroke(t: u32) -> (i128, i128) {
    let t = t.clamp(1, MAX_THICKNESS) as i128;
    (-((t - 1) / 2), t / 2)
}

/// Paints the inclusive horizontal span `x0..=x1` of row `y`, clipped.
pub(crate) fn hspan<P: Pixel>(img: &mut ImageMut<'_, P>, y: i128, x0: i128, x1: i128, c: P) {
    let (w, h) = (img.width() as i128, img.height() as i128);
    if y < 0 || y >= h {
        return;
    }
    let (a, b) = (x0.max(0), x1.min(w - 1));
    if a <= b {
        img.row_mut(y as usize)[a as usize..=b as usize].fill(c);
    }
}

/// Paints the inclusive vertical span `y0..=y1` of column `x`, clipped.
pub(crate) fn vspan<P: Pixel>(img: &mut ImageMut<'_, P>, x: i128, y0: i128, y1: i128, c: P) {
    let (w, h) = (img.width() as i128, img.height() as i128);
    if x < 0 || x >= w {
        return;
    }
    for y in y0.max(0)..=y1.min(h - 1) {
        img.row_mut(y as usize)[x as usize] = c;
    }
}

/// Paints the inclusive rectangle `[x0, x1] x [y0, y1]`, clipped.
pub(crate) fn fill_rect_i<P: Pixel>(
    img: &mut ImageMut<'_, P>,
    x0: i128,
    y0: i128,
    x1: i128,
    y1: i128,
    c: P,
) {
    let h = img.height() as i128;
    for y in y0.max(0)..=y1.min(h - 1) {
        hspan(img, y, x0, x1, c);
    }
}

#[cfg(test)]
pub(crate) mod test_util {
    use crate::Image;

    /// The image as rows of '#' (set) and '.' (zero).
    pub fn ascii(img: &Image<u8>) -> Vec<String> {
        (0..img.height())
            .map(|y| {
                img.row(y)
                    .iter()
                    .map(|&p| if p != 0 { '#' } else { '.' })
                    .collect()
            })
            .collect()
    }
}
