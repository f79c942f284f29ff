//! Median background maintenance over a sliding window of K frames
//! (course notes 001): per-pixel, per-channel median of the last K frames,
//! difference, threshold (optionally with hysteresis), slide the window.
//!
//! O(1) amortised per pixel and frame: each channel of each pixel keeps a
//! 256-bin histogram of its window (u8 counts, so K <= 255), the current
//! median m and the number of window values below m. Sliding the window
//! moves one value out and one in, which moves the median rank by at most
//! one; the median walks bin by bin to its new place, a walk as long as the
//! median's change in value, so no sort of K values is ever done.
//! Memory: 256 + K bytes per channel and pixel.

use crate::Detector;
use crate::error::{Result, param};
use crate::frame::{Frame, FrameBuf, SequenceGuard, rows_per_task};
use imaging::ImageMut;
use rayon::prelude::*;

/// Parameters of [`MedianBackground`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct MedianParams {
    /// K: frames in the window, 1..=255. Default 31.
    pub window: usize,
    /// T (high threshold): foreground if max_c |F_c - median_c| >= T. Default 25.
    pub threshold: f32,
    /// Low hysteresis threshold: pixels >= low that are 8-connected to a
    /// pixel >= T are foreground too. `None` (default): plain threshold.
    pub low_threshold: Option<f32>,
}

impl Default for MedianParams {
    fn default() -> Self {
        MedianParams {
            window: 31,
            threshold: 25.0,
            low_threshold: None,
        }
    }
}

impl MedianParams {
    /// Window `window`, threshold `threshold`, no hysteresis.
    pub fn new(window: usize, threshold: f32) -> Self {
        MedianParams {
            window,
            threshold,
            low_threshold: None,
        }
    }
    /// With hysteresis down to `low`.
    pub fn with_hysteresis(mut self, low: f32) -> Self {
        self.low_threshold = Some(low);
        self
    }
}

/// Median background (see the module docs). The median of an even count is
/// the lower of the two middle values.
///
/// # Example
/// ```
/// use detection::{Detector, MedianBackground, median::MedianParams};
/// let mut d = MedianBackground::new(MedianParams::new(3, 10.0))?;
/// for v in [10u8, 200, 12] {
///     d.apply_new((&imaging::Image::filled(2, 2, v)?).into())?;
/// }
/// let mut bg = detection::FrameBuf::default();
/// d.background_into(&mut bg)?;
/// assert_eq!(bg, detection::FrameBuf::Gray(imaging::Image::filled(2, 2, 12)?)); // median{10,200,12}
/// # Ok::<(), detection::DetectionError>(())
/// ```
#[derive(Debug, Clone)]
pub struct MedianBackground {
    params: MedianParams,
    guard: SequenceGuard,
    hist: Vec<u8>,
    /// (median, count below median) per channel value.
    state: Vec<[u8; 2]>,
    ring: Vec<Vec<u8>>,
    count: usize,
    next: usize,
    score: Vec<f32>,
    /// Flood-fill stack of the hysteresis, reserved for every pixel.
    stack: Vec<u32>,
}

impl MedianBackground {
    /// A median-background model.
    ///
    /// # Errors
    /// `InvalidParameter` if the window is 0 or above 255, or the thresholds
    /// are not positive and finite.
    pub fn new(params: MedianParams) -> Result<Self> {
        if !(1..=255).contains(&params.window) {
            return Err(param(
                "window",
                format!("K must be in 1..=255, got {}", params.window),
            ));
        }
        let ok = |t: f32| t.is_finite() && t > 0.0;
        if !ok(params.threshold) || !params.low_threshold.is_none_or(ok) {
            return Err(param("threshold", "thresholds must be finite and > 0"));
        }
        Ok(MedianBackground {
            params,
            guard: SequenceGuard::default(),
            hist: Vec::new(),
            state: Vec::new(),
            ring: Vec::new(),
            count: 0,
            next: 0,
            score: Vec::new(),
            stack: Vec::new(),
        })
    }
}

/// Moves the median of one histogram to rank `r` (0-based) after an update.
#[inline]
fn rebalance(hist: &[u8], st: &mut [u8; 2], r: usize) {
    let (mut m, mut below) = (st[0] as usize, st[1] as usize);
    while below > r {
        m -= 1;
        below -= hist[m] as usize;
    }
    while below + hist[m] as usize <= r {
        below += hist[m] as usize;
        m += 1;
    }
    *st = [m as u8, below as u8];
}

