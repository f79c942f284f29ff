//! Segmentation quality against a ground-truth partition: boundary recall,
//! under-segmentation error, achievable segmentation accuracy, region count.
//!
//! Every function takes label images (any `u32` values; equal values form
//! one segment) of the same size.

use crate::error::Result;
use crate::image::{Image, ImageRef};

/// Boundary map: 1 where a pixel's label differs from one of its
/// 4-neighbours (so both sides of a label change are marked), else 0.
/// Output has the size of `labels`.
///
/// # Example
/// ```
/// use imaging::{Image, segmentation::metrics::boundary_map};
/// let l = Image::<u32>::from_vec(4, 1, vec![0, 0, 1, 1])?;
/// assert_eq!(boundary_map(l.as_ref()).as_slice(), &[0, 1, 1, 0]);
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn boundary_map(labels: ImageRef<'_, u32>) -> Image<u8> {
    let (w, h) = labels.dims();
    let mut out = Image::<u8>::zeros_like(labels);
    for y in 0..h {
        let row = labels.row(y);
        for x in 0..w {
            let l = row[x];
            let diff = (x > 0 && row[x - 1] != l)
                || (x + 1 < w && row[x + 1] != l)
                || (y > 0 && labels.row(y - 1)[x] != l)
                || (y + 1 < h && labels.row(y + 1)[x] != l);
            out.row_mut(y)[x] = diff as u8;
        }
    }
    out
}

/// Boundary recall: the fraction of ground-truth boundary pixels
/// ([`boundary_map`] of `gt`) that have a boundary pixel of `result` within
/// Chebyshev distance `tolerance` (the usual tolerance is 2 pixels;
/// Achanta et al. 2012, Neubert & Protzel 2012). 1 when `gt` has no
/// boundary. Swapping the arguments gives boundary precision.
///
/// # Errors
/// [`crate::ImagingError::SizeMismatch`] if the images differ in size.
pub fn boundary_recall(
    result: ImageRef<'_, u32>,
    gt: ImageRef<'_, u32>,
    tolerance: usize,
) -> Result<f64> {
    result.expect_dims(gt.dims(), "boundary_recall result labels")?;
    let (w, h) = gt.dims();
    let rb = boundary_map(result);
    let gb = boundary_map(gt);
    // Dilate the result boundary by a (2t+1)^2 square: rows then columns.
    let mut hd = Image::<u8>::zeros_like(rb.as_ref());
    for y in 0..h {
        let src = rb.row(y);
        let dst = hd.row_mut(y);
        for (x, d) in dst.iter_mut().enumerate() {
            let (a, b) = (x.saturating_sub(tolerance), (x + tolerance).min(w - 1));
            *d = src[a..=b].iter().copied().max().unwrap_or(0);
        }
    }
    let (mut hit, mut total) = (0usize, 0usize);
    for y in 0..h {
        let (a, b) = (y.saturating_sub(tolerance), (y + tolerance).min(h - 1));
        for x in 0..w {
            if gb.row(y)[x] == 0 {
                continue;
            }
            total += 1;
            if (a..=b).any(|yy| hd.row(yy)[x] != 0) {
                hit += 1;
            }
        }
    }
    Ok(if total == 0 {
        1.0
    } else {
        hit as f64 / total as f64
    })
}

/// `(segment, gt segment, overlap count)` triples and per-segment sizes.
fn contingency(result: ImageRef<'_, u32>, gt: ImageRef<'_, u32>) -> Vec<(u32, u32, usize)> {
    let mut keys: Vec<u64> = Vec::with_capacity(gt.width() * gt.height());
    for (rr, gr) in result.rows().zip(gt.rows()) {
        keys.extend(
            rr.iter()
                .zip(gr)
                .map(|(&s, &g)| ((s as u64) << 32) | g as u64),
        );
    }
    keys.sort_unstable();
    let mut out: Vec<(u32, u32, usize)> = Vec::new();
    for k in keys {
        let (s, g) = ((k >> 32) as u32, k as u32);
        match out.last_mut() {
            Some(last) if last.0 == s && last.1 == g => last.2 += 1,
            _ => out.push((s, g, 1)),
        }
    }
    out
}

/// Under-segmentation error, Neubert & Protzel's definition ("Superpixel
/// benchmark and comparison", 2012), which has no overlap threshold:
/// `UE = (1/N) sum_G sum_{S : S∩G ≠ ∅} min(|S ∩ G|, |S \ G|)`. 0 for a
/// perfect (or finer) segmentation; each segment leaking over a GT
/// boundary is charged the smaller of its inside and outside parts.
///
/// # Errors
/// [`crate::ImagingError::SizeMismatch`] if the images differ in size.
pub fn undersegmentation_error(result: ImageRef<'_, u32>, gt: ImageRef<'_, u32>) -> Result<f64> {
    result.expect_dims(gt.dims(), "undersegmentation_error result labels")?;
    let table = contingency(result, gt);
    let n = (gt.width() * gt.height()) as f64;
    let mut err = 0usize;
    let mut i = 0;
    while i < table.len() {
        let s = table[i].0;
        let mut j = i;
        let mut size = 0;
        while j < table.len() && table[j].0 == s {
            size += table[j].2;
            j += 1;
        }
        for t in &table[i..j] {
            err += t.2.min(size - t.2);
        }
        i = j;
    }
    Ok(err as f64 / n)
}

