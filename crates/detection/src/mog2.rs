//! Zivkovic's adaptive Gaussian mixture (MOG2) with shadow detection, with
//! the semantics of OpenCV's `BackgroundSubtractorMOG2`
//! (`modules/video/src/bgfg_gaussmix2.cpp`).
//!
//! Z. Zivkovic, *Improved adaptive Gaussian mixture model for background
//! subtraction*, ICPR 2004; Z. Zivkovic, F. van der Heijden, *Efficient
//! adaptive density estimation per image pixel for the task of background
//! subtraction*, PRL 27(7), 2006. Shadows: Prati, Mikic, Trivedi, Cucchiara,
//! *Detecting moving shadows*, PAMI 2003.
//!
//! Per pixel, up to `n_mixtures` isotropic Gaussians (weight w, variance s²,
//! mean mu), sorted by weight. For a sample x with squared distance
//! d² = |x - mu|²: the pixel is background if d² < T_b s² for a component
//! among the first ones whose weights sum to less than `background_ratio`;
//! the first component with d² < T_g s² is updated (w += a(1 - w) - a c_T,
//! mu += (a/w)(x - mu), s² += (a/w)(d² - s²), clamped to [var_min, var_max]),
//! the others decay (w = (1 - a) w - a c_T) and are pruned when negative
//! (the Dirichlet prior of the paper). With no match a component with
//! weight a and variance `var_init` is added (or replaces the weakest).
//! The learning rate is a = 1 / min(2 n, history) for frame n unless set.
//!
//! State is f32, laid out row by row (weight/variance pairs, then means), so
//! each rayon task owns the rows it updates.

use crate::error::{Result, param};
use crate::frame::{Frame, FrameBuf, SequenceGuard};
use crate::{Detector, SHADOW};
use imaging::ImageMut;
use rayon::prelude::*;

/// Parameters of [`Mog2`]. Defaults are OpenCV's
/// `createBackgroundSubtractorMOG2(history=500, varThreshold=16,
/// detectShadows=true)` and the constants of `bgfg_gaussmix2.cpp`.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Mog2Params {
    /// Frames of history; the automatic learning rate is 1 / min(2n, history). OpenCV: 500.
    pub history: usize,
    /// T_b: squared Mahalanobis threshold for "background". OpenCV: 16.
    pub var_threshold: f32,
    /// Whether to label shadows with [`SHADOW`]. OpenCV: true.
    pub detect_shadows: bool,
    /// Maximum number of Gaussians per pixel (1..=255). OpenCV: 5.
    pub n_mixtures: usize,
    /// T_B = 1 - c_f: weight mass that counts as background. OpenCV: 0.9.
    pub background_ratio: f32,
    /// T_g: squared distance to match (update) a component. OpenCV: 9.
    pub var_threshold_gen: f32,
    /// Variance of a new component. OpenCV: 15.
    pub var_init: f32,
    /// Lower variance bound. OpenCV: 4.
    pub var_min: f32,
    /// Upper variance bound. OpenCV: 5 * 15 = 75.
    pub var_max: f32,
    /// c_T, complexity reduction prior. OpenCV: 0.05.
    pub complexity_reduction: f32,
    /// Mask value of shadow pixels. OpenCV: 127.
    pub shadow_value: u8,
    /// tau: a shadow is at most 1/tau times darker. OpenCV: 0.5.
    pub shadow_threshold: f32,
    /// Fixed learning rate in [0, 1]; `None` is OpenCV's -1 (automatic).
    /// 1 re-initialises the model on every frame, as in OpenCV.
    pub learning_rate: Option<f64>,
}

impl Default for Mog2Params {
    fn default() -> Self {
        Mog2Params {
            history: 500,
            var_threshold: 16.0,
            detect_shadows: true,
            n_mixtures: 5,
            background_ratio: 0.9,
            var_threshold_gen: 9.0,
            var_init: 15.0,
            var_min: 4.0,
            var_max: 75.0,
            complexity_reduction: 0.05,
            shadow_value: SHADOW,
            shadow_threshold: 0.5,
            learning_rate: None,
        }
    }
}

