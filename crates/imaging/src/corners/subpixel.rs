//! Sub-pixel corner refinement with `cv2.cornerSubPix` semantics.
//!
//! Förstner's gradient-orthogonality condition: at the true corner `q`, every
//! image gradient `g(p)` near it is orthogonal to `p - q` (on an edge the
//! gradient is perpendicular to the edge through `q`; in flat areas it is 0).
//! Minimising `sum_p w(p) (g(p) . (p - q))^2` over `q` gives the 2x2 system
//! `(sum w g g^T) q = sum w g g^T p`, solved repeatedly around the updated
//! estimate, with Gaussian weights `w` over the window.

use crate::error::{ImagingError, Result};
use crate::filter::separable::dispatch_avx2;
use crate::geometry::Point2;
use crate::image::ImageRef;
use rayon::prelude::*;

/// Parameters of [`corner_sub_pix`] (`winSize`, `zeroZone`, `criteria`).
///
/// Defaults are those of OpenCV's corner tutorials: window half-size 5x5
/// (an 11x11 window), no zero zone, at most 40 iterations or a step below
/// 0.001 px.
///
/// # Example
/// ```
/// use imaging::corners::SubPixParams;
/// let p = SubPixParams::new(3, 3).with_criteria(30, 0.01);
/// assert_eq!((p.half_win, p.max_iter), ((3, 3), 30));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct SubPixParams {
    /// Window half-size `(x, y)`: the window is `(2 hx + 1) x (2 hy + 1)`.
    pub half_win: (usize, usize),
    /// Half-size of the central dead zone excluded from the sums, `None` for none.
    pub zero_zone: Option<(usize, usize)>,
    /// Maximum iterations (clamped to 1..=100 as OpenCV).
    pub max_iter: usize,
    /// Stop when the update is shorter than this (0 = only `max_iter`).
    pub epsilon: f64,
}

impl Default for SubPixParams {
    fn default() -> Self {
        SubPixParams {
            half_win: (5, 5),
            zero_zone: None,
            max_iter: 40,
            epsilon: 0.001,
        }
    }
}

impl SubPixParams {
    /// Window half-size `(hx, hy)` with the default criteria.
    pub fn new(hx: usize, hy: usize) -> Self {
        SubPixParams {
            half_win: (hx, hy),
            ..Default::default()
        }
    }
    /// Replaces the stop criteria.
    pub fn with_criteria(mut self, max_iter: usize, epsilon: f64) -> Self {
        self.max_iter = max_iter;
        self.epsilon = epsilon;
        self
    }
    /// Sets the dead zone half-size.
    pub fn with_zero_zone(mut self, zx: usize, zy: usize) -> Self {
        self.zero_zone = Some((zx, zy));
        self
    }
}

/// Per-task buffers: the resampled patch and per-column partial sums.
struct Scratch {
    patch: Vec<f32>,
    acc: Vec<f32>,
}

