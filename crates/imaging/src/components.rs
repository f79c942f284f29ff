//! Connected components of binary masks, with per-blob statistics, and
//! removal of small blobs.
//!
//! Algorithm: two passes over run-lengths (Rosenfeld-Pfaltz labelling on
//! runs, with union-find). Pass 1 extracts the runs of nonzero pixels of each
//! row (skipping 8 bytes at a time) and unites every run with the runs of the
//! row above that touch it (4-connectivity: sharing a column; 8: also
//! diagonally). Union by smaller index makes a component's root its first run
//! in raster order. Pass 2 numbers the roots, accumulates integer statistics
//! per run and paints the label image run by run. Rows are cut into stripes
//! labelled in parallel and stitched at their seams; results do not depend on
//! the number of stripes or threads (all sums are integers).
//!
//! Label order matches `cv2.connectedComponentsWithStats`: with
//! 4-connectivity labels follow the raster order of each blob's first pixel;
//! with 8-connectivity OpenCV's block-based scan (Spaghetti / BBDT, 2x2
//! blocks) numbers blobs in the raster order of their first 2x2 block
//! `(y / 2, x / 2)`, and so do we.

use crate::error::Result;
use crate::geometry::{Point2, Rect};
use crate::image::{Image, ImageMut, ImageRef};
use rayon::prelude::*;

/// Pixel adjacency.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Connectivity {
    /// Left, right, up, down.
    Four,
    /// Also the four diagonals (OpenCV's default, `connectivity=8`).
    #[default]
    Eight,
}

/// Statistics of one blob, as the rows of OpenCV's `stats` and `centroids`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlobStats {
    /// Pixel count (`CC_STAT_AREA`).
    pub area: usize,
    /// Tightest rectangle holding the blob (`CC_STAT_LEFT/TOP/WIDTH/HEIGHT`).
    pub bbox: Rect,
    /// Mean column of the blob's pixels.
    pub centroid_x: f64,
    /// Mean row of the blob's pixels.
    pub centroid_y: f64,
}

impl BlobStats {
    /// The centroid as a point.
    pub fn centroid(&self) -> Point2 {
        Point2::new(self.centroid_x as f32, self.centroid_y as f32)
    }
}

/// A label image and the statistics of each blob.
///
/// `labels` holds 0 for background and `1..=stats.len()` for blobs;
/// `stats[l - 1]` describes label `l` (OpenCV's row 0, the background, is not
/// included).
///
/// # Example
/// ```
/// use imaging::Image;
/// use imaging::components::{connected_components, Connectivity};
/// let mask = Image::<u8>::from_vec(4, 2, vec![1, 0, 0, 1, 0, 1, 0, 1])?;
/// let cc = connected_components(mask.as_ref(), Connectivity::Eight)?;
/// assert_eq!(cc.labels.as_slice(), &[1, 0, 0, 2, 0, 1, 0, 2]);
/// assert_eq!(cc.stats[1].area, 2);
/// let cc4 = connected_components(mask.as_ref(), Connectivity::Four)?;
/// assert_eq!(cc4.stats.len(), 3);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Components {
    /// Label per pixel (u32, 0 = background).
    pub labels: Image<u32>,
    /// One entry per label `1..=n`.
    pub stats: Vec<BlobStats>,
}

impl Components {
    /// Number of blobs (background excluded).
    pub fn count(&self) -> usize {
        self.stats.len()
    }
}

#[derive(Debug, Clone, Copy)]
struct Run {
    x0: u32,
    x1: u32,
}

#[derive(Debug, Default)]
struct Stripe {
    y0: usize,
    bits: Vec<u64>,
    runs: Vec<Run>,
    row_ptr: Vec<u32>,
    parent: Vec<u32>,
}

#[derive(Debug, Clone, Copy)]
struct Acc {
    area: u64,
    sx: u64,
    sy: u64,
    x0: u32,
    x1: u32,
    y0: u32,
    y1: u32,
}

const EMPTY_ACC: Acc = Acc {
    area: 0,
    sx: 0,
    sy: 0,
    x0: u32::MAX,
    x1: 0,
    y0: u32::MAX,
    y1: 0,
};

