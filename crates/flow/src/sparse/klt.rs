//! KLT tracklets (Kanade-Lucas-Tomasi; Shi & Tomasi 1994, "Good features
//! to track"): Shi-Tomasi features tracked frame to frame by pyramidal
//! Lucas-Kanade, each tracklet killed by the first check it fails:
//!
//! 1. the tracker's own status (flat window, left the image);
//! 2. the forward-backward error (Kalal, Mikolajczyk & Matas 2010,
//!    "Forward-backward error"): the point tracked back into the previous
//!    frame must land within `fb_threshold` px of where it started;
//! 3. the residual against the previous patch (translation only): NCC
//!    under `min_ncc`, or the mean squared difference over `max_ssd`;
//! 4. the residual against the tracklet's initial patch under an affine
//!    warp (Shi-Tomasi monitoring): the first patch is aligned to the
//!    current frame by inverse compositional affine Lucas-Kanade
//!    ([`Aligner`]), starting from the previous frame's affine estimate,
//!    and its NCC (or SSD) is checked in the same way.
//!
//! When fewer than `redetect_fraction * max_corners` tracklets remain, new
//! Shi-Tomasi corners (`cv2.goodFeaturesToTrack` rules) at least
//! `min_distance` px from every living tracklet top the count back up.
//! Tracklets have ids (in order of birth) and life spans.
//!
//! Allocation: nothing per frame in steady state. The tracking, the checks
//! and the per-frame records reuse their buffers; re-detection runs a
//! reusable [`GoodFeatures`] detector; a dead tracklet's affine template
//! ([`Aligner`]) goes back to a pool the next new tracklet takes it from;
//! and ended tracklets wait in [`KltTracker::finished`] only until the
//! caller takes them with [`KltTracker::drain_finished`], so a stream that
//! drains every frame keeps its memory flat however long it runs.

use imaging::corners::{Corner, GoodFeatures, GoodFeaturesParams};
use imaging::{Border, Image, ImageRef, Point2, Rect};

use super::align::{AlignMethod, AlignParams, Aligner, WarpModel};
use super::frame_pyramid::FramePyramid;
use super::params::{LkParams, invalid};
use super::patch::sample_patch;
use super::pyr_lk::PyramidLk;
use super::types::{PointStatus, SparseFlow, TrackedPoint};
use crate::error::FlowError;

/// The patch residual used by the residual checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Residual {
    /// Mean squared difference (grey levels squared); kill above `max_ssd`.
    Ssd,
    /// Normalised cross-correlation in `[-1, 1]`; kill under `min_ncc`.
    Ncc,
}

/// Parameters of a [`KltTracker`].
///
/// # Example
/// ```
/// use flow::sparse::KltParams;
/// let p = KltParams::default();
/// assert_eq!(p.max_corners, 500);
/// assert!(p.validate().is_ok());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct KltParams {
    /// The point tracker's parameters (OpenCV's defaults).
    pub lk: LkParams,
    /// Corners kept alive at most (`goodFeaturesToTrack`'s `maxCorners`).
    pub max_corners: usize,
    /// `qualityLevel` of the detector.
    pub quality_level: f64,
    /// `minDistance` of the detector, also kept from living tracklets.
    pub min_distance: f64,
    /// Re-detect when fewer than this fraction of `max_corners` live.
    pub redetect_fraction: f32,
    /// Forward-backward bound in pixels (`None`: no check).
    pub fb_threshold: Option<f32>,
    /// Which residual the patch checks use.
    pub residual: Residual,
    /// NCC bound of the patch checks (for [`Residual::Ncc`]).
    pub min_ncc: f32,
    /// Mean squared difference bound (for [`Residual::Ssd`]).
    pub max_ssd: f32,
    /// Side of the checked patches (odd).
    pub patch: usize,
    /// Check against the previous patch.
    pub check_previous: bool,
    /// Check against the initial patch under an affine warp.
    pub check_initial: bool,
}

