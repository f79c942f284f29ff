//! The predictive tracking decision (thesis section 4.4.2, eqs 9-17) and
//! the richer motion models of its future work (5.2).

use super::{DecisionInput, TrackingDecision, check, is_max, label};
use crate::error::{Result, param};
use crate::planes::{BlobSummary, Planes, plane_stats};
use estimation::kalman::{ConstantVelocity1D, ConstantVelocity2D, KalmanFilter};
use imaging::{FlowVec, ImageRef};
use nalgebra::{Vector1, Vector2, Vector4};
use rayon::prelude::*;

/// How the motion from `t-1` to `t` is predicted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MotionModel {
    /// The thesis: constant-rate centre (eq 9) and area (eq 10),
    /// `C^ = 2 C^{t-1} - C^{t-2}`, `A^ = (A^{t-1})^2 / A^{t-2}`, linear
    /// scale `s = sqrt(A^ / A^{t-1})`.
    ConstantRate,
    /// Constant-rate similarity: as [`MotionModel::ConstantRate`] plus the
    /// change of the principal-axis orientation (second moments) applied
    /// again (only for blobs elongated by at least 1.2 in axis ratio).
    Similarity,
    /// Constant-rate affine: the linear part `L = S1 S2^{-1}`, `S` the
    /// square root of each blob's second-moment matrix, applied again.
    Affine,
    /// A constant-velocity Kalman filter (`estimation`) on the centre and
    /// another on the linear size `sqrt(A)` in place of eqs 9-10;
    /// `q` is the process-noise variance, `r` the measurement variance.
    Kalman {
        /// Process-noise variance (px^2 per frame^4).
        q: f64,
        /// Measurement variance (px^2).
        r: f64,
    },
    /// Dense optical flow: each pixel's origin is `P + u(P)`, the flow from
    /// frame `t` back to `t-1` (deformable objects; ours).
    DenseFlow,
}

/// Acceptance of an uncertain pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Acceptance {
    /// `p_c^t >= theta` (thesis: 0.4).
    Theta(f32),
    /// `p_c^t` is the maximum over the classes (eq 17, threshold free).
    Argmax,
}

/// Settings of [`Predictive`]. Defaults: the thesis's second experiment
/// (`eps 1`, `delta 0.25`, `theta 0.4`), constant-rate motion, scale
/// clamped to `[0.5, 2]`.
///
/// # Example
/// ```
/// use recognize_track::{MotionModel, PredictiveParams};
/// let p = PredictiveParams { motion: MotionModel::Similarity, ..PredictiveParams::default() };
/// assert_eq!((p.eps, p.delta), (1.0, 0.25));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictiveParams {
    /// Translation tolerance, pixels.
    pub eps: f32,
    /// Scale tolerance.
    pub delta: f32,
    /// Acceptance of uncertain pixels.
    pub accept: Acceptance,
    /// Motion model.
    pub motion: MotionModel,
    /// Smallest and largest per-frame linear scale (keeps `s - delta > 0`).
    pub scale_range: (f32, f32),
    /// Decide the objects in parallel (rayon); results are identical.
    pub parallel: bool,
}

impl Default for PredictiveParams {
    fn default() -> Self {
        PredictiveParams {
            eps: 1.0,
            delta: 0.25,
            accept: Acceptance::Theta(0.4),
            motion: MotionModel::ConstantRate,
            scale_range: (0.5, 2.0),
            parallel: true,
        }
    }
}

/// Inverse map of one object: origin `o = c1 + m_inv (P - c_hat)`, and the
/// linear scale `s` of eqs 13-16.
#[derive(Debug, Clone, Copy)]
struct Mapping {
    c1: (f64, f64),
    c_hat: (f64, f64),
    m_inv: [[f64; 2]; 2],
    s: f64,
}

type Filters = (KalmanFilter<4, 2>, KalmanFilter<2, 1>);

