//! The colouring of the thesis's figure 18: per object, certain inside,
//! uncertain accepted, uncertain rejected, certainly outside but probable,
//! and the rest, blended over the frame.

use crate::decision::label;
use crate::error::Result;
use crate::planes::Planes;
use imaging::{Image, ImageRef, Rgb8};

/// Colours of the five classes: certain inside green, uncertain accepted
/// yellow, uncertain rejected red, outside but probable blue; the rest
/// keeps the frame (darkened by half).
pub const COLOURS: [Rgb8; 5] = [
    [0, 0, 0],
    [40, 200, 60],
    [240, 220, 40],
    [220, 40, 40],
    [60, 110, 240],
];

/// Draws figure 18 for all objects into `out` (the frame's size): each
/// pixel takes the colour of the most specific label any object gives it
/// (certain inside > uncertain accepted > uncertain rejected > outside
/// probable), blended 60/40 with the frame. Labels of another size (the
/// work resolution of [`crate::RecognizeTrack::with_work_factor`]) are
/// read by nearest neighbour, as the id images are upscaled.
///
/// # Example
/// ```
/// use imaging::Image;
/// use recognize_track::{Planes, viz::figure18_into};
/// let frame = Image::<[u8; 3]>::filled(4, 4, [100, 100, 100])?;
/// let mut labels = Planes::<u8>::new(4, 4, 1).unwrap();
/// labels.plane_mut(0)[0] = 1;
/// let mut out = Image::<[u8; 3]>::filled(4, 4, [0; 3])?;
/// figure18_into(frame.as_ref(), &labels, &mut out).unwrap();
/// assert!(out.get(0, 0)[1] > out.get(0, 0)[0]);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
///
/// # Errors
/// None in practice; image-size errors are passed on.
pub fn figure18_into(
    frame: ImageRef<'_, Rgb8>,
    labels: &Planes<u8>,
    out: &mut Image<Rgb8>,
) -> Result<()> {
    let (w, h) = frame.dims();
    let (lw, lh) = labels.dims();
    out.ensure_size(w, h)?;
    let rank = |l: u8| match l {
        label::CERTAIN_INSIDE => 4,
        label::UNCERTAIN_ACCEPTED => 3,
        label::UNCERTAIN_REJECTED => 2,
        label::OUTSIDE_PROBABLE => 1,
        _ => 0,
    };
    let area = lw * lh;
    for y in 0..h {
        let src = frame.row(y);
        let dst = out.row_mut(y);
        let ly = (y * lh / h).min(lh - 1);
        for x in 0..w {
            let i = ly * lw + (x * lw / w).min(lw - 1);
            let mut best = label::REST;
            for c in 0..labels.count() {
                let l = labels.as_slice()[c * area + i];
                if rank(l) > rank(best) {
                    best = l;
                }
            }
            let s = src[x];
            dst[x] = if best == label::REST {
                s.map(|v| v / 2)
            } else {
                let k = COLOURS[best as usize];
                [0, 1, 2].map(|j| ((k[j] as u16 * 6 + s[j] as u16 * 4) / 10) as u8)
            };
        }
    }
    Ok(())
}
