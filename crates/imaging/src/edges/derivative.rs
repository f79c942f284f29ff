//! Image derivatives. 8-bit input gives `i16` output (exact integer sums,
//! saturated, as `cv2.Sobel(src, cv2.CV_16S, ...)`), float input gives `f32`.
//! All operators are correlations (OpenCV's convention): `dx` responds
//! positively to intensity increasing to the right, `dy` downwards.

use crate::border::Border;
use crate::error::{ImagingError, Result};
use crate::filter::kernel::{DerivTaps, deriv_taps};
use crate::filter::separable::{
    for_each_row_pooled, pad_row, sep_filter_i16_into, sep_filter_into,
};
use crate::image::{Image, ImageMut, ImageRef};
use crate::pixel::Pixel;
use crate::scratch::{Pooled, refill};
use crate::simd::isa::{Isa, isa_fn};

fn sobel_kernels(dx: usize, dy: usize, ksize: usize) -> Result<(DerivTaps, DerivTaps)> {
    if dx + dy == 0 {
        return Err(ImagingError::param(
            "dx, dy",
            "at least one derivative order must be > 0",
        ));
    }
    if dx > 2 || dy > 2 {
        return Err(ImagingError::param(
            "dx, dy",
            "derivative orders must be 0, 1 or 2",
        ));
    }
    Ok((deriv_taps(dx, ksize)?, deriv_taps(dy, ksize)?))
}

/// Sobel derivative of order `(dx, dy)` (each 0..=2, not both 0) with
/// aperture `ksize` in {1, 3, 5, 7}, as `cv2.Sobel(src, CV_16S, dx, dy,
/// ksize, borderType=border)`: the separable kernel `deriv_kernel(dx, ksize)`
/// along x times `deriv_kernel(dy, ksize)` along y. Output has the size of
/// `src`; sums are exact and saturated to `i16`.
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `dst` differs in size,
/// [`ImagingError::InvalidParameter`] for bad orders or aperture.
pub fn sobel_into(
    src: ImageRef<'_, u8>,
    dst: ImageMut<'_, i16>,
    dx: usize,
    dy: usize,
    ksize: usize,
    border: Border,
) -> Result<()> {
    if ksize == 3 && dx + dy == 1 {
        // The direct kernel needs no tap vectors: nothing allocated per call.
        dst.expect_dims(src.dims(), "sobel destination")?;
        sobel3_first(Isa::detect(), src, dst, dx == 1, border);
        return Ok(());
    }
    let (kx, ky) = sobel_kernels(dx, dy, ksize)?;
    sep_filter_i16_into(src, dst, kx.as_slice(), ky.as_slice(), border)
}

/// One row of the direct 3x3 first-order Sobel from the source rows
/// `r = [y - 1, y, y + 1]` (after the border rule): `d/dx` is the vertical
/// `[1 2 1]` sum into the padded `buf` then `buf[x+1] - buf[x-1]`; `d/dy` is
/// `r2 - r0` then the horizontal `[1 2 1]` sum. Each pass is one loop over
/// whole rows that the compiler vectorises in `i16` (16 pixels per AVX2
/// step; `buf` stays in L1, and a fused single pass reading the three rows
/// at `x - 1` and `x + 1` measured about 10% slower: six widening loads per
/// 16 pixels instead of five). The one-pixel padding of `buf` comes from
/// the border columns found once per call (`Border::index`; zero outside for
/// [`Border::Zero`]); the vertical pass is column-wise, so this equals
/// padding the image. All sums fit `i16` (at most `4 * 255`).
#[inline(always)]
fn sobel3_row_impl(
    r: [&[u8]; 3],
    buf: &mut [i16],
    is_dx: bool,
    pads: (Option<usize>, Option<usize>),
    out: &mut [i16],
) {
    let w = out.len();
    let [r0, r1, r2] = r.map(|r| &r[..w]);
    let buf = &mut buf[..w + 2];
    {
        let b = &mut buf[1..w + 1];
        if is_dx {
            for (((b, &a), &m), &c) in b.iter_mut().zip(r0).zip(r1).zip(r2) {
                *b = a as i16 + 2 * m as i16 + c as i16;
            }
        } else {
            for ((b, &a), &c) in b.iter_mut().zip(r0).zip(r2) {
                *b = c as i16 - a as i16;
            }
        }
    }
    let pad = |i: Option<usize>, buf: &[i16]| i.map_or(0, |i| buf[i + 1]);
    buf[0] = pad(pads.0, buf);
    buf[w + 1] = pad(pads.1, buf);
    let (b0, b1, b2) = (&buf[..w], &buf[1..w + 1], &buf[2..w + 2]);
    if is_dx {
        for ((o, &p), &n) in out.iter_mut().zip(b0).zip(b2) {
            *o = n - p;
        }
    } else {
        for (((o, &p), &m), &n) in out.iter_mut().zip(b0).zip(b1).zip(b2) {
            *o = p + 2 * m + n;
        }
    }
}
isa_fn! {
    fn sobel3_row(r: [&[u8]; 3], buf: &mut [i16], is_dx: bool, pads: (Option<usize>, Option<usize>), out: &mut [i16])
        => avx2: sobel3_row_impl, portable: sobel3_row_impl
}

