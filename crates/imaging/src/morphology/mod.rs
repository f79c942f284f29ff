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
#[cfg(any(test, feature = "reference"))]
pub use erode_dilate::morph_reference;
pub use erode_dilate::{
    DIRECT_MAX, DOUBLING_MAX, MorphPixel, VERTICAL_DIRECT_MAX, dilate, dilate_into, erode,
    erode_into,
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Odd sizes only: with an even size the centred element is not
    /// symmetric, and OpenCV's dilation (max over the same, unreflected
    /// element) is then not the adjoint of its erosion, so "opening" is not
    /// an opening in the lattice sense.
    fn element(kind: u8, w: usize, h: usize) -> StructuringElement {
        let (w, h) = (2 * w + 1, 2 * h + 1);
        let shape = match kind % 3 {
            0 => ElementShape::Rect,
            1 => ElementShape::Ellipse,
            _ => ElementShape::Cross,
        };
        StructuringElement::new(shape, w, h).unwrap()
    }

    fn image() -> impl Strategy<Value = Image<u8>> {
        (1usize..20, 1usize..20).prop_flat_map(|(w, h)| {
            proptest::collection::vec(any::<u8>(), w * h)
                .prop_map(move |d| Image::from_vec(w, h, d).unwrap())
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn open_and_close_are_idempotent(img in image(), kind in 0u8..3, w in 0usize..3, h in 0usize..3) {
            let e = element(kind, w, h);
            let o = open(img.as_ref(), &e, 1).unwrap();
            prop_assert_eq!(open(o.as_ref(), &e, 1).unwrap(), o);
            let c = close(img.as_ref(), &e, 1).unwrap();
            prop_assert_eq!(close(c.as_ref(), &e, 1).unwrap(), c);
        }

        #[test]
        fn erosion_below_original_below_dilation(img in image(), kind in 0u8..3, w in 0usize..3, h in 0usize..3) {
            // The anchor is a set cell for centred generated elements.
            let e = element(kind, w, h);
            let er = erode(img.as_ref(), &e, 1).unwrap();
            let di = dilate(img.as_ref(), &e, 1).unwrap();
            let op = open(img.as_ref(), &e, 1).unwrap();
            let cl = close(img.as_ref(), &e, 1).unwrap();
            for i in 0..img.as_slice().len() {
                let v = img.as_slice()[i];
                prop_assert!(er.as_slice()[i] <= op.as_slice()[i]);
                prop_assert!(op.as_slice()[i] <= v && v <= cl.as_slice()[i]);
                prop_assert!(cl.as_slice()[i] <= di.as_slice()[i]);
            }
        }
    }

    #[test]
    fn gradient_and_hats_are_the_differences() {
        let img = Image::<u8>::from_fn(9, 7, |x, y| ((x * 37 + y * 91) % 256) as u8).unwrap();
        let e = StructuringElement::rect(3, 3).unwrap();
        let er = erode(img.as_ref(), &e, 1).unwrap();
        let di = dilate(img.as_ref(), &e, 1).unwrap();
        let op = open(img.as_ref(), &e, 1).unwrap();
        let cl = close(img.as_ref(), &e, 1).unwrap();
        let g = morphology_ex(img.as_ref(), MorphOp::Gradient, &e, 1).unwrap();
        let th = morphology_ex(img.as_ref(), MorphOp::TopHat, &e, 1).unwrap();
        let bh = morphology_ex(img.as_ref(), MorphOp::BlackHat, &e, 1).unwrap();
        for i in 0..63 {
            let s = img.as_slice()[i];
            assert_eq!(g.as_slice()[i], di.as_slice()[i] - er.as_slice()[i]);
            assert_eq!(th.as_slice()[i], s - op.as_slice()[i]);
            assert_eq!(bh.as_slice()[i], cl.as_slice()[i] - s);
        }
    }

    #[test]
    fn fill_holes_fills_enclosed_background_only() {
        // A ring with a 2x1 hole, a C-shape open to the border, and an
        // 8-connected diagonal gap that 4-connected background cannot cross.
        #[rustfmt::skip]
        let m = Image::<u8>::from_vec(7, 5, vec![
            1, 1, 1, 1, 0, 0, 0,
            1, 0, 0, 1, 0, 1, 1,
            1, 1, 1, 1, 0, 1, 0,
            0, 0, 0, 0, 0, 1, 1,
            0, 0, 0, 0, 0, 0, 0,
        ]).unwrap();
        let f = fill_holes(m.as_ref(), crate::components::Connectivity::Four).unwrap();
        assert_eq!(f.get(1, 1), 255);
        assert_eq!(f.get(2, 1), 255);
        assert_eq!(f.get(6, 2), 0, "open to the border");
        assert_eq!(f.get(4, 1), 0);
        assert_eq!(f.get(0, 0), 255);
        assert_eq!(f.get(0, 4), 0);
        let mut ring = Image::<u8>::filled(5, 5, 9).unwrap();
        ring.set(2, 2, 0);
        ring.set(1, 1, 0);
        // 4-connected background: both enclosed. 8-connected: still enclosed.
        assert!(
            fill_holes(ring.as_ref(), crate::components::Connectivity::Eight)
                .unwrap()
                .as_slice()
                .iter()
                .all(|&v| v == 255)
        );
        // A diagonal leak: (1,1) touches the border only diagonally via (0,0).
        ring.set(0, 0, 0);
        let f4 = fill_holes(ring.as_ref(), crate::components::Connectivity::Four).unwrap();
        let f8 = fill_holes(ring.as_ref(), crate::components::Connectivity::Eight).unwrap();
        assert_eq!((f4.get(1, 1), f8.get(1, 1)), (255, 0));
        assert_eq!((f4.get(2, 2), f8.get(2, 2)), (255, 0));
    }
}
