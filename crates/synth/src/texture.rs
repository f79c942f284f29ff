//! Procedural textures: continuous colour functions of a 2-D point.
//!
//! A texture is evaluated at a point of the surface's own frame (world
//! coordinates for the background, material coordinates for an object), so a
//! moving camera or object samples the very same function: the colour carried
//! by a surface point never changes, which is what makes the ground-truth flow
//! exact.

use super::rng::{hash2, splitmix64, unit_f64};

/// Multi-octave value noise ("fractal Brownian motion") mapped onto a
/// three-colour palette: natural-looking, smooth (C2 inside each lattice
/// cell thanks to the quintic fade `6t^5 - 15t^4 + 10t^3`, Perlin 2002), and
/// band-limited from below by `cell`, the finest lattice spacing.
///
/// Luminance-like detail mixes `colors[0]` and `colors[1]`; a coarser second
/// noise blends in `colors[2]` for large-scale colour variation.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseTexture {
    /// Palette (0..255 per channel): dark, light, and the low-frequency tint.
    pub colors: [[f32; 3]; 3],
    /// Finest lattice spacing in surface units (pixels at unit scale). Values
    /// of 3 or more keep the texture smooth at the pixel scale.
    pub cell: f64,
    /// Number of octaves (1..=8); octave `k` from the finest has spacing `cell * 2^k`.
    pub octaves: u32,
    /// Texture seed, mixed with the scene seed when the scene is built.
    pub seed: u64,
}

impl NoiseTexture {
    /// A noise texture with the given palette, finest cell, octaves and seed.
    pub fn new(colors: [[f32; 3]; 3], cell: f64, octaves: u32, seed: u64) -> Self {
        NoiseTexture {
            colors,
            cell,
            octaves,
            seed,
        }
    }
}

/// What a surface looks like.
///
/// # Example
/// ```
/// use synth::Texture;
/// let t = Texture::Flat([200.0, 20.0, 20.0]);
/// assert_eq!(t.eval(3.5, -7.0), [200.0, 20.0, 20.0]);
/// ```
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Texture {
    /// One colour (0..255 per channel).
    Flat([f32; 3]),
    /// Fractal value noise on a palette.
    Noise(NoiseTexture),
    /// Smooth sinusoidal stripes between two colours: `period` in surface
    /// units, `angle` of the stripe normal in radians.
    Stripes {
        /// The two colours.
        colors: [[f32; 3]; 2],
        /// Stripe period.
        period: f64,
        /// Direction of the stripe normal (radians).
        angle: f64,
    },
}

/// `floor(x)` as an integer and a float, without a libm call (baseline
/// x86-64 has no rounding instruction); exact for |x| < 2^62.
#[inline]
fn floor_i(x: f64) -> (i64, f64) {
    let i = x as i64;
    let i = if (i as f64) > x { i - 1 } else { i };
    (i, i as f64)
}

/// Quintic fade, C2-continuous at lattice lines.
#[inline]
fn fade(t: f64) -> f64 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// Value noise in `[0, 1)` at `(x, y)` in lattice units.
#[inline]
pub(crate) fn value_noise(seed: u64, x: f64, y: f64) -> f64 {
    let (xi, xf) = floor_i(x);
    let (yi, yf) = floor_i(y);
    let (fx, fy) = (fade(x - xf), fade(y - yf));
    let v00 = unit_f64(hash2(seed, xi, yi));
    let v10 = unit_f64(hash2(seed, xi + 1, yi));
    let v01 = unit_f64(hash2(seed, xi, yi + 1));
    let v11 = unit_f64(hash2(seed, xi + 1, yi + 1));
    let a = v00 + (v10 - v00) * fx;
    let b = v01 + (v11 - v01) * fx;
    a + (b - a) * fy
}

/// The four lattice values of the last cell one octave looked up.
#[derive(Debug, Clone, Copy)]
struct CellCache {
    xi: i64,
    yi: i64,
    v: [f64; 4],
}

const EMPTY_CELL: CellCache = CellCache {
    xi: i64::MIN,
    yi: i64::MIN,
    v: [0.0; 4],
};

/// Lattice values of the most recently visited cells of each octave, for one
/// texture (`owner`). Neighbouring pixels mostly fall in the same cells, so a
/// renderer that walks a row reuses them instead of rehashing; cached values
/// are the same hashes, so results are bit-identical with or without it.
#[derive(Debug, Clone)]
pub(crate) struct NoiseCache {
    owner: u32,
    cells: [CellCache; 10],
}

