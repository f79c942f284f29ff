//! Pyramidal Lucas-Kanade point tracking (Bouguet 2000, "Pyramidal
//! implementation of the Lucas Kanade feature tracker"; course notes 001
//! and 000), step for step OpenCV's `calcOpticalFlowPyrLK`
//! (`video/src/lkpyramid.cpp`, `LKTrackerInvoker`), in `f32` with exact
//! bilinear weights where OpenCV uses 14-bit fixed point.
//!
//! Per point, from the coarsest level `L` to 0, with `u = p / 2^L` the
//! point and `v` the estimate at that level (the guess or `u` at the top,
//! twice the previous level's estimate below):
//! 1. sample the previous patch `I` and its gradients `Ix, Iy` on the
//!    `w x w` window centred on `u`, and `G = sum [Ix^2, IxIy; IxIy, Iy^2]`;
//!    lose the point (at level 0; skip the level above) when
//!    `lambda_min(G) / (1024 N) < minEigThreshold` or `det G` vanishes;
//! 2. iterate `b = sum (J(v + x) - I(x)) [Ix, Iy]`, `delta = -G^-1 b`,
//!    `v += delta` until `|delta| <= epsilon` or `max_iter` steps; like
//!    OpenCV, when two steps cancel (`|delta + delta_prev| < 0.01` per
//!    axis) take half the last one back and stop (an oscillation);
//! 3. at level 0 the error is the mean `|J(v + x) - I(x)|` over the window.
//!
//! `G` is computed once per point and level: the gradients are those of
//! the previous frame, so no gradient of the current frame is sampled in
//! the loop (nor built: a frame's gradients are built when it is first
//! tracked from).
//!
//! Speed (issue 9: at least as fast as OpenCV): the pyramids are kept as
//! OpenCV keeps them, `u8` intensities and raw `i16` Scharr sums (a
//! quarter and a half of the `f32` bytes, so a frame is prepared with
//! little memory traffic), converted exactly to `f32` as they are sampled;
//! the per-point loops are `lanes`: 8 x `f32` in whole
//! vectors, compiled for AVX2 (runtime dispatch) and portably with the same
//! operations in the same order, so both builds and any thread count give
//! bit-identical results, equal to the plain `f32` kernels. Measured by
//! `cargo xtask compare --points-only --runs 15` (Grove2 640x480, 2 shared
//! cores, fastest of 15): see the README's sparse-flow table.

use imaging::{ImageRef, Point2};
use rayon::prelude::*;

use super::frame_pyramid::CompactPyramid;
use super::lanes::{self, Lanes, Portable};
use super::params::LkParams;
use super::patch::padded_stride;
use super::types::{PointStatus, SparseFlow, TrackedPoint};
use crate::error::FlowError;

/// OpenCV's fixed-point gradient scale squared (`32^2`): `minEigThreshold`
/// and the determinant test are on `G / 1024`.
const CV_GRAD_SCALE2: f32 = 1024.0;

/// Points per parallel task (and per scratch set).
const CHUNK: usize = 16;

/// Reusable buffers of one task: the previous patch, its gradients and the
/// current patch, `win` rows of [`padded_stride`]`(win)` each (zero tails:
/// every row is whole vectors).
#[derive(Debug, Clone, Default)]
struct Scratch {
    i: Vec<f32>,
    gx: Vec<f32>,
    gy: Vec<f32>,
}

impl Scratch {
    fn fit(&mut self, n: usize) {
        for v in [&mut self.i, &mut self.gx, &mut self.gy] {
            v.resize(n, 0.0);
        }
    }
}

/// Pyramidal Lucas-Kanade tracker: a reusable workspace that keeps the two
/// latest frames' pyramids and gradients, so each frame is prepared once
/// (when pushed) and serves as "next" for one pair and "previous" for the
/// following one; the per-point buffers are kept too, so tracking allocates
/// nothing once warmed up.
///
/// Points are tracked in parallel (rayon, chunks of points); each point is
/// computed by one task with the same arithmetic, so results do not depend
/// on the thread count.
///
/// # Example
/// ```
/// use flow::sparse::{LkParams, PyramidLk, SparseFlow};
/// use imaging::{Image, Point2};
/// let tex = |x: f32, y: f32| 128.0 + 50.0 * (0.31 * x + 0.1 * y).sin() + 50.0 * (0.23 * y - 0.05 * x).cos();
/// let f0 = Image::<u8>::from_fn(96, 80, |x, y| tex(x as f32, y as f32).round() as u8)?;
/// let f1 = Image::<u8>::from_fn(96, 80, |x, y| tex(x as f32 + 2.5, y as f32 - 1.5).round() as u8)?;
/// let mut lk = PyramidLk::new(LkParams::default())?;
/// let out = lk.track_pair(f0.as_ref(), f1.as_ref(), &[Point2::new(48.0, 40.0)])?;
/// // f1(x, y) = f0(x + 2.5, y - 1.5): content moved by (-2.5, +1.5).
/// assert!((out[0].pt.x - 45.5).abs() < 0.1 && (out[0].pt.y - 41.5).abs() < 0.1);
/// # Ok::<(), flow::FlowError>(())
/// ```
#[derive(Debug, Clone)]
pub struct PyramidLk {
    params: LkParams,
    pyr: [CompactPyramid; 2],
    /// Index in `pyr` of the current (newest) frame.
    cur: usize,
    frames: usize,
    scratch: Vec<Scratch>,
}

