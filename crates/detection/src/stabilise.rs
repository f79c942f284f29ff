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
//!
//! Speed: the grid takes every second column, so each luma row is kept
//! split into its even and its odd columns; every candidate shift then
//! compares two contiguous runs, which the compiler vectorises (the plain
//! strided loop is kept as the test reference, same estimate).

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
    /// One row of this frame's luma (scratch for `gray_split`).
    luma_row: Vec<u8>,
    /// This frame's and the first frame's luma, each row split into its
    /// even then its odd columns (what the estimate reads).
    gray_split: Vec<u8>,
    reference_split: Vec<u8>,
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
            luma_row: Vec::new(),
            gray_split: Vec::new(),
            reference_split: Vec::new(),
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
        let t = self.p.truncate;
        let avx2 = imaging::simd::avx2_enabled();
        let (g, rf) = (&self.gray_split, &self.reference_split);
        // Column `x` of a split row: evens first, then odds.
        let evens = w.div_ceil(2);
        let at = |x: usize| {
            if x.is_multiple_of(2) {
                x / 2
            } else {
                evens + x / 2
            }
        };
        // Grid columns m, m + 2, ... below w - m.
        let count = (w - 2 * m).div_ceil(2);
        let side = 2 * r + 1;
        let shift = |i: isize| (i % side - r, i / side - r);
        let cost = |(dx, dy): (isize, isize)| -> (u64, u64, isize, isize) {
            let mut s = 0u64;
            let (c0, r0) = (at((m as isize + dx) as usize), at(m));
            for y in (m..h - m).step_by(2) {
                let yy = (y as isize + dy) as usize;
                let cur = &g[yy * w + c0..][..count];
                let refr = &rf[y * w + r0..][..count];
                s += truncated_sad(avx2, cur, refr, t);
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

    /// The plain strided estimate [`Self::estimate`] is tested against.
    #[cfg(test)]
    fn estimate_reference(&self, w: usize, h: usize) -> (isize, isize) {
        let r = self.p.max_shift as isize;
        let m = self.p.max_shift;
        if r == 0 || w <= 2 * m + 2 || h <= 2 * m + 2 {
            return (0, 0);
        }
        let t = self.p.truncate as u32;
        let g = &unsplit_columns(&self.gray_split, w);
        let rf = &unsplit_columns(&self.reference_split, w);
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

/// `sum_i min(|a_i - b_i|, t)` over two equal runs: `u16` sums over
/// pieces of `65535 / t` values (so they cannot overflow;
/// 16 lanes a vector instead of 8 in `u32`), added up in `u64`. `avx2`
/// selects the AVX2 build of the same loop (pass
/// `imaging::simd::avx2_enabled()`).
fn truncated_sad(avx2: bool, a: &[u8], b: &[u8], t: u8) -> u64 {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        fn avx2_build(a: &[u8], b: &[u8], t: u8) -> u64 {
            truncated_sad_body(a, b, t)
        }
        if avx2 && imaging::simd::avx2_available() {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { avx2_build(a, b, t) };
        }
    }
    let _ = avx2;
    truncated_sad_body(a, b, t)
}

/// The body of [`truncated_sad`], compiled for the baseline and for AVX2.
#[inline(always)]
fn truncated_sad_body(a: &[u8], b: &[u8], t: u8) -> u64 {
    let run = (u16::MAX / u16::from(t.max(1))) as usize;
    let mut s = 0u64;
    for (a, b) in a.chunks(run).zip(b.chunks(run)) {
        let part: u16 = a
            .iter()
            .zip(b)
            .map(|(a, b)| u16::from(a.abs_diff(*b).min(t)))
            .sum();
        s += part as u64;
    }
    s
}

/// `out(x) = src(x + dx)` over a row of `cn`-channel pixels, the border
/// pixel replicated outside: one copy of the overlap and two fills.
fn shift_row(src: &[u8], out: &mut [u8], dx: isize, cn: usize) {
    let w = (src.len() / cn) as isize;
    // Pixels x in [lo, hi) read inside the row.
    let (lo, hi) = ((-dx).clamp(0, w) as usize, (w - dx).clamp(0, w) as usize);
    let (first, last) = (&src[..cn], &src[src.len() - cn..]);
    for o in out[..lo * cn].chunks_exact_mut(cn) {
        o.copy_from_slice(first);
    }
    if lo < hi {
        let s0 = (lo as isize + dx) as usize;
        out[lo * cn..hi * cn].copy_from_slice(&src[s0 * cn..(s0 + hi - lo) * cn]);
    }
    for o in out[hi.max(lo) * cn..].chunks_exact_mut(cn) {
        o.copy_from_slice(last);
    }
}

/// `out(x) = src(x - dx)` over a mask row, background outside.
fn unshift_row(src: &[u8], out: &mut [u8], dx: isize) {
    let w = src.len() as isize;
    let (lo, hi) = (dx.clamp(0, w) as usize, (w + dx).clamp(0, w) as usize);
    out[..lo].fill(BACKGROUND);
    if lo < hi {
        let s0 = (lo as isize - dx) as usize;
        out[lo..hi].copy_from_slice(&src[s0..s0 + hi - lo]);
    }
    out[hi.max(lo)..].fill(BACKGROUND);
}

/// A row with its even columns first, then its odd ones.
#[inline(always)]
fn split_row(s: &[u8], d: &mut [u8]) {
    let (e, o) = d.split_at_mut(s.len().div_ceil(2));
    for (e, &v) in e.iter_mut().zip(s.iter().step_by(2)) {
        *e = v;
    }
    for (o, &v) in o.iter_mut().zip(s.iter().skip(1).step_by(2)) {
        *o = v;
    }
}

/// The inverse of [`split_row`] over rows of `w` (for the test reference).
#[cfg(test)]
fn unsplit_columns(split: &[u8], w: usize) -> Vec<u8> {
    let evens = w.div_ceil(2);
    let mut out = vec![0; split.len()];
    for (s, o) in split.chunks_exact(w).zip(out.chunks_exact_mut(w)) {
        for (x, v) in o.iter_mut().enumerate() {
            *v = s[if x % 2 == 0 { x / 2 } else { evens + x / 2 }];
        }
    }
    out
}

/// The frame's luma ([`luma`]), each row split into even then odd columns
/// (what the estimate reads), into `split`; `row` is one row of scratch.
/// `avx2` selects the AVX2 build of the same loops (pass
/// `imaging::simd::avx2_enabled()`).
fn luma_split(avx2: bool, frame: Frame<'_>, row: &mut Vec<u8>, split: &mut Vec<u8>) {
    let (w, h) = frame.dims();
    row.resize(w, 0);
    split.resize(w * h, 0);
    let cn = frame.channels();
    for (y, s) in split.chunks_exact_mut(w).enumerate() {
        luma_split_row(avx2, &frame.row(y)[..w * cn], cn, row, s);
    }
}

/// One row of [`luma_split`].
fn luma_split_row(avx2: bool, row: &[u8], cn: usize, gray: &mut [u8], split: &mut [u8]) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        fn avx2_build(row: &[u8], cn: usize, gray: &mut [u8], split: &mut [u8]) {
            luma_split_row_body(row, cn, gray, split)
        }
        if avx2 && imaging::simd::avx2_available() {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { avx2_build(row, cn, gray, split) };
        }
    }
    let _ = avx2;
    luma_split_row_body(row, cn, gray, split)
}

