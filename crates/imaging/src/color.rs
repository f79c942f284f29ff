//! Colour conversion: RGB to gray (BT.601), gray to RGB, RGB <-> HSV (OpenCV
//! 8-bit and float conventions) and RGB to CIE L*u*v* (D65, as OpenCV).
//!
//! The thesis notes that RGB differences are not perceptual; HSV separates
//! chromaticity from brightness (hue-saturation histograms for tracking),
//! L*u*v* is approximately perceptually uniform.
//!
//! All kernels run row by row over contiguous slices and in parallel over
//! rows (each row written by one task: results do not depend on the thread
//! count). Every 8-bit kernel matches OpenCV's `cvtColor` bit for bit on the
//! committed fixtures (`tests/opencv_color.rs`).

use crate::error::Result;
use crate::image::{Image, ImageMut, ImageRef};
use crate::pixel::{Rgb8, RgbF32};
use rayon::prelude::*;

/// Rows at or above this pixel count are converted in parallel.
const PAR_MIN_PIXELS: usize = 1 << 15;

fn for_rows<S: crate::Pixel, D: crate::Pixel>(
    src: ImageRef<'_, S>,
    mut dst: ImageMut<'_, D>,
    f: impl Fn(&[S], &mut [D]) + Sync,
) -> Result<()> {
    dst.expect_dims(src.dims(), "dst")?;
    if src.width() * src.height() >= PAR_MIN_PIXELS {
        dst.par_rows_mut().for_each(|(y, d)| f(src.row(y), d));
    } else {
        for (y, d) in dst.rows_mut().enumerate() {
            f(src.row(y), d);
        }
    }
    Ok(())
}

// ---------------------------------------------------------------- gray

/// BT.601 luma weights of OpenCV 5 in 15-bit fixed point (they sum to
/// 2^15 = 32768). OpenCV 4 used 14 bits (4899, 9617, 1868), which rounds 2
/// colours in a few thousand differently; 5.1.0 agrees with these 15-bit
/// weights on all 2^24 colours.
const R2Y: u32 = 9798;
const G2Y: u32 = 19235;
const B2Y: u32 = 3735;
const YUV_SHIFT: u32 = 15;

#[inline(always)]
fn gray_px(s: Rgb8) -> u8 {
    let y = R2Y * s[0] as u32 + G2Y * s[1] as u32 + B2Y * s[2] as u32 + (1 << (YUV_SHIFT - 1));
    (y >> YUV_SHIFT) as u8
}

/// One row of RGB to gray, `Y = (9798 R + 19235 G + 3735 B + 2^14) >> 15`,
/// in blocks of 16 pixels the compiler turns into SIMD.
#[inline(always)]
fn gray_row_body(src: &[Rgb8], dst: &mut [u8]) {
    const N: usize = 16;
    let mut sc = src.chunks_exact(N);
    let mut dc = dst.chunks_exact_mut(N);
    for (s, d) in (&mut sc).zip(&mut dc) {
        let s: &[Rgb8; N] = s.try_into().expect("block");
        let d: &mut [u8; N] = d.try_into().expect("block");
        let (mut r, mut g, mut b) = ([0u32; N], [0u32; N], [0u32; N]);
        for i in 0..N {
            r[i] = s[i][0] as u32;
            g[i] = s[i][1] as u32;
            b[i] = s[i][2] as u32;
        }
        for i in 0..N {
            d[i] = ((R2Y * r[i] + G2Y * g[i] + B2Y * b[i] + (1 << (YUV_SHIFT - 1))) >> YUV_SHIFT)
                as u8;
        }
    }
    for (d, &s) in dc.into_remainder().iter_mut().zip(sc.remainder()) {
        *d = gray_px(s);
    }
}

