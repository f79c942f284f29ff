//! Hole filling of binary masks.

use crate::components::{Connectivity, find, union};
use crate::error::Result;
use crate::image::{Image, ImageMut, ImageRef};

/// Reusable scratch of [`fill_holes_into`] for a caller that fills the
/// holes of a mask on every frame. The mask's background runs (maximal
/// horizontal stretches of zeros), their union-find forest and the border
/// flags are kept between calls; they are reserved for the most runs a mask
/// of the size can have (every second pixel), so no frame content makes
/// them grow and steady-state calls allocate nothing.
///
/// Runs, not pixels: each row's runs are found with a byte scan, each pair
/// of touching runs in consecutive rows is joined once (a two-pointer walk
/// over the two sorted run lists), and a run is a hole unless its set
/// touches the image border. The work is per run plus one scan and one fill
/// per row, where a pixel flood fill visits and pushes every background
/// pixel (most of a motion mask). The pixel flood fill is kept as the test
/// reference.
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
    /// Background runs `[x0, x1)`, row by row.
    runs: Vec<(u32, u32)>,
    /// `runs[row_start[y]..row_start[y + 1]]` are row `y`'s.
    row_start: Vec<u32>,
    /// Union-find parent of each run.
    parent: Vec<u32>,
    /// Whether a run (at the end: its set's root) touches the border.
    border: Vec<bool>,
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
        let most = h * w.div_ceil(2);
        for v in [
            &mut self.runs as &mut dyn Reserve,
            &mut self.parent,
            &mut self.border,
        ] {
            v.clear_reserve(most);
        }
        self.row_start.clear();
        self.row_start.reserve(h + 1);
        // 1. Background runs of every row.
        for y in 0..h {
            self.row_start.push(self.runs.len() as u32);
            let row = src.row(y);
            let mut x = 0;
            while let Some(p) = row[x..].iter().position(|&v| v == 0) {
                let x0 = x + p;
                let x1 = row[x0..].iter().position(|&v| v != 0).map_or(w, |q| x0 + q);
                let i = self.runs.len() as u32;
                self.runs.push((x0 as u32, x1 as u32));
                self.parent.push(i);
                self.border.push(y == 0 || y + 1 == h || x0 == 0 || x1 == w);
                x = x1;
                if x == w {
                    break;
                }
            }
        }
        self.row_start.push(self.runs.len() as u32);
        // 2. Join the touching runs of consecutive rows: with 4-connected
        // background they must share a column, with 8-connected a diagonal
        // step also joins them.
        let slack = u32::from(background == Connectivity::Eight);
        let (runs, parent) = (&self.runs, &mut self.parent);
        for y in 1..h {
            let (mut i, ie) = (self.row_start[y - 1] as usize, self.row_start[y] as usize);
            let (mut j, je) = (ie, self.row_start[y + 1] as usize);
            while i < ie && j < je {
                let (a, b) = (runs[i], runs[j]);
                if a.0 < b.1 + slack && b.0 < a.1 + slack {
                    union(parent, i as u32, j as u32);
                }
                // The run that ends first touches nothing further on.
                if a.1 < b.1 {
                    i += 1;
                } else {
                    j += 1;
                }
            }
        }
        // 3. A set reaches the border if any of its runs does.
        for i in 0..runs.len() {
            if self.border[i] {
                let r = find(parent, i as u32) as usize;
                self.border[r] = true;
            }
        }
        // 4. 255 everywhere but the runs of border-reaching sets.
        for y in 0..h {
            let out = dst.row_mut(y);
            out.fill(255);
            let first = self.row_start[y] as usize;
            for (i, &(x0, x1)) in runs[first..self.row_start[y + 1] as usize]
                .iter()
                .enumerate()
            {
                if self.border[find(parent, (first + i) as u32) as usize] {
                    out[x0 as usize..x1 as usize].fill(0);
                }
            }
        }
        Ok(())
    }
}

/// `clear` then `reserve` on the scratch vectors alike.
trait Reserve {
    fn clear_reserve(&mut self, n: usize);
}

impl<T> Reserve for Vec<T> {
    fn clear_reserve(&mut self, n: usize) {
        self.clear();
        self.reserve(n);
    }
}