/// The 3x3 first-order Sobel (`is_dx`: `d/dx`, else `d/dy`) row by row,
/// parallel over rows for large images, with one `w + 2` row buffer per
/// task (and, for [`Border::Zero`] only, one zero row for the rows
/// outside). The border rows and columns are resolved once per call
/// (once, and interior rows skip `Border::index`), which is what
/// remained of the per-row overhead.
pub(crate) fn sobel3_first(
    isa: Isa,
    src: ImageRef<'_, u8>,
    dst: ImageMut<'_, i16>,
    is_dx: bool,
    border: Border,
) {
    let (w, h) = src.dims();
    let zero = if border == Border::Zero {
        vec![0u8; w]
    } else {
        Vec::new()
    };
    let row = |y: isize| match border.index(y, h) {
        Some(i) => src.row(i),
        None => &zero[..],
    };
    let pads = (border.index(-1, w), border.index(w as isize, w));
    for_each_row_pooled(
        dst,
        |buf: &mut Vec<i16>| refill(buf, w + 2, 0),
        |buf, y, out| {
            let r = if y >= 1 && y + 1 < h {
                [src.row(y - 1), src.row(y), src.row(y + 1)]
            } else {
                let y = y as isize;
                [row(y - 1), row(y), row(y + 1)]
            };
            sobel3_row(isa, r, buf, is_dx, pads, out);
        },
    );
}

/// Allocating form of [`sobel_into`].
///
/// # Errors
/// As [`sobel_into`].
///
/// # Example
/// ```
/// use imaging::{Border, Image, edges::sobel};
/// let img = Image::<u8>::from_fn(5, 5, |x, _| 10 * x as u8)?;
/// let gx = sobel(img.as_ref(), 1, 0, 3, Border::Reflect101)?;
/// assert_eq!(gx.get(2, 2), 80); // (30 - 10) * (1 + 2 + 1)
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn sobel(
    src: ImageRef<'_, u8>,
    dx: usize,
    dy: usize,
    ksize: usize,
    border: Border,
) -> Result<Image<i16>> {
    let mut dst = Image::zeros_like(src);
    sobel_into(src, dst.as_mut(), dx, dy, ksize, border)?;
    Ok(dst)
}

/// Float Sobel derivative, as [`sobel_into`] with `f32` arithmetic.
///
/// # Errors
/// As [`sobel_into`].
pub fn sobel_f32_into(
    src: ImageRef<'_, f32>,
    dst: ImageMut<'_, f32>,
    dx: usize,
    dy: usize,
    ksize: usize,
    border: Border,
) -> Result<()> {
    let (kx, ky) = sobel_kernels(dx, dy, ksize)?;
    let ((kx, nx), (ky, ny)) = (kx.to_f32(), ky.to_f32());
    sep_filter_into(src, dst, &kx[..nx], &ky[..ny], border)
}

/// Allocating form of [`sobel_f32_into`].
///
/// # Errors
/// As [`sobel_into`].
pub fn sobel_f32(
    src: ImageRef<'_, f32>,
    dx: usize,
    dy: usize,
    ksize: usize,
    border: Border,
) -> Result<Image<f32>> {
    let mut dst = Image::zeros_like(src);
    sobel_f32_into(src, dst.as_mut(), dx, dy, ksize, border)?;
    Ok(dst)
}

/// Along the derivative for Scharr and Prewitt (`[-1 0 1]`), and the
/// smoothing across each uses.
const CENTRAL: [i32; 3] = [-1, 0, 1];
const SCHARR: [i32; 3] = [3, 10, 3];
const PREWITT: [i32; 3] = [1, 1, 1];

