//! Bilinear resize with OpenCV's pixel-centre convention (`cv2.resize`,
//! `INTER_LINEAR`).
//!
//! Destination column `dx` reads source position `fx = (dx + 0.5) w_s / w_d - 0.5`
//! (pixel centres aligned), split as `sx = floor(fx)`, `a = fx - sx`; positions
//! left of the first centre clamp to it (`sx = 0, a = 0`) and right of the last
//! clamp to the last (`sx = w_s - 1, a = 0`); rows likewise. The output is
//! `(1-a)(1-b) I(sx,sy) + a(1-b) I(sx+1,sy) + (1-a)b I(sx,sy+1) + ab I(sx+1,sy+1)`.
//!
//! `u8` channels use OpenCV's fixed point: weights quantised to 1/2048
//! (`INTER_RESIZE_COEF_BITS = 11`), horizontal sums in `i32`, vertical blend
//! rounded as `(b0 r0 + b1 r1 + 2^21) >> 22`: within one level of `cv2.resize`
//! (OpenCV's SIMD path rounds its intermediate differently). Float channels use
//! `f32` weights. Rows run in parallel, each row by one task.

use crate::error::Result;
use crate::image::{Image, ImageMut, ImageRef};
use crate::pixel::{Pixel, channels, channels_mut};
use crate::sample::Channel;

const COEF_BITS: u32 = 11;
const COEF_SCALE: f32 = (1 << COEF_BITS) as f32;

/// Source index and fraction of each destination index (OpenCV's rule).
fn taps(src_n: usize, dst_n: usize) -> Vec<(usize, f32)> {
    let scale = src_n as f64 / dst_n as f64;
    (0..dst_n)
        .map(|d| {
            let f = ((d as f64 + 0.5) * scale - 0.5) as f32;
            let s = f.floor();
            let (mut s, mut a) = (s as i64, f - s);
            if s < 0 {
                s = 0;
                a = 0.0;
            }
            if s >= src_n as i64 - 1 {
                s = src_n as i64 - 1;
                a = 0.0;
            }
            (s as usize, a)
        })
        .collect()
}

/// The two most recent horizontally resized source rows, so consecutive
/// output rows sharing source rows do not redo the horizontal pass (each
/// task keeps its own cache; results do not depend on the split).
struct RowCache<T> {
    bufs: [Vec<T>; 2],
    ids: [usize; 2],
}

impl<T: Copy> RowCache<T> {
    fn new(len: usize, zero: T) -> Self {
        RowCache {
            bufs: [vec![zero; len], vec![zero; len]],
            ids: [usize::MAX; 2],
        }
    }

    /// Buffers holding source rows `i0` and `i1`, computing missing ones with `fill`.
    fn rows(&mut self, i0: usize, i1: usize, fill: impl Fn(usize, &mut [T])) -> (&[T], &[T]) {
        if self.ids[0] != i0 {
            if self.ids[1] == i0 {
                self.bufs.swap(0, 1);
                self.ids.swap(0, 1);
            } else {
                fill(i0, &mut self.bufs[0]);
                self.ids[0] = i0;
            }
        }
        if self.ids[1] != i1 {
            fill(i1, &mut self.bufs[1]);
            self.ids[1] = i1;
        }
        (&self.bufs[0], &self.bufs[1])
    }
}