impl NoiseCache {
    pub(crate) fn new() -> Self {
        NoiseCache {
            owner: u32::MAX,
            cells: [EMPTY_CELL; 10],
        }
    }
}

/// [`value_noise`] through a one-cell cache; the octave seed is derived lazily.
#[inline]
fn value_noise_cached(seed: impl Fn() -> u64, x: f64, y: f64, c: &mut CellCache) -> f64 {
    let (xi, xf) = floor_i(x);
    let (yi, yf) = floor_i(y);
    if xi != c.xi || yi != c.yi {
        let s = seed();
        if yi == c.yi && xi == c.xi + 1 {
            c.v = [
                c.v[1],
                unit_f64(hash2(s, xi + 1, yi)),
                c.v[3],
                unit_f64(hash2(s, xi + 1, yi + 1)),
            ];
        } else if yi == c.yi && xi + 1 == c.xi {
            c.v = [
                unit_f64(hash2(s, xi, yi)),
                c.v[0],
                unit_f64(hash2(s, xi, yi + 1)),
                c.v[2],
            ];
        } else {
            c.v = [
                unit_f64(hash2(s, xi, yi)),
                unit_f64(hash2(s, xi + 1, yi)),
                unit_f64(hash2(s, xi, yi + 1)),
                unit_f64(hash2(s, xi + 1, yi + 1)),
            ];
        }
        c.xi = xi;
        c.yi = yi;
    }
    let (fx, fy) = (fade(x - xf), fade(y - yf));
    let [v00, v10, v01, v11] = c.v;
    let a = v00 + (v10 - v00) * fx;
    let b = v01 + (v11 - v01) * fx;
    a + (b - a) * fy
}

/// [`fbm`] through `cells` (one per octave).
fn fbm_cached(seed: u64, x: f64, y: f64, cell: f64, octaves: u32, cells: &mut [CellCache]) -> f64 {
    let mut inv = 1.0 / (cell * (1u64 << (octaves - 1)) as f64);
    let mut amp = 1.0;
    let (mut sum, mut norm) = (0.0, 0.0);
    for (o, c) in cells.iter_mut().enumerate().take(octaves as usize) {
        let s = || splitmix64(seed.wrapping_add(o as u64));
        sum += amp * value_noise_cached(s, x * inv + 0.37 * o as f64, y * inv + 0.61 * o as f64, c);
        norm += amp;
        amp *= PERSISTENCE;
        inv *= 2.0;
    }
    sum / norm
}

/// Amplitude ratio between successive octaves (finer octaves weaker).
const PERSISTENCE: f64 = 0.62;

/// Fractal sum of `octaves` value-noise octaves, finest spacing `cell`,
/// amplitude proportional to spacing, normalised to `[0, 1)`.
fn fbm(seed: u64, x: f64, y: f64, cell: f64, octaves: u32) -> f64 {
    let mut inv = 1.0 / (cell * (1u64 << (octaves - 1)) as f64);
    let mut amp = 1.0;
    let (mut sum, mut norm) = (0.0, 0.0);
    for o in 0..octaves {
        let s = splitmix64(seed.wrapping_add(o as u64));
        // Offset each octave so lattice lines of different octaves do not align.
        sum += amp * value_noise(s, x * inv + 0.37 * o as f64, y * inv + 0.61 * o as f64);
        norm += amp;
        amp *= PERSISTENCE;
        inv *= 2.0;
    }
    sum / norm
}

/// Cubic smoothstep from `e0` to `e1` (C1, flat at both ends).
#[inline]
fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    // `1 / (e1 - e0)` folds to a constant at the (inlined) call sites.
    let t = ((x - e0) * (1.0 / (e1 - e0))).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[inline]
fn lerp3(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    [
        a[0] + (b[0] - a[0]) * t,
        a[1] + (b[1] - a[1]) * t,
        a[2] + (b[2] - a[2]) * t,
    ]
}

