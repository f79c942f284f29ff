//! The output of every segmenter: a compact label image plus per-region
//! statistics and pixel lists sharing one index buffer.

use std::collections::HashMap;
use std::ops::Range;

use crate::error::Result;
use crate::geometry::{Point2, Rect};
use crate::image::{Image, ImageRef};
use crate::pixel::Rgb8;

/// One region ("spot" in the thesis) of a [`Segmentation`].
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// Pixel count (area).
    pub size: usize,
    /// Mass centre: mean of the pixel coordinates `(x, y)`.
    pub centroid: Point2,
    /// Tight bounding box of the pixels.
    pub bbox: Rect,
    /// Range of this region's pixels in [`Segmentation::pixels`].
    pub pixels: Range<usize>,
    /// Mean colour (R, G, B) of the image the segmentation was built from.
    pub mean_color: [f32; 3],
}

/// Per-region colour statistics of some image ([`Segmentation::color_stats`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ColorStats {
    /// Mean of R, G, B.
    pub mean: [f32; 3],
    /// Population variance (divided by the region size) of R, G, B.
    pub variance: [f32; 3],
}

/// A partition of an image into regions.
///
/// `labels` holds `0..regions.len()`, numbered in raster order of each
/// region's first pixel (so region 0 contains pixel (0, 0)). `pixels` holds
/// every pixel index `y * width + x` exactly once, grouped by region and in
/// raster order within a region; `regions[i].pixels` is the range of region
/// `i`. No per-region allocation: a `Segmentation` can be refilled frame
/// after frame without allocating once it has grown.
///
/// # Example
/// ```
/// use imaging::{Image, segmentation::Segmentation};
/// let labels = Image::<u32>::from_vec(3, 2, vec![7, 7, 9, 4, 7, 9])?;
/// let rgb = Image::<[u8; 3]>::filled(3, 2, [10, 20, 30])?;
/// let seg = Segmentation::from_labels(labels.as_ref(), rgb.as_ref())?;
/// assert_eq!(seg.labels.as_slice(), &[0, 0, 1, 2, 0, 1]);
/// assert_eq!(seg.region_pixels(0), &[0, 1, 4]);
/// assert_eq!(seg.regions[1].size, 2);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Segmentation {
    /// Label per pixel, `0..regions.len()`, compact, raster order of first pixel.
    pub labels: Image<u32>,
    /// One entry per region, indexed by label.
    pub regions: Vec<Region>,
    /// All pixel indices `y * width + x`, grouped by region.
    pub pixels: Vec<u32>,
    /// Per-region sums of x, y and the three channels, kept so that
    /// refilling the segmentation every frame allocates nothing.
    sums: Vec<[u64; 5]>,
}

impl Segmentation {
    /// An empty-of-regions segmentation of a 1x1 image, to be filled by a segmenter.
    pub fn placeholder() -> Self {
        Segmentation {
            labels: Image::filled(1, 1, 0).expect("1x1"),
            regions: Vec::new(),
            pixels: Vec::new(),
            sums: Vec::new(),
        }
    }

    /// Builds a segmentation from arbitrary labels (any `u32` values; equal
    /// values form one region even if not connected), with mean colours
    /// from `image`.
    ///
    /// # Errors
    /// [`crate::ImagingError::SizeMismatch`] if `image` differs in size from `labels`.
    pub fn from_labels(labels: ImageRef<'_, u32>, image: ImageRef<'_, Rgb8>) -> Result<Self> {
        image.expect_dims(labels.dims(), "segmentation colour image")?;
        let (w, h) = labels.dims();
        let mut map: HashMap<u32, u32> = HashMap::new();
        let mut out = Image::<u32>::new(w, h)?;
        for y in 0..h {
            for (o, &l) in out.row_mut(y).iter_mut().zip(labels.row(y)) {
                let next = map.len() as u32;
                *o = *map.entry(l).or_insert(next);
            }
        }
        let mut seg = Segmentation {
            labels: out,
            regions: Vec::new(),
            pixels: Vec::new(),
            sums: Vec::new(),
        };
        seg.fill_regions(map.len(), image);
        Ok(seg)
    }

    /// Number of regions.
    pub fn len(&self) -> usize {
        self.regions.len()
    }

    /// Whether there are no regions (only for [`Segmentation::placeholder`]).
    pub fn is_empty(&self) -> bool {
        self.regions.is_empty()
    }

    /// Pixel indices `y * width + x` of region `i`, in raster order.
    ///
    /// # Panics
    /// If `i >= self.len()`.
    pub fn region_pixels(&self, i: usize) -> &[u32] {
        &self.pixels[self.regions[i].pixels.clone()]
    }

    /// Mean and variance of R, G, B per region, read from ANOTHER image of
    /// the same size (the thesis takes spot colour features from the
    /// original, unfiltered frame; section 4.5.1). Accumulates in `f64`.
    ///
    /// # Errors
    /// [`crate::ImagingError::SizeMismatch`] if `image` differs in size from the labels.
    pub fn color_stats(&self, image: ImageRef<'_, Rgb8>) -> Result<Vec<ColorStats>> {
        let mut out = Vec::new();
        self.color_stats_into(image, &mut out)?;
        Ok(out)
    }

