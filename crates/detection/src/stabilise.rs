//! Camera-jitter compensation for any detector: estimate the global integer
//! translation of each frame against the sequence's first frame, shift the
//! frame back before the detector sees it, and shift the mask forward again.
//!
//! A shaking camera moves the whole background by a few pixels; every edge
//! of the scene then looks like motion to a per-pixel model (CDnet
//! cameraJitter). The translation is the minimiser of a robust (truncated)
//! sum of absolute luma differences over a grid of every second pixel,
//! searched exhaustively within `max_shift`: moving objects cover a small
//! part of the frame and their differences are truncated, so they do not
//! pull the estimate. The reference is the first frame (the model's own
//! coordinate frame), so the estimate does not drift; a camera that pans
//! for good is outside what this compensates.

use crate::error::{Result, param};
use crate::frame::{Frame, FrameBuf};
use crate::util::luma;
use crate::{BACKGROUND, Detector};
use imaging::{Image, ImageMut};
use rayon::prelude::*;

/// Parameters of [`Stabilised`].
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub struct StabiliseParams {
    /// Largest shift searched, pixels, each axis (0 = off). Default 3 (CDnet traffic: 3 gives F 0.690, 6 gives 0.677, off 0.686).
    pub max_shift: usize,
    /// Luma differences are truncated at this value (robustness to moving
    /// objects). Default 24.
    pub truncate: u8,
}

impl Default for StabiliseParams {
    fn default() -> Self {
        StabiliseParams {
            max_shift: 3,
            truncate: 24,
        }
    }
}

/// A detector run on frames aligned to the first frame (see the module docs).
///
/// # Example
/// ```
/// use detection::{Detector, FrameDifference, stabilise::Stabilised};
/// use imaging::Image;
/// let scene = |s: usize| {
///     Image::<u8>::from_fn(40, 30, |x, y| (((x + s) / 5 + y / 5) % 2 * 200) as u8).unwrap()
/// };
/// let mut d = Stabilised::new(FrameDifference::new(Default::default())?, Default::default())?;
/// d.apply_new((&scene(0)).into())?;
/// let m = d.apply_new((&scene(2)).into())?; // the camera moved by 2 px
/// assert_eq!(d.last_shift(), (-2, 0)); // frame(x - 2, y) = first(x, y)
/// assert!(m.as_slice().iter().all(|&v| v == 0));
/// # Ok::<(), detection::DetectionError>(())
/// ```
#[derive(Debug)]
pub struct Stabilised<D> {
    /// The wrapped detector.
    pub detector: D,
    p: StabiliseParams,
    reference: Vec<u8>,
    gray: Vec<u8>,
    aligned: FrameBuf,
    mask: Image<u8>,
    shift: (isize, isize),
}

impl<D: Detector> Stabilised<D> {
    /// Wraps `detector`.
    ///
    /// # Errors
    /// `InvalidParameter` if `max_shift` exceeds 64.
    pub fn new(detector: D, p: StabiliseParams) -> Result<Self> {
        if p.max_shift > 64 {
            return Err(param("max_shift", "must be at most 64"));
        }
        Ok(Stabilised {
            detector,
            p,
            reference: Vec::new(),
            gray: Vec::new(),
            aligned: FrameBuf::default(),
            mask: Image::new(1, 1)?,
            shift: (0, 0),
        })
    }

    /// The translation `(dx, dy)` found for the last frame: its content at
    /// `(x + dx, y + dy)` was at `(x, y)` in the first frame.
    pub fn last_shift(&self) -> (isize, isize) {
        self.shift
    }

    fn estimate(&self, w: usize, h: usize) -> (isize, isize) {
        let r = self.p.max_shift as isize;
        let m = self.p.max_shift;
        if r == 0 || w <= 2 * m + 2 || h <= 2 * m + 2 {
            return (0, 0);
        }
        let t = self.p.truncate as u32;
        let (g, rf) = (&self.gray, &self.reference);
        // Shift i of the (2r + 1)^2 candidates, row by row.
        let side = 2 * r + 1;
        let shift = |i: isize| (i % side - r, i / side - r);
        let cost = |(dx, dy): (isize, isize)| -> (u64, u64, isize, isize) {
            let mut s = 0u64;
            for y in (m..h - m).step_by(2) {
                let ry = &rf[y * w..(y + 1) * w];
                let yy = (y as isize + dy) as usize;
                let gy = &g[yy * w..(yy + 1) * w];
                let x0 = (m as isize + dx) as usize;
                let cur = &gy[x0..x0 + (w - 2 * m)];
                let refr = &ry[m..w - m];
                let mut row = 0u32;
                for (a, b) in cur.iter().zip(refr).step_by(2) {
                    row += (a.abs_diff(*b) as u32).min(t);
                }
                s += row as u64;
            }
            // Ties go to the smallest shift.
            (s, (dx * dx + dy * dy) as u64, dx, dy)
        };
        let best = (0..side * side)
            .into_par_iter()
            .map(|i| cost(shift(i)))
            .min()
            .expect("at least one shift");
        (best.2, best.3)
    }
}

fn gray_of(frame: Frame<'_>, dst: &mut Vec<u8>) {
    let cn = frame.channels();
    dst.clear();
    for y in 0..frame.height() {
        dst.extend(frame.row(y).chunks_exact(cn).map(luma));
    }
}

impl<D: Detector> Detector for Stabilised<D> {
    fn name(&self) -> &'static str {
        self.detector.name()
    }

    fn apply(&mut self, frame: Frame<'_>, mut mask: ImageMut<'_, u8>) -> Result<()> {
        let (w, h) = frame.dims();
        let cn = frame.channels();
        mask.expect_dims((w, h), "foreground mask")?;
        let first = self.reference.is_empty() || self.reference.len() != w * h;
        gray_of(frame, &mut self.gray);
        if first {
            self.reference.clone_from(&self.gray);
            self.shift = (0, 0);
        } else {
            self.shift = self.estimate(w, h);
        }
        let (dx, dy) = self.shift;
        if (dx, dy) == (0, 0) {
            return self.detector.apply(frame, mask);
        }
        // aligned(x, y) = frame(x + dx, y + dy), borders replicated.
        let clampx = |x: isize| x.clamp(0, w as isize - 1) as usize;
        let clampy = |y: isize| y.clamp(0, h as isize - 1) as usize;
        self.aligned.fill_rows(w, h, cn, |y, out| {
            let src = frame.row(clampy(y as isize + dy));
            for x in 0..w {
                let sx = clampx(x as isize + dx);
                out[x * cn..(x + 1) * cn].copy_from_slice(&src[sx * cn..(sx + 1) * cn]);
            }
        })?;
        self.mask.ensure_size(w, h)?;
        self.detector
            .apply(self.aligned.as_frame(), self.mask.as_mut())?;
        // mask(x, y) = aligned mask(x - dx, y - dy); outside it is background.
        for (y, out) in mask.rows_mut().enumerate() {
            let sy = y as isize - dy;
            if sy < 0 || sy >= h as isize {
                out.fill(BACKGROUND);
                continue;
            }
            let src = self.mask.row(sy as usize);
            for (x, o) in out.iter_mut().enumerate() {
                let sx = x as isize - dx;
                *o = if sx < 0 || sx >= w as isize {
                    BACKGROUND
                } else {
                    src[sx as usize]
                };
            }
        }
        Ok(())
    }

    fn background_into(&self, dst: &mut FrameBuf) -> Result<bool> {
        self.detector.background_into(dst)
    }

    fn reset(&mut self) {
        self.reference.clear();
        self.shift = (0, 0);
        self.detector.reset();
    }
}
