//! `pursuit.analyze_flow` and `pursuit.analyze_flow_regions`: the
//! motion-form report of a flow field (`flow::motion_form`), what `pursuit
//! flow analyze FILE.flo` prints.

use ::flow::motion_form::{MotionForm, MotionFormParams, analyze, analyze_regions};
use imaging::{FlowVec, ImageRef};
use numpy::PyReadonlyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{Error, frame_arg, frame_bytes, lib_err};
use crate::io::flow_arg;

fn params(min_motion: f64, min_magnitude: f64) -> MotionFormParams {
    let mut p = MotionFormParams::default();
    p.min_motion = min_motion;
    p.min_magnitude = min_magnitude;
    p
}

/// The report as the command's `--json` object, plus the affine fit.
fn report<'py>(py: Python<'py>, r: &MotionForm) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("class", r.class.name())?;
    d.set_item("divergence", r.divergence)?;
    d.set_item("curl", r.curl)?;
    d.set_item("deformation", r.deformation)?;
    d.set_item("mean", r.mean.to_vec())?;
    match r.foe {
        Some(f) => {
            let e = PyDict::new(py);
            e.set_item("x", f.x)?;
            e.set_item("y", f.y)?;
            e.set_item("confidence", f.confidence)?;
            d.set_item("foe", e)?;
        }
        None => d.set_item("foe", py.None())?,
    }
    d.set_item("time_to_contact", r.time_to_contact)?;
    d.set_item("pixels", r.pixels)?;
    let a = PyDict::new(py);
    a.set_item("a", r.affine.a.to_vec())?;
    a.set_item("b", r.affine.b.to_vec())?;
    a.set_item("centroid", r.affine.centroid.to_vec())?;
    a.set_item("rms_radius", r.affine.rms_radius)?;
    a.set_item("residual", r.affine.residual)?;
    d.set_item("affine", a)?;
    Ok(d)
}

fn flow_view<'a>(data: &'a [f32], w: usize, h: usize) -> PyResult<ImageRef<'a, FlowVec>> {
    ImageRef::from_slice(bytemuck::cast_slice::<f32, FlowVec>(data), w, h, w).map_err(lib_err)
}

/// The motion-form report of a float32 (H, W, 2) flow field, over the
/// pixels where `mask` (uint8 (H, W), optional) is nonzero, as `pursuit
/// flow analyze FILE.flo --json` prints it: a dict `{"class", "divergence",
/// "curl", "deformation", "mean", "foe", "time_to_contact", "pixels"}`
/// (`class` one of `"none"`, `"translation"`, `"expansion"`,
/// `"contraction"`, `"rotation"`; `foe` `{"x", "y", "confidence"}` or None;
/// `time_to_contact` in frames or None) and `"affine"` (the least-squares
/// affine fit the measures come from: `a`, `b`, `centroid`, `rms_radius`,
/// `residual`). Unknown vectors (|v| > 1e9) are left out.
#[pyfunction]
#[pyo3(signature = (flow, mask = None, *, min_motion = 0.05, min_magnitude = 0.05))]
fn analyze_flow<'py>(
    py: Python<'py>,
    flow: PyReadonlyArrayDyn<'py, f32>,
    mask: Option<&Bound<'py, PyAny>>,
    min_motion: f64,
    min_magnitude: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let (data, w, h) = flow_arg(&flow)?;
    let f = flow_view(&data, w, h)?;
    let marr = match mask {
        Some(m) if !m.is_none() => Some(frame_arg(m, "mask")?),
        _ => None,
    };
    let mb = marr.as_ref().map(|a| frame_bytes(a, "mask")).transpose()?;
    if mb.as_ref().is_some_and(|m| m.channels != 1) {
        return Err(Error::new_err("mask: expected a uint8 (H, W) array"));
    }
    let mv = mb.as_ref().map(|m| m.gray()).transpose()?;
    let p = params(min_motion, min_magnitude);
    let r = py.detach(|| analyze(f, mv, &p).map_err(lib_err))?;
    report(py, &r)
}

/// `analyze_flow` for each nonzero label of `labels` (uint8 (H, W)) that
/// has at least 3 known vectors, in increasing label order: a list of
/// `(label, report)`.
#[pyfunction]
#[pyo3(signature = (flow, labels, *, min_motion = 0.05, min_magnitude = 0.05))]
fn analyze_flow_regions<'py>(
    py: Python<'py>,
    flow: PyReadonlyArrayDyn<'py, f32>,
    labels: &Bound<'py, PyAny>,
    min_motion: f64,
    min_magnitude: f64,
) -> PyResult<Bound<'py, PyList>> {
    let (data, w, h) = flow_arg(&flow)?;
    let f = flow_view(&data, w, h)?;
    let larr = frame_arg(labels, "labels")?;
    let lb = frame_bytes(&larr, "labels")?;
    if lb.channels != 1 {
        return Err(Error::new_err("labels: expected a uint8 (H, W) array"));
    }
    let lv = lb.gray()?;
    let p = params(min_motion, min_magnitude);
    let rs = py.detach(|| analyze_regions(f, lv, &p).map_err(lib_err))?;
    let list = PyList::empty(py);
    for (l, r) in &rs {
        list.append((*l, report(py, r)?))?;
    }
    Ok(list)
}

/// Adds the motion-form bindings to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(analyze_flow, m)?)?;
    m.add_function(wrap_pyfunction!(analyze_flow_regions, m)?)?;
    Ok(())
}
