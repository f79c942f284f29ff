//! Detectors without a background model: two- and three-frame
//! differencing, the cumulative difference image and moving edges.
//!
//! They respond to change, not to presence: on a uniform object they find
//! the leading and trailing edges (where the object covers or uncovers
//! background), not its inside.

use crate::Detector;
use crate::error::{Result, param};
use crate::frame::{Frame, SequenceGuard, rows_per_task};
use crate::util::{copy_frame, linf, luma};
use imaging::ImageMut;
use rayon::prelude::*;
use std::collections::VecDeque;

/// Parameters of [`FrameDifference`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct FrameDifferenceParams {
    /// T: a pixel moves if max over channels of |I_n - I_{n-1}| >= T. Default
    /// 25, about 10% of the 8-bit range (the survey's suggestion).
    pub threshold: u8,
    /// Three-frame differencing (Kameda and Minoh 1996): the mask of frame
    /// n marks the object of frame n - 1, |I_n - I_{n-1}| >= T AND
    /// |I_{n-1} - I_{n-2}| >= T, which drops the uncovered background that
    /// two-frame differencing also marks (one frame of latency).
    pub three_frame: bool,
}

impl Default for FrameDifferenceParams {
    fn default() -> Self {
        FrameDifferenceParams {
            threshold: 25,
            three_frame: false,
        }
    }
}

impl FrameDifferenceParams {
    /// Threshold `threshold`, two- or three-frame.
    pub fn new(threshold: u8, three_frame: bool) -> Self {
        FrameDifferenceParams {
            threshold,
            three_frame,
        }
    }
}

/// Frame differencing: B_n = max_c |I_n - I_{n-1}| >= T, or, three-frame,
/// B_n = (|I_n - I_{n-1}| >= T) AND (|I_{n-1} - I_{n-2}| >= T), the object
/// at frame n - 1. Frame 0 (and frame 1, three-frame) gives an empty mask.
///
/// See [`Detector`] for an example.
#[derive(Debug, Clone)]
pub struct FrameDifference {
    params: FrameDifferenceParams,
    guard: SequenceGuard,
    prev1: Vec<u8>,
    prev2: Vec<u8>,
}

impl FrameDifference {
    /// A differencing detector.
    ///
    /// # Errors
    /// `InvalidParameter` if `threshold` is 0 (every pixel would move).
    pub fn new(params: FrameDifferenceParams) -> Result<Self> {
        if params.threshold == 0 {
            return Err(param("threshold", "must be at least 1"));
        }
        Ok(FrameDifference {
            params,
            guard: SequenceGuard::default(),
            prev1: Vec::new(),
            prev2: Vec::new(),
        })
    }
}

impl Detector for FrameDifference {
    fn name(&self) -> &'static str {
        if self.params.three_frame {
            "diff3"
        } else {
            "diff2"
        }
    }

    fn apply(&mut self, frame: Frame<'_>, mut mask: ImageMut<'_, u8>) -> Result<()> {
        let first = self.guard.check(frame, &mask)?;
        let n = self.guard.frames();
        let (w, h) = frame.dims();
        let rw = w * frame.channels();
        let t = self.params.threshold;
        let three = self.params.three_frame;
        if first {
            self.prev1.clear();
            self.prev1.resize(rw * h, 0);
            self.prev2.clear();
            self.prev2.resize(rw * h, 0);
        }
        // prev1 = I_{n-1}, prev2 = I_{n-2}. After the swap `last` is I_{n-1}
        // and `dst` holds I_{n-2}; each row of `dst` is read (three-frame)
        // and then overwritten with the current frame's row in the same
        // pass, so that afterwards prev1 = I_n and prev2 = I_{n-1}.
        std::mem::swap(&mut self.prev1, &mut self.prev2);
        let (dst, last) = (&mut self.prev1, &self.prev2);
        let empty = first || (three && n < 3);
        let cn = frame.channels();
        let row = |y: usize, m: &mut [u8], d: &mut [u8]| {
            let cur = frame.row(y);
            let a = &last[y * rw..(y + 1) * rw];
            if empty {
                m.fill(0);
            } else if three {
                diff3_row(cur, a, d, m, cn, t);
            } else {
                diff_row(cur, a, m, cn, t);
            }
            d.copy_from_slice(cur);
        };
        if w * h >= PAR_MIN_PIXELS {
            let band = (DIFF_BAND_PIXELS / w.max(1)).max(1);
            mask.par_rows_mut()
                .zip(dst.par_chunks_mut(rw))
                .with_min_len(band)
                .for_each(|((y, m), d)| row(y, m, d));
        } else {
            for (y, d) in dst.chunks_exact_mut(rw).enumerate() {
                row(y, mask.row_mut(y), d);
            }
        }
        Ok(())
    }

    fn reset(&mut self) {
        self.guard.reset();
    }
}

