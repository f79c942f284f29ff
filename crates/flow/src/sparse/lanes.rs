//! The Lucas-Kanade inner loops over eight `f32` lanes, written once over
//! [`Lanes`] and built twice: [`Portable`] (arrays of 8, what a CPU without
//! AVX2 runs) and, on x86-64, [`Avx`] (`__m256` intrinsics, run inside the
//! AVX2 build of the tracker). Both do the same operations in the same order
//! (a multiply then an add, never a fused multiply-add; lane `k` of an
//! accumulator holds the window columns `= k mod 8`, reduced by
//! [`hsum`](super::patch::hsum)), so the two builds give bit-identical
//! results, equal to the scalar kernels of [`patch`](super::patch) they
//! replace in the tracker (the tests check both).
//!
//! Why explicit lanes: the compiler vectorised the fused bilinear
//! mismatch of `patch::mismatch_fused` into 128-bit pieces with lane
//! shuffles and stack spills; written over whole `__m256` vectors the loop
//! is loads, multiplies and adds only.
//!
//! The kernels read a window whose top-left integer sample is `(ix, iy)`
//! of a padded level buffer (see [`in_buffer`]); patches are `win` rows of
//! `stride` (a multiple of 8) values with zero tails, as
//! [`sample_patch`](super::patch::sample_patch) writes them.

use imaging::Image;

use super::patch::hsum;

/// Eight `f32` lanes and the few operations the kernels need.
pub(crate) trait Lanes: Copy {
    /// Every lane `v`.
    fn splat(v: f32) -> Self;
    /// `s[i..i + 8]` (panics past the end).
    fn load(s: &[f32], i: usize) -> Self;
    /// `s[i..i + 8]` converted to `f32` (exact; panics past the end).
    fn load_u8(s: &[u8], i: usize) -> Self;
    /// `s[i..i + 8]` converted to `f32` (exact; panics past the end).
    fn load_i16(s: &[i16], i: usize) -> Self;
    /// Writes the lanes to `s[i..i + 8]` (panics past the end).
    fn store(self, s: &mut [f32], i: usize);
    /// Lane-wise `self + o`.
    fn add(self, o: Self) -> Self;
    /// Lane-wise `self - o`.
    fn sub(self, o: Self) -> Self;
    /// Lane-wise `self * o`.
    fn mul(self, o: Self) -> Self;
    /// Lane-wise `|self|` (the sign bit cleared).
    fn abs(self) -> Self;
    /// Lane-wise bitwise and with a mask whose lanes are all ones or all
    /// zeros (keeps or zeroes a lane, `+0.0` either way for a zeroed one).
    fn and(self, mask: Self) -> Self;
    /// The lanes, lane 0 first.
    fn to_array(self) -> [f32; 8];
}

/// The portable build: an array of 8 (the compiler vectorises what it can).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Portable([f32; 8]);

impl Portable {
    #[inline(always)]
    fn map2(self, o: Self, f: impl Fn(f32, f32) -> f32) -> Self {
        Portable(std::array::from_fn(|k| f(self.0[k], o.0[k])))
    }
}

