//! `pursuit.RecognizeTrack` and `pursuit.train_model`: the integrated
//! static recognition / dynamic recognition / tracking decision framework
//! of `pursuit recognize-track` (crate `recognize-track`), and the model
//! file of `pursuit recognize-track train --model`.

use std::path::PathBuf;
use std::sync::Mutex;

use imaging::{Image, ImageRef, Rgb8};
use numpy::{PyArrayDyn, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use recognize_track::mlp::TrainParams;
use recognize_track::{
    FeatureSet, RecognizeTrack, SpotParams, SpotRecogniser, SpotSamples, StaticRecogniser, Variant,
};

use crate::convert::{Error, array_from_vec, frame_arg, frame_bytes, lib_err, lock, poisoned};

/// An object-id mask: uint16 or uint8 (H, W) (pixel = object id, 0 =
/// background), as an owned image.
pub(crate) fn ids_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Image<u16>> {
    let (vals, shape): (Vec<u16>, Vec<usize>) =
        if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, u16>>() {
            (a.as_array().iter().copied().collect(), a.shape().to_vec())
        } else if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, u8>>() {
            (
                a.as_array().iter().map(|&v| u16::from(v)).collect(),
                a.shape().to_vec(),
            )
        } else {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "{what}: expected a numpy uint16 or uint8 array (H, W) of object ids"
            )));
        };
    let [h, w] = *shape else {
        return Err(Error::new_err(format!(
            "{what}: expected an (H, W) array of object ids, got shape {shape:?}"
        )));
    };
    Image::from_vec(w, h, vals).map_err(lib_err)
}

/// The ids present in `mask` (nonzero), increasing.
fn ids_of(mask: ImageRef<'_, u16>) -> Vec<u16> {
    let mut seen = vec![false; 65536];
    for row in mask.rows() {
        for &v in row {
            seen[v as usize] = true;
        }
    }
    (1..65536).filter(|&i| seen[i]).map(|i| i as u16).collect()
}

fn ids_to_py<'py>(py: Python<'py>, ids: &Image<u16>) -> PyResult<Bound<'py, PyArrayDyn<u16>>> {
    let (w, h) = ids.dims();
    array_from_vec(py, ids.as_slice().to_vec(), &[h, w])
}

/// A frame as owned RGB pixels (the framework works on colour; a gray
/// frame is replicated, as the command's decoder does).
fn rgb_frame(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Image<Rgb8>> {
    let arr = frame_arg(obj, what)?;
    let fb = frame_bytes(&arr, what)?;
    let rgb = fb.to_rgb();
    let v = rgb.rgb()?;
    Ok(v.to_image())
}

struct State {
    rt: Option<RecognizeTrack>,
}

/// The recognize-track framework of `pursuit recognize-track`:
/// `RecognizeTrack("best", model=None, seed=0)` is `--variant best
/// [--model FILE] [--seed N]`. Start it with `init(frame, mask)` (the
/// first frame and its object-id mask, the command's `--init`; without a
/// model it trains on them, with `seed`) or `init_auto(frame)` (static
/// recognition, the command's `--auto`, needs a model); then `step(frame)`
/// for each next frame returns its object-id image, what the command
/// writes as one id PNG per frame. Variants: `variants()`.
#[pyclass(module = "pursuit", name = "RecognizeTrack")]
pub struct PyRecognizeTrack {
    state: Mutex<State>,
    variant: Variant,
    /// The model's text (parsed again for each start: the recogniser is
    /// consumed by the framework) and its class count.
    model: Option<(String, usize)>,
    seed: u64,
}

fn parse_model(text: &str) -> PyResult<SpotRecogniser> {
    SpotRecogniser::from_text(text).map_err(lib_err)
}

impl std::fmt::Debug for PyRecognizeTrack {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PyRecognizeTrack({})", self.variant.name())
    }
}

#[pymethods]
impl PyRecognizeTrack {
    #[new]
    #[pyo3(signature = (variant = "best", *, model = None, model_text = None, seed = 0))]
    fn new(
        variant: &str,
        model: Option<PathBuf>,
        model_text: Option<String>,
        seed: u64,
    ) -> PyResult<Self> {
        let variant = Variant::from_name(variant).map_err(lib_err)?;
        let text = match (model, model_text) {
            (Some(_), Some(_)) => {
                return Err(Error::new_err(
                    "give model (a file) or model_text, not both",
                ));
            }
            (Some(p), None) => Some(std::fs::read_to_string(&p).map_err(|e| {
                pyo3::exceptions::PyOSError::new_err(format!("reading {}: {e}", p.display()))
            })?),
            (None, t) => t,
        };
        let model = match text {
            Some(t) => {
                let classes = parse_model(&t)?.classes();
                Some((t, classes))
            }
            None => None,
        };
        Ok(PyRecognizeTrack {
            state: Mutex::new(State { rt: None }),
            variant,
            model,
            seed,
        })
    }

