//! Isophote-curvature cornerness: Kitchen-Rosenfeld (1982) and
//! Zuniga-Haralick (1983).
//!
//! Both measure how fast the gradient direction turns along an edge. With
//! `N = Ixx Iy^2 + Iyy Ix^2 - 2 Ixy Ix Iy` and `G = Ix^2 + Iy^2`:
//! - Kitchen-Rosenfeld: `K_KR = N / G` (isophote curvature times |grad I|),
//!   derivatives by Sobel operators normalised to unit gain.
//! - Zuniga-Haralick: `K_ZH = N / G^(3/2)` (the isophote curvature itself),
//!   derivatives from a least-squares bicubic facet fit over a window. The
//!   paper writes `K = -2 (k2^2 k6 - k2 k3 k5 + k3^2 k4) / (k2^2 + k3^2)^(3/2)`
//!   for `f(r, c) = k1 + k2 r + k3 c + k4 r^2 + k5 r c + k6 c^2 + ...`; since
//!   `Ir = k2, Ic = k3, Irr = 2 k4, Irc = k5, Icc = 2 k6` that is `-N / G^(3/2)`
//!   (the sign only fixes which side of the edge is "inside"; corners are
//!   large `|K|`). We return `+N / G^(3/2)`, the same sign as `K_KR`.
//!
//! Pixels with `|grad I| <= min_gradient` get 0 (the curvature of a flat
//! patch is undefined; Zuniga-Haralick only rate edge pixels).

use crate::border::Border;
use crate::error::{ImagingError, Result};
use crate::filter::deriv_kernel;
use crate::filter::separable::{for_each_row, sep_filter_into};
use crate::image::{Image, ImageMut, ImageRef};

/// Parameters of [`kitchen_rosenfeld`] and [`zuniga_haralick`].
///
/// # Example
/// ```
/// use imaging::corners::CurvatureParams;
/// let p = CurvatureParams::new(5).with_min_gradient(2.0);
/// assert_eq!((p.window, p.min_gradient), (5, 2.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct CurvatureParams {
    /// Derivative support: Sobel aperture (1, 3, 5, 7) for Kitchen-Rosenfeld,
    /// facet window (odd, >= 5) for Zuniga-Haralick. Default 5.
    pub window: usize,
    /// Gradient magnitude (grey levels per pixel) at or below which the output is 0.
    pub min_gradient: f32,
    /// Border rule for the derivatives.
    pub border: Border,
}

impl Default for CurvatureParams {
    fn default() -> Self {
        CurvatureParams {
            window: 5,
            min_gradient: 1.0,
            border: Border::Reflect101,
        }
    }
}

impl CurvatureParams {
    /// Derivative support `window`, `min_gradient = 1`, reflect-101 border.
    pub fn new(window: usize) -> Self {
        CurvatureParams {
            window,
            ..Default::default()
        }
    }
    /// Replaces the gradient threshold.
    pub fn with_min_gradient(mut self, g: f32) -> Self {
        self.min_gradient = g;
        self
    }
    /// Replaces the border rule.
    pub fn with_border(mut self, border: Border) -> Self {
        self.border = border;
        self
    }
}

/// A derivative kernel as a sum of separable terms `(kx, ky)`.
type SepSum = Vec<(Vec<f32>, Vec<f32>)>;

/// Sobel kernels for `(dx, dy)` normalised so a polynomial `x^dx y^dy / (dx! dy!)` gives 1.
fn sobel_unit(dx: usize, dy: usize, ksize: usize) -> Result<SepSum> {
    let kx = deriv_kernel(dx, ksize)?;
    let ky = deriv_kernel(dy, ksize)?;
    let gain = |k: &[i32], order: usize| -> f64 {
        let r = (k.len() / 2) as f64;
        let fact = if order == 2 { 2.0 } else { 1.0 };
        k.iter()
            .enumerate()
            .map(|(i, &v)| v as f64 * (i as f64 - r).powi(order as i32) / fact)
            .sum()
    };
    let g = gain(&kx, dx) * gain(&ky, dy);
    let tx = kx.iter().map(|&v| (v as f64 / g) as f32).collect();
    let ty = ky.iter().map(|&v| v as f32).collect();
    Ok(vec![(tx, ty)])
}

