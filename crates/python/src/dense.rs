//! `pursuit.flow` and `pursuit.DenseFlow`: the dense optical-flow methods
//! of `flow::dense::registry` (Horn-Schunck, dense Lucas-Kanade,
//! Farneback, TV-L1, DIS).

use std::sync::Mutex;

use ::flow::dense::{DenseFlow, registry};
use imaging::{FlowVec, ImageMut, ImageRef};
use numpy::{PyArray3, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{Error, frame_arg, frame_bytes, lib_err, lock, poisoned, settings};

/// A dense optical-flow method from `flow::dense::registry`, kept between
/// calls (its scratch buffers are reused). `DenseFlow("farneback",
/// winsize=15)` is `pursuit flow --method farneback --set winsize=15`.
/// Like OpenCV's `DenseOpticalFlow`, `calc(prev, next, flow=None)`
/// returns the flow from `prev` to `next`; a given `flow` is the initial
/// estimate (OpenCV's `OPTFLOW_USE_INITIAL_FLOW`), not an output buffer.
#[pyclass(module = "pursuit", name = "DenseFlow")]
pub struct PyDenseFlow {
    inner: Mutex<Box<dyn DenseFlow + Send>>,
    name: String,
}

impl std::fmt::Debug for PyDenseFlow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PyDenseFlow({})", self.name)
    }
}

impl PyDenseFlow {
    fn build(method: &str, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let s = settings(params)?;
        let inner = registry::by_name(method, &s).map_err(lib_err)?;
        Ok(PyDenseFlow {
            inner: Mutex::new(inner),
            name: method.to_string(),
        })
    }

    fn run<'py>(
        &self,
        py: Python<'py>,
        prev: &Bound<'py, PyAny>,
        next: &Bound<'py, PyAny>,
        init: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let (a, b) = (frame_arg(prev, "prev")?, frame_arg(next, "next")?);
        let (fa, fb) = (frame_bytes(&a, "prev")?, frame_bytes(&b, "next")?);
        let (ga, gb) = (fa.to_gray()?, fb.to_gray()?);
        let (w, h) = (ga.width, ga.height);
        let init_arr: Option<PyReadonlyArrayDyn<'py, f32>> = match init {
            Some(o) if !o.is_none() => Some(o.extract().map_err(|_| {
                pyo3::exceptions::PyTypeError::new_err("flow: expected a float32 array (H, W, 2)")
            })?),
            _ => None,
        };
        let init_vals: Option<std::borrow::Cow<'_, [f32]>> = match &init_arr {
            None => None,
            Some(arr) => {
                if arr.shape() != [h, w, 2] {
                    return Err(Error::new_err(format!(
                        "flow: initial flow has shape {:?}, the frames need ({h}, {w}, 2)",
                        arr.shape()
                    )));
                }
                Some(match arr.as_slice() {
                    Ok(s) => std::borrow::Cow::Borrowed(s),
                    Err(_) => std::borrow::Cow::Owned(arr.as_array().iter().copied().collect()),
                })
            }
        };
        let out = PyArray3::<f32>::zeros(py, [h, w, 2], false);
        {
            let mut rw = out.readwrite();
            let dst: &mut [FlowVec] = bytemuck::cast_slice_mut(
                rw.as_slice_mut()
                    .map_err(|e| Error::new_err(e.to_string()))?,
            );
            let dst = ImageMut::from_slice(dst, w, h, w).map_err(lib_err)?;
            let init_view = match &init_vals {
                Some(v) => Some(
                    ImageRef::from_slice(bytemuck::cast_slice::<f32, FlowVec>(v), w, h, w)
                        .map_err(lib_err)?,
                ),
                None => None,
            };
            let (pa, pb) = (ga.gray()?, gb.gray()?);
            py.detach(|| -> PyResult<()> {
                let mut m = lock(&self.inner).map_err(poisoned)?;
                m.compute_into(pa, pb, init_view, dst).map_err(lib_err)
            })?;
        }
        Ok(out)
    }
}

#[pymethods]
impl PyDenseFlow {
    #[new]
    #[pyo3(signature = (method = "tvl1", **params))]
    fn new(method: &str, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::build(method, params)
    }

    /// The flow from `prev` to `next` (uint8 (H, W) gray, or (H, W, 3) RGB
    /// converted to gray with BT.601 weights as `pursuit flow` does), as a
    /// float32 (H, W, 2) array of (dx, dy) per pixel; `flow` is an optional
    /// initial estimate of the same shape (a warm start).
    #[pyo3(signature = (prev, next, flow = None))]
    fn calc<'py>(
        &self,
        py: Python<'py>,
        prev: &Bound<'py, PyAny>,
        next: &Bound<'py, PyAny>,
        flow: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray3<f32>>> {
        self.run(py, prev, next, flow)
    }

    /// The registry name of the method.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    fn __repr__(&self) -> String {
        format!("pursuit.DenseFlow({:?})", self.name)
    }
}

/// Dense optical flow from `prev` to `next` with `method` and its
/// parameters: float32 (H, W, 2). One-shot form of
/// `DenseFlow(method, **params).calc(prev, next)`; the same as
/// `pursuit flow PREV NEXT --method METHOD --set key=value ...`.
#[pyfunction]
#[pyo3(name = "flow", signature = (prev, next, method = "tvl1", **params))]
fn dense_flow<'py>(
    py: Python<'py>,
    prev: &Bound<'py, PyAny>,
    next: &Bound<'py, PyAny>,
    method: &str,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyArray3<f32>>> {
    PyDenseFlow::build(method, params)?.run(py, prev, next, None)
}

/// The dense flow methods: a list of dicts `{"name", "description",
/// "params": [(key, default, meaning), ...]}`, as `pursuit flow --help`
/// lists them.
#[pyfunction]
fn flow_methods(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let list = PyList::empty(py);
    for m in registry::methods() {
        let d = PyDict::new(py);
        d.set_item("name", m.name)?;
        d.set_item("description", m.description)?;
        d.set_item("params", m.params.to_vec())?;
        list.append(d)?;
    }
    Ok(list)
}

/// Adds the dense-flow bindings to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDenseFlow>()?;
    m.add_function(wrap_pyfunction!(dense_flow, m)?)?;
    m.add_function(wrap_pyfunction!(flow_methods, m)?)?;
    Ok(())
}