impl Lanes for Portable {
    #[inline(always)]
    fn splat(v: f32) -> Self {
        Portable([v; 8])
    }
    #[inline(always)]
    fn load(s: &[f32], i: usize) -> Self {
        let a = &s[i..i + 8];
        Portable(std::array::from_fn(|k| a[k]))
    }
    #[inline(always)]
    fn load_u8(s: &[u8], i: usize) -> Self {
        let a = &s[i..i + 8];
        Portable(std::array::from_fn(|k| a[k] as f32))
    }
    #[inline(always)]
    fn load_i16(s: &[i16], i: usize) -> Self {
        let a = &s[i..i + 8];
        Portable(std::array::from_fn(|k| a[k] as f32))
    }
    #[inline(always)]
    fn store(self, s: &mut [f32], i: usize) {
        s[i..i + 8].copy_from_slice(&self.0);
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        self.map2(o, |a, b| a + b)
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        self.map2(o, |a, b| a - b)
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        self.map2(o, |a, b| a * b)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Portable(self.0.map(f32::abs))
    }
    #[inline(always)]
    fn and(self, mask: Self) -> Self {
        self.map2(mask, |a, m| f32::from_bits(a.to_bits() & m.to_bits()))
    }
    #[inline(always)]
    fn to_array(self) -> [f32; 8] {
        self.0
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx::Avx;

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::Lanes;
    use std::arch::x86_64::*;

    /// The AVX build: one `__m256`. Crate-private and used only inside
    /// functions compiled with `#[target_feature(enable = "avx2")]` that run
    /// after the CPU check (`pyr_lk::track_chunk`): that is what makes the
    /// intrinsics below sound to execute. The methods are
    /// `#[inline(always)]`, so they are compiled into those functions.
    #[derive(Debug, Clone, Copy)]
    pub(crate) struct Avx(__m256);

    impl Lanes for Avx {
        #[inline(always)]
        fn splat(v: f32) -> Self {
            // SAFETY: only run where the CPU has AVX (see the type's docs).
            Avx(unsafe { _mm256_set1_ps(v) })
        }
        #[inline(always)]
        fn load(s: &[f32], i: usize) -> Self {
            let a = &s[i..i + 8];
            // SAFETY: `a` is 8 readable f32 (unaligned load); AVX as above.
            Avx(unsafe { _mm256_loadu_ps(a.as_ptr()) })
        }
        #[inline(always)]
        fn load_u8(s: &[u8], i: usize) -> Self {
            let a = &s[i..i + 8];
            // SAFETY: `a` is 8 readable bytes (`loadl` reads 8); AVX2 as above.
            Avx(unsafe {
                let v = _mm_loadl_epi64(a.as_ptr() as *const __m128i);
                _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(v))
            })
        }
        #[inline(always)]
        fn load_i16(s: &[i16], i: usize) -> Self {
            let a = &s[i..i + 8];
            // SAFETY: `a` is 16 readable bytes (unaligned load); AVX2 as above.
            Avx(unsafe {
                let v = _mm_loadu_si128(a.as_ptr() as *const __m128i);
                _mm256_cvtepi32_ps(_mm256_cvtepi16_epi32(v))
            })
        }
        #[inline(always)]
        fn store(self, s: &mut [f32], i: usize) {
            let a = &mut s[i..i + 8];
            // SAFETY: `a` is 8 writable f32 (unaligned store); AVX as above.
            unsafe { _mm256_storeu_ps(a.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            // SAFETY: AVX as above.
            Avx(unsafe { _mm256_add_ps(self.0, o.0) })
        }
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            // SAFETY: AVX as above.
            Avx(unsafe { _mm256_sub_ps(self.0, o.0) })
        }
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            // SAFETY: AVX as above.
            Avx(unsafe { _mm256_mul_ps(self.0, o.0) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            // SAFETY: AVX as above.
            Avx(unsafe { _mm256_andnot_ps(_mm256_set1_ps(-0.0), self.0) })
        }
        #[inline(always)]
        fn and(self, mask: Self) -> Self {
            // SAFETY: AVX as above.
            Avx(unsafe { _mm256_and_ps(self.0, mask.0) })
        }
        #[inline(always)]
        fn to_array(self) -> [f32; 8] {
            let mut a = [0f32; 8];
            // SAFETY: `a` is 8 writable f32; AVX as above.
            unsafe { _mm256_storeu_ps(a.as_mut_ptr(), self.0) };
            a
        }
    }
}

/// A window's place in a padded level buffer: the top-left integer sample
/// `(ix, iy)` (buffer coordinates) and the bilinear weights `(1-a)(1-b),
/// a(1-b), (1-a)b, ab` of the fractional offset `(a, b)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Window {
    ix: usize,
    iy: usize,
    w: [f32; 4],
}

/// The [`Window`] whose top-left sample is at `(x0, y0)` (interior
/// coordinates) of a buffer of `pw x ph` samples with a border of `pad`,
/// if every sample the kernels read (rows of `stride + 1`, `win + 1` rows)
/// lies in it; `None` otherwise (NaN included): the caller then takes the
/// per-pixel border path. The weights are those of
/// [`sample_patch`](super::patch::sample_patch).
#[inline(always)]
pub(crate) fn in_buffer(
    (pw, ph): (usize, usize),
    pad: usize,
    x0: f32,
    y0: f32,
    win: usize,
    stride: usize,
) -> Option<Window> {
    let (fx, fy) = (x0.floor() + pad as f32, y0.floor() + pad as f32);
    if !(fx >= 0.0 && fy >= 0.0 && (fx as usize) + stride < pw && (fy as usize) + win < ph) {
        return None;
    }
    let (a, b) = (x0 - x0.floor(), y0 - y0.floor());
    Some(Window {
        ix: fx as usize,
        iy: fy as usize,
        w: [(1.0 - a) * (1.0 - b), a * (1.0 - b), (1.0 - a) * b, a * b],
    })
}

/// The all-ones / all-zeros mask of the last vector of a patch row: lane
/// `k` kept iff column `stride - 8 + k` is inside the window.
#[inline(always)]
fn tail_mask<L: Lanes>(win: usize, stride: usize) -> L {
    let mut m = [0f32; 8];
    for (k, m) in m.iter_mut().enumerate() {
        if stride - 8 + k < win {
            *m = f32::from_bits(u32::MAX);
        }
    }
    L::load(&m, 0)
}

/// Bilinear samples `c..c + 8` of the row pair `r0, r1` (each starting at
/// the window's first column), loaded by `load` (as `f32`): `((w00 r0 +
/// w01 r0') + w10 r1) + w11 r1'`, the order of `sample_patch`.
#[inline(always)]
fn bilerp<L: Lanes, T>(r0: &[T], r1: &[T], c: usize, w: &[L; 4], load: fn(&[T], usize) -> L) -> L {
    w[0].mul(load(r0, c))
        .add(w[1].mul(load(r0, c + 1)))
        .add(w[2].mul(load(r1, c)))
        .add(w[3].mul(load(r1, c + 1)))
}

/// The rows `iy + j` and `iy + j + 1` of `img` from column `ix`, `stride +
/// 1` samples each.
#[inline(always)]
fn rows<'a, T: imaging::Pixel>(
    img: &'a Image<T>,
    win: &Window,
    j: usize,
    stride: usize,
) -> (&'a [T], &'a [T]) {
    let pw = img.width();
    let s = img.as_slice();
    let o = (win.iy + j) * pw + win.ix;
    (&s[o..o + stride + 1], &s[o + pw..o + pw + stride + 1])
}

