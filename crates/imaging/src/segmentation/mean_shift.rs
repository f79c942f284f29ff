//! Mean-shift filtering and segmentation (Comaniciu & Meer, "Mean Shift: A
//! Robust Approach Toward Feature Space Analysis", PAMI 2002), the
//! alternative segmenter the thesis names as future work (5.1).

use rayon::prelude::*;

use super::felzenszwalb::Segmenter;
use super::graph::{edge_ends, edge_weight, radix_sort_high32};
use super::regions::Segmentation;
use crate::color::rgb8_to_luv8_into;
use crate::error::{ImagingError, Result};
use crate::image::{Image, ImageMut, ImageRef};
use crate::pixel::Rgb8;

/// Colour space in which range distances are measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MeanShiftColor {
    /// The 8-bit channels as given (what `cv2.pyrMeanShiftFiltering` does).
    Rgb,
    /// 8-bit L*u*v* in OpenCV's scaling ([`crate::color::rgb8_to_luv8`]),
    /// the perceptually uniform space Comaniciu & Meer recommend; the range
    /// radius is then in those scaled units.
    #[default]
    Luv,
}

/// Parameters of mean-shift filtering / segmentation.
///
/// Defaults: OpenCV's `pyrMeanShiftFiltering` termination `(MAX_ITER + EPS,
/// 5, 1)` and the radii `sp = 7`, `sr = 6.5` plus `min_size = 20` of
/// Comaniciu & Meer's segmentation examples (`(hs, hr, M) = (7, 6.5, 20)`),
/// in L*u*v*.
///
/// # Example
/// ```
/// use imaging::segmentation::{MeanShiftColor, MeanShiftParams};
/// let p = MeanShiftParams::new(10, 20.0).with_color(MeanShiftColor::Rgb).with_min_size(50);
/// assert_eq!((p.spatial_radius, p.min_size), (10, 50));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct MeanShiftParams {
    /// Spatial bandwidth `hs`: half-size of the square window (OpenCV `sp`).
    pub spatial_radius: usize,
    /// Range bandwidth `hr`: radius of the colour ball (OpenCV `sr`).
    pub color_radius: f32,
    /// Maximum mean-shift iterations per pixel, 1..=100 (OpenCV clamps to this).
    pub max_iter: usize,
    /// Stop when `|dx| + |dy| + |dc|^2 <= round(epsilon^2)` (OpenCV's test).
    pub epsilon: f64,
    /// Colour space of the range domain (segmentation only; filtering works
    /// on the channels it is given).
    pub color: MeanShiftColor,
    /// Regions smaller than this are merged into a neighbour (segmentation only).
    pub min_size: usize,
}

impl Default for MeanShiftParams {
    /// `hs 7, hr 6.5, 5 iterations, epsilon 1, L*u*v*, min_size 20`.
    fn default() -> Self {
        Self::new(7, 6.5)
    }
}

impl MeanShiftParams {
    /// Bandwidths `(hs, hr)` with the other defaults.
    pub fn new(spatial_radius: usize, color_radius: f32) -> Self {
        MeanShiftParams {
            spatial_radius,
            color_radius,
            max_iter: 5,
            epsilon: 1.0,
            color: MeanShiftColor::Luv,
            min_size: 20,
        }
    }
    /// Sets the iteration cap.
    pub fn with_max_iter(mut self, max_iter: usize) -> Self {
        self.max_iter = max_iter;
        self
    }
    /// Sets the convergence epsilon.
    pub fn with_epsilon(mut self, epsilon: f64) -> Self {
        self.epsilon = epsilon;
        self
    }
    /// Sets the colour space.
    pub fn with_color(mut self, color: MeanShiftColor) -> Self {
        self.color = color;
        self
    }
    /// Sets the minimum region size.
    pub fn with_min_size(mut self, min_size: usize) -> Self {
        self.min_size = min_size;
        self
    }

    fn check(&self) -> Result<()> {
        if !(self.color_radius.is_finite() && self.color_radius > 0.0) {
            return Err(ImagingError::param(
                "color_radius",
                "must be finite and > 0",
            ));
        }
        if !(1..=100).contains(&self.max_iter) {
            return Err(ImagingError::param("max_iter", "must be in 1..=100"));
        }
        if !(self.epsilon.is_finite() && self.epsilon >= 0.0) {
            return Err(ImagingError::param("epsilon", "must be finite and >= 0"));
        }
        if self.spatial_radius > 1 << 15 {
            return Err(ImagingError::param("spatial_radius", "at most 32768"));
        }
        Ok(())
    }
}

