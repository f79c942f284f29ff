//! One frame prepared for Lucas-Kanade: its Gaussian pyramid as `f32` and
//! the Scharr gradients of every level, built once per frame into reusable
//! buffers.

use imaging::pyramid::GaussianPyramid;
use imaging::{Border, Image, ImageRef};
use rayon::prelude::*;

use super::patch::padded_stride;
use crate::error::FlowError;

/// One pyramid level: intensities and their derivatives, all `f32` in
/// intensity units (0..255 for 8-bit frames), stored with a border of
/// `pad` pixels on every side as OpenCV pads its pyramid levels
/// (`copyMakeBorder`: reflect-101 for the intensities, zeros for the
/// derivatives), so that a window hanging over the edge is still read
/// from contiguous rows.
#[derive(Debug, Clone)]
pub struct LkLevel {
    image: Image<f32>,
    grad_x: Image<f32>,
    grad_y: Image<f32>,
    pad: usize,
    dims: (usize, usize),
    /// Whether `grad_x`, `grad_y` hold this level's derivatives (they are
    /// built on demand, see [`FramePyramid::build_gradients`]).
    grads: bool,
}

impl PyramidLevel for LkLevel {
    fn empty() -> Result<Self, FlowError> {
        Ok(LkLevel {
            image: Image::new(1, 1)?,
            grad_x: Image::new(1, 1)?,
            grad_y: Image::new(1, 1)?,
            pad: 0,
            dims: (1, 1),
            grads: false,
        })
    }

    /// Fills the padded intensities (see [`fill_image`]) and marks the
    /// gradients as not built.
    fn fill_image(&mut self, src: ImageRef<'_, u8>, pad: usize) -> Result<(), FlowError> {
        fill_image(src, pad, &mut self.image)?;
        self.pad = pad;
        self.dims = src.dims();
        self.grads = false;
        Ok(())
    }

    /// Fills the padded Scharr gradients of `src` (the 8-bit level this
    /// level's intensities came from): computed in integers, exactly
    /// `scharr_into`, then divided by 32 (exact in `f32`).
    fn fill_gradients(&mut self, src: ImageRef<'_, u8>) -> Result<(), FlowError> {
        debug_assert_eq!(src.dims(), self.dims);
        fill_gradients(src, self.pad, &mut self.grad_x, &mut self.grad_y)?;
        self.grads = true;
        Ok(())
    }

    fn level_dims(&self) -> (usize, usize) {
        self.dims
    }
}

impl LkLevel {
    fn interior<'a>(&self, img: &'a Image<f32>) -> ImageRef<'a, f32> {
        let (w, h) = self.dims;
        img.view(imaging::Rect::new(self.pad, self.pad, w, h))
            .expect("the interior lies inside the padded level")
    }

    /// Intensities of the level (the interior, without the border).
    pub fn image(&self) -> ImageRef<'_, f32> {
        self.interior(&self.image)
    }

    /// `dI/dx`: the Scharr derivative (`[-1 0 1] x [3 10 3]`, reflect-101,
    /// exactly OpenCV's `calcSharrDeriv`) divided by its gain 32.
    ///
    /// Panics if the gradients were not built (see
    /// [`FramePyramid::has_gradients`]): reading another frame's
    /// derivatives would be a silent bug.
    pub fn grad_x(&self) -> ImageRef<'_, f32> {
        assert!(self.grads, "LkLevel::grad_x: gradients not built");
        self.interior(&self.grad_x)
    }

    /// `dI/dy`, likewise (and likewise panics if not built).
    pub fn grad_y(&self) -> ImageRef<'_, f32> {
        assert!(self.grads, "LkLevel::grad_y: gradients not built");
        self.interior(&self.grad_y)
    }

    /// The padded buffers `(image, grad_x, grad_y)` and the border width:
    /// interior pixel `(x, y)` is at `(x + pad, y + pad)`. Panics if the
    /// gradients were not built.
    #[cfg(test)]
    pub(crate) fn padded(&self) -> (&Image<f32>, &Image<f32>, &Image<f32>, usize) {
        assert!(self.grads, "LkLevel::padded: gradients not built");
        (&self.image, &self.grad_x, &self.grad_y, self.pad)
    }

    /// The padded intensities and the border width (no gradients needed).
    pub(crate) fn padded_image(&self) -> (&Image<f32>, usize) {
        (&self.image, self.pad)
    }

    /// `(width, height)` of the level (without the border).
    pub fn dims(&self) -> (usize, usize) {
        self.dims
    }
}

