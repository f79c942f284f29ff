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
        let (w, cn) = (frame.width(), frame.channels());
        let t = self.params.threshold;
        let three = self.params.three_frame;
        if first || (three && n < 3) {
            mask.fill(0);
        } else {
            let (p1, p2) = (&self.prev1, &self.prev2);
            mask.par_rows_mut()
                .with_min_len(rows_per_task(w))
                .for_each(|(y, m)| {
                    let cur = frame.row(y);
                    let a = &p1[y * w * cn..(y + 1) * w * cn];
                    for (x, mv) in m.iter_mut().enumerate() {
                        let px = &cur[x * cn..(x + 1) * cn];
                        let pa = &a[x * cn..(x + 1) * cn];
                        let mut on = linf(px, pa) >= t;
                        if three {
                            let b = &p2[y * w * cn + x * cn..y * w * cn + (x + 1) * cn];
                            on &= linf(pa, b) >= t;
                        }
                        *mv = if on { 255 } else { 0 };
                    }
                });
        }
        std::mem::swap(&mut self.prev1, &mut self.prev2);
        copy_frame(frame, &mut self.prev1);
        Ok(())
    }

    fn reset(&mut self) {
        self.guard.reset();
    }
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
        let weights: Vec<f32> = (1..=win.len()).map(|k| k as f32 / n as f32).collect();
        mask.par_rows_mut()
            .with_min_len(rows_per_task(w))
            .for_each(|(y, m)| {
                let o = y * w * cn;
                let f1 = &win[0][o..o + w * cn];
                for (x, mv) in m.iter_mut().enumerate() {
                    let p1 = &f1[x * cn..(x + 1) * cn];
                    let mut d = 0f32;
                    for (k, fk) in win.iter().enumerate().skip(1) {
                        d += weights[k] * linf(p1, &fk[o + x * cn..o + (x + 1) * cn]) as f32;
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