/// Integer constants of the OpenCV kernel.
#[derive(Clone, Copy)]
struct Kernel {
    sp: i32,
    isr2: i32,
    eps: i32,
    max_iter: usize,
}

impl Kernel {
    fn new(p: &MeanShiftParams) -> Self {
        let sr = p.color_radius as f64;
        Kernel {
            sp: p.spatial_radius as i32,
            isr2: (sr * sr).round_ties_even() as i32,
            eps: (p.epsilon * p.epsilon).round_ties_even() as i32,
            max_iter: p.max_iter,
        }
    }
}

#[inline]
fn round_div(s: i32, icount: f64) -> i32 {
    (s as f64 * icount).round_ties_even() as i32
}

/// Mode seeking from pixel `(x, y)`: returns the converged colour and position.
#[inline]
fn seek(src: ImageRef<'_, Rgb8>, x: usize, y: usize, k: Kernel) -> (Rgb8, [i32; 2]) {
    let (w, h) = (src.width() as i32, src.height() as i32);
    let (mut x0, mut y0) = (x as i32, y as i32);
    let c = src.row(y)[x];
    let (mut c0, mut c1, mut c2) = (c[0] as i32, c[1] as i32, c[2] as i32);
    for _ in 0..k.max_iter {
        let minx = (x0 - k.sp).max(0);
        let miny = (y0 - k.sp).max(0);
        let maxx = (x0 + k.sp).min(w - 1);
        let maxy = (y0 + k.sp).min(h - 1);
        let (mut s0, mut s1, mut s2, mut sx, mut sy, mut count) =
            (0i32, 0i32, 0i32, 0i32, 0i32, 0i32);
        for yy in miny..=maxy {
            let row = &src.row(yy as usize)[minx as usize..=maxx as usize];
            let (mut r0, mut r1, mut r2, mut rx, mut rc) = (0i32, 0i32, 0i32, 0i32, 0i32);
            for (dx, t) in row.iter().enumerate() {
                let (t0, t1, t2) = (t[0] as i32, t[1] as i32, t[2] as i32);
                let d = (t0 - c0) * (t0 - c0) + (t1 - c1) * (t1 - c1) + (t2 - c2) * (t2 - c2);
                let m = -((d <= k.isr2) as i32);
                r0 += t0 & m;
                r1 += t1 & m;
                r2 += t2 & m;
                rx += dx as i32 & m;
                rc -= m;
            }
            s0 += r0;
            s1 += r1;
            s2 += r2;
            sx += rx + minx * rc;
            sy += yy * rc;
            count += rc;
        }
        if count == 0 {
            break;
        }
        let ic = 1.0 / count as f64;
        let x1 = round_div(sx, ic);
        let y1 = round_div(sy, ic);
        let (n0, n1, n2) = (round_div(s0, ic), round_div(s1, ic), round_div(s2, ic));
        let dc = (n0 - c0) * (n0 - c0) + (n1 - c1) * (n1 - c1) + (n2 - c2) * (n2 - c2);
        let stop = (x0 == x1 && y0 == y1) || (x1 - x0).abs() + (y1 - y0).abs() + dc <= k.eps;
        (x0, y0, c0, c1, c2) = (x1, y1, n0, n1, n2);
        if stop {
            break;
        }
    }
    ([c0 as u8, c1 as u8, c2 as u8], [x0, y0])
}

fn filter_rows(
    src: ImageRef<'_, Rgb8>,
    mut dst: ImageMut<'_, Rgb8>,
    pos: Option<&mut [[i32; 2]]>,
    k: Kernel,
) {
    let w = src.width();
    match pos {
        Some(pos) => dst
            .par_rows_mut()
            .zip(pos.par_chunks_mut(w))
            .for_each(|((y, out), prow)| {
                for (x, (o, p)) in out.iter_mut().zip(prow).enumerate() {
                    (*o, *p) = seek(src, x, y, k);
                }
            }),
        None => dst.par_rows_mut().for_each(|(y, out)| {
            for (x, o) in out.iter_mut().enumerate() {
                *o = seek(src, x, y, k).0;
            }
        }),
    }
}

