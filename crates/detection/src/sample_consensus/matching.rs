//! The sample-matching kernel of [`super::SampleConsensus`]: how many of a
//! pixel's N samples lie within the L1 radius, for a whole row at once.
//!
//! The model is stored as planes (structure of arrays): for each row `y`,
//! sample `k` and channel `c`, the `w` values of that sample are contiguous
//! (`block[(k * cn + c) * w + x]`), as is the frame row after it is split
//! into channel planes. Then one sample is compared with 32 pixels in a
//! few `u8` vector instructions: per channel `|p - s|`, added with
//! saturation (exact for the comparison while the radius is at most 255),
//! compared with the radius, and counted. A block of 32 pixels stops as
//! soon as every pixel of it has `min` matches, which is where a background
//! pixel ends early (ViBe's early exit, taken per block). The plain
//! per-pixel count [`matches_at`] is the reference, and serves the row's
//! tail and the neighbour and shadow tests of the few unmatched pixels.

/// Pixels per block of the vector kernel (one AVX2 register of `u8`).
const LANES: usize = 32;

/// Whether at least `min` of pixel `x`'s samples in `block` lie within L1
/// `radius` of `px` (the plain reference; `block` as in the module docs).
#[inline]
pub(super) fn matches_at(
    px: &[u8],
    block: &[u8],
    x: usize,
    w: usize,
    n: usize,
    radius: u32,
    min: usize,
) -> bool {
    let cn = px.len();
    let mut count = 0;
    for k in 0..n {
        let mut d = 0u32;
        for (c, &p) in px.iter().enumerate() {
            d += p.abs_diff(block[(k * cn + c) * w + x]) as u32;
        }
        if d < radius {
            count += 1;
            if count >= min {
                return true;
            }
        }
    }
    false
}

/// Writes `own[x] = 1` where pixel `x` of the row matches at least `min`
/// of its own samples within L1 `radius`, else 0. `plane` is the row split
/// into `cn` channel planes of `w` values; `block` the row's samples (see
/// the module docs). `avx2` selects the AVX2 build of the same code (it
/// must be true only on a CPU with AVX2: pass
/// `imaging::simd::avx2_enabled()`).
#[allow(clippy::too_many_arguments)]
pub(super) fn own_matches(
    avx2: bool,
    plane: &[u8],
    block: &[u8],
    w: usize,
    n: usize,
    cn: usize,
    radius: u32,
    min: usize,
    own: &mut [u8],
) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        #[allow(clippy::too_many_arguments)]
        fn avx2_build(
            plane: &[u8],
            block: &[u8],
            w: usize,
            n: usize,
            cn: usize,
            radius: u32,
            min: usize,
            own: &mut [u8],
        ) {
            own_matches_body(plane, block, w, n, cn, radius, min, own)
        }
        if avx2 && imaging::simd::avx2_available() {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { avx2_build(plane, block, w, n, cn, radius, min, own) };
        }
    }
    let _ = avx2;
    own_matches_body(plane, block, w, n, cn, radius, min, own)
}

/// The body of [`own_matches`], compiled for the baseline and for AVX2.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn own_matches_body(
    plane: &[u8],
    block: &[u8],
    w: usize,
    n: usize,
    cn: usize,
    radius: u32,
    min: usize,
    own: &mut [u8],
) {
    debug_assert!(plane.len() >= w * cn && block.len() >= w * n * cn && own.len() >= w);
    // The vector path needs the radius and the counts in u8.
    let blocks = if radius <= 255 && n <= 255 && (cn == 1 || cn == 3) {
        w / LANES
    } else {
        0
    };
    for b in 0..blocks {
        let x0 = b * LANES;
        let out = &mut own[x0..x0 + LANES];
        if cn == 3 {
            block_counts::<3>(plane, block, w, x0, n, radius as u8, min as u8, out);
        } else {
            block_counts::<1>(plane, block, w, x0, n, radius as u8, min as u8, out);
        }
    }
    let mut px = [0u8; 4];
    for x in blocks * LANES..w {
        for c in 0..cn.min(4) {
            px[c] = plane[c * w + x];
        }
        let px = &px[..cn.min(4)];
        own[x] = u8::from(matches_at(px, block, x, w, n, radius, min));
    }
}