/// Discrete orthogonal polynomials of degree 0..=3 on `t = -r..=r` as monomial
/// coefficients, with their squared norms.
fn orthogonal_polys(r: usize) -> Vec<([f64; 4], f64)> {
    let ts: Vec<f64> = (-(r as isize)..=r as isize).map(|t| t as f64).collect();
    let eval = |c: &[f64; 4], t: f64| c[0] + t * (c[1] + t * (c[2] + t * c[3]));
    let dot = |a: &[f64; 4], b: &[f64; 4]| ts.iter().map(|&t| eval(a, t) * eval(b, t)).sum::<f64>();
    let mut out: Vec<([f64; 4], f64)> = Vec::new();
    for d in 0..4 {
        let mut c = [0.0; 4];
        c[d] = 1.0;
        for (p, n) in &out {
            let proj = dot(&c, p) / n;
            for k in 0..4 {
                c[k] -= proj * p[k];
            }
        }
        let n = dot(&c, &c);
        out.push((c, n));
    }
    out
}

/// Facet-model kernel for `d^a/dx^a d^b/dy^b` at the window centre of the
/// least-squares fit by `sum_{i+j<=3} c_ij P_i(x) P_j(y)`: since the products
/// are orthogonal, `c_ij = <f, P_i P_j> / (|P_i|^2 |P_j|^2)`, so the kernel is
/// `sum_j [P_j^(b)(0) P_j(y) / |P_j|^2] [sum_{i<=3-j} P_i^(a)(0) P_i(x) / |P_i|^2]`.
fn facet_kernel(a: usize, b: usize, r: usize) -> SepSum {
    let polys = orthogonal_polys(r);
    // k-th derivative at 0 of a cubic with monomial coefficients c.
    let deriv0 = |c: &[f64; 4], k: usize| c[k] * [1.0, 1.0, 2.0, 6.0][k];
    let sample = |c: &[f64; 4]| -> Vec<f64> {
        (-(r as isize)..=r as isize)
            .map(|t| {
                let t = t as f64;
                c[0] + t * (c[1] + t * (c[2] + t * c[3]))
            })
            .collect()
    };
    let mut terms = Vec::new();
    for (j, (pj, nj)) in polys.iter().enumerate() {
        let wy = deriv0(pj, b) / nj;
        if wy == 0.0 {
            continue;
        }
        let ky: Vec<f32> = sample(pj).iter().map(|v| (v * wy) as f32).collect();
        let mut kx = vec![0f64; 2 * r + 1];
        for (pi, ni) in polys.iter().take(4 - j) {
            let wx = deriv0(pi, a) / ni;
            for (k, v) in kx.iter_mut().zip(sample(pi)) {
                *k += wx * v;
            }
        }
        if kx.iter().any(|&v| v != 0.0) {
            terms.push((kx.iter().map(|&v| v as f32).collect(), ky));
        }
    }
    terms
}

/// Applies a sum of separable kernels.
fn apply(
    src: ImageRef<'_, f32>,
    k: &SepSum,
    border: Border,
    tmp: &mut Image<f32>,
) -> Result<Image<f32>> {
    let mut acc = Image::zeros_like(src);
    for (i, (kx, ky)) in k.iter().enumerate() {
        if i == 0 {
            sep_filter_into(src, acc.as_mut(), kx, ky, border)?;
        } else {
            sep_filter_into(src, tmp.as_mut(), kx, ky, border)?;
            for (a, &t) in acc.as_mut_slice().iter_mut().zip(tmp.as_slice()) {
                *a += t;
            }
        }
    }
    Ok(acc)
}

