//! Felzenszwalb-Huttenlocher graph-based segmentation (IJCV 2004,
//! "Efficient Graph-Based Image Segmentation").

use super::graph::{UnionFind, edge_ends, edge_key, edge_weight, radix_sort_high32};
use super::regions::Segmentation;
use crate::border::Border;
use crate::error::{ImagingError, Result};
use crate::filter::{GaussianParams, gaussian_blur_f32_into};
use crate::image::{Image, ImageRef};
use crate::pixel::{Rgb8, RgbF32};

/// Parameters of [`felzenszwalb`], named as in the paper.
///
/// Defaults are the reference program's example call `segment 0.5 500 20`
/// with the paper's recommended `sigma = 0.8` (section 5): `sigma = 0.8`,
/// `k = 500`, `min_size = 20`, replicated border (the reference code clamps
/// indices). `skimage.segmentation.felzenszwalb(img, scale=k, sigma,
/// min_size)` uses the same scale of `k` on 8-bit data (it divides `scale`
/// by 255 on a `[0, 1]` image) and a reflect border ([`Border::Reflect`]).
///
/// # Example
/// ```
/// use imaging::segmentation::FelzenszwalbParams;
/// let p = FelzenszwalbParams::new(0.8, 300.0, 50);
/// assert_eq!((p.k, p.min_size), (300.0, 50));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct FelzenszwalbParams {
    /// Standard deviation of the Gaussian pre-smoothing of each channel, in
    /// pixels; `0` disables smoothing.
    pub sigma: f64,
    /// Scale of the threshold function `tau(C) = k / |C|`, in units of RGB
    /// distance (0..255 per channel): larger `k` gives larger regions.
    pub k: f32,
    /// Minimum region size enforced by the post-processing merge.
    pub min_size: usize,
    /// Border rule of the smoothing.
    pub border: Border,
}

impl Default for FelzenszwalbParams {
    /// `sigma 0.8, k 500, min_size 20`, [`Border::Replicate`].
    fn default() -> Self {
        Self::new(0.8, 500.0, 20)
    }
}

impl FelzenszwalbParams {
    /// Parameters `(sigma, k, min_size)` with a replicated border.
    pub fn new(sigma: f64, k: f32, min_size: usize) -> Self {
        FelzenszwalbParams {
            sigma,
            k,
            min_size,
            border: Border::Replicate,
        }
    }
    /// Sets the border rule of the smoothing.
    pub fn with_border(mut self, border: Border) -> Self {
        self.border = border;
        self
    }

    fn check(&self) -> Result<()> {
        if !(self.sigma.is_finite() && self.sigma >= 0.0) {
            return Err(ImagingError::param("sigma", "must be finite and >= 0"));
        }
        if !(self.k.is_finite() && self.k >= 0.0) {
            return Err(ImagingError::param("k", "must be finite and >= 0"));
        }
        Ok(())
    }
}

/// Pixel offsets of the four forward edge directions of the 8-connected
/// grid: right, down, down-right, up-right (the reference code's order).
fn offsets(w: usize) -> [isize; 4] {
    let w = w as isize;
    [1, w, w + 1, 1 - w]
}

#[inline]
fn dist(a: RgbF32, b: RgbF32) -> f32 {
    let d0 = a[0] - b[0];
    let d1 = a[1] - b[1];
    let d2 = a[2] - b[2];
    (d0 * d0 + d1 * d1 + d2 * d2).sqrt()
}

/// Reusable scratch of the segmenters (smoothed image, edge buffers,
/// union-find arrays, label map), so repeated frames of one size do not
/// allocate.
///
/// # Example
/// ```
/// use imaging::{Image, segmentation::{FelzenszwalbParams, Segmentation, Segmenter}};
/// let img = Image::<[u8; 3]>::from_fn(8, 6, |x, _| if x < 4 { [0, 0, 0] } else { [200, 50, 50] })?;
/// let mut seg = Segmentation::placeholder();
/// let mut s = Segmenter::new();
/// s.felzenszwalb_into(img.as_ref(), &FelzenszwalbParams::new(0.0, 10.0, 1), &mut seg)?;
/// assert_eq!(seg.len(), 2);
/// assert_eq!(seg.regions[1].bbox.x, 4);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
#[derive(Debug)]
pub struct Segmenter {
    pub(crate) float: Image<RgbF32>,
    pub(crate) smooth: Image<RgbF32>,
    pub(crate) edges: Vec<u64>,
    pub(crate) tmp: Vec<u64>,
    pub(crate) uf: UnionFind,
    pub(crate) thresh: Vec<f32>,
    pub(crate) map: Vec<u32>,
    row_w: Vec<f32>,
    /// Mean shift: the image in the range colour space, the converged
    /// colours and positions.
    pub(crate) ms_space: Image<Rgb8>,
    pub(crate) ms_modes: Image<Rgb8>,
    pub(crate) ms_pos: Vec<[i32; 2]>,
}

