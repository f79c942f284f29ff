//! A sample-based background model in the ViBe family, with spatial
//! diffusion and a spatial-consistency step: the detector of this crate
//! that goes past OpenCV's set on CDnet.
//!
//! O. Barnich, M. Van Droogenbroeck, *ViBe: A universal background
//! subtraction algorithm for video sequences*, IEEE TIP 20(6), 2011; the
//! spatial-consistency idea as in St-Charles et al.'s SuBSENSE (TIP 2015)
//! post-processing.
//!
//! Why this one: it has no warm-up (the model is filled from the first
//! frame's 3x3 neighbourhoods, so it detects from frame 2; CDnet traffic
//! has no initialisation frames), its samples from neighbouring pixels
//! absorb small camera jitter (a jittered background value still matches
//! one of the neighbours' samples), its decision is a non-parametric count
//! (no Gaussian assumption that JPEG noise and dynamic background break),
//! and it runs in a few integer operations per sample.
//!
//! Per pixel: N samples. A pixel is background if at least `min_matches`
//! samples lie within `radius` (L1 over the channels). The raw mask goes
//! through `spatial_passes` 3x3 majority votes (spatial consistency). A
//! pixel that its own samples call background then, with probability
//! 1/`subsampling`, replaces one random sample by its value, and, with
//! probability 1/`subsampling`, takes the current value of one random
//! 8-neighbour that is background (diffusion, written as a pull so each
//! pixel writes only its own samples). During the first `fast_start`
//! frames the self-update is blind and faster (see the parameter).
//!
//! Two additions for a static camera: cast shadows are labelled
//! [`crate::SHADOW`] (a darker, same-chromaticity copy of the pixel's own
//! samples, see [`SampleConsensusParams::shadows`]), which the default
//! post-processing makes background, and the fast start's blind update
//! skips pixels that changed since the previous frame (an object moving
//! through is not learnt; ghosts and still background are).
//!
//! Measured (one setting, `Default`; `pursuit detect` default + `pursuit
//! eval masks`): CDnet highway F 0.979, traffic 0.732; synthetic
//! `background` (cast shadows) 0.971, battery-1a 0.982, battery-2 0.837
//! (MOG2 with the same post-processing: 0.797 / 0.504 / 0.988 / 0.980 /
//! 0.835). Tuned on those five; validation (untouched while tuning):
//! battery-1b 0.999, battery-1c 0.998, deforming 0.408 (MOG2 0.966, 0.961,
//! 0.359). Before the shadow and stillness additions: highway 0.986,
//! traffic 0.736, background 0.780, battery-2 0.787. OpenCV 5.1: MOG2
//! 0.444 / 0.465 raw, bgsegm MOG 0.261 / 0.6795, GSOC 0.966 on highway.
//! Randomness is a hash of (frame, x, y), so runs are reproducible and
//! identical at any thread count.
//!
//! Speed: the samples are stored as planes (one contiguous row of values
//! per row, sample and channel, see the `matching` module) so that matching
//! runs 32 pixels per vector instruction with a per-block early exit; the
//! shadow test of the unmatched pixels runs over groups of 8 pixels in
//! `f32` lanes, skipping the samples a `u8` pre-test over 32 pixels shows
//! no candidate of the group can be a shadow of (`matching::shadow_row`).
//! The model (20 MB at 720x480 RGB) does not fit in cache, so
//! classification and update run fused in bands of rows
//! (`SampleConsensus::classify_and_update`: row `y - 1` is updated right
//! after row `y` is classified), with the samples prefetched two rows
//! ahead. The update computes its draws in vectorisable passes over
//! 64-pixel chunks (hashes, stillness, the neighbours' background bits,
//! the decisions), packs the chosen pixels into a 64-bit mask and makes one
//! write per set bit (`update_body`); the foreground and shadow masks get
//! their 3x3 votes together, one vectorised pass for both
//! (`postprocess::dual_majority3_into`), rayon over rows. Each fast form
//! has its plain reference beside it and is tested equal to it.
//!
//! Measured: `cargo xtask compare --job-only` times the whole `pursuit
//! detect` job (this model behind the stabiliser, with the default
//! post-processing) against OpenCV's raw MOG2 loop, 101 JPEGs of 720x480
//! on an AMD EPYC. At the start of the fused bands and vectorised update
//! (one run): 3.22 s against 1.89 s on one core (ratio 1.70), 2.23 s
//! against 1.38 s on two (1.62); after them and the other steps of that
//! change (`--job-runs 5`, one run): 1.51 s against 1.51 s (1.00) and
//! 0.98 s against 1.08 s (0.90), the same masks byte for byte. The
//! machine is shared: the run before gave 1.08 and 0.98. On the Zen 1
//! machine that followed (`--job-runs 3`): 1.13 and 1.01 before the shadow
//! pre-test, prefetch and one-pass votes; 1.01-1.26 and 0.86-0.90 in three
//! runs after them, while OpenCV's own time moved from 2.49 s to 3.63 s
//! with the machine's load.

mod matching;

use matching::{matches_at, own_matches, shadow_row};

use crate::Detector;
use crate::error::{Result, param};
use crate::frame::{Frame, FrameBuf, SequenceGuard, rows_per_task};
use imaging::ImageMut;
use rayon::prelude::*;