/// One block of 32 pixels from `x0`: `out[i] = 1` where pixel `x0 + i` has
/// at least `min` samples within `radius`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn block_counts<const CN: usize>(
    plane: &[u8],
    block: &[u8],
    w: usize,
    x0: usize,
    n: usize,
    radius: u8,
    min: u8,
    out: &mut [u8],
) {
    // Slices of exactly LANES values: the compiler drops the bounds checks.
    let out = &mut out[..LANES];
    let p: [&[u8]; CN] = std::array::from_fn(|c| &plane[c * w + x0..][..LANES]);
    let mut count = [0u8; LANES];
    for k in 0..n {
        let mut d = [0u8; LANES];
        for (c, p) in p.iter().enumerate() {
            let s = &block[(k * CN + c) * w + x0..][..LANES];
            for i in 0..LANES {
                d[i] = d[i].saturating_add(p[i].abs_diff(s[i]));
            }
        }
        for i in 0..LANES {
            count[i] += u8::from(d[i] < radius);
        }
        // Every pixel of the block decided: the rest cannot change a count
        // that has reached `min` into a miss.
        if k + 1 >= min as usize && count.iter().fold(u8::MAX, |m, &c| m.min(c)) >= min {
            break;
        }
    }
    for i in 0..LANES {
        out[i] = u8::from(count[i] >= min);
    }
}

/// Whether at least `min` of pixel `x`'s RGB samples in `block` (planes,
/// see the module docs) explain `px` as a cast shadow on them: `px ~ a s`
/// with `a = px.s / s.s` in `[tau, 1)` and `|px - a s|_1 < radius` (see
/// `SampleConsensusParams::shadows`). The plain reference of
/// [`shadow_row`], which also serves the row's tail.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(super) fn shadow_matches(
    px: &[u8],
    block: &[u8],
    x: usize,
    w: usize,
    samples: usize,
    tau: f32,
    radius: f32,
    min: usize,
) -> bool {
    let p = [px[0] as f32, px[1] as f32, px[2] as f32];
    let mut n = 0;
    for k in 0..samples {
        let at = |c: usize| block[(k * 3 + c) * w + x] as f32;
        let s = [at(0), at(1), at(2)];
        let ss = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
        if ss <= 0.0 {
            continue;
        }
        let a = (p[0] * s[0] + p[1] * s[1] + p[2] * s[2]) / ss;
        if !(tau..1.0).contains(&a) {
            continue;
        }
        let d = (p[0] - a * s[0]).abs() + (p[1] - a * s[1]).abs() + (p[2] - a * s[2]).abs();
        if d < radius {
            n += 1;
            if n >= min {
                return true;
            }
        }
    }
    false
}

/// Pixels per group of the vector shadow test (one AVX2 register of `f32`).
const SHADOW_LANES: usize = 8;