impl Default for Segmenter {
    fn default() -> Self {
        Self::new()
    }
}

impl Segmenter {
    /// Empty scratch; buffers grow on first use.
    pub fn new() -> Self {
        let one = Image::filled(1, 1, [0.0; 3]).expect("1x1");
        let one8 = Image::filled(1, 1, [0; 3]).expect("1x1");
        Segmenter {
            ms_space: one8.clone(),
            ms_modes: one8,
            ms_pos: Vec::new(),
            float: one.clone(),
            smooth: one,
            edges: Vec::new(),
            tmp: Vec::new(),
            uf: UnionFind::default(),
            thresh: Vec::new(),
            map: Vec::new(),
            row_w: Vec::new(),
        }
    }

    /// Felzenszwalb-Huttenlocher segmentation of `src` into `out`.
    ///
    /// 1. Smooth each channel with a Gaussian of `sigma` (f32,
    ///    [`gaussian_blur_f32_into`]).
    /// 2. Graph: the 8-connected grid, edge weight = Euclidean RGB distance of
    ///    the smoothed pixels.
    /// 3. Sort edges by weight (exact radix sort on the `f32` bits; ties in
    ///    raster order of the first pixel, then right, down, down-right,
    ///    up-right).
    /// 4. Kruskal-style merge: components `C1 != C2` joined by edge `w` merge
    ///    iff `w <= Int(C) + k / |C|` for both, where `Int(C)` is the largest
    ///    MST edge inside `C` (= the weight of the edge that last grew it).
    /// 5. Post-step: in the same edge order, merge the two components of an
    ///    edge if either is smaller than `min_size`.
    ///
    /// Labels are compact in raster order; region mean colours are of `src`.
    /// Near-linear: O(n) sort and O(n alpha(n)) union-find.
    ///
    /// # Errors
    /// [`ImagingError::InvalidParameter`] for a negative or non-finite `sigma`
    /// or `k`, or an image of `2^30` pixels or more.
    pub fn felzenszwalb_into(
        &mut self,
        src: ImageRef<'_, Rgb8>,
        params: &FelzenszwalbParams,
        out: &mut Segmentation,
    ) -> Result<()> {
        params.check()?;
        let (w, h) = src.dims();
        let n = w * h;
        if n >= 1 << 30 {
            return Err(ImagingError::param("src", "at most 2^30 - 1 pixels"));
        }
        self.float.ensure_size(w, h)?;
        for y in 0..h {
            for (d, s) in self.float.row_mut(y).iter_mut().zip(src.row(y)) {
                *d = s.map(f32::from);
            }
        }
        self.smooth.ensure_size(w, h)?;
        if params.sigma > 0.0 {
            let g = GaussianParams::new(params.sigma).with_border(params.border);
            gaussian_blur_f32_into(self.float.as_ref(), self.smooth.as_mut(), &g)?;
        } else {
            self.smooth
                .as_mut_slice()
                .copy_from_slice(self.float.as_slice());
        }
        self.build_edges(w, h);
        radix_sort_high32(&mut self.edges, &mut self.tmp);
        self.merge(n, w, params.k, params.min_size);
        out.set_from_union_find(&mut self.uf, &mut self.map, src)
    }

    /// Allocating form of [`Segmenter::felzenszwalb_into`].
    ///
    /// # Errors
    /// As [`Segmenter::felzenszwalb_into`].
    pub fn felzenszwalb(
        &mut self,
        src: ImageRef<'_, Rgb8>,
        params: &FelzenszwalbParams,
    ) -> Result<Segmentation> {
        let mut out = Segmentation::placeholder();
        self.felzenszwalb_into(src, params, &mut out)?;
        Ok(out)
    }

