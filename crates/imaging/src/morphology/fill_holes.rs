//! Hole filling of binary masks.

use crate::components::Connectivity;
use crate::error::Result;
use crate::image::{Image, ImageMut, ImageRef};

/// Reusable scratch of [`fill_holes_into`] for a caller that fills the
/// holes of a mask on every frame: the "reached" map and the flood-fill
/// stack are kept between calls and resized only when the mask size
/// changes, so steady-state calls allocate nothing. The stack is reserved
/// for every pixel at once (each pixel is pushed at most once), so no frame
/// content can make it grow.
///
/// # Example
/// ```
/// use imaging::Image;
/// use imaging::components::Connectivity;
/// use imaging::morphology::HoleFiller;
/// let mut filler = HoleFiller::new();
/// let mut out = Image::<u8>::new(5, 5)?;
/// for hole in [(1, 1), (3, 2)] {
///     // A filled square with a one-pixel hole, at a new place each frame.
///     let mask = Image::<u8>::from_fn(5, 5, |x, y| if (x, y) == hole { 0 } else { 255 })?;
///     filler.fill_holes_into(mask.as_ref(), out.as_mut(), Connectivity::Four)?;
///     assert!(out.as_slice().iter().all(|&v| v == 255));
/// }
/// # Ok::<(), imaging::ImagingError>(())
/// ```
#[derive(Debug, Default)]
pub struct HoleFiller {
    /// `reached[i]`: background connected to the border.
    reached: Vec<bool>,
    /// Pixels reached whose neighbours are still to visit.
    stack: Vec<u32>,
}

impl HoleFiller {
    /// Empty scratch; it is sized on the first call.
    pub fn new() -> Self {
        Self::default()
    }

    /// [`fill_holes_into`] with this scratch (same result).
    ///
    /// # Errors
    /// As [`fill_holes_into`].
    pub fn fill_holes_into(
        &mut self,
        src: ImageRef<'_, u8>,
        mut dst: ImageMut<'_, u8>,
        background: Connectivity,
    ) -> Result<()> {
        dst.expect_dims(src.dims(), "dst")?;
        let (w, h) = src.dims();
        let n = w * h;
        let reached = &mut self.reached;
        reached.clear();
        reached.resize(n, false);
        let stack = &mut self.stack;
        stack.clear();
        stack.reserve(n);
        let mut seed = |x: usize, y: usize| {
            let i = y * w + x;
            if !reached[i] && src.row(y)[x] == 0 {
                reached[i] = true;
                stack.push(i as u32);
            }
        };
        for x in 0..w {
            seed(x, 0);
            seed(x, h - 1);
        }
        for y in 0..h {
            seed(0, y);
            seed(w - 1, y);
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
}

/// Fills the holes of a binary mask: background pixels (0) that cannot be
/// reached from the image border through background pixels, moving with
/// `background` connectivity (4 is the usual choice, MATLAB `imfill(bw,
/// 'holes')`; it pairs with 8-connected foreground). Output: 255 where the
/// mask is nonzero or a hole, 0 elsewhere; same size as the input.
///
/// Flood fill from every border background pixel with an explicit stack
/// (no recursion), O(pixels). Allocates its scratch on every call; per
/// frame, keep a [`HoleFiller`] (same result, no allocation).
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
    dst: ImageMut<'_, u8>,
    background: Connectivity,
) -> Result<()> {
    HoleFiller::new().fill_holes_into(src, dst, background)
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
