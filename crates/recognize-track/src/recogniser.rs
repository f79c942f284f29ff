//! The static-recognition seam `Q = r(I)` (thesis eq 2): a frame in,
//! per-pixel class probabilities out (objects `0..N`, background `N`), and
//! a combination of two recognisers (colour spots with local features,
//! thesis objective and section 5.1).

use crate::error::{RecognizeTrackError, Result, param};
use crate::planes::Planes;
use imaging::{ImageRef, Rgb8};

/// Static recognition: class probabilities from the current frame only.
///
/// `q` has one plane per class, `classes()` planes, objects first and the
/// background last, each pixel's values summing to 1. Implementations keep
/// their scratch inside `self`, so frame after frame of one size allocates
/// nothing.
///
/// # Example
/// ```
/// use recognize_track::{Planes, StaticRecogniser};
/// use imaging::{Image, ImageRef, Rgb8};
/// /// Red pixels are the object.
/// #[derive(Debug)]
/// struct Red;
/// impl StaticRecogniser for Red {
///     fn classes(&self) -> usize { 2 }
///     fn recognise_into(&mut self, f: ImageRef<'_, Rgb8>, q: &mut Planes<f32>) -> recognize_track::Result<()> {
///         let w = f.width();
///         for y in 0..f.height() {
///             for (x, px) in f.row(y).iter().enumerate() {
///                 let r = if px[0] > 128 { 0.9 } else { 0.1 };
///                 q.plane_mut(0)[y * w + x] = r;
///                 q.plane_mut(1)[y * w + x] = 1.0 - r;
///             }
///         }
///         Ok(())
///     }
/// }
/// let img = Image::<Rgb8>::filled(4, 4, [200, 0, 0])?;
/// let mut q = Planes::new(4, 4, 2)?;
/// Red.recognise_into(img.as_ref(), &mut q)?;
/// assert_eq!(q.get(0, 2, 2), 0.9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub trait StaticRecogniser: Send + std::fmt::Debug {
    /// Number of classes (objects + 1 for the background).
    fn classes(&self) -> usize;
    /// Fills `q` (sized to the frame, `classes()` planes) for `frame`.
    ///
    /// # Errors
    /// Implementation specific; size mismatches are
    /// [`RecognizeTrackError::SizeMismatch`] or
    /// [`RecognizeTrackError::ClassCount`].
    fn recognise_into(&mut self, frame: ImageRef<'_, Rgb8>, q: &mut Planes<f32>) -> Result<()>;
}

impl StaticRecogniser for Box<dyn StaticRecogniser> {
    fn classes(&self) -> usize {
        (**self).classes()
    }
    fn recognise_into(&mut self, frame: ImageRef<'_, Rgb8>, q: &mut Planes<f32>) -> Result<()> {
        (**self).recognise_into(frame, q)
    }
}

/// Two recognisers combined per pixel: `Q = w Qa + (1 - w) Qb` (a mixture
/// of experts with a fixed gate), e.g. colour spots with Gabor local
/// features. The two run in parallel (`rayon::join`) when there is a
/// second thread.
///
/// # Example
/// See the crate tests (`combined_recogniser_mixes`).
#[derive(Debug)]
pub struct Combined<A, B> {
    a: A,
    b: B,
    weight: f32,
    scratch: Planes<f32>,
}

impl<A: StaticRecogniser, B: StaticRecogniser> Combined<A, B> {
    /// Mixes `a` (weight `weight`) with `b` (`1 - weight`).
    ///
    /// # Errors
    /// [`RecognizeTrackError::ClassCount`] when the two disagree on the
    /// classes, [`RecognizeTrackError::InvalidParameter`] for a weight
    /// outside `[0, 1]`.
    pub fn new(a: A, b: B, weight: f32) -> Result<Self> {
        if a.classes() != b.classes() {
            return Err(RecognizeTrackError::ClassCount {
                expected: a.classes(),
                got: b.classes(),
            });
        }
        if !(0.0..=1.0).contains(&weight) {
            return Err(param("weight", "must be in [0, 1]"));
        }
        Ok(Combined {
            scratch: Planes::new(1, 1, a.classes())?,
            a,
            b,
            weight,
        })
    }
}

impl<A: StaticRecogniser, B: StaticRecogniser> StaticRecogniser for Combined<A, B> {
    fn classes(&self) -> usize {
        self.a.classes()
    }
    fn recognise_into(&mut self, frame: ImageRef<'_, Rgb8>, q: &mut Planes<f32>) -> Result<()> {
        self.scratch.ensure(q.width(), q.height(), q.count())?;
        // The two recognisers are independent: run them side by side when
        // the pool has a second thread (sequentially on one thread; the
        // results are the same either way).
        let (ra, rb) = rayon::join(
            || self.a.recognise_into(frame, q),
            || self.b.recognise_into(frame, &mut self.scratch),
        );
        ra?;
        rb?;
        let w = self.weight;
        for (o, s) in q.as_mut_slice().iter_mut().zip(self.scratch.as_slice()) {
            *o = w * *o + (1.0 - w) * s;
        }
        Ok(())
    }
}

/// Checks that `q` has the frame's size and `classes` planes.
pub(crate) fn check_q(frame: ImageRef<'_, Rgb8>, q: &Planes<f32>, classes: usize) -> Result<()> {
    q.expect_shape(frame.dims(), classes, "class-probability planes")
}