impl PyramidLk {
    /// A tracker with `params`.
    ///
    /// # Errors
    /// [`FlowError::InvalidParameter`] as [`LkParams::validate`].
    pub fn new(params: LkParams) -> Result<Self, FlowError> {
        params.validate()?;
        Ok(PyramidLk {
            params,
            pyr: [CompactPyramid::default(), CompactPyramid::default()],
            cur: 0,
            frames: 0,
            scratch: Vec::new(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &LkParams {
        &self.params
    }

    /// Forgets the frames (the buffers are kept): the next frame may have
    /// another size.
    pub fn reset(&mut self) {
        self.frames = 0;
    }

    /// Frames pushed since creation or the last [`PyramidLk::reset`].
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Tracks `points` from `prev` to `next` in one call (resets the
    /// stream, pushes both frames): `cv2.calcOpticalFlowPyrLK(prev, next,
    /// points, None)`.
    ///
    /// # Errors
    /// As [`SparseFlow::push_frame`] and [`SparseFlow::track_into`].
    pub fn track_pair(
        &mut self,
        prev: ImageRef<'_, u8>,
        next: ImageRef<'_, u8>,
        points: &[Point2],
    ) -> Result<Vec<TrackedPoint>, FlowError> {
        self.reset();
        self.push_frame(prev)?;
        self.push_frame(next)?;
        let mut out = Vec::with_capacity(points.len());
        self.track_into(points, None, &mut out)?;
        Ok(out)
    }

    fn run(
        &mut self,
        backward: bool,
        points: &[Point2],
        guesses: Option<&[Point2]>,
        out: &mut Vec<TrackedPoint>,
    ) -> Result<(), FlowError> {
        if self.frames < 2 {
            return Err(FlowError::NotEnoughFrames {
                frames: self.frames,
            });
        }
        if points.is_empty() {
            return Err(FlowError::NoPoints {
                what: "PyramidLk::track_into",
            });
        }
        if let Some(g) = guesses
            && g.len() != points.len()
        {
            return Err(FlowError::LengthMismatch {
                what: "PyramidLk::track_into",
                left: points.len(),
                right: g.len(),
            });
        }
        let from_slot = if backward { self.cur } else { 1 - self.cur };
        self.pyr[from_slot].build_gradients()?;
        let (from, to) = (&self.pyr[from_slot], &self.pyr[1 - from_slot]);
        let nchunks = points.len().div_ceil(CHUNK);
        if self.scratch.len() < nchunks {
            self.scratch.resize(nchunks, Scratch::default());
        }
        let win2 = self.params.win_size * padded_stride(self.params.win_size);
        out.clear();
        out.resize(points.len(), TrackedPoint::default());
        let params = &self.params;
        let task = |(k, (o, s)): (usize, (&mut [TrackedPoint], &mut Scratch))| {
            s.fit(win2);
            let base = k * CHUNK;
            let pts = &points[base..base + o.len()];
            let gs = guesses.map(|g| &g[base..base + o.len()]);
            track_chunk(from, to, pts, gs, params, s, o);
        };
        let scratch = &mut self.scratch[..nchunks];
        if nchunks > 1 && rayon::current_num_threads() > 1 {
            out.par_chunks_mut(CHUNK)
                .zip(scratch.par_iter_mut())
                .enumerate()
                .for_each(task);
        } else {
            out.chunks_mut(CHUNK)
                .zip(scratch.iter_mut())
                .enumerate()
                .for_each(task);
        }
        Ok(())
    }
}

impl SparseFlow for PyramidLk {
    fn name(&self) -> &'static str {
        "pyrlk"
    }

    /// Builds the frame's pyramid into the buffers of the frame before the
    /// previous one (so nothing is rebuilt and, once both buffers have the
    /// frame size, nothing is allocated); its gradients are built when it
    /// is first tracked from (the next frame's forward tracking or a
    /// backward tracking), since tracking *to* a frame never reads them.
    ///
    /// # Errors
    /// [`FlowError::WindowTooLarge`] if the window is wider or taller than
    /// the frame, [`FlowError::FrameSizeChanged`] if the frame differs in
    /// size from the previous one (call [`PyramidLk::reset`] first).
    fn push_frame(&mut self, frame: ImageRef<'_, u8>) -> Result<(), FlowError> {
        let (w, h) = frame.dims();
        let win = self.params.win_size;
        if win > w || win > h {
            return Err(FlowError::WindowTooLarge {
                window: win,
                width: w,
                height: h,
            });
        }
        if self.frames > 0 && self.pyr[self.cur].dims() != (w, h) {
            return Err(FlowError::FrameSizeChanged {
                expected: self.pyr[self.cur].dims(),
                got: (w, h),
            });
        }
        let slot = 1 - self.cur;
        self.pyr[slot].build_images(frame, self.params.max_level, win)?;
        self.cur = slot;
        self.frames += 1;
        Ok(())
    }

    fn track_into(
        &mut self,
        points: &[Point2],
        guesses: Option<&[Point2]>,
        out: &mut Vec<TrackedPoint>,
    ) -> Result<(), FlowError> {
        self.run(false, points, guesses, out)
    }

    fn track_backward_into(
        &mut self,
        points: &[Point2],
        guesses: Option<&[Point2]>,
        out: &mut Vec<TrackedPoint>,
    ) -> Result<(), FlowError> {
        self.run(true, points, guesses, out)
    }
}

/// Whether the AVX2 build runs (the CPU has it and no test pinned the
/// portable build).
fn use_avx2() -> bool {
    #[cfg(any(test, feature = "reference"))]
    if FORCE_PORTABLE.load(std::sync::atomic::Ordering::Relaxed) {
        return false;
    }
    imaging::simd::avx2_available()
}

/// Pins the portable build (tests compare the two builds).
#[cfg(any(test, feature = "reference"))]
pub(crate) static FORCE_PORTABLE: std::sync::atomic::AtomicBool =
    std::sync::atomic::AtomicBool::new(false);

/// Tracks a chunk of points: the same code compiled for AVX2 when the CPU
/// has it (wider vectors for the lane sums; no FMA, so both builds round
/// identically) and for the baseline otherwise.
fn track_chunk(
    from: &CompactPyramid,
    to: &CompactPyramid,
    pts: &[Point2],
    guesses: Option<&[Point2]>,
    prm: &LkParams,
    s: &mut Scratch,
    out: &mut [TrackedPoint],
) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        fn avx2(
            from: &CompactPyramid,
            to: &CompactPyramid,
            pts: &[Point2],
            guesses: Option<&[Point2]>,
            prm: &LkParams,
            s: &mut Scratch,
            out: &mut [TrackedPoint],
        ) {
            track_chunk_impl::<lanes::Avx>(from, to, pts, guesses, prm, s, out);
        }
        if use_avx2() {
            // SAFETY: the CPU supports AVX2, checked by `use_avx2`.
            unsafe { avx2(from, to, pts, guesses, prm, s, out) };
            return;
        }
    }
    track_chunk_impl::<Portable>(from, to, pts, guesses, prm, s, out);
}

#[inline(always)]
fn track_chunk_impl<L: Lanes>(
    from: &CompactPyramid,
    to: &CompactPyramid,
    pts: &[Point2],
    guesses: Option<&[Point2]>,
    prm: &LkParams,
    s: &mut Scratch,
    out: &mut [TrackedPoint],
) {
    for (i, o) in out.iter_mut().enumerate() {
        *o = track_point::<L>(from, to, pts[i], guesses.map(|g| g[i]), prm, s);
    }
}

/// Whether a window with top-left corner `(x0, y0)` is too far outside a
/// `w x h` level to be sampled: OpenCV's test (`iprevPt.x < -winSize.width
/// || iprevPt.x >= cols`, same for y), i.e. at most the window's width of
/// padding.
fn window_outside(x0: f32, y0: f32, win: usize, w: usize, h: usize) -> bool {
    let (fx, fy, win) = (x0.floor(), y0.floor(), win as f32);
    fx < -win || fx >= w as f32 || fy < -win || fy >= h as f32
}

/// One point through the pyramid (see the module docs).
#[inline(always)]
fn track_point<L: Lanes>(
    from: &CompactPyramid,
    to: &CompactPyramid,
    p: Point2,
    guess: Option<Point2>,
    prm: &LkParams,
    s: &mut Scratch,
) -> TrackedPoint {
    let lost = |pt, status| TrackedPoint {
        pt,
        status,
        error: 0.0,
    };
    let finite = |q: Point2| q.x.is_finite() && q.y.is_finite();
    if !finite(p) || guess.is_some_and(|g| !finite(g)) {
        return lost(p, PointStatus::NotFinite);
    }
    let (w0, h0) = from.dims();
    if p.x < 0.0 || p.y < 0.0 || p.x > (w0 - 1) as f32 || p.y > (h0 - 1) as f32 {
        return lost(p, PointStatus::OutsideImage);
    }
    let win = prm.win_size;
    let stride = padded_stride(win);
    let half = prm.half() as f32;
    let n = (win * win) as f32;
    let eps2 = prm.epsilon * prm.epsilon;
    let top = from.len().min(to.len()) - 1;
    let mut status = PointStatus::Tracked;
    let mut error = 0.0;
    let mut next = p;
    for level in (0..=top).rev() {
        let scale = 1.0 / (1u32 << level) as f32;
        let u = Point2::new(p.x * scale, p.y * scale);
        next = if level == top {
            guess.map_or(u, |g| Point2::new(g.x * scale, g.y * scale))
        } else {
            Point2::new(next.x * 2.0, next.y * 2.0)
        };
        let lf = from.level(level);
        let lt = to.level(level);
        let (w, h) = lf.dims();
        let (x0, y0) = (u.x - half, u.y - half);
        if window_outside(x0, y0, win, w, h) {
            if level == 0 {
                status = PointStatus::OutsideImage;
            }
            continue;
        }
        debug_assert!(from.has_gradients());
        let (im, pad) = lf.image();
        let (gx, gy) = lf.grads();
        // Every window `window_outside` lets through lies in the padded
        // buffer (`FramePyramid::build`'s padding), so `None` is not
        // expected: it is handled as a window outside the level.
        let Some(at) = lanes::in_buffer(im.dims(), pad, x0, y0, win, stride) else {
            if level == 0 {
                status = PointStatus::OutsideImage;
            }
            continue;
        };
        let (a11, a12, a22) = lanes::template::<L>(
            (im, gx, gy),
            &at,
            win,
            stride,
            &mut s.i,
            &mut s.gx,
            &mut s.gy,
        );
        let det = a11 * a22 - a12 * a12;
        let min_eig = (a22 + a11 - ((a11 - a22) * (a11 - a22) + 4.0 * a12 * a12).sqrt())
            / (2.0 * n * CV_GRAD_SCALE2);
        if level == 0 && prm.get_min_eigenvals {
            error = min_eig;
        }
        if min_eig < prm.min_eig_threshold || det / (CV_GRAD_SCALE2 * CV_GRAD_SCALE2) < f32::EPSILON
        {
            if level == 0 {
                status = PointStatus::Flat;
            }
            continue;
        }
        let inv_det = 1.0 / det;
        let (wt, ht) = lt.dims();
        let (jm, jpad) = lt.image();
        let mut q = Point2::new(next.x - half, next.y - half);
        let mut prev_delta = (0.0f32, 0.0f32);
        for it in 0..prm.max_iter {
            let at = if window_outside(q.x, q.y, win, wt, ht) {
                None
            } else {
                lanes::in_buffer(jm.dims(), jpad, q.x, q.y, win, stride)
            };
            // `None` past the level, or for a non-finite estimate.
            let Some(at) = at else {
                if level == 0 {
                    status = PointStatus::LeftImage;
                }
                break;
            };
            let (b1, b2) = lanes::mismatch::<L>(jm, &at, win, stride, (&s.i, &s.gx, &s.gy));
            let delta = (
                (a12 * b2 - a22 * b1) * inv_det,
                (a12 * b1 - a11 * b2) * inv_det,
            );
            q.x += delta.0;
            q.y += delta.1;
            next = Point2::new(q.x + half, q.y + half);
            if delta.0 * delta.0 + delta.1 * delta.1 <= eps2 {
                break;
            }
            if it > 0
                && (delta.0 + prev_delta.0).abs() < 0.01
                && (delta.1 + prev_delta.1).abs() < 0.01
            {
                next.x -= delta.0 * 0.5;
                next.y -= delta.1 * 0.5;
                break;
            }
            prev_delta = delta;
        }
    }
    if status.is_tracked() {
        let (wt, ht) = to.dims();
        let q = Point2::new(next.x - half, next.y - half);
        let (jm, jpad) = to.level(0).image();
        let at = lanes::in_buffer(jm.dims(), jpad, q.x, q.y, win, stride);
        match at {
            Some(at)
                if finite(next)
                    && !window_outside(q.x, q.y, win, wt, ht)
                    && next.x >= -0.5
                    && next.y >= -0.5
                    && next.x < wt as f32 - 0.5
                    && next.y < ht as f32 - 0.5 =>
            {
                if !prm.get_min_eigenvals {
                    error = lanes::abs_residual::<L>(jm, &at, win, stride, &s.i) / n;
                }
            }
            _ => status = PointStatus::LeftImage,
        }
    }
    TrackedPoint {
        pt: next,
        status,
        error,
    }
}