/// The predictive decision of 4.4.2. Per object `c` and pixel `P` of frame
/// `t`: predict the motion from `T_c^{t-1}` and `T_c^{t-2}`
/// ([`MotionModel`]), map `P` back to its origin `P'` (eq 12: `P' =
/// C^{t-1} + (P - C^) / s`), span the rectangle of possible origins with
/// the tolerances (eqs 13-16, with `d = s (P'_x - x_C^{t-1})`, equal to
/// the thesis's `x - x^_C` for its model:
/// `x_inf = x_C + (d - eps)/(s + delta)` if `d - eps >= 0` else
/// `x_C + (d - eps)/(s - delta)`; `x_sup = x_C + (d + eps)/(s - delta)`
/// if `d + eps >= 0` else `x_C + (d + eps)/(s + delta)`, same for `y`),
/// rounded outwards, widened to at least 2 px so that the centre and the
/// four corners are five distinct pixels, clipped to the image. All five
/// in `T^{t-1}`: certainly inside (`T = 1`); none: certainly outside
/// (`T = 0`); otherwise uncertain, accepted by [`Acceptance`]. For
/// `t = 1` the pipeline passes `T^0` as both previous images (zero motion).
///
/// # Example
/// ```
/// use recognize_track::{DecisionInput, Planes, Predictive, PredictiveParams, TrackingDecision};
/// // A 6x6 square moving right by 2 px per frame; p says nothing (0.5).
/// let (w, h) = (20, 12);
/// let square = |x0: usize| {
///     let mut t = Planes::<u8>::new(w, h, 1).unwrap();
///     for y in 3..9 { for x in x0..x0 + 6 { t.plane_mut(0)[y * w + x] = 1; } }
///     t
/// };
/// let (t2, t1) = (square(2), square(4));
/// let mut p = Planes::<f32>::new(w, h, 2)?;
/// p.fill(0.5);
/// let (mut t, mut l) = (Planes::new(w, h, 1)?, Planes::new(w, h, 1)?);
/// let input = DecisionInput { p: &p, t_prev: &t1, t_prev2: &t2, flow_back: None };
/// Predictive::new(PredictiveParams::default())?.decide(&input, &mut t, &mut l)?;
/// assert_eq!(t.get(0, 7, 5), 1); // the centre, now at x = 8.5 - 1
/// assert_eq!(t.get(0, 3, 5), 0); // left behind
/// # Ok::<(), recognize_track::RecognizeTrackError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Predictive {
    params: PredictiveParams,
    filters: Vec<Option<Filters>>,
}

impl Predictive {
    /// The decision with `params`.
    ///
    /// # Errors
    /// [`crate::RecognizeTrackError::InvalidParameter`] for a negative
    /// `eps`, `delta` outside `[0, 1)`, a scale range not above `delta`, a
    /// `theta` outside `[0, 1]` or non-positive Kalman variances.
    pub fn new(params: PredictiveParams) -> Result<Self> {
        let p = &params;
        if !p.eps.is_finite() || p.eps < 0.0 || !(0.0..1.0).contains(&p.delta) {
            return Err(param("predictive", "eps >= 0 and 0 <= delta < 1"));
        }
        if !(p.scale_range.0 > p.delta && p.scale_range.1 >= p.scale_range.0) {
            return Err(param("scale_range", "need delta < min <= max"));
        }
        if let Acceptance::Theta(t) = p.accept
            && !(0.0..=1.0).contains(&t)
        {
            return Err(param("theta", "must be in [0, 1]"));
        }
        if let MotionModel::Kalman { q, r } = p.motion
            && !(q > 0.0 && r > 0.0)
        {
            return Err(param("kalman", "variances must be > 0"));
        }
        Ok(Predictive {
            params,
            filters: Vec::new(),
        })
    }

    /// The settings.
    pub fn params(&self) -> &PredictiveParams {
        &self.params
    }