/// Parameters of [`SampleConsensus`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct SampleConsensusParams {
    /// N, samples per pixel (1..=255). Default 20 (ViBe).
    pub samples: usize,
    /// Matching radius, L1 distance over the channels. Default 20 gray / see
    /// `radius_color` for colour.
    pub radius: u32,
    /// Matching radius on RGB input (L1 over 3 channels). Default 46, tuned
    /// on CDnet highway and traffic together (one setting for both).
    pub radius_color: u32,
    /// Matches needed to be background (1..=samples). Default 2 (ViBe).
    pub min_matches: usize,
    /// phi: one update in phi per background pixel and frame. Default 16 (ViBe).
    pub subsampling: u32,
    /// Passes of the 3x3 majority vote on the raw mask (spatial
    /// consistency; iterated, it smooths like a larger median and removes
    /// the thin false edges of camera jitter). 0 = off. Default 8.
    pub spatial_passes: u32,
    /// A pixel that matches none of its own samples is still background if
    /// it matches the samples of one of its 8 neighbours: a shifted copy of
    /// the background (camera jitter) is then not motion. Default true,
    /// gated by `edge_threshold`.
    pub neighbour_matching: bool,
    /// During the first `fast_start` frames every pixel updates (blind,
    /// not only background pixels) with probability 1 / `fast_subsampling`,
    /// so ghosts of objects present in the first frame dissolve and the
    /// background values of a shaking camera are collected quickly (the
    /// role the 1/n learning rate plays in MOG). Default 100.
    pub fast_start: u32,
    /// phi during the fast start. Default 2.
    pub fast_subsampling: u32,
    /// During the fast start, update blindly only pixels whose value is
    /// within the matching radius of the previous frame's: a ghost (an
    /// object in the first frame that has left) and a still background
    /// are absorbed, an object moving across the pixel is not. Default true.
    pub fast_start_still: bool,
    /// Neighbour matching applies only where the frame's local contrast
    /// (sum over channels of the central differences) is at least this:
    /// jitter creates false motion at edges, while the flat inside of an
    /// object must not borrow its neighbours' samples. Default 400 (only
    /// strong edges: ungated, neighbour matching costs recall on objects
    /// close to the background colour, highway F 0.98 -> 0.80).
    pub edge_threshold: u32,
    /// Label cast shadows 127 (colour input only): a pixel that matches
    /// no sample but is, for at least `min_matches` of its own samples `s`,
    /// a darker copy `a s` of one (brightness ratio `a = p.s / s.s`, the
    /// least-squares fit, in `[shadow_tau, 1)`, and the colour distortion
    /// `|p - a s|` (L1) under `shadow_radius`): the brightness/chromaticity
    /// split of Horprasert et al. (ICCV FRAME-RATE workshop 1999) that
    /// MOG2's shadow test also uses, applied per sample. Shadows are kept
    /// out of the model update like foreground. Default true.
    pub shadows: bool,
    /// Darkest shadow, as a brightness ratio (MOG2's `tau`). Default 0.5.
    pub shadow_tau: f32,
    /// Largest colour distortion of a shadow, L1 over 3 channels. Default 3
    /// (tight: a dark grey car on a grey road is a darker copy of the road
    /// too; at 24 CDnet highway drops from F 0.986 to 0.834, at 3 to 0.979,
    /// while the synthetic `background` scene's shadows are still found).
    pub shadow_radius: u32,
    /// Seed of the reproducible random choices.
    pub seed: u64,
}

impl Default for SampleConsensusParams {
    fn default() -> Self {
        SampleConsensusParams {
            samples: 20,
            radius: 20,
            radius_color: 46,
            min_matches: 2,
            subsampling: 16,
            spatial_passes: 8,
            neighbour_matching: true,
            fast_start: 100,
            fast_subsampling: 2,
            fast_start_still: true,
            edge_threshold: 400,
            shadows: true,
            shadow_tau: 0.5,
            shadow_radius: 3,
            seed: 0x5eed,
        }
    }
}

/// Sample-consensus background model (see the module docs).
///
/// # Example
/// ```
/// use detection::{Detector, SampleConsensus};
/// let mut d = SampleConsensus::new(Default::default())?;
/// let bg = imaging::Image::<u8>::filled(12, 12, 50)?;
/// d.apply_new((&bg).into())?;
/// let mut fg = bg.clone();
/// for y in 3..8 { for x in 3..8 { fg.set(x, y, 200); } }
/// let m = d.apply_new((&fg).into())?;
/// assert_eq!((m.get(5, 5), m.get(0, 0)), (255, 0));
/// # Ok::<(), detection::DetectionError>(())
/// ```
#[derive(Debug, Clone)]
pub struct SampleConsensus {
    p: SampleConsensusParams,
    guard: SequenceGuard,
    /// Row blocks of `n * cn` planes of `w` samples (see [`matching`]).
    samples: Vec<u8>,
    /// Scratch of each band: a frame row split into channel planes.
    planar: Vec<u8>,
    raw: Vec<u8>,
    out: Vec<u8>,
    /// Classification codes of each band's first and last rows.
    edges: Vec<u8>,
    /// Rows per band of [`SampleConsensus::classify_and_update`] (`None`:
    /// [`rows_per_task`]; tests vary it).
    band_rows: Option<usize>,
    /// Classify every row, then update every row with the plain per-pixel
    /// reference: the model's definition (tests).
    reference_update: bool,
    /// The previous frame (during the fast start, for `fast_start_still`).
    prev: Vec<u8>,
    frame_index: u64,
}

/// SplitMix64 finaliser: a well-mixed 64-bit hash.
#[inline]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
    z ^ (z >> 31)
}

#[inline]
fn rand(seed: u64, frame: u64, x: usize, y: usize) -> u64 {
    mix(seed ^ frame.wrapping_mul(0x9e3779b97f4a7c15) ^ ((y as u64) << 32) ^ x as u64)
}

/// Sum over channels of |I(x+1) - I(x-1)| + |I(y+1) - I(y-1)| (borders replicated).
#[inline]
fn edge_strength(frame: Frame<'_>, x: usize, y: usize, cn: usize) -> u32 {
    let (w, h) = frame.dims();
    let (xa, xb) = (x.saturating_sub(1), (x + 1).min(w - 1));
    let (ya, yb) = (y.saturating_sub(1), (y + 1).min(h - 1));
    let (r, ra, rb) = (frame.row(y), frame.row(ya), frame.row(yb));
    let mut s = 0u32;
    for c in 0..cn {
        s += r[xb * cn + c].abs_diff(r[xa * cn + c]) as u32
            + rb[x * cn + c].abs_diff(ra[x * cn + c]) as u32;
    }
    s
}

/// `passes` 3x3 majority votes of the two 0/1 masks of the `w x h` image
/// in `src` (bits 0 and 4, see `postprocess::dual_majority3_into`; each
/// vote is the 3x3 median of its mask), borders replicated; the result is
/// in `dst` and `src` is left as scratch. Each pass reads one buffer and
/// writes the other, then they swap.
fn vote(passes: u32, src: &mut Vec<u8>, dst: &mut Vec<u8>, w: usize, h: usize) -> Result<()> {
    for _ in 0..passes {
        crate::postprocess::dual_majority3_into(
            imaging::ImageRef::from_slice(src, w, h, w)?,
            imaging::ImageMut::from_slice(dst, w, h, w)?,
        );
        std::mem::swap(src, dst);
    }
    std::mem::swap(src, dst);
    Ok(())
}

/// `x % d` by one multiplication, exact for `x < 2^48` and `d < 2^16`
/// (Lemire, Kaser, Kurz, *Faster remainder by direct computation*, 2019:
/// with `M = ceil(2^64 / d)` the fractional part of `x M / 2^64` gives the
/// remainder when 64 >= 48 + log2 d). The model's random sample choices
/// take the remainder of hash bits by N per pixel, where a division
/// would cost more than everything else the update does.
#[derive(Debug, Clone, Copy)]
struct FastMod {
    d: u64,
    m: u64,
}

