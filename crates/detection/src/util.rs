//! Small per-pixel helpers: colour distance, luma, frame copy. Filters
//! (median, Sobel, hysteresis) come from `imaging`; the tests below check
//! the helpers against their definitions, and imaging's kernels, called as
//! the detectors call them, by hand and against the former stand-ins kept
//! as references.

/// Largest per-channel absolute difference of two pixels (L-infinity),
/// so one threshold means the same on gray and colour input.
#[inline]
pub(crate) fn linf(a: &[u8], b: &[u8]) -> u8 {
    let mut m = 0u8;
    for (&x, &y) in a.iter().zip(b) {
        m = m.max(x.abs_diff(y));
    }
    m
}

/// Integer luma, ITU-R BT.601 weights in 8-bit fixed point.
#[inline]
pub(crate) fn luma(px: &[u8]) -> u8 {
    if px.len() == 1 {
        px[0]
    } else {
        ((77 * px[0] as u32 + 150 * px[1] as u32 + 29 * px[2] as u32 + 128) >> 8) as u8
    }
}

/// Copies a frame's channels into a contiguous `w * h * cn` buffer.
pub(crate) fn copy_frame(frame: crate::Frame<'_>, dst: &mut Vec<u8>) {
    dst.clear();
    for y in 0..frame.height() {
        dst.extend_from_slice(frame.row(y));
    }
}

#[cfg(test)]
mod tests {
    use super::{copy_frame, linf, luma};
    use imaging::{Border, Image, ImageMut, ImageRef};
    use proptest::prelude::*;

    /// Thresholds `score` (row-major, `w * h`) with hysteresis: a pixel is
    /// foreground if its score is >= `high`, or >= `low` and 8-connected through
    /// such pixels to one >= `high`. With `low >= high` it is a plain threshold.
    fn hysteresis(
        score: &[f32],
        w: usize,
        h: usize,
        high: f32,
        low: f32,
        mut mask: ImageMut<'_, u8>,
        stack: &mut Vec<(usize, usize)>,
    ) {
        for y in 0..h {
            let s = &score[y * w..(y + 1) * w];
            for (m, &v) in mask.row_mut(y).iter_mut().zip(s) {
                *m = if v >= high { 255 } else { 0 };
            }
        }
        if low >= high {
            return;
        }
        stack.clear();
        for y in 0..h {
            for x in 0..w {
                if mask.row(y)[x] == 255 {
                    stack.push((x, y));
                }
            }
        }
        while let Some((x, y)) = stack.pop() {
            for ny in y.saturating_sub(1)..(y + 2).min(h) {
                for nx in x.saturating_sub(1)..(x + 2).min(w) {
                    if mask.row(ny)[nx] == 0 && score[ny * w + nx] >= low {
                        mask.row_mut(ny)[nx] = 255;
                        stack.push((nx, ny));
                    }
                }
            }
        }
    }

    /// Binary 3x3 majority (the median of a 0/255 mask), borders replicated,
    /// from `src` into `dst` (both `w * h`).
    fn majority3x3(src: &[u8], w: usize, h: usize, dst: &mut [u8]) {
        for y in 0..h {
            let rows = [y.saturating_sub(1), y, (y + 1).min(h - 1)];
            for x in 0..w {
                let cols = [x.saturating_sub(1), x, (x + 1).min(w - 1)];
                let mut n = 0;
                for &r in &rows {
                    for &c in &cols {
                        n += (src[r * w + c] != 0) as u32;
                    }
                }
                dst[y * w + x] = if n >= 5 { 255 } else { 0 };
            }
        }
    }

    /// Sobel gradient magnitude |gx| + |gy| (L1, 0..=2040) of a gray image,
    /// borders replicated.
    fn sobel_l1(gray: &[u8], w: usize, h: usize, out: &mut [u16]) {
        let at = |x: usize, y: usize| gray[y * w + x] as i32;
        for y in 0..h {
            let (ya, yb) = (y.saturating_sub(1), (y + 1).min(h - 1));
            for x in 0..w {
                let (xa, xb) = (x.saturating_sub(1), (x + 1).min(w - 1));
                let gx = (at(xb, ya) + 2 * at(xb, y) + at(xb, yb))
                    - (at(xa, ya) + 2 * at(xa, y) + at(xa, yb));
                let gy = (at(xa, yb) + 2 * at(x, yb) + at(xb, yb))
                    - (at(xa, ya) + 2 * at(x, ya) + at(xb, ya));
                out[y * w + x] = (gx.abs() + gy.abs()) as u16;
            }
        }
    }

