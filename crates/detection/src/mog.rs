//! Stauffer-Grimson mixture of Gaussians with the semantics of OpenCV's
//! `bgsegm::BackgroundSubtractorMOG` (`opencv_contrib/modules/bgsegm/src/bgfg_gaussmix.cpp`).
//!
//! C. Stauffer, W. E. L. Grimson, *Adaptive background mixture models for
//! real-time tracking*, CVPR 1999; the OpenCV code follows P. KaewTraKulPong,
//! R. Bowden, *An improved adaptive background mixture model for real-time
//! tracking with shadow detection*, AVBS 2001.
//!
//! K Gaussians per pixel (weight w, mean mu, diagonal variance), sorted by
//! w / sigma. A sample matches the first component with
//! |x - mu|² < 2.5² sum(var) (gray: var); the match is updated with rate a
//! (w += a(1 - w), mu += a(x - mu), var += a((x - mu)² - var), var >= noise²),
//! weights renormalised; with no match the last component is replaced by
//! (w0 = 0.05, mu = x, var = (2 sigma_0)²). Background = the first
//! components whose weights sum past T; the pixel is foreground if its
//! match is not among them. Learning rate a = 1 / min(n, history).

use crate::Detector;
use crate::error::{Result, param};
use crate::frame::{Frame, SequenceGuard, rows_per_task};
use imaging::ImageMut;
use rayon::prelude::*;

/// OpenCV's `defaultNoiseSigma` (30 * 0.5): sets the initial variance.
const DEFAULT_NOISE_SIGMA: f32 = 15.0;
/// OpenCV's `defaultInitialWeight`.
const INITIAL_WEIGHT: f32 = 0.05;

/// Parameters of [`Mog`]; defaults are OpenCV's `createBackgroundSubtractorMOG()`.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct MogParams {
    /// History; the automatic learning rate is 1 / min(n, history). OpenCV: 200.
    pub history: usize,
    /// K, Gaussians per pixel, 1..=8. OpenCV: 5.
    pub n_mixtures: usize,
    /// T, weight mass of the background components, in (0, 1]. OpenCV: 0.7.
    pub background_ratio: f32,
    /// Noise sigma: the lower bound of the standard deviation. OpenCV: 15.
    pub noise_sigma: f32,
    /// Squared match distance in sigmas (2.5²). OpenCV: 6.25.
    pub var_threshold: f32,
    /// Fixed learning rate in [0, 1]; `None` = automatic (OpenCV's -1).
    pub learning_rate: Option<f64>,
}

impl Default for MogParams {
    fn default() -> Self {
        MogParams {
            history: 200,
            n_mixtures: 5,
            background_ratio: 0.7,
            noise_sigma: DEFAULT_NOISE_SIGMA,
            var_threshold: 2.5 * 2.5,
            learning_rate: None,
        }
    }
}

impl MogParams {
    /// OpenCV's `createBackgroundSubtractorMOG(history, nmixtures, backgroundRatio, noiseSigma)`.
    pub fn new(history: usize, n_mixtures: usize, background_ratio: f32, noise_sigma: f32) -> Self {
        MogParams {
            history,
            n_mixtures,
            background_ratio,
            noise_sigma,
            ..Self::default()
        }
    }
}

/// Stauffer-Grimson MOG (see the module docs).
///
/// # Example
/// ```
/// use detection::{Detector, Mog};
/// let mut d = Mog::new(Default::default())?;
/// let bg = imaging::Image::<u8>::filled(4, 4, 80)?;
/// for _ in 0..10 {
///     d.apply_new((&bg).into())?;
/// }
/// let mut fg = bg.clone();
/// fg.set(1, 1, 250);
/// let m = d.apply_new((&fg).into())?;
/// assert_eq!((m.get(1, 1), m.get(2, 2)), (255, 0));
/// # Ok::<(), detection::DetectionError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Mog {
    params: MogParams,
    guard: SequenceGuard,
    nframes: usize,
    /// Per component: sort key, weight, mean[cn], var[cn].
    model: Vec<f32>,
}

impl Mog {
    /// A MOG model.
    ///
    /// # Errors
    /// `InvalidParameter` for history 0, n_mixtures outside 1..=8, ratio
    /// outside (0, 1], non-positive sigma or threshold, learning rate outside [0, 1].
    pub fn new(params: MogParams) -> Result<Self> {
        if params.history == 0 {
            return Err(param("history", "must be at least 1"));
        }
        if !(1..=8).contains(&params.n_mixtures) {
            return Err(param("n_mixtures", "must be in 1..=8"));
        }
        if !(params.background_ratio > 0.0 && params.background_ratio <= 1.0) {
            return Err(param("background_ratio", "must be in (0, 1]"));
        }
        if !(params.noise_sigma.is_finite() && params.noise_sigma > 0.0) {
            return Err(param("noise_sigma", "must be finite and > 0"));
        }
        if !(params.var_threshold.is_finite() && params.var_threshold > 0.0) {
            return Err(param("var_threshold", "must be finite and > 0"));
        }
        if let Some(a) = params.learning_rate
            && !(0.0..=1.0).contains(&a)
        {
            return Err(param(
                "learning_rate",
                format!("must be in [0, 1], got {a}"),
            ));
        }
        Ok(Mog {
            params,
            guard: SequenceGuard::default(),
            nframes: 0,
            model: Vec::new(),
        })
    }
}

struct MogConsts {
    k: usize,
    alpha: f32,
    t: f32,
    vt: f32,
    min_var: f32,
}

