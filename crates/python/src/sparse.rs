//! Sparse optical flow: `pursuit.calcOpticalFlowPyrLK` / `pursuit.lk`
//! (pyramidal Lucas-Kanade on given points, `flow::sparse::PyramidLk`) and
//! `pursuit.PointTracker` (the KLT tracklet tracker of `pursuit points`,
//! `flow::sparse::KltTracker`).

use std::sync::Mutex;

use ::flow::sparse::{
    KltParams, KltTracker, LkParams, PyramidLk, SparseFlow, TrackedPoint, Tracklet, TrackletEnd,
};
use imaging::Point2;
use numpy::{PyArray1, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{
    Error, array_from_vec, f64_values, frame_arg, frame_bytes, lib_err, lock, poisoned, settings,
};

/// OpenCV's `OPTFLOW_USE_INITIAL_FLOW`.
const USE_INITIAL_FLOW: i64 = 4;
/// OpenCV's `OPTFLOW_LK_GET_MIN_EIGENVALS`.
const LK_GET_MIN_EIGENVALS: i64 = 8;

/// Points from an array-like of shape (N, 2) or OpenCV's (N, 1, 2).
fn points_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<Point2>, Vec<usize>)> {
    let (v, shape) = f64_values(obj)?;
    let ok = matches!(*shape, [_, 2] | [_, 1, 2]);
    if !ok {
        return Err(Error::new_err(format!(
            "{what}: expected points of shape (N, 2) or (N, 1, 2), got shape {shape:?}"
        )));
    }
    let pts = v
        .chunks_exact(2)
        .map(|c| Point2::new(c[0] as f32, c[1] as f32))
        .collect();
    Ok((pts, shape))
}

/// Results as OpenCV returns them: points in the input's shape (float32),
/// status (N, 1) uint8, error (N, 1) float32.
type LkResult<'py> = (
    Bound<'py, PyArrayDyn<f32>>,
    Bound<'py, PyArrayDyn<u8>>,
    Bound<'py, PyArrayDyn<f32>>,
);

fn lk_result<'py>(
    py: Python<'py>,
    out: &[TrackedPoint],
    shape: &[usize],
) -> PyResult<LkResult<'py>> {
    let n = out.len();
    let pts: Vec<f32> = out.iter().flat_map(|t| [t.pt.x, t.pt.y]).collect();
    let status: Vec<u8> = out.iter().map(|t| t.status.code()).collect();
    let err: Vec<f32> = out.iter().map(|t| t.error).collect();
    Ok((
        array_from_vec(py, pts, shape)?,
        array_from_vec(py, status, &[n, 1])?,
        array_from_vec(py, err, &[n, 1])?,
    ))
}

#[allow(clippy::too_many_arguments)]
fn run_lk<'py>(
    py: Python<'py>,
    prev: &Bound<'py, PyAny>,
    next: &Bound<'py, PyAny>,
    points: &Bound<'py, PyAny>,
    guesses: Option<&Bound<'py, PyAny>>,
    params: LkParams,
) -> PyResult<LkResult<'py>> {
    let (a, b) = (frame_arg(prev, "prev")?, frame_arg(next, "next")?);
    let (fa, fb) = (frame_bytes(&a, "prev")?, frame_bytes(&b, "next")?);
    let (ga, gb) = (fa.to_gray()?, fb.to_gray()?);
    let (va, vb) = (ga.gray()?, gb.gray()?);
    let (pts, shape) = points_arg(points, "points")?;
    let gs = match guesses {
        Some(g) if !g.is_none() => {
            let (g, _) = points_arg(g, "nextPts")?;
            if g.len() != pts.len() {
                return Err(Error::new_err(format!(
                    "nextPts: {} points for {} prevPts",
                    g.len(),
                    pts.len()
                )));
            }
            Some(g)
        }
        _ => None,
    };
    if pts.is_empty() {
        return lk_result(py, &[], &shape);
    }
    let out = py.detach(|| -> PyResult<Vec<TrackedPoint>> {
        let mut lk = PyramidLk::new(params).map_err(lib_err)?;
        match &gs {
            None => lk.track_pair(va, vb, &pts).map_err(lib_err),
            Some(g) => {
                lk.push_frame(va).map_err(lib_err)?;
                lk.push_frame(vb).map_err(lib_err)?;
                let mut out = Vec::with_capacity(pts.len());
                lk.track_into(&pts, Some(g), &mut out).map_err(lib_err)?;
                Ok(out)
            }
        }
    })?;
    lk_result(py, &out, &shape)
}