/// Padded levels of at least this many pixels are filled in parallel.
const PAR_MIN_PIXELS: usize = 1 << 15;

/// What a level stores: `f32` in intensity units (the public
/// [`LkLevel`]), or the compact `u8` intensities and raw `i16` Scharr
/// sums of the tracker's [`CompactLevel`]. Both convert exactly.
pub(crate) trait Store: Copy + Default + Send + Sync + 'static {
    /// An 8-bit intensity.
    fn intensity(v: u8) -> Self;
    /// A raw Scharr sum (`32 x` the derivative, at most `16 * 255`).
    fn derivative(raw: i16) -> Self;
}

impl Store for f32 {
    #[inline(always)]
    fn intensity(v: u8) -> Self {
        v as f32
    }
    #[inline(always)]
    fn derivative(raw: i16) -> Self {
        raw as f32 * (1.0 / 32.0)
    }
}

impl Store for u8 {
    #[inline(always)]
    fn intensity(v: u8) -> Self {
        v
    }
    #[inline(always)]
    fn derivative(_: i16) -> Self {
        unreachable!("u8 stores intensities only")
    }
}

impl Store for i16 {
    #[inline(always)]
    fn intensity(v: u8) -> Self {
        v as i16
    }
    #[inline(always)]
    fn derivative(raw: i16) -> Self {
        raw
    }
}

/// Padded row `py` of a level's intensities: the frame's row,
/// reflect-101 beyond the frame.
fn image_row<T: Store>(src: ImageRef<'_, u8>, pad: usize, py: usize, ir: &mut [T]) {
    let (w, h) = src.dims();
    let refl = |i: isize, n: usize| Border::Reflect101.index(i, n).unwrap_or(0);
    let s = src.row(refl(py as isize - pad as isize, h));
    for (d, &v) in ir[pad..pad + w].iter_mut().zip(s) {
        *d = T::intensity(v);
    }
    if pad < w {
        // Reflect-101 without wrapping: `x = -1 - k` reads `1 + k`, `x = w
        // + k` reads `w - 2 - k` (plain reversed copies).
        let (left, rest) = ir.split_at_mut(pad);
        for (d, &v) in left.iter_mut().rev().zip(&s[1..]) {
            *d = T::intensity(v);
        }
        for (d, &v) in rest[w..].iter_mut().zip(s[..w - 1].iter().rev()) {
            *d = T::intensity(v);
        }
    } else {
        for px in (0..pad).chain(pad + w..ir.len()) {
            ir[px] = T::intensity(s[refl(px as isize - pad as isize, w)]);
        }
    }
}

