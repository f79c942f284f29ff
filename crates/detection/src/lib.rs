//! # detection: motion detection (layer 1, on `imaging`)
//!
//! Scope (filled by its own issue): frame differencing (two- and
//! three-frame), the cumulative difference image, moving edges, the
//! running-average and median backgrounds, Stauffer-Grimson MOG and
//! Zivkovic's MOG2 with shadows, the Horprasert brightness/chromaticity
//! model, and a shared post-processing stage that turns masks into blobs.
//!
//! Seam: one `Detector` trait, frames in order in, a foreground mask per
//! frame out (plus the background image where the model has one). A new
//! detector is a new module implementing it; the CLI, eval and blob stage
//! work with any implementation unchanged.
#![deny(missing_docs)]