fn mog_row<const CN: usize>(src: &[u8], mask: &mut [u8], model: &mut [f32], c: &MogConsts) {
    let stride = 2 + 2 * CN;
    let kk = c.k;
    let w0 = INITIAL_WEIGHT;
    let sk0 = if CN == 1 {
        w0 / (DEFAULT_NOISE_SIGMA * 2.0)
    } else {
        (w0 as f64 / (DEFAULT_NOISE_SIGMA as f64 * 2.0 * 3f64.sqrt())) as f32
    };
    let var0 = DEFAULT_NOISE_SIGMA * DEFAULT_NOISE_SIGMA * 4.0;
    for ((px, m), mp) in src
        .chunks_exact(CN)
        .zip(mask.iter_mut())
        .zip(model.chunks_exact_mut(stride * kk))
    {
        let mut pix = [0f32; CN];
        for ch in 0..CN {
            pix[ch] = px[ch] as f32;
        }
        // Component j: [sortKey, weight, mean.., var..] at j * stride.
        let key = |j: usize| j * stride;
        if c.alpha > 0.0 {
            let mut wsum = 0f32;
            let mut k_hit: isize = -1;
            let mut k = 0;
            while k < kk {
                let o = key(k);
                let w = mp[o + 1];
                wsum += w;
                if w < f32::EPSILON {
                    break;
                }
                let mut diff = [0f32; CN];
                let mut d2 = 0f32;
                let mut vsum = 0f32;
                for ch in 0..CN {
                    diff[ch] = pix[ch] - mp[o + 2 + ch];
                    d2 += diff[ch] * diff[ch];
                    vsum += mp[o + 2 + CN + ch];
                }
                if d2 < c.vt * vsum {
                    wsum -= w;
                    mp[o + 1] = w + c.alpha * (1.0 - w);
                    let mut vs = 0f32;
                    for ch in 0..CN {
                        mp[o + 2 + ch] += c.alpha * diff[ch];
                        let v = mp[o + 2 + CN + ch];
                        let v = (v + c.alpha * (diff[ch] * diff[ch] - v)).max(c.min_var);
                        mp[o + 2 + CN + ch] = v;
                        vs += v;
                    }
                    mp[o] = w / vs.sqrt();
                    let mut k1 = k as isize - 1;
                    while k1 >= 0 {
                        let a = key(k1 as usize);
                        if mp[a] >= mp[a + stride] {
                            break;
                        }
                        for i in 0..stride {
                            mp.swap(a + i, a + stride + i);
                        }
                        k1 -= 1;
                    }
                    k_hit = k1 + 1;
                    break;
                }
                k += 1;
            }
            if k_hit < 0 {
                k = k.min(kk - 1);
                k_hit = k as isize;
                let o = key(k);
                wsum += w0 - mp[o + 1];
                mp[o + 1] = w0;
                for ch in 0..CN {
                    mp[o + 2 + ch] = pix[ch];
                    mp[o + 2 + CN + ch] = var0;
                }
                mp[o] = sk0;
            } else {
                for j in k..kk {
                    wsum += mp[key(j) + 1];
                }
            }
            let wscale = 1.0 / wsum;
            let mut ws = 0f32;
            let mut k_fg: isize = -1;
            for j in 0..kk {
                let o = key(j);
                mp[o + 1] *= wscale;
                ws += mp[o + 1];
                mp[o] *= wscale;
                if ws > c.t && k_fg < 0 {
                    k_fg = j as isize + 1;
                }
            }
            *m = if k_hit >= k_fg { 255 } else { 0 };
        } else {
            let mut k_hit: isize = -1;
            for j in 0..kk {
                let o = key(j);
                if mp[o + 1] < f32::EPSILON {
                    break;
                }
                let mut d2 = 0f32;
                let mut vsum = 0f32;
                for ch in 0..CN {
                    let d = pix[ch] - mp[o + 2 + ch];
                    d2 += d * d;
                    vsum += mp[o + 2 + CN + ch];
                }
                if d2 < c.vt * vsum {
                    k_hit = j as isize;
                    break;
                }
            }
            let mut k_fg: isize = -1;
            if k_hit >= 0 {
                let mut ws = 0f32;
                for j in 0..kk {
                    ws += mp[key(j) + 1];
                    if ws > c.t {
                        k_fg = j as isize + 1;
                        break;
                    }
                }
            }
            *m = if k_hit < 0 || k_hit >= k_fg { 255 } else { 0 };
        }
    }
}

impl Detector for Mog {
    fn name(&self) -> &'static str {
        "mog"
    }

    fn apply(&mut self, frame: Frame<'_>, mut mask: ImageMut<'_, u8>) -> Result<()> {
        let (w, h) = frame.dims();
        let cn = frame.channels();
        let k = self.params.n_mixtures;
        let per_px = k * (2 + 2 * cn);
        if self.guard.check(frame, &mask)? || self.params.learning_rate.is_some_and(|a| a >= 1.0) {
            self.model.clear();
            self.model.resize(w * h * per_px, 0.0);
            self.nframes = 0;
        }
        self.nframes += 1;
        let lr = match self.params.learning_rate {
            Some(a) if self.nframes > 1 => a,
            _ => 1.0 / self.nframes.min(self.params.history) as f64,
        };
        let c = MogConsts {
            k,
            alpha: lr as f32,
            t: self.params.background_ratio,
            vt: self.params.var_threshold,
            min_var: self.params.noise_sigma * self.params.noise_sigma,
        };
        mask.par_rows_mut()
            .zip(self.model.par_chunks_mut(w * per_px))
            .with_min_len(rows_per_task(w))
            .for_each(|((y, m), mp)| {
                if cn == 3 {
                    mog_row::<3>(frame.row(y), m, mp, &c);
                } else {
                    mog_row::<1>(frame.row(y), m, mp, &c);
                }
            });
        Ok(())
    }

    fn reset(&mut self) {
        self.guard.reset();
    }
}