/// The source types of the derivative operators, with the output type
/// each gives: `u8` gives exact sums saturated to `i16` (OpenCV's
/// `CV_16S`), `f32` gives `f32`. The one generic path behind the public
/// `scharr*`, `prewitt*` and `roberts*` functions.
trait DerivSource: Pixel<Channel = Self> {
    /// Output pixel type.
    type Out: Pixel<Channel = Self::Out> + std::ops::Sub<Output = Self::Out>;
    /// Separable correlation with integer taps into `dst`.
    fn sep_into(
        src: ImageRef<'_, Self>,
        dst: ImageMut<'_, Self::Out>,
        kx: &[i32; 3],
        ky: &[i32; 3],
        border: Border,
    ) -> Result<()>;
    /// The value in the output type.
    fn widen(self) -> Self::Out;
}

impl DerivSource for u8 {
    type Out = i16;
    fn sep_into(
        src: ImageRef<'_, u8>,
        dst: ImageMut<'_, i16>,
        kx: &[i32; 3],
        ky: &[i32; 3],
        border: Border,
    ) -> Result<()> {
        sep_filter_i16_into(src, dst, kx, ky, border)
    }
    #[inline(always)]
    fn widen(self) -> i16 {
        self as i16
    }
}

impl DerivSource for f32 {
    type Out = f32;
    fn sep_into(
        src: ImageRef<'_, f32>,
        dst: ImageMut<'_, f32>,
        kx: &[i32; 3],
        ky: &[i32; 3],
        border: Border,
    ) -> Result<()> {
        sep_filter_into(
            src,
            dst,
            &kx.map(|v| v as f32),
            &ky.map(|v| v as f32),
            border,
        )
    }
    #[inline(always)]
    fn widen(self) -> f32 {
        self
    }
}

/// First-order `[-1 0 1]` derivative along x (`(dx, dy) = (1, 0)`) or y
/// (`(0, 1)`) with `smooth` across it, into `dst`.
fn first_order_into<S: DerivSource>(
    src: ImageRef<'_, S>,
    dst: ImageMut<'_, S::Out>,
    dx: usize,
    dy: usize,
    smooth: [i32; 3],
    border: Border,
) -> Result<()> {
    dst.expect_dims(src.dims(), "derivative destination")?;
    match (dx, dy) {
        (1, 0) => S::sep_into(src, dst, &CENTRAL, &smooth, border),
        (0, 1) => S::sep_into(src, dst, &smooth, &CENTRAL, border),
        _ => Err(ImagingError::param("dx, dy", "must be (1, 0) or (0, 1)")),
    }
}

/// Allocating form of [`first_order_into`].
fn first_order<S: DerivSource>(
    src: ImageRef<'_, S>,
    dx: usize,
    dy: usize,
    smooth: [i32; 3],
    border: Border,
) -> Result<Image<S::Out>> {
    let mut dst = Image::zeros_like(src);
    first_order_into(src, dst.as_mut(), dx, dy, smooth, border)?;
    Ok(dst)
}

/// Scharr derivative into `dst` (`cv2.Scharr(src, CV_16S, dx, dy)`):
/// `[-1 0 1]` along the derivative, `[3 10 3]` across; `(dx, dy)` is
/// `(1, 0)` or `(0, 1)`.
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `dst` differs in size,
/// [`ImagingError::InvalidParameter`] for other orders.
pub fn scharr_into(
    src: ImageRef<'_, u8>,
    dst: ImageMut<'_, i16>,
    dx: usize,
    dy: usize,
    border: Border,
) -> Result<()> {
    first_order_into(src, dst, dx, dy, SCHARR, border)
}

/// Allocating form of [`scharr_into`].
///
/// # Errors
/// As [`scharr_into`].
pub fn scharr(src: ImageRef<'_, u8>, dx: usize, dy: usize, border: Border) -> Result<Image<i16>> {
    first_order(src, dx, dy, SCHARR, border)
}

/// Float Scharr derivative into `dst`, as [`scharr_into`].
///
/// # Errors
/// As [`scharr_into`].
pub fn scharr_f32_into(
    src: ImageRef<'_, f32>,
    dst: ImageMut<'_, f32>,
    dx: usize,
    dy: usize,
    border: Border,
) -> Result<()> {
    first_order_into(src, dst, dx, dy, SCHARR, border)
}