impl FastMod {
    fn new(d: u64) -> FastMod {
        debug_assert!((1..1 << 16).contains(&d));
        // d = 1: M would be 2^64; the remainder is 0 (m = 0 gives it).
        let m = if d == 1 { 0 } else { u64::MAX / d + 1 };
        FastMod { d, m }
    }

    /// `x % d` for `x < 2^48`.
    #[inline]
    fn rem(self, x: u64) -> u64 {
        debug_assert!(x < 1 << 48);
        let frac = self.m.wrapping_mul(x);
        ((frac as u128 * self.d as u128) >> 64) as u64
    }
}

/// Classification mark of a pixel waiting for the shadow test (not a
/// combination of the three flag bits).
const CANDIDATE: u8 = 8;

const NEIGHBOURS: [(isize, isize); 8] = [
    (-1, -1),
    (0, -1),
    (1, -1),
    (-1, 0),
    (1, 0),
    (-1, 1),
    (0, 1),
    (1, 1),
];

impl SampleConsensus {
    /// A sample-consensus model.
    ///
    /// # Errors
    /// `InvalidParameter` if `samples` is outside 1..=255, `min_matches`
    /// outside 1..=samples, or `subsampling` is 0.
    pub fn new(p: SampleConsensusParams) -> Result<Self> {
        if !(1..=255).contains(&p.samples) {
            return Err(param("samples", "must be in 1..=255"));
        }
        if !(1..=p.samples).contains(&p.min_matches) {
            return Err(param("min_matches", "must be in 1..=samples"));
        }
        if p.subsampling == 0 || p.fast_subsampling == 0 {
            return Err(param("subsampling", "must be at least 1"));
        }
        if !(p.shadow_tau > 0.0 && p.shadow_tau < 1.0) {
            return Err(param("shadow_tau", "must be in (0, 1)"));
        }
        Ok(SampleConsensus {
            p,
            guard: SequenceGuard::default(),
            samples: Vec::new(),
            planar: Vec::new(),
            raw: Vec::new(),
            out: Vec::new(),
            edges: Vec::new(),
            band_rows: None,
            reference_update: false,
            prev: Vec::new(),
            frame_index: 0,
        })
    }

    fn init(&mut self, frame: Frame<'_>) {
        let (w, h) = frame.dims();
        let cn = frame.channels();
        let n = self.p.samples;
        self.samples.clear();
        self.samples.resize(w * h * n * cn, 0);
        let seed = self.p.seed;
        self.samples
            .par_chunks_mut(w * n * cn)
            .enumerate()
            .for_each(|(y, block)| {
                let rows = [y.saturating_sub(1), y, (y + 1).min(h - 1)].map(|r| frame.row(r));
                let mut hash = [0u64; UPDATE_CHUNK];
                for k in 0..n {
                    // Sample k: the first frame at a random point of the 3x3
                    // neighbourhood; one plane of the block after the other
                    // (contiguous writes), the hashes of a chunk first.
                    let base = seed
                        ^ (u64::MAX - k as u64).wrapping_mul(0x9e3779b97f4a7c15)
                        ^ ((y as u64) << 32);
                    let planes = &mut block[k * cn * w..][..cn * w];
                    for x0 in (0..w).step_by(UPDATE_CHUNK) {
                        let len = UPDATE_CHUNK.min(w - x0);
                        for (i, r) in hash[..len].iter_mut().enumerate() {
                            *r = mix(base ^ (x0 + i) as u64);
                        }
                        for (x, &r) in (x0..).zip(&hash[..len]) {
                            let nx = (x + (r % 3) as usize).saturating_sub(1).min(w - 1);
                            let src = &rows[((r >> 8) % 3) as usize][nx * cn..][..cn];
                            for (c, &v) in src.iter().enumerate() {
                                planes[c * w + x] = v;
                            }
                        }
                    }
                }
            });
        self.prev.clear();
        self.prev.resize(w * h * cn, 0);
        for (y, d) in self.prev.chunks_exact_mut(w * cn).enumerate() {
            d.copy_from_slice(&frame.row(y)[..w * cn]);
        }
        self.frame_index = 0;
    }
}

/// What classifying and updating a row need, borrowed for one frame.
struct Rows<'a> {
    p: &'a SampleConsensusParams,
    frame: Frame<'a>,
    w: usize,
    h: usize,
    cn: usize,
    n: usize,
    radius: u32,
    shadows: bool,
    avx2: bool,
    /// Samples per row: `w * n * cn`.
    block_len: usize,
    /// Frame index, and the update's phi, blind and still switches.
    fi: u64,
    phi: u64,
    blind: bool,
    still: bool,
    /// The previous frame while `still` is on, else empty.
    prev: &'a [u8],
    modn: FastMod,
    /// Update with [`Rows::update_reference`], in one pass after the
    /// classification of every row (tests).
    reference: bool,
}