impl Default for KltParams {
    fn default() -> Self {
        KltParams {
            lk: LkParams::default(),
            max_corners: 500,
            quality_level: 0.01,
            min_distance: 7.0,
            redetect_fraction: 0.8,
            fb_threshold: Some(1.0),
            residual: Residual::Ncc,
            min_ncc: 0.8,
            max_ssd: 400.0,
            patch: 15,
            check_previous: true,
            check_initial: true,
        }
    }
}

impl KltParams {
    /// The knobs [`KltParams::set`] accepts: `(key, default, what)`, for
    /// the CLI's `--help`.
    pub const KEYS: &'static [(&'static str, &'static str, &'static str)] = &[
        ("win_size", "21", "LK window side, odd (winSize)"),
        ("max_level", "3", "coarsest pyramid level (maxLevel)"),
        ("max_iter", "30", "LK iterations per level (criteria COUNT)"),
        (
            "epsilon",
            "0.01",
            "LK step under which a level stops, px (criteria EPS)",
        ),
        (
            "min_eig_threshold",
            "1e-4",
            "LK minimum normalised eigenvalue (minEigThreshold)",
        ),
        (
            "max_corners",
            "500",
            "tracklets kept alive at most (maxCorners)",
        ),
        (
            "quality_level",
            "0.01",
            "Shi-Tomasi quality level (qualityLevel)",
        ),
        (
            "min_distance",
            "7",
            "minimum distance between features, px (minDistance)",
        ),
        (
            "redetect_fraction",
            "0.8",
            "re-detect when fewer than this fraction of max_corners live",
        ),
        (
            "fb_threshold",
            "1",
            "forward-backward bound, px (0: no check)",
        ),
        (
            "residual",
            "ncc",
            "patch residual of the checks: ncc or ssd",
        ),
        ("min_ncc", "0.8", "NCC bound of the patch checks"),
        (
            "max_ssd",
            "400",
            "mean squared difference bound of the patch checks (residual=ssd)",
        ),
        ("patch", "15", "side of the checked patches, odd"),
        (
            "check_previous",
            "true",
            "check the residual against the previous patch",
        ),
        (
            "check_initial",
            "true",
            "check the initial patch under an affine warp",
        ),
    ];

    /// Sets one knob by its key (see [`KltParams::KEYS`]) from text.
    ///
    /// # Errors
    /// [`FlowError::InvalidParameter`] for an unknown key or a value that
    /// does not parse (range checks are [`KltParams::validate`]'s).
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), FlowError> {
        fn num<T: std::str::FromStr>(key: &'static str, v: &str) -> Result<T, FlowError> {
            v.trim()
                .parse()
                .map_err(|_| invalid(key, &format!("`{v}` is not a number of the right kind")))
        }
        fn flag(key: &'static str, v: &str) -> Result<bool, FlowError> {
            match v.trim() {
                "true" | "1" | "yes" | "on" => Ok(true),
                "false" | "0" | "no" | "off" => Ok(false),
                _ => Err(invalid(key, &format!("`{v}` is not true or false"))),
            }
        }
        match key {
            "win_size" => self.lk.win_size = num("win_size", value)?,
            "max_level" => self.lk.max_level = num("max_level", value)?,
            "max_iter" => self.lk.max_iter = num("max_iter", value)?,
            "epsilon" => self.lk.epsilon = num("epsilon", value)?,
            "min_eig_threshold" => self.lk.min_eig_threshold = num("min_eig_threshold", value)?,
            "max_corners" => self.max_corners = num("max_corners", value)?,
            "quality_level" => self.quality_level = num("quality_level", value)?,
            "min_distance" => self.min_distance = num("min_distance", value)?,
            "redetect_fraction" => self.redetect_fraction = num("redetect_fraction", value)?,
            "fb_threshold" => {
                let t: f32 = num("fb_threshold", value)?;
                self.fb_threshold = (t != 0.0).then_some(t);
            }
            "residual" => {
                self.residual = match value.trim() {
                    "ncc" => Residual::Ncc,
                    "ssd" => Residual::Ssd,
                    _ => return Err(invalid("residual", "must be ncc or ssd")),
                }
            }
            "min_ncc" => self.min_ncc = num("min_ncc", value)?,
            "max_ssd" => self.max_ssd = num("max_ssd", value)?,
            "patch" => self.patch = num("patch", value)?,
            "check_previous" => self.check_previous = flag("check_previous", value)?,
            "check_initial" => self.check_initial = flag("check_initial", value)?,
            _ => {
                return Err(FlowError::InvalidParameter {
                    name: "key",
                    reason: format!("unknown KLT parameter `{key}`"),
                });
            }
        }
        Ok(())
    }

    /// Checks the knobs (and the tracker's).
    ///
    /// # Errors
    /// [`FlowError::InvalidParameter`] naming the bad knob.
    pub fn validate(&self) -> Result<(), FlowError> {
        self.lk.validate()?;
        if self.max_corners == 0 {
            return Err(invalid("max_corners", "must be at least 1"));
        }
        if !(self.quality_level > 0.0 && self.quality_level <= 1.0) {
            return Err(invalid("quality_level", "must be in (0, 1]"));
        }
        if !(self.min_distance >= 0.0 && self.min_distance.is_finite()) {
            return Err(invalid("min_distance", "must be finite and >= 0"));
        }
        if !(0.0..=1.0).contains(&self.redetect_fraction) {
            return Err(invalid("redetect_fraction", "must be in [0, 1]"));
        }
        if let Some(t) = self.fb_threshold
            && !(t.is_finite() && t > 0.0)
        {
            return Err(invalid("fb_threshold", "must be finite and > 0"));
        }
        if !(-1.0..=1.0).contains(&self.min_ncc) {
            return Err(invalid("min_ncc", "must be in [-1, 1]"));
        }
        if !(self.max_ssd.is_finite() && self.max_ssd > 0.0) {
            return Err(invalid("max_ssd", "must be finite and > 0"));
        }
        if self.patch < 3 || self.patch.is_multiple_of(2) {
            return Err(invalid("patch", "must be odd and at least 3"));
        }
        Ok(())
    }
}