/// AVX2 RGB to gray, 16 pixels per step: `pshufb` spreads each pixel into
/// the `i16` pairs `(R, G)` and `(B, 1)`, two `pmaddwd` against
/// `(9798, 19235)` and `(3735, 2^14)` give the rounded 32-bit sums, which are
/// shifted by 15 and packed to bytes. Bit-exact with [`gray_px`].
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn gray_row_avx2(src: &[Rgb8], dst: &mut [u8]) {
    use std::arch::x86_64::*;
    let n = src.len().min(dst.len());
    let bytes = crate::pixel::channels(&src[..n]);
    // Masks: 4 pixels per 128-bit lane starting at byte `o` of the lane.
    const fn masks(o: usize) -> ([i8; 16], [i8; 16]) {
        let mut rg = [-1i8; 16];
        let mut b = [-1i8; 16];
        let mut k = 0;
        while k < 4 {
            rg[4 * k] = (o + 3 * k) as i8;
            rg[4 * k + 2] = (o + 3 * k + 1) as i8;
            b[4 * k] = (o + 3 * k + 2) as i8;
            k += 1;
        }
        (rg, b)
    }
    const M0: ([i8; 16], [i8; 16]) = masks(0);
    const M4: ([i8; 16], [i8; 16]) = masks(4);
    // SAFETY (whole block): every load/store below stays inside `bytes` /
    // `dst` (16 pixels = 48 bytes read from `3 i .. 3 i + 48`, 16 written at
    // `i`, with `i + 16 <= n`); AVX2 is enabled for this function.
    unsafe {
        let ld = |m: [i8; 16]| _mm_loadu_si128(m.as_ptr() as *const __m128i);
        let rg0 = _mm256_set_m128i(ld(M0.0), ld(M0.0));
        let b0 = _mm256_set_m128i(ld(M0.1), ld(M0.1));
        let rg1 = _mm256_set_m128i(ld(M4.0), ld(M0.0));
        let b1 = _mm256_set_m128i(ld(M4.1), ld(M0.1));
        let w_rg = _mm256_set1_epi32(R2Y as i32 | (G2Y as i32) << 16);
        let w_b = _mm256_set1_epi32(B2Y as i32 | 1 << (YUV_SHIFT - 1 + 16));
        let one_hi = _mm256_set1_epi32(1 << 16);
        let sp = bytes.as_ptr();
        let dp = dst.as_mut_ptr();
        let mut i = 0;
        while i + 16 <= n {
            let p = sp.add(3 * i);
            // lanes: pixels 0-3 | 8-11 and pixels 4-7 | 12-15 (12-15 at
            // byte 4 of the load at 32, so nothing is read past 48).
            let a = _mm256_loadu2_m128i(p.add(24) as *const __m128i, p as *const __m128i);
            let c = _mm256_loadu2_m128i(p.add(32) as *const __m128i, p.add(12) as *const __m128i);
            let ya = _mm256_add_epi32(
                _mm256_madd_epi16(_mm256_shuffle_epi8(a, rg0), w_rg),
                _mm256_madd_epi16(_mm256_or_si256(_mm256_shuffle_epi8(a, b0), one_hi), w_b),
            );
            let yc = _mm256_add_epi32(
                _mm256_madd_epi16(_mm256_shuffle_epi8(c, rg1), w_rg),
                _mm256_madd_epi16(_mm256_or_si256(_mm256_shuffle_epi8(c, b1), one_hi), w_b),
            );
            let ya = _mm256_srli_epi32::<{ YUV_SHIFT as i32 }>(ya);
            let yc = _mm256_srli_epi32::<{ YUV_SHIFT as i32 }>(yc);
            // [0-3, 4-7 | 8-11, 12-15] as i16, then bytes in the low 8 of each lane.
            let w16 = _mm256_packs_epi32(ya, yc);
            let b8 = _mm256_packus_epi16(w16, w16);
            let out = _mm256_permute4x64_epi64::<0b1000>(b8);
            _mm_storeu_si128(dp.add(i) as *mut __m128i, _mm256_castsi256_si128(out));
            i += 16;
        }
        for (d, &s) in dst[i..n].iter_mut().zip(&src[i..n]) {
            *d = gray_px(s);
        }
    }
}

fn gray_row(src: &[Rgb8], dst: &mut [u8]) {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::simd::avx2() {
            // SAFETY: AVX2 support was detected just above.
            return unsafe { gray_row_avx2(src, dst) };
        }
    }
    gray_row_body(src, dst)
}