    /// Edge keys of the 8-connected grid of `self.smooth`, generated pixel by
    /// pixel in raster order (directions ascending), so the stable radix sort
    /// equals a full sort of the keys.
    #[allow(clippy::needless_range_loop)] // `x` indexes four weight rows and names the pixel
    pub(crate) fn build_edges(&mut self, w: usize, h: usize) {
        let img = &self.smooth;
        let count = (w - 1) * h + w * (h - 1) + 2 * (w - 1) * (h - 1);
        self.edges.clear();
        self.edges.reserve(count);
        self.row_w.clear();
        self.row_w.resize(4 * w, 0.0);
        let (wr, rest) = self.row_w.split_at_mut(w);
        let (wd, rest) = rest.split_at_mut(w);
        let (wdr, wur) = rest.split_at_mut(w);
        for y in 0..h {
            let cur = img.row(y);
            for (o, p) in wr.iter_mut().zip(cur.windows(2)) {
                *o = dist(p[0], p[1]);
            }
            if y + 1 < h {
                let nxt = img.row(y + 1);
                for ((o, a), b) in wd.iter_mut().zip(cur).zip(nxt) {
                    *o = dist(*a, *b);
                }
                for ((o, a), b) in wdr.iter_mut().zip(cur).zip(&nxt[1..]) {
                    *o = dist(*a, *b);
                }
            }
            if y > 0 {
                let prv = img.row(y - 1);
                for ((o, a), b) in wur.iter_mut().zip(cur).zip(&prv[1..]) {
                    *o = dist(*a, *b);
                }
            }
            let base = y * w;
            let e = &mut self.edges;
            match (y > 0, y + 1 < h) {
                (true, true) => {
                    for x in 0..w - 1 {
                        let i = base + x;
                        e.push(edge_key(wr[x], i, 0));
                        e.push(edge_key(wd[x], i, 1));
                        e.push(edge_key(wdr[x], i, 2));
                        e.push(edge_key(wur[x], i, 3));
                    }
                }
                (false, true) => {
                    for x in 0..w - 1 {
                        let i = base + x;
                        e.push(edge_key(wr[x], i, 0));
                        e.push(edge_key(wd[x], i, 1));
                        e.push(edge_key(wdr[x], i, 2));
                    }
                }
                (true, false) => {
                    for x in 0..w - 1 {
                        let i = base + x;
                        e.push(edge_key(wr[x], i, 0));
                        e.push(edge_key(wur[x], i, 3));
                    }
                }
                (false, false) => {
                    for x in 0..w - 1 {
                        e.push(edge_key(wr[x], base + x, 0));
                    }
                }
            }
            if y + 1 < h {
                e.push(edge_key(wd[w - 1], base + w - 1, 1));
            }
        }
        debug_assert_eq!(self.edges.len(), count);
    }

    /// Steps 4 and 5 on the sorted `self.edges`. Edges whose ends are
    /// already in one component during step 4 stay so, and are no-ops in
    /// step 5; only the others are kept (in order, in `self.tmp`) for it.
    fn merge(&mut self, n: usize, w: usize, k: f32, min_size: usize) {
        let off = offsets(w);
        let uf = &mut self.uf;
        uf.reset(n);
        self.thresh.clear();
        self.thresh.resize(n, k);
        let th = &mut self.thresh;
        let rest = &mut self.tmp;
        rest.clear();
        for &e in &self.edges {
            let (i, d) = edge_ends(e);
            let j = (i as isize + off[d]) as u32;
            let a = uf.find(i as u32);
            let b = uf.find(j);
            if a == b {
                continue;
            }
            let wt = edge_weight(e);
            if wt <= th[a as usize] && wt <= th[b as usize] {
                let r = uf.union(a, b);
                th[r as usize] = wt + k / uf.size(r) as f32;
            } else {
                rest.push(e);
            }
        }
        let min = min_size.min(u32::MAX as usize) as u32;
        if min > 1 {
            for &e in rest.iter() {
                let (i, d) = edge_ends(e);
                let j = (i as isize + off[d]) as u32;
                let a = uf.find(i as u32);
                let b = uf.find(j);
                if a != b && (uf.size(a) < min || uf.size(b) < min) {
                    uf.union(a, b);
                }
            }
        }
    }
}