/// Allocating form of [`scharr_f32_into`].
///
/// # Errors
/// As [`scharr_into`].
pub fn scharr_f32(
    src: ImageRef<'_, f32>,
    dx: usize,
    dy: usize,
    border: Border,
) -> Result<Image<f32>> {
    first_order(src, dx, dy, SCHARR, border)
}

/// Prewitt derivative into `dst`: `[-1 0 1]` along the derivative,
/// `[1 1 1]` across; `(dx, dy)` is `(1, 0)` or `(0, 1)`.
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `dst` differs in size,
/// [`ImagingError::InvalidParameter`] for other orders.
pub fn prewitt_into(
    src: ImageRef<'_, u8>,
    dst: ImageMut<'_, i16>,
    dx: usize,
    dy: usize,
    border: Border,
) -> Result<()> {
    first_order_into(src, dst, dx, dy, PREWITT, border)
}

/// Allocating form of [`prewitt_into`].
///
/// # Errors
/// As [`prewitt_into`].
pub fn prewitt(src: ImageRef<'_, u8>, dx: usize, dy: usize, border: Border) -> Result<Image<i16>> {
    first_order(src, dx, dy, PREWITT, border)
}

/// Float Prewitt derivative into `dst`, as [`prewitt_into`].
///
/// # Errors
/// As [`prewitt_into`].
pub fn prewitt_f32_into(
    src: ImageRef<'_, f32>,
    dst: ImageMut<'_, f32>,
    dx: usize,
    dy: usize,
    border: Border,
) -> Result<()> {
    first_order_into(src, dst, dx, dy, PREWITT, border)
}

/// Allocating form of [`prewitt_f32_into`].
///
/// # Errors
/// As [`prewitt_into`].
pub fn prewitt_f32(
    src: ImageRef<'_, f32>,
    dx: usize,
    dy: usize,
    border: Border,
) -> Result<Image<f32>> {
    first_order(src, dx, dy, PREWITT, border)
}

/// Roberts cross into `g1`, `g2`: `g1(x, y) = I(x, y) - I(x+1, y+1)` and
/// `g2(x, y) = I(x+1, y) - I(x, y+1)` (outside pixels by `border`).
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `g1` or `g2` differs in size from `src`.
pub fn roberts_into(
    src: ImageRef<'_, u8>,
    g1: ImageMut<'_, i16>,
    g2: ImageMut<'_, i16>,
    border: Border,
) -> Result<()> {
    roberts_generic_into(src, g1, g2, border)
}

/// Roberts cross as [`roberts_into`], returning `(g1, g2)`.
///
/// # Errors
/// None in practice (kept fallible for uniformity).
pub fn roberts(src: ImageRef<'_, u8>, border: Border) -> Result<(Image<i16>, Image<i16>)> {
    roberts_generic(src, border)
}

/// Float Roberts cross into `g1`, `g2`, as [`roberts_into`].
///
/// # Errors
/// As [`roberts_into`].
pub fn roberts_f32_into(
    src: ImageRef<'_, f32>,
    g1: ImageMut<'_, f32>,
    g2: ImageMut<'_, f32>,
    border: Border,
) -> Result<()> {
    roberts_generic_into(src, g1, g2, border)
}

/// Float Roberts cross, as [`roberts`].
///
/// # Errors
/// As [`roberts`].
pub fn roberts_f32(src: ImageRef<'_, f32>, border: Border) -> Result<(Image<f32>, Image<f32>)> {
    roberts_generic(src, border)
}

/// The two Roberts components.
type Pair<T> = (Image<T>, Image<T>);

fn roberts_generic<S: DerivSource>(src: ImageRef<'_, S>, border: Border) -> Result<Pair<S::Out>> {
    let mut g1 = Image::zeros_like(src);
    let mut g2 = Image::zeros_like(src);
    roberts_generic_into(src, g1.as_mut(), g2.as_mut(), border)?;
    Ok((g1, g2))
}