/// A level in the tracker's compact storage: padded 8-bit intensities and
/// raw `i16` Scharr sums (32 times the derivative), as
/// `frame_pyramid::CompactLevel` holds them.
pub(crate) type Sources<'a> = (&'a Image<u8>, &'a Image<i16>, &'a Image<i16>);

/// Samples the previous frame's patch and its gradients at `at` into `i`,
/// `gx`, `gy` (`win` rows of `stride`, zero tails) and returns the
/// spatial-gradient matrix `(sum gx^2, sum gx gy, sum gy^2)`: what
/// `sample_patch` three times then `gradient_matrix` compute on the `f32`
/// level (intensities, derivatives = raw / 32), in one pass. The raw sums
/// are interpolated then scaled by `1/32`: a power of two, so exactly the
/// interpolation of the scaled values.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn template<L: Lanes>(
    (im, gxm, gym): Sources<'_>,
    at: &Window,
    win: usize,
    stride: usize,
    i: &mut [f32],
    gx: &mut [f32],
    gy: &mut [f32],
) -> (f32, f32, f32) {
    debug_assert!(stride.is_multiple_of(8) && stride >= win && i.len() == win * stride);
    let src = (im, gxm, gym);
    match stride / 8 {
        1 => return template_rows::<L, 1>(src, at, win, i, gx, gy),
        2 => return template_rows::<L, 2>(src, at, win, i, gx, gy),
        3 => return template_rows::<L, 3>(src, at, win, i, gx, gy),
        4 => return template_rows::<L, 4>(src, at, win, i, gx, gy),
        _ => {}
    }
    let w = at.w.map(L::splat);
    let mask = tail_mask::<L>(win, stride);
    let zero = L::splat(0.0);
    let inv_gain = L::splat(1.0 / 32.0);
    let (mut xx, mut xy, mut yy) = (zero, zero, zero);
    for j in 0..win {
        let (a0, a1) = rows(im, at, j, stride);
        let (b0, b1) = rows(gxm, at, j, stride);
        let (c0, c1) = rows(gym, at, j, stride);
        let o = j * stride;
        let mut c = 0;
        while c < stride {
            let mut iv = bilerp(a0, a1, c, &w, L::load_u8);
            let mut xv = bilerp(b0, b1, c, &w, L::load_i16).mul(inv_gain);
            let mut yv = bilerp(c0, c1, c, &w, L::load_i16).mul(inv_gain);
            if c + 8 == stride {
                (iv, xv, yv) = (iv.and(mask), xv.and(mask), yv.and(mask));
            }
            iv.store(i, o + c);
            xv.store(gx, o + c);
            yv.store(gy, o + c);
            xx = xx.add(xv.mul(xv));
            xy = xy.add(xv.mul(yv));
            yy = yy.add(yv.mul(yv));
            c += 8;
        }
    }
    (
        hsum(&xx.to_array()),
        hsum(&xy.to_array()),
        hsum(&yy.to_array()),
    )
}

