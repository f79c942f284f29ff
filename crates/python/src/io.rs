//! Readers and writers of the benchmark formats (`formats`): images and
//! frame sequences, Middlebury `.flo` and KITTI flow, MOTChallenge text,
//! OTB boxes, CDnet result masks. Every writer is the library's, so it
//! writes atomically (a temporary name renamed into place).

use std::path::PathBuf;
use std::sync::Mutex;

use formats::{FrameSource, MotLayout, MotRecord};
use imaging::{BoxF, FlowVec, Image, ImageRef, Rgb8};
use numpy::{PyArray3, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::convert::{
    Error, array_from_vec, f64_values, frame_arg, frame_bytes, lib_err, lock, poisoned,
};

/// Reads an image file (PNG, JPEG, BMP, TIFF, PPM/PGM) as uint8 RGB
/// (H, W, 3), or gray (H, W) with `gray=True` (BT.601 weights, bit-exact
/// with OpenCV's `COLOR_RGB2GRAY`). Unlike `cv2.imread`, colour is RGB and
/// a missing file raises `OSError` instead of returning `None`.
#[pyfunction]
#[pyo3(signature = (path, gray = false))]
fn read_image(py: Python<'_>, path: PathBuf, gray: bool) -> PyResult<Bound<'_, PyArrayDyn<u8>>> {
    if gray {
        let img = py.detach(|| formats::load_gray(&path).map_err(lib_err))?;
        let (w, h) = img.dims();
        array_from_vec(py, img.into_vec(), &[h, w])
    } else {
        let img = py.detach(|| formats::load_rgb(&path).map_err(lib_err))?;
        let (w, h) = img.dims();
        array_from_vec(py, bytemuck::cast_vec(img.into_vec()), &[h, w, 3])
    }
}

/// Writes a uint8 (H, W) or (H, W, 3) RGB array as PNG, atomically.
#[pyfunction]
fn write_png(py: Python<'_>, path: PathBuf, image: &Bound<'_, PyAny>) -> PyResult<()> {
    let arr = frame_arg(image, "image")?;
    let fb = frame_bytes(&arr, "image")?;
    if fb.channels == 1 {
        let v = fb.gray()?;
        py.detach(|| formats::save_png_gray(&path, v).map_err(lib_err))
    } else {
        let v = fb.rgb()?;
        py.detach(|| formats::save_png_rgb(&path, v).map_err(lib_err))
    }
}

fn flow_to_py(py: Python<'_>, f: Image<FlowVec>) -> PyResult<Bound<'_, PyArrayDyn<f32>>> {
    let (w, h) = f.dims();
    array_from_vec(py, bytemuck::cast_vec(f.into_vec()), &[h, w, 2])
}

/// A float32 (H, W, 2) flow array's values (borrowed when contiguous), width and height.
pub(crate) fn flow_arg<'a>(
    arr: &'a PyReadonlyArrayDyn<'_, f32>,
) -> PyResult<(std::borrow::Cow<'a, [f32]>, usize, usize)> {
    let (h, w) = match *arr.shape() {
        [h, w, 2] if h > 0 && w > 0 => (h, w),
        ref s => {
            return Err(Error::new_err(format!(
                "flow: expected a float32 array (H, W, 2), got shape {s:?}"
            )));
        }
    };
    let data = match arr.as_slice() {
        Ok(s) => std::borrow::Cow::Borrowed(s),
        Err(_) => std::borrow::Cow::Owned(arr.as_array().iter().copied().collect()),
    };
    Ok((data, w, h))
}

/// Reads a Middlebury `.flo` file: float32 (H, W, 2) (dx, dy); unknown
/// vectors are kept as the file has them (|v| > 1e9).
#[pyfunction]
fn read_flo(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyArrayDyn<f32>>> {
    let f = py.detach(|| formats::read_flo(&path).map_err(lib_err))?;
    flow_to_py(py, f)
}

/// Writes float32 (H, W, 2) flow as a Middlebury `.flo` file, atomically.
#[pyfunction]
fn write_flo(py: Python<'_>, path: PathBuf, flow: PyReadonlyArrayDyn<'_, f32>) -> PyResult<()> {
    let (data, w, h) = flow_arg(&flow)?;
    let v = ImageRef::from_slice(bytemuck::cast_slice::<f32, FlowVec>(&data), w, h, w)
        .map_err(lib_err)?;
    py.detach(|| formats::write_flo(&path, v).map_err(lib_err))
}

/// Reads a KITTI flow PNG: float32 (H, W, 2); invalid pixels are the
/// library's unknown-flow value (`pursuit.FLOW_UNKNOWN`).
#[pyfunction]
fn read_kitti_flow(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyArrayDyn<f32>>> {
    let f = py.detach(|| formats::read_kitti_flow(&path).map_err(lib_err))?;
    flow_to_py(py, f)
}

/// Writes float32 (H, W, 2) flow as a KITTI 16-bit PNG, atomically.
#[pyfunction]
fn write_kitti_flow(
    py: Python<'_>,
    path: PathBuf,
    flow: PyReadonlyArrayDyn<'_, f32>,
) -> PyResult<()> {
    let (data, w, h) = flow_arg(&flow)?;
    let v = ImageRef::from_slice(bytemuck::cast_slice::<f32, FlowVec>(&data), w, h, w)
        .map_err(lib_err)?;
    py.detach(|| formats::write_kitti_flow(&path, v).map_err(lib_err))
}

/// Reads a MOTChallenge file (detections, results or ground truth) as a
/// float64 array (K, 7): `frame, id, x, y, w, h, conf`, the boxes 0-based
/// (the file's 1-based left/top minus 1, as the library reads them).
#[pyfunction]
fn read_mot(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyArrayDyn<f64>>> {
    let recs = py.detach(|| formats::read_mot(&path).map_err(lib_err))?;
    let mut v = Vec::with_capacity(recs.len() * 7);
    for r in &recs {
        v.extend([
            r.frame as f64,
            r.id as f64,
            r.bbox.x as f64,
            r.bbox.y as f64,
            r.bbox.w as f64,
            r.bbox.h as f64,
            r.conf as f64,
        ]);
    }
    array_from_vec(py, v, &[recs.len(), 7])
}

/// Writes records (K, 7) `frame, id, x, y, w, h, conf` (0-based boxes) as
/// MOTChallenge text, atomically: `layout="results"` (10 columns,
/// `...,conf,-1,-1,-1`) or `"gt"` (9 columns, `...,flag,class,visibility`).
#[pyfunction]
#[pyo3(signature = (path, records, layout = "results"))]
fn write_mot(
    py: Python<'_>,
    path: PathBuf,
    records: &Bound<'_, PyAny>,
    layout: &str,
) -> PyResult<()> {
    let layout = match layout {
        "results" => MotLayout::Results,
        "gt" => MotLayout::GroundTruth,
        other => {
            return Err(Error::new_err(format!(
                "layout `{other}`: expected \"results\" or \"gt\""
            )));
        }
    };
    let (vals, shape) = f64_values(records)?;
    if !vals.is_empty() && !matches!(shape[..], [_, 7]) {
        return Err(Error::new_err(format!(
            "records: expected shape (K, 7) frame,id,x,y,w,h,conf, got {shape:?}"
        )));
    }
    let mut recs = Vec::with_capacity(vals.len() / 7);
    for r in vals.chunks_exact(7) {
        if r[0] < 1.0 || r[0].fract() != 0.0 || r[1].fract() != 0.0 {
            return Err(Error::new_err(format!(
                "records: frame {} / id {}: frames are integers from 1, ids integers",
                r[0], r[1]
            )));
        }
        let b = BoxF::new(r[2] as f32, r[3] as f32, r[4] as f32, r[5] as f32);
        recs.push(MotRecord::new(r[0] as u32, r[1] as i64, b, r[6] as f32));
    }
    py.detach(|| formats::write_mot(&path, &recs, layout).map_err(lib_err))
}

/// Reads an OTB `groundtruth_rect.txt` as float32 (K, 4) `x, y, w, h`,
/// 0-based (the file's 1-based corner minus 1); NaN rows are kept.
#[pyfunction]
fn read_otb(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyArrayDyn<f32>>> {
    let boxes = py.detach(|| formats::read_otb(&path).map_err(lib_err))?;
    let v: Vec<f32> = boxes.iter().flat_map(|b| [b.x, b.y, b.w, b.h]).collect();
    array_from_vec(py, v, &[boxes.len(), 4])
}

/// Writes boxes (K, 4) `x, y, w, h` (0-based) as OTB lines (1-based),
/// atomically: what `pursuit track --out` writes.
#[pyfunction]
fn write_otb(py: Python<'_>, path: PathBuf, boxes: &Bound<'_, PyAny>) -> PyResult<()> {
    let (vals, shape) = f64_values(boxes)?;
    if !vals.is_empty() && !matches!(shape[..], [_, 4]) {
        return Err(Error::new_err(format!(
            "boxes: expected shape (K, 4) x,y,w,h, got {shape:?}"
        )));
    }
    let b: Vec<BoxF> = vals
        .chunks_exact(4)
        .map(|r| BoxF::new(r[0] as f32, r[1] as f32, r[2] as f32, r[3] as f32))
        .collect();
    py.detach(|| formats::write_otb(&path, &b).map_err(lib_err))
}

/// Writes a detector mask as the CDnet result `dir/bin%06d.png` for frame
/// `number`, atomically (255 foreground; shadows 127 kept with
/// `shadows=True`, else background): what `pursuit detect` writes. Returns
/// the path.
#[pyfunction]
#[pyo3(signature = (dir, number, mask, shadows = false))]
fn write_cdnet_result(
    py: Python<'_>,
    dir: PathBuf,
    number: u64,
    mask: &Bound<'_, PyAny>,
    shadows: bool,
) -> PyResult<PathBuf> {
    let arr = frame_arg(mask, "mask")?;
    let fb = frame_bytes(&arr, "mask")?;
    if fb.channels != 1 {
        return Err(Error::new_err("mask: expected a uint8 (H, W) array"));
    }
    let v = fb.gray()?;
    py.detach(|| formats::write_cdnet_result(&dir, number, v, shadows).map_err(lib_err))
}

/// Reads an object-id mask (DAVIS palette PNG: the palette index; gray
/// PNG, 8 or 16 bit: the value; 0 = background) as uint16 (H, W), as
/// `pursuit recognize-track --init` and `pursuit eval objects` read them.
#[pyfunction]
fn read_object_ids(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyArrayDyn<u16>>> {
    let img = py.detach(|| formats::read_object_ids(&path).map_err(lib_err))?;
    let (w, h) = img.dims();
    array_from_vec(py, img.into_vec(), &[h, w])
}

/// Writes an object-id mask (uint16 or uint8 (H, W)) as a gray PNG (8-bit
/// when every id is <= 255, else 16-bit), or a DAVIS palette PNG with
/// `palette=True`, atomically: what `pursuit recognize-track` writes
/// (`--palette`).
#[pyfunction]
#[pyo3(signature = (path, ids, palette = false))]
fn write_object_ids(
    py: Python<'_>,
    path: PathBuf,
    ids: &Bound<'_, PyAny>,
    palette: bool,
) -> PyResult<()> {
    let img = crate::rt::ids_arg(ids, "ids")?;
    py.detach(|| {
        if palette {
            formats::write_palette_ids(&path, img.as_ref()).map_err(lib_err)
        } else {
            formats::write_object_ids(&path, img.as_ref()).map_err(lib_err)
        }
    })
}

/// A frame with its number and name.
type Meta<'py> = (u64, String, Bound<'py, PyArray3<u8>>);

/// A frame sequence: a folder of images (sorted by name), a printf pattern
/// (`in%06d.jpg`), a `.y4m` file or a video (through `ffmpeg`), as
/// `pursuit --input` opens it. Iterating yields `(number, frame)`, the
/// frame uint8 RGB (H, W, 3) and the number its file's (`in000470.jpg` ->
/// 470) or its index. `read()` is OpenCV's `VideoCapture.read`: `(True,
/// frame)`, then `(False, None)` at the end.
#[pyclass(module = "pursuit", name = "Sequence")]
pub struct PySequence {
    inner: Mutex<(Box<dyn FrameSource + Send>, Image<Rgb8>)>,
    path: PathBuf,
}

impl std::fmt::Debug for PySequence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PySequence({})", self.path.display())
    }
}

impl PySequence {
    fn next_frame<'py>(&self, py: Python<'py>) -> PyResult<Option<Meta<'py>>> {
        let (w, h) = self.size()?;
        let out = PyArray3::<u8>::zeros(py, [h, w, 3], false);
        let meta = {
            let mut rw = out.readwrite();
            let dst = rw
                .as_slice_mut()
                .map_err(|e| Error::new_err(e.to_string()))?;
            py.detach(|| -> PyResult<Option<formats::FrameMeta>> {
                let mut g = lock(&self.inner).map_err(poisoned)?;
                let (src, buf) = &mut *g;
                let meta = src.next_into(buf).map_err(lib_err)?;
                if meta.is_some() {
                    dst.copy_from_slice(bytemuck::cast_slice(buf.as_slice()));
                }
                Ok(meta)
            })?
        };
        Ok(meta.map(|m| (m.number_or_index(), m.name, out)))
    }
}

#[pymethods]
impl PySequence {
    #[new]
    fn new(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let src = py.detach(|| formats::open_sequence(&path).map_err(lib_err))?;
        let (w, h) = src.dims();
        let buf = Image::new(w, h).map_err(lib_err)?;
        Ok(PySequence {
            inner: Mutex::new((src, buf)),
            path,
        })
    }

    /// `(width, height)` of the frames.
    #[getter]
    fn size(&self) -> PyResult<(usize, usize)> {
        Ok(lock(&self.inner).map_err(poisoned)?.0.dims())
    }

    /// The number of frames when the source knows it (folders, patterns,
    /// Y4M), else `None`.
    #[getter]
    fn frames(&self) -> PyResult<Option<usize>> {
        Ok(lock(&self.inner).map_err(poisoned)?.0.len_hint())
    }

    /// The next frame as OpenCV's `VideoCapture.read()`: `(True, frame)` or
    /// `(False, None)` after the last.
    fn read<'py>(&self, py: Python<'py>) -> PyResult<(bool, Option<Bound<'py, PyArray3<u8>>>)> {
        Ok(match self.next_frame(py)? {
            Some((_, _, f)) => (true, Some(f)),
            None => (false, None),
        })
    }

    /// The next `(number, name, frame)`, or `None` after the last.
    fn read_with_meta<'py>(&self, py: Python<'py>) -> PyResult<Option<Meta<'py>>> {
        self.next_frame(py)
    }

    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __next__<'py>(&self, py: Python<'py>) -> PyResult<Option<(u64, Bound<'py, PyArray3<u8>>)>> {
        Ok(self.next_frame(py)?.map(|(n, _, f)| (n, f)))
    }

    fn __repr__(&self) -> String {
        format!("pursuit.Sequence({:?})", self.path.display().to_string())
    }
}

/// Adds the format readers and writers to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("FLOW_UNKNOWN", formats::FLOW_UNKNOWN)?;
    m.add_class::<PySequence>()?;
    m.add_function(wrap_pyfunction!(read_image, m)?)?;
    m.add_function(wrap_pyfunction!(write_png, m)?)?;
    m.add_function(wrap_pyfunction!(read_flo, m)?)?;
    m.add_function(wrap_pyfunction!(write_flo, m)?)?;
    m.add_function(wrap_pyfunction!(read_kitti_flow, m)?)?;
    m.add_function(wrap_pyfunction!(write_kitti_flow, m)?)?;
    m.add_function(wrap_pyfunction!(read_mot, m)?)?;
    m.add_function(wrap_pyfunction!(write_mot, m)?)?;
    m.add_function(wrap_pyfunction!(read_otb, m)?)?;
    m.add_function(wrap_pyfunction!(write_otb, m)?)?;
    m.add_function(wrap_pyfunction!(write_cdnet_result, m)?)?;
    m.add_function(wrap_pyfunction!(read_object_ids, m)?)?;
    m.add_function(wrap_pyfunction!(write_object_ids, m)?)?;
    Ok(())
}