/// RGB to gray (ITU-R BT.601 luma `Y = 0.299 R + 0.587 G + 0.114 B`) in
/// OpenCV's fixed point: `Y = (9798 R + 19235 G + 3735 B + 16384) >> 15`,
/// bit-exact with `cv2.cvtColor(img, cv2.COLOR_RGB2GRAY)` of OpenCV 5.1
/// (checked on all 2^24 colours). Output has the size of `src`.
///
/// # Errors
/// [`crate::ImagingError::SizeMismatch`] if `dst` differs in size from `src`.
pub fn rgb_to_gray_into(src: ImageRef<'_, Rgb8>, dst: ImageMut<'_, u8>) -> Result<()> {
    for_rows(src, dst, gray_row)
}

/// Allocating [`rgb_to_gray_into`].
///
/// # Example
/// ```
/// use imaging::{Image, color::rgb_to_gray};
/// let img = Image::filled(3, 2, [255u8, 0, 0])?;
/// assert_eq!(rgb_to_gray(img.as_ref()).get(0, 0), 76); // 0.299 * 255
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn rgb_to_gray(src: ImageRef<'_, Rgb8>) -> Image<u8> {
    let mut dst = Image::zeros_like(src);
    for_rows(src, dst.as_mut(), gray_row).expect("same size");
    dst
}

/// Gray to RGB: each channel set to the gray value (`cv2.COLOR_GRAY2RGB`).
///
/// # Errors
/// [`crate::ImagingError::SizeMismatch`] if `dst` differs in size from `src`.
pub fn gray_to_rgb_into(src: ImageRef<'_, u8>, dst: ImageMut<'_, Rgb8>) -> Result<()> {
    for_rows(src, dst, |s, d| {
        for (d, &g) in d.iter_mut().zip(s) {
            *d = [g; 3];
        }
    })
}

/// Allocating [`gray_to_rgb_into`].
pub fn gray_to_rgb(src: ImageRef<'_, u8>) -> Image<Rgb8> {
    let mut dst = Image::zeros_like(src);
    gray_to_rgb_into(src, dst.as_mut()).expect("same size");
    dst
}

// ---------------------------------------------------------------- HSV, 8-bit

const HSV_SHIFT: u32 = 12;

/// OpenCV's `sdiv_table[v] = round((255 << 12) / v)` (0 for v = 0),
/// computed in f32 so the kernel vectorises (equal to the f64 table for all
/// 256 entries, see the tests).
#[inline(always)]
fn sdiv(v: i32) -> i32 {
    if v == 0 {
        0
    } else {
        (1_044_480.0f32 / v as f32).round_ties_even() as i32
    }
}

/// OpenCV's `hdiv_table180[d] = round((180 << 12) / (6 d))` (0 for d = 0).
#[inline(always)]
fn hdiv180(d: i32) -> i32 {
    if d == 0 {
        0
    } else {
        (122_880.0f32 / d as f32).round_ties_even() as i32
    }
}

/// One RGB pixel to OpenCV 8-bit HSV (H in 0..180, S and V in 0..255),
/// branch-free so blocks of pixels vectorise.
#[inline(always)]
fn hsv8_pixel(p: Rgb8) -> Rgb8 {
    let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
    let v = r.max(g).max(b);
    let vmin = r.min(g).min(b);
    let diff = v - vmin;
    let round = 1 << (HSV_SHIFT - 1);
    let s = (diff * sdiv(v) + round) >> HSV_SHIFT;
    let h_g = if v == g {
        b - r + 2 * diff
    } else {
        r - g + 4 * diff
    };
    let h = if v == r { g - b } else { h_g };
    let h = (h * hdiv180(diff) + round) >> HSV_SHIFT;
    let h = if h < 0 { h + 180 } else { h };
    [h as u8, s as u8, v as u8]
}

/// Round to nearest, ties to even, of `0 <= x < 2^22` without a float to
/// int conversion: adding 2^23 leaves the rounded integer in the low
/// mantissa bits (default rounding mode), which vectorises.
#[inline(always)]
fn round_small(x: f32) -> i32 {
    ((x + 8_388_608.0).to_bits() as i32) - 0x4B00_0000
}