/// Reusable working memory of the labeller: pass the same one to repeated
/// calls so that steady-state labelling does not allocate.
#[derive(Debug, Default)]
pub struct ComponentsScratch {
    stripes: Vec<Stripe>,
    stripe_rows: usize,
    offsets: Vec<u32>,
    parent: Vec<u32>,
    label: Vec<u32>,
    acc: Vec<Acc>,
    keys: Vec<u64>,
    order: Vec<u32>,
    remap: Vec<u32>,
}

/// Makes `v`'s capacity at least `n` (whatever its length).
fn at_least<T>(v: &mut Vec<T>, n: usize) {
    if v.capacity() < n {
        v.reserve(n - v.len());
    }
}

/// Runs per image row that the scratch holds without growing.
const TYPICAL_RUNS_PER_ROW: usize = 8;
/// Pixels per blob label that the scratch holds without growing (a label
/// per 256 pixels, at least [`MIN_TYPICAL_LABELS`]).
const PIXELS_PER_TYPICAL_LABEL: usize = 256;
const MIN_TYPICAL_LABELS: usize = 64;

impl ComponentsScratch {
    /// Empty scratch; it grows to the largest image seen.
    pub fn new() -> Self {
        Self::default()
    }

    /// Reserves, for a `w x h` image, the lists whose length depends on the
    /// content (runs, labels, per-label sums) for typical masks:
    /// [`TYPICAL_RUNS_PER_ROW`] runs per row and a label per
    /// [`PIXELS_PER_TYPICAL_LABEL`] pixels. A frame within that never
    /// reallocates, so a stream of such masks does not allocate from its
    /// first frame on; a busier one grows the lists (by doubling, kept for
    /// the next frames). A few bytes per pixel; nothing once reserved.
    fn reserve_typical(&mut self, w: usize, h: usize) {
        let rows = self.stripe_rows;
        for s in &mut self.stripes {
            at_least(&mut s.runs, rows * TYPICAL_RUNS_PER_ROW);
            at_least(&mut s.parent, rows * TYPICAL_RUNS_PER_ROW);
            at_least(&mut s.row_ptr, rows + 1);
            at_least(&mut s.bits, w.div_ceil(64));
        }
        let runs = h * TYPICAL_RUNS_PER_ROW;
        let labels = (w * h / PIXELS_PER_TYPICAL_LABEL).max(MIN_TYPICAL_LABELS);
        at_least(&mut self.offsets, self.stripes.len());
        at_least(&mut self.parent, runs);
        at_least(&mut self.label, runs);
        at_least(&mut self.acc, labels);
        at_least(&mut self.keys, labels);
        at_least(&mut self.order, labels);
        at_least(&mut self.remap, labels);
    }
}

const HIGHS: u64 = 0x8080_8080_8080_8080;

/// One bit per byte of `v` (bit `i` set iff byte `i` is nonzero): the high
/// bit of `b | (b & 0x7f) + 0x7f` is set iff `b != 0`, and the multiply
/// gathers the eight high bits into the top byte without carries.
#[inline(always)]
fn nonzero_bits8(v: u64) -> u64 {
    const LOW7: u64 = 0x7f7f_7f7f_7f7f_7f7f;
    let hi = (v | (v & LOW7).wrapping_add(LOW7)) & HIGHS;
    (hi >> 7).wrapping_mul(0x0102_0408_1020_4080) >> 56
}

/// Packs `row` into a bitmap (bit x set iff `row[x] != 0`), 64 pixels a word;
/// bits past the row end are 0.
#[inline]
fn pack_row(row: &[u8], bits: &mut Vec<u64>) {
    bits.clear();
    let mut chunks = row.chunks_exact(64);
    for c in &mut chunks {
        let mut acc = 0u64;
        for (k, b) in c.chunks_exact(8).enumerate() {
            let v = u64::from_le_bytes(b.try_into().expect("8 bytes"));
            acc |= nonzero_bits8(v) << (8 * k);
        }
        bits.push(acc);
    }
    let rest = chunks.remainder();
    if !rest.is_empty() {
        let mut acc = 0u64;
        for (k, &b) in rest.iter().enumerate() {
            acc |= u64::from(b != 0) << k;
        }
        bits.push(acc);
    }
}