/// Frames with fewer pixels are differenced on one thread: the pass is a
/// few microseconds, less than waking a pool.
const PAR_MIN_PIXELS: usize = 1 << 18;
/// Pixels per rayon task of a differencing pass on a large frame.
const DIFF_BAND_PIXELS: usize = 1 << 16;

/// `m = 255` where max over channels |a - b| >= t, else 0, for one row of
/// `cn` (1 or 3) interleaved channels: branch-free u8 arithmetic the compiler
/// vectorises (blocks of 16 pixels for colour).
#[inline]
fn diff_row(a: &[u8], b: &[u8], m: &mut [u8], cn: usize, t: u8) {
    if cn == 1 {
        for ((m, &a), &b) in m.iter_mut().zip(a).zip(b) {
            *m = ((a.abs_diff(b) >= t) as u8).wrapping_neg();
        }
    } else {
        linf3_row(a, b, m, |d, m| *m = ((d >= t) as u8).wrapping_neg());
    }
}

/// Three-frame rule for one row: (L_inf(cur - a) >= t) AND (L_inf(a - b) >= t),
/// written into `m`.
#[inline]
fn diff3_row(cur: &[u8], a: &[u8], b: &[u8], m: &mut [u8], cn: usize, t: u8) {
    diff_row(cur, a, m, cn, t);
    if cn == 1 {
        for ((m, &a), &b) in m.iter_mut().zip(a).zip(b) {
            *m &= ((a.abs_diff(b) >= t) as u8).wrapping_neg();
        }
    } else {
        linf3_row(a, b, m, |d, m| *m &= ((d >= t) as u8).wrapping_neg());
    }
}

/// Calls `f(max_c |a - b|, &mut m[x])` for each pixel of an RGB row, 16
/// pixels per block so the differences of a block are one vector operation.
#[inline(always)]
fn linf3_row(a: &[u8], b: &[u8], m: &mut [u8], f: impl Fn(u8, &mut u8)) {
    const N: usize = 16;
    let mut ac = a.chunks_exact(3 * N);
    let mut bc = b.chunks_exact(3 * N);
    let mut mc = m.chunks_exact_mut(N);
    for ((a, b), m) in (&mut ac).zip(&mut bc).zip(&mut mc) {
        let mut d = [0u8; 3 * N];
        for i in 0..3 * N {
            d[i] = a[i].abs_diff(b[i]);
        }
        for (i, mv) in m.iter_mut().enumerate() {
            f(d[3 * i].max(d[3 * i + 1]).max(d[3 * i + 2]), mv);
        }
    }
    let (a, b) = (ac.remainder(), bc.remainder());
    for (x, mv) in mc.into_remainder().iter_mut().enumerate() {
        f(linf(&a[3 * x..3 * x + 3], &b[3 * x..3 * x + 3]), mv);
    }
}

/// Plain per-pixel frame differencing for tests: the mask of `cur` against
/// `p1` (and `p2`, three-frame), all `w * h * cn` contiguous.
#[cfg(test)]
fn difference_reference(cur: &[u8], p1: &[u8], p2: Option<&[u8]>, cn: usize, t: u8) -> Vec<u8> {
    (0..cur.len() / cn)
        .map(|i| {
            let px = |f: &[u8]| f[i * cn..(i + 1) * cn].to_vec();
            let mut on = linf(&px(cur), &px(p1)) >= t;
            if let Some(p2) = p2 {
                on &= linf(&px(p1), &px(p2)) >= t;
            }
            if on { 255 } else { 0 }
        })
        .collect()
}

/// Parameters of [`CumulativeDifference`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct CumulativeDifferenceParams {
    /// n: frames in the window (>= 2). Default 5.
    pub frames: usize,
    /// Threshold on d_cum (gray levels). Default 25.
    pub threshold: f32,
}

impl Default for CumulativeDifferenceParams {
    fn default() -> Self {
        CumulativeDifferenceParams {
            frames: 5,
            threshold: 25.0,
        }
    }
}

impl CumulativeDifferenceParams {
    /// Window of `frames`, threshold `threshold`.
    pub fn new(frames: usize, threshold: f32) -> Self {
        CumulativeDifferenceParams { frames, threshold }
    }
}

/// Cumulative difference image over a sliding window of the last n frames
/// f_1 (oldest) .. f_n (current): d_cum = sum_{k=2..n} (k/n) |f_1 - f_k|
/// (course notes 001; recent frames weigh more), B = d_cum >= T. It marks
/// the path of the object over the window, from its position in f_1 to
/// the current one. Until n frames are seen the window is what there is.
#[derive(Debug, Clone)]
pub struct CumulativeDifference {
    params: CumulativeDifferenceParams,
    guard: SequenceGuard,
    window: VecDeque<Vec<u8>>,
}

