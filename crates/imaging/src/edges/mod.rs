//! Derivatives and edges: Roberts, Prewitt, Sobel, Scharr and Laplacian
//! operators, gradient magnitude and orientation, and Canny's detector.

pub mod canny;
pub mod derivative;

pub use canny::{Canny, CannyParams, canny, canny_into};
pub use derivative::{
    GradientNorm, laplacian, laplacian_f32, laplacian_f32_into, laplacian_into, magnitude,
    orientation, prewitt, prewitt_f32, prewitt_f32_into, prewitt_into, roberts, roberts_f32,
    roberts_f32_into, roberts_into, scharr, scharr_f32, scharr_f32_into, scharr_into, sobel,
    sobel_f32, sobel_f32_into, sobel_into,
};