/// Why a tracklet ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackletEnd {
    /// The point tracker lost it (its status says why).
    Lost(PointStatus),
    /// The forward-backward error exceeded its bound.
    ForwardBackward,
    /// The residual against the previous patch failed.
    PreviousPatch,
    /// The residual against the initial patch under an affine warp failed
    /// (or the affine alignment did not converge).
    InitialPatch,
}

/// One tracklet: an id, a life span and where it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracklet {
    /// Id, in order of birth from 0.
    pub id: u64,
    /// Frame index (0-based, in pushed order) of its first position.
    pub first_frame: usize,
    /// Frame index of its last tracked position.
    pub last_frame: usize,
    /// Its first position.
    pub start: Point2,
    /// Its last tracked position.
    pub pt: Point2,
    /// The tracker's error at the last frame.
    pub error: f32,
    /// `None` while alive.
    pub end: Option<TrackletEnd>,
    /// Affine warp of the initial patch at the last frame (affine layout
    /// about the start point, see [`super::align`]).
    affine: [f64; 6],
}

impl Tracklet {
    /// Frames the tracklet was seen in (`last - first + 1`).
    pub fn life(&self) -> usize {
        self.last_frame - self.first_frame + 1
    }
}

/// One row of a frame's output: a tracklet's position (status 1), or the
/// frame where it was killed (status 0, position the rejected estimate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KltPoint {
    /// Tracklet id.
    pub id: u64,
    /// Position in this frame.
    pub pt: Point2,
    /// Tracked into this frame.
    pub tracked: bool,
    /// The tracker's error (mean absolute difference, grey levels).
    pub error: f32,
}

/// Counts of tracklet deaths by cause.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct KillCounts {
    /// Lost by the point tracker.
    pub lost: usize,
    /// Killed by the forward-backward check.
    pub forward_backward: usize,
    /// Killed by the previous-patch residual.
    pub previous_patch: usize,
    /// Killed by the initial-patch affine residual.
    pub initial_patch: usize,
}