/// Rows `y` and `y + 1` (by the border rule), the right neighbour of the
/// last column by the border rule too; zero outside for [`Border::Zero`].
fn roberts_generic_into<S: DerivSource>(
    src: ImageRef<'_, S>,
    mut g1: ImageMut<'_, S::Out>,
    mut g2: ImageMut<'_, S::Out>,
    border: Border,
) -> Result<()> {
    g1.expect_dims(src.dims(), "roberts g1")?;
    g2.expect_dims(src.dims(), "roberts g2")?;
    let (w, h) = src.dims();
    let right = border.index(w as isize, w);
    let at = |row: Option<&[S]>, x: usize| -> S::Out {
        let x = if x < w { Some(x) } else { right };
        match (row, x) {
            (Some(r), Some(x)) => r[x].widen(),
            _ => S::Out::default(),
        }
    };
    for y in 0..h {
        let r0 = Some(src.row(y));
        let r1 = border.index(y as isize + 1, h).map(|i| src.row(i));
        for (x, o) in g1.row_mut(y).iter_mut().enumerate() {
            *o = at(r0, x) - at(r1, x + 1);
        }
        for (x, o) in g2.row_mut(y).iter_mut().enumerate() {
            *o = at(r0, x + 1) - at(r1, x);
        }
    }
    Ok(())
}

const LAP1: [[i32; 3]; 3] = [[0, 1, 0], [1, -4, 1], [0, 1, 0]];
const LAP3: [[i32; 3]; 3] = [[2, 0, 2], [0, -8, 0], [2, 0, 2]];

fn lap_kernel(ksize: usize) -> Result<[[i32; 3]; 3]> {
    match ksize {
        1 => Ok(LAP1),
        3 => Ok(LAP3),
        _ => Err(ImagingError::param(
            "ksize",
            "Laplacian aperture must be 1 or 3",
        )),
    }
}

/// 3x3 correlation over rows padded by one pixel.
fn filter3x3<T: Pixel<Channel = T> + Copy + Default + Send + 'static, U: Pixel<Channel = U>>(
    src: ImageRef<'_, T>,
    dst: ImageMut<'_, U>,
    border: Border,
    f: impl Fn([&[T]; 3], &mut [U]) + Sync + Send,
) {
    let (w, h) = src.dims();
    let mut zero = Pooled::<Vec<T>>::take();
    refill(&mut zero, w, T::default());
    let zero = &zero[..];
    for_each_row_pooled(
        dst,
        |bufs: &mut [Vec<T>; 3]| {
            for b in bufs.iter_mut() {
                refill(b, w + 2, T::default());
            }
        },
        |bufs, y, out| {
            for (j, b) in bufs.iter_mut().enumerate() {
                let row = match border.index(y as isize + j as isize - 1, h) {
                    Some(i) => src.row(i),
                    None => zero,
                };
                pad_row(row, b, 1, 1, border);
            }
            f([&bufs[0], &bufs[1], &bufs[2]], out);
        },
    );
}

/// Laplacian `d2I/dx2 + d2I/dy2` as `cv2.Laplacian(src, CV_16S, ksize=k)`:
/// `ksize = 1` uses `[[0,1,0],[1,-4,1],[0,1,0]]`, `ksize = 3` uses
/// `[[2,0,2],[0,-8,0],[2,0,2]]`. Output has the size of `src`.
///
/// # Errors
/// [`ImagingError::SizeMismatch`], or [`ImagingError::InvalidParameter`] for another `ksize`.
pub fn laplacian_into(
    src: ImageRef<'_, u8>,
    dst: ImageMut<'_, i16>,
    ksize: usize,
    border: Border,
) -> Result<()> {
    dst.expect_dims(src.dims(), "laplacian destination")?;
    let k = lap_kernel(ksize)?;
    filter3x3(src, dst, border, |r, out| {
        for (x, o) in out.iter_mut().enumerate() {
            let mut s = 0i32;
            for (kr, row) in k.iter().zip(r) {
                s += kr[0] * row[x] as i32 + kr[1] * row[x + 1] as i32 + kr[2] * row[x + 2] as i32;
            }
            *o = s as i16;
        }
    });
    Ok(())
}

/// Allocating form of [`laplacian_into`].
///
/// # Errors
/// As [`laplacian_into`].
pub fn laplacian(src: ImageRef<'_, u8>, ksize: usize, border: Border) -> Result<Image<i16>> {
    let mut dst = Image::zeros_like(src);
    laplacian_into(src, dst.as_mut(), ksize, border)?;
    Ok(dst)
}