/// The shadow test of [`shadow_matches`] over the pixels of an RGB row
/// whose mark is `cand`: each such mark becomes `yes` (a shadow) or `no`;
/// other marks are left as they are. `plane` is the row split into its 3
/// channel planes of `w` values, `block` the row's samples (module docs).
///
/// Groups of 8 pixels with at least one candidate are tested together,
/// one sample at a time in `f32` lanes: the same operations in the same
/// order as the reference (no fused multiply-add), so the same decisions;
/// a group stops once each of its candidates has `min` shadow matches.
/// `avx2` selects the AVX2 form (the `simd` module: pass
/// `imaging::simd::avx2_enabled()`), which also skips, per group, the
/// samples that no candidate of it can be a shadow of, found by a `u8`
/// pre-test over 32 pixels at a time; the portable body is the plain group
/// loop. Both are tested equal to [`shadow_matches`].
///
/// Measured on 101 frames of 720x480 (CDnet traffic) on one core of the
/// AMD EPYC (Zen 1), interleaved runs, medians: the default model and
/// post-processing on frames decoded once, 2.04 s with the portable
/// body's AVX2 build against 1.87 s with this form (three pairs); the
/// whole `pursuit detect` job, 2.25 s with the intrinsics before the
/// pre-test and 2.22 s with it (five runs each; the machine is shared and
/// its load varies by more than that between minutes).
#[allow(clippy::too_many_arguments)]
pub(super) fn shadow_row(
    avx2: bool,
    plane: &[u8],
    block: &[u8],
    w: usize,
    n: usize,
    tau: f32,
    radius: f32,
    min: usize,
    marks: &mut [u8],
    [cand, yes, no]: [u8; 3],
) {
    #[cfg(target_arch = "x86_64")]
    {
        if avx2 && imaging::simd::avx2_available() {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe {
                simd::shadow_row(plane, block, w, n, tau, radius, min, marks, [cand, yes, no])
            };
        }
    }
    let _ = avx2;
    shadow_row_body(plane, block, w, n, tau, radius, min, marks, [cand, yes, no])
}

/// The AVX2 form of [`shadow_row`], written with intrinsics: the portable
/// body's group loop, whose early exit (the smallest of 8 `u8` counts)
/// the compiler turned into eight extractions and a chain of compares,
/// the largest cost of the loop. Here the counts are `i32` lanes, and a
/// group stops when no candidate is still open: each lane has `min`
/// matches or can no longer reach `min` with the samples left (so a
/// foreground pixel with no match stops a sample early instead of
/// running to the end). The arithmetic is the reference's, operation for
/// operation (no fused multiply-add), so the decisions are the same.
#[cfg(target_arch = "x86_64")]
mod simd {
    use std::arch::x86_64::*;