impl CumulativeDifference {
    /// A cumulative-difference detector.
    ///
    /// # Errors
    /// `InvalidParameter` if `frames < 2` or the threshold is not positive and finite.
    pub fn new(params: CumulativeDifferenceParams) -> Result<Self> {
        if params.frames < 2 {
            return Err(param("frames", "the window needs at least 2 frames"));
        }
        if !(params.threshold.is_finite() && params.threshold > 0.0) {
            return Err(param("threshold", "must be finite and > 0"));
        }
        Ok(CumulativeDifference {
            params,
            guard: SequenceGuard::default(),
            window: VecDeque::new(),
        })
    }
}

impl Detector for CumulativeDifference {
    fn name(&self) -> &'static str {
        "cumulative"
    }

    fn apply(&mut self, frame: Frame<'_>, mut mask: ImageMut<'_, u8>) -> Result<()> {
        if self.guard.check(frame, &mask)? {
            self.window.clear();
        }
        let n = self.params.frames;
        let mut buf = if self.window.len() == n {
            self.window.pop_front().unwrap_or_default()
        } else {
            Vec::new()
        };
        copy_frame(frame, &mut buf);
        self.window.push_back(buf);
        let (w, cn) = (frame.width(), frame.channels());
        let t = self.params.threshold;
        let win = &self.window;
        // Weight of the k-th frame of the window (0-based): (k + 1) / n.
        let weight = |k: usize| (k + 1) as f32 / n as f32;
        mask.par_rows_mut()
            .with_min_len(rows_per_task(w))
            .for_each(|(y, m)| {
                let o = y * w * cn;
                let f1 = &win[0][o..o + w * cn];
                for (x, mv) in m.iter_mut().enumerate() {
                    let p1 = &f1[x * cn..(x + 1) * cn];
                    let mut d = 0f32;
                    for (k, fk) in win.iter().enumerate().skip(1) {
                        d += weight(k) * linf(p1, &fk[o + x * cn..o + (x + 1) * cn]) as f32;
                    }
                    *mv = if d >= t { 255 } else { 0 };
                }
            });
        Ok(())
    }

    fn reset(&mut self) {
        self.guard.reset();
        self.window.clear();
    }
}

/// Parameters of [`MovingEdges`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct MovingEdgesParams {
    /// T: a pixel is a moving edge if sqrt((S / 8) D) >= T, the geometric mean
    /// of the Sobel L1 magnitude S scaled to 0..255 and the difference D.
    /// Default 25.
    pub threshold: f32,
}

impl Default for MovingEdgesParams {
    fn default() -> Self {
        MovingEdgesParams { threshold: 25.0 }
    }
}

impl MovingEdgesParams {
    /// Threshold `threshold`.
    pub fn new(threshold: f32) -> Self {
        MovingEdgesParams { threshold }
    }
}

/// Moving edges: d_med = S * D with S the Sobel magnitude (|gx| + |gy|) of
/// the current frame's luma and D = max over channels |I_n - I_{n-1}|;
/// B = (S / 8) D >= T². Only edges that move respond: a static edge has
/// D = 0, a changing flat area has S = 0.
#[derive(Debug, Clone)]
pub struct MovingEdges {
    params: MovingEdgesParams,
    guard: SequenceGuard,
    prev: Vec<u8>,
    gray: Vec<u8>,
    edges: Vec<u16>,
    gx: imaging::Image<i16>,
    gy: imaging::Image<i16>,
}

impl MovingEdges {
    /// A moving-edge detector.
    ///
    /// # Errors
    /// `InvalidParameter` if the threshold is not positive and finite.
    pub fn new(params: MovingEdgesParams) -> Result<Self> {
        if !(params.threshold.is_finite() && params.threshold > 0.0) {
            return Err(param("threshold", "must be finite and > 0"));
        }
        Ok(MovingEdges {
            params,
            guard: SequenceGuard::default(),
            prev: Vec::new(),
            gray: Vec::new(),
            edges: Vec::new(),
            gx: imaging::Image::new(1, 1)?,
            gy: imaging::Image::new(1, 1)?,
        })
    }
}