/// Padded row `py` of a level's derivatives: on the frame's rows the
/// Scharr derivatives `[-1 0 1] x [3 10 3]` (reflect-101, OpenCV's
/// `calcSharrDeriv`; stored as [`Store::derivative`]), zero on the border
/// (the derivative images OpenCV pads with zeros). The interior columns
/// are integer sums of shifted row slices (`i16`: at most `16 * 255`),
/// vectorised by the compiler.
fn gradient_row<T: Store>(
    src: ImageRef<'_, u8>,
    pad: usize,
    py: usize,
    gx: &mut [T],
    gy: &mut [T],
) {
    let (w, h) = src.dims();
    let y = py as isize - pad as isize;
    let zero = T::derivative(0);
    if !(0..h as isize).contains(&y) {
        gx.fill(zero);
        gy.fill(zero);
        return;
    }
    for g in [&mut *gx, &mut *gy] {
        g[..pad].fill(zero);
        g[pad + w..].fill(zero);
    }
    let refl = |i: isize, n: usize| Border::Reflect101.index(i, n).unwrap_or(0);
    let (r0, r1, r2) = (
        src.row(refl(y - 1, h)),
        src.row(y as usize),
        src.row(refl(y + 1, h)),
    );
    // Vertical smoothing (for d/dx) and difference (for d/dy) at column x.
    let vs = |x: usize| 3 * (r0[x] as i16 + r2[x] as i16) + 10 * r1[x] as i16;
    let vd = |x: usize| r2[x] as i16 - r0[x] as i16;
    let (gx, gy) = (&mut gx[pad..pad + w], &mut gy[pad..pad + w]);
    let edge = |x: usize, gx: &mut [T], gy: &mut [T]| {
        let (l, r) = (refl(x as isize - 1, w), refl(x as isize + 1, w));
        gx[x] = T::derivative(vs(r) - vs(l));
        gy[x] = T::derivative(3 * (vd(l) + vd(r)) + 10 * vd(x));
    };
    if w < 3 {
        for x in 0..w {
            edge(x, gx, gy);
        }
        return;
    }
    edge(0, gx, gy);
    edge(w - 1, gx, gy);
    // Interior columns: shifted row slices, vectorised.
    let n = w - 2;
    let (a0, b0, c0) = (&r0[..n], &r0[1..n + 1], &r0[2..n + 2]);
    let (a1, c1) = (&r1[..n], &r1[2..n + 2]);
    let (a2, b2, c2) = (&r2[..n], &r2[1..n + 1], &r2[2..n + 2]);
    let (ox, oy) = (&mut gx[1..n + 1], &mut gy[1..n + 1]);
    for i in 0..n {
        let sl = 3 * (a0[i] as i16 + a2[i] as i16) + 10 * a1[i] as i16;
        let sr = 3 * (c0[i] as i16 + c2[i] as i16) + 10 * c1[i] as i16;
        ox[i] = T::derivative(sr - sl);
        let (dl, dm, dr) = (
            a2[i] as i16 - a0[i] as i16,
            b2[i] as i16 - b0[i] as i16,
            c2[i] as i16 - c0[i] as i16,
        );
        oy[i] = T::derivative(3 * (dl + dr) + 10 * dm);
    }
}

/// Fills `im` (padded `src`, reflect-101) row by row, rows in parallel for
/// large levels (each row written by one task: identical at any thread
/// count).
fn fill_image<T: Store + imaging::Pixel>(
    src: ImageRef<'_, u8>,
    pad: usize,
    im: &mut Image<T>,
) -> Result<(), FlowError> {
    let (w, h) = src.dims();
    let (pw, ph) = (w + 2 * pad, h + 2 * pad);
    im.ensure_size(pw, ph)?;
    let im = im.as_mut_slice();
    if pw * ph >= PAR_MIN_PIXELS && rayon::current_num_threads() > 1 {
        im.par_chunks_exact_mut(pw)
            .enumerate()
            .for_each(|(py, ir)| image_row(src, pad, py, ir));
    } else {
        for (py, ir) in im.chunks_exact_mut(pw).enumerate() {
            image_row(src, pad, py, ir);
        }
    }
    Ok(())
}

/// Fills the padded gradients of `src` into `gx`, `gy`, rows as
/// [`fill_image`].
fn fill_gradients<T: Store + imaging::Pixel>(
    src: ImageRef<'_, u8>,
    pad: usize,
    gx: &mut Image<T>,
    gy: &mut Image<T>,
) -> Result<(), FlowError> {
    let (w, h) = src.dims();
    let (pw, ph) = (w + 2 * pad, h + 2 * pad);
    gx.ensure_size(pw, ph)?;
    gy.ensure_size(pw, ph)?;
    let (gx, gy) = (gx.as_mut_slice(), gy.as_mut_slice());
    if pw * ph >= PAR_MIN_PIXELS && rayon::current_num_threads() > 1 {
        gx.par_chunks_exact_mut(pw)
            .zip(gy.par_chunks_exact_mut(pw))
            .enumerate()
            .for_each(|(py, (gx, gy))| gradient_row(src, pad, py, gx, gy));
    } else {
        for (py, (gx, gy)) in gx
            .chunks_exact_mut(pw)
            .zip(gy.chunks_exact_mut(pw))
            .enumerate()
        {
            gradient_row(src, pad, py, gx, gy);
        }
    }
    Ok(())
}

/// One level as the tracker stores it: the padded 8-bit intensities and
/// the padded raw Scharr sums (`i16`, 32 times the derivative), what
/// OpenCV keeps; a quarter and a half of the `f32` bytes, so a frame is
/// prepared with far less memory traffic. Converted to `f32` as they are
/// sampled (exactly: the same values as an [`LkLevel`]'s).
#[derive(Debug, Clone)]
pub(crate) struct CompactLevel {
    image: Image<u8>,
    grad_x: Image<i16>,
    grad_y: Image<i16>,
    pad: usize,
    dims: (usize, usize),
}