/// Felzenszwalb-Huttenlocher segmentation with fresh scratch; see
/// [`Segmenter::felzenszwalb_into`] (use a [`Segmenter`] for video).
///
/// # Errors
/// As [`Segmenter::felzenszwalb_into`].
///
/// # Example
/// ```
/// use imaging::{Image, segmentation::{felzenszwalb, FelzenszwalbParams}};
/// let img = Image::<[u8; 3]>::from_fn(20, 10, |x, _| if x < 10 { [20, 20, 20] } else { [220, 220, 20] })?;
/// let seg = felzenszwalb(img.as_ref(), &FelzenszwalbParams::default())?;
/// assert_eq!(seg.len(), 2);
/// assert_eq!(seg.regions[0].size, 100);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn felzenszwalb(src: ImageRef<'_, Rgb8>, params: &FelzenszwalbParams) -> Result<Segmentation> {
    Segmenter::new().felzenszwalb(src, params)
}

/// Plain reference: the reference program's structure (edge list of
/// structs, full sort, recursive-compression union-find with rank), same
/// smoothing. Labels equal [`felzenszwalb`]'s exactly.
#[cfg(any(test, feature = "reference"))]
pub mod reference {
    use super::*;

    fn find(p: &mut [usize], x: usize) -> usize {
        let mut r = x;
        while p[r] != r {
            r = p[r];
        }
        let mut y = x;
        while p[y] != r {
            let nx = p[y];
            p[y] = r;
            y = nx;
        }
        r
    }

    /// Reference segmentation; returns the compact raster-order label image.
    pub fn felzenszwalb_ref(
        src: ImageRef<'_, Rgb8>,
        params: &FelzenszwalbParams,
    ) -> Result<Image<u32>> {
        params.check()?;
        let (w, h) = src.dims();
        let f = src.map(|p| p.map(f32::from));
        let s = if params.sigma > 0.0 {
            crate::filter::gaussian_blur_f32(
                f.as_ref(),
                &GaussianParams::new(params.sigma).with_border(params.border),
            )?
        } else {
            f
        };
        // (weight, a, b, tie-break key) per edge, sorted by (weight, pixel, dir).
        let mut edges: Vec<(f32, usize, usize, usize)> = Vec::new();
        let dirs: [(isize, isize); 4] = [(1, 0), (0, 1), (1, 1), (1, -1)];
        for y in 0..h {
            for x in 0..w {
                for (d, &(dx, dy)) in dirs.iter().enumerate() {
                    let (xx, yy) = (x as isize + dx, y as isize + dy);
                    if xx < w as isize && yy >= 0 && yy < h as isize {
                        let (xx, yy) = (xx as usize, yy as usize);
                        let wt = dist(s.get(x, y), s.get(xx, yy));
                        edges.push((wt, y * w + x, yy * w + xx, (y * w + x) * 4 + d));
                    }
                }
            }
        }
        edges.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.3.cmp(&b.3)));
        let n = w * h;
        let mut p: Vec<usize> = (0..n).collect();
        let mut size = vec![1usize; n];
        let mut rank = vec![0u8; n];
        let mut th = vec![params.k; n];
        let join = |p: &mut [usize], size: &mut [usize], rank: &mut [u8], a: usize, b: usize| {
            if rank[a] > rank[b] {
                p[b] = a;
                size[a] += size[b];
                a
            } else {
                p[a] = b;
                size[b] += size[a];
                if rank[a] == rank[b] {
                    rank[b] += 1;
                }
                b
            }
        };
        for &(wt, i, j, _) in &edges {
            let a = find(&mut p, i);
            let b = find(&mut p, j);
            if a != b && wt <= th[a] && wt <= th[b] {
                let r = join(&mut p, &mut size, &mut rank, a, b);
                th[r] = wt + params.k / size[r] as f32;
            }
        }
        for &(_, i, j, _) in &edges {
            let a = find(&mut p, i);
            let b = find(&mut p, j);
            if a != b && (size[a] < params.min_size || size[b] < params.min_size) {
                join(&mut p, &mut size, &mut rank, a, b);
            }
        }
        let mut map = std::collections::HashMap::new();
        let mut out = Image::<u32>::new(w, h)?;
        for i in 0..n {
            let r = find(&mut p, i);
            let next = map.len() as u32;
            out.as_mut_slice()[i] = *map.entry(r).or_insert(next);
        }
        Ok(out)
    }
}