    /// A random-ish image from a seed (xorshift), values `0..levels` scaled.
    fn noise(w: usize, h: usize, seed: u64, binary: bool) -> Vec<u8> {
        let mut z = seed | 1;
        (0..w * h)
            .map(|_| {
                z ^= z << 13;
                z ^= z >> 7;
                z ^= z << 17;
                if binary {
                    if z.is_multiple_of(3) { 255 } else { 0 }
                } else {
                    (z % 256) as u8
                }
            })
            .collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        #[test]
        fn median3_of_a_binary_mask_is_the_majority_vote(w in 1usize..20, h in 1usize..20, seed: u64) {
            let src = noise(w, h, seed, true);
            let mut vote = vec![0u8; w * h];
            majority3x3(&src, w, h, &mut vote);
            let img = ImageRef::from_slice(&src, w, h, w).unwrap();
            let med = imaging::filter::median_blur(img, 3, Border::Replicate).unwrap();
            prop_assert_eq!(med.as_slice(), &vote[..]);
        }

        #[test]
        fn imaging_sobel_l1_matches(w in 1usize..20, h in 1usize..20, seed: u64) {
            let g = noise(w, h, seed, false);
            let mut ours = vec![0u16; w * h];
            sobel_l1(&g, w, h, &mut ours);
            let img = ImageRef::from_slice(&g, w, h, w).unwrap();
            let gx = imaging::edges::sobel(img, 1, 0, 3, Border::Replicate).unwrap();
            let gy = imaging::edges::sobel(img, 0, 1, 3, Border::Replicate).unwrap();
            let theirs: Vec<u16> = gx.as_slice().iter().zip(gy.as_slice())
                .map(|(a, b)| a.unsigned_abs() + b.unsigned_abs()).collect();
            prop_assert_eq!(theirs, ours);
        }

        #[test]
        fn imaging_hysteresis_with_prev_float_matches(w in 1usize..16, h in 1usize..16, seed: u64, lo in 1u8..60, hi in 1u8..120) {
            let s: Vec<f32> = noise(w, h, seed, false).iter().map(|&v| (v / 2) as f32).collect();
            let (high, low) = (hi as f32, lo as f32);
            let mut m = Image::<u8>::new(w, h).unwrap();
            let mut st = Vec::new();
            hysteresis(&s, w, h, high, low, m.as_mut(), &mut st);
            let below = |t: f32| f32::from_bits(t.to_bits() - 1);
            let img = ImageRef::from_slice(&s, w, h, w).unwrap();
            let theirs = imaging::threshold::hysteresis_threshold(img, below(low.min(high)), below(high)).unwrap();
            prop_assert_eq!(theirs.as_slice(), m.as_slice());
        }
    }

    /// `hysteresis_threshold` keeps `> t`; detection's rule is `>= t`, which
    /// for a positive float is exactly `> prev(t)` (as `median.rs` calls it).
    fn hysteresis_ge(s: &[f32], w: usize, h: usize, high: f32, low: f32) -> Vec<u8> {
        let below = |t: f32| f32::from_bits(t.to_bits() - 1);
        let img = ImageRef::from_slice(s, w, h, w).unwrap();
        imaging::threshold::hysteresis_threshold(img, below(low.min(high)), below(high))
            .unwrap()
            .into_vec()
    }

    #[test]
    fn hysteresis_grows_only_from_strong_seeds() {
        // 1x7 scores: a weak run connected to a strong pixel, and an isolated
        // weak run, which stays background; a score equal to a threshold
        // passes it (`>=`).
        let s = [0.0, 4.0, 5.0, 10.0, 0.0, 5.0, 5.0];
        assert_eq!(
            hysteresis_ge(&s, 7, 1, 10.0, 4.0),
            [0, 255, 255, 255, 0, 0, 0]
        );
        // low >= high: a plain threshold at high.
        assert_eq!(hysteresis_ge(&s, 7, 1, 10.0, 10.0), [0, 0, 0, 255, 0, 0, 0]);
        // Growth is 8-connected: a diagonal weak neighbour joins.
        let d = [20.0, 0.0, 0.0, 5.0];
        assert_eq!(hysteresis_ge(&d, 2, 2, 10.0, 4.0), [255, 0, 0, 255]);
    }