/// The `CH` vector pairs `(s[o + 8k..], s[o + 8k + 1..])`, `k < CH`, of
/// the row starting at `s[o]`, converted by `load`: one row of a window's
/// bilinear taps (a plain function, not a closure, so it is compiled into
/// the AVX2 build with its intrinsics).
#[inline(always)]
fn pairs<L: Lanes, T, const CH: usize>(
    s: &[T],
    o: usize,
    load: fn(&[T], usize) -> L,
) -> [(L, L); CH] {
    let r = &s[o..o + 8 * CH + 1];
    let z = L::splat(0.0);
    let mut v = [(z, z); CH];
    for (k, v) in v.iter_mut().enumerate() {
        *v = (load(r, 8 * k), load(r, 8 * k + 1));
    }
    v
}

/// `((w00 a + w01 b) + w10 c) + w11 d` for the upper pair `(a, b)` and the
/// lower pair `(c, d)`: [`bilerp`]'s order.
#[inline(always)]
fn lerp<L: Lanes>(w: &[L; 4], (a, b): (L, L), (c, d): (L, L)) -> L {
    w[0].mul(a)
        .add(w[1].mul(b))
        .add(w[2].mul(c))
        .add(w[3].mul(d))
}

/// [`template`] for rows of exactly `CH` vectors, as [`mismatch_rows`]:
/// unrolled rows, each source row loaded and converted once. The same
/// operations in the same order as the general loop.
#[inline(always)]
fn template_rows<L: Lanes, const CH: usize>(
    (im, gxm, gym): Sources<'_>,
    at: &Window,
    win: usize,
    i: &mut [f32],
    gx: &mut [f32],
    gy: &mut [f32],
) -> (f32, f32, f32) {
    let stride = 8 * CH;
    let w = at.w.map(L::splat);
    let mask = tail_mask::<L>(win, stride);
    let zero = L::splat(0.0);
    let inv_gain = L::splat(1.0 / 32.0);
    let (mut xx, mut xy, mut yy) = (zero, zero, zero);
    let pw = im.width();
    let (si, sx, sy) = (im.as_slice(), gxm.as_slice(), gym.as_slice());
    let row0 = at.iy * pw + at.ix;
    let mut upper = (
        pairs::<L, u8, CH>(si, row0, L::load_u8),
        pairs::<L, i16, CH>(sx, row0, L::load_i16),
        pairs::<L, i16, CH>(sy, row0, L::load_i16),
    );
    for j in 0..win {
        let o1 = row0 + (j + 1) * pw;
        let lower = (
            pairs::<L, u8, CH>(si, o1, L::load_u8),
            pairs::<L, i16, CH>(sx, o1, L::load_i16),
            pairs::<L, i16, CH>(sy, o1, L::load_i16),
        );
        let o = j * stride;
        let (io, xo, yo) = (
            &mut i[o..o + 8 * CH],
            &mut gx[o..o + 8 * CH],
            &mut gy[o..o + 8 * CH],
        );
        for k in 0..CH {
            let mut iv = lerp(&w, upper.0[k], lower.0[k]);
            let mut xv = lerp(&w, upper.1[k], lower.1[k]).mul(inv_gain);
            let mut yv = lerp(&w, upper.2[k], lower.2[k]).mul(inv_gain);
            if k + 1 == CH {
                (iv, xv, yv) = (iv.and(mask), xv.and(mask), yv.and(mask));
            }
            iv.store(io, 8 * k);
            xv.store(xo, 8 * k);
            yv.store(yo, 8 * k);
            xx = xx.add(xv.mul(xv));
            xy = xy.add(xv.mul(yv));
            yy = yy.add(yv.mul(yv));
        }
        upper = lower;
    }
    (
        hsum(&xx.to_array()),
        hsum(&xy.to_array()),
        hsum(&yy.to_array()),
    )
}