impl PyramidLevel for CompactLevel {
    fn empty() -> Result<Self, FlowError> {
        Ok(CompactLevel {
            image: Image::new(1, 1)?,
            grad_x: Image::new(1, 1)?,
            grad_y: Image::new(1, 1)?,
            pad: 0,
            dims: (1, 1),
        })
    }

    fn fill_image(&mut self, src: ImageRef<'_, u8>, pad: usize) -> Result<(), FlowError> {
        fill_image(src, pad, &mut self.image)?;
        self.pad = pad;
        self.dims = src.dims();
        Ok(())
    }

    fn fill_gradients(&mut self, src: ImageRef<'_, u8>) -> Result<(), FlowError> {
        fill_gradients(src, self.pad, &mut self.grad_x, &mut self.grad_y)
    }

    fn level_dims(&self) -> (usize, usize) {
        self.dims
    }
}

impl CompactLevel {
    /// The padded intensities and the border width: interior pixel `(x,
    /// y)` at `(x + pad, y + pad)`.
    pub(crate) fn image(&self) -> (&Image<u8>, usize) {
        (&self.image, self.pad)
    }

    /// The padded raw Scharr sums `(d/dx, d/dy)` (valid once the pyramid's
    /// gradients are built).
    pub(crate) fn grads(&self) -> (&Image<i16>, &Image<i16>) {
        (&self.grad_x, &self.grad_y)
    }

    /// `(width, height)` of the level (without the border).
    pub(crate) fn dims(&self) -> (usize, usize) {
        self.dims
    }
}

/// What [`Levels`] needs of a level: an empty value to grow into, and
/// the two fills of one build (intensities, then gradients on demand).
pub(crate) trait PyramidLevel: Sized {
    /// A 1x1 placeholder; the first fill sizes the buffers.
    fn empty() -> Result<Self, FlowError>;
    /// Fills the padded intensities of `src` (a Gaussian level).
    fn fill_image(&mut self, src: ImageRef<'_, u8>, pad: usize) -> Result<(), FlowError>;
    /// Fills the padded Scharr gradients of `src` (the level the
    /// intensities came from).
    fn fill_gradients(&mut self, src: ImageRef<'_, u8>) -> Result<(), FlowError>;
    /// `(width, height)` without the border.
    fn level_dims(&self) -> (usize, usize);
}

/// The levels of one frame, in either storage: the Gaussian pyramid
/// (`imaging`'s, bit-exact with `cv2.pyrDown`) and one padded level per
/// Gaussian level, the gradients built on demand. The one build of
/// [`FramePyramid`] (`f32` levels) and of the tracker's [`CompactPyramid`].
#[derive(Debug, Clone)]
pub(crate) struct Levels<L> {
    gauss: GaussianPyramid<u8>,
    levels: Vec<L>,
    len: usize,
    grads: bool,
}

impl<L> Default for Levels<L> {
    fn default() -> Self {
        Levels {
            gauss: GaussianPyramid::default(),
            levels: Vec::new(),
            len: 0,
            grads: false,
        }
    }
}

/// The tracker's pyramid of one frame: [`FramePyramid`]'s levels (same
/// sizes, same values) in the compact storage of [`CompactLevel`].
pub(crate) type CompactPyramid = Levels<CompactLevel>;

impl<L: PyramidLevel> Levels<L> {
    /// Rebuilds the intensities from `frame` (see
    /// [`FramePyramid::build_images`]); the gradients are marked unbuilt.
    pub(crate) fn build_images(
        &mut self,
        frame: ImageRef<'_, u8>,
        max_level: usize,
        win_size: usize,
    ) -> Result<(), FlowError> {
        self.gauss.build(frame, max_level + 1, win_size + 1)?;
        let n = self.gauss.len();
        while self.levels.len() < n {
            self.levels.push(L::empty()?);
        }
        let pad = padded_stride(win_size.max(1)) + 1;
        for k in 0..n {
            self.levels[k].fill_image(self.gauss.level(k).as_ref(), pad)?;
        }
        self.len = n;
        self.grads = false;
        Ok(())
    }

    /// Builds the gradients of every level (nothing if built).
    pub(crate) fn build_gradients(&mut self) -> Result<(), FlowError> {
        if !self.grads {
            for k in 0..self.len {
                self.levels[k].fill_gradients(self.gauss.level(k).as_ref())?;
            }
            self.grads = true;
        }
        Ok(())
    }

    /// Whether the gradients are built.
    pub(crate) fn has_gradients(&self) -> bool {
        self.grads
    }

    /// Number of levels built.
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// Level `k`. Panics if `k >= len()` (an indexing bug).
    pub(crate) fn level(&self, k: usize) -> &L {
        assert!(k < self.len, "pyramid level {k} of {}", self.len);
        &self.levels[k]
    }

    /// Size of level 0, `(0, 0)` before the first build.
    pub(crate) fn dims(&self) -> (usize, usize) {
        if self.len == 0 {
            (0, 0)
        } else {
            self.levels[0].level_dims()
        }
    }
}

/// A frame's pyramid with gradients, as OpenCV's `buildOpticalFlowPyramid`
/// and `calcSharrDeriv`: level 0 is the frame, level `k + 1` is `pyrDown` of
/// level `k` (bit-exact with `cv2.pyrDown`), and a level is added only
/// while both its sides exceed the window (`buildOpticalFlowPyramid` stops
/// at `sz <= winSize`). Rebuilt in place by [`FramePyramid::build`]: no
/// allocation once the buffers have the frame's size.
///
/// # Example
/// ```
/// use flow::sparse::FramePyramid;
/// use imaging::Image;
/// let frame = Image::<u8>::from_fn(64, 48, |x, _| (x * 4) as u8)?;
/// let mut pyr = FramePyramid::new();
/// pyr.build(frame.as_ref(), 3, 7)?;
/// assert_eq!(pyr.len(), 3); // 64x48, 32x24, 16x12 (8x6 is not > 7)
/// // A ramp of slope 4 per pixel: dI/dx = 4 inside the image.
/// assert_eq!(pyr.level(0).grad_x().get(20, 20), 4.0);
/// # Ok::<(), flow::FlowError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct FramePyramid {
    levels: Levels<LkLevel>,
}

impl FramePyramid {
    /// An empty pyramid (buffers are sized by the first build).
    pub fn new() -> Self {
        FramePyramid::default()
    }