/// The KLT tracklet tracker (see the module docs).
///
/// # Example
/// ```
/// use flow::sparse::{KltParams, KltTracker};
/// use imaging::Image;
/// let tex = |x: f32, y: f32| 128.0 + 50.0 * (0.31 * x + 0.1 * y).sin() + 50.0 * (0.23 * y - 0.05 * x).cos();
/// let mut klt = KltTracker::new(KltParams::default())?;
/// for t in 0..4 {
///     let f = Image::<u8>::from_fn(96, 80, |x, y| tex(x as f32 - t as f32, y as f32).round() as u8)?;
///     klt.push_frame(f.as_ref())?;
/// }
/// // Features found in frame 0 are still alive, 4 frames long.
/// assert!(klt.alive().any(|t| t.first_frame == 0 && t.life() == 4));
/// # Ok::<(), flow::FlowError>(())
/// ```
#[derive(Debug)]
pub struct KltTracker {
    params: KltParams,
    lk: PyramidLk,
    /// Level 0 of the previous and current frames (`f32`, gradients), the
    /// current one at `cur`.
    level0: [FramePyramid; 2],
    cur: usize,
    frame: usize,
    next_id: u64,
    tracklets: Vec<Tracklet>,
    templates: Vec<Aligner>,
    /// Templates of dead tracklets, reused by new ones.
    spare: Vec<Aligner>,
    finished: Vec<Tracklet>,
    records: Vec<KltPoint>,
    kills: KillCounts,
    // Per-frame buffers.
    pts: Vec<Point2>,
    fwd: Vec<TrackedPoint>,
    back_in: Vec<Point2>,
    back: Vec<TrackedPoint>,
    pa: Vec<f32>,
    pb: Vec<f32>,
    mask: Image<u8>,
    detector: GoodFeatures,
    corners: Vec<Corner>,
}