impl Rows<'_> {
    /// Classifies row `y` against the (read-only) samples into `codes`:
    /// bit 0 foreground for the output, bit 1 foreground for the update
    /// (not matched by its own samples), bit 2 shadow (then not bit 0); so
    /// 0 background, 2 matched by a neighbour's samples, 6 shadow, 3
    /// foreground. `samples` holds the rows from `first` on and must hold
    /// rows `y - 1 ..= y + 1` (clamped to the image); `plane` is scratch
    /// of `w * cn`.
    fn classify(&self, y: usize, samples: &[u8], first: usize, codes: &mut [u8], plane: &mut [u8]) {
        let (p, frame, w, h, cn, n) = (self.p, self.frame, self.w, self.h, self.cn, self.n);
        let block_of = |r: usize| &samples[(r - first) * self.block_len..][..self.block_len];
        let src = &frame.row(y)[..w * cn];
        split_planes(self.avx2, src, &mut plane[..w * cn], cn);
        let block = block_of(y);
        own_matches(
            self.avx2,
            plane,
            block,
            w,
            n,
            cn,
            self.radius,
            p.min_matches,
            codes,
        );
        // `CANDIDATE` marks the unmatched pixels the shadow test decides,
        // for the whole row after this loop. Matched pixels (most) become
        // 0 chunk by chunk; the unmatched ones are visited through the
        // bits of a mask, with no branch per pixel.
        let mut candidates = false;
        let mut unmatched = [0u8; UPDATE_CHUNK];
        for x0 in (0..w).step_by(UPDATE_CHUNK) {
            let chunk = &mut codes[x0..(x0 + UPDATE_CHUNK).min(w)];
            for (u, &r) in unmatched.iter_mut().zip(chunk.iter()) {
                *u = u8::from(r == 0);
            }
            let valid = if chunk.len() == UPDATE_CHUNK {
                u64::MAX
            } else {
                (1u64 << chunk.len()) - 1
            };
            let mut bits = pack_bits(&unmatched) & valid;
            chunk.fill(0);
            while bits != 0 {
                let i = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let x = x0 + i;
                // The few unmatched pixels: neighbours' samples, shadows.
                let px = &src[x * cn..(x + 1) * cn];
                let mut bg = false;
                if p.neighbour_matching && edge_strength(frame, x, y, cn) >= p.edge_threshold {
                    for (dx, dy) in NEIGHBOURS {
                        let nx = (x as isize + dx).clamp(0, w as isize - 1) as usize;
                        let ny = (y as isize + dy).clamp(0, h as isize - 1) as usize;
                        if matches_at(px, block_of(ny), nx, w, n, self.radius, p.min_matches) {
                            bg = true;
                            break;
                        }
                    }
                }
                chunk[i] = if bg {
                    2
                } else if self.shadows {
                    candidates = true;
                    CANDIDATE
                } else {
                    3
                };
            }
        }
        if candidates {
            shadow_row(
                self.avx2,
                plane,
                block,
                w,
                n,
                p.shadow_tau,
                p.shadow_radius as f32,
                p.min_matches,
                codes,
                [CANDIDATE, 2 | 4, 3],
            );
        }
    }

    /// The conservative update and diffusion of row `y`'s samples
    /// (`block`), given the classification codes of rows `y - 1, y, y + 1`
    /// (clamped): pixel `x` draws `r = rand(seed, frame, x, y)`; if `r` is
    /// a multiple of phi and the pixel is background for the update (code
    /// 0; during the fast start any pixel that has not `moved`), sample
    /// `(r >> 16) % N` takes its value; if `r >> 8` is a multiple of phi
    /// and its 8-neighbour `(r >> 24) % 8` is background, sample
    /// `(r >> 32) % N` takes the neighbour's value (the pull after the own
    /// update, so it wins when both pick the same sample). Each pixel
    /// writes only its own samples; the pulls read the frame, never the
    /// samples.
    ///
    /// This is the fast form (see [`update_body`]); the plain per-pixel
    /// [`Rows::update_reference`] is the definition it is tested against.
    fn update(&self, y: usize, block: &mut [u8], codes: [&[u8]; 3]) {
        if self.reference {
            return self.update_reference(y, block, codes);
        }
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2")]
            fn avx2_build<const CN: usize>(
                rows: &Rows<'_>,
                y: usize,
                block: &mut [u8],
                codes: [&[u8]; 3],
            ) {
                update_body::<CN>(rows, y, block, codes)
            }
            if self.avx2 && imaging::simd::avx2_available() {
                // SAFETY: the CPU has AVX2, checked just above.
                return unsafe {
                    if self.cn == 1 {
                        avx2_build::<1>(self, y, block, codes)
                    } else {
                        avx2_build::<3>(self, y, block, codes)
                    }
                };
            }
        }
        if self.cn == 1 {
            update_body::<1>(self, y, block, codes)
        } else {
            update_body::<3>(self, y, block, codes)
        }
    }

    /// The plain per-pixel update of [`Rows::update`]: its definition.
    fn update_reference(&self, y: usize, block: &mut [u8], codes: [&[u8]; 3]) {
        let (w, h, cn) = (self.w, self.h, self.cn);
        let (seed, fi, phi, blind, still) =
            (self.p.seed, self.fi, self.phi, self.blind, self.still);
        // `r % phi == 0` without a division when phi is a power of two (the
        // defaults 16 and 2): a mask, the same test.
        let every = |r: u64| {
            if phi.is_power_of_two() {
                r & (phi - 1) == 0
            } else {
                r.is_multiple_of(phi)
            }
        };
        // Rows y - 1, y, y + 1 (replicated at the borders).
        let rows = [y.saturating_sub(1), y, (y + 1).min(h - 1)].map(|r| self.frame.row(r));
        let prev: &[u8] = if still {
            &self.prev[y * w * cn..][..w * cn]
        } else {
            &[]
        };
        // During the fast start half of the pixels update at random, where
        // a branch per choice mispredicts half the time: the choices of a
        // chunk of pixels are listed first without branches, then the
        // listed writes are made, the pixel's own update before its pull
        // (the diffusion wins when both pick sample k, the order the model
        // always used).
        const CHUNK: usize = 64;
        let mut writes = [(0usize, 0usize, 0usize); 2 * CHUNK];
        for x0 in (0..w).step_by(CHUNK) {
            let (mut n_own, mut n_pull) = (0, CHUNK);
            for x in x0..(x0 + CHUNK).min(w) {
                let r = rand(seed, fi, x, y);
                let v = &rows[1][x * cn..(x + 1) * cn];
                // Changed since the previous frame (`prev` is only kept,
                // and only read, while `still` is on).
                let moved = still && {
                    let b = &prev[x * cn..(x + 1) * cn];
                    (0..cn).map(|c| v[c].abs_diff(b[c]) as u32).sum::<u32>() >= self.radius
                };
                let own = every(r) && (codes[1][x] == 0 || (blind && !moved));
                writes[n_own] = (x, self.modn.rem(r >> 16) as usize, 1 + 3 * x);
                n_own += usize::from(own);
                let (dx, dy) = NEIGHBOURS[((r >> 24) % 8) as usize];
                let nx = (x as isize + dx).clamp(0, w as isize - 1) as usize;
                let row = (dy + 1) as usize;
                let pull = every(r >> 8) && codes[row][nx] == 0;
                writes[n_pull] = (x, self.modn.rem(r >> 32) as usize, row + 3 * nx);
                n_pull += usize::from(pull);
            }
            for &(x, k, at) in writes[..n_own].iter().chain(&writes[CHUNK..n_pull]) {
                let (row, sx) = (at % 3, at / 3);
                let v = &rows[row][sx * cn..(sx + 1) * cn];
                for (c, &v) in v.iter().enumerate() {
                    block[(k * cn + c) * w + x] = v;
                }
            }
        }
    }
}