/// Achievable segmentation accuracy: the pixel accuracy of labelling each
/// result segment with its best-overlapping GT segment,
/// `ASA = (1/N) sum_S max_G |S ∩ G|` (Liu et al. 2011). 1 when every
/// segment lies inside one GT segment.
///
/// # Errors
/// [`crate::ImagingError::SizeMismatch`] if the images differ in size.
pub fn achievable_segmentation_accuracy(
    result: ImageRef<'_, u32>,
    gt: ImageRef<'_, u32>,
) -> Result<f64> {
    result.expect_dims(gt.dims(), "achievable_segmentation_accuracy result labels")?;
    let table = contingency(result, gt);
    let n = (gt.width() * gt.height()) as f64;
    let mut best = 0usize;
    let mut i = 0;
    while i < table.len() {
        let s = table[i].0;
        let mut m = 0;
        while i < table.len() && table[i].0 == s {
            m = m.max(table[i].2);
            i += 1;
        }
        best += m;
    }
    Ok(best as f64 / n)
}

/// Number of distinct labels.
pub fn region_count(labels: ImageRef<'_, u32>) -> usize {
    let mut v: Vec<u32> = labels.rows().flatten().copied().collect();
    v.sort_unstable();
    v.dedup();
    v.len()
}

/// Pairwise label agreement (Rand index): the fraction of unordered pixel
/// pairs on which the two labellings agree (same/same or different/different),
/// computed from the contingency table in O(n log n). 1 for identical
/// partitions up to renaming.
///
/// # Errors
/// [`crate::ImagingError::SizeMismatch`] if the images differ in size.
pub fn rand_index(a: ImageRef<'_, u32>, b: ImageRef<'_, u32>) -> Result<f64> {
    a.expect_dims(b.dims(), "rand_index labels")?;
    let n = (a.width() * a.height()) as f64;
    if n < 2.0 {
        return Ok(1.0);
    }
    let pairs = |c: f64| c * (c - 1.0) / 2.0;
    let table = contingency(a, b);
    let mut both = 0.0;
    let mut sa = std::collections::HashMap::<u32, f64>::new();
    let mut sb = std::collections::HashMap::<u32, f64>::new();
    for &(s, g, c) in &table {
        both += pairs(c as f64);
        *sa.entry(s).or_default() += c as f64;
        *sb.entry(g).or_default() += c as f64;
    }
    let pa: f64 = sa.values().map(|&c| pairs(c)).sum();
    let pb: f64 = sb.values().map(|&c| pairs(c)).sum();
    let total = pairs(n);
    Ok((total + 2.0 * both - pa - pb) / total)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn img(w: usize, v: &[u32]) -> Image<u32> {
        Image::from_vec(w, v.len() / w, v.to_vec()).unwrap()
    }

    #[test]
    fn hand_cases() {
        // GT: left half 0, right half 1 (4x2). Result: one segment.
        let gt = img(4, &[0, 0, 1, 1, 0, 0, 1, 1]);
        let one = img(4, &[5; 8]);
        // Single segment of size 8 overlaps each GT half by 4: min(4, 4) * 2 = 8.
        assert_eq!(
            undersegmentation_error(one.as_ref(), gt.as_ref()).unwrap(),
            1.0
        );
        assert_eq!(
            achievable_segmentation_accuracy(one.as_ref(), gt.as_ref()).unwrap(),
            0.5
        );
        assert_eq!(boundary_recall(one.as_ref(), gt.as_ref(), 2).unwrap(), 0.0);
        // Result shifted by one column: [0,1,1,1]: segment A={x=0}, B={x=1..3}.
        let sh = img(4, &[0, 1, 1, 1, 0, 1, 1, 1]);
        // B overlaps G0 by 2 and G1 by 4: min(2,4) + min(4,2) = 4 -> 4/8.
        assert_eq!(
            undersegmentation_error(sh.as_ref(), gt.as_ref()).unwrap(),
            0.5
        );
        assert_eq!(
            achievable_segmentation_accuracy(sh.as_ref(), gt.as_ref()).unwrap(),
            0.75
        );
        // GT boundary pixels x=1,2; result boundary x=0,1 -> within 1: all.
        assert_eq!(boundary_recall(sh.as_ref(), gt.as_ref(), 1).unwrap(), 1.0);
        assert_eq!(boundary_recall(sh.as_ref(), gt.as_ref(), 0).unwrap(), 0.5);
        assert_eq!(region_count(sh.as_ref()), 2);
        assert_eq!(rand_index(gt.as_ref(), gt.as_ref()).unwrap(), 1.0);
        // one vs gt: same-pairs in one = 28, in gt = 2*6 = 12; agree on 12 of 28.
        assert!((rand_index(one.as_ref(), gt.as_ref()).unwrap() - 12.0 / 28.0).abs() < 1e-12);
    }
}
