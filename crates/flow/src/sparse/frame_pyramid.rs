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
}

impl LkLevel {
    fn new() -> Result<Self, FlowError> {
        Ok(LkLevel {
            image: Image::new(1, 1)?,
            grad_x: Image::new(1, 1)?,
            grad_y: Image::new(1, 1)?,
            pad: 0,
            dims: (1, 1),
        })
    }

    /// Fills the padded intensities and the Scharr gradients in one pass
    /// per padded row (rows in parallel for large levels, each row written
    /// by one task: identical at any thread count). The derivative is
    /// computed from the 8-bit rows directly, exactly `scharr_into` (sums
    /// of small integers, exact in `f32`) divided by 32.
    fn fill(&mut self, src: ImageRef<'_, u8>, pad: usize) -> Result<(), FlowError> {
        let (w, h) = src.dims();
        let (pw, ph) = (w + 2 * pad, h + 2 * pad);
        for im in [&mut self.image, &mut self.grad_x, &mut self.grad_y] {
            im.ensure_size(pw, ph)?;
        }
        self.pad = pad;
        self.dims = (w, h);
        let row = |py: usize, ir: &mut [f32], gx: &mut [f32], gy: &mut [f32]| {
            fill_row(src, pad, py, ir, gx, gy);
        };
        let (im, gx, gy) = (
            self.image.as_mut_slice(),
            self.grad_x.as_mut_slice(),
            self.grad_y.as_mut_slice(),
        );
        if pw * ph >= PAR_MIN_PIXELS && rayon::current_num_threads() > 1 {
            im.par_chunks_exact_mut(pw)
                .zip(gx.par_chunks_exact_mut(pw))
                .zip(gy.par_chunks_exact_mut(pw))
                .enumerate()
                .for_each(|(py, ((ir, gx), gy))| row(py, ir, gx, gy));
        } else {
            for (py, ((ir, gx), gy)) in im
                .chunks_exact_mut(pw)
                .zip(gx.chunks_exact_mut(pw))
                .zip(gy.chunks_exact_mut(pw))
                .enumerate()
            {
                row(py, ir, gx, gy);
            }
        }
        Ok(())
    }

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
    pub fn grad_x(&self) -> ImageRef<'_, f32> {
        self.interior(&self.grad_x)
    }

    /// `dI/dy`, likewise.
    pub fn grad_y(&self) -> ImageRef<'_, f32> {
        self.interior(&self.grad_y)
    }

    /// The padded buffers `(image, grad_x, grad_y)` and the border width:
    /// interior pixel `(x, y)` is at `(x + pad, y + pad)`.
    pub(crate) fn padded(&self) -> (&Image<f32>, &Image<f32>, &Image<f32>, usize) {
        (&self.image, &self.grad_x, &self.grad_y, self.pad)
    }

    /// `(width, height)` of the level (without the border).
    pub fn dims(&self) -> (usize, usize) {
        self.dims
    }
}

/// Padded levels of at least this many pixels are filled in parallel.
const PAR_MIN_PIXELS: usize = 1 << 15;

/// Padded row `py` of a level: the intensities (reflect-101 beyond the
/// frame), and, on the frame's rows, the Scharr derivatives `[-1 0 1] x
/// [3 10 3]` (reflect-101, OpenCV's `calcSharrDeriv`) over 32, zero on the
/// border (the derivative images OpenCV pads with zeros).
fn fill_row(
    src: ImageRef<'_, u8>,
    pad: usize,
    py: usize,
    ir: &mut [f32],
    gx: &mut [f32],
    gy: &mut [f32],
) {
    const INV_GAIN: f32 = 1.0 / 32.0;
    let (w, h) = src.dims();
    let refl = |i: isize, n: usize| Border::Reflect101.index(i, n).unwrap_or(0);
    let y = py as isize - pad as isize;
    let s = src.row(refl(y, h));
    for (d, &v) in ir[pad..pad + w].iter_mut().zip(s) {
        *d = v as f32;
    }
    for px in (0..pad).chain(pad + w..ir.len()) {
        ir[px] = s[refl(px as isize - pad as isize, w)] as f32;
    }
    gx.fill(0.0);
    gy.fill(0.0);
    if !(0..h as isize).contains(&y) {
        return;
    }
    let (r0, r1, r2) = (src.row(refl(y - 1, h)), s, src.row(refl(y + 1, h)));
    // Vertical smoothing (for d/dx) and difference (for d/dy) at column x.
    let vs = |x: usize| 3.0 * (r0[x] as f32 + r2[x] as f32) + 10.0 * r1[x] as f32;
    let vd = |x: usize| r2[x] as f32 - r0[x] as f32;
    let (gx, gy) = (&mut gx[pad..pad + w], &mut gy[pad..pad + w]);
    let edge = |x: usize, gx: &mut [f32], gy: &mut [f32]| {
        let (l, r) = (refl(x as isize - 1, w), refl(x as isize + 1, w));
        gx[x] = (vs(r) - vs(l)) * INV_GAIN;
        gy[x] = (3.0 * (vd(l) + vd(r)) + 10.0 * vd(x)) * INV_GAIN;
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
    let (a0, b0, c0) = (&r0[..n], &r0[1..n + 1], &r0[2..]);
    let (a1, c1) = (&r1[..n], &r1[2..]);
    let (a2, b2, c2) = (&r2[..n], &r2[1..n + 1], &r2[2..]);
    for i in 0..n {
        let sl = 3.0 * (a0[i] as f32 + a2[i] as f32) + 10.0 * a1[i] as f32;
        let sr = 3.0 * (c0[i] as f32 + c2[i] as f32) + 10.0 * c1[i] as f32;
        gx[i + 1] = (sr - sl) * INV_GAIN;
        let (dl, dm, dr) = (
            a2[i] as f32 - a0[i] as f32,
            b2[i] as f32 - b0[i] as f32,
            c2[i] as f32 - c0[i] as f32,
        );
        gy[i + 1] = (3.0 * (dl + dr) + 10.0 * dm) * INV_GAIN;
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
    gauss: GaussianPyramid<u8>,
    levels: Vec<LkLevel>,
    len: usize,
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
    /// whole vectors included, then lies in the buffer.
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
        self.gauss.build(frame, max_level + 1, win_size + 1)?;
        let n = self.gauss.len();
        while self.levels.len() < n {
            self.levels.push(LkLevel::new()?);
        }
        let pad = padded_stride(win_size.max(1)) + 1;
        for k in 0..n {
            self.levels[k].fill(self.gauss.level(k).as_ref(), pad)?;
        }
        self.len = n;
        Ok(())
    }

    /// Number of levels built (0 before the first build).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing has been built.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Level `k` (0 = full resolution). Panics if `k >= len()` (an indexing bug).
    pub fn level(&self, k: usize) -> &LkLevel {
        assert!(k < self.len, "pyramid level {k} of {}", self.len);
        &self.levels[k]
    }

    /// Size of level 0, `(0, 0)` before the first build.
    pub fn dims(&self) -> (usize, usize) {
        if self.len == 0 {
            (0, 0)
        } else {
            self.levels[0].dims()
        }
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
                let mut lv = LkLevel::new().unwrap();
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap()
                    .install(|| lv.fill(src.as_ref(), pad).unwrap());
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
}