impl Mog2Params {
    /// OpenCV defaults with the given history, threshold and shadow switch
    /// (the arguments of `createBackgroundSubtractorMOG2`).
    pub fn new(history: usize, var_threshold: f32, detect_shadows: bool) -> Self {
        Mog2Params {
            history,
            var_threshold,
            detect_shadows,
            ..Self::default()
        }
    }
    /// With a fixed learning rate.
    pub fn with_learning_rate(mut self, rate: f64) -> Self {
        self.learning_rate = Some(rate);
        self
    }

    fn validate(&self) -> Result<()> {
        if self.history == 0 {
            return Err(param("history", "must be at least 1"));
        }
        if !(1..=255).contains(&self.n_mixtures) {
            return Err(param("n_mixtures", "must be in 1..=255"));
        }
        let pos = [
            ("var_threshold", self.var_threshold),
            ("var_threshold_gen", self.var_threshold_gen),
            ("var_init", self.var_init),
            ("var_min", self.var_min),
            ("var_max", self.var_max),
        ];
        for (name, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(param(name, format!("must be finite and > 0, got {v}")));
            }
        }
        if !(0.0..=1.0).contains(&self.background_ratio) {
            return Err(param("background_ratio", "must be in [0, 1]"));
        }
        if !(0.0..=1.0).contains(&self.complexity_reduction) {
            return Err(param("complexity_reduction", "must be in [0, 1]"));
        }
        if !(0.0..=1.0).contains(&self.shadow_threshold) {
            return Err(param("shadow_threshold", "must be in [0, 1]"));
        }
        if let Some(a) = self.learning_rate
            && !(0.0..=1.0).contains(&a)
        {
            return Err(param(
                "learning_rate",
                format!("must be in [0, 1], got {a}"),
            ));
        }
        Ok(())
    }
}

/// The per-frame constants of the update (OpenCV's `MOG2Invoker` fields).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Consts {
    pub(crate) nmix: usize,
    pub(crate) alpha: f32,
    pub(crate) tb: f32,
    pub(crate) big_tb: f32,
    pub(crate) tg: f32,
    pub(crate) var_init: f32,
    pub(crate) var_min: f32,
    pub(crate) var_max: f32,
    pub(crate) prune: f32,
    pub(crate) tau: f32,
    pub(crate) shadows: bool,
    pub(crate) shadow_value: u8,
}

/// MOG2 background subtractor (see the module docs).
///
/// # Example
/// ```
/// use detection::{Detector, Mog2, mog2::Mog2Params};
/// let mut det = Mog2::new(Mog2Params::default())?;
/// let bg = imaging::Image::<u8>::filled(16, 8, 100)?;
/// let mut mask = imaging::Image::<u8>::new(16, 8)?;
/// for _ in 0..20 {
///     det.apply((&bg).into(), mask.as_mut())?;
/// }
/// let mut fg = bg.clone();
/// fg.set(5, 5, 250);
/// det.apply((&fg).into(), mask.as_mut())?;
/// assert_eq!(mask.get(5, 5), 255);
/// assert_eq!(mask.get(4, 5), 0);
/// # Ok::<(), detection::DetectionError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Mog2 {
    params: Mog2Params,
    guard: SequenceGuard,
    nframes: usize,
    /// (weight, variance) per component, `width * nmix` per row.
    gmm: Vec<[f32; 2]>,
    /// Means, `width * nmix * channels` per row.
    mean: Vec<f32>,
    /// Components in use per pixel.
    used: Vec<u8>,
}