    /// Eqs 13-16 on one axis: `(inf, sup)` of the possible origin given the
    /// origin `o` and the previous centre `c`.
    pub fn tolerance(o: f64, c: f64, s: f64, eps: f64, delta: f64) -> (f64, f64) {
        let d = s * (o - c);
        let inf = if d - eps >= 0.0 {
            c + (d - eps) / (s + delta)
        } else {
            c + (d - eps) / (s - delta)
        };
        let sup = if d + eps >= 0.0 {
            c + (d + eps) / (s - delta)
        } else {
            c + (d + eps) / (s + delta)
        };
        (inf, sup)
    }

    fn mapping(
        params: &PredictiveParams,
        s1: &BlobSummary,
        s2: &BlobSummary,
        filters: &mut Option<Filters>,
    ) -> Result<Mapping> {
        let (lo, hi) = (params.scale_range.0 as f64, params.scale_range.1 as f64);
        let c1 = (s1.cx, s1.cy);
        let const_c = (2.0 * s1.cx - s2.cx, 2.0 * s1.cy - s2.cy);
        let s_rate = (s1.area / s2.area).sqrt().clamp(lo, hi);
        let scaled = |s: f64| [[1.0 / s, 0.0], [0.0, 1.0 / s]];
        Ok(match params.motion {
            MotionModel::ConstantRate | MotionModel::DenseFlow => Mapping {
                c1,
                c_hat: const_c,
                m_inv: scaled(s_rate),
                s: s_rate,
            },
            MotionModel::Similarity => {
                let elong = |s: &BlobSummary| {
                    let [a, b, c] = s.cov;
                    let tr = a + c;
                    let disc = ((a - c).powi(2) + 4.0 * b * b).sqrt();
                    (tr + disc) / (tr - disc).max(1e-9)
                };
                let mut dt = 0.0;
                if elong(s1) > 1.44 && elong(s2) > 1.44 {
                    dt = s1.orientation() - s2.orientation();
                    let half = std::f64::consts::FRAC_PI_2;
                    while dt > half {
                        dt -= 2.0 * half;
                    }
                    while dt < -half {
                        dt += 2.0 * half;
                    }
                }
                let (sn, cs) = (-dt).sin_cos();
                let k = 1.0 / s_rate;
                Mapping {
                    c1,
                    c_hat: const_c,
                    m_inv: [[cs * k, -sn * k], [sn * k, cs * k]],
                    s: s_rate,
                }
            }
            MotionModel::Affine => {
                let r1 = sqrt_spd(s1.cov);
                let r2 = sqrt_spd(s2.cov);
                // L = r1 r2^{-1}; m_inv = L^{-1} = r2 r1^{-1}.
                let m_inv = match (inv2(r1), inv2(r2)) {
                    (Some(i1), Some(_)) => mul2(r2, i1),
                    _ => scaled(s_rate),
                };
                let det = (m_inv[0][0] * m_inv[1][1] - m_inv[0][1] * m_inv[1][0]).abs();
                let s = (1.0 / det.max(1e-9)).sqrt();
                if !(lo..=hi).contains(&s) {
                    Mapping {
                        c1,
                        c_hat: const_c,
                        m_inv: scaled(s_rate),
                        s: s_rate,
                    }
                } else {
                    Mapping {
                        c1,
                        c_hat: const_c,
                        m_inv,
                        s,
                    }
                }
            }
            MotionModel::Kalman { q, r } => {
                let l1 = s1.area.sqrt();
                let f = filters.get_or_insert_with(|| {
                    let kc = KalmanFilter::from_model(
                        &ConstantVelocity2D::new(1.0, q),
                        1.0,
                        Vector4::new(s1.cx, s1.cy, 0.0, 0.0),
                        100.0,
                        r,
                    );
                    let ks = KalmanFilter::from_model(
                        &ConstantVelocity1D::new(1.0, q * 0.1),
                        1.0,
                        nalgebra::Vector2::new(l1, 0.0),
                        10.0,
                        r,
                    );
                    (kc, ks)
                });
                f.0.predict();
                f.0.update(&Vector2::new(s1.cx, s1.cy))?;
                f.1.predict();
                f.1.update(&Vector1::new(l1))?;
                let (mut kc, mut ks) = (f.0.clone(), f.1.clone());
                kc.predict();
                ks.predict();
                let s = (ks.x[0] / l1.max(1e-9)).clamp(lo, hi);
                Mapping {
                    c1,
                    c_hat: (kc.x[0], kc.x[1]),
                    m_inv: scaled(s),
                    s,
                }
            }
        })
    }
}