/// Appends the runs of nonzero bytes of `row`: packs the row into a bitmap,
/// then finds run starts and ends with `trailing_zeros`.
#[inline]
fn extract_runs(row: &[u8], bits: &mut Vec<u64>, runs: &mut Vec<Run>) {
    pack_row(row, bits);
    let w = row.len();
    let n = bits.len();
    let mut i = 0;
    let mut word = bits[0];
    loop {
        // Next set bit: run start.
        while word == 0 {
            i += 1;
            if i == n {
                return;
            }
            word = bits[i];
        }
        let start = i * 64 + word.trailing_zeros() as usize;
        // Next clear bit: run end.
        let mut inv = !word & (!0u64 << (start % 64));
        while inv == 0 {
            i += 1;
            if i == n {
                break;
            }
            inv = !bits[i];
        }
        let end = if i == n {
            w
        } else {
            (i * 64 + inv.trailing_zeros() as usize).min(w)
        };
        runs.push(Run {
            x0: start as u32,
            x1: end as u32,
        });
        if end >= w {
            return;
        }
        // Continue from `end` (a clear bit) in word i.
        word = bits[i] & (!0u64 << (end % 64));
    }
}

/// The root of `x`'s set (path halving). Shared with the run-based hole filling.
#[inline]
pub(crate) fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let g = parent[parent[x as usize] as usize];
        parent[x as usize] = g;
        x = g;
    }
    x
}

/// Joins the sets of `a` and `b`; the smaller root stays the root.
#[inline]
pub(crate) fn union(parent: &mut [u32], a: u32, b: u32) {
    let ra = find(parent, a);
    let rb = find(parent, b);
    if ra < rb {
        parent[rb as usize] = ra;
    } else if rb < ra {
        parent[ra as usize] = rb;
    }
}

/// Unites each run of `cur` (indices from `cur_base`) with the runs of
/// `prev` (indices from `prev_base`, the row above) that touch it.
fn link(prev: &[Run], prev_base: u32, cur: &[Run], cur_base: u32, e: u32, parent: &mut [u32]) {
    let mut j = 0;
    for (k, c) in cur.iter().enumerate() {
        while j < prev.len() && prev[j].x1 + e <= c.x0 {
            j += 1;
        }
        let mut m = j;
        while m < prev.len() && prev[m].x0 < c.x1 + e {
            union(parent, cur_base + k as u32, prev_base + m as u32);
            m += 1;
        }
    }
}

fn label_stripe(src: ImageRef<'_, u8>, y1: usize, e: u32, s: &mut Stripe) {
    s.runs.clear();
    s.row_ptr.clear();
    s.parent.clear();
    s.row_ptr.push(0);
    for y in s.y0..y1 {
        let start = s.runs.len();
        extract_runs(src.row(y), &mut s.bits, &mut s.runs);
        let end = s.runs.len();
        s.parent.extend(start as u32..end as u32);
        if y > s.y0 {
            let ps = s.row_ptr[y - s.y0 - 1] as usize;
            let (prev, cur) = s.runs[ps..end].split_at(start - ps);
            link(prev, ps as u32, cur, start as u32, e, &mut s.parent);
        }
        s.row_ptr.push(end as u32);
    }
}