/// Splits a row of `cn`-channel pixels (`src`) into `cn` planes of `w`
/// values (`planes`), the layout the matching kernels read. `avx2` selects
/// the AVX2 build of the same loop (pass `imaging::simd::avx2_enabled()`).
fn split_planes(avx2: bool, src: &[u8], planes: &mut [u8], cn: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        fn avx2_build(src: &[u8], planes: &mut [u8], cn: usize) {
            split_planes_body(src, planes, cn)
        }
        if avx2 && imaging::simd::avx2_available() {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { avx2_build(src, planes, cn) };
        }
    }
    let _ = avx2;
    split_planes_body(src, planes, cn)
}

/// The body of [`split_planes`], compiled for the baseline and for AVX2.
#[inline(always)]
fn split_planes_body(src: &[u8], planes: &mut [u8], cn: usize) {
    if cn == 3 {
        let w = planes.len() / 3;
        let (p0, rest) = planes.split_at_mut(w);
        let (p1, p2) = rest.split_at_mut(w);
        for ((px, a), (b, c)) in src
            .as_chunks::<3>()
            .0
            .iter()
            .zip(p0.iter_mut())
            .zip(p1.iter_mut().zip(p2.iter_mut()))
        {
            (*a, *b, *c) = (px[0], px[1], px[2]);
        }
    } else {
        planes.copy_from_slice(&src[..planes.len()]);
    }
}

/// Bit `i` of the result is `flags[i]` (each 0 or 1): eight flags at a
/// time, gathered into one byte by a multiplication (bit `j` of byte `j`
/// lands in bit `56 + j`, no carries since each byte is 0 or 1).
#[inline(always)]
fn pack_bits(flags: &[u8; UPDATE_CHUNK]) -> u64 {
    let (chunks, _) = flags.as_chunks::<8>();
    let mut m = 0u64;
    for (j, c) in chunks.iter().enumerate() {
        let x = u64::from_le_bytes(*c);
        m |= (x.wrapping_mul(0x0102_0408_1020_4080) >> 56) << (8 * j);
    }
    m
}

/// Pixels per chunk of [`update_body`].
const UPDATE_CHUNK: usize = 64;

/// The body of [`Rows::update`] for `CN` channels, compiled for the
/// baseline and for AVX2. Per chunk of 64 pixels, in passes the compiler
/// vectorises: the hashes; whether each pixel moved since the previous
/// frame; the background mask of each pixel's 8 neighbours (as bits, from
/// a padded copy of the three code rows, so no gather); the own and pull
/// decisions. Then the chosen pixels become the bits of a mask
/// ([`pack_bits`]; half of them update during the fast start, where a
/// branch per pixel mispredicts half the time) and only their sample
/// indices are computed and written, one set bit after the other, owns
/// before pulls. The same draws and writes as
/// [`Rows::update_reference`], in the same order per pixel (tested).
#[inline(always)]
fn update_body<const CN: usize>(ctx: &Rows<'_>, y: usize, block: &mut [u8], codes: [&[u8]; 3]) {
    const C: usize = UPDATE_CHUNK;
    let (w, h) = (ctx.w, ctx.h);
    let rows = [y.saturating_sub(1), y, (y + 1).min(h - 1)].map(|r| &ctx.frame.row(r)[..w * CN]);
    let codes = codes.map(|c| &c[..w]);
    let prev: &[u8] = if ctx.still {
        &ctx.prev[y * w * CN..][..w * CN]
    } else {
        &[]
    };
    let base = ctx.p.seed ^ ctx.fi.wrapping_mul(0x9e3779b97f4a7c15) ^ ((y as u64) << 32);
    let (phi, pow2) = (ctx.phi, ctx.phi.is_power_of_two());
    let low = phi.wrapping_sub(1);
    let blind = ctx.blind;
    let radius = ctx.radius;
    let mut hash = [0u64; C];
    let mut still = [1u8; C];
    let mut nbg = [0u8; C];
    let mut own = [0u8; C];
    let mut pull = [0u8; C];
    let mut pad = [[0u8; C + 2]; 3];
    for x0 in (0..w).step_by(C) {
        let len = C.min(w - x0);
        for (i, r) in hash[..len].iter_mut().enumerate() {
            *r = mix(base ^ (x0 + i) as u64);
        }
        if ctx.still {
            let v = &rows[1][x0 * CN..][..len * CN];
            let b = &prev[x0 * CN..][..len * CN];
            for ((s, v), b) in still[..len]
                .iter_mut()
                .zip(v.chunks_exact(CN))
                .zip(b.chunks_exact(CN))
            {
                let mut d = 0u32;
                for c in 0..CN {
                    d += v[c].abs_diff(b[c]) as u32;
                }
                *s = u8::from(d < radius);
            }
        }
        // Codes of columns x0 - 1 ..= x0 + len (replicated at the borders).
        for (p, c) in pad.iter_mut().zip(codes) {
            p[0] = c[x0.saturating_sub(1)];
            p[1..len + 1].copy_from_slice(&c[x0..x0 + len]);
            p[len + 1] = c[(x0 + len).min(w - 1)];
        }
        nbg[..len].fill(0);
        for (j, &(dx, dy)) in NEIGHBOURS.iter().enumerate() {
            let src = &pad[(dy + 1) as usize][(1 + dx) as usize..][..len];
            for (b, &c) in nbg[..len].iter_mut().zip(src) {
                *b |= u8::from(c == 0) << j;
            }
        }
        let mid = &pad[1][1..len + 1];
        for i in 0..len {
            let r = hash[i];
            let (e_own, e_pull) = if pow2 {
                (r & low == 0, (r >> 8) & low == 0)
            } else {
                (r.is_multiple_of(phi), (r >> 8).is_multiple_of(phi))
            };
            let bg = mid[i] == 0 || (blind && still[i] != 0);
            own[i] = u8::from(e_own && bg);
            pull[i] = u8::from(e_pull) & ((nbg[i] as u32 >> ((r >> 24) & 7)) & 1) as u8;
        }
        // The chosen pixels as bits, then one write per set bit (owns
        // before pulls): no branch per pixel, no serial list.
        let valid = if len == C {
            u64::MAX
        } else {
            (1u64 << len) - 1
        };
        let mut owns = pack_bits(&own) & valid;
        while owns != 0 {
            let i = owns.trailing_zeros() as usize;
            owns &= owns - 1;
            let x = x0 + i;
            let k = ctx.modn.rem(hash[i] >> 16) as usize;
            let v = &rows[1][x * CN..][..CN];
            for c in 0..CN {
                block[(k * CN + c) * w + x] = v[c];
            }
        }
        let mut pulls = pack_bits(&pull) & valid;
        while pulls != 0 {
            let i = pulls.trailing_zeros() as usize;
            pulls &= pulls - 1;
            let x = x0 + i;
            let r = hash[i];
            let (dx, dy) = NEIGHBOURS[((r >> 24) & 7) as usize];
            let nx = (x as isize + dx).clamp(0, w as isize - 1) as usize;
            let k = ctx.modn.rem(r >> 32) as usize;
            let v = &rows[(dy + 1) as usize][nx * CN..][..CN];
            for c in 0..CN {
                block[(k * CN + c) * w + x] = v[c];
            }
        }
    }
}