/// The mismatch vector `(sum (J - i) gx, sum (J - i) gy)` of one step,
/// `J` sampled bilinearly at `at` on the fly: `patch::mismatch_fused`.
/// The tail samples of `J` meet zero gradients, so they add nothing.
#[inline(always)]
pub(crate) fn mismatch<L: Lanes>(
    jm: &Image<u8>,
    at: &Window,
    win: usize,
    stride: usize,
    (i, gx, gy): (&[f32], &[f32], &[f32]),
) -> (f32, f32) {
    debug_assert!(stride.is_multiple_of(8) && i.len() == win * stride);
    let p = (i, gx, gy);
    match stride / 8 {
        1 => return mismatch_rows::<L, 1>(jm, at, win, p),
        2 => return mismatch_rows::<L, 2>(jm, at, win, p),
        3 => return mismatch_rows::<L, 3>(jm, at, win, p),
        4 => return mismatch_rows::<L, 4>(jm, at, win, p),
        _ => {}
    }
    let w = at.w.map(L::splat);
    let zero = L::splat(0.0);
    let (mut bx, mut by) = (zero, zero);
    for j in 0..win {
        let (r0, r1) = rows(jm, at, j, stride);
        let o = j * stride;
        let mut c = 0;
        while c < stride {
            let d = bilerp(r0, r1, c, &w, L::load_u8).sub(L::load(i, o + c));
            bx = bx.add(d.mul(L::load(gx, o + c)));
            by = by.add(d.mul(L::load(gy, o + c)));
            c += 8;
        }
    }
    (hsum(&bx.to_array()), hsum(&by.to_array()))
}

/// [`mismatch`] for rows of exactly `CH` vectors (windows up to 32 wide):
/// the loop over a row unrolled (the slice lengths are constants, so the
/// bounds checks go), and each row of `J` loaded and converted once, not
/// twice (row `j + 1`'s two shifted vectors are kept for the next row,
/// where they are the upper pair). The same operations in the same order
/// as the general loop, so the same sums.
#[inline(always)]
fn mismatch_rows<L: Lanes, const CH: usize>(
    jm: &Image<u8>,
    at: &Window,
    win: usize,
    (i, gx, gy): (&[f32], &[f32], &[f32]),
) -> (f32, f32) {
    let stride = 8 * CH;
    let w = at.w.map(L::splat);
    let zero = L::splat(0.0);
    let (mut bx, mut by) = (zero, zero);
    let pw = jm.width();
    let s = jm.as_slice();
    let row0 = at.iy * pw + at.ix;
    let mut upper = pairs::<L, u8, CH>(s, row0, L::load_u8);
    for j in 0..win {
        let lower = pairs::<L, u8, CH>(s, row0 + (j + 1) * pw, L::load_u8);
        let o = j * stride;
        let (ir, xr, yr) = (&i[o..o + 8 * CH], &gx[o..o + 8 * CH], &gy[o..o + 8 * CH]);
        for k in 0..CH {
            let jv = lerp(&w, upper[k], lower[k]);
            let dv = jv.sub(L::load(ir, 8 * k));
            bx = bx.add(dv.mul(L::load(xr, 8 * k)));
            by = by.add(dv.mul(L::load(yr, 8 * k)));
        }
        upper = lower;
    }
    (hsum(&bx.to_array()), hsum(&by.to_array()))
}