/// Mean-shift filtering in the joint spatial-range domain, as
/// `cv2.pyrMeanShiftFiltering(src, sp, sr, maxLevel=0, termcrit)`: from each
/// pixel, repeatedly replace `(x, y, c)` by the mean of the pixels in the
/// square window `|x' - x| <= sp, |y' - y| <= sp` whose colour lies in the
/// ball `|c' - c|^2 <= round(sr^2)` (flat kernel in both domains; means
/// rounded half-to-even as `cvRound`), until the shift is small
/// ([`MeanShiftParams::epsilon`]) or `max_iter`; the output pixel is the
/// converged colour. Works on the three channels as given (no colour
/// conversion). Rows run in parallel; each output pixel depends only on
/// `src`, so any thread count gives identical output. Cost
/// O(n (2 sp + 1)^2 max_iter).
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `dst` differs in size,
/// [`ImagingError::InvalidParameter`] for `color_radius <= 0`, `max_iter`
/// outside 1..=100, a negative `epsilon` or `spatial_radius > 32768`.
pub fn mean_shift_filter_into(
    src: ImageRef<'_, Rgb8>,
    dst: ImageMut<'_, Rgb8>,
    params: &MeanShiftParams,
) -> Result<()> {
    dst.expect_dims(src.dims(), "mean_shift_filter destination")?;
    params.check()?;
    filter_rows(src, dst, None, Kernel::new(params));
    Ok(())
}

/// Allocating form of [`mean_shift_filter_into`].
///
/// # Errors
/// As [`mean_shift_filter_into`].
///
/// # Example
/// ```
/// use imaging::{Image, segmentation::{mean_shift_filter, MeanShiftParams}};
/// let img = Image::<[u8; 3]>::from_fn(9, 9, |x, y| [100 + ((x + y) % 3) as u8, 50, 50])?;
/// let out = mean_shift_filter(img.as_ref(), &MeanShiftParams::new(4, 10.0))?;
/// assert!(out.as_slice().iter().all(|p| p[0] == 101));
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn mean_shift_filter(src: ImageRef<'_, Rgb8>, params: &MeanShiftParams) -> Result<Image<Rgb8>> {
    let mut dst = Image::zeros_like(src);
    mean_shift_filter_into(src, dst.as_mut(), params)?;
    Ok(dst)
}

impl Segmenter {
    /// Mean-shift segmentation (Comaniciu & Meer 2002, section 4.2):
    /// 1. convert to [`MeanShiftParams::color`] space;
    /// 2. mean-shift filter ([`mean_shift_filter_into`]) keeping each
    ///    pixel's converged colour and position;
    /// 3. group 8-neighbours whose modes are closer than `hr` in range
    ///    (Euclidean) and closer than `hs` in space (Chebyshev, as the window);
    /// 4. merge regions smaller than `min_size` along neighbour edges in
    ///    increasing order of mode colour distance (as the FH post-step).
    ///
    /// Labels are compact in raster order; region mean colours are of `src`.
    ///
    /// # Errors
    /// As [`mean_shift_filter_into`]; [`ImagingError::InvalidParameter`] for
    /// an image of `2^30` pixels or more.
    pub fn mean_shift_into(
        &mut self,
        src: ImageRef<'_, Rgb8>,
        params: &MeanShiftParams,
        out: &mut Segmentation,
    ) -> Result<()> {
        params.check()?;
        let (w, h) = src.dims();
        let n = w * h;
        if n >= 1 << 30 {
            return Err(ImagingError::param("src", "at most 2^30 - 1 pixels"));
        }
        let (space, modes) = (&mut self.ms_space, &mut self.ms_modes);
        space.ensure_size(w, h)?;
        modes.ensure_size(w, h)?;
        match params.color {
            MeanShiftColor::Rgb => space.as_mut().copy_from(src)?,
            MeanShiftColor::Luv => rgb8_to_luv8_into(src, space.as_mut())?,
        }
        // Taken out while `self` is borrowed for the edges (put back below);
        // every entry is written by the filter.
        let mut pos = std::mem::take(&mut self.ms_pos);
        pos.resize(n, [0; 2]);
        filter_rows(
            space.as_ref(),
            modes.as_mut(),
            Some(&mut pos[..n]),
            Kernel::new(params),
        );
        self.smooth.ensure_size(w, h)?;
        for (d, s) in self.smooth.as_mut_slice().iter_mut().zip(modes.as_slice()) {
            *d = s.map(f32::from);
        }
        self.build_edges(w, h);
        radix_sort_high32(&mut self.edges, &mut self.tmp);
        let off = [1isize, w as isize, w as isize + 1, 1 - w as isize];
        let uf = &mut self.uf;
        uf.reset(n);
        let hs = params.spatial_radius as i32;
        for &e in &self.edges {
            let wt = edge_weight(e);
            if wt >= params.color_radius {
                break; // sorted: no later edge qualifies
            }
            let (i, d) = edge_ends(e);
            let j = (i as isize + off[d]) as usize;
            let (pi, pj) = (pos[i], pos[j]);
            if (pi[0] - pj[0]).abs().max((pi[1] - pj[1]).abs()) >= hs.max(1) {
                continue;
            }
            let (a, b) = (uf.find(i as u32), uf.find(j as u32));
            if a != b {
                uf.union(a, b);
            }
        }
        let min = params.min_size.min(u32::MAX as usize) as u32;
        if min > 1 {
            for &e in &self.edges {
                let (i, d) = edge_ends(e);
                let j = (i as isize + off[d]) as u32;
                let (a, b) = (uf.find(i as u32), uf.find(j));
                if a != b && (uf.size(a) < min || uf.size(b) < min) {
                    uf.union(a, b);
                }
            }
        }
        self.ms_pos = pos;
        out.set_from_union_find(uf, &mut self.map, src)
    }
}

