//! Linear and rank filters: separable correlation, Gaussian, box (mean) and
//! median, each with an explicit [`Border`](crate::Border) rule and OpenCV
//! parity where OpenCV defines the operation.

pub mod box_filter;
pub mod gaussian;
pub mod kernel;
pub mod median;
pub mod separable;

pub use box_filter::{box_filter, box_filter_f32, box_filter_f32_into, box_filter_into};
pub use gaussian::{
    GaussianParams, gaussian_blur, gaussian_blur_f32, gaussian_blur_f32_into, gaussian_blur_into,
};
pub use kernel::{Depth, deriv_kernel, gaussian_kernel, gaussian_kernel_fixed, gaussian_ksize};
pub use median::{MedianChannel, median_blur, median_blur_into};
pub use separable::{sep_filter, sep_filter_i16_into, sep_filter_into, sep_filter_u8_fixed_into};
