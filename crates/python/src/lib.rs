//! # pursuit (Python): the `pursuit._pursuit` extension module
//!
//! Python bindings of the Pursuit crates on numpy arrays, built by maturin
//! (see `README.md`). What is bound comes from the libraries' own
//! registries, the same tables the `pursuit` command builds from, so a name
//! and a `key=value` parameter mean the same thing in Python and on the
//! command line:
//!
//! - [`detect`]: `Detector(name, **params)` (`detection::registry`), with
//!   `apply(frame) -> mask` and `background()`;
//! - [`dense`]: `flow(a, b, method, **params)` and `DenseFlow`
//!   (`flow::dense::registry`);
//! - [`track`]: `Tracker(name, **params)` (`appearance::registry`);
//! - [`kalman`]: `KalmanFilter(n, m, c)` over `estimation::kalman::KalmanFilter`;
//! - [`mot`]: `MultiTracker(name, **params)` (`estimation::mot::TrackerConfig`);
//! - [`sparse`]: `calcOpticalFlowPyrLK` and `lk` (`flow::sparse::PyramidLk`)
//!   and `PointTracker` (`flow::sparse::KltTracker`, `pursuit points`);
//! - [`motion`]: `analyze_flow` (`flow::motion_form`, `pursuit flow analyze`);
//! - [`rt`]: `RecognizeTrack` and `train_model` (`recognize_track`,
//!   `pursuit recognize-track`);
//! - [`io`]: images, frame sequences, `.flo`/KITTI flow, MOTChallenge text,
//!   OTB boxes and CDnet result masks (`formats`).
//!
//! Conventions, for every binding: frames are `uint8` arrays `(H, W)` (gray)
//! or `(H, W, 3)` (**RGB**, not OpenCV's BGR), borrowed without a copy when
//! C-contiguous (copied once otherwise); boxes are `(x, y, w, h)` tuples,
//! 0-based like OpenCV's (the file readers and writers convert the 1-based
//! OTB and MOTChallenge files at the boundary, as the library does); the
//! GIL is released while the library works; a library error becomes a
//! `pursuit.Error` (a `ValueError`) with the library's message, an I/O
//! error an `OSError`.
#![deny(missing_docs)]

use pyo3::prelude::*;

mod convert;
pub mod dense;
pub mod detect;
pub mod io;
pub mod kalman;
pub mod mot;
pub mod motion;
pub mod rt;
pub mod sparse;
pub mod track;

pub use convert::Error;

/// The extension module `pursuit._pursuit` (re-exported by the `pursuit`
/// package's `__init__.py`).
#[pymodule]
fn _pursuit(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("Error", m.py().get_type::<Error>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    detect::register(m)?;
    dense::register(m)?;
    track::register(m)?;
    kalman::register(m)?;
    mot::register(m)?;
    io::register(m)?;
    sparse::register(m)?;
    motion::register(m)?;
    rt::register(m)?;
    Ok(())
}