/// The pixel flood fill [`HoleFiller`] is tested against: every
/// background pixel reachable from the border is pushed once on a stack.
#[cfg(test)]
fn fill_holes_flood(src: ImageRef<'_, u8>, background: Connectivity) -> Image<u8> {
    let (w, h) = src.dims();
    let mut reached = vec![false; w * h];
    let mut stack = Vec::new();
    let mut seed = |x: usize, y: usize, stack: &mut Vec<usize>| {
        let i = y * w + x;
        if !reached[i] && src.row(y)[x] == 0 {
            reached[i] = true;
            stack.push(i);
        }
    };
    for x in 0..w {
        seed(x, 0, &mut stack);
        seed(x, h - 1, &mut stack);
    }
    for y in 0..h {
        seed(0, y, &mut stack);
        seed(w - 1, y, &mut stack);
    }
    let eight = background == Connectivity::Eight;
    while let Some(i) = stack.pop() {
        let (x, y) = (i % w, i / w);
        for ny in y.saturating_sub(1)..=(y + 1).min(h - 1) {
            for nx in x.saturating_sub(1)..=(x + 1).min(w - 1) {
                if !eight && nx != x && ny != y {
                    continue;
                }
                seed(nx, ny, &mut stack);
            }
        }
    }
    Image::from_fn(w, h, |x, y| if reached[y * w + x] { 0 } else { 255 }).expect("a non-empty mask")
}

/// Fills the holes of a binary mask: background pixels (0) that cannot be
/// reached from the image border through background pixels, moving with
/// `background` connectivity (4 is the usual choice, MATLAB `imfill(bw,
/// 'holes')`; it pairs with 8-connected foreground). Output: 255 where the
/// mask is nonzero or a hole, 0 elsewhere; same size as the input.
///
/// Background runs joined with a union-find (see [`HoleFiller`]),
/// O(pixels) with the per-pixel work in byte scans. Allocates its scratch
/// on every call; per frame, keep a [`HoleFiller`] (same result, no
/// allocation).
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ring_is_filled_and_a_gap_to_the_border_is_not() {
        // 9x9: a 7x7 square with a centre hole (3..=4, 4), a pixel (2, 2)
        // linked to the border only diagonally (through (1, 1), which
        // touches the border row), and a notch (5..=7, 4) from the centre
        // to the right border.
        let mut m = Image::<u8>::from_fn(9, 9, |x, y| {
            u8::from((1..=7).contains(&x) && (1..=7).contains(&y)) * 255
        })
        .unwrap();
        for (x, y) in [(3, 4), (4, 4), (1, 1), (2, 2), (5, 4), (6, 4), (7, 4)] {
            m.set(x, y, 0);
        }
        let four = fill_holes(m.as_ref(), Connectivity::Four).unwrap();
        assert_eq!((four.get(2, 2), four.get(1, 1)), (255, 0));
        assert_eq!((four.get(3, 4), four.get(4, 4), four.get(7, 4)), (0, 0, 0));
        let eight = fill_holes(m.as_ref(), Connectivity::Eight).unwrap();
        assert_eq!(eight.get(2, 2), 0);
        for x in 5..=7 {
            m.set(x, 4, 255);
        }
        let closed = fill_holes(m.as_ref(), Connectivity::Four).unwrap();
        assert_eq!(
            (closed.get(3, 4), closed.get(4, 4), closed.get(0, 0)),
            (255, 255, 0)
        );
    }

    /// Runs and union-find against the pixel flood fill, both
    /// connectivities, on random masks from sparse to dense (nested rings,
    /// spirals and diagonal leaks all occur), one scratch reused across sizes.
    #[test]
    fn the_run_fill_equals_the_pixel_flood_fill() {
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        let mut filler = HoleFiller::new();
        for (w, h) in [(1, 1), (1, 7), (9, 1), (2, 2), (23, 17), (64, 48), (5, 40)] {
            for density in [40u8, 110, 140, 170, 220] {
                for conn in [Connectivity::Four, Connectivity::Eight] {
                    let m = Image::<u8>::from_fn(w, h, |_, _| {
                        s ^= s << 13;
                        s ^= s >> 7;
                        s ^= s << 17;
                        if (s >> 56) as u8 <= density { 255 } else { 0 }
                    })
                    .unwrap();
                    let mut ours = Image::<u8>::new(w, h).unwrap();
                    filler
                        .fill_holes_into(m.as_ref(), ours.as_mut(), conn)
                        .unwrap();
                    assert_eq!(
                        ours,
                        fill_holes_flood(m.as_ref(), conn),
                        "{w}x{h} {density}"
                    );
                }
            }
        }
    }
}