    /// Starts on `frame` (uint8 RGB (H, W, 3)) with its object-id mask
    /// (uint16 or uint8 (H, W), 0 = background); returns the first id
    /// image (uint16 (H, W)). Without a model, trains the variant's
    /// recogniser on this frame and mask (seconds); `save_model` writes
    /// the spot model trained on them (the command's `--save-model`).
    /// Calling it again restarts.
    #[pyo3(signature = (frame, mask, save_model = None))]
    fn init<'py>(
        &self,
        py: Python<'py>,
        frame: &Bound<'py, PyAny>,
        mask: &Bound<'py, PyAny>,
        save_model: Option<PathBuf>,
    ) -> PyResult<Bound<'py, PyArrayDyn<u16>>> {
        let f = rgb_frame(frame, "frame")?;
        let m = ids_arg(mask, "mask")?;
        let (w, h) = f.dims();
        if m.dims() != (w, h) {
            return Err(Error::new_err(format!(
                "initial mask is {}x{} but the frame is {w}x{h}",
                m.width(),
                m.height()
            )));
        }
        let ids = ids_of(m.as_ref());
        if ids.is_empty() {
            return Err(Error::new_err(
                "the initial mask holds no object (every pixel is 0)",
            ));
        }
        let out = py.detach(|| -> PyResult<Image<u16>> {
            let mut st = lock(&self.state).map_err(poisoned)?;
            let v = self.variant;
            let pair = [(f.as_ref(), m.as_ref())];
            let mut rt = match &self.model {
                Some((t, _)) => v.build_with(Box::new(parse_model(t)?), &ids),
                None => v.build(&pair, &ids, self.seed),
            }
            .map_err(lib_err)?;
            if let Some(p) = &save_model {
                let tp = v.train_params(self.seed);
                let (rec, _) =
                    SpotRecogniser::train(&pair, &ids, v.spot_params(), &tp).map_err(lib_err)?;
                formats::write_atomic_io(p, |w| {
                    std::io::Write::write_all(w, rec.to_text().as_bytes())
                })
                .map_err(lib_err)?;
            }
            rt.init(f.as_ref(), m.as_ref()).map_err(lib_err)?;
            let ids = rt.ids_image().clone();
            st.rt = Some(rt);
            Ok(ids)
        })?;
        ids_to_py(py, &out)
    }

    /// Starts on `frame` from static recognition with the model (the
    /// command's `--auto`): each object's first region is the largest
    /// component its class wins, if at least `min_area` pixels; returns the
    /// first id image.
    #[pyo3(signature = (frame, min_area = 100))]
    fn init_auto<'py>(
        &self,
        py: Python<'py>,
        frame: &Bound<'py, PyAny>,
        min_area: usize,
    ) -> PyResult<Bound<'py, PyArrayDyn<u16>>> {
        let Some((text, classes)) = &self.model else {
            return Err(Error::new_err(
                "init_auto needs a model: RecognizeTrack(variant, model=FILE)",
            ));
        };
        let f = rgb_frame(frame, "frame")?;
        let out = py.detach(|| -> PyResult<Image<u16>> {
            let mut st = lock(&self.state).map_err(poisoned)?;
            let ids: Vec<u16> = (1..*classes as u16).collect();
            let mut rt = self
                .variant
                .build_with(Box::new(parse_model(text)?), &ids)
                .map_err(lib_err)?;
            rt.init_auto(f.as_ref(), min_area).map_err(lib_err)?;
            let ids = rt.ids_image().clone();
            st.rt = Some(rt);
            Ok(ids)
        })?;
        ids_to_py(py, &out)
    }

    /// One frame (uint8 RGB (H, W, 3), the size of the first): its
    /// object-id image, uint16 (H, W).
    fn step<'py>(
        &self,
        py: Python<'py>,
        frame: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<u16>>> {
        let arr = frame_arg(frame, "frame")?;
        let fb = frame_bytes(&arr, "frame")?;
        let rgb = fb.to_rgb();
        let v = rgb.rgb()?;
        let out = py.detach(|| -> PyResult<Image<u16>> {
            let mut st = lock(&self.state).map_err(poisoned)?;
            let rt = st
                .rt
                .as_mut()
                .ok_or_else(|| Error::new_err("call init or init_auto first"))?;
            Ok(rt.step(v).map_err(lib_err)?.clone())
        })?;
        ids_to_py(py, &out)
    }

    /// The thesis's figure-18 colouring of `frame` with the current labels
    /// (what `--viz` writes for a frame after `step(frame)`): uint8 RGB.
    fn figure18<'py>(
        &self,
        py: Python<'py>,
        frame: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<u8>>> {
        let arr = frame_arg(frame, "frame")?;
        let fb = frame_bytes(&arr, "frame")?;
        let rgb = fb.to_rgb();
        let v = rgb.rgb()?;
        let (w, h) = v.dims();
        let out = py.detach(|| -> PyResult<Image<Rgb8>> {
            let st = lock(&self.state).map_err(poisoned)?;
            let rt = st
                .rt
                .as_ref()
                .ok_or_else(|| Error::new_err("call init or init_auto first"))?;
            let mut out = Image::new(w, h).map_err(lib_err)?;
            recognize_track::viz::figure18_into(v, rt.labels(), &mut out).map_err(lib_err)?;
            Ok(out)
        })?;
        array_from_vec(py, bytemuck::cast_vec(out.into_vec()), &[h, w, 3])
    }

    /// The object ids tracked (after `init`), increasing.
    #[getter]
    fn ids(&self) -> PyResult<Vec<u16>> {
        let st = lock(&self.state).map_err(poisoned)?;
        Ok(st.rt.as_ref().map(|r| r.ids().to_vec()).unwrap_or_default())
    }

    /// The variant's name.
    #[getter]
    fn variant(&self) -> &'static str {
        self.variant.name()
    }

    fn __repr__(&self) -> String {
        format!("pursuit.RecognizeTrack({:?})", self.variant.name())
    }
}