    /// The 8 bytes at the start of `s` as `f32` lanes.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn load8(s: &[u8]) -> __m256 {
        let b = &s[..8];
        // SAFETY: `b` holds 8 bytes.
        let v = unsafe { _mm_loadl_epi64(b.as_ptr() as *const __m128i) };
        _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(v))
    }

    /// The 32 bytes at the start of `s`.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn load32(s: &[u8]) -> __m256i {
        let b = &s[..32];
        // SAFETY: `b` holds 32 bytes.
        unsafe { _mm256_loadu_si256(b.as_ptr() as *const __m256i) }
    }

    /// What a shadow group needs besides its position: the row, the
    /// constants and the parameters.
    struct Ctx<'a> {
        plane: &'a [u8],
        block: &'a [u8],
        w: usize,
        n: usize,
        min: i32,
        tau: __m256,
        radius: __m256,
        cand: u8,
        yes: u8,
        no: u8,
    }

    /// The largest whole difference `p - s` a channel can have in a hit:
    /// the largest integer below `radius`, or `None` when no hit is
    /// possible (`radius <= 0`). Why it bounds: a hit has `a < 1`, so
    /// `a s <= s` and `|p - a s| >= p - s` (rounded the same way, every
    /// value involved exact or monotone), and each channel's term is at
    /// most the distance `d < radius`.
    fn brighter_limit(radius: f32) -> Option<u8> {
        if radius > 255.0 {
            Some(255)
        } else if radius > 0.0 {
            Some(radius.ceil() as u8 - 1)
        } else {
            None
        }
    }

    /// For the 4 groups of 8 pixels from `x0` (32 pixels), the samples
    /// (bit `k`, `n <= 64`) that can be a shadow hit of at least one
    /// candidate (`cand`, 0xff lanes) of the group: those no channel of
    /// which the pixel exceeds by more than `limit` (see
    /// [`brighter_limit`]). Three `u8` operations per channel and sample
    /// for 32 pixels, against some fifty `f32` ones per sample and group
    /// of 8 in the test it spares.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn possible(c: &Ctx<'_>, x0: usize, cand: __m256i, limit: u8) -> [u64; 4] {
        let w = c.w;
        let p: [__m256i; 3] = std::array::from_fn(|ch| load32(&c.plane[ch * w + x0..]));
        let lim = _mm256_set1_epi8(limit as i8);
        let zero = _mm256_setzero_si256();
        let mut acc = zero;
        for k in 0..c.n {
            let s: [__m256i; 3] =
                std::array::from_fn(|ch| load32(&c.block[(k * 3 + ch) * w + x0..]));
            let d = _mm256_max_epu8(
                _mm256_max_epu8(_mm256_subs_epu8(p[0], s[0]), _mm256_subs_epu8(p[1], s[1])),
                _mm256_subs_epu8(p[2], s[2]),
            );
            let ok = _mm256_and_si256(_mm256_cmpeq_epi8(_mm256_min_epu8(d, lim), d), cand);
            // Per group (64-bit lane): any candidate possible -> bit k.
            let none = _mm256_cmpeq_epi64(ok, zero);
            acc = _mm256_or_si256(acc, _mm256_andnot_si256(none, _mm256_set1_epi64x(1 << k)));
        }
        let mut out = [0u64; 4];
        // SAFETY: `out` holds 4 u64.
        unsafe { _mm256_storeu_si256(out.as_mut_ptr() as *mut __m256i, acc) };
        out
    }

    /// The shadow test of the group of 8 pixels from `x0` over the samples
    /// `ks` (in increasing order; samples left out cannot be hits), its
    /// candidates' marks set to `yes` or `no`.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn group(c: &Ctx<'_>, marks: &mut [u8], x0: usize, ks: impl Iterator<Item = usize>) {
        let (w, n, min) = (c.w, c.n, c.min);
        let m = &mut marks[x0..x0 + super::SHADOW_LANES];
        // SAFETY: `m` holds 8 bytes.
        let bytes = unsafe { _mm_loadl_epi64(m.as_ptr() as *const __m128i) };
        let is_cand = _mm_cmpeq_epi8(bytes, _mm_set1_epi8(c.cand as i8));
        if _mm_movemask_epi8(is_cand) & 0xff == 0 {
            return;
        }
        let (one, zero) = (_mm256_set1_ps(1.0), _mm256_setzero_ps());
        let abs = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fff_ffff));
        let vmin = _mm256_set1_epi32(min);
        // Candidates count from 0; the other lanes start decided.
        let mut count = _mm256_andnot_si256(_mm256_cvtepi8_epi32(is_cand), vmin);
        let p: [__m256; 3] = std::array::from_fn(|ch| load8(&c.plane[ch * w + x0..]));
        for k in ks {
            let s: [__m256; 3] = std::array::from_fn(|ch| load8(&c.block[(k * 3 + ch) * w + x0..]));
            let ss = _mm256_add_ps(
                _mm256_add_ps(_mm256_mul_ps(s[0], s[0]), _mm256_mul_ps(s[1], s[1])),
                _mm256_mul_ps(s[2], s[2]),
            );
            let ps = _mm256_add_ps(
                _mm256_add_ps(_mm256_mul_ps(p[0], s[0]), _mm256_mul_ps(p[1], s[1])),
                _mm256_mul_ps(p[2], s[2]),
            );
            let a = _mm256_div_ps(ps, ss);
            let off = |ch: usize| _mm256_and_ps(_mm256_sub_ps(p[ch], _mm256_mul_ps(a, s[ch])), abs);
            let d = _mm256_add_ps(_mm256_add_ps(off(0), off(1)), off(2));
            // ss = 0 gives a = NaN, which the ordered compares reject.
            let hit = _mm256_and_ps(
                _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_GT_OQ>(ss, zero),
                    _mm256_cmp_ps::<_CMP_GE_OQ>(a, c.tau),
                ),
                _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_LT_OQ>(a, one),
                    _mm256_cmp_ps::<_CMP_LT_OQ>(d, c.radius),
                ),
            );
            // A hit is a lane of -1.
            count = _mm256_sub_epi32(count, _mm256_castps_si256(hit));
            // Open: min - left <= count < min, `left` samples to go (at
            // most; the skipped ones cannot be hits).
            let left = (n - k - 1) as i32;
            let open = _mm256_and_si256(
                _mm256_cmpgt_epi32(count, _mm256_set1_epi32(min - left - 1)),
                _mm256_cmpgt_epi32(vmin, count),
            );
            if _mm256_testz_si256(open, open) != 0 {
                break;
            }
        }
        let mut counts = [0i32; super::SHADOW_LANES];
        // SAFETY: `counts` holds 8 i32.
        unsafe { _mm256_storeu_si256(counts.as_mut_ptr() as *mut __m256i, count) };
        for (mk, &k) in m.iter_mut().zip(&counts) {
            if *mk == c.cand {
                *mk = if k >= min { c.yes } else { c.no };
            }
        }
    }

    /// [`super::shadow_row`] for a CPU with AVX2 (checked by the caller).
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn shadow_row(
        plane: &[u8],
        block: &[u8],
        w: usize,
        n: usize,
        tau: f32,
        radius: f32,
        min: usize,
        marks: &mut [u8],
        [cand, yes, no]: [u8; 3],
    ) {
        const L: usize = super::SHADOW_LANES;
        assert!(plane.len() >= 3 * w && block.len() >= 3 * w * n && marks.len() >= w);
        let c = Ctx {
            plane,
            block,
            w,
            n,
            // `min` is at most the number of samples, at most 255.
            min: min.min(255) as i32,
            tau: _mm256_set1_ps(tau),
            radius: _mm256_set1_ps(radius),
            cand,
            yes,
            no,
        };
        // Blocks of 32 pixels: the samples each group can hit first.
        let blocks = if n <= 64 { w / 32 } else { 0 };
        let vcand = _mm256_set1_epi8(cand as i8);
        let limit = brighter_limit(radius);
        for x0 in (0..blocks * 32).step_by(32) {
            let is_cand = _mm256_cmpeq_epi8(load32(&marks[x0..]), vcand);
            if _mm256_testz_si256(is_cand, is_cand) != 0 {
                continue;
            }
            let ks = match limit {
                Some(limit) => possible(&c, x0, is_cand, limit),
                None => [0; 4],
            };
            for (g, &ks) in ks.iter().enumerate() {
                let bits = std::iter::successors(Some(ks), |&b| Some(b & (b - 1)))
                    .take_while(|&b| b != 0)
                    .map(|b| b.trailing_zeros() as usize);
                group(&c, marks, x0 + g * L, bits);
            }
        }
        for x0 in (blocks * 32..w - w % L).step_by(L) {
            group(&c, marks, x0, 0..n);
        }
        for x in w - w % L..w {
            if marks[x] == cand {
                let px = [plane[x], plane[w + x], plane[2 * w + x]];
                let s = super::shadow_matches(&px, block, x, w, n, tau, radius, min);
                marks[x] = if s { yes } else { no };
            }
        }
    }
}