    /// Rebuilds from `frame`: levels `0..=max_level`, each kept only while
    /// both its sides are larger than `win_size`, each padded by
    /// `padded_stride(win_size) + 1` pixels (`win_size` rounded up to whole
    /// vectors of 8, plus one): every window the tracker samples, rows of
    /// whole vectors included, then lies in the buffer. Intensities and
    /// gradients: [`FramePyramid::build_images`] then
    /// [`FramePyramid::build_gradients`].
    ///
    /// # Errors
    /// [`FlowError::Imaging`] from the kernels (not expected for a
    /// non-empty frame).
    pub fn build(
        &mut self,
        frame: ImageRef<'_, u8>,
        max_level: usize,
        win_size: usize,
    ) -> Result<(), FlowError> {
        self.build_images(frame, max_level, win_size)?;
        self.build_gradients()
    }

    /// As [`FramePyramid::build`] without the gradients: a frame that is
    /// only tracked *to* never needs them (the tracker samples the
    /// previous frame's gradients), so [`PyramidLk`](super::PyramidLk)
    /// builds them only when a frame is first tracked *from*.
    ///
    /// # Errors
    /// As [`FramePyramid::build`].
    pub fn build_images(
        &mut self,
        frame: ImageRef<'_, u8>,
        max_level: usize,
        win_size: usize,
    ) -> Result<(), FlowError> {
        self.levels.build_images(frame, max_level, win_size)
    }

    /// Builds the Scharr gradients of every level (nothing if they are
    /// already built for this frame).
    ///
    /// # Errors
    /// [`FlowError::Imaging`] from the buffers (not expected).
    pub fn build_gradients(&mut self) -> Result<(), FlowError> {
        self.levels.build_gradients()
    }

    /// Whether the levels' gradients are built (always after
    /// [`FramePyramid::build`]; after [`FramePyramid::build_images`] only
    /// once [`FramePyramid::build_gradients`] ran).
    pub fn has_gradients(&self) -> bool {
        self.levels.has_gradients()
    }

    /// Number of levels built (0 before the first build).
    pub fn len(&self) -> usize {
        self.levels.len()
    }