/// A block of 16 pixels to HSV in planar stages (deinterleave, compute on
/// `i32`/`f32` lanes, interleave), which the compiler vectorises.
#[inline(always)]
fn hsv_block(s: &[Rgb8; 16], d: &mut [Rgb8; 16]) {
    const N: usize = 16;
    let (mut r8, mut g8, mut b8) = ([0u8; N], [0u8; N], [0u8; N]);
    for i in 0..N {
        [r8[i], g8[i], b8[i]] = s[i];
    }
    let (mut v8, mut d8, mut sel) = ([0u8; N], [0u8; N], [0u8; N]);
    for i in 0..N {
        v8[i] = r8[i].max(g8[i]).max(b8[i]);
        d8[i] = v8[i] - r8[i].min(g8[i]).min(b8[i]);
        // 0: max is R, 1: max is G, 2: max is B (OpenCV's order of tests)
        sel[i] = if v8[i] == r8[i] {
            0
        } else if v8[i] == g8[i] {
            1
        } else {
            2
        };
    }
    let (mut r, mut g, mut b, mut v, mut diff) =
        ([0i32; N], [0i32; N], [0i32; N], [0i32; N], [0i32; N]);
    for i in 0..N {
        r[i] = r8[i] as i32;
        g[i] = g8[i] as i32;
        b[i] = b8[i] as i32;
        v[i] = v8[i] as i32;
        diff[i] = d8[i] as i32;
    }
    let (mut sd, mut hd) = ([0i32; N], [0i32; N]);
    for i in 0..N {
        let vf = v[i].max(1) as f32;
        let df = diff[i].max(1) as f32;
        sd[i] = round_small(1_044_480.0f32 / vf);
        hd[i] = round_small(122_880.0f32 / df);
    }
    let round = 1 << (HSV_SHIFT - 1);
    let (mut hs, mut ss) = ([0i32; N], [0i32; N]);
    for i in 0..N {
        // diff = 0 makes both products 0, as the zero table entries do.
        ss[i] = (diff[i] * sd[i] + round) >> HSV_SHIFT;
        let h_g = if v[i] == g[i] {
            b[i] - r[i] + 2 * diff[i]
        } else {
            r[i] - g[i] + 4 * diff[i]
        };
        let h = if v[i] == r[i] { g[i] - b[i] } else { h_g };
        let h = (h * hd[i] + round) >> HSV_SHIFT;
        hs[i] = if h < 0 { h + 180 } else { h };
    }
    for i in 0..N {
        d[i] = [hs[i] as u8, ss[i] as u8, v8[i]];
    }
}

#[inline(always)]
fn hsv_row_body(src: &[Rgb8], dst: &mut [Rgb8]) {
    const N: usize = 16;
    let mut sc = src.chunks_exact(N);
    let mut dc = dst.chunks_exact_mut(N);
    for (s, d) in (&mut sc).zip(&mut dc) {
        hsv_block(s.try_into().expect("block"), d.try_into().expect("block"));
    }
    for (d, &s) in dc.into_remainder().iter_mut().zip(sc.remainder()) {
        *d = hsv8_pixel(s);
    }
}
crate::simd::dispatch_avx2!(fn hsv_row(src: &[Rgb8], dst: &mut [Rgb8]) => hsv_row_body);

/// RGB to 8-bit HSV in OpenCV's convention (`cv2.COLOR_RGB2HSV`): H in
/// `0..180` (degrees / 2), S and V in `0..=255`, with OpenCV's 12-bit
/// fixed-point divisions (bit-exact on the fixtures). `V = max(R,G,B)`,
/// `S = 255 (V - min) / V`, H from the sector of the maximum.
///
/// # Errors
/// [`crate::ImagingError::SizeMismatch`] if `dst` differs in size from `src`.
pub fn rgb_to_hsv_into(src: ImageRef<'_, Rgb8>, dst: ImageMut<'_, Rgb8>) -> Result<()> {
    for_rows(src, dst, hsv_row)
}

/// Allocating [`rgb_to_hsv_into`].
///
/// # Example
/// ```
/// use imaging::{Image, color::rgb_to_hsv};
/// let img = Image::filled(1, 1, [0u8, 255, 0])?;
/// assert_eq!(rgb_to_hsv(img.as_ref()).get(0, 0), [60, 255, 255]); // 120 degrees
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn rgb_to_hsv(src: ImageRef<'_, Rgb8>) -> Image<Rgb8> {
    let mut dst = Image::zeros_like(src);
    rgb_to_hsv_into(src, dst.as_mut()).expect("same size");
    dst
}