/// The portable body of [`shadow_row`].
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn shadow_row_body(
    plane: &[u8],
    block: &[u8],
    w: usize,
    n: usize,
    tau: f32,
    radius: f32,
    min: usize,
    marks: &mut [u8],
    [cand, yes, no]: [u8; 3],
) {
    debug_assert!(plane.len() >= 3 * w && block.len() >= 3 * w * n && marks.len() >= w);
    const L: usize = SHADOW_LANES;
    let groups = w / L;
    // Counts are u8 (saturating) and compared with `min`, at most 255 here.
    let min8 = min.min(255) as u8;
    for g in 0..groups {
        let x0 = g * L;
        let m = &mut marks[x0..x0 + L];
        if !m.contains(&cand) {
            continue;
        }
        let p: [[f32; L]; 3] =
            std::array::from_fn(|c| std::array::from_fn(|i| plane[c * w + x0 + i] as f32));
        // Lanes that are not candidates start decided.
        let mut count: [u8; L] = std::array::from_fn(|i| if m[i] == cand { 0 } else { min8 });
        for k in 0..n {
            let s: [&[u8]; 3] = std::array::from_fn(|c| &block[(k * 3 + c) * w + x0..][..L]);
            for i in 0..L {
                let s = [s[0][i] as f32, s[1][i] as f32, s[2][i] as f32];
                let ss = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
                let a = (p[0][i] * s[0] + p[1][i] * s[1] + p[2][i] * s[2]) / ss;
                let d = (p[0][i] - a * s[0]).abs()
                    + (p[1][i] - a * s[1]).abs()
                    + (p[2][i] - a * s[2]).abs();
                // ss = 0 gives a = NaN, rejected by the comparisons too.
                let hit = ss > 0.0 && a >= tau && a < 1.0 && d < radius;
                count[i] = count[i].saturating_add(u8::from(hit));
            }
            if count.iter().fold(u8::MAX, |a, &c| a.min(c)) >= min8 {
                break;
            }
        }
        for (mk, &c) in m.iter_mut().zip(&count) {
            if *mk == cand {
                *mk = if c >= min8 { yes } else { no };
            }
        }
    }
    for x in groups * L..w {
        if marks[x] == cand {
            let px = [plane[x], plane[w + x], plane[2 * w + x]];
            let s = shadow_matches(&px, block, x, w, n, tau, radius, min);
            marks[x] = if s { yes } else { no };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A xorshift64 stream (Marsaglia 2003) for the random test rows.
    fn xorshift(mut s: u64) -> impl FnMut() -> u64 {
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        }
    }

    /// The row kernel, AVX2 and portable builds, against the per-pixel
    /// reference: widths with and without a tail, gray and colour, radii at
    /// and past the u8 limit, samples clustered near the pixels so both
    /// outcomes occur.
    #[test]
    fn the_row_kernel_matches_the_per_pixel_reference_on_both_builds() {
        let mut next = xorshift(0x243f_6a88_85a3_08d3);
        let builds = [false, imaging::simd::avx2_available()];
        for (w, n, cn, radius, min) in [
            (70, 20, 3, 46, 2),
            (64, 20, 1, 20, 2),
            (31, 5, 3, 30, 1),
            (96, 8, 3, 255, 3),
            (40, 7, 3, 300, 2),
            (33, 255, 1, 10, 255),
            (1, 1, 1, 1, 1),
        ] {
            let mut outcomes = [false; 2];
            for round in 0..4 {
                let plane: Vec<u8> = (0..w * cn).map(|_| next() as u8).collect();
                let spread = [8u64, 40, 120][round.min(2)];
                let block: Vec<u8> = (0..w * n * cn)
                    .map(|i| {
                        let (c, x) = ((i / w) % cn, i % w);
                        let base = plane[c * w + x] as i64;
                        let off = if round < 3 {
                            (next() % spread) as i64 - spread as i64 / 2
                        } else {
                            // Far: a sample 100..=127 away in each channel.
                            let o = 100 + (next() % 28) as i64;
                            if base < 128 { o } else { -o }
                        };
                        (base + off).clamp(0, 255) as u8
                    })
                    .collect();
                let want: Vec<u8> = (0..w)
                    .map(|x| {
                        let px: Vec<u8> = (0..cn).map(|c| plane[c * w + x]).collect();
                        u8::from(matches_at(&px, &block, x, w, n, radius, min))
                    })
                    .collect();
                for avx2 in builds {
                    let mut got = vec![9u8; w];
                    own_matches(avx2, &plane, &block, w, n, cn, radius, min, &mut got);
                    assert_eq!(got, want, "w {w} n {n} cn {cn} r {radius} avx2 {avx2}");
                }
                for v in want {
                    outcomes[v as usize] = true;
                }
            }
            // Both outcomes occur (the test could not fail otherwise).
            assert!(w == 1 || outcomes == [true, true], "w {w} n {n}");
        }
    }

    /// The vector shadow test, AVX2 and portable builds, against the
    /// per-pixel reference: samples that are darker, brighter and
    /// colour-shifted copies of the pixel (so both outcomes occur), black
    /// samples (s.s = 0), marks that are not candidates left alone, widths
    /// with tails.
    #[test]
    fn the_shadow_row_matches_the_per_pixel_reference_on_both_builds() {
        let mut next = xorshift(0x1319_8a2e_0370_7344);
        let builds = [false, imaging::simd::avx2_available()];
        let (cand, yes, no) = (8u8, 6u8, 3u8);
        for (w, n, min, tau, radius) in [
            (70, 20, 2, 0.5f32, 3.0f32),
            (64, 20, 2, 0.5, 24.0),
            (13, 5, 1, 0.3, 10.0),
            (8, 255, 110, 0.5, 60.0),
            (16, 255, 255, 0.5, 60.0),
            (1, 3, 2, 0.5, 3.0),
            // Blocks of 32 with the samples' pre-test: a fractional
            // radius, one past the u8 range, 64 samples, no radius.
            (96, 20, 2, 0.5, 2.5),
            (64, 64, 40, 0.4, 300.0),
            (40, 33, 1, 0.5, 1.0),
            (32, 20, 2, 0.5, 0.0),
        ] {
            let mut outcomes = [false; 2];
            for _round in 0..6 {
                let plane: Vec<u8> = (0..3 * w).map(|_| next() as u8).collect();
                let mut block = vec![0u8; 3 * w * n];
                for k in 0..n {
                    for x in 0..w {
                        let kind = next() % 8;
                        for c in 0..3 {
                            let p = plane[c * w + x] as f32;
                            block[(k * 3 + c) * w + x] = match kind {
                                0 => 0,
                                // A copy the pixel is a 0.4..1.1 darkening
                                // of, slightly perturbed.
                                1..=4 => {
                                    let a = 0.4 + (next() % 70) as f32 / 100.0;
                                    let e = (next() % 3) as f32 - 1.0;
                                    (p / a + e).clamp(0.0, 255.0) as u8
                                }
                                // Nearly the pixel, some channels darker
                                // by up to 2 (the pixel brighter than the
                                // sample there: the edge of the pre-test).
                                5 => (p as i32 - 2 + (next() % 4) as i32).clamp(0, 255) as u8,
                                _ => next() as u8,
                            };
                        }
                    }
                }
                let marks: Vec<u8> = (0..w)
                    .map(|_| if next().is_multiple_of(4) { 1 } else { cand })
                    .collect();
                let want: Vec<u8> = (0..w)
                    .map(|x| {
                        if marks[x] != cand {
                            return marks[x];
                        }
                        let px = [plane[x], plane[w + x], plane[2 * w + x]];
                        let sh = shadow_matches(&px, &block, x, w, n, tau, radius, min);
                        outcomes[usize::from(sh)] = true;
                        if sh { yes } else { no }
                    })
                    .collect();
                for avx2 in builds {
                    let mut got = marks.clone();
                    shadow_row(
                        avx2,
                        &plane,
                        &block,
                        w,
                        n,
                        tau,
                        radius,
                        min,
                        &mut got,
                        [cand, yes, no],
                    );
                    assert_eq!(got, want, "w {w} n {n} min {min} avx2 {avx2}");
                }
            }
            // Both outcomes occur (the test could not fail otherwise).
            assert!(
                w < 8 || min == 255 || radius == 0.0 || outcomes == [true, true],
                "w {w} n {n}: {outcomes:?}"
            );
        }
    }
}