fn sqrt_spd(c: [f64; 3]) -> [[f64; 2]; 2] {
    let (a, b, d) = (c[0].max(1e-6), c[1], c[2].max(1e-6));
    let det = (a * d - b * b).max(1e-12);
    let sd = det.sqrt();
    let t = (a + d + 2.0 * sd).sqrt();
    [[(a + sd) / t, b / t], [b / t, (d + sd) / t]]
}

fn inv2(m: [[f64; 2]; 2]) -> Option<[[f64; 2]; 2]> {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    if det.abs() < 1e-12 {
        return None;
    }
    Some([
        [m[1][1] / det, -m[0][1] / det],
        [-m[1][0] / det, m[0][0] / det],
    ])
}

fn mul2(a: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let mut o = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            o[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j];
        }
    }
    o
}

/// Everything one object's decision reads.
struct ObjectJob<'a> {
    c: usize,
    p: &'a Planes<f32>,
    prev: &'a [u8],
    prev2: &'a [u8],
    flow: Option<ImageRef<'a, FlowVec>>,
    /// `(min u, max u, min v, max v)` of `flow` when every vector is
    /// finite (see [`flow_range`]).
    flow_range: Option<[f32; 4]>,
    dims: (usize, usize),
}

/// `(min u, max u, min v, max v)` over the field, `None` when a vector is
/// not finite.
fn flow_range(f: ImageRef<'_, FlowVec>) -> Option<[f32; 4]> {
    let mut r = [
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::INFINITY,
        f32::NEG_INFINITY,
    ];
    for y in 0..f.height() {
        for &[u, v] in f.row(y) {
            r = [r[0].min(u), r[1].max(u), r[2].min(v), r[3].max(v)];
        }
    }
    r.iter().all(|v| v.is_finite()).then_some(r)
}

/// The pixels `lo..=hi` (one axis) whose five points can touch the
/// previous box `b0..=b1` when the origin is `x + u`, `u` in
/// `umin..=umax`, and the points lie within `reach` of the origin before
/// clamping to `0..=last`: a point is clamped onto the box only when the
/// box touches the image edge, so that side is then unbounded.
fn flow_window(
    b0: usize,
    b1: usize,
    umin: f32,
    umax: f32,
    reach: f64,
    last: usize,
) -> (usize, usize) {
    let lo = if b0 == 0 {
        0.0
    } else {
        (b0 as f64 - umax as f64 - reach).floor()
    };
    let hi = if b1 == last {
        last as f64
    } else {
        (b1 as f64 - umin as f64 + reach).ceil()
    };
    let clip = |v: f64| (v.max(0.0) as usize).min(last);
    (clip(lo), clip(hi))
}