/// HSV to RGB in float: `h` in sectors (0..6), `s`, `v` in the output scale.
/// OpenCV's `HSV2RGB_native`.
#[inline]
fn hsv_to_rgb_sector(mut h: f32, s: f32, v: f32) -> [f32; 3] {
    if s == 0.0 {
        return [v; 3];
    }
    if h < 0.0 {
        h += 6.0;
    }
    if h >= 6.0 {
        h -= 6.0;
    }
    let mut sector = h.floor() as i32;
    h -= sector as f32;
    if !(0..6).contains(&sector) {
        sector = 0;
        h = 0.0;
    }
    let tab = [
        v,
        v * (1.0 - s),
        v * (1.0 - s * h),
        v * (1.0 - s * (1.0 - h)),
    ];
    // (b, g, r) indices per sector, as OpenCV's sector_data.
    const SECTOR: [[usize; 3]; 6] = [
        [1, 3, 0],
        [1, 0, 2],
        [3, 0, 1],
        [0, 2, 1],
        [0, 1, 3],
        [2, 1, 0],
    ];
    let [bi, gi, ri] = SECTOR[sector as usize];
    [tab[ri], tab[gi], tab[bi]]
}

/// 8-bit HSV (OpenCV convention, H in 0..180) back to RGB
/// (`cv2.COLOR_HSV2RGB`): H, S, V are scaled to sectors and 0..1 in float,
/// converted, and rounded to nearest.
///
/// # Errors
/// [`crate::ImagingError::SizeMismatch`] if `dst` differs in size from `src`.
pub fn hsv_to_rgb_into(src: ImageRef<'_, Rgb8>, dst: ImageMut<'_, Rgb8>) -> Result<()> {
    for_rows(src, dst, |s, d| {
        for (d, &p) in d.iter_mut().zip(s) {
            let h = p[0] as f32 * (6.0 / 180.0);
            let c = hsv_to_rgb_sector(h, p[1] as f32 * (1.0 / 255.0), p[2] as f32 * (1.0 / 255.0));
            *d = c.map(|x| crate::depth::saturate_u8(x * 255.0));
        }
    })
}

/// Allocating [`hsv_to_rgb_into`].
pub fn hsv_to_rgb(src: ImageRef<'_, Rgb8>) -> Image<Rgb8> {
    let mut dst = Image::zeros_like(src);
    hsv_to_rgb_into(src, dst.as_mut()).expect("same size");
    dst
}

// ---------------------------------------------------------------- HSV, float

/// RGB (f32, 0..255 scale) to float HSV: H in degrees `[0, 360)`, S and V in
/// `0..=1`. The formula of OpenCV's `RGB2HSV_f` applied to `RGB / 255`
/// (`cv2.cvtColor(img / 255, cv2.COLOR_RGB2HSV)`): `V = max`,
/// `S = (max - min) / (max + eps)`, `H = 60 (g - b) / (max - min + eps)` (and
/// the +120 / +240 sectors), wrapped to non-negative.
///
/// # Errors
/// [`crate::ImagingError::SizeMismatch`] if `dst` differs in size from `src`.
pub fn rgb_to_hsv_f32_into(src: ImageRef<'_, RgbF32>, dst: ImageMut<'_, RgbF32>) -> Result<()> {
    for_rows(src, dst, |s, d| {
        for (d, p) in d.iter_mut().zip(s) {
            let (r, g, b) = (p[0] / 255.0, p[1] / 255.0, p[2] / 255.0);
            let v = r.max(g).max(b);
            let vmin = r.min(g).min(b);
            let diff = v - vmin;
            let s = diff / (v.abs() + f32::EPSILON);
            let k = 60.0 / (diff + f32::EPSILON);
            let mut h = if v == r {
                (g - b) * k
            } else if v == g {
                (b - r) * k + 120.0
            } else {
                (r - g) * k + 240.0
            };
            if h < 0.0 {
                h += 360.0;
            }
            *d = [h, s, v];
        }
    })
}

/// Allocating [`rgb_to_hsv_f32_into`].
pub fn rgb_to_hsv_f32(src: ImageRef<'_, RgbF32>) -> Image<RgbF32> {
    let mut dst = Image::zeros_like(src);
    rgb_to_hsv_f32_into(src, dst.as_mut()).expect("same size");
    dst
}