/// Asks the CPU to bring `data` into cache ahead of its use (one
/// prefetch per 64-byte line); no effect on the results.
///
/// Why: a row's 60 sample planes (20 samples x 3 channels at 720 pixels)
/// are 60 short streams, more than the hardware prefetchers follow, and
/// the classification's early exit reads only the first few samples of
/// most blocks; the update then writes random samples of the whole row
/// and the shadow test reads all samples of its groups. Prefetched two
/// rows ahead, the whole block is in cache when those accesses come.
/// Measured, the whole `pursuit detect` default job on 101 frames of
/// 720x480 pinned to one core (`taskset -c 0`), five interleaved runs
/// each, medians: 2.29 s without, 2.25 s prefetching two rows ahead (one
/// row ahead was no better).
#[inline]
fn prefetch(data: &[u8]) {
    #[cfg(target_arch = "x86_64")]
    for line in data.chunks(64) {
        // SAFETY: a prefetch never faults, and the pointer is in bounds.
        unsafe {
            std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T1 }>(
                line.as_ptr().cast(),
            )
        };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = data;
}

/// The codes of row `r` seen from band `i` (rows `a..b`, width `w`): its
/// inner rows are in the band's `codes`, its first and last rows and the
/// neighbouring bands' (rows `a - 1` and `b`) in `edges`, two rows a band.
fn band_codes<'c>(
    r: usize,
    (i, a, b, w): (usize, usize, usize, usize),
    codes: &'c [u8],
    edges: &'c [u8],
) -> &'c [u8] {
    let edge = |j: usize| &edges[j * w..][..w];
    if r + 1 == a {
        edge(2 * i - 1)
    } else if r == a {
        edge(2 * i)
    } else if r + 1 == b {
        edge(2 * i + 1)
    } else if r == b {
        edge(2 * i + 2)
    } else {
        &codes[(r - a) * w..][..w]
    }
}

impl SampleConsensus {
    /// Classification and update of one frame in bands of `band` rows (at
    /// least 2), the same result for every band size as classifying every
    /// row and then updating every row (the model's definition, tested).
    ///
    /// Why bands: the model (N samples x channels per pixel, 20 MB at
    /// 720x480 RGB) does not fit in cache, and a classification pass
    /// followed by an update pass streams it from memory twice. Row `y`'s
    /// samples are read only by the classification of rows `y - 1 ..= y +
    /// 1` (neighbour matching) and written only by row `y`'s update, which
    /// needs the codes of the same rows; so within a band, row `y - 1` is
    /// updated right after row `y` is classified, while its samples are in
    /// cache. Only each band's first and last rows, which neighbouring
    /// bands read, are classified before the bands run (into `edges`).
    fn classify_and_update(&mut self, ctx: &Rows<'_>, band: usize) {
        let (w, h, cn) = (ctx.w, ctx.h, ctx.cn);
        if self.reference_update {
            // The definition: every row classified, then every row updated.
            self.raw.resize(w * h, 0);
            self.planar.resize(w * cn, 0);
            for (y, codes) in self.raw.chunks_exact_mut(w).enumerate() {
                ctx.classify(y, &self.samples, 0, codes, &mut self.planar);
            }
            for (y, block) in self.samples.chunks_exact_mut(ctx.block_len).enumerate() {
                let rows = [y.saturating_sub(1), y, (y + 1).min(h - 1)];
                ctx.update(y, block, rows.map(|r| &self.raw[r * w..][..w]));
            }
            return;
        }
        let band = band.max(2);
        let bands = h.div_ceil(band);
        let bounds = move |i: usize| (i * band, ((i + 1) * band).min(h));
        self.edges.resize(bands * 2 * w, 0);
        self.planar.resize(bands * w * cn, 0);
        self.raw.resize(w * h, 0);
        // 1. The first and last row of every band, against the model as
        // it came in.
        let samples = &self.samples;
        self.edges
            .par_chunks_mut(2 * w)
            .zip(self.planar.par_chunks_mut(w * cn))
            .enumerate()
            .for_each(|(i, (edge, plane))| {
                let (a, b) = bounds(i);
                let (top, bottom) = edge.split_at_mut(w);
                ctx.classify(a, samples, 0, top, plane);
                ctx.classify(b - 1, samples, 0, bottom, plane);
            });
        // 2. Per band: the inner rows, each followed by the update of the
        // row above it, then the band's last updates.
        let edges = &self.edges;
        self.samples
            .par_chunks_mut(band * ctx.block_len)
            .zip(self.raw.par_chunks_mut(band * w))
            .zip(self.planar.par_chunks_mut(w * cn))
            .enumerate()
            .for_each(|(i, ((samples, codes), plane))| {
                let (a, b) = bounds(i);
                let update = |u: usize, samples: &mut [u8], codes: &[u8]| {
                    let rows = [u.saturating_sub(1), u, (u + 1).min(h - 1)]
                        .map(|r| band_codes(r, (i, a, b, w), codes, edges));
                    let block = &mut samples[(u - a) * ctx.block_len..][..ctx.block_len];
                    ctx.update(u, block, rows);
                };
                // The samples two rows ahead, while this row is classified
                // (see `prefetch`).
                prefetch(&samples[..(3 * ctx.block_len).min(samples.len())]);
                for y in a + 1..b - 1 {
                    if y + 2 < b {
                        prefetch(&samples[(y + 2 - a) * ctx.block_len..][..ctx.block_len]);
                    }
                    ctx.classify(y, samples, a, &mut codes[(y - a) * w..][..w], plane);
                    update(y - 1, samples, codes);
                }
                for u in b.saturating_sub(2).max(a)..b {
                    update(u, samples, codes);
                }
            });
        for i in 0..bands {
            let (a, b) = bounds(i);
            let edge = &self.edges[2 * i * w..][..2 * w];
            self.raw[a * w..][..w].copy_from_slice(&edge[..w]);
            self.raw[(b - 1) * w..][..w].copy_from_slice(&edge[w..]);
        }
    }
}