/// Pyramidal Lucas-Kanade on the points of `prev`: `(next_points, status,
/// err)`, OpenCV's `calcOpticalFlowPyrLK` with snake_case options. Frames
/// are uint8 gray (H, W) or RGB (H, W, 3) (converted to gray with BT.601
/// weights, as the command does); `points` is (N, 2) or (N, 1, 2) and the
/// returned points have its shape (float32); `status` (N, 1) uint8 is 1
/// for a tracked point, `err` (N, 1) float32 the mean absolute patch
/// difference (or the normalised minimum eigenvalue with
/// `min_eigenvals=True`). `guesses` are initial estimates in `next`
/// (OpenCV's `OPTFLOW_USE_INITIAL_FLOW`). The window is square
/// (`win_size` pixels, odd).
#[pyfunction]
#[pyo3(signature = (prev, next, points, guesses = None, *, win_size = 21, max_level = 3, max_iter = 30, epsilon = 0.01, min_eig_threshold = 1e-4, min_eigenvals = false))]
#[allow(clippy::too_many_arguments)]
fn lk<'py>(
    py: Python<'py>,
    prev: &Bound<'py, PyAny>,
    next: &Bound<'py, PyAny>,
    points: &Bound<'py, PyAny>,
    guesses: Option<&Bound<'py, PyAny>>,
    win_size: usize,
    max_level: usize,
    max_iter: usize,
    epsilon: f32,
    min_eig_threshold: f32,
    min_eigenvals: bool,
) -> PyResult<LkResult<'py>> {
    let p = LkParams::new(win_size, max_level)
        .with_criteria(max_iter, epsilon)
        .with_min_eig_threshold(min_eig_threshold)
        .with_min_eigenvals(min_eigenvals);
    run_lk(py, prev, next, points, guesses, p)
}

/// OpenCV's `cv2.calcOpticalFlowPyrLK(prevImg, nextImg, prevPts, nextPts,
/// winSize=(21, 21), maxLevel=3, criteria=(type, 30, 0.01), flags=0,
/// minEigThreshold=1e-4) -> (nextPts, status, err)` with OpenCV's names,
/// defaults and flags (`4` = `OPTFLOW_USE_INITIAL_FLOW`: `nextPts` are the
/// initial estimates; `8` = `OPTFLOW_LK_GET_MIN_EIGENVALS`). Differences:
/// frames may be RGB (converted to gray), the window must be square and
/// odd, `criteria`'s type is ignored (both count and epsilon apply). See
/// `lk` for the shapes.
#[pyfunction]
#[pyo3(name = "calcOpticalFlowPyrLK")]
#[pyo3(signature = (prevImg, nextImg, prevPts, nextPts = None, winSize = (21, 21), maxLevel = 3, criteria = None, flags = 0, minEigThreshold = 1e-4))]
#[allow(clippy::too_many_arguments, non_snake_case)]
fn calc_optical_flow_pyr_lk<'py>(
    py: Python<'py>,
    prevImg: &Bound<'py, PyAny>,
    nextImg: &Bound<'py, PyAny>,
    prevPts: &Bound<'py, PyAny>,
    nextPts: Option<&Bound<'py, PyAny>>,
    winSize: (usize, usize),
    maxLevel: usize,
    criteria: Option<(i64, usize, f64)>,
    flags: i64,
    minEigThreshold: f32,
) -> PyResult<LkResult<'py>> {
    if winSize.0 != winSize.1 {
        return Err(Error::new_err(format!(
            "winSize {winSize:?}: the window must be square"
        )));
    }
    let (count, eps) = criteria.map_or((30, 0.01), |(_, c, e)| (c, e as f32));
    let p = LkParams::new(winSize.0, maxLevel)
        .with_criteria(count, eps)
        .with_min_eig_threshold(minEigThreshold)
        .with_min_eigenvals(flags & LK_GET_MIN_EIGENVALS != 0);
    let guesses = if flags & USE_INITIAL_FLOW != 0 {
        match nextPts {
            Some(g) if !g.is_none() => Some(g),
            _ => {
                return Err(Error::new_err(
                    "flags has OPTFLOW_USE_INITIAL_FLOW (4) but nextPts is None",
                ));
            }
        }
    } else {
        None
    };
    run_lk(py, prevImg, nextImg, prevPts, guesses, p)
}

/// The KLT tracklet tracker of `pursuit points`: Shi-Tomasi features,
/// pyramidal Lucas-Kanade, forward-backward and patch-residual checks,
/// re-detection. `PointTracker(max_corners=500, fb_threshold=0.5)` is
/// `pursuit points --max-corners 500 --set fb_threshold=0.5`; the keys are
/// the command's (`point_tracker_params()` lists them). Feed frames in
/// order with `push(frame)`; each call returns that frame's rows of the
/// command's CSV.
#[pyclass(module = "pursuit", name = "PointTracker")]
pub struct PyPointTracker {
    inner: Mutex<KltTracker>,
}

impl std::fmt::Debug for PyPointTracker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PyPointTracker")
    }
}

fn end_name(e: Option<TrackletEnd>) -> Option<&'static str> {
    e.map(|e| match e {
        TrackletEnd::Lost(_) => "lost",
        TrackletEnd::ForwardBackward => "forward_backward",
        TrackletEnd::PreviousPatch => "previous_patch",
        TrackletEnd::InitialPatch => "initial_patch",
    })
}

fn tracklet_dict<'py>(py: Python<'py>, t: &Tracklet) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("id", t.id)?;
    d.set_item("first_frame", t.first_frame)?;
    d.set_item("last_frame", t.last_frame)?;
    d.set_item("start", (t.start.x, t.start.y))?;
    d.set_item("point", (t.pt.x, t.pt.y))?;
    d.set_item("error", t.error)?;
    d.set_item("end", end_name(t.end))?;
    Ok(d)
}