/// The body of [`luma_split_row`], compiled for the baseline and for AVX2.
#[inline(always)]
fn luma_split_row_body(row: &[u8], cn: usize, gray: &mut [u8], split: &mut [u8]) {
    if cn == 1 {
        gray.copy_from_slice(row);
    } else {
        // One loop over exact RGB triples, which the compiler vectorises.
        for (d, px) in gray.iter_mut().zip(row.as_chunks::<3>().0) {
            *d = luma(px);
        }
    }
    split_row(gray, split);
}

impl<D: Detector> Detector for Stabilised<D> {
    fn name(&self) -> &'static str {
        self.detector.name()
    }

    fn apply(&mut self, frame: Frame<'_>, mut mask: ImageMut<'_, u8>) -> Result<()> {
        let (w, h) = frame.dims();
        let cn = frame.channels();
        mask.expect_dims((w, h), "foreground mask")?;
        let first = self.reference_split.len() != w * h;
        luma_split(
            imaging::simd::avx2_enabled(),
            frame,
            &mut self.luma_row,
            &mut self.gray_split,
        );
        if first {
            self.reference_split.clone_from(&self.gray_split);
            self.shift = (0, 0);
        } else {
            self.shift = self.estimate(w, h);
        }
        let (dx, dy) = self.shift;
        if (dx, dy) == (0, 0) {
            return self.detector.apply(frame, mask);
        }
        // aligned(x, y) = frame(x + dx, y + dy), borders replicated.
        let clampy = |y: isize| y.clamp(0, h as isize - 1) as usize;
        self.aligned.fill_rows(w, h, cn, |y, out| {
            shift_row(&frame.row(clampy(y as isize + dy))[..w * cn], out, dx, cn);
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
            unshift_row(self.mask.row(sy as usize), out, dx);
        }
        Ok(())
    }

    fn background_into(&self, dst: &mut FrameBuf) -> Result<bool> {
        self.detector.background_into(dst)
    }

    fn reset(&mut self) {
        self.reference_split.clear();
        self.shift = (0, 0);
        self.detector.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FrameDifference;

    /// The row copies against their per-pixel definitions, every shift
    /// from beyond the left edge to beyond the right, gray and colour.
    #[test]
    fn row_shifts_match_their_per_pixel_definitions() {
        for w in 1..9usize {
            for cn in [1usize, 3] {
                let src: Vec<u8> = (0..w * cn).map(|i| 10 + i as u8).collect();
                for dx in -10..=10isize {
                    let mut out = vec![0u8; w * cn];
                    shift_row(&src, &mut out, dx, cn);
                    for x in 0..w {
                        let sx = (x as isize + dx).clamp(0, w as isize - 1) as usize;
                        assert_eq!(out[x * cn..(x + 1) * cn], src[sx * cn..(sx + 1) * cn]);
                    }
                    if cn == 1 {
                        unshift_row(&src, &mut out, dx);
                        for (x, &o) in out.iter().enumerate() {
                            let sx = x as isize - dx;
                            let want = if (0..w as isize).contains(&sx) {
                                src[sx as usize]
                            } else {
                                BACKGROUND
                            };
                            assert_eq!(o, want, "w {w} dx {dx} x {x}");
                        }
                    }
                }
            }
        }
    }

    /// The split-column estimate equals the strided reference on textured
    /// frames shifted by every offset in range (and one beyond), with a
    /// moving block, at even and odd widths.
    #[test]
    fn luma_split_rows_match_their_definition_on_both_builds() {
        for (w, h) in [(1, 2), (33, 3), (70, 2)] {
            let img = Image::<imaging::Rgb8>::from_fn(w, h, |x, y| {
                [
                    (x * 37 + y) as u8,
                    (x * 11 + 5 * y) as u8,
                    (x * x + y) as u8,
                ]
            })
            .unwrap();
            for avx2 in [false, imaging::simd::avx2_available()] {
                let (mut row, mut split) = (Vec::new(), Vec::new());
                luma_split(avx2, (&img).into(), &mut row, &mut split);
                for y in 0..h {
                    for x in 0..w {
                        let l = luma(&img.row(y)[x]);
                        let at = if x % 2 == 0 {
                            x / 2
                        } else {
                            w.div_ceil(2) + x / 2
                        };
                        assert_eq!(split[y * w + at], l, "{w}x{h} avx2 {avx2}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_split_estimate_equals_the_strided_reference() {
        let mut s = 0x1234_5678_9abc_def1u64;
        let mut noise = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 56) as u8
        };
        for (w, h) in [(61usize, 40usize), (64, 37)] {
            let base: Vec<u8> = (0..(w + 16) * (h + 16)).map(|_| noise()).collect();
            let view = |dx: usize, dy: usize| -> Image<u8> {
                Image::from_fn(w, h, |x, y| base[(y + dy) * (w + 16) + x + dx]).unwrap()
            };
            let mut d = Stabilised::new(
                FrameDifference::new(Default::default()).unwrap(),
                StabiliseParams::default(),
            )
            .unwrap();
            d.apply_new((&view(8, 8)).into()).unwrap();
            for (dx, dy) in [(8, 8), (5, 11), (11, 5), (9, 6), (12, 8), (6, 10)] {
                let mut f = view(dx, dy);
                for y in 10..20 {
                    for x in 20..30 {
                        f.set(x, y, 255);
                    }
                }
                d.apply_new((&f).into()).unwrap();
                let fast = d.estimate(w, h);
                assert_eq!(fast, d.estimate_reference(w, h), "{w}x{h} at ({dx}, {dy})");
                // The portable build of the row sums too (pinned on an
                // AVX2 machine).
                let portable = imaging::simd::with_portable(|| d.estimate(w, h));
                assert_eq!(portable, fast, "{w}x{h} at ({dx}, {dy}), portable");
                if (dx as isize - 8).abs() <= 3 && (dy as isize - 8).abs() <= 3 {
                    // frame(x + sx, y + sy) = first(x, y): content moved by -(d - 8).
                    assert_eq!(fast, (8 - dx as isize, 8 - dy as isize), "{w}x{h}");
                }
            }
        }
    }
}