impl Mog2 {
    /// A MOG2 model with `params`.
    ///
    /// # Errors
    /// `InvalidParameter` for history 0, n_mixtures outside 1..=255,
    /// non-positive thresholds or variances, ratios outside [0, 1], a
    /// learning rate outside [0, 1].
    pub fn new(params: Mog2Params) -> Result<Self> {
        params.validate()?;
        Ok(Mog2 {
            params,
            guard: SequenceGuard::default(),
            nframes: 0,
            gmm: Vec::new(),
            mean: Vec::new(),
            used: Vec::new(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &Mog2Params {
        &self.params
    }

    fn init(&mut self, w: usize, h: usize, cn: usize) {
        let nm = self.params.n_mixtures;
        self.gmm.clear();
        self.gmm.resize(w * h * nm, [0.0; 2]);
        self.mean.clear();
        self.mean.resize(w * h * nm * cn, 0.0);
        self.used.clear();
        self.used.resize(w * h, 0);
        self.nframes = 0;
    }

    /// The update constants for the next frame, and advances the frame count
    /// (OpenCV's `apply`).
    fn next_consts(&mut self) -> Consts {
        let p = &self.params;
        self.nframes += 1;
        let lr = match p.learning_rate {
            Some(a) if self.nframes > 1 => a,
            _ => 1.0 / (2 * self.nframes).min(p.history) as f64,
        };
        Consts {
            nmix: p.n_mixtures,
            alpha: lr as f32,
            tb: p.var_threshold,
            big_tb: p.background_ratio,
            tg: p.var_threshold_gen,
            var_init: p.var_init,
            var_min: p.var_min.min(p.var_max),
            var_max: p.var_min.max(p.var_max),
            prune: (-lr * p.complexity_reduction as f64) as f32,
            tau: p.shadow_threshold,
            shadows: p.detect_shadows,
            shadow_value: p.shadow_value,
        }
    }

    fn check_frame(&mut self, frame: Frame<'_>, mask: &ImageMut<'_, u8>) -> Result<()> {
        let first = self.guard.check(frame, mask)?;
        if first || self.params.learning_rate.is_some_and(|a| a >= 1.0) {
            let (w, h) = frame.dims();
            self.init(w, h, frame.channels());
        }
        Ok(())
    }

    /// [`Detector::apply`] through the plain per-pixel reference code,
    /// sequentially (for tests and benches).
    ///
    /// # Errors
    /// As [`Detector::apply`].
    #[cfg(any(test, feature = "reference"))]
    pub fn apply_reference(&mut self, frame: Frame<'_>, mut mask: ImageMut<'_, u8>) -> Result<()> {
        self.check_frame(frame, &mask)?;
        let k = self.next_consts();
        let (w, h) = frame.dims();
        let cn = frame.channels();
        let nm = k.nmix;
        for y in 0..h {
            let row = frame.row(y);
            let mrow = mask.row_mut(y);
            for x in 0..w {
                let i = y * w + x;
                let data: Vec<f32> = row[x * cn..(x + 1) * cn]
                    .iter()
                    .map(|&v| v as f32)
                    .collect();
                mrow[x] = reference::update_pixel(
                    &data,
                    &mut self.gmm[i * nm..(i + 1) * nm],
                    &mut self.mean[i * nm * cn..(i + 1) * nm * cn],
                    &mut self.used[i],
                    &k,
                );
            }
        }
        Ok(())
    }
}

impl Detector for Mog2 {
    fn name(&self) -> &'static str {
        "mog2"
    }

    fn apply(&mut self, frame: Frame<'_>, mut mask: ImageMut<'_, u8>) -> Result<()> {
        self.check_frame(frame, &mask)?;
        let k = self.next_consts();
        let (w, _) = frame.dims();
        let cn = frame.channels();
        let nm = k.nmix;
        mask.par_rows_mut()
            .zip(self.gmm.par_chunks_mut(w * nm))
            .zip(self.mean.par_chunks_mut(w * nm * cn))
            .zip(self.used.par_chunks_mut(w))
            .with_min_len(band_rows(w))
            .for_each(|((((y, m), g), mu), u)| {
                let src = frame.row(y);
                match (cn, nm) {
                    (3, 5) => update_row::<3, 5>(src, m, g, mu, u, &k),
                    (3, _) => update_row::<3, 0>(src, m, g, mu, u, &k),
                    (_, 5) => update_row::<1, 5>(src, m, g, mu, u, &k),
                    _ => update_row::<1, 0>(src, m, g, mu, u, &k),
                }
            });
        Ok(())
    }

    fn background_into(&self, dst: &mut FrameBuf) -> Result<bool> {
        let Some((w, h, cn)) = self.guard.shape() else {
            return Ok(false);
        };
        let nm = self.params.n_mixtures;
        let ratio = self.params.background_ratio;
        dst.fill_rows(w, h, cn, |y, out| {
            for x in 0..w {
                let i = y * w + x;
                let g = &self.gmm[i * nm..(i + 1) * nm];
                let mu = &self.mean[i * nm * cn..(i + 1) * nm * cn];
                let mut acc = [0f32; 3];
                let mut total = 0f32;
                for (m, gm) in g.iter().enumerate().take(self.used[i] as usize) {
                    for c in 0..cn {
                        acc[c] += gm[0] * mu[m * cn + c];
                    }
                    total += gm[0];
                    if total > ratio {
                        break;
                    }
                }
                let inv = if total.abs() > f32::EPSILON {
                    1.0 / total
                } else {
                    0.0
                };
                for c in 0..cn {
                    out[x * cn + c] = imaging::depth::saturate_u8(acc[c] * inv);
                }
            }
        })?;
        Ok(true)
    }

    fn reset(&mut self) {
        self.guard.reset();
        self.nframes = 0;
    }
}

/// Rows per rayon task of the MOG2 update: bands of about 4k pixels, 1 to 16
/// rows, so a 320x240 frame makes 20 tasks (balanced on a few threads, small
/// scheduling overhead) and each row stays owned by one task.
fn band_rows(width: usize) -> usize {
    (4096 / width.max(1)).clamp(1, 16)
}

/// One row of the MOG2 update, specialised on the channel count and, when
/// `NM > 0`, on the number of components (`NM == 0`: `k.nmix` at run time).
#[inline]
fn update_row<const CN: usize, const NM: usize>(
    src: &[u8],
    mask: &mut [u8],
    gmm: &mut [[f32; 2]],
    mean: &mut [f32],
    used: &mut [u8],
    k: &Consts,
) {
    let nm = if NM > 0 { NM } else { k.nmix };
    for ((((px, m), g), mu), u) in src
        .chunks_exact(CN)
        .zip(mask.iter_mut())
        .zip(gmm.chunks_exact_mut(nm))
        .zip(mean.chunks_exact_mut(nm * CN))
        .zip(used.iter_mut())
    {
        let mut data = [0f32; CN];
        for c in 0..CN {
            data[c] = px[c] as f32;
        }
        *m = update_pixel::<CN>(&data, nm, g, mu, u, k);
    }
}

/// The MOG2 update of one pixel (OpenCV's `MOG2Invoker` loop body, same
/// operations in the same order as [`reference::update_pixel`]); returns the
/// mask value. `g` holds `nm` components, `mu` `nm * CN` means.
#[inline(always)]
fn update_pixel<const CN: usize>(
    data: &[f32; CN],
    nm: usize,
    g: &mut [[f32; 2]],
    mu: &mut [f32],
    u: &mut u8,
    k: &Consts,
) -> u8 {
    // Lengths the compiler can see, so the indexing below is check-free.
    let g = &mut g[..nm];
    let mu = &mut mu[..nm * CN];
    let alpha1 = 1.0 - k.alpha;
    let n_new = (*u as usize).min(nm);
    let mut nmodes = n_new;
    let mut background = false;
    let mut fits = false;
    let mut total = 0f32;
    let mut mode = 0;
    // Search: decay each component until one matches the sample.
    while mode < nmodes {
        let mut weight = alpha1 * g[mode][0] + k.prune;
        let mut swaps = 0;
        let var = g[mode][1];
        let mut d = [0f32; CN];
        let mut dist2 = 0f32;
        for c in 0..CN {
            d[c] = mu[mode * CN + c] - data[c];
            dist2 += d[c] * d[c];
        }
        if total < k.big_tb && dist2 < k.tb * var {
            background = true;
        }
        if dist2 < k.tg * var {
            fits = true;
            weight += k.alpha;
            let kk = k.alpha / weight;
            for c in 0..CN {
                mu[mode * CN + c] -= kk * d[c];
            }
            let varnew = (var + kk * (dist2 - var)).max(k.var_min).min(k.var_max);
            g[mode][1] = varnew;
            let mut i = mode;
            while i > 0 {
                if weight < g[i - 1][0] {
                    break;
                }
                swaps += 1;
                g.swap(i, i - 1);
                for c in 0..CN {
                    mu.swap(i * CN + c, (i - 1) * CN + c);
                }
                i -= 1;
            }
        }
        if weight < -k.prune {
            weight = 0.0;
            nmodes -= 1;
        }
        g[mode - swaps][0] = weight;
        total += weight;
        mode += 1;
        if fits {
            break;
        }
    }
    // The rest only decay (and may be pruned, which also ends the loop
    // early, as OpenCV's `mode < nmodes`).
    while mode < nmodes {
        let mut weight = alpha1 * g[mode][0] + k.prune;
        if weight < -k.prune {
            weight = 0.0;
            nmodes -= 1;
        }
        g[mode][0] = weight;
        total += weight;
        mode += 1;
    }
    let inv = 1.0 / total;
    for gm in g.iter_mut().take(nmodes) {
        gm[0] *= inv;
    }
    nmodes = n_new;
    if !fits && k.alpha > 0.0 {
        let mode = if nmodes == nm {
            nm - 1
        } else {
            nmodes += 1;
            nmodes - 1
        };
        if nmodes == 1 {
            g[mode][0] = 1.0;
        } else {
            g[mode][0] = k.alpha;
            for gm in g.iter_mut().take(nmodes - 1) {
                gm[0] *= alpha1;
            }
        }
        for c in 0..CN {
            mu[mode * CN + c] = data[c];
        }
        g[mode][1] = k.var_init;
        let mut i = nmodes - 1;
        while i > 0 {
            if k.alpha < g[i - 1][0] {
                break;
            }
            g.swap(i, i - 1);
            for c in 0..CN {
                mu.swap(i * CN + c, (i - 1) * CN + c);
            }
            i -= 1;
        }
    }
    *u = nmodes as u8;
    if background {
        0
    } else if k.shadows && shadow::<CN>(data, nmodes, g, mu, k) {
        k.shadow_value
    } else {
        255
    }
}

/// Prati et al.'s test: the sample is a darker copy a·mu of a background
/// component (tau <= a <= 1) with small colour distortion |a·mu - x|² < T_b s² a².
#[inline]
fn shadow<const CN: usize>(
    data: &[f32; CN],
    nmodes: usize,
    g: &[[f32; 2]],
    mu: &[f32],
    k: &Consts,
) -> bool {
    let mut tw = 0f32;
    for mode in 0..nmodes {
        let m = &mu[mode * CN..mode * CN + CN];
        let mut num = 0f32;
        let mut den = 0f32;
        for c in 0..CN {
            num += data[c] * m[c];
            den += m[c] * m[c];
        }
        if den == 0.0 {
            return false;
        }
        if num <= den && num >= k.tau * den {
            let a = num / den;
            let mut d2 = 0f32;
            for c in 0..CN {
                let dd = a * m[c] - data[c];
                d2 += dd * dd;
            }
            if d2 < k.tb * g[mode][1] * a * a {
                return true;
            }
        }
        tw += g[mode][0];
        if tw > k.big_tb {
            return false;
        }
    }
    false
}

/// Plain per-pixel MOG2 update over a runtime channel count, written for
/// reading rather than speed; the optimised row kernel must agree with it bit
/// for bit.
#[cfg(any(test, feature = "reference"))]
pub(crate) mod reference {
    use super::Consts;

    /// Swaps components `i` and `j` (weight, variance and mean).
    fn swap(g: &mut [[f32; 2]], mean: &mut [f32], cn: usize, i: usize, j: usize) {
        g.swap(i, j);
        for c in 0..cn {
            mean.swap(i * cn + c, j * cn + c);
        }
    }

    /// Updates one pixel's mixture with sample `x` and returns its mask value.
    pub fn update_pixel(
        x: &[f32],
        g: &mut [[f32; 2]],
        mean: &mut [f32],
        used: &mut u8,
        k: &Consts,
    ) -> u8 {
        let cn = x.len();
        let alpha1 = 1.0 - k.alpha;
        let n_before = *used as usize;
        let mut n_alive = n_before;
        let mut background = false;
        let mut matched = false;
        let mut total = 0f32;
        // `n_alive` shrinks as components are pruned, which also ends the loop
        // early (OpenCV's `mode < nmodes`).
        let mut m = 0;
        while m < n_alive {
            // Decay every weight, with the Dirichlet prior pushing it down by -prune.
            let mut w = alpha1 * g[m][0] + k.prune;
            // The matched component moves up; its new weight goes where it lands.
            let mut at = m;
            if !matched {
                let var = g[m][1];
                let diff: Vec<f32> = (0..cn).map(|c| mean[m * cn + c] - x[c]).collect();
                let d2: f32 = diff.iter().fold(0.0, |s, d| s + d * d);
                if total < k.big_tb && d2 < k.tb * var {
                    background = true;
                }
                if d2 < k.tg * var {
                    matched = true;
                    w += k.alpha;
                    let rate = k.alpha / w;
                    for c in 0..cn {
                        mean[m * cn + c] -= rate * diff[c];
                    }
                    g[m][1] = (var + rate * (d2 - var)).clamp(k.var_min, k.var_max);
                    // Bubble the matched component up to keep weights sorted.
                    while at > 0 && w >= g[at - 1][0] {
                        swap(g, mean, cn, at, at - 1);
                        at -= 1;
                    }
                }
            }
            if w < -k.prune {
                w = 0.0;
                n_alive -= 1;
            }
            g[at][0] = w;
            total += w;
            m += 1;
        }
        let inv = 1.0 / total;
        for gm in g.iter_mut().take(n_alive) {
            gm[0] *= inv;
        }
        let mut n = n_before;
        if !matched && k.alpha > 0.0 {
            let slot = if n == k.nmix {
                n - 1
            } else {
                n += 1;
                n - 1
            };
            if n == 1 {
                g[slot][0] = 1.0;
            } else {
                g[slot][0] = k.alpha;
                for gm in g.iter_mut().take(n - 1) {
                    gm[0] *= alpha1;
                }
            }
            mean[slot * cn..slot * cn + cn].copy_from_slice(x);
            g[slot][1] = k.var_init;
            let mut i = n - 1;
            while i > 0 && k.alpha >= g[i - 1][0] {
                swap(g, mean, cn, i, i - 1);
                i -= 1;
            }
        }
        *used = n as u8;
        if background {
            return 0;
        }
        if k.shadows {
            let mut tw = 0f32;
            for m in 0..n {
                let mu = &mean[m * cn..m * cn + cn];
                let num: f32 = (0..cn).fold(0.0, |s, c| s + x[c] * mu[c]);
                let den: f32 = mu.iter().fold(0.0, |s, v| s + v * v);
                if den == 0.0 {
                    return 255;
                }
                if num <= den && num >= k.tau * den {
                    let a = num / den;
                    let d2: f32 =
                        (0..cn).fold(0.0, |s, c| s + (a * mu[c] - x[c]) * (a * mu[c] - x[c]));
                    if d2 < k.tb * g[m][1] * a * a {
                        return k.shadow_value;
                    }
                }
                tw += g[m][0];
                if tw > k.big_tb {
                    return 255;
                }
            }
        }
        255
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use imaging::{Image, Rect};

    fn hash(x: usize, y: usize, t: usize) -> u32 {
        let mut z = (x as u32).wrapping_mul(0x9E37_79B9)
            ^ (y as u32).wrapping_mul(0x85EB_CA6B)
            ^ (t as u32).wrapping_mul(0xC2B2_AE35);
        z ^= z >> 15;
        z = z.wrapping_mul(0x2C1B_3C6D);
        z ^ (z >> 13)
    }

    /// The specialised kernels (default 5 components, and a run-time count)
    /// leave the same state and masks as the reference, bit for bit, on
    /// strided views of odd sizes, gray and colour, automatic and fixed
    /// learning rates, with and without shadows.
    #[test]
    fn optimised_state_equals_reference_state() {
        // The frames exercise every outcome: foreground and shadow somewhere.
        let (mut fg_seen, mut shadow_seen) = (false, false);
        for &(w, h) in &[(1, 7), (7, 1), (13, 5), (40, 3)] {
            for colour in [false, true] {
                for (nm, lr, shadows) in [
                    (5, None, true),
                    (4, Some(0.1), true),
                    (5, Some(0.02), false),
                ] {
                    let mut p = Mog2Params::new(50, 16.0, shadows);
                    p.n_mixtures = nm;
                    p.learning_rate = lr;
                    let mut fast = Mog2::new(p.clone()).unwrap();
                    let mut slow = Mog2::new(p).unwrap();
                    let mut seen = [false; 256];
                    for t in 0..80 {
                        let big = Image::from_fn(w + 2, h, |x, y| {
                            let r = hash(x, y, t);
                            match r % 8 {
                                0 => (r >> 8) as u8,
                                1 => (60 + 2 * x) as u8 / 2, // a darker copy: shadow candidates
                                _ => (60 + 2 * x + 3 * y + (r >> 16) as usize % 4) as u8,
                            }
                        })
                        .unwrap();
                        let col = big.map(|v| [v, v / 2 + 10, 255 - v]);
                        let gv = big.view(Rect::new(2, 0, w, h)).unwrap();
                        let cv = col.view(Rect::new(1, 0, w, h)).unwrap();
                        let frame: Frame = if colour { cv.into() } else { gv.into() };
                        let mut m1 = Image::new(w, h).unwrap();
                        let mut m2 = Image::new(w, h).unwrap();
                        fast.apply(frame, m1.as_mut()).unwrap();
                        slow.apply_reference(frame, m2.as_mut()).unwrap();
                        assert_eq!(m1, m2, "{w}x{h} colour={colour} nm={nm} frame {t}");
                        m1.as_slice().iter().for_each(|&v| seen[v as usize] = true);
                    }
                    assert!(seen[0], "{w}x{h} colour={colour} nm={nm}: no background");
                    fg_seen |= seen[255];
                    shadow_seen |= seen[SHADOW as usize];
                    let bits = |v: &[f32]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
                    let gbits = |v: &[[f32; 2]]| bits(v.as_flattened());
                    assert_eq!(gbits(&fast.gmm), gbits(&slow.gmm));
                    assert_eq!(bits(&fast.mean), bits(&slow.mean));
                    assert_eq!(fast.used, slow.used);
                }
            }
        }
        assert!(fg_seen && shadow_seen);
    }
}
