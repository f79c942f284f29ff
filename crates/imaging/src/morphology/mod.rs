//! Mathematical morphology: erosion, dilation and what is built from them
//! (opening, closing, gradient, top-hat, black-hat), structuring elements as
//! OpenCV generates them, and hole filling of binary masks.
//!
//! Border: pixels outside the image never win (`+inf` for erosion, `-inf`
//! for dilation), OpenCV's default for morphology.

mod element;
mod erode_dilate;
mod fill_holes;

pub use element::{ElementShape, StructuringElement};
pub use erode_dilate::{
    DIRECT_MAX, MorphPixel, dilate, dilate_into, erode, erode_into, morph_reference,
};
pub use fill_holes::{fill_holes, fill_holes_into};

use crate::error::Result;
use crate::image::{Image, ImageMut, ImageRef};

/// A morphological operation (OpenCV `MORPH_*` of `cv2.morphologyEx`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum MorphOp {
    /// Minimum over the element.
    Erode,
    /// Maximum over the element.
    Dilate,
    /// Erode `n` times, then dilate `n` times: removes bright details smaller than the element.
    Open,
    /// Dilate `n` times, then erode `n` times: fills dark details smaller than the element.
    Close,
    /// `dilate - erode`: the morphological edge strength.
    Gradient,
    /// `src - open(src)`: bright details smaller than the element.
    TopHat,
    /// `close(src) - src`: dark details smaller than the element.
    BlackHat,
}

/// Applies `op` with `element`, each erosion / dilation repeated `iterations`
/// times, as `cv2.morphologyEx(src, op, element, iterations=iterations)`.
/// Output size = input size.
///
/// # Errors
/// [`crate::ImagingError::SizeMismatch`] if `dst` differs in size from `src`.
///
/// # Example
/// ```
/// use imaging::Image;
/// use imaging::morphology::{morphology_ex, MorphOp, StructuringElement};
/// // A lone bright pixel is removed by opening with a 3x3 square.
/// let mut img = Image::<u8>::new(5, 5)?;
/// img.set(2, 2, 255);
/// let opened = morphology_ex(img.as_ref(), MorphOp::Open, &StructuringElement::rect(3, 3)?, 1)?;
/// assert!(opened.as_slice().iter().all(|&v| v == 0));
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn morphology_ex_into<T: MorphPixel>(
    src: ImageRef<'_, T>,
    mut dst: ImageMut<'_, T>,
    op: MorphOp,
    element: &StructuringElement,
    iterations: usize,
) -> Result<()> {
    dst.expect_dims(src.dims(), "dst")?;
    match op {
        MorphOp::Erode => erode_into(src, dst, element, iterations),
        MorphOp::Dilate => dilate_into(src, dst, element, iterations),
        MorphOp::Open => {
            let tmp = erode(src, element, iterations)?;
            dilate_into(tmp.as_ref(), dst, element, iterations)
        }
        MorphOp::Close => {
            let tmp = dilate(src, element, iterations)?;
            erode_into(tmp.as_ref(), dst, element, iterations)
        }
        MorphOp::Gradient => {
            let e = erode(src, element, iterations)?;
            dilate_into(src, dst.rb(), element, iterations)?;
            sub_in_place(dst, e.as_ref());
            Ok(())
        }
        MorphOp::TopHat => {
            let o = morphology_ex(src, MorphOp::Open, element, iterations)?;
            dst.copy_from(src)?;
            sub_in_place(dst, o.as_ref());
            Ok(())
        }
        MorphOp::BlackHat => {
            morphology_ex_into(src, dst.rb(), MorphOp::Close, element, iterations)?;
            sub_in_place(dst, src);
            Ok(())
        }
    }
}

/// `dst = dst - other`, row by row.
fn sub_in_place<T: MorphPixel>(mut dst: ImageMut<'_, T>, other: ImageRef<'_, T>) {
    for (y, row) in dst.rows_mut().enumerate() {
        for (d, &o) in row.iter_mut().zip(other.row(y)) {
            *d = T::sub(*d, o);
        }
    }
}

/// Allocating [`morphology_ex_into`].
///
/// # Errors
/// As [`morphology_ex_into`].
pub fn morphology_ex<T: MorphPixel>(
    src: ImageRef<'_, T>,
    op: MorphOp,
    element: &StructuringElement,
    iterations: usize,
) -> Result<Image<T>> {
    let mut dst = Image::zeros_like(src);
    morphology_ex_into(src, dst.as_mut(), op, element, iterations)?;
    Ok(dst)
}

/// Opening (`dilate(erode(src))`, each `iterations` times).
///
/// # Errors
/// As [`morphology_ex_into`].
pub fn open<T: MorphPixel>(
    src: ImageRef<'_, T>,
    element: &StructuringElement,
    iterations: usize,
) -> Result<Image<T>> {
    morphology_ex(src, MorphOp::Open, element, iterations)
}

/// Closing (`erode(dilate(src))`, each `iterations` times).
///
/// # Errors
/// As [`morphology_ex_into`].
pub fn close<T: MorphPixel>(
    src: ImageRef<'_, T>,
    element: &StructuringElement,
    iterations: usize,
) -> Result<Image<T>> {
    morphology_ex(src, MorphOp::Close, element, iterations)
}