/// One frame's rows: ids (N,) uint64, points (N, 2) float32, status (N,)
/// uint8, errors (N,) float32.
type Rows<'py> = (
    Bound<'py, PyArray1<u64>>,
    Bound<'py, PyArrayDyn<f32>>,
    Bound<'py, PyArray1<u8>>,
    Bound<'py, PyArray1<f32>>,
);

#[pymethods]
impl PyPointTracker {
    #[new]
    #[pyo3(signature = (max_corners = 500, **params))]
    fn new(max_corners: usize, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut p = KltParams::default();
        p.max_corners = max_corners;
        for (k, v) in settings(params)? {
            p.set(&k, &v).map_err(lib_err)?;
        }
        let inner = KltTracker::new(p).map_err(lib_err)?;
        Ok(PyPointTracker {
            inner: Mutex::new(inner),
        })
    }

    /// Tracks into the next frame (uint8 gray, or RGB converted to gray as
    /// the command does) and returns its rows `(ids, points, status,
    /// errors)`: every tracklet alive in this frame (status 1) and every
    /// one killed in it (status 0, the rejected estimate), as `pursuit
    /// points` writes them. Tracklets that ended are kept until
    /// `drain_finished()` (call it on long streams).
    fn push<'py>(&self, py: Python<'py>, frame: &Bound<'py, PyAny>) -> PyResult<Rows<'py>> {
        let arr = frame_arg(frame, "frame")?;
        let fb = frame_bytes(&arr, "frame")?;
        let g = fb.to_gray()?;
        let v = g.gray()?;
        let rows = py.detach(|| -> PyResult<Vec<::flow::sparse::KltPoint>> {
            let mut k = lock(&self.inner).map_err(poisoned)?;
            k.push_frame(v).map_err(lib_err)?;
            Ok(k.records().to_vec())
        })?;
        let n = rows.len();
        Ok((
            PyArray1::from_vec(py, rows.iter().map(|r| r.id).collect()),
            array_from_vec(
                py,
                rows.iter().flat_map(|r| [r.pt.x, r.pt.y]).collect(),
                &[n, 2],
            )?,
            PyArray1::from_vec(py, rows.iter().map(|r| u8::from(r.tracked)).collect()),
            PyArray1::from_vec(py, rows.iter().map(|r| r.error).collect()),
        ))
    }

    /// The living tracklets: dicts `{"id", "first_frame", "last_frame",
    /// "start", "point", "error", "end"}` (frames 0-based in pushed order,
    /// `end` None).
    fn alive<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let k = lock(&self.inner).map_err(poisoned)?;
        let list = PyList::empty(py);
        for t in k.alive() {
            list.append(tracklet_dict(py, t)?)?;
        }
        Ok(list)
    }

    /// Takes out the tracklets that ended since the last call, in order of
    /// death, as `alive()`'s dicts with `end` one of `"lost"`,
    /// `"forward_backward"`, `"previous_patch"`, `"initial_patch"`.
    fn drain_finished<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let mut k = lock(&self.inner).map_err(poisoned)?;
        let list = PyList::empty(py);
        for t in k.drain_finished() {
            list.append(tracklet_dict(py, &t)?)?;
        }
        Ok(list)
    }

    /// Tracklet deaths by cause since the start: `{"lost",
    /// "forward_backward", "previous_patch", "initial_patch"}`.
    fn kills<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = lock(&self.inner).map_err(poisoned)?.kills();
        let d = PyDict::new(py);
        d.set_item("lost", c.lost)?;
        d.set_item("forward_backward", c.forward_backward)?;
        d.set_item("previous_patch", c.previous_patch)?;
        d.set_item("initial_patch", c.initial_patch)?;
        Ok(d)
    }

    /// Frames pushed so far.
    #[getter]
    fn frames(&self) -> PyResult<usize> {
        Ok(lock(&self.inner).map_err(poisoned)?.frames())
    }

    fn __repr__(&self) -> String {
        "pursuit.PointTracker()".to_string()
    }
}

/// The `PointTracker` keys: a list of `(key, default, meaning)`, as
/// `pursuit points --help` lists them.
#[pyfunction]
fn point_tracker_params() -> Vec<(&'static str, &'static str, &'static str)> {
    KltParams::KEYS.to_vec()
}

/// Adds the sparse-flow bindings to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("OPTFLOW_USE_INITIAL_FLOW", USE_INITIAL_FLOW)?;
    m.add("OPTFLOW_LK_GET_MIN_EIGENVALS", LK_GET_MIN_EIGENVALS)?;
    m.add_class::<PyPointTracker>()?;
    m.add_function(wrap_pyfunction!(lk, m)?)?;
    m.add_function(wrap_pyfunction!(calc_optical_flow_pyr_lk, m)?)?;
    m.add_function(wrap_pyfunction!(point_tracker_params, m)?)?;
    Ok(())
}