/// Float Laplacian, as [`laplacian_into`].
///
/// # Errors
/// As [`laplacian_into`].
pub fn laplacian_f32_into(
    src: ImageRef<'_, f32>,
    dst: ImageMut<'_, f32>,
    ksize: usize,
    border: Border,
) -> Result<()> {
    dst.expect_dims(src.dims(), "laplacian destination")?;
    let k = lap_kernel(ksize)?.map(|r| r.map(|v| v as f32));
    filter3x3(src, dst, border, |r, out| {
        for (x, o) in out.iter_mut().enumerate() {
            let mut s = 0.0f32;
            for (kr, row) in k.iter().zip(r) {
                s += kr[0] * row[x] + kr[1] * row[x + 1] + kr[2] * row[x + 2];
            }
            *o = s;
        }
    });
    Ok(())
}

/// Allocating form of [`laplacian_f32_into`].
///
/// # Errors
/// As [`laplacian_into`].
pub fn laplacian_f32(src: ImageRef<'_, f32>, ksize: usize, border: Border) -> Result<Image<f32>> {
    let mut dst = Image::zeros_like(src);
    laplacian_f32_into(src, dst.as_mut(), ksize, border)?;
    Ok(dst)
}

/// Norm of the gradient vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GradientNorm {
    /// `|gx| + |gy|` (cheap; Canny's default).
    L1,
    /// `sqrt(gx^2 + gy^2)`.
    #[default]
    L2,
}

/// Gradient magnitude per pixel from derivative images `gx`, `gy` (`i16` or
/// `f32`), in the chosen norm. Output has the size of the inputs.
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `gy` differs in size from `gx`.
///
/// # Example
/// ```
/// use imaging::{Image, edges::{magnitude, GradientNorm}};
/// let gx = Image::<i16>::filled(2, 2, 3)?;
/// let gy = Image::<i16>::filled(2, 2, -4)?;
/// assert_eq!(magnitude(gx.as_ref(), gy.as_ref(), GradientNorm::L2)?.get(0, 0), 5.0);
/// assert_eq!(magnitude(gx.as_ref(), gy.as_ref(), GradientNorm::L1)?.get(1, 1), 7.0);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn magnitude<T: Pixel + Into<f32>>(
    gx: ImageRef<'_, T>,
    gy: ImageRef<'_, T>,
    norm: GradientNorm,
) -> Result<Image<f32>> {
    gy.expect_dims(gx.dims(), "gy")?;
    let mut out = Image::<f32>::zeros_like(gx);
    for ((o, a), b) in out.as_mut().rows_mut().zip(gx.rows()).zip(gy.rows()) {
        for ((o, &a), &b) in o.iter_mut().zip(a).zip(b) {
            let (a, b): (f32, f32) = (a.into(), b.into());
            *o = match norm {
                GradientNorm::L1 => a.abs() + b.abs(),
                GradientNorm::L2 => (a * a + b * b).sqrt(),
            };
        }
    }
    Ok(out)
}