/// Float HSV (H in degrees, S and V in 0..1) to RGB f32 in 0..255 scale;
/// inverse of [`rgb_to_hsv_f32_into`] (OpenCV's `HSV2RGB_f` times 255).
///
/// # Errors
/// [`crate::ImagingError::SizeMismatch`] if `dst` differs in size from `src`.
pub fn hsv_f32_to_rgb_into(src: ImageRef<'_, RgbF32>, dst: ImageMut<'_, RgbF32>) -> Result<()> {
    for_rows(src, dst, |s, d| {
        for (d, p) in d.iter_mut().zip(s) {
            let c = hsv_to_rgb_sector(p[0] * (6.0 / 360.0), p[1], p[2]);
            *d = c.map(|x| x * 255.0);
        }
    })
}

/// Allocating [`hsv_f32_to_rgb_into`].
pub fn hsv_f32_to_rgb(src: ImageRef<'_, RgbF32>) -> Image<RgbF32> {
    let mut dst = Image::zeros_like(src);
    hsv_f32_to_rgb_into(src, dst.as_mut()).expect("same size");
    dst
}

// ---------------------------------------------------------------- L*u*v*

/// sRGB (D65) to XYZ, rows X, Y, Z (OpenCV's `sRGB2XYZ_D65`).
const RGB2XYZ: [[f32; 3]; 3] = [
    [0.412453, 0.357580, 0.180423],
    [0.212671, 0.715160, 0.072169],
    [0.019334, 0.119193, 0.950227],
];
/// D65 white point (OpenCV's `D65`).
const WHITE: [f32; 3] = [0.950456, 1.0, 1.088754];

#[inline]
fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// One RGB pixel (0..1) to L*u*v* (L 0..100, u about -134..220, v about -140..122).
#[inline]
fn luv_pixel(p: [f32; 3], un: f32, vn: f32) -> [f32; 3] {
    let rgb = p.map(|c| srgb_to_linear(c.clamp(0.0, 1.0)));
    let m = RGB2XYZ;
    let x = m[0][0] * rgb[0] + m[0][1] * rgb[1] + m[0][2] * rgb[2];
    let y = m[1][0] * rgb[0] + m[1][1] * rgb[1] + m[1][2] * rgb[2];
    let z = m[2][0] * rgb[0] + m[2][1] * rgb[1] + m[2][2] * rgb[2];
    let l = if y > 0.008856 {
        116.0 * y.cbrt() - 16.0
    } else {
        903.3 * y
    };
    let d = 4.0 / (x + 15.0 * y + 3.0 * z).max(f32::EPSILON);
    let u = 13.0 * l * (x * d - un);
    let v = 13.0 * l * (2.25 * y * d - vn);
    [l, u, v]
}

fn white_uv() -> (f32, f32) {
    let [xn, yn, zn] = WHITE;
    let d = xn + 15.0 * yn + 3.0 * zn;
    (4.0 * xn / d, 9.0 * yn / d)
}

/// RGB (f32, 0..255 scale, sRGB gamma) to CIE L*u*v* under D65, as OpenCV's
/// `COLOR_RGB2Luv` on `RGB / 255`: linearise (sRGB curve), XYZ by the sRGB
/// matrix, `L = 116 Y^(1/3) - 16` (`903.3 Y` below 0.008856),
/// `u = 13 L (u' - u'_n)`, `v = 13 L (v' - v'_n)`. L in 0..100. OpenCV uses
/// spline tables for the curves; this computes them exactly (differences
/// below 0.05 on the fixtures).
///
/// # Errors
/// [`crate::ImagingError::SizeMismatch`] if `dst` differs in size from `src`.
pub fn rgb_to_luv_into(src: ImageRef<'_, RgbF32>, dst: ImageMut<'_, RgbF32>) -> Result<()> {
    let (un, vn) = white_uv();
    for_rows(src, dst, |s, d| {
        for (d, p) in d.iter_mut().zip(s) {
            *d = luv_pixel(p.map(|c| c / 255.0), un, vn);
        }
    })
}

