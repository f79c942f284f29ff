//! Hole filling of binary masks.

use crate::components::Connectivity;
use crate::error::Result;
use crate::image::{Image, ImageMut, ImageRef};

/// Fills the holes of a binary mask: background pixels (0) that cannot be
/// reached from the image border through background pixels, moving with
/// `background` connectivity (4 is the usual choice, MATLAB `imfill(bw,
/// 'holes')`; it pairs with 8-connected foreground). Output: 255 where the
/// mask is nonzero or a hole, 0 elsewhere; same size as the input.
///
/// Flood fill from every border background pixel with an explicit stack
/// (no recursion), O(pixels).
///
/// # Errors
/// [`crate::ImagingError::SizeMismatch`] if `dst` differs in size from `src`.
///
/// # Example
/// ```
/// use imaging::Image;
/// use imaging::components::Connectivity;
/// use imaging::morphology::fill_holes;
/// // A ring with a one-pixel hole.
/// let ring = Image::<u8>::from_fn(3, 3, |x, y| if (x, y) == (1, 1) { 0 } else { 1 })?;
/// let filled = fill_holes(ring.as_ref(), Connectivity::Four)?;
/// assert!(filled.as_slice().iter().all(|&v| v == 255));
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn fill_holes_into(
    src: ImageRef<'_, u8>,
    mut dst: ImageMut<'_, u8>,
    background: Connectivity,
) -> Result<()> {
    dst.expect_dims(src.dims(), "dst")?;
    let (w, h) = src.dims();
    // reached[i]: background connected to the border.
    let mut reached = vec![false; w * h];
    let mut stack: Vec<u32> = Vec::new();
    let seed = |x: usize, y: usize, reached: &mut [bool], stack: &mut Vec<u32>| {
        let i = y * w + x;
        if !reached[i] && src.row(y)[x] == 0 {
            reached[i] = true;
            stack.push(i as u32);
        }
    };
    for x in 0..w {
        seed(x, 0, &mut reached, &mut stack);
        seed(x, h - 1, &mut reached, &mut stack);
    }
    for y in 0..h {
        seed(0, y, &mut reached, &mut stack);
        seed(w - 1, y, &mut reached, &mut stack);
    }
    let eight = background == Connectivity::Eight;
    while let Some(i) = stack.pop() {
        let (x, y) = (i as usize % w, i as usize / w);
        let (x0, x1) = (x.saturating_sub(1), (x + 1).min(w - 1));
        let (y0, y1) = (y.saturating_sub(1), (y + 1).min(h - 1));
        for ny in y0..=y1 {
            let row = src.row(ny);
            for (nx, &v) in row.iter().enumerate().take(x1 + 1).skip(x0) {
                if !eight && nx != x && ny != y {
                    continue;
                }
                let j = ny * w + nx;
                if !reached[j] && v == 0 {
                    reached[j] = true;
                    stack.push(j as u32);
                }
            }
        }
    }
    for (y, out) in dst.rows_mut().enumerate() {
        let r = &reached[y * w..(y + 1) * w];
        for (o, &b) in out.iter_mut().zip(r) {
            *o = if b { 0 } else { 255 };
        }
    }
    Ok(())
}

/// Allocating [`fill_holes_into`].
///
/// # Errors
/// As [`fill_holes_into`].
pub fn fill_holes(src: ImageRef<'_, u8>, background: Connectivity) -> Result<Image<u8>> {
    let mut dst = Image::zeros_like(src);
    fill_holes_into(src, dst.as_mut(), background)?;
    Ok(dst)
}