    /// [`Segmentation::color_stats`] into a reused vector.
    ///
    /// # Errors
    /// As [`Segmentation::color_stats`].
    pub fn color_stats_into(
        &self,
        image: ImageRef<'_, Rgb8>,
        out: &mut Vec<ColorStats>,
    ) -> Result<()> {
        image.expect_dims(self.labels.dims(), "colour statistics image")?;
        let w = self.labels.width();
        out.clear();
        for r in &self.regions {
            let mut s = [0f64; 3];
            let mut s2 = [0f64; 3];
            for &p in &self.pixels[r.pixels.clone()] {
                let (x, y) = (p as usize % w, p as usize / w);
                let c = image.row(y)[x];
                for k in 0..3 {
                    let v = c[k] as f64;
                    s[k] += v;
                    s2[k] += v * v;
                }
            }
            let n = r.size as f64;
            let mean = s.map(|v| v / n);
            let mut variance = [0f32; 3];
            for k in 0..3 {
                variance[k] = (s2[k] / n - mean[k] * mean[k]).max(0.0) as f32;
            }
            out.push(ColorStats {
                mean: mean.map(|v| v as f32),
                variance,
            });
        }
        Ok(())
    }

    /// Sets this segmentation from the components of `uf` over a
    /// `src`-sized pixel grid: labels are the components, compacted to
    /// `0..n` in raster order of first pixel (`map` is scratch), then the
    /// regions are recomputed with colours from `src`.
    pub(crate) fn set_from_union_find(
        &mut self,
        uf: &mut super::graph::UnionFind,
        map: &mut Vec<u32>,
        src: ImageRef<'_, Rgb8>,
    ) -> Result<()> {
        let (w, h) = src.dims();
        self.labels.ensure_size(w, h)?;
        let raw = self.labels.as_mut_slice();
        for (i, r) in raw.iter_mut().enumerate() {
            *r = uf.find(i as u32);
        }
        let count = compact_labels(raw, map);
        self.fill_regions(count, src);
        Ok(())
    }

    /// Recomputes `regions` and `pixels` from `labels`, which must already
    /// hold compact labels `0..n` in raster order of first pixel.
    pub(crate) fn fill_regions(&mut self, n: usize, image: ImageRef<'_, Rgb8>) {
        let (w, h) = self.labels.dims();
        self.regions.clear();
        self.regions.resize(
            n,
            Region {
                size: 0,
                centroid: Point2::new(0.0, 0.0),
                bbox: Rect::new(usize::MAX, usize::MAX, 0, 0),
                pixels: 0..0,
                mean_color: [0.0; 3],
            },
        );
        // Pass 1: sizes, coordinate and colour sums, boxes (right/bottom kept in width/height).
        let mut sums = std::mem::take(&mut self.sums);
        sums.clear();
        sums.resize(n, [0; 5]);
        for y in 0..h {
            let lrow = self.labels.row(y);
            let crow = image.row(y);
            for (x, (&l, c)) in lrow.iter().zip(crow).enumerate() {
                let r = &mut self.regions[l as usize];
                r.size += 1;
                r.bbox.x = r.bbox.x.min(x);
                r.bbox.y = r.bbox.y.min(y);
                r.bbox.width = r.bbox.width.max(x + 1);
                r.bbox.height = r.bbox.height.max(y + 1);
                let s = &mut sums[l as usize];
                s[0] += x as u64;
                s[1] += y as u64;
                s[2] += c[0] as u64;
                s[3] += c[1] as u64;
                s[4] += c[2] as u64;
            }
        }
        let mut start = 0;
        for (r, s) in self.regions.iter_mut().zip(&sums) {
            let nf = r.size as f64;
            r.centroid = Point2::new((s[0] as f64 / nf) as f32, (s[1] as f64 / nf) as f32);
            r.mean_color = [
                (s[2] as f64 / nf) as f32,
                (s[3] as f64 / nf) as f32,
                (s[4] as f64 / nf) as f32,
            ];
            r.bbox.width -= r.bbox.x;
            r.bbox.height -= r.bbox.y;
            r.pixels = start..start;
            start += r.size;
        }
        // Pass 2: counting-sort placement of pixel indices.
        self.pixels.clear();
        self.pixels.resize(w * h, 0);
        for (i, &l) in self.labels.as_slice().iter().enumerate() {
            let r = &mut self.regions[l as usize];
            self.pixels[r.pixels.end] = i as u32;
            r.pixels.end += 1;
        }
        self.sums = sums;
    }
}

/// Renumbers `raw` (values `< raw.len()`, e.g. union-find roots) to compact
/// labels in raster order of first occurrence; `map` is scratch. Returns the
/// label count.
pub(crate) fn compact_labels(raw: &mut [u32], map: &mut Vec<u32>) -> usize {
    map.clear();
    map.resize(raw.len(), u32::MAX);
    let mut n = 0u32;
    for v in raw.iter_mut() {
        let m = &mut map[*v as usize];
        if *m == u32::MAX {
            *m = n;
            n += 1;
        }
        *v = *m;
    }
    n as usize
}