/// Allocating [`rgb_to_luv_into`].
pub fn rgb_to_luv(src: ImageRef<'_, RgbF32>) -> Image<RgbF32> {
    let mut dst = Image::zeros_like(src);
    rgb_to_luv_into(src, dst.as_mut()).expect("same size");
    dst
}

/// 8-bit RGB to 8-bit L*u*v* in OpenCV's scaling (`COLOR_RGB2Luv` on `u8`):
/// `L * 255 / 100`, `(u + 134) * 255 / 354`, `(v + 140) * 255 / 262`, rounded.
/// OpenCV interpolates a 3-D table here; results agree within 1 level on
/// the fixtures, not bit for bit.
///
/// # Errors
/// [`crate::ImagingError::SizeMismatch`] if `dst` differs in size from `src`.
pub fn rgb8_to_luv8_into(src: ImageRef<'_, Rgb8>, dst: ImageMut<'_, Rgb8>) -> Result<()> {
    let (un, vn) = white_uv();
    let sat = crate::depth::saturate_u8;
    for_rows(src, dst, |s, d| {
        for (d, p) in d.iter_mut().zip(s) {
            let [l, u, v] = luv_pixel(p.map(|c| c as f32 / 255.0), un, vn);
            *d = [
                sat(l * (255.0 / 100.0)),
                sat((u + 134.0) * (255.0 / 354.0)),
                sat((v + 140.0) * (255.0 / 262.0)),
            ];
        }
    })
}

/// Allocating [`rgb8_to_luv8_into`].
pub fn rgb8_to_luv8(src: ImageRef<'_, Rgb8>) -> Image<Rgb8> {
    let mut dst = Image::zeros_like(src);
    rgb8_to_luv8_into(src, dst.as_mut()).expect("same size");
    dst
}

/// Plain references for the optimised kernels (tests and benches).
#[cfg(any(test, feature = "reference"))]
pub mod reference {
    use crate::image::{Image, ImageRef};
    use crate::pixel::Rgb8;