/// Pass 1 and the numbering of pass 2; fills `scratch.label` (final label per
/// run) and `scratch.acc` (per-label sums). Returns the blob count.
fn label_runs(src: ImageRef<'_, u8>, conn: Connectivity, sc: &mut ComponentsScratch) -> usize {
    let (w, h) = src.dims();
    let e = u32::from(conn == Connectivity::Eight);
    let threads = rayon::current_num_threads();
    let n_stripes = if w * h >= 1 << 15 {
        (threads * 2).min(h / 16).max(1)
    } else {
        1
    };
    let rows = h.div_ceil(n_stripes);
    let n_stripes = h.div_ceil(rows);
    sc.stripe_rows = rows;
    sc.stripes.resize_with(n_stripes, Stripe::default);
    sc.stripes.truncate(n_stripes);
    sc.reserve_typical(w, h);
    sc.stripes.par_iter_mut().enumerate().for_each(|(i, s)| {
        s.y0 = i * rows;
        label_stripe(src, ((i + 1) * rows).min(h), e, s);
    });
    // Global union-find over all runs.
    sc.offsets.clear();
    sc.parent.clear();
    for s in &sc.stripes {
        let off = sc.parent.len() as u32;
        sc.offsets.push(off);
        sc.parent.extend(s.parent.iter().map(|&p| p + off));
    }
    for i in 1..sc.stripes.len() {
        let (a, b) = (&sc.stripes[i - 1], &sc.stripes[i]);
        let nr = a.row_ptr.len() - 1;
        let last = a.row_ptr[nr - 1];
        let prev = &a.runs[last as usize..];
        let cur = &b.runs[..b.row_ptr[1] as usize];
        link(
            prev,
            sc.offsets[i - 1] + last,
            cur,
            sc.offsets[i],
            e,
            &mut sc.parent,
        );
    }
    // Number the roots in order of their first run.
    let n_runs = sc.parent.len();
    sc.label.clear();
    sc.label.resize(n_runs, 0);
    let mut count = 0u32;
    for i in 0..n_runs as u32 {
        let r = find(&mut sc.parent, i);
        sc.label[i as usize] = if r == i {
            count += 1;
            count
        } else {
            sc.label[r as usize]
        };
    }
    let count = count as usize;
    // 8-connectivity: renumber in the order of the first 2x2 block, as OpenCV.
    if e == 1 && count > 1 {
        sc.keys.clear();
        sc.keys.resize(count, u64::MAX);
        for (si, s) in sc.stripes.iter().enumerate() {
            let off = sc.offsets[si] as usize;
            for r in 0..s.row_ptr.len() - 1 {
                let key_y = (((s.y0 + r) >> 1) as u64) << 32;
                for k in s.row_ptr[r] as usize..s.row_ptr[r + 1] as usize {
                    let l = sc.label[off + k] as usize - 1;
                    let key = key_y | u64::from(s.runs[k].x0 >> 1);
                    if key < sc.keys[l] {
                        sc.keys[l] = key;
                    }
                }
            }
        }
        if sc.keys.windows(2).any(|p| p[0] > p[1]) {
            sc.order.clear();
            sc.order.extend(0..count as u32);
            let keys = &sc.keys;
            sc.order.sort_unstable_by_key(|&l| keys[l as usize]);
            sc.remap.clear();
            sc.remap.resize(count, 0);
            for (new, &old) in sc.order.iter().enumerate() {
                sc.remap[old as usize] = new as u32 + 1;
            }
            for l in sc.label.iter_mut() {
                *l = sc.remap[*l as usize - 1];
            }
        }
    }
    // Integer statistics per label.
    sc.acc.clear();
    sc.acc.resize(count, EMPTY_ACC);
    for (si, s) in sc.stripes.iter().enumerate() {
        let off = sc.offsets[si] as usize;
        for r in 0..s.row_ptr.len() - 1 {
            let y = (s.y0 + r) as u32;
            for k in s.row_ptr[r] as usize..s.row_ptr[r + 1] as usize {
                let run = s.runs[k];
                let a = &mut sc.acc[sc.label[off + k] as usize - 1];
                let len = u64::from(run.x1 - run.x0);
                a.area += len;
                a.sx += (u64::from(run.x0) + u64::from(run.x1) - 1) * len / 2;
                a.sy += u64::from(y) * len;
                a.x0 = a.x0.min(run.x0);
                a.x1 = a.x1.max(run.x1);
                a.y0 = a.y0.min(y);
                a.y1 = a.y1.max(y + 1);
            }
        }
    }
    count
}

fn to_stats(a: &Acc) -> BlobStats {
    BlobStats {
        area: a.area as usize,
        bbox: Rect::new(
            a.x0 as usize,
            a.y0 as usize,
            (a.x1 - a.x0) as usize,
            (a.y1 - a.y0) as usize,
        ),
        centroid_x: a.sx as f64 / a.area as f64,
        centroid_y: a.sy as f64 / a.area as f64,
    }
}

/// Paints each pixel of `dst` from the runs: `value(label)` on runs, 0 elsewhere.
fn paint<T: crate::pixel::Pixel + Copy>(
    mut dst: ImageMut<'_, T>,
    sc: &ComponentsScratch,
    value: impl Fn(u32) -> T + Sync,
) {
    let rows = sc.stripe_rows;
    dst.par_rows_mut().with_min_len(64).for_each(|(y, out)| {
        let si = y / rows;
        let s = &sc.stripes[si];
        let off = sc.offsets[si] as usize;
        let r = y - s.y0;
        out.fill(T::default());
        for k in s.row_ptr[r] as usize..s.row_ptr[r + 1] as usize {
            let run = s.runs[k];
            let v = value(sc.label[off + k]);
            for o in &mut out[run.x0 as usize..run.x1 as usize] {
                *o = v;
            }
        }
    });
}