/// The spot model of `pursuit recognize-track train --model FILE`, trained
/// on every `(frame, mask)` pair given (uint8 RGB frames, uint16/uint8 id
/// masks of the same size): returns `(model_text, report)`, the text what
/// the command writes (load it with `RecognizeTrack(model_text=...)` or
/// save it as a file for `--model`), the report `{"train_accuracy",
/// "validation_accuracy", "objects", "spots"}` (validation accuracy NaN
/// when the spots are too few for a validation split). The command's `--every K`
/// is `frames[::K]`; its feature study (the printed table) is not run.
#[pyfunction]
#[pyo3(signature = (frames, masks, *, features = "size+mean+variance", hidden = 180, seed = 0))]
fn train_model<'py>(
    py: Python<'py>,
    frames: Vec<Bound<'py, PyAny>>,
    masks: Vec<Bound<'py, PyAny>>,
    features: &str,
    hidden: usize,
    seed: u64,
) -> PyResult<(String, Bound<'py, PyDict>)> {
    if frames.len() != masks.len() {
        return Err(Error::new_err(format!(
            "{} frames but {} masks",
            frames.len(),
            masks.len()
        )));
    }
    if frames.is_empty() {
        return Err(Error::new_err("no labelled frame"));
    }
    let mut pairs: Vec<(Image<Rgb8>, Image<u16>)> = Vec::with_capacity(frames.len());
    for (i, (f, m)) in frames.iter().zip(&masks).enumerate() {
        let f = rgb_frame(f, "frame")?;
        let m = ids_arg(m, "mask")?;
        if m.dims() != f.dims() {
            return Err(Error::new_err(format!(
                "mask {i} is {}x{}, its frame {}x{}",
                m.width(),
                m.height(),
                f.width(),
                f.height()
            )));
        }
        pairs.push((f, m));
    }
    let fs = FeatureSet::parse(features).map_err(lib_err)?;
    let (text, train_acc, val_acc, nobj, nspots) =
        py.detach(|| -> PyResult<(String, f64, f64, usize, usize)> {
            let mut ids: Vec<u16> = pairs.iter().flat_map(|(_, m)| ids_of(m.as_ref())).collect();
            ids.sort_unstable();
            ids.dedup();
            if ids.is_empty() {
                return Err(Error::new_err(
                    "the masks hold no object: a training set needs at least two classes",
                ));
            }
            let sp = SpotParams::default();
            let params = SpotParams { features: fs, ..sp };
            let tp = TrainParams {
                hidden,
                seed,
                ..TrainParams::default()
            };
            let refs: Vec<_> = pairs
                .iter()
                .map(|(f, m)| (f.as_ref(), m.as_ref()))
                .collect();
            let mut samples = SpotSamples::default();
            for (f, m) in &refs {
                samples.extend(SpotRecogniser::samples(*f, *m, &ids, &sp).map_err(lib_err)?);
            }
            let spots = SpotRecogniser::filter_small(&samples, sp.min_train_size, ids.len() + 1)
                .labels
                .len();
            let (rec, rep) = SpotRecogniser::train(&refs, &ids, params, &tp).map_err(lib_err)?;
            Ok((
                rec.to_text(),
                rep.train_accuracy,
                rep.validation_accuracy,
                ids.len(),
                spots,
            ))
        })?;
    let d = PyDict::new(py);
    d.set_item("train_accuracy", train_acc)?;
    d.set_item("validation_accuracy", val_acc)?;
    d.set_item("objects", nobj)?;
    d.set_item("spots", nspots)?;
    Ok((text, d))
}

/// The recognize-track variants: a list of names (`--variant`).
#[pyfunction]
fn recognize_track_variants() -> Vec<&'static str> {
    Variant::ALL.iter().map(|v| v.name()).collect()
}

/// Adds the recognize-track bindings to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRecognizeTrack>()?;
    m.add_function(wrap_pyfunction!(train_model, m)?)?;
    m.add_function(wrap_pyfunction!(recognize_track_variants, m)?)?;
    Ok(())
}