impl KltTracker {
    /// A tracker with `params`.
    ///
    /// # Errors
    /// As [`KltParams::validate`].
    pub fn new(params: KltParams) -> Result<Self, FlowError> {
        params.validate()?;
        // Every list is bounded by `max_corners` (living tracklets; deaths
        // in a frame; corners found) or twice it (a frame's records: the
        // living and dead, plus the newborn): sized once here.
        // (The reservation is capped: a huge `max_corners` grows as needed.)
        let n = params.max_corners.min(1 << 13);
        Ok(KltTracker {
            params,
            lk: PyramidLk::new(params.lk)?,
            level0: [FramePyramid::new(), FramePyramid::new()],
            cur: 0,
            frame: 0,
            next_id: 0,
            tracklets: Vec::with_capacity(n),
            templates: Vec::with_capacity(n),
            spare: Vec::with_capacity(n),
            finished: Vec::with_capacity(n),
            records: Vec::with_capacity(2 * n),
            kills: KillCounts::default(),
            pts: Vec::with_capacity(n),
            fwd: Vec::with_capacity(n),
            back_in: Vec::with_capacity(n),
            back: Vec::with_capacity(n),
            pa: Vec::new(),
            pb: Vec::new(),
            mask: Image::new(1, 1)?,
            detector: GoodFeatures::new(),
            corners: Vec::with_capacity(n),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &KltParams {
        &self.params
    }

    /// The living tracklets.
    pub fn alive(&self) -> impl Iterator<Item = &Tracklet> {
        self.tracklets.iter()
    }

    /// The tracklets ended since the last [`KltTracker::drain_finished`]
    /// (all of them if it was never called), in order of death.
    pub fn finished(&self) -> &[Tracklet] {
        &self.finished
    }

    /// Takes the ended tracklets out of the tracker (in order of death),
    /// leaving its buffer empty but allocated: a streaming caller drains
    /// after every frame (writes them out, keeps statistics) so memory
    /// stays flat on a stream of any length, without allocating.
    ///
    /// # Example
    /// ```
    /// use flow::sparse::{KltParams, KltTracker};
    /// use imaging::Image;
    /// let mut klt = KltTracker::new(KltParams::default())?;
    /// let mut lives = Vec::new();
    /// for t in 0..6 {
    ///     // Texture for three frames, then a flat frame: every tracklet dies.
    ///     let v = |x: usize, y: usize| if t < 3 { ((x * 7 + y * 13 + x * y) % 61) as u8 * 4 } else { 100 };
    ///     let f = Image::<u8>::from_fn(64, 48, v)?;
    ///     klt.push_frame(f.as_ref())?;
    ///     lives.extend(klt.drain_finished().map(|tr| tr.life()));
    ///     assert!(klt.finished().is_empty());
    /// }
    /// // Born at frames 0, 1 or 2, all lost at frame 3 and handed over.
    /// assert!(lives.contains(&3) && lives.iter().all(|&l| (1..=3).contains(&l)));
    /// assert_eq!(klt.alive().count(), 0);
    /// assert!(klt.into_tracklets().is_empty());
    /// # Ok::<(), flow::FlowError>(())
    /// ```
    pub fn drain_finished(&mut self) -> std::vec::Drain<'_, Tracklet> {
        self.finished.drain(..)
    }

    /// Deaths by cause so far.
    pub fn kills(&self) -> KillCounts {
        self.kills
    }

    /// The rows of the last frame pushed: every living tracklet (tracked)
    /// and every tracklet killed in it (not tracked), by id.
    pub fn records(&self) -> &[KltPoint] {
        &self.records
    }

    /// Frames pushed.
    pub fn frames(&self) -> usize {
        self.frame
    }

    /// Processes the next frame: tracks, checks, re-detects; then
    /// [`KltTracker::records`] holds this frame's rows.
    ///
    /// # Errors
    /// As [`PyramidLk`]'s `push_frame` (window too large, size change);
    /// [`FlowError::Imaging`] from the corner detector.
    pub fn push_frame(&mut self, frame: ImageRef<'_, u8>) -> Result<(), FlowError> {
        self.lk.push_frame(frame)?;
        // The checks (residuals, affine alignment, templates of new corners)
        // read the previous and current frames at full resolution in `f32`
        // with gradients: the tracker keeps its pyramids in its own compact
        // storage, so the two levels are kept here.
        self.cur = 1 - self.cur;
        // Padded as the tracker pads its levels (the residual patches are
        // read from the same buffer layout as before the tracker kept its
        // own storage).
        let pad_win = self.params.lk.win_size.max(self.params.patch);
        self.level0[self.cur].build(frame, 0, pad_win)?;
        self.records.clear();
        if !self.tracklets.is_empty() {
            self.track()?;
        }
        let want = self.params.max_corners;
        if (self.tracklets.len() as f32) < self.params.redetect_fraction * want as f32
            || self.frame == 0
        {
            self.detect(frame)?;
        }
        self.frame += 1;
        Ok(())
    }

    /// Ends every living tracklet (no more frames) and returns the
    /// tracklets not yet drained (see [`KltTracker::drain_finished`]) and
    /// the living ones, sorted by id.
    pub fn into_tracklets(mut self) -> Vec<Tracklet> {
        self.finished.append(&mut self.tracklets);
        self.finished.sort_by_key(|t| t.id);
        self.finished
    }

    fn track(&mut self) -> Result<(), FlowError> {
        let p = self.params;
        self.pts.clear();
        self.pts.extend(self.tracklets.iter().map(|t| t.pt));
        self.lk.track_into(&self.pts, None, &mut self.fwd)?;
        if p.fb_threshold.is_some() {
            self.back_in.clear();
            self.back_in.extend(self.fwd.iter().map(|t| t.pt));
            self.lk
                .track_backward_into(&self.back_in, None, &mut self.back)?;
        }
        let n2 = p.patch * p.patch;
        self.pa.resize(n2, 0.0);
        self.pb.resize(n2, 0.0);
        let half = ((p.patch - 1) / 2) as f32;
        let frame = self.frame;
        let mut k = 0;
        let mut i = 0;
        while i < self.tracklets.len() {
            let f = self.fwd[k];
            let prev = self.pts[k];
            k += 1;
            let mut end = None;
            if !f.status.is_tracked() {
                end = Some(TrackletEnd::Lost(f.status));
            }
            if end.is_none()
                && let Some(th) = p.fb_threshold
            {
                let b = self.back[k - 1];
                let d = (b.pt.x - prev.x).hypot(b.pt.y - prev.y);
                if !b.status.is_tracked() || d.is_nan() || d > th {
                    end = Some(TrackletEnd::ForwardBackward);
                }
            }
            if end.is_none() && p.check_previous {
                let pl = self.level0[1 - self.cur].level(0);
                let cl = self.level0[self.cur].level(0);
                let (pim, ppad) = pl.padded_image();
                let (cim, cpad) = cl.padded_image();
                sample_patch(
                    pim,
                    ppad,
                    prev.x - half,
                    prev.y - half,
                    p.patch,
                    p.patch,
                    Border::Reflect101,
                    &mut self.pa,
                );
                sample_patch(
                    cim,
                    cpad,
                    f.pt.x - half,
                    f.pt.y - half,
                    p.patch,
                    p.patch,
                    Border::Reflect101,
                    &mut self.pb,
                );
                if !self.residual_ok(&self.pa, &self.pb) {
                    end = Some(TrackletEnd::PreviousPatch);
                }
            }
            if end.is_none() && p.check_initial {
                let t = &self.tracklets[i];
                let mut init = t.affine;
                // Translation from the tracker, shape from the last frame.
                init[4] = (f.pt.x - t.start.x) as f64;
                init[5] = (f.pt.y - t.start.y) as f64;
                let cl = self.level0[self.cur].level(0);
                let r = self.templates[i].align_level(cl, &init)?;
                // The alignment's estimate is used whether or not it met its
                // stopping rule within its iterations: the residual decides.
                // A fit that diverged (a weakly textured patch has little to
                // pin six parameters on) must not kill a tracklet that the
                // unrefined warp (the tracker's translation, the last
                // shape) still matches: the better of the two decides.
                let fitted = r.params.iter().all(|v| v.is_finite())
                    && r.inside >= 0.5
                    && self.affine_residual_ok(i, &r.params);
                let ok = fitted || self.affine_residual_ok(i, &init);
                if fitted {
                    self.tracklets[i].affine = r.params;
                } else if ok {
                    self.tracklets[i].affine = init;
                } else {
                    end = Some(TrackletEnd::InitialPatch);
                }
            }
            let t = &mut self.tracklets[i];
            match end {
                None => {
                    t.pt = f.pt;
                    t.error = f.error;
                    t.last_frame = frame;
                    self.records.push(KltPoint {
                        id: t.id,
                        pt: f.pt,
                        tracked: true,
                        error: f.error,
                    });
                    i += 1;
                }
                Some(e) => {
                    match e {
                        TrackletEnd::Lost(_) => self.kills.lost += 1,
                        TrackletEnd::ForwardBackward => self.kills.forward_backward += 1,
                        TrackletEnd::PreviousPatch => self.kills.previous_patch += 1,
                        TrackletEnd::InitialPatch => self.kills.initial_patch += 1,
                    }
                    self.records.push(KltPoint {
                        id: t.id,
                        pt: f.pt,
                        tracked: false,
                        error: f.error,
                    });
                    let mut t = self.tracklets.remove(i);
                    self.spare.push(self.templates.remove(i));
                    t.end = Some(e);
                    self.finished.push(t);
                }
            }
        }
        Ok(())
    }

    /// The residual check on two patches.
    fn residual_ok(&self, a: &[f32], b: &[f32]) -> bool {
        match self.params.residual {
            Residual::Ssd => mean_sq_diff(a, b) <= self.params.max_ssd,
            Residual::Ncc => ncc(a, b) >= self.params.min_ncc,
        }
    }

    /// The residual of tracklet `i`'s initial patch against the current
    /// frame under the affine warp `w`.
    fn affine_residual_ok(&mut self, i: usize, w: &[f64; 6]) -> bool {
        let p = self.params.patch;
        let half = ((p - 1) / 2) as f64;
        let t = &self.tracklets[i];
        let (sx, sy) = (t.start.x as f64, t.start.y as f64);
        let cl = self.level0[self.cur].level(0);
        let al = &self.templates[i];
        for (k, o) in self.pb.iter_mut().enumerate() {
            let (u, v) = ((k % p) as f64 - half, (k / p) as f64 - half);
            let x = sx + (1.0 + w[0]) * u + w[2] * v + w[4];
            let y = sy + w[1] * u + (1.0 + w[3]) * v + w[5];
            *o = imaging::sample::bilinear_f32(cl.image(), x as f32, y as f32, Border::Reflect101);
        }
        let tvals = al.template();
        match self.params.residual {
            Residual::Ssd => mean_sq_diff(tvals, &self.pb) <= self.params.max_ssd,
            Residual::Ncc => ncc(tvals, &self.pb) >= self.params.min_ncc,
        }
    }

    /// Finds new corners away from the living tracklets and starts them.
    fn detect(&mut self, frame: ImageRef<'_, u8>) -> Result<(), FlowError> {
        let p = self.params;
        let need = p.max_corners.saturating_sub(self.tracklets.len());
        if need == 0 {
            return Ok(());
        }
        let (w, h) = frame.dims();
        self.mask.ensure_size(w, h)?;
        self.mask.fill(255);
        let r = p.min_distance.max(0.0);
        let ri = r.ceil() as isize;
        for t in &self.tracklets {
            let (cx, cy) = (t.pt.x.round() as isize, t.pt.y.round() as isize);
            for y in (cy - ri).max(0)..=(cy + ri).min(h as isize - 1) {
                for x in (cx - ri).max(0)..=(cx + ri).min(w as isize - 1) {
                    let (dx, dy) = ((x - cx) as f64, (y - cy) as f64);
                    if dx * dx + dy * dy < r * r {
                        self.mask.set(x as usize, y as usize, 0);
                    }
                }
            }
        }
        // Templates need the whole patch inside the frame.
        let half = (p.patch - 1) / 2;
        let gf = GoodFeaturesParams::new(need, p.quality_level, p.min_distance);
        self.detector
            .detect_into(frame, &gf, Some(self.mask.as_ref()), &mut self.corners)?;
        let level = self.level0[self.cur].level(0);
        for &Corner { pt: c, .. } in &self.corners {
            let (x, y) = (c.x as usize, c.y as usize);
            if x < half || y < half || x + half >= w || y + half >= h {
                continue;
            }
            let mut al = match self.spare.pop() {
                Some(al) => al,
                None => Aligner::new(
                    AlignParams::new(WarpModel::Affine, AlignMethod::InverseCompositional)
                        .with_criteria(20, 0.01),
                )?,
            };
            al.set_template_level(level, Rect::new(x - half, y - half, p.patch, p.patch))?;
            self.templates.push(al);
            self.tracklets.push(Tracklet {
                id: self.next_id,
                first_frame: self.frame,
                last_frame: self.frame,
                start: c,
                pt: c,
                error: 0.0,
                end: None,
                affine: [0.0; 6],
            });
            self.records.push(KltPoint {
                id: self.next_id,
                pt: c,
                tracked: true,
                error: 0.0,
            });
            self.next_id += 1;
        }
        Ok(())
    }
}

/// Mean squared difference of two patches.
fn mean_sq_diff(a: &[f32], b: &[f32]) -> f32 {
    let s: f32 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    s / a.len() as f32
}

/// Normalised cross-correlation of two patches; 0 if either is constant.
fn ncc(a: &[f32], b: &[f32]) -> f32 {
    let n = a.len() as f64;
    let (ma, mb) = (
        a.iter().map(|&v| v as f64).sum::<f64>() / n,
        b.iter().map(|&v| v as f64).sum::<f64>() / n,
    );
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (&x, &y) in a.iter().zip(b) {
        let (dx, dy) = (x as f64 - ma, y as f64 - mb);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    if saa <= 0.0 || sbb <= 0.0 {
        return 0.0;
    }
    (sab / (saa * sbb).sqrt()) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ncc_and_ssd_of_hand_made_patches() {
        let a = [1.0, 2.0, 3.0, 4.0];
        let b = [10.0, 20.0, 30.0, 40.0]; // a linear map of a: NCC 1
        assert!((ncc(&a, &b) - 1.0).abs() < 1e-6);
        let c = [4.0, 3.0, 2.0, 1.0]; // reversed: NCC -1
        assert!((ncc(&a, &c) + 1.0).abs() < 1e-6);
        assert_eq!(ncc(&a, &[5.0; 4]), 0.0);
        // (3^2 + 1^2 + 1^2 + 3^2) / 4 = 5
        assert_eq!(mean_sq_diff(&a, &c), 5.0);
    }
}
