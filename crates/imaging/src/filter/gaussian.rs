//! Gaussian blur (OpenCV `GaussianBlur`), 8-bit fixed point and float.

use super::kernel::{Depth, gaussian_kernel_fixed_into, gaussian_kernel_into, gaussian_ksize};
use super::separable::{sep_filter_into, sep_filter_u8_fixed_into};
use crate::border::Border;
use crate::error::{ImagingError, Result};
use crate::image::{Image, ImageMut, ImageRef};
use crate::pixel::Pixel;
use crate::scratch::Pooled;

/// Parameters of [`gaussian_blur`] / [`gaussian_blur_f32`], named as
/// `cv2.GaussianBlur(src, ksize, sigmaX, sigmaY, borderType)`.
///
/// Rules (OpenCV's): `sigma_y <= 0` means `sigma_y = sigma_x`; with no
/// `ksize`, each size is derived from its sigma ([`gaussian_ksize`]); with a
/// `ksize` and `sigma <= 0`, sigma is derived from the size
/// ([`gaussian_kernel`](super::gaussian_kernel)).
///
/// # Example
/// ```
/// use imaging::{Border, filter::GaussianParams};
/// let p = GaussianParams::new(1.1).with_ksize(5, 5).with_border(Border::Replicate);
/// assert_eq!(p.ksize, Some((5, 5)));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct GaussianParams {
    /// Horizontal standard deviation in pixels.
    pub sigma_x: f64,
    /// Vertical standard deviation; `<= 0` means "same as `sigma_x`".
    pub sigma_y: f64,
    /// Kernel size `(width, height)`, both odd; `None` = automatic from sigma.
    pub ksize: Option<(usize, usize)>,
    /// Border rule (OpenCV default `BORDER_REFLECT_101`).
    pub border: Border,
}

impl Default for GaussianParams {
    /// `sigma = 1`, automatic size, [`Border::Reflect101`].
    fn default() -> Self {
        Self::new(1.0)
    }
}

impl GaussianParams {
    /// Isotropic blur of standard deviation `sigma`, automatic size, reflect-101 border.
    pub fn new(sigma: f64) -> Self {
        GaussianParams {
            sigma_x: sigma,
            sigma_y: 0.0,
            ksize: None,
            border: Border::Reflect101,
        }
    }
    /// Sets an explicit kernel size (both odd).
    pub fn with_ksize(mut self, width: usize, height: usize) -> Self {
        self.ksize = Some((width, height));
        self
    }
    /// Sets a different vertical sigma.
    pub fn with_sigma_y(mut self, sigma_y: f64) -> Self {
        self.sigma_y = sigma_y;
        self
    }
    /// Sets the border rule.
    pub fn with_border(mut self, border: Border) -> Self {
        self.border = border;
        self
    }

    fn resolve(&self, depth: Depth) -> Result<((usize, f64), (usize, f64))> {
        let sy = if self.sigma_y > 0.0 {
            self.sigma_y
        } else {
            self.sigma_x
        };
        let (kx, ky) = match self.ksize {
            Some(k) => k,
            None => (
                gaussian_ksize(self.sigma_x, depth)?,
                gaussian_ksize(sy, depth)?,
            ),
        };
        if kx % 2 == 0 || ky % 2 == 0 || kx == 0 || ky == 0 {
            return Err(ImagingError::param("ksize", "must be odd and positive"));
        }
        Ok(((kx, self.sigma_x), (ky, sy)))
    }
}

/// Gaussian blur of an 8-bit image (gray or colour), bit-exact with OpenCV's
/// 8-bit `GaussianBlur`: 1-D kernels in 8-bit fixed point
/// ([`gaussian_kernel_fixed`](super::gaussian_kernel_fixed)) and `dst = (sum kx ky src + 2^15) >> 16`.
/// Output has the size of `src`.
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `dst` differs in size,
/// [`ImagingError::InvalidParameter`] for an even size or a non-positive sigma without a size.
pub fn gaussian_blur_into<P: Pixel<Channel = u8>>(
    src: ImageRef<'_, P>,
    dst: ImageMut<'_, P>,
    params: &GaussianParams,
) -> Result<()> {
    let ((kx, sx), (ky, sy)) = params.resolve(Depth::U8)?;
    // Kernels in per-thread reused vectors: no allocation per call.
    let mut k = Pooled::<(Vec<u16>, Vec<u16>, Vec<f64>)>::take();
    let (fx, fy, tmp) = &mut *k;
    gaussian_kernel_fixed_into(kx, sx, fx, tmp)?;
    gaussian_kernel_fixed_into(ky, sy, fy, tmp)?;
    sep_filter_u8_fixed_into(src, dst, fx, fy, params.border)
}

/// Allocating form of [`gaussian_blur_into`].
///
/// # Errors
/// As [`gaussian_blur_into`].
///
/// # Example
/// ```
/// use imaging::{Image, filter::{gaussian_blur, GaussianParams}};
/// let img = Image::<u8>::filled(9, 7, 77)?;
/// let out = gaussian_blur(img.as_ref(), &GaussianParams::new(1.5))?;
/// assert!(out.as_slice().iter().all(|&v| v == 77));
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn gaussian_blur<P: Pixel<Channel = u8>>(
    src: ImageRef<'_, P>,
    params: &GaussianParams,
) -> Result<Image<P>> {
    let mut dst = Image::zeros_like(src);
    gaussian_blur_into(src, dst.as_mut(), params)?;
    Ok(dst)
}

/// Gaussian blur of a float image (gray or colour) with the `f32` kernels of
/// `cv2.getGaussianKernel` (automatic size `round(8 sigma + 1) | 1`).
///
/// # Errors
/// As [`gaussian_blur_into`].
pub fn gaussian_blur_f32_into<P: Pixel<Channel = f32>>(
    src: ImageRef<'_, P>,
    dst: ImageMut<'_, P>,
    params: &GaussianParams,
) -> Result<()> {
    let ((kx, sx), (ky, sy)) = params.resolve(Depth::F32)?;
    let mut k = Pooled::<(Vec<f32>, Vec<f32>, Vec<f64>)>::take();
    let (fx, fy, tmp) = &mut *k;
    for (out, n, s) in [(&mut *fx, kx, sx), (&mut *fy, ky, sy)] {
        gaussian_kernel_into(n, s, tmp)?;
        out.clear();
        out.extend(tmp.iter().map(|&v| v as f32));
    }
    sep_filter_into(src, dst, fx, fy, params.border)
}

/// Allocating form of [`gaussian_blur_f32_into`].
///
/// # Errors
/// As [`gaussian_blur_into`].
pub fn gaussian_blur_f32<P: Pixel<Channel = f32>>(
    src: ImageRef<'_, P>,
    params: &GaussianParams,
) -> Result<Image<P>> {
    let mut dst = Image::zeros_like(src);
    gaussian_blur_f32_into(src, dst.as_mut(), params)?;
    Ok(dst)
}