impl Detector for MovingEdges {
    fn name(&self) -> &'static str {
        "moving_edges"
    }

    fn apply(&mut self, frame: Frame<'_>, mut mask: ImageMut<'_, u8>) -> Result<()> {
        let first = self.guard.check(frame, &mask)?;
        let (w, h) = frame.dims();
        let cn = frame.channels();
        if first {
            mask.fill(0);
        } else {
            self.gray.clear();
            for y in 0..h {
                self.gray.extend(frame.row(y).chunks_exact(cn).map(luma));
            }
            // S = |gx| + |gy| of imaging's 3x3 Sobel, borders replicated.
            let gray = imaging::ImageRef::from_slice(&self.gray, w, h, w)?;
            self.gx.ensure_size(w, h)?;
            self.gy.ensure_size(w, h)?;
            let rep = imaging::Border::Replicate;
            imaging::edges::sobel_into(gray, self.gx.as_mut(), 1, 0, 3, rep)?;
            imaging::edges::sobel_into(gray, self.gy.as_mut(), 0, 1, 3, rep)?;
            self.edges.clear();
            self.edges.extend(
                self.gx
                    .as_slice()
                    .iter()
                    .zip(self.gy.as_slice())
                    .map(|(a, b)| a.unsigned_abs() + b.unsigned_abs()),
            );
            let t2 = self.params.threshold * self.params.threshold;
            let (prev, edges) = (&self.prev, &self.edges);
            mask.par_rows_mut()
                .with_min_len(rows_per_task(w))
                .for_each(|(y, m)| {
                    let cur = frame.row(y);
                    for (x, mv) in m.iter_mut().enumerate() {
                        let i = y * w + x;
                        let d =
                            linf(&cur[x * cn..(x + 1) * cn], &prev[i * cn..(i + 1) * cn]) as f32;
                        *mv = if edges[i] as f32 / 8.0 * d >= t2 {
                            255
                        } else {
                            0
                        };
                    }
                });
        }
        copy_frame(frame, &mut self.prev);
        Ok(())
    }

    fn reset(&mut self) {
        self.guard.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Frame;
    use imaging::{Image, Rect};

    fn noise(w: usize, h: usize, seed: u64) -> Image<u8> {
        let mut z = seed | 1;
        Image::from_fn(w, h, |_, _| {
            z ^= z << 13;
            z ^= z >> 7;
            z ^= z << 17;
            // Many values near each other so differences straddle T.
            if z.is_multiple_of(3) {
                (z >> 8) as u8
            } else {
                100 + (z >> 20) as u8 % 40
            }
        })
        .unwrap()
    }

    /// The row kernels equal the per-pixel reference on strided views of
    /// odd sizes, gray and colour, two- and three-frame, including a frame
    /// large enough for the parallel path.
    #[test]
    fn optimised_equals_reference() {
        for &(w, h) in &[(1, 5), (5, 1), (17, 3), (37, 9), (1030, 260)] {
            for colour in [false, true] {
                if colour && w > 100 {
                    continue;
                }
                for three in [false, true] {
                    let t = 20;
                    let mut det =
                        FrameDifference::new(FrameDifferenceParams::new(t, three)).unwrap();
                    let mut hist: Vec<Vec<u8>> = Vec::new();
                    for s in 0..6u64 {
                        let big = noise(w + 3, h, s * 7 + w as u64);
                        let col = big.map(|v| [v, v.wrapping_mul(3), 255 - v / 2]);
                        let gv = big.view(Rect::new(3, 0, w, h)).unwrap();
                        let cv = col.view(Rect::new(1, 0, w, h)).unwrap();
                        let frame: Frame = if colour { cv.into() } else { gv.into() };
                        let cur: Vec<u8> = (0..h).flat_map(|y| frame.row(y).to_vec()).collect();
                        let mask = det.apply_new(frame).unwrap();
                        let cn = frame.channels();
                        let want = match (hist.len(), three) {
                            (0, _) | (1, true) => vec![0; w * h],
                            (n, false) => difference_reference(&cur, &hist[n - 1], None, cn, t),
                            (n, true) => {
                                difference_reference(&cur, &hist[n - 1], Some(&hist[n - 2]), cn, t)
                            }
                        };
                        assert_eq!(
                            mask.as_slice(),
                            &want[..],
                            "{w}x{h} colour={colour} three={three} frame {s}"
                        );
                        hist.push(cur);
                    }
                }
            }
        }
    }

    #[test]
    fn hand_made_gray_and_colour() {
        // Gray: |30 - 5| = 25 >= 25 moves, |29 - 5| = 24 does not.
        let mut d = FrameDifference::new(Default::default()).unwrap();
        let a = Image::from_vec(3, 1, vec![5u8, 5, 200]).unwrap();
        let b = Image::from_vec(3, 1, vec![30u8, 29, 175]).unwrap();
        d.apply_new((&a).into()).unwrap();
        assert_eq!(d.apply_new((&b).into()).unwrap().as_slice(), &[255, 0, 255]);
        // Colour: only the largest channel difference counts.
        let mut d = FrameDifference::new(Default::default()).unwrap();
        let a = Image::from_vec(2, 1, vec![[0u8, 0, 0], [0, 0, 0]]).unwrap();
        let b = Image::from_vec(2, 1, vec![[24u8, 24, 24], [0, 0, 25]]).unwrap();
        d.apply_new((&a).into()).unwrap();
        assert_eq!(d.apply_new((&b).into()).unwrap().as_slice(), &[0, 255]);
    }
}
