//! # recognize-track: integrated recognition and tracking (layer 2)
//!
//! Scope (filled by its own issue): the thesis framework for N objects run
//! per frame: static recognition (Felzenszwalb-Huttenlocher spots, spot
//! features, a two-layer perceptron, structural reclassification, Gabor
//! features), dynamic recognition (the recursive class-probability images of
//! eq 7 and the possibility images of Table 1), and the tracking decision
//! (seeded region growing and the predictive model of eqs 9-17), plus
//! presence control and Kalman/particle prediction.
//!
//! Seam: a `StaticRecogniser` trait (a frame in, per-pixel class
//! probabilities out); dynamic recognition and the decision step work with
//! any implementation.
#![deny(missing_docs)]