fn decide_object(
    params: &PredictiveParams,
    job: &ObjectJob<'_>,
    filters: &mut Option<Filters>,
    out: &mut [u8],
    lab: &mut [u8],
) -> Result<()> {
    let (w, h) = job.dims;
    let pc = job.p.plane(job.c);
    let accept = |i: usize| match params.accept {
        Acceptance::Theta(th) => pc[i] >= th,
        Acceptance::Argmax => is_max(job.p, job.c, i),
    };
    out.fill(0);
    for (i, l) in lab.iter_mut().enumerate() {
        *l = if accept(i) {
            label::OUTSIDE_PROBABLE
        } else {
            label::REST
        };
    }
    let Some(s1) = plane_stats(job.prev, w) else {
        *filters = None;
        return Ok(());
    };
    let s2 = plane_stats(job.prev2, w).unwrap_or(s1);
    let m = Predictive::mapping(params, &s1, &s2, filters)?;
    let (eps, delta) = (params.eps as f64, params.delta as f64);
    // Scan window: the previous box mapped forward, with margins.
    let (wx0, wy0, wx1, wy1) = match (params.motion, job.flow) {
        // Only pixels whose origin lands within reach of the previous box
        // can see a point of the track: with delta 0 the five points lie
        // within eps + 1.5 of the origin (the rounding and the at-least-one
        // -pixel spread), so the scan covers the box widened by the
        // flow's range and that reach (plus one for rounding) and the
        // result is that of the whole-image scan.
        (MotionModel::DenseFlow, Some(_)) => match job.flow_range {
            Some([umin, umax, vmin, vmax]) if params.delta == 0.0 => {
                let reach = eps + 2.5;
                let (x0, y0, x1, y1) = s1.bbox;
                let (wx0, wx1) = flow_window(x0, x1, umin, umax, reach, w - 1);
                let (wy0, wy1) = flow_window(y0, y1, vmin, vmax, reach, h - 1);
                (wx0, wy0, wx1, wy1)
            }
            _ => (0, 0, w - 1, h - 1),
        },
        _ => {
            let (x0, y0, x1, y1) = s1.bbox;
            let fwd = inv2(m.m_inv).unwrap_or([[1.0, 0.0], [0.0, 1.0]]);
            let (mut ax, mut ay, mut bx, mut by) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
            for (cx, cy) in [(x0, y0), (x1, y0), (x0, y1), (x1, y1)] {
                let (dx, dy) = (cx as f64 - m.c1.0, cy as f64 - m.c1.1);
                let px = m.c_hat.0 + fwd[0][0] * dx + fwd[0][1] * dy;
                let py = m.c_hat.1 + fwd[1][0] * dx + fwd[1][1] * dy;
                ax = ax.min(px);
                ay = ay.min(py);
                bx = bx.max(px);
                by = by.max(py);
            }
            let margin = 3.0 + 2.0 * eps + 2.0 * delta * ((x1 - x0).max(y1 - y0) as f64 + 1.0);
            let clip = |v: f64, hi: usize| (v.max(0.0) as usize).min(hi);
            (
                clip((ax - margin).floor(), w - 1),
                clip((ay - margin).floor(), h - 1),
                clip((bx + margin).ceil(), w - 1),
                clip((by + margin).ceil(), h - 1),
            )
        }
    };
    let (wi, hi) = (w as i64 - 1, h as i64 - 1);
    let at = |x: i64, y: i64| -> u8 {
        if x < 0 || y < 0 || x > wi || y > hi {
            0
        } else {
            job.prev[y as usize * w + x as usize]
        }
    };
    for y in wy0..=wy1 {
        let frow = job.flow.map(|f| f.row(y));
        for x in wx0..=wx1 {
            let (ox, oy, s) = match (params.motion, frow) {
                (MotionModel::DenseFlow, Some(fr)) => {
                    let [u, v] = fr[x];
                    (x as f64 + u as f64, y as f64 + v as f64, 1.0)
                }
                _ => {
                    let (dx, dy) = (x as f64 - m.c_hat.0, y as f64 - m.c_hat.1);
                    (
                        m.c1.0 + m.m_inv[0][0] * dx + m.m_inv[0][1] * dy,
                        m.c1.1 + m.m_inv[1][0] * dx + m.m_inv[1][1] * dy,
                        m.s,
                    )
                }
            };
            let (xa, xb) = Predictive::tolerance(ox, m.c1.0, s, eps, delta);
            let (ya, yb) = Predictive::tolerance(oy, m.c1.1, s, eps, delta);
            let (cx, cy) = (ox.round() as i64, oy.round() as i64);
            let (mut xi, mut xs) = (xa.floor() as i64, xb.ceil() as i64);
            let (mut yi, mut ys) = (ya.floor() as i64, yb.ceil() as i64);
            xi = xi.min(cx - 1);
            xs = xs.max(cx + 1);
            yi = yi.min(cy - 1);
            ys = ys.max(cy + 1);
            let (xi, xs) = (xi.clamp(0, wi), xs.clamp(0, wi));
            let (yi, ys) = (yi.clamp(0, hi), ys.clamp(0, hi));
            let inside = at(cx, cy) as u32
                + at(xi, yi) as u32
                + at(xs, yi) as u32
                + at(xi, ys) as u32
                + at(xs, ys) as u32;
            let i = y * w + x;
            if inside == 5 {
                out[i] = 1;
                lab[i] = label::CERTAIN_INSIDE;
            } else if inside > 0 {
                if accept(i) {
                    out[i] = 1;
                    lab[i] = label::UNCERTAIN_ACCEPTED;
                } else {
                    lab[i] = label::UNCERTAIN_REJECTED;
                }
            }
        }
    }
    Ok(())
}