    #[test]
    fn median3_removes_specks_and_fills_pinholes() {
        let med = |v: Vec<u8>| {
            let img = Image::from_vec(5, 5, v).unwrap();
            imaging::filter::median_blur(img.as_ref(), 3, Border::Replicate)
                .unwrap()
                .into_vec()
        };
        let mut speck = vec![0u8; 25];
        speck[2 * 5 + 2] = 255;
        assert!(med(speck).iter().all(|&v| v == 0));
        let mut pinhole = vec![255u8; 25];
        pinhole[2 * 5 + 2] = 0;
        assert!(med(pinhole).iter().all(|&v| v == 255));
    }

    #[test]
    fn sobel_l1_of_a_step() {
        // Vertical step 0 | 100 between x = 1 and x = 2, 3 rows: on both
        // sides of the step the 3x3 Sobel x kernel sees (1 + 2 + 1) * 100 =
        // 400 and the y kernel 0; at the replicated borders both vanish.
        let g = Image::from_fn(4, 3, |x, _| if x >= 2 { 100u8 } else { 0 }).unwrap();
        let gx = imaging::edges::sobel(g.as_ref(), 1, 0, 3, Border::Replicate).unwrap();
        let gy = imaging::edges::sobel(g.as_ref(), 0, 1, 3, Border::Replicate).unwrap();
        for y in 0..3 {
            let l1: Vec<u16> = gx
                .row(y)
                .iter()
                .zip(gy.row(y))
                .map(|(a, b)| a.unsigned_abs() + b.unsigned_abs())
                .collect();
            assert_eq!(l1, [0, 400, 400, 0], "row {y}");
        }
    }

    #[test]
    fn linf_is_the_largest_channel_difference() {
        assert_eq!(linf(&[10, 200, 30], &[20, 100, 30]), 100);
        assert_eq!(linf(&[10, 200, 30], &[10, 200, 30]), 0);
        assert_eq!(linf(&[0], &[255]), 255);
        assert_eq!(linf(&[255], &[0]), 255);
        assert_eq!(linf(&[7, 7, 7], &[7, 7, 9]), 2);
    }

    proptest! {
        /// L-infinity: symmetric, zero exactly on equal pixels, at least every
        /// channel's difference and equal to one of them.
        #[test]
        fn linf_properties(a: [u8; 3], b: [u8; 3]) {
            let d = linf(&a, &b);
            prop_assert_eq!(d, linf(&b, &a));
            prop_assert_eq!(d == 0, a == b);
            let diffs: Vec<u8> = a.iter().zip(&b).map(|(x, y)| x.abs_diff(*y)).collect();
            prop_assert!(diffs.iter().all(|&c| c <= d));
            prop_assert!(diffs.contains(&d));
        }

        /// BT.601 luma 0.299 R + 0.587 G + 0.114 B: the 8-bit weights
        /// 77/150/29 sum to 256, so a gray pixel keeps its value exactly;
        /// their error (at most 0.0018 per unit, i.e. 0.46 at 255) plus the
        /// rounding (0.5) keeps any pixel within 1 of the exact formula.
        #[test]
        fn luma_is_bt601_within_one(r: u8, g: u8, b: u8) {
            let exact = 0.299 * r as f64 + 0.587 * g as f64 + 0.114 * b as f64;
            let l = luma(&[r, g, b]);
            prop_assert!((l as f64 - exact).abs() <= 1.0, "{} vs {}", l, exact);
            prop_assert_eq!(luma(&[r, r, r]), r);
            prop_assert_eq!(luma(&[g]), g);
        }
    }

    #[test]
    fn copy_frame_packs_strided_rows() {
        // 3x2 views into 5-wide images (stride 5): only the viewed pixels are
        // copied, row after row, and the buffer's old content is dropped.
        let gray = Image::from_fn(5, 2, |x, y| (10 * y + x) as u8).unwrap();
        let v = gray.view(imaging::Rect::new(1, 0, 3, 2)).unwrap();
        let mut dst = vec![99u8; 17];
        copy_frame(v.into(), &mut dst);
        assert_eq!(dst, [1, 2, 3, 11, 12, 13]);
        let rgb = Image::from_fn(5, 2, |x, y| [(10 * y + x) as u8, 100, 200]).unwrap();
        let v = rgb.view(imaging::Rect::new(2, 0, 3, 2)).unwrap();
        copy_frame(v.into(), &mut dst);
        assert_eq!(
            dst,
            [
                2, 100, 200, 3, 100, 200, 4, 100, 200, 12, 100, 200, 13, 100, 200, 14, 100, 200
            ]
        );
    }
}