impl Texture {
    /// The colour (0..255 per channel, f32) at surface point `(x, y)`.
    pub fn eval(&self, x: f64, y: f64) -> [f32; 3] {
        match self {
            Texture::Flat(c) => *c,
            Texture::Noise(n) => {
                let detail = fbm(n.seed, x, y, n.cell, n.octaves);
                let t = smoothstep(0.2, 0.8, detail) as f32;
                let c = lerp3(n.colors[0], n.colors[1], t);
                let coarse = n.cell * (1u64 << n.octaves) as f64;
                let tint = fbm(splitmix64(n.seed ^ 0x5EED), x, y, coarse, 2);
                lerp3(c, n.colors[2], 0.8 * smoothstep(0.35, 0.75, tint) as f32)
            }
            Texture::Stripes {
                colors,
                period,
                angle,
            } => {
                let d = x * angle.cos() + y * angle.sin();
                let t = 0.5 - 0.5 * (d * std::f64::consts::TAU / period).cos();
                lerp3(colors[0], colors[1], t as f32)
            }
        }
    }

    /// [`Texture::eval`] through a lattice cache tagged `owner` (the cache is
    /// reset when the owner changes). Bit-identical to `eval`.
    #[inline]
    pub(crate) fn eval_cached(
        &self,
        x: f64,
        y: f64,
        cache: &mut NoiseCache,
        owner: u32,
    ) -> [f32; 3] {
        let Texture::Noise(n) = self else {
            return self.eval(x, y);
        };
        if cache.owner != owner {
            cache.owner = owner;
            cache.cells = [EMPTY_CELL; 10];
        }
        let (detail_cells, tint_cells) = cache.cells.split_at_mut(8);
        let detail = fbm_cached(n.seed, x, y, n.cell, n.octaves, detail_cells);
        let t = smoothstep(0.2, 0.8, detail) as f32;
        let c = lerp3(n.colors[0], n.colors[1], t);
        let coarse = n.cell * (1u64 << n.octaves) as f64;
        let tint = fbm_cached(splitmix64(n.seed ^ 0x5EED), x, y, coarse, 2, tint_cells);
        lerp3(c, n.colors[2], 0.8 * smoothstep(0.35, 0.75, tint) as f32)
    }

    /// The same texture with its seed mixed with `salt` (flat and stripe textures are unchanged).
    pub(crate) fn reseeded(&self, salt: u64) -> Texture {
        match self {
            Texture::Noise(n) => Texture::Noise(NoiseTexture {
                seed: splitmix64(n.seed ^ salt),
                ..n.clone()
            }),
            other => other.clone(),
        }
    }

    /// Checks the parameters (`what` names the surface in the error).
    pub(crate) fn validate(&self, what: &'static str) -> crate::Result<()> {
        let bad = match self {
            Texture::Flat(_) => false,
            Texture::Noise(n) => {
                !(n.cell.is_finite() && n.cell > 0.0 && (1..=8).contains(&n.octaves))
            }
            Texture::Stripes { period, angle, .. } => {
                !(period.is_finite() && *period > 0.0 && angle.is_finite())
            }
        };
        if bad {
            return Err(crate::SynthError::param(
                what,
                "texture needs a finite cell/period > 0 and 1..=8 octaves",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_noise_interpolates_lattice_values() {
        let s = 11;
        assert_eq!(value_noise(s, 3.0, -2.0), unit_f64(hash2(s, 3, -2)));
        // Halfway along an edge the quintic fade is 1/2: the mean of the two ends.
        let mid = value_noise(s, 3.5, -2.0);
        let want = 0.5 * (unit_f64(hash2(s, 3, -2)) + unit_f64(hash2(s, 4, -2)));
        assert!((mid - want).abs() < 1e-12);
    }

    #[test]
    fn noise_texture_is_continuous_and_varied() {
        let t = Texture::Noise(NoiseTexture::new(
            [[0.0; 3], [255.0; 3], [0.0, 255.0, 0.0]],
            4.0,
            4,
            3,
        ));
        let (mut lo, mut hi) = (f32::MAX, f32::MIN);
        for i in 0..2000 {
            let x = i as f64 * 0.173;
            let a = t.eval(x, 5.0);
            let b = t.eval(x + 1e-4, 5.0);
            assert!((a[0] - b[0]).abs() < 0.1, "jump at {x}");
            lo = lo.min(a[0]);
            hi = hi.max(a[0]);
        }
        assert!(hi - lo > 100.0, "texture too flat: {lo}..{hi}");
        // The cached evaluation (as the renderer walks rows) is bit-identical.
        let mut cache = NoiseCache::new();
        for i in 0..3000 {
            let (x, y) = (i as f64 * 0.31 - 200.0, (i / 40) as f64 * 0.7 - 9.0);
            assert_eq!(t.eval_cached(x, y, &mut cache, 0), t.eval(x, y));
        }
    }
}