impl TrackingDecision for Predictive {
    fn decide(
        &mut self,
        input: &DecisionInput<'_>,
        t: &mut Planes<u8>,
        labels: &mut Planes<u8>,
    ) -> Result<()> {
        let n = check(input, t, labels)?;
        self.filters.resize(n, None);
        let area = input.p.area();
        let dims = input.p.dims();
        let params = self.params;
        let range = match (params.motion, input.flow_back) {
            (MotionModel::DenseFlow, Some(f)) => flow_range(f),
            _ => None,
        };
        let job = |c: usize| ObjectJob {
            c,
            p: input.p,
            prev: input.t_prev.plane(c),
            prev2: input.t_prev2.plane(c),
            flow: input.flow_back,
            flow_range: range,
            dims,
        };
        if params.parallel && n > 1 {
            t.as_mut_slice()
                .par_chunks_exact_mut(area)
                .zip(labels.as_mut_slice().par_chunks_exact_mut(area))
                .zip(self.filters.par_iter_mut())
                .enumerate()
                .try_for_each(|(c, ((o, l), f))| decide_object(&params, &job(c), f, o, l))
        } else {
            let outs = t.as_mut_slice().chunks_exact_mut(area);
            let labs = labels.as_mut_slice().chunks_exact_mut(area);
            for (c, ((o, l), f)) in outs.zip(labs).zip(self.filters.iter_mut()).enumerate() {
                decide_object(&params, &job(c), f, o, l)?;
            }
            Ok(())
        }
    }

    fn needs_flow(&self) -> bool {
        self.params.motion == MotionModel::DenseFlow
    }