/// `sum |J - i|` over the window, `J` sampled at `at` (its tail zeroed, as
/// `sample_patch` does, so the tail adds `|0 - 0|`): `sample_patch` then
/// `patch::abs_diff_sum`.
#[inline(always)]
pub(crate) fn abs_residual<L: Lanes>(
    jm: &Image<u8>,
    at: &Window,
    win: usize,
    stride: usize,
    i: &[f32],
) -> f32 {
    let w = at.w.map(L::splat);
    let mask = tail_mask::<L>(win, stride);
    let mut s = L::splat(0.0);
    for j in 0..win {
        let (r0, r1) = rows(jm, at, j, stride);
        let o = j * stride;
        let mut c = 0;
        while c < stride {
            let mut jv = bilerp(r0, r1, c, &w, L::load_u8);
            if c + 8 == stride {
                jv = jv.and(mask);
            }
            s = s.add(jv.sub(L::load(i, o + c)).abs());
            c += 8;
        }
    }
    hsum(&s.to_array())
}

#[cfg(test)]
mod tests {
    use super::super::patch::{
        abs_diff_sum, gradient_matrix, mismatch_fused, padded_stride, sample_patch,
    };
    use super::*;
    use imaging::Border;

    /// Runs `f` with the portable lanes, and with the AVX lanes inside an
    /// AVX2 function where the CPU has AVX2.
    fn each_build<R: PartialEq + std::fmt::Debug>(f: impl Fn(bool) -> R) -> R {
        let p = f(false);
        if imaging::simd::avx2_available() {
            assert_eq!(f(true), p, "AVX and portable lanes differ");
        }
        p
    }