/// Labels the connected components of `src` (nonzero = foreground) into
/// `labels` and replaces `stats` with one entry per blob, as
/// `cv2.connectedComponentsWithStats(src, connectivity)` (same labels, same
/// stats). Returns the number of blobs `n`; labels are `1..=n`, background 0.
///
/// `scratch` keeps the working memory between calls (no allocation in
/// steady state). O(pixels / 8 + runs).
///
/// # Errors
/// [`crate::ImagingError::SizeMismatch`] if `labels` differs in size from `src`.
pub fn connected_components_into(
    src: ImageRef<'_, u8>,
    mut labels: ImageMut<'_, u32>,
    conn: Connectivity,
    scratch: &mut ComponentsScratch,
    stats: &mut Vec<BlobStats>,
) -> Result<usize> {
    labels.expect_dims(src.dims(), "labels")?;
    let n = label_runs(src, conn, scratch);
    paint(labels.rb(), scratch, |l| l);
    stats.clear();
    // As many as the scratch holds without growing (see `reserve_typical`).
    stats.reserve(scratch.acc.capacity());
    stats.extend(scratch.acc.iter().map(to_stats));
    Ok(n)
}

/// Allocating [`connected_components_into`].
///
/// # Errors
/// None in practice (the sizes always agree); the `Result` is for symmetry.
pub fn connected_components(src: ImageRef<'_, u8>, conn: Connectivity) -> Result<Components> {
    let mut labels = Image::zeros_like(src);
    let mut stats = Vec::new();
    connected_components_into(
        src,
        labels.as_mut(),
        conn,
        &mut ComponentsScratch::new(),
        &mut stats,
    )?;
    Ok(Components { labels, stats })
}

/// Writes into `dst` the mask of the blobs of `src` (nonzero = foreground)
/// whose area is at least `min_area` pixels: 255 on kept blobs, 0 elsewhere.
/// Returns the number of blobs kept.
///
/// # Errors
/// [`crate::ImagingError::SizeMismatch`] if `dst` differs in size from `src`.
pub fn remove_small_blobs_into(
    src: ImageRef<'_, u8>,
    mut dst: ImageMut<'_, u8>,
    min_area: usize,
    conn: Connectivity,
    scratch: &mut ComponentsScratch,
) -> Result<usize> {
    dst.expect_dims(src.dims(), "dst")?;
    label_runs(src, conn, scratch);
    let mut keep = std::mem::take(&mut scratch.remap);
    keep.clear();
    keep.extend(
        scratch
            .acc
            .iter()
            .map(|a| u32::from(a.area as usize >= min_area)),
    );
    paint(dst.rb(), scratch, |l| {
        if keep[l as usize - 1] != 0 { 255 } else { 0 }
    });
    let kept = keep.iter().filter(|&&k| k != 0).count();
    scratch.remap = keep;
    Ok(kept)
}

/// Allocating [`remove_small_blobs_into`].
///
/// # Errors
/// As [`remove_small_blobs_into`].
///
/// # Example
/// ```
/// use imaging::Image;
/// use imaging::components::{remove_small_blobs, Connectivity};
/// let mask = Image::<u8>::from_vec(5, 1, vec![1, 0, 1, 1, 0])?;
/// let clean = remove_small_blobs(mask.as_ref(), 2, Connectivity::Eight)?;
/// assert_eq!(clean.as_slice(), &[0, 0, 255, 255, 0]);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn remove_small_blobs(
    src: ImageRef<'_, u8>,
    min_area: usize,
    conn: Connectivity,
) -> Result<Image<u8>> {
    let mut dst = Image::zeros_like(src);
    remove_small_blobs_into(
        src,
        dst.as_mut(),
        min_area,
        conn,
        &mut ComponentsScratch::new(),
    )?;
    Ok(dst)
}