/// Bilinear resampling of the patch whose top-left tap is `(x0, y0)` (all
/// taps inside the image), weights `a`, `b` along x, y; `buf` holds
/// `pw x ph` values with `pw = 2 hx + 3` set by the caller.
#[inline(always)]
fn fill_patch_impl(
    src: ImageRef<'_, u8>,
    x0: usize,
    y0: usize,
    a: f32,
    b: f32,
    pw: usize,
    buf: &mut [f32],
) {
    let (w00, w01, w10, w11) = ((1.0 - a) * (1.0 - b), a * (1.0 - b), (1.0 - a) * b, a * b);
    for (i, out) in buf.chunks_exact_mut(pw).enumerate() {
        let r0 = &src.row(y0 + i)[x0..x0 + pw + 1];
        let r1 = &src.row(y0 + i + 1)[x0..x0 + pw + 1];
        for (j, o) in out.iter_mut().enumerate() {
            *o = w00 * r0[j] as f32
                + w01 * r0[j + 1] as f32
                + w10 * r1[j] as f32
                + w11 * r1[j + 1] as f32;
        }
    }
}
dispatch_avx2!(fn fill_patch(src: ImageRef<'_, u8>, x0: usize, y0: usize, a: f32, b: f32, pw: usize, buf: &mut [f32]) => fill_patch_impl);

/// Per-column sums over the window of `w g g^T` and `w g g^T p` (5 arrays
/// of `ww` in `acc`), gradients by central differences on the patch.
#[inline(always)]
fn column_sums_impl(buf: &[f32], mask: &[f32], pxs: &[f32], hy: usize, acc: &mut [f32]) {
    let n = pxs.len();
    let (pw, wh) = (n + 2, mask.len() / n);
    acc.fill(0.0);
    let (sa, rest) = acc.split_at_mut(n);
    let (sb, rest) = rest.split_at_mut(n);
    let (sc, rest) = rest.split_at_mut(n);
    let (s1, s2) = rest.split_at_mut(n);
    for i in 0..wh {
        let py = i as f32 - hy as f32;
        let up = &buf[i * pw + 1..i * pw + 1 + n];
        let mid = &buf[(i + 1) * pw..(i + 1) * pw + n + 2];
        let dn = &buf[(i + 2) * pw + 1..(i + 2) * pw + 1 + n];
        let m = &mask[i * n..(i + 1) * n];
        for j in 0..n {
            let tgx = mid[j + 2] - mid[j];
            let tgy = dn[j] - up[j];
            let (gxx, gxy, gyy) = (tgx * tgx * m[j], tgx * tgy * m[j], tgy * tgy * m[j]);
            sa[j] += gxx;
            sb[j] += gxy;
            sc[j] += gyy;
            s1[j] += gxx * pxs[j] + gxy * py;
            s2[j] += gxy * pxs[j] + gyy * py;
        }
    }
}
dispatch_avx2!(fn column_sums(buf: &[f32], mask: &[f32], pxs: &[f32], hy: usize, acc: &mut [f32]) => column_sums_impl);

/// Bilinear sample with replicated borders (as `getRectSubPix`).
#[inline]
fn sample(src: ImageRef<'_, u8>, x0: isize, y0: isize, a: f32, b: f32) -> f32 {
    let (w, h) = (src.width() as isize, src.height() as isize);
    let cx = |x: isize| x.clamp(0, w - 1) as usize;
    let cy = |y: isize| y.clamp(0, h - 1) as usize;
    let (r0, r1) = (src.row(cy(y0)), src.row(cy(y0 + 1)));
    let (x0c, x1c) = (cx(x0), cx(x0 + 1));
    let top = r0[x0c] as f32 * (1.0 - a) + r0[x1c] as f32 * a;
    let bot = r1[x0c] as f32 * (1.0 - a) + r1[x1c] as f32 * a;
    top * (1.0 - b) + bot * b
}

/// Refines corner positions in place, as `cv2.cornerSubPix(src, corners,
/// winSize=half_win, zeroZone, criteria)`: each point iterates
/// `q <- (sum w g g^T)^-1 sum w g g^T p` over the window centred on the
/// current estimate (image resampled bilinearly with replicated borders,
/// gradients by central differences, weights `exp(-(dx/hx)^2 - (dy/hy)^2)`,
/// zero in the dead zone), stopping after `max_iter` steps, a step shorter
/// than `epsilon` or a singular system, or before a step that would leave
/// the image (the last estimate inside is kept); a point that ends
/// more than the half-window away from its start is left unchanged.
/// Points are independent and refined in parallel.
///
/// # Errors
/// [`ImagingError::InvalidParameter`] for a zero half-window, or a window
/// too large for the image (OpenCV requires `2 h + 5` to fit).
pub fn corner_sub_pix(
    src: ImageRef<'_, u8>,
    corners: &mut [Point2],
    params: &SubPixParams,
) -> Result<()> {
    let (hx, hy) = params.half_win;
    if hx == 0 || hy == 0 {
        return Err(ImagingError::param("half_win", "must be >= 1"));
    }
    if 2 * hx + 5 > src.width() || 2 * hy + 5 > src.height() {
        return Err(ImagingError::param(
            "half_win",
            "window (2 h + 5) must fit in the image",
        ));
    }
    let (ww, wh) = (2 * hx + 1, 2 * hy + 1);
    let mut mask = vec![0f32; ww * wh];
    for i in 0..wh {
        let y = (i as f32 - hy as f32) / hy as f32;
        let vy = (-y * y).exp();
        for j in 0..ww {
            let x = (j as f32 - hx as f32) / hx as f32;
            mask[i * ww + j] = vy * (-x * x).exp();
        }
    }
    if let Some((zx, zy)) = params.zero_zone
        && 2 * zx + 1 < ww
        && 2 * zy + 1 < wh
    {
        for i in hy - zy..=hy + zy {
            for j in hx - zx..=hx + zx {
                mask[i * ww + j] = 0.0;
            }
        }
    }
    let max_iter = params.max_iter.clamp(1, 100);
    let eps2 = params.epsilon.max(0.0).powi(2);
    let (pw, ph) = (ww + 2, wh + 2);
    let pxs: Vec<f32> = (0..ww).map(|j| j as f32 - hx as f32).collect();
    let (sw, sh) = (src.width() as isize, src.height() as isize);
    let refine = |s: &mut Scratch, c: &mut Point2| {
        let start = *c;
        let mut ci = start;
        for _ in 0..max_iter {
            // getRectSubPix(src, (pw, ph), ci): patch(j, i) = I(ci - (hx+1, hy+1) + (j, i)).
            let ox = ci.x - (hx + 1) as f32;
            let oy = ci.y - (hy + 1) as f32;
            let (fx, fy) = (ox.floor(), oy.floor());
            let (a, b) = (ox - fx, oy - fy);
            let (ix, iy) = (fx as isize, fy as isize);
            let buf = &mut s.patch;
            if ix >= 0 && iy >= 0 && ix + (pw as isize) < sw && iy + (ph as isize) < sh {
                fill_patch(src, ix as usize, iy as usize, a, b, pw, buf);
            } else {
                for i in 0..ph {
                    for j in 0..pw {
                        buf[i * pw + j] = sample(src, ix + j as isize, iy + i as isize, a, b);
                    }
                }
            }
            // Per-column partial sums (vectorisable), reduced once in f64.
            let acc = &mut s.acc;
            column_sums(buf, &mask, &pxs, hy, acc);
            let n = ww;
            let (sa, rest) = acc.split_at(n);
            let (sb, rest) = rest.split_at(n);
            let (sc, rest) = rest.split_at(n);
            let (s1, s2) = rest.split_at(n);
            let sum = |v: &[f32]| v.iter().map(|&x| x as f64).sum::<f64>();
            let (ga, gb, gc, b1, b2) = (sum(sa), sum(sb), sum(sc), sum(s1), sum(s2));
            let det = ga * gc - gb * gb;
            if det.abs() <= f64::EPSILON * f64::EPSILON {
                break;
            }
            let s = 1.0 / det;
            let nx = (ci.x as f64 + gc * s * b1 - gb * s * b2) as f32;
            let ny = (ci.y as f64 - gb * s * b1 + ga * s * b2) as f32;
            let err = ((nx - ci.x) as f64).powi(2) + ((ny - ci.y) as f64).powi(2);
            // OpenCV 5 keeps the last estimate inside the image.
            if nx < 0.0 || nx >= src.width() as f32 || ny < 0.0 || ny >= src.height() as f32 {
                break;
            }
            ci = Point2::new(nx, ny);
            if err <= eps2 {
                break;
            }
        }
        if (ci.x - start.x).abs() > hx as f32 || (ci.y - start.y).abs() > hy as f32 {
            ci = start;
        }
        *c = ci;
    };
    let init = || Scratch {
        patch: vec![0f32; pw * ph],
        acc: vec![0f32; 5 * ww],
    };
    if corners.len() >= 16 && rayon::current_num_threads() > 1 {
        corners
            .par_iter_mut()
            .with_min_len(4)
            .for_each_init(init, |s, c| refine(s, c));
    } else {
        let mut s = init();
        for c in corners.iter_mut() {
            refine(&mut s, c);
        }
    }
    Ok(())
}