/// Mean-shift segmentation with fresh scratch; see [`Segmenter::mean_shift_into`].
///
/// # Errors
/// As [`Segmenter::mean_shift_into`].
///
/// # Example
/// ```
/// use imaging::{Image, segmentation::{mean_shift_segment, MeanShiftParams}};
/// let img = Image::<[u8; 3]>::from_fn(16, 8, |x, _| if x < 8 { [30, 30, 200] } else { [200, 200, 30] })?;
/// let seg = mean_shift_segment(img.as_ref(), &MeanShiftParams::default())?;
/// assert_eq!(seg.len(), 2);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn mean_shift_segment(
    src: ImageRef<'_, Rgb8>,
    params: &MeanShiftParams,
) -> Result<Segmentation> {
    let mut out = Segmentation::placeholder();
    Segmenter::new().mean_shift_into(src, params, &mut out)?;
    Ok(out)
}

/// Plain reference of the filter: the same per-pixel procedure written
/// with `f64` means and explicit window loops, sequential.
#[cfg(any(test, feature = "reference"))]
pub mod reference {
    use super::*;

    /// Sequential, literal transcription of OpenCV's level-0 loop.
    pub fn mean_shift_filter_ref(
        src: ImageRef<'_, Rgb8>,
        params: &MeanShiftParams,
    ) -> Result<Image<Rgb8>> {
        params.check()?;
        let k = Kernel::new(params);
        let (w, h) = (src.width() as i64, src.height() as i64);
        let mut out = Image::<Rgb8>::zeros_like(src);
        for y in 0..h {
            for x in 0..w {
                let (mut x0, mut y0) = (x, y);
                let mut c = src.get(x as usize, y as usize).map(i64::from);
                for _ in 0..k.max_iter {
                    let mut s = [0i64; 3];
                    let (mut sx, mut sy, mut cnt) = (0i64, 0i64, 0i64);
                    for yy in (y0 - k.sp as i64).max(0)..=(y0 + k.sp as i64).min(h - 1) {
                        for xx in (x0 - k.sp as i64).max(0)..=(x0 + k.sp as i64).min(w - 1) {
                            let t = src.get(xx as usize, yy as usize).map(i64::from);
                            let d: i64 = (0..3).map(|i| (t[i] - c[i]).pow(2)).sum();
                            if d <= k.isr2 as i64 {
                                for i in 0..3 {
                                    s[i] += t[i];
                                }
                                sx += xx;
                                sy += yy;
                                cnt += 1;
                            }
                        }
                    }
                    if cnt == 0 {
                        break;
                    }
                    let ic = 1.0 / cnt as f64;
                    let r = |v: i64| (v as f64 * ic).round_ties_even() as i64;
                    let (x1, y1) = (r(sx), r(sy));
                    let nc = s.map(r);
                    let dc: i64 = (0..3).map(|i| (nc[i] - c[i]).pow(2)).sum();
                    let stop = (x0 == x1 && y0 == y1)
                        || (x1 - x0).abs() + (y1 - y0).abs() + dc <= k.eps as i64;
                    (x0, y0, c) = (x1, y1, nc);
                    if stop {
                        break;
                    }
                }
                out.set(x as usize, y as usize, c.map(|v| v as u8));
            }
        }
        Ok(out)
    }
}
