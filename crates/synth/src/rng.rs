//! Seeded, platform-stable pseudo-random numbers (integer arithmetic only).
//!
//! Everything random in the synthetic generator flows from [`splitmix64`]
//! (Steele, Lea and Flood, "Fast splittable pseudorandom number generators",
//! OOPSLA 2014): lattice values of the noise textures, blob shapes, sensor
//! noise. It uses only wrapping integer operations, so the same seed gives the
//! same bits on every platform and at every thread count (values are hashed
//! from coordinates, never drawn from a shared sequential stream).

/// The SplitMix64 finaliser: a bijective 64-bit mix of `z + golden gamma`.
#[inline]
pub const fn splitmix64(z: u64) -> u64 {
    mix64(z.wrapping_add(0x9E37_79B9_7F4A_7C15))
}

/// The SplitMix64 output mix (Stafford's "Mix13" variant of the MurmurHash3 finaliser).
#[inline]
const fn mix64(z: u64) -> u64 {
    let mut z = z;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Hash of a seed and an integer lattice point, uniformly spread over `u64`.
#[inline]
pub fn hash2(seed: u64, x: i64, y: i64) -> u64 {
    splitmix64(
        seed ^ (x as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (y as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F),
    )
}

/// The top 53 bits of `h` as a float in `[0, 1)` (exact conversion).
#[inline]
pub fn unit_f64(h: u64) -> f64 {
    (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// An approximately standard normal value from one 64-bit hash: the
/// Irwin-Hall sum of four 16-bit uniforms, centred and scaled to unit
/// variance (`(sum - 2) * sqrt(3)`, support `[-2 sqrt 3, 2 sqrt 3]`). Pure
/// arithmetic, so it is bit-identical on every platform, unlike Box-Muller,
/// whose `ln` and `cos` come from the platform's libm.
#[inline]
pub fn gaussian_from_hash(h: u64) -> f32 {
    let mut s = 0u32;
    for i in 0..4 {
        s += ((h >> (16 * i)) & 0xFFFF) as u32;
    }
    // Each 16-bit lane, read as (v + 0.5) / 65536, is uniform on (0, 1).
    let sum = (s as f32 + 2.0) / 65536.0;
    (sum - 2.0) * 1.732_050_8
}

/// A small sequential generator (SplitMix64) for building scenes: shapes,
/// colours and layouts drawn from a seed.
///
/// # Example
/// ```
/// use synth::SplitMix64;
/// let mut a = SplitMix64::new(7);
/// let mut b = SplitMix64::new(7);
/// assert_eq!(a.next_u64(), b.next_u64());
/// let x = a.uniform(2.0, 3.0);
/// assert!((2.0..3.0).contains(&x));
/// ```
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator started at `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        mix64(self.state)
    }
    /// A float uniform in `[0, 1)`.
    pub fn next_f64(&mut self) -> f64 {
        unit_f64(self.next_u64())
    }
    /// A float uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_the_published_reference_stream() {
        // First outputs of the reference SplitMix64 (Vigna's splitmix64.c) seeded with 0.
        let mut g = SplitMix64::new(0);
        assert_eq!(g.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(g.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(g.next_u64(), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn gaussian_has_unit_variance() {
        let n = 200_000u64;
        let (mut s, mut s2) = (0.0f64, 0.0f64);
        for i in 0..n {
            let g = gaussian_from_hash(splitmix64(i)) as f64;
            s += g;
            s2 += g * g;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.02, "variance {var}");
    }
}