fn curvature_into(
    src: ImageRef<'_, u8>,
    dst: ImageMut<'_, f32>,
    kernels: [SepSum; 5],
    params: &CurvatureParams,
    power: f32,
) -> Result<()> {
    let f = src.map(|v| v as f32);
    let mut tmp = Image::zeros_like(src);
    let mut d = Vec::with_capacity(5);
    for k in &kernels {
        d.push(apply(f.as_ref(), k, params.border, &mut tmp)?);
    }
    let (ix, iy, ixx, ixy, iyy) = (&d[0], &d[1], &d[2], &d[3], &d[4]);
    let g2min = params.min_gradient.max(0.0).powi(2);
    for_each_row(
        dst,
        || (),
        |_, y, out| {
            let rows = (ix.row(y), iy.row(y), ixx.row(y), ixy.row(y), iyy.row(y));
            for (x, o) in out.iter_mut().enumerate() {
                let (gx, gy) = (rows.0[x], rows.1[x]);
                let g2 = gx * gx + gy * gy;
                let n = rows.2[x] * gy * gy + rows.4[x] * gx * gx - 2.0 * rows.3[x] * gx * gy;
                *o = if g2 > g2min {
                    if power == 1.0 {
                        n / g2
                    } else {
                        n / (g2 * g2.sqrt())
                    }
                } else {
                    0.0
                };
            }
        },
    );
    Ok(())
}

/// Kitchen-Rosenfeld cornerness `(Ixx Iy^2 + Iyy Ix^2 - 2 Ixy Ix Iy) /
/// (Ix^2 + Iy^2)` (Kitchen & Rosenfeld 1982, "Gray-level corner
/// detection"), with Sobel derivatives of aperture `window` scaled to unit
/// gain (grey levels per pixel); 0 where `|grad I| <= min_gradient`. Output
/// has the size of `src`, in grey levels per pixel.
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `dst` differs in size,
/// [`ImagingError::InvalidParameter`] if `window` is not 3, 5 or 7.
pub fn kitchen_rosenfeld_into(
    src: ImageRef<'_, u8>,
    dst: ImageMut<'_, f32>,
    params: &CurvatureParams,
) -> Result<()> {
    dst.expect_dims(src.dims(), "kitchen_rosenfeld destination")?;
    let k = params.window;
    if !matches!(k, 3 | 5 | 7) {
        return Err(ImagingError::param(
            "window",
            "Sobel aperture must be 3, 5 or 7",
        ));
    }
    let kernels = [
        sobel_unit(1, 0, k)?,
        sobel_unit(0, 1, k)?,
        sobel_unit(2, 0, k)?,
        sobel_unit(1, 1, k)?,
        sobel_unit(0, 2, k)?,
    ];
    curvature_into(src, dst, kernels, params, 1.0)
}

/// Allocating form of [`kitchen_rosenfeld_into`].
///
/// # Errors
/// As [`kitchen_rosenfeld_into`].
///
/// # Example
/// ```
/// use imaging::{Image, corners::{kitchen_rosenfeld, CurvatureParams}};
/// let img = Image::<u8>::from_fn(20, 20, |x, y| if x >= 10 && y >= 10 { 200 } else { 0 })?;
/// let k = kitchen_rosenfeld(img.as_ref(), &CurvatureParams::new(3))?;
/// assert!(k.get(10, 10).abs() > 10.0 * k.get(15, 10).abs().max(1e-3));
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn kitchen_rosenfeld(src: ImageRef<'_, u8>, params: &CurvatureParams) -> Result<Image<f32>> {
    let mut dst = Image::zeros_like(src);
    kitchen_rosenfeld_into(src, dst.as_mut(), params)?;
    Ok(dst)
}