    /// Whether nothing has been built.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Level `k` (0 = full resolution). Panics if `k >= len()` (an indexing bug).
    pub fn level(&self, k: usize) -> &LkLevel {
        self.levels.level(k)
    }

    /// Size of level 0, `(0, 0)` before the first build.
    pub fn dims(&self) -> (usize, usize) {
        self.levels.dims()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use imaging::edges::scharr_into;

    /// The fused fill equals the two-pass construction it replaces:
    /// `imaging::edges::scharr_into` (reflect-101) over 32 inside, zeros on
    /// the border, the reflect-101 frame as intensities; at 1 and 3
    /// threads (the level is large enough for the parallel rows).
    #[test]
    fn fused_fill_equals_scharr_over_32() {
        for (w, h) in [(3, 3), (4, 7), (37, 29), (250, 161)] {
            let src =
                Image::<u8>::from_fn(w, h, |x, y| ((x * 37 + y * 91 + x * y * 7) % 256) as u8)
                    .unwrap();
            let pad = 5;
            let (mut sx, mut sy) = (
                Image::<i16>::new(w, h).unwrap(),
                Image::<i16>::new(w, h).unwrap(),
            );
            scharr_into(src.as_ref(), sx.as_mut(), 1, 0, Border::Reflect101).unwrap();
            scharr_into(src.as_ref(), sy.as_mut(), 0, 1, Border::Reflect101).unwrap();
            for threads in [1, 3] {
                let mut lv = LkLevel::empty().unwrap();
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap()
                    .install(|| {
                        lv.fill_image(src.as_ref(), pad).unwrap();
                        assert!(!lv.grads);
                        lv.fill_gradients(src.as_ref()).unwrap();
                    });
                let (im, gx, gy, p) = lv.padded();
                assert_eq!(p, pad);
                for py in 0..h + 2 * pad {
                    for px in 0..w + 2 * pad {
                        let (x, y) = (px as isize - pad as isize, py as isize - pad as isize);
                        let r = |i: isize, n: usize| Border::Reflect101.index(i, n).unwrap();
                        assert_eq!(im.get(px, py), src.get(r(x, w), r(y, h)) as f32);
                        let inside = (0..w as isize).contains(&x) && (0..h as isize).contains(&y);
                        let (ex, ey) = if inside {
                            let (x, y) = (x as usize, y as usize);
                            (sx.get(x, y) as f32 / 32.0, sy.get(x, y) as f32 / 32.0)
                        } else {
                            (0.0, 0.0)
                        };
                        assert_eq!(
                            (gx.get(px, py), gy.get(px, py)),
                            (ex, ey),
                            "{w}x{h} ({px}, {py})"
                        );
                    }
                }
            }
        }
    }

    /// The tracker's compact pyramid holds the same levels as the `f32`
    /// [`FramePyramid`]: same sizes and padding, intensities equal, raw
    /// sums equal to 32 times the derivatives, at every padded pixel; the
    /// gradients only once asked for.
    #[test]
    fn compact_pyramid_equals_the_f32_pyramid() {
        let src =
            Image::<u8>::from_fn(203, 151, |x, y| ((x * 29 + y * 53 + x * y * 3) % 256) as u8)
                .unwrap();
        let (mut full, mut compact) = (FramePyramid::new(), CompactPyramid::default());
        full.build(src.as_ref(), 3, 9).unwrap();
        compact.build_images(src.as_ref(), 3, 9).unwrap();
        assert!(!compact.has_gradients());
        compact.build_gradients().unwrap();
        assert!(compact.has_gradients());
        assert_eq!((compact.len(), compact.dims()), (full.len(), full.dims()));
        for k in 0..full.len() {
            let (a, b) = (full.level(k), compact.level(k));
            let (im, gx, gy, pad) = a.padded();
            let (im8, pad8) = b.image();
            let (gx16, gy16) = b.grads();
            assert_eq!((pad, a.dims()), (pad8, b.dims()));
            assert_eq!(im8.dims(), im.dims());
            for y in 0..im.height() {
                for x in 0..im.width() {
                    assert_eq!(im8.get(x, y) as f32, im.get(x, y), "level {k} ({x}, {y})");
                    assert_eq!(gx16.get(x, y) as f32 / 32.0, gx.get(x, y));
                    assert_eq!(gy16.get(x, y) as f32 / 32.0, gy.get(x, y));
                }
            }
        }
    }
}