    /// The lane kernels on the compact storage (`u8` intensities, raw `i16`
    /// Scharr sums) equal the scalar kernels of `patch` on the same level in
    /// `f32` (intensities, sums / 32) bit for bit (same operations, same
    /// order), on non-dyadic offsets where any change of order would show, for several window widths (tails of
    /// 0 to 7 lanes).
    #[test]
    fn lane_kernels_equal_the_scalar_kernels() {
        let byte = |x: usize, y: usize, s: usize| ((x * 37 + y * 91 + s * 13 + x * y) % 251) as u8;
        let raw = |x: usize, y: usize, s: usize| byte(x, y, s) as i16 * 16 - 2000;
        let (pw, ph) = (70, 60);
        let im8 = Image::<u8>::from_fn(pw, ph, |x, y| byte(x, y, 0)).unwrap();
        let gx16 = Image::<i16>::from_fn(pw, ph, |x, y| raw(x, y, 1)).unwrap();
        let gy16 = Image::<i16>::from_fn(pw, ph, |x, y| raw(x, y, 2)).unwrap();
        let jm8 = Image::<u8>::from_fn(pw, ph, |x, y| byte(x, y, 3)).unwrap();
        let im = im8.map(|v| v as f32);
        let gxm = gx16.map(|v| v as f32 / 32.0);
        let gym = gy16.map(|v| v as f32 / 32.0);
        let jm = jm8.map(|v| v as f32);
        let pad = 3;
        for win in [3usize, 7, 8, 9, 15, 21, 31, 33, 41] {
            let stride = padded_stride(win);
            let n = win * stride;
            for &(x0, y0, u0, v0) in &[
                (4.3f32, 5.7f32, 6.1f32, 4.9f32),
                (10.01, 3.999, 9.5, 2.25),
                (1.0, 2.0, 1.75, 2.6),
            ] {
                let (mut i, mut gx, mut gy, mut j) =
                    (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                sample_patch(&im, pad, x0, y0, win, stride, Border::Reflect101, &mut i);
                sample_patch(&gxm, pad, x0, y0, win, stride, Border::Zero, &mut gx);
                sample_patch(&gym, pad, x0, y0, win, stride, Border::Zero, &mut gy);
                let g = gradient_matrix(&gx, &gy);
                let b = mismatch_fused(&jm, pad, u0, v0, win, stride, &i, &gx, &gy).unwrap();
                sample_patch(&jm, pad, u0, v0, win, stride, Border::Reflect101, &mut j);
                let e = abs_diff_sum(&j, &i);
                let at = in_buffer(im.dims(), pad, x0, y0, win, stride).unwrap();
                let jt = in_buffer(jm.dims(), pad, u0, v0, win, stride).unwrap();
                let got = each_build(|avx| {
                    let (mut i2, mut gx2, mut gy2) = (vec![1.0; n], vec![1.0; n], vec![1.0; n]);
                    let g = template_any(
                        avx,
                        (&im8, &gx16, &gy16),
                        &at,
                        win,
                        stride,
                        (&mut i2, &mut gx2, &mut gy2),
                    );
                    let b = mismatch_any(avx, &jm8, &jt, win, stride, (&i2, &gx2, &gy2));
                    let e = abs_any(avx, &jm8, &jt, win, stride, &i2);
                    (g, b, e, i2, gx2, gy2)
                });
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&got.3), bits(&i), "win {win}");
                assert_eq!(bits(&got.4), bits(&gx), "win {win}");
                assert_eq!(bits(&got.5), bits(&gy), "win {win}");
                assert_eq!(got.0, g, "win {win}");
                assert_eq!(got.1, b, "win {win}");
                assert_eq!(got.2, e, "win {win}");
            }
        }
        // Beyond the buffer (and NaN): no window.
        assert!(in_buffer((20, 20), 2, 15.0, 2.0, 5, 8).is_none());
        assert!(in_buffer((20, 20), 2, f32::NAN, 2.0, 5, 8).is_none());
        assert!(in_buffer((20, 20), 2, -3.0, 2.0, 5, 8).is_none());
    }

    type Patches<'a> = (&'a mut [f32], &'a mut [f32], &'a mut [f32]);

    fn template_any(
        avx: bool,
        src: Sources<'_>,
        at: &Window,
        win: usize,
        stride: usize,
        (i, gx, gy): Patches<'_>,
    ) -> (f32, f32, f32) {
        #[cfg(target_arch = "x86_64")]
        if avx {
            #[target_feature(enable = "avx2")]
            fn run(
                src: Sources<'_>,
                at: &Window,
                win: usize,
                stride: usize,
                (i, gx, gy): Patches<'_>,
            ) -> (f32, f32, f32) {
                template::<Avx>(src, at, win, stride, i, gx, gy)
            }
            // SAFETY: `each_build` asks for AVX only where the CPU has AVX2.
            return unsafe { run(src, at, win, stride, (i, gx, gy)) };
        }
        let _ = avx;
        template::<Portable>(src, at, win, stride, i, gx, gy)
    }

    fn mismatch_any(
        avx: bool,
        jm: &Image<u8>,
        at: &Window,
        win: usize,
        stride: usize,
        p: (&[f32], &[f32], &[f32]),
    ) -> (f32, f32) {
        #[cfg(target_arch = "x86_64")]
        if avx {
            #[target_feature(enable = "avx2")]
            fn run(
                jm: &Image<u8>,
                at: &Window,
                win: usize,
                stride: usize,
                p: (&[f32], &[f32], &[f32]),
            ) -> (f32, f32) {
                mismatch::<Avx>(jm, at, win, stride, p)
            }
            // SAFETY: as in `template_any`.
            return unsafe { run(jm, at, win, stride, p) };
        }
        let _ = avx;
        mismatch::<Portable>(jm, at, win, stride, p)
    }

    fn abs_any(
        avx: bool,
        jm: &Image<u8>,
        at: &Window,
        win: usize,
        stride: usize,
        i: &[f32],
    ) -> f32 {
        #[cfg(target_arch = "x86_64")]
        if avx {
            #[target_feature(enable = "avx2")]
            fn run(jm: &Image<u8>, at: &Window, win: usize, stride: usize, i: &[f32]) -> f32 {
                abs_residual::<Avx>(jm, at, win, stride, i)
            }
            // SAFETY: as in `template_any`.
            return unsafe { run(jm, at, win, stride, i) };
        }
        let _ = avx;
        abs_residual::<Portable>(jm, at, win, stride, i)
    }
}