    fn reset_object(&mut self, c: usize) {
        if let Some(f) = self.filters.get_mut(c) {
            *f = None;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect_plane(w: usize, h: usize, x0: usize, y0: usize, x1: usize, y1: usize) -> Vec<u8> {
        let mut v = vec![0u8; w * h];
        for y in y0..y1 {
            for x in x0..x1 {
                v[y * w + x] = 1;
            }
        }
        v
    }

    fn planes_of(w: usize, h: usize, planes: &[Vec<u8>]) -> Planes<u8> {
        let mut p = Planes::new(w, h, planes.len()).unwrap();
        for (c, v) in planes.iter().enumerate() {
            p.plane_mut(c).copy_from_slice(v);
        }
        p
    }

    #[test]
    fn eqs_13_to_16_on_known_values() {
        // s = 1, delta = 0: the rectangle is origin +- eps.
        let (a, b) = Predictive::tolerance(10.0, 4.0, 1.0, 1.0, 0.0);
        assert!((a - 9.0).abs() < 1e-12 && (b - 11.0).abs() < 1e-12);
        // s = 2, delta = 0.25, d = s (o - c) = 8: inf = c + 7/2.25, sup = c + 9/1.75.
        let (a, b) = Predictive::tolerance(8.0, 4.0, 2.0, 1.0, 0.25);
        assert!((a - (4.0 + 7.0 / 2.25)).abs() < 1e-12);
        assert!((b - (4.0 + 9.0 / 1.75)).abs() < 1e-12);
        // Left of the centre, d = -8: inf = c - 9/1.75, sup = c - 7/2.25.
        let (a, b) = Predictive::tolerance(0.0, 4.0, 2.0, 1.0, 0.25);
        assert!((a - (4.0 - 9.0 / 1.75)).abs() < 1e-12);
        assert!((b - (4.0 - 7.0 / 2.25)).abs() < 1e-12);
    }

    /// Eqs 9-12 on a known translation plus scale: a square growing by 1.2
    /// per frame in side and moving (+3, +1) per frame. The certain-inside
    /// pixels lie inside the true next square, and cover most of it.
    #[test]
    fn eqs_9_to_12_on_translation_plus_scale() {
        let (w, h) = (120, 90);
        let sq = |cx: f64, cy: f64, half: f64| {
            let mut v = vec![0u8; w * h];
            for y in 0..h {
                for x in 0..w {
                    if (x as f64 - cx).abs() <= half && (y as f64 - cy).abs() <= half {
                        v[y * w + x] = 1;
                    }
                }
            }
            v
        };
        let t2 = planes_of(w, h, &[sq(40.0, 40.0, 10.0)]);
        let t1 = planes_of(w, h, &[sq(43.0, 41.0, 12.0)]);
        let truth = sq(46.0, 42.0, 14.4);
        let mut p = Planes::<f32>::new(w, h, 2).unwrap();
        p.fill(0.0); // nothing is probable: only certain pixels survive
        let mut t = Planes::new(w, h, 1).unwrap();
        let mut l = Planes::new(w, h, 1).unwrap();
        let input = DecisionInput {
            p: &p,
            t_prev: &t1,
            t_prev2: &t2,
            flow_back: None,
        };
        let mut d = Predictive::new(PredictiveParams::default()).unwrap();
        d.decide(&input, &mut t, &mut l).unwrap();
        let got: usize = t.plane(0).iter().map(|&v| v as usize).sum();
        let inside: usize = t
            .plane(0)
            .iter()
            .zip(&truth)
            .filter(|(a, b)| **a == 1 && **b == 1)
            .count();
        let truth_n: usize = truth.iter().map(|&v| v as usize).sum();
        assert_eq!(got, inside, "certain pixels outside the true square");
        // The scale tolerance (delta 0.25) widens the rectangle with the
        // distance from the centre: about half of the square is certain.
        assert!(
            inside as f64 > 0.45 * truth_n as f64,
            "{inside} of {truth_n}"
        );
        let mut exact = Predictive::new(PredictiveParams {
            delta: 0.0,
            ..Default::default()
        })
        .unwrap();
        exact.decide(&input, &mut t, &mut l).unwrap();
        let inside0 = t
            .plane(0)
            .iter()
            .zip(&truth)
            .filter(|(a, b)| **a == 1 && **b == 1)
            .count();
        let got0: usize = t.plane(0).iter().map(|&v| v as usize).sum();
        assert_eq!(got0, inside0);
        assert!(
            inside0 as f64 > 0.8 * truth_n as f64,
            "{inside0} of {truth_n}"
        );
        // With everything probable, the uncertain band is accepted: recall ~1.
        p.plane_mut(0).fill(1.0);
        let input = DecisionInput {
            p: &p,
            t_prev: &t1,
            t_prev2: &t2,
            flow_back: None,
        };
        d.decide(&input, &mut t, &mut l).unwrap();
        let hit = t
            .plane(0)
            .iter()
            .zip(&truth)
            .filter(|(a, b)| **a == 1 && **b == 1)
            .count();
        assert!(hit as f64 > 0.97 * truth_n as f64, "{hit} of {truth_n}");
    }

    #[test]
    fn parallel_equals_sequential_and_models_run() {
        let (w, h) = (60, 40);
        let t2 = planes_of(
            w,
            h,
            &[
                rect_plane(w, h, 5, 5, 15, 20),
                rect_plane(w, h, 30, 10, 40, 18),
            ],
        );
        let t1 = planes_of(
            w,
            h,
            &[
                rect_plane(w, h, 7, 6, 17, 21),
                rect_plane(w, h, 29, 11, 39, 19),
            ],
        );
        let mut p = Planes::<f32>::new(w, h, 3).unwrap();
        for (i, v) in p.as_mut_slice().iter_mut().enumerate() {
            *v = ((i * 7919) % 100) as f32 / 100.0;
        }
        for motion in [
            MotionModel::ConstantRate,
            MotionModel::Similarity,
            MotionModel::Affine,
            MotionModel::Kalman { q: 1.0, r: 1.0 },
        ] {
            let mut outs = vec![];
            for parallel in [false, true] {
                let mut d = Predictive::new(PredictiveParams {
                    motion,
                    parallel,
                    ..Default::default()
                })
                .unwrap();
                let mut t = Planes::new(w, h, 2).unwrap();
                let mut l = Planes::new(w, h, 2).unwrap();
                let input = DecisionInput {
                    p: &p,
                    t_prev: &t1,
                    t_prev2: &t2,
                    flow_back: None,
                };
                d.decide(&input, &mut t, &mut l).unwrap();
                outs.push((t, l));
            }
            assert_eq!(outs[0], outs[1], "{motion:?}");
            assert!(outs[0].0.plane(0).contains(&1));
        }
    }

    #[test]
    fn dense_flow_window_equals_the_whole_image_scan() {
        // Object 0 inside, object 1 touching the left and top edges; a
        // small random flow with outliers: a far pixel whose origin is
        // inside object 0, and a right-edge pixel pointing off the image.
        let (w, h) = (64, 48);
        let t1 = planes_of(
            w,
            h,
            &[
                rect_plane(w, h, 20, 15, 30, 25),
                rect_plane(w, h, 0, 0, 8, 6),
            ],
        );
        let mut p = Planes::<f32>::new(w, h, 3).unwrap();
        for (i, v) in p.as_mut_slice().iter_mut().enumerate() {
            *v = ((i * 7919) % 100) as f32 / 100.0;
        }
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut flow = imaging::Image::<FlowVec>::from_fn(w, h, |_, _| {
            let mut r = || {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                (seed % 600) as f32 / 100.0 - 3.0
            };
            [r(), r()]
        })
        .unwrap();
        flow.set(60, 44, [-35.0, -24.0]); // origin (25, 20): inside object 0
        flow.set(63, 2, [40.0, 0.0]); // origin off the right edge
        let params = PredictiveParams {
            motion: MotionModel::DenseFlow,
            eps: 2.0,
            delta: 0.0,
            ..Default::default()
        };
        let range = flow_range(flow.as_ref());
        assert_eq!(range.map(|r| (r[0], r[1])), Some((-35.0, 40.0)));
        for c in 0..2 {
            let mut outs = vec![];
            for flow_range in [range, None] {
                let job = ObjectJob {
                    c,
                    p: &p,
                    prev: t1.plane(c),
                    prev2: t1.plane(c),
                    flow: Some(flow.as_ref()),
                    flow_range,
                    dims: (w, h),
                };
                let (mut o, mut l) = (vec![0u8; w * h], vec![0u8; w * h]);
                decide_object(&params, &job, &mut None, &mut o, &mut l).unwrap();
                outs.push((o, l));
            }
            assert_eq!(outs[0], outs[1], "object {c}");
            assert!(outs[0].0.contains(&1), "object {c}");
            if c == 0 {
                // The far pixel sees object 0 (only the widened window
                // reaches it).
                let (o, l) = &outs[0];
                assert_eq!((o[44 * w + 60], l[44 * w + 60]), (1, label::CERTAIN_INSIDE));
            }
        }
    }

    #[test]
    fn bad_parameters_are_typed_errors() {
        let e = Predictive::new(PredictiveParams {
            delta: 1.5,
            ..Default::default()
        })
        .unwrap_err();
        assert!(matches!(
            e,
            crate::RecognizeTrackError::InvalidParameter { .. }
        ));
        let e = Predictive::new(PredictiveParams {
            accept: Acceptance::Theta(2.0),
            ..Default::default()
        })
        .unwrap_err();
        assert!(matches!(
            e,
            crate::RecognizeTrackError::InvalidParameter { .. }
        ));
    }
}