/// Resizes `src` into `dst` (any size) bilinearly, as `cv2.resize(src, (dw, dh),
/// interpolation=cv2.INTER_LINEAR)`.
///
/// # Errors
/// None for valid views (both are non-empty by construction); kept for uniformity.
///
/// # Example
/// ```
/// use imaging::{Image, resize::resize_bilinear};
/// let src = Image::<f32>::from_vec(2, 1, vec![0.0, 8.0])?;
/// let dst = resize_bilinear(src.as_ref(), 4, 1)?;
/// assert_eq!(dst.row(0), &[0.0, 2.0, 6.0, 8.0]);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn resize_bilinear_into<P: Pixel>(src: ImageRef<'_, P>, mut dst: ImageMut<'_, P>) -> Result<()>
where
    P::Channel: Channel,
{
    let cn = P::CHANNELS;
    let (sw, sh) = src.dims();
    let (dw, dh) = dst.dims();
    let xt = taps(sw, dw);
    let yt = taps(sh, dh);
    // Channel offsets of the two horizontal taps (the second clamps at the edge).
    let xofs: Vec<(usize, usize)> = xt
        .iter()
        .map(|&(s, _)| (s * cn, (s + 1).min(sw - 1) * cn))
        .collect();
    if P::Channel::FIXED_POINT {
        let xw: Vec<[i32; 2]> = xt
            .iter()
            .map(|&(_, a)| {
                let a1 = (a * COEF_SCALE).round_ties_even() as i32;
                let a0 = ((1.0 - a) * COEF_SCALE).round_ties_even() as i32;
                [a0, a1]
            })
            .collect();
        let hpass = |row: &[P], buf: &mut [i32]| {
            let r = channels(row);
            for ((b, &(o0, o1)), w) in buf.chunks_exact_mut(cn).zip(&xofs).zip(&xw) {
                for c in 0..cn {
                    b[c] = r[o0 + c].to_i32() * w[0] + r[o1 + c].to_i32() * w[1];
                }
            }
        };
        crate::warp::for_each_row(
            dst.rb(),
            || RowCache::new(dw * cn, 0i32),
            |cache, (y, out)| {
                let (sy, fy) = yt[y];
                let wy1 = (fy * COEF_SCALE).round_ties_even() as i32;
                let wy0 = ((1.0 - fy) * COEF_SCALE).round_ties_even() as i32;
                let (b0, b1) = cache.rows(sy, (sy + 1).min(sh - 1), |i, b| hpass(src.row(i), b));
                for ((o, &r0), &r1) in channels_mut(out).iter_mut().zip(b0.iter()).zip(b1.iter()) {
                    // |r| <= 255 * 2048 and wy0 + wy1 = 2048: the sum stays below 2^31.
                    let v = (r0 * wy0 + r1 * wy1 + (1 << 21)) >> 22;
                    *o = P::Channel::from_i32(v);
                }
            },
        );
    } else {
        let hpass = |row: &[P], buf: &mut [f32]| {
            let r = channels(row);
            for ((b, &(o0, o1)), &(_, a)) in buf.chunks_exact_mut(cn).zip(&xofs).zip(&xt) {
                for c in 0..cn {
                    b[c] = r[o0 + c].to_f32() * (1.0 - a) + r[o1 + c].to_f32() * a;
                }
            }
        };
        crate::warp::for_each_row(
            dst.rb(),
            || RowCache::new(dw * cn, 0f32),
            |cache, (y, out)| {
                let (sy, fy) = yt[y];
                let (b0, b1) = cache.rows(sy, (sy + 1).min(sh - 1), |i, b| hpass(src.row(i), b));
                for ((o, &r0), &r1) in channels_mut(out).iter_mut().zip(b0.iter()).zip(b1.iter()) {
                    *o = P::Channel::from_f32(r0 * (1.0 - fy) + r1 * fy);
                }
            },
        );
    }
    Ok(())
}

/// Allocating [`resize_bilinear_into`] to `width x height`.
///
/// # Errors
/// [`ImagingError::ZeroSize`](crate::ImagingError::ZeroSize) if a side is 0.
pub fn resize_bilinear<P: Pixel>(
    src: ImageRef<'_, P>,
    width: usize,
    height: usize,
) -> Result<Image<P>>
where
    P::Channel: Channel,
{
    let mut dst = Image::new(width, height)?;
    resize_bilinear_into(src, dst.as_mut())?;
    Ok(dst)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Rect;

    #[test]
    fn fixed_point_is_within_one_level_of_float_definition() {
        let big = Image::<u8>::from_fn(40, 30, |x, y| ((x * 37 + y * 91) % 256) as u8).unwrap();
        let v = big.view(Rect::new(3, 2, 29, 17)).unwrap();
        let vf = v.map(|p| p as f32);
        for &(dw, dh) in &[(1, 1), (13, 40), (58, 34), (7, 3), (29, 17)] {
            let a = resize_bilinear(v, dw, dh).unwrap();
            let b = resize_bilinear(vf.as_ref(), dw, dh).unwrap();
            for (p, q) in a.as_slice().iter().zip(b.as_slice()) {
                assert!((*p as f32 - q).abs() <= 1.0, "{dw}x{dh}: {p} vs {q}");
            }
        }
        // Same size is the identity.
        assert_eq!(resize_bilinear(v, 29, 17).unwrap(), v.to_image());
    }

    #[test]
    fn hand_derived_upscale_and_downscale() {
        // 4 -> 2: positions 0.5 and 2.5: means of pairs.
        let s = Image::<u8>::from_vec(4, 1, vec![0, 10, 20, 30]).unwrap();
        assert_eq!(resize_bilinear(s.as_ref(), 2, 1).unwrap().row(0), &[5, 25]);
        let rgb = Image::<[f32; 2]>::from_vec(2, 1, vec![[0.0, 4.0], [8.0, 0.0]]).unwrap();
        let r = resize_bilinear(rgb.as_ref(), 4, 1).unwrap();
        assert_eq!(r.row(0), &[[0.0, 4.0], [2.0, 3.0], [6.0, 1.0], [8.0, 0.0]]);
    }
}