/// Zuniga-Haralick cornerness `(Ixx Iy^2 + Iyy Ix^2 - 2 Ixy Ix Iy) /
/// (Ix^2 + Iy^2)^(3/2)` (Zuniga & Haralick 1983, "Corner detection using the
/// facet model"; sign discussed in the module docs), with the derivatives at
/// each pixel of the least-squares bicubic facet fit over a `window x window`
/// neighbourhood (exact for cubic images); 0 where `|grad I| <=
/// min_gradient`. Output has the size of `src`, in 1/pixels.
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `dst` differs in size,
/// [`ImagingError::InvalidParameter`] if `window` is even or below 5.
pub fn zuniga_haralick_into(
    src: ImageRef<'_, u8>,
    dst: ImageMut<'_, f32>,
    params: &CurvatureParams,
) -> Result<()> {
    dst.expect_dims(src.dims(), "zuniga_haralick destination")?;
    let k = params.window;
    if k < 5 || k.is_multiple_of(2) {
        return Err(ImagingError::param(
            "window",
            "facet window must be odd and >= 5",
        ));
    }
    let r = k / 2;
    let kernels = [
        facet_kernel(1, 0, r),
        facet_kernel(0, 1, r),
        facet_kernel(2, 0, r),
        facet_kernel(1, 1, r),
        facet_kernel(0, 2, r),
    ];
    curvature_into(src, dst, kernels, params, 1.5)
}

/// Allocating form of [`zuniga_haralick_into`].
///
/// # Errors
/// As [`zuniga_haralick_into`].
pub fn zuniga_haralick(src: ImageRef<'_, u8>, params: &CurvatureParams) -> Result<Image<f32>> {
    let mut dst = Image::zeros_like(src);
    zuniga_haralick_into(src, dst.as_mut(), params)?;
    Ok(dst)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Applies a separable-sum kernel at the centre of a sampled polynomial.
    fn at_centre(k: &SepSum, f: impl Fn(f64, f64) -> f64) -> f64 {
        let mut s = 0.0;
        for (kx, ky) in k {
            let r = (kx.len() / 2) as f64;
            for (j, &b) in ky.iter().enumerate() {
                for (i, &a) in kx.iter().enumerate() {
                    s += a as f64 * b as f64 * f(i as f64 - r, j as f64 - r);
                }
            }
        }
        s
    }

    /// The facet fit is exact on cubics, so its kernels return the true
    /// derivatives at the centre of any cubic polynomial.
    #[test]
    fn facet_kernels_are_exact_on_cubics() {
        let f = |x: f64, y: f64| {
            3.0 + 2.0 * x - 1.5 * y + 0.7 * x * x + 0.3 * x * y - 0.4 * y * y + 0.1 * x * x * x
                - 0.2 * x * x * y
                + 0.05 * x * y * y
                + 0.08 * y * y * y
        };
        for r in [2, 3] {
            let cases = [
                ((1, 0), 2.0),
                ((0, 1), -1.5),
                ((2, 0), 1.4),
                ((1, 1), 0.3),
                ((0, 2), -0.8),
            ];
            for ((a, b), want) in cases {
                let got = at_centre(&facet_kernel(a, b, r), f);
                assert!(
                    (got - want).abs() < 1e-4,
                    "r={r} d=({a},{b}) got {got} want {want}"
                );
            }
        }
    }

    /// Unit-gain Sobel kernels return the true derivatives of quadratics.
    #[test]
    fn sobel_unit_gain_on_quadratics() {
        let f =
            |x: f64, y: f64| 1.0 + 2.0 * x - 3.0 * y + 0.5 * x * x + 0.25 * x * y - 0.75 * y * y;
        for k in [3, 5, 7] {
            let cases = [
                ((1, 0), 2.0),
                ((0, 1), -3.0),
                ((2, 0), 1.0),
                ((1, 1), 0.25),
                ((0, 2), -1.5),
            ];
            for ((a, b), want) in cases {
                let got = at_centre(&sobel_unit(a, b, k).unwrap(), f);
                assert!(
                    (got - want).abs() < 1e-4,
                    "k={k} d=({a},{b}) got {got} want {want}"
                );
            }
        }
    }
}
