//! Small shared kernels: per-pixel colour distance, hysteresis, binary
//! majority filter, luma and Sobel magnitude. Internal for now; the
//! shared imaging filters replace them when the crates are merged.

use imaging::ImageMut;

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

/// Thresholds `score` (row-major, `w * h`) with hysteresis: a pixel is
/// foreground if its score is >= `high`, or >= `low` and 8-connected through
/// such pixels to one >= `high`. With `low >= high` it is a plain threshold.
pub(crate) fn hysteresis(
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
pub(crate) fn majority3x3(src: &[u8], w: usize, h: usize, dst: &mut [u8]) {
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
pub(crate) fn sobel_l1(gray: &[u8], w: usize, h: usize, out: &mut [u16]) {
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

/// Copies a frame's channels into a contiguous `w * h * cn` buffer.
pub(crate) fn copy_frame(frame: crate::Frame<'_>, dst: &mut Vec<u8>) {
    dst.clear();
    for y in 0..frame.height() {
        dst.extend_from_slice(frame.row(y));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use imaging::Image;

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
