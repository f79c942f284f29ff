//! Small per-pixel helpers: colour distance, luma, frame copy. Filters
//! (median, Sobel, hysteresis) come from `imaging`; the tests below keep the
//! former stand-ins as references and check imaging's kernels agree.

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
                    if z % 3 == 0 { 255 } else { 0 }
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

    #[test]
    fn hysteresis_grows_only_from_strong_seeds() {
        // 1x7 scores: weak run connected to a strong pixel, and an isolated weak run.
        let s = [0.0, 5.0, 5.0, 20.0, 0.0, 5.0, 5.0];
        let mut m = Image::<u8>::new(7, 1).unwrap();
        let mut st = Vec::new();
        hysteresis(&s, 7, 1, 10.0, 4.0, m.as_mut(), &mut st);
        assert_eq!(m.as_slice(), &[0, 255, 255, 255, 0, 0, 0]);
        hysteresis(&s, 7, 1, 10.0, 10.0, m.as_mut(), &mut st);
        assert_eq!(m.as_slice(), &[0, 0, 0, 255, 0, 0, 0]);
    }

    #[test]
    fn majority_removes_specks_and_fills_pinholes() {
        let w = 5;
        let mut src = vec![0u8; 25];
        src[2 * w + 2] = 255; // isolated speck
        let mut dst = vec![0u8; 25];
        majority3x3(&src, w, 5, &mut dst);
        assert!(dst.iter().all(|&v| v == 0));
        let mut full = vec![255u8; 25];
        full[2 * w + 2] = 0; // pinhole
        majority3x3(&full, w, 5, &mut dst);
        assert!(dst.iter().all(|&v| v == 255));
    }

    #[test]
    fn sobel_of_a_step() {
        // Vertical step 0 | 100 between x = 1 and x = 2.
        let g: Vec<u8> = (0..12).map(|i| if i % 4 >= 2 { 100 } else { 0 }).collect();
        let mut o = vec![0u16; 12];
        sobel_l1(&g, 4, 3, &mut o);
        assert_eq!(&o[4..8], &[0, 400, 400, 0]);
    }
}