    /// RGB to gray by the rounded floating-point BT.601 formula on OpenCV's
    /// fixed-point weights: `round((9798 R + 19235 G + 3735 B) / 32768)`.
    pub fn rgb_to_gray(src: ImageRef<'_, Rgb8>) -> Image<u8> {
        src.map(|p| {
            let y = (9798.0 * p[0] as f64 + 19235.0 * p[1] as f64 + 3735.0 * p[2] as f64) / 32768.0;
            (y + 0.5).floor() as u8
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg_image(w: usize, h: usize, seed: u32) -> Image<Rgb8> {
        let mut s = seed;
        Image::from_fn(w, h, |_, _| {
            let mut c = [0u8; 3];
            for v in &mut c {
                s = s.wrapping_mul(1664525).wrapping_add(1013904223);
                *v = (s >> 24) as u8;
            }
            c
        })
        .unwrap()
    }

    #[test]
    fn gray_matches_reference_on_odd_sizes_and_views_on_every_path() {
        for path in crate::simd::paths() {
            let _pinned = crate::simd::force(path);
            for (w, h) in [(1, 7), (9, 1), (13, 11), (16, 3), (17, 2), (300, 120)] {
                let img = lcg_image(w, h, (w * 31 + h) as u32);
                assert_eq!(
                    rgb_to_gray(img.as_ref()),
                    reference::rgb_to_gray(img.as_ref()),
                    "{path:?} {w}x{h}"
                );
            }
            let img = lcg_image(20, 10, 5);
            let v = img.view(crate::Rect::new(3, 2, 11, 7)).unwrap();
            assert_eq!(rgb_to_gray(v), reference::rgb_to_gray(v), "{path:?}");
        }
    }

    #[test]
    fn gray_simd_row_matches_scalar_formula_on_all_rg_pairs() {
        // Every (R, G) pair with a B varying with both, in rows of odd
        // lengths so both the 16-pixel steps and the tails are covered.
        let px: Vec<Rgb8> = (0..1 << 16)
            .map(|i: u32| {
                let (r, g) = ((i >> 8) as u8, i as u8);
                [r, g, (r as u32 * 7 + g as u32 * 13) as u8]
            })
            .chain([[255, 255, 255], [0, 0, 0]])
            .collect();
        // Both builds: the AVX2 kernel and the portable `gray_row_body`,
        // which an AVX2 machine runs only when the portable path is pinned.
        for path in crate::simd::paths() {
            let _pinned = crate::simd::force(path);
            for len in [15, 16, 17, 33, 4099] {
                for chunk in px.chunks(len) {
                    let mut d = vec![0u8; chunk.len()];
                    gray_row(chunk, &mut d);
                    let want: Vec<u8> = chunk.iter().map(|&p| gray_px(p)).collect();
                    assert_eq!(d, want, "{path:?} len {len}");
                }
            }
        }
    }

    #[test]
    fn hsv_blocks_match_the_scalar_pixel_formula_on_every_path() {
        for path in crate::simd::paths() {
            let _pinned = crate::simd::force(path);
            for (w, h) in [(1, 5), (17, 1), (33, 7), (300, 120)] {
                let img = lcg_image(w, h, (w * 7 + h) as u32);
                assert_eq!(rgb_to_hsv(img.as_ref()), img.map(hsv8_pixel), "{path:?}");
            }
            let img = lcg_image(40, 9, 11);
            let v = img.view(crate::Rect::new(5, 1, 33, 7)).unwrap();
            assert_eq!(rgb_to_hsv(v), v.map(hsv8_pixel), "{path:?}");
        }
    }

    #[test]
    fn gray_of_primaries() {
        // (105, 176, 121) is 148.4990 with 14-bit weights, 148.5011 with 15-bit ones (OpenCV 5: 149).
        let img = Image::from_vec(
            4,
            1,
            vec![[255, 0, 0], [0, 255, 0], [0, 0, 255], [105, 176, 121]],
        )
        .unwrap();
        // 255 * 9798 / 32768 = 76.24, 255 * 19235 / 32768 = 149.69, 255 * 3735 / 32768 = 29.07
        assert_eq!(rgb_to_gray(img.as_ref()).as_slice(), &[76, 150, 29, 149]);
    }

    #[test]
    fn hsv_divisors_equal_opencv_f64_tables() {
        for i in 1..256 {
            let s = ((255u32 << HSV_SHIFT) as f64 / i as f64).round_ties_even() as i32;
            let h = ((180u32 << HSV_SHIFT) as f64 / (6.0 * i as f64)).round_ties_even() as i32;
            assert_eq!((sdiv(i), hdiv180(i)), (s, h), "entry {i}");
        }
        assert_eq!((sdiv(0), hdiv180(0)), (0, 0));
        for i in 1..256 {
            assert_eq!(round_small(1_044_480.0 / i as f32), sdiv(i));
            assert_eq!(round_small(122_880.0 / i as f32), hdiv180(i));
        }
        assert_eq!(
            (round_small(2.5), round_small(3.5), round_small(0.49)),
            (2, 4, 0)
        );
    }

    #[test]
    fn hsv_of_primaries_and_gray() {
        let img = Image::from_vec(
            5,
            1,
            vec![
                [255, 0, 0],
                [0, 255, 0],
                [0, 0, 255],
                [128, 128, 128],
                [255, 255, 0],
            ],
        )
        .unwrap();
        let hsv = rgb_to_hsv(img.as_ref());
        assert_eq!(
            hsv.as_slice(),
            &[
                [0, 255, 255],
                [60, 255, 255],
                [120, 255, 255],
                [0, 0, 128],
                [30, 255, 255]
            ]
        );
        let f = rgb_to_hsv_f32(crate::depth::rgb8_to_f32(img.as_ref()).as_ref());
        let b = f.get(2, 0);
        assert!((b[0] - 240.0).abs() < 1e-3 && (b[1] - 1.0).abs() < 1e-5 && b[2] == 1.0);
    }

    #[test]
    fn luv_of_white_and_black() {
        let img = Image::from_vec(2, 1, vec![[255.0f32; 3], [0.0; 3]]).unwrap();
        let luv = rgb_to_luv(img.as_ref());
        let w = luv.get(0, 0);
        assert!(
            (w[0] - 100.0).abs() < 1e-3 && w[1].abs() < 1e-2 && w[2].abs() < 1e-2,
            "{w:?}"
        );
        assert_eq!(luv.get(1, 0), [0.0, 0.0, 0.0]);
    }
}