impl Detector for SampleConsensus {
    fn name(&self) -> &'static str {
        "sample_consensus"
    }

    fn apply(&mut self, frame: Frame<'_>, mut mask: ImageMut<'_, u8>) -> Result<()> {
        let (w, h) = frame.dims();
        let cn = frame.channels();
        if self.guard.check(frame, &mask)? {
            self.init(frame);
            mask.fill(0);
            return Ok(());
        }
        self.frame_index += 1;
        let p = self.p.clone();
        let fi = self.frame_index;
        let blind = fi < p.fast_start as u64;
        let still = blind && p.fast_start_still;
        let prev = std::mem::take(&mut self.prev);
        let ctx = Rows {
            p: &p,
            frame,
            w,
            h,
            cn,
            n: p.samples,
            radius: if cn == 3 { p.radius_color } else { p.radius },
            shadows: p.shadows && cn == 3,
            avx2: imaging::simd::avx2_enabled(),
            block_len: w * p.samples * cn,
            fi,
            phi: if blind {
                p.fast_subsampling
            } else {
                p.subsampling
            } as u64,
            blind,
            still,
            prev: if still { &prev } else { &[] },
            modn: FastMod::new(p.samples as u64),
            reference: self.reference_update,
        };
        // 1. Classification against the samples, then the conservative
        // update and diffusion, each pixel writing its own samples.
        self.classify_and_update(&ctx, self.band_rows.unwrap_or(rows_per_task(w)));
        self.prev = prev;
        // 2. Spatial consistency: the foreground (bit 0 of the codes) and
        // the shadow (bit 2) masks get the same vote, both in one pass
        // (bits 0 and 4, see `postprocess::dual_majority3_into`);
        // foreground wins where both do.
        self.out.resize(w * h, 0);
        self.raw
            .par_chunks_mut(rows_per_task(w) * w)
            .for_each(|c| c.iter_mut().for_each(|r| *r = (*r & 1) | ((*r & 4) << 2)));
        vote(p.spatial_passes, &mut self.raw, &mut self.out, w, h)?;
        let out = &self.out;
        mask.par_rows_mut()
            .with_min_len(rows_per_task(w))
            .for_each(|(y, m)| {
                for (o, &v) in m.iter_mut().zip(&out[y * w..][..w]) {
                    *o = if v & 1 != 0 {
                        255
                    } else if v & 16 != 0 {
                        crate::SHADOW
                    } else {
                        0
                    };
                }
            });
        if still {
            self.prev
                .par_chunks_exact_mut(w * cn)
                .with_min_len(rows_per_task(w))
                .enumerate()
                .for_each(|(y, d)| d.copy_from_slice(&frame.row(y)[..w * cn]));
        }
        Ok(())
    }

    fn background_into(&self, dst: &mut FrameBuf) -> Result<bool> {
        let Some((w, h, cn)) = self.guard.shape() else {
            return Ok(false);
        };
        let n = self.p.samples;
        // The background image is the per-channel mean of the samples.
        dst.fill_rows(w, h, cn, |y, out| {
            let block = &self.samples[y * w * n * cn..(y + 1) * w * n * cn];
            for x in 0..w {
                for c in 0..cn {
                    let s: u32 = (0..n).map(|k| block[(k * cn + c) * w + x] as u32).sum();
                    out[x * cn + c] = ((s + n as u32 / 2) / n as u32) as u8;
                }
            }
        })?;
        Ok(true)
    }

    fn reset(&mut self) {
        self.guard.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use imaging::{Image, Rgb8};

    /// A textured RGB background (a smooth pattern no shadow test can fit
    /// by one global ratio).
    fn background(w: usize, h: usize) -> Image<Rgb8> {
        let mut img = Image::new(w, h).unwrap();
        for y in 0..h {
            for (x, p) in img.row_mut(y).iter_mut().enumerate() {
                let v = |k: usize| (120.0 + 60.0 * (((x * k + y * 3) as f32) * 0.17).sin()) as u8;
                *p = [v(1), v(2), v(3)];
            }
        }
        img
    }

    fn run(d: &mut SampleConsensus, frames: &[Image<Rgb8>]) -> Image<u8> {
        let (w, h) = frames[0].dims();
        let mut mask = Image::new(w, h).unwrap();
        for f in frames {
            d.apply(f.into(), mask.as_mut()).unwrap();
        }
        mask
    }

    fn count(mask: &Image<u8>, x0: usize, x1: usize, y0: usize, y1: usize, v: u8) -> usize {
        (y0..y1)
            .map(|y| mask.row(y)[x0..x1].iter().filter(|&&m| m == v).count())
            .sum()
    }

    #[test]
    fn packed_bits_and_split_planes_match_their_definitions() {
        let mut s = 0x0bad_5eed_1234_5678u64;
        for _ in 0..200 {
            s = mix(s);
            let flags: [u8; UPDATE_CHUNK] = std::array::from_fn(|i| ((s >> (i % 64)) & 1) as u8);
            let bits = pack_bits(&flags);
            for (i, &f) in flags.iter().enumerate() {
                assert_eq!((bits >> i) & 1, u64::from(f), "bit {i}");
            }
        }
        for (w, cn) in [(1, 3), (37, 3), (100, 1), (65, 3)] {
            let src: Vec<u8> = (0..w * cn).map(|i| (mix(i as u64) >> 7) as u8).collect();
            for avx2 in [false, imaging::simd::avx2_available()] {
                let mut planes = vec![0u8; w * cn];
                split_planes(avx2, &src, &mut planes, cn);
                for x in 0..w {
                    for c in 0..cn {
                        assert_eq!(planes[c * w + x], src[x * cn + c], "{w}x{cn} avx2 {avx2}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_fast_remainder_is_the_remainder() {
        let mut s = 0x0123_4567_89ab_cdefu64;
        for d in (1..=255).chain([256, 1000, 65535]) {
            let m = FastMod::new(d);
            for i in 0..2000u64 {
                s = mix(s.wrapping_add(i));
                let x = match i {
                    0 => 0,
                    1 => (1 << 48) - 1,
                    2 => d - 1,
                    3 => d,
                    4 => ((1 << 48) - 1) / d * d,
                    _ => s >> 16,
                };
                assert_eq!(m.rem(x), x % d, "{x} % {d}");
            }
        }
    }

    #[test]
    fn a_darker_copy_of_the_background_is_shadow_and_an_object_is_foreground() {
        let (w, h) = (64, 48);
        let bg = background(w, h);
        let mut frames = vec![bg.clone(); 30];
        let mut last = bg.clone();
        for y in 10..30 {
            for x in 5..25 {
                let p = last.row_mut(y)[x];
                // A cast shadow: the background at 55 % brightness.
                last.row_mut(y)[x] = p.map(|c| (c as f32 * 0.55).round() as u8);
            }
            for x in 40..60 {
                last.row_mut(y)[x] = [30, 200, 40];
            }
        }
        frames.push(last);
        let mut d = SampleConsensus::new(Default::default()).unwrap();
        let m = run(&mut d, &frames);
        // Inside the shadow (away from its border, which the vote smooths).
        assert!(count(&m, 8, 22, 13, 27, crate::SHADOW) > 14 * 14 * 9 / 10);
        assert!(count(&m, 43, 57, 13, 27, crate::FOREGROUND) > 14 * 14 * 9 / 10);
        // With shadows off, the shadow is foreground.
        let p = SampleConsensusParams {
            shadows: false,
            ..Default::default()
        };
        let m = run(&mut SampleConsensus::new(p).unwrap(), &frames);
        assert_eq!(count(&m, 0, w, 0, h, crate::SHADOW), 0);
        assert!(count(&m, 8, 22, 13, 27, crate::FOREGROUND) > 14 * 14 * 9 / 10);
    }

    #[test]
    fn the_fast_start_absorbs_a_ghost_but_not_an_object_moving_through() {
        let (w, h) = (128, 32);
        let bg = background(w, h);
        // A 24 px wide striped object moving 2 px a frame from x = 30 during
        // the fast start (each pixel it covers changes every frame and stays
        // covered 12 frames); the first frame also shows an object at x 4..16
        // that is gone from frame 2 on (a ghost in the model).
        let object = |f: &mut Image<Rgb8>, x0: usize, phase: usize| {
            for y in 8..24 {
                for x in x0..(x0 + 24).min(w) {
                    f.row_mut(y)[x] = if (x + y + phase) % 4 < 2 {
                        [250, 30, 30]
                    } else {
                        [30, 30, 250]
                    };
                }
            }
        };
        let mut frames = Vec::new();
        for k in 0..36 {
            let mut f = bg.clone();
            object(&mut f, 30 + 2 * k, 2 * k);
            if k == 0 {
                for y in 8..24 {
                    for x in 4..16 {
                        f.row_mut(y)[x] = [240, 240, 240];
                    }
                }
            }
            frames.push(f);
        }
        let m = run(
            &mut SampleConsensus::new(Default::default()).unwrap(),
            &frames,
        );
        // Now at x 100..124: its inside is detected, not absorbed into the
        // model while it crossed;
        let inside = count(&m, 102, 122, 10, 22, crate::FOREGROUND);
        assert!(inside > 20 * 12 * 9 / 10, "{inside}");
        // the ghost has dissolved, and the object left no trail.
        assert!(count(&m, 0, 24, 0, h, crate::FOREGROUND) < 20);
        assert!(count(&m, 30, 90, 0, h, crate::FOREGROUND) < 40);
        // The blind fast start without the stillness gate learns the object.
        let p = SampleConsensusParams {
            fast_start_still: false,
            ..Default::default()
        };
        let m = run(&mut SampleConsensus::new(p).unwrap(), &frames);
        let blind = count(&m, 102, 122, 10, 22, crate::FOREGROUND);
        assert!(blind < inside, "blind {blind} vs gated {inside}");
    }

    /// A textured scene with a moving object, a ghost and camera shake:
    /// every update branch (own, pull, blind, still, shadows) is taken.
    fn busy_frames(w: usize, h: usize, n: usize) -> Vec<Image<Rgb8>> {
        let bg = background(w + 4, h + 4);
        (0..n)
            .map(|k| {
                let (sx, sy) = (k % 3, (k / 2) % 3);
                let mut f = Image::<Rgb8>::new(w, h).unwrap();
                for y in 0..h {
                    for x in 0..w {
                        let mut p = bg.row(y + sy)[x + sx];
                        let ox = 3 + 2 * k;
                        if (ox..ox + 9).contains(&x) && (4..12).contains(&y) {
                            p = [200, 40, (x * 9) as u8];
                        } else if (ox + 9..ox + 15).contains(&x) && (8..14).contains(&y) {
                            p = p.map(|c| c / 2);
                        }
                        if k == 0 && x < 6 && y > h / 2 {
                            p = [250, 250, 250];
                        }
                        f.row_mut(y)[x] = p;
                    }
                }
                f
            })
            .collect()
    }

    #[test]
    fn bands_and_the_fast_update_give_the_reference_model() {
        // Widths not a multiple of the update's 64-pixel chunk, heights
        // that leave a one-row last band; gray and RGB; the fast start and
        // after it (phi 2, then 16; 3 checks the non-power-of-two path).
        for (w, h) in [(70, 23), (130, 9), (5, 2)] {
            let frames = busy_frames(w, h, 14);
            for (phi, gray) in [(2, false), (3, false), (16, true)] {
                let p = SampleConsensusParams {
                    fast_start: 6,
                    fast_subsampling: phi,
                    subsampling: if phi == 2 { 16 } else { phi },
                    ..Default::default()
                };
                let run_with = |band: usize, reference: bool| {
                    let mut d = SampleConsensus::new(p.clone()).unwrap();
                    d.band_rows = Some(band);
                    d.reference_update = reference;
                    let mut masks = Vec::new();
                    let mut mask = Image::<u8>::new(w, h).unwrap();
                    for f in &frames {
                        if gray {
                            let g = imaging::color::rgb_to_gray(f.as_ref());
                            d.apply((&g).into(), mask.as_mut()).unwrap();
                        } else {
                            d.apply(f.into(), mask.as_mut()).unwrap();
                        }
                        masks.push(mask.clone());
                    }
                    (d.samples, masks)
                };
                // The definition: every row classified, then every row
                // updated, in the plain per-pixel update.
                let (want, want_masks) = run_with(0, true);
                assert!(want_masks.iter().any(|m| m.as_slice().contains(&255)));
                // Both builds of the fast update (the portable one pinned on
                // an AVX2 machine too).
                for path in imaging::simd::paths() {
                    let _pinned = imaging::simd::force(path);
                    for band in [2, 3, 5, h, usize::MAX / 2] {
                        let (got, masks) = run_with(band, false);
                        let case = format!("{w}x{h} phi {phi} {path:?} band {band}");
                        assert!(got == want, "{case}: samples differ");
                        assert!(masks == want_masks, "{case}: masks differ");
                    }
                }
            }
        }
    }
}