/// Hysteresis threshold of `score` (row-major, rows of `w`) into `mask`:
/// 255 where the score is `>= high`, or `>= low` and 8-connected through
/// such pixels to one `>= high`; 0 elsewhere. With `low == high` it is a
/// plain threshold. `stack` is reserved for every pixel (each is pushed at
/// most once), so it never grows while the frame size stays.
fn hysteresis_into(
    score: &[f32],
    w: usize,
    low: f32,
    high: f32,
    mut mask: ImageMut<'_, u8>,
    stack: &mut Vec<u32>,
) {
    let h = mask.height();
    for (y, m) in mask.rows_mut().enumerate() {
        for (m, &v) in m.iter_mut().zip(&score[y * w..(y + 1) * w]) {
            *m = if v >= high { 255 } else { 0 };
        }
    }
    if low >= high {
        return;
    }
    stack.clear();
    stack.reserve(w * h);
    for y in 0..h {
        for (x, &m) in mask.row(y).iter().enumerate() {
            if m == 255 {
                stack.push((y * w + x) as u32);
            }
        }
    }
    while let Some(i) = stack.pop() {
        let (x, y) = (i as usize % w, i as usize / w);
        for ny in y.saturating_sub(1)..(y + 2).min(h) {
            let row = mask.row_mut(ny);
            for nx in x.saturating_sub(1)..(x + 2).min(w) {
                if row[nx] == 0 && score[ny * w + nx] >= low {
                    row[nx] = 255;
                    stack.push((ny * w + nx) as u32);
                }
            }
        }
    }
}

impl Detector for MedianBackground {
    fn name(&self) -> &'static str {
        "median"
    }

    fn apply(&mut self, frame: Frame<'_>, mask: ImageMut<'_, u8>) -> Result<()> {
        let (w, h) = frame.dims();
        let cn = frame.channels();
        let k = self.params.window;
        if self.guard.check(frame, &mask)? {
            self.hist.clear();
            self.hist.resize(w * h * cn * 256, 0);
            self.state.clear();
            self.state.resize(w * h * cn, [0, 0]);
            self.ring = vec![vec![0; w * h * cn]; k];
            self.count = 0;
            self.next = 0;
        }
        let empty = self.count == 0;
        let full = self.count == k;
        let new_count = (self.count + 1).min(k);
        let rank = (new_count - 1) / 2;
        self.score.resize(w * h, 0.0);
        let rw = w * cn;
        self.score
            .par_chunks_mut(w)
            .zip(self.hist.par_chunks_mut(rw * 256))
            .zip(self.state.par_chunks_mut(rw))
            .zip(self.ring[self.next].par_chunks_mut(rw))
            .enumerate()
            .with_min_len(rows_per_task(w))
            .for_each(|(y, (((score, hist), state), slot))| {
                let src = frame.row(y);
                for (x, s) in score.iter_mut().enumerate() {
                    let mut d = 0u8;
                    for c in 0..cn {
                        let i = x * cn + c;
                        let v = src[i];
                        let hs = &mut hist[i * 256..(i + 1) * 256];
                        let st = &mut state[i];
                        if empty {
                            hs[v as usize] = 1;
                            *st = [v, 0];
                        } else {
                            d = d.max(v.abs_diff(st[0]));
                            if full {
                                let out = slot[i];
                                hs[out as usize] -= 1;
                                if out < st[0] {
                                    st[1] -= 1;
                                }
                            }
                            hs[v as usize] += 1;
                            if v < st[0] {
                                st[1] += 1;
                            }
                            rebalance(hs, st, rank);
                        }
                        slot[i] = v;
                    }
                    *s = if empty { 0.0 } else { d as f32 };
                }
            });
        self.count = new_count;
        self.next = (self.next + 1) % k;
        let high = self.params.threshold;
        let low = self.params.low_threshold.unwrap_or(high).min(high);
        hysteresis_into(&self.score, w, low, high, mask, &mut self.stack);
        Ok(())
    }

    fn background_into(&self, dst: &mut FrameBuf) -> Result<bool> {
        let Some((w, h, cn)) = self.guard.shape() else {
            return Ok(false);
        };
        dst.fill_rows(w, h, cn, |y, out| {
            for (o, st) in out
                .iter_mut()
                .zip(&self.state[y * w * cn..(y + 1) * w * cn])
            {
                *o = st[0];
            }
        })?;
        Ok(true)
    }

    fn reset(&mut self) {
        self.guard.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// The maintained median equals the sorted-window median of the last K values.
        #[test]
        fn median_matches_sorting(k in 1usize..9, vals in proptest::collection::vec(any::<u8>(), 1..40)) {
            let mut d = MedianBackground::new(MedianParams::new(k, 10.0)).unwrap();
            let mut bg = FrameBuf::default();
            for (n, &v) in vals.iter().enumerate() {
                let img = imaging::Image::filled(1, 1, v).unwrap();
                d.apply_new((&img).into()).unwrap();
                d.background_into(&mut bg).unwrap();
                let mut win: Vec<u8> = vals[(n + 1).saturating_sub(k)..=n].to_vec();
                win.sort_unstable();
                let FrameBuf::Gray(b) = &bg else { panic!("gray in, gray out") };
                prop_assert_eq!(b.get(0, 0), win[(win.len() - 1) / 2]);
            }
        }
    }
}