/// Plain flood-fill labelling (breadth-first from each unlabelled pixel in
/// raster order, then 8-connected blobs renumbered by first 2x2 block) with
/// per-pixel statistics: the referee for [`connected_components`].
#[cfg(any(test, feature = "reference"))]
pub fn connected_components_reference(src: ImageRef<'_, u8>, conn: Connectivity) -> Components {
    let (w, h) = src.dims();
    let mut lab = vec![0u32; w * h];
    let mut n = 0u32;
    let mut queue = std::collections::VecDeque::new();
    for y in 0..h {
        for x in 0..w {
            if src.row(y)[x] == 0 || lab[y * w + x] != 0 {
                continue;
            }
            n += 1;
            lab[y * w + x] = n;
            queue.push_back((x, y));
            while let Some((cx, cy)) = queue.pop_front() {
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        if (dx == 0 && dy == 0)
                            || (conn == Connectivity::Four && dx != 0 && dy != 0)
                        {
                            continue;
                        }
                        let (nx, ny) = (cx as i64 + dx, cy as i64 + dy);
                        if let Some(v) = src.try_get(nx, ny) {
                            let i = ny as usize * w + nx as usize;
                            if v != 0 && lab[i] == 0 {
                                lab[i] = n;
                                queue.push_back((nx as usize, ny as usize));
                            }
                        }
                    }
                }
            }
        }
    }
    let n = n as usize;
    if conn == Connectivity::Eight {
        let mut key = vec![(usize::MAX, usize::MAX); n];
        for y in 0..h {
            for x in 0..w {
                let l = lab[y * w + x] as usize;
                if l > 0 {
                    key[l - 1] = key[l - 1].min((y / 2, x / 2));
                }
            }
        }
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&l| key[l]);
        let mut remap = vec![0u32; n];
        for (new, &old) in order.iter().enumerate() {
            remap[old] = new as u32 + 1;
        }
        for l in lab.iter_mut().filter(|l| **l > 0) {
            *l = remap[*l as usize - 1];
        }
    }
    let mut acc = vec![EMPTY_ACC; n];
    for y in 0..h {
        for x in 0..w {
            let l = lab[y * w + x] as usize;
            if l > 0 {
                let a = &mut acc[l - 1];
                a.area += 1;
                a.sx += x as u64;
                a.sy += y as u64;
                a.x0 = a.x0.min(x as u32);
                a.x1 = a.x1.max(x as u32 + 1);
                a.y0 = a.y0.min(y as u32);
                a.y1 = a.y1.max(y as u32 + 1);
            }
        }
    }
    Components {
        labels: Image::from_vec(w, h, lab).expect("valid size"),
        stats: acc.iter().map(to_stats).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn mask() -> impl Strategy<Value = Image<u8>> {
        (1usize..40, 1usize..40, 0u8..4).prop_flat_map(|(w, h, density)| {
            proptest::collection::vec(0u8..4, w * h).prop_map(move |d| {
                let d = d
                    .into_iter()
                    .map(|v| if v < density { 255 } else { 0 })
                    .collect();
                Image::from_vec(w, h, d).unwrap()
            })
        })
    }

    fn noise_mask(w: usize, h: usize, seed: u64, keep: u64) -> Image<u8> {
        let mut s = seed;
        Image::from_fn(w, h, |_, _| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            if (s >> 60) < keep { 1 } else { 0 }
        })
        .unwrap()
    }

    #[test]
    fn hand_labelled_example() {
        #[rustfmt::skip]
        let m = Image::<u8>::from_vec(6, 4, vec![
            1, 1, 0, 0, 0, 1,
            0, 1, 0, 1, 0, 1,
            0, 0, 1, 0, 0, 0,
            1, 0, 0, 0, 1, 1,
        ]).unwrap();
        let cc8 = connected_components(m.as_ref(), Connectivity::Eight).unwrap();
        #[rustfmt::skip]
        let want8 = [
            1, 1, 0, 0, 0, 2,
            0, 1, 0, 1, 0, 2,
            0, 0, 1, 0, 0, 0,
            3, 0, 0, 0, 4, 4,
        ];
        assert_eq!(cc8.labels.as_slice(), &want8);
        assert_eq!(cc8.stats[0].area, 5);
        assert_eq!(cc8.stats[0].bbox, Rect::new(0, 0, 4, 3));
        assert!((cc8.stats[0].centroid_x - 7.0 / 5.0).abs() < 1e-12);
        assert!((cc8.stats[0].centroid_y - 4.0 / 5.0).abs() < 1e-12);
        assert_eq!(cc8.stats[3].bbox, Rect::new(4, 3, 2, 1));
        let cc4 = connected_components(m.as_ref(), Connectivity::Four).unwrap();
        #[rustfmt::skip]
        let want4 = [
            1, 1, 0, 0, 0, 2,
            0, 1, 0, 3, 0, 2,
            0, 0, 4, 0, 0, 0,
            5, 0, 0, 0, 6, 6,
        ];
        assert_eq!(cc4.labels.as_slice(), &want4);
    }

    #[test]
    fn block_order_for_eight_connectivity() {
        // (10, 0) comes first in raster order, but (5, 1) is in an earlier
        // 2x2 block: OpenCV numbers the block first.
        let mut m = Image::<u8>::new(16, 4).unwrap();
        m.set(10, 0, 1);
        m.set(5, 1, 1);
        let cc8 = connected_components(m.as_ref(), Connectivity::Eight).unwrap();
        assert_eq!((cc8.labels.get(5, 1), cc8.labels.get(10, 0)), (1, 2));
        let cc4 = connected_components(m.as_ref(), Connectivity::Four).unwrap();
        assert_eq!((cc4.labels.get(5, 1), cc4.labels.get(10, 0)), (2, 1));
    }

    #[test]
    fn matches_the_reference_on_large_striped_images_and_views() {
        // Big enough to be cut into stripes; with a view of stride != width.
        let big = noise_mask(301, 260, 7, 7);
        let view = big.view(Rect::new(3, 5, 290, 250)).unwrap();
        let mut sc = ComponentsScratch::new();
        for src in [big.as_ref(), view] {
            for conn in [Connectivity::Four, Connectivity::Eight] {
                let want = connected_components_reference(src, conn);
                let mut labels = Image::zeros_like(src);
                let mut stats = Vec::new();
                let n = connected_components_into(src, labels.as_mut(), conn, &mut sc, &mut stats)
                    .unwrap();
                assert_eq!(n, want.count());
                assert_eq!(labels, want.labels, "{conn:?}");
                assert_eq!(stats, want.stats, "{conn:?}");
                // Single thread gives the same result.
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(1)
                    .build()
                    .unwrap();
                let one = pool.install(|| connected_components(src, conn).unwrap());
                assert_eq!(one.labels, want.labels);
            }
        }
    }

    #[test]
    fn remove_small_blobs_keeps_large_ones() {
        let m = noise_mask(50, 40, 3, 6);
        let cc = connected_components(m.as_ref(), Connectivity::Eight).unwrap();
        let clean = remove_small_blobs(m.as_ref(), 5, Connectivity::Eight).unwrap();
        for (i, &l) in cc.labels.as_slice().iter().enumerate() {
            let want = if l > 0 && cc.stats[l as usize - 1].area >= 5 {
                255
            } else {
                0
            };
            assert_eq!(clean.as_slice()[i], want);
        }
        assert!(cc.stats.iter().any(|s| s.area < 5) && cc.stats.iter().any(|s| s.area >= 5));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn matches_reference_and_areas_sum_to_foreground(m in mask(), four in any::<bool>()) {
            let conn = if four { Connectivity::Four } else { Connectivity::Eight };
            let cc = connected_components(m.as_ref(), conn).unwrap();
            let want = connected_components_reference(m.as_ref(), conn);
            prop_assert_eq!(&cc, &want);
            let fg = m.as_slice().iter().filter(|&&v| v != 0).count();
            prop_assert_eq!(cc.stats.iter().map(|s| s.area).sum::<usize>(), fg);
        }

        #[test]
        fn four_connectivity_refines_eight(m in mask()) {
            let c4 = connected_components(m.as_ref(), Connectivity::Four).unwrap();
            let c8 = connected_components(m.as_ref(), Connectivity::Eight).unwrap();
            prop_assert!(c4.count() >= c8.count());
            // Each 4-label lies inside exactly one 8-label.
            let mut map = vec![0u32; c4.count() + 1];
            for (&a, &b) in c4.labels.as_slice().iter().zip(c8.labels.as_slice()) {
                prop_assert_eq!(a == 0, b == 0);
                if a > 0 {
                    prop_assert!(map[a as usize] == 0 || map[a as usize] == b);
                    map[a as usize] = b;
                }
            }
        }
    }
}
