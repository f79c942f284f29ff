//! Text labels with the 8x8 bitmap font of the `font8x8` crate (public
//! domain glyphs of the IBM PC BIOS font).

use super::fill_rect_i;
use crate::image::ImageMut;
use crate::pixel::Pixel;
use font8x8::UnicodeFonts;

fn glyph(ch: char) -> [u8; 8] {
    font8x8::BASIC_FONTS
        .get(ch)
        .or_else(|| font8x8::LATIN_FONTS.get(ch))
        .or_else(|| font8x8::BASIC_FONTS.get('?'))
        .unwrap_or([0; 8])
}

/// Size in pixels `(width, height)` of `text` drawn at integer `scale`
/// (0 counts as 1): `8 * scale` per character of the longest line, `8 *
/// scale` per line (`'\n'` starts a new line).
pub fn text_size(text: &str, scale: u32) -> (u64, u64) {
    let s = scale.max(1) as u64;
    let lines = text.split('\n');
    let (mut w, mut n) = (0u64, 0u64);
    for l in lines {
        w = w.max(l.chars().count() as u64);
        n += 1;
    }
    (8 * s * w, 8 * s * n)
}

/// Draws `text` with its top-left corner at `origin`, each 8x8 glyph pixel
/// scaled to a `scale x scale` block (0 counts as 1). With `background`,
/// the [`text_size`] box behind the text is filled first (readable labels
/// over any image). Characters without a glyph are drawn as `?`. Clipped.
///
/// # Example
/// ```
/// use imaging::{Image, draw::draw_text};
/// let mut img = Image::<u8>::new(16, 8)?;
/// draw_text(img.as_mut(), (0, 0), "|", 255, 1, None);
/// assert!(img.as_slice().iter().any(|&p| p == 255));
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn draw_text<P: Pixel>(
    mut img: ImageMut<'_, P>,
    origin: (i64, i64),
    text: &str,
    color: P,
    scale: u32,
    background: Option<P>,
) {
    let s = scale.clamp(1, 1 << 16) as i128;
    let (ox, oy) = (origin.0 as i128, origin.1 as i128);
    let (w, h) = (img.width() as i128, img.height() as i128);
    if let Some(bg) = background {
        let (tw, th) = text_size(text, scale.min(1 << 16));
        fill_rect_i(
            &mut img,
            ox,
            oy,
            ox + tw as i128 - 1,
            oy + th as i128 - 1,
            bg,
        );
    }
    for (line, l) in text.split('\n').enumerate() {
        let gy = oy + 8 * s * line as i128;
        if gy >= h {
            break;
        }
        if gy + 8 * s <= 0 {
            continue;
        }
        for (i, ch) in l.chars().enumerate() {
            let gx = ox + 8 * s * i as i128;
            if gx >= w {
                break;
            }
            if gx + 8 * s <= 0 {
                continue;
            }
            for (r, bits) in glyph(ch).iter().enumerate() {
                for c in 0..8 {
                    if bits & (1 << c) != 0 {
                        let (x, y) = (gx + c as i128 * s, gy + r as i128 * s);
                        fill_rect_i(&mut img, x, y, x + s - 1, y + s - 1, color);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::ascii;
    use super::*;
    use crate::Image;

    #[test]
    fn glyph_bits_are_rows_lsb_left_and_scale() {
        // font8x8 'T' (0x54): rows 0x3F, 0x2D, 0x0C x5, 0x1E, 0x00.
        assert_eq!(glyph('T'), [0x3F, 0x2D, 0x0C, 0x0C, 0x0C, 0x0C, 0x1E, 0x00]);
        let mut img = Image::<u8>::new(8, 2).unwrap();
        draw_text(img.as_mut(), (0, 0), "T", 1, 1, None);
        assert_eq!(ascii(&img), ["######..", "#.##.#.."]);
        let mut img = Image::<u8>::new(4, 2).unwrap();
        draw_text(img.as_mut(), (0, 0), "T", 1, 2, Some(7));
        assert_eq!(img.row(0), &[1, 1, 1, 1]);
        assert_eq!(img.row(1), &[1, 1, 1, 1]);
        let mut img = Image::<u8>::new(16, 16).unwrap();
        draw_text(img.as_mut(), (-4, 12), " \n", 1, 1, Some(3));
        // background box: x -4..3, y 12..27 -> clipped to x 0..3, y 12..15
        assert_eq!(img.get(3, 15), 3);
        assert_eq!(img.get(4, 15), 0);
        assert_eq!(text_size("ab\nc", 2), (32, 32));
    }
}