/// Gradient orientation `atan2(gy, gx)` in radians, mapped to `[0, 2 pi)` as
/// `cv2.phase` (0 where both are 0). With image `y` pointing down, the angle
/// turns clockwise on screen.
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `gy` differs in size from `gx`.
pub fn orientation<T: Pixel + Into<f32>>(
    gx: ImageRef<'_, T>,
    gy: ImageRef<'_, T>,
) -> Result<Image<f32>> {
    gy.expect_dims(gx.dims(), "gy")?;
    let mut out = Image::<f32>::zeros_like(gx);
    for ((o, a), b) in out.as_mut().rows_mut().zip(gx.rows()).zip(gy.rows()) {
        for ((o, &a), &b) in o.iter_mut().zip(a).zip(b) {
            let t = b.into().atan2(a.into());
            *o = if t < 0.0 {
                t + std::f32::consts::TAU
            } else {
                t
            };
            if *o >= std::f32::consts::TAU {
                *o = 0.0;
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn direct_sobel3_matches_the_reference_sum() {
        use crate::filter::separable::reference::sep_sum;
        use crate::geometry::Rect;
        let mut seed = 5u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 56) as u8
        };
        let pools: Vec<_> = [1, 2]
            .map(|t| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .unwrap()
            })
            .into();
        let sizes = [
            (1, 1),
            (1, 9),
            (9, 1),
            (2, 2),
            (3, 5),
            (37, 13),
            (70, 4),
            (203, 170),
        ];
        for &(w, h) in &sizes {
            let big = Image::<u8>::from_fn(w + 3, h + 2, |_, _| rnd()).unwrap();
            let view = big.view(Rect::new(2, 1, w, h)).unwrap();
            for b in [
                Border::Replicate,
                Border::Reflect101,
                Border::Reflect,
                Border::Zero,
            ] {
                for (dx, dy, kx, ky) in [
                    (1, 0, [-1.0, 0.0, 1.0], [1.0, 2.0, 1.0]),
                    (0, 1, [1.0, 2.0, 1.0], [-1.0, 0.0, 1.0]),
                ] {
                    let want = sep_sum(view, &kx, &ky, b, |v| v as f64);
                    let out = sobel(view, dx, dy, 3, b).unwrap();
                    let got: Vec<f64> = out.as_slice().iter().map(|&v| v as f64).collect();
                    assert_eq!(got, want, "{w}x{h} d({dx},{dy}) {b:?}");
                    // Every build, one and two threads.
                    for isa in Isa::all() {
                        for pool in &pools {
                            let mut out = Image::<i16>::zeros_like(view);
                            pool.install(|| sobel3_first(isa, view, out.as_mut(), dx == 1, b));
                            let got: Vec<f64> = out.as_slice().iter().map(|&v| v as f64).collect();
                            assert_eq!(got, want, "{w}x{h} d({dx},{dy}) {b:?} {isa:?}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn sobel_of_a_ramp_is_constant() {
        let img = Image::<u8>::from_fn(9, 7, |x, y| (3 * x + 5 * y) as u8).unwrap();
        let gx = sobel(img.as_ref(), 1, 0, 3, Border::Replicate).unwrap();
        let gy = sobel(img.as_ref(), 0, 1, 3, Border::Replicate).unwrap();
        // interior: 2 * slope * (1 + 2 + 1)
        assert_eq!(gx.get(4, 3), 24);
        assert_eq!(gy.get(4, 3), 40);
        // replicate at x = 0: (I(1) - I(0)) * 4 = 12
        assert_eq!(gx.get(0, 3), 12);
        let gxx = sobel(img.as_ref(), 2, 0, 3, Border::Reflect101).unwrap();
        assert_eq!(gxx.get(4, 3), 0);
        // float version agrees on the interior
        let f = img.map(|v| v as f32);
        assert_eq!(
            sobel_f32(f.as_ref(), 1, 0, 5, Border::Replicate)
                .unwrap()
                .get(4, 3),
            sobel(img.as_ref(), 1, 0, 5, Border::Replicate)
                .unwrap()
                .get(4, 3) as f32
        );
    }

    #[test]
    fn laplacian_of_a_quadratic() {
        // I = x^2: d2I/dx2 = 2 -> ksize 1 gives 2, ksize 3 gives 2 * 4 (kernel scale 4)
        let img = Image::<u8>::from_fn(7, 5, |x, _| (x * x) as u8).unwrap();
        assert_eq!(
            laplacian(img.as_ref(), 1, Border::Replicate)
                .unwrap()
                .get(3, 2),
            2
        );
        assert_eq!(
            laplacian(img.as_ref(), 3, Border::Replicate)
                .unwrap()
                .get(3, 2),
            8
        );
        assert!(matches!(
            laplacian(img.as_ref(), 5, Border::Replicate),
            Err(ImagingError::InvalidParameter { .. })
        ));
    }

    /// Scharr and Prewitt (`u8` and `f32`, both `_into` and allocating)
    /// against the plain separable sum; Roberts against the definition with
    /// `Border::index` per tap; wrong sizes are errors.
    #[test]
    fn first_order_operators_match_their_definitions() {
        use crate::filter::separable::reference::sep_sum;
        use crate::geometry::Rect;
        let mut seed = 17u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 56) as u8
        };
        for &(w, h) in &[(1, 1), (2, 5), (5, 2), (19, 11)] {
            let big = Image::<u8>::from_fn(w + 3, h + 2, |_, _| rnd()).unwrap();
            let view = big.view(Rect::new(1, 1, w, h)).unwrap();
            let viewf = big.map(|v| v as f32 * 0.25);
            let viewf = viewf.view(Rect::new(1, 1, w, h)).unwrap();
            for b in [Border::Replicate, Border::Reflect101, Border::Zero] {
                for (smooth, name) in [([3.0, 10.0, 3.0], "scharr"), ([1.0, 1.0, 1.0], "prewitt")] {
                    for (dx, dy) in [(1, 0), (0, 1)] {
                        let (kx, ky) = if dx == 1 {
                            ([-1.0, 0.0, 1.0], smooth)
                        } else {
                            (smooth, [-1.0, 0.0, 1.0])
                        };
                        let want = sep_sum(view, &kx, &ky, b, |v| v as f64);
                        let mut out = Image::<i16>::zeros_like(view);
                        let mut outf = Image::<f32>::zeros_like(view);
                        if name == "scharr" {
                            scharr_into(view, out.as_mut(), dx, dy, b).unwrap();
                            scharr_f32_into(viewf, outf.as_mut(), dx, dy, b).unwrap();
                            assert_eq!(scharr(view, dx, dy, b).unwrap(), out);
                        } else {
                            prewitt_into(view, out.as_mut(), dx, dy, b).unwrap();
                            prewitt_f32_into(viewf, outf.as_mut(), dx, dy, b).unwrap();
                            assert_eq!(prewitt(view, dx, dy, b).unwrap(), out);
                        }
                        let got: Vec<f64> = out.as_slice().iter().map(|&v| v as f64).collect();
                        assert_eq!(got, want, "{name} {w}x{h} ({dx},{dy}) {b:?}");
                        for (g, w) in outf.as_slice().iter().zip(&want) {
                            assert!((*g as f64 * 4.0 - w).abs() < 1e-3, "{name} f32");
                        }
                    }
                }
                let at = |x: usize, y: usize| -> i16 {
                    match (b.index(x as isize, w), b.index(y as isize, h)) {
                        (Some(x), Some(y)) => view.get(x, y) as i16,
                        _ => 0,
                    }
                };
                let mut g1 = Image::<i16>::zeros_like(view);
                let mut g2 = Image::<i16>::zeros_like(view);
                roberts_into(view, g1.as_mut(), g2.as_mut(), b).unwrap();
                let (mut f1, mut f2) = (
                    Image::<f32>::zeros_like(view),
                    Image::<f32>::zeros_like(view),
                );
                roberts_f32_into(viewf, f1.as_mut(), f2.as_mut(), b).unwrap();
                for y in 0..h {
                    for x in 0..w {
                        let (a, c) = (at(x, y) - at(x + 1, y + 1), at(x + 1, y) - at(x, y + 1));
                        assert_eq!(
                            (g1.get(x, y), g2.get(x, y)),
                            (a, c),
                            "roberts {w}x{h} {b:?}"
                        );
                        assert_eq!(
                            (f1.get(x, y) * 4.0, f2.get(x, y) * 4.0),
                            (a as f32, c as f32)
                        );
                    }
                }
            }
            let mut small = Image::<i16>::new(w + 1, h).unwrap();
            assert!(matches!(
                scharr_into(view, small.as_mut(), 1, 0, Border::Replicate),
                Err(ImagingError::SizeMismatch { .. })
            ));
            assert!(matches!(
                prewitt(view, 1, 1, Border::Replicate),
                Err(ImagingError::InvalidParameter { .. })
            ));
            let mut ok = Image::<i16>::zeros_like(view);
            assert!(matches!(
                roberts_into(view, ok.as_mut(), small.as_mut(), Border::Replicate),
                Err(ImagingError::SizeMismatch { .. })
            ));
        }
    }

    #[test]
    fn roberts_hand_case() {
        let img = Image::<u8>::from_vec(2, 2, vec![10, 20, 30, 70]).unwrap();
        let (g1, g2) = roberts(img.as_ref(), Border::Replicate).unwrap();
        assert_eq!(g1.get(0, 0), 10 - 70);
        assert_eq!(g2.get(0, 0), 20 - 30);
    }

    #[test]
    fn orientation_quadrants() {
        let gx = Image::<f32>::from_vec(4, 1, vec![1.0, 0.0, -1.0, 0.0]).unwrap();
        let gy = Image::<f32>::from_vec(4, 1, vec![0.0, 1.0, 0.0, -1.0]).unwrap();
        let o = orientation(gx.as_ref(), gy.as_ref()).unwrap();
        let pi = std::f32::consts::PI;
        for (got, want) in o.as_slice().iter().zip([0.0, pi / 2.0, pi, 1.5 * pi]) {
            assert!((got - want).abs() < 1e-6);
        }
    }
}
