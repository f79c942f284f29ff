//! Dense optical flow: one [`FlowField`]-producing method
//! per module behind the [`DenseFlow`] trait (issue 8).
//!
//! Every method takes two gray 8-bit frames of the same size, an optional
//! initial flow (warm start from the previous pair, as course notes 001
//! advise for sequences) and writes a caller-provided flow field. Each
//! method value owns its workspace (pyramids, planes, matrices), so running
//! it over a sequence allocates nothing per frame once the first pair has
//! sized the buffers.
//!
//! | method | module | reference |
//! |---|---|---|
//! | `horn-schunck` | [`horn_schunck`] | Horn and Schunck 1981; course notes 001, Algorithm 16.1; coarse-to-fine with warping |
//! | `lucas-kanade` | [`lucas_kanade`] | Lucas and Kanade 1981, windowed least squares per pixel, pyramidal (Bouguet 2000) |
//! | `farneback` | [`farneback`] | Farnebäck 2003, polynomial expansion; OpenCV `calcOpticalFlowFarneback` defaults |
//! | `tvl1` | [`tvl1`] | Zach, Pock and Bischof 2007; Wedel et al. 2009; Sánchez, Meinhardt-Llopis and Facciolo 2013 (IPOL) |
//! | `dis` | [`dis`] | Kroeger, Timofte, Dai and Van Gool 2016 (dense inverse search); OpenCV `DISOpticalFlow` presets; refinement of [`variational`] (Brox et al. 2004, DeepFlow's normalisation) |
//!
//! [`registry`] builds any of them by name from `key=value` settings (what
//! the CLI uses).

pub mod dis;
pub mod farneback;
pub mod horn_schunck;
pub mod lucas_kanade;
pub(crate) mod planes;
pub mod registry;
pub mod tvl1;
pub mod variational;

pub use dis::{Dis, DisParams, DisPreset};
pub use farneback::{Farneback, FarnebackParams};
pub use horn_schunck::{HornSchunck, HornSchunckParams};
pub use lucas_kanade::{DenseLucasKanade, DenseLucasKanadeParams};
pub use tvl1::{TvL1, TvL1Params};
pub use variational::VariationalParams;

use crate::error::FlowError;
use imaging::{FlowField, FlowVec, Image, ImageMut, ImageRef};

/// Smallest side, in pixels, that any dense method accepts: the derivative
/// stencils and the polynomial expansion need a neighbour on each side.
pub const MIN_SIDE: usize = 2;

/// A dense optical-flow method: two frames in, one `(u, v)` vector per pixel
/// of the first frame out, such that `next(x + u, y + v) ~ prev(x, y)`.
///
/// Implementors keep their scratch buffers inside `self`, so calling
/// [`DenseFlow::compute_into`] pair after pair on frames of one size does not
/// allocate after the first call.
///
/// # Example
/// ```
/// use flow::dense::{DenseFlow, HornSchunck, HornSchunckParams};
/// use imaging::Image;
/// // A smooth pattern moved right by half a pixel.
/// let f = |dx: f32| Image::<u8>::from_fn(48, 40, |x, y| {
///     (128.0 + 60.0 * ((x as f32 - dx) * 0.3).sin() * (y as f32 * 0.25).cos()) as u8
/// });
/// let (a, b) = (f(0.0)?, f(0.5)?);
/// let mut hs = HornSchunck::new(HornSchunckParams::default())?;
/// let flow = hs.compute(a.as_ref(), b.as_ref())?;
/// let u = flow.get(24, 20)[0];
/// assert!((u - 0.5).abs() < 0.2, "u = {u}");
/// # Ok::<(), flow::FlowError>(())
/// ```
pub trait DenseFlow {
    /// The registry name of the method (`horn-schunck`, `farneback`, ...).
    fn name(&self) -> &'static str;

    /// Computes the flow from `prev` to `next` into `flow` (the size of the
    /// frames), starting from `init` when given (warm start), else from zero.
    ///
    /// # Errors
    /// [`FlowError::FrameSizeMismatch`] when the frames differ in size,
    /// [`FlowError::ImageTooSmall`] under [`MIN_SIDE`],
    /// [`FlowError::Imaging`] (size mismatch) when `flow` or `init` has
    /// another size, [`FlowError::NonFiniteFlow`] when `init` holds a NaN or
    /// an infinity.
    fn compute_into(
        &mut self,
        prev: ImageRef<'_, u8>,
        next: ImageRef<'_, u8>,
        init: Option<ImageRef<'_, FlowVec>>,
        flow: ImageMut<'_, FlowVec>,
    ) -> Result<(), FlowError>;

    /// Allocating convenience: the flow from `prev` to `next`, from zero.
    ///
    /// # Errors
    /// As [`DenseFlow::compute_into`].
    fn compute(
        &mut self,
        prev: ImageRef<'_, u8>,
        next: ImageRef<'_, u8>,
    ) -> Result<FlowField, FlowError> {
        let mut out = Image::zeros_like(prev);
        self.compute_into(prev, next, None, out.as_mut())?;
        Ok(out)
    }
}

/// `Ok` when `ok`, else [`FlowError::InvalidParameter`] naming `name`: the
/// parameter checks of every method's constructor.
pub(crate) fn require(ok: bool, name: &'static str, reason: &str) -> Result<(), FlowError> {
    if ok {
        Ok(())
    } else {
        Err(FlowError::InvalidParameter {
            name,
            reason: reason.into(),
        })
    }
}

/// Checks the arguments every [`DenseFlow::compute_into`] receives (see its
/// errors); the methods call it first.
///
/// # Errors
/// As [`DenseFlow::compute_into`].
pub fn check_inputs(
    prev: ImageRef<'_, u8>,
    next: ImageRef<'_, u8>,
    init: Option<ImageRef<'_, FlowVec>>,
    flow: &ImageMut<'_, FlowVec>,
) -> Result<(), FlowError> {
    if prev.dims() != next.dims() {
        return Err(FlowError::FrameSizeMismatch {
            first: prev.dims(),
            second: next.dims(),
        });
    }
    let (w, h) = prev.dims();
    if w < MIN_SIDE || h < MIN_SIDE {
        return Err(FlowError::ImageTooSmall {
            width: w,
            height: h,
            min: MIN_SIDE,
        });
    }
    flow.expect_dims(prev.dims(), "flow output")?;
    if let Some(i) = init {
        i.expect_dims(prev.dims(), "initial flow")?;
        for (y, row) in i.rows().enumerate() {
            if let Some(x) = row
                .iter()
                .position(|f| !(f[0].is_finite() && f[1].is_finite()))
            {
                return Err(FlowError::NonFiniteFlow { x, y });
            }
        }
    }
    Ok(())
}
