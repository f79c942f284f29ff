//! Object outlines in the object's own (material) frame, centred on its origin.

use super::rng::SplitMix64;
use crate::{Result, SynthError};
use std::f64::consts::{PI, TAU};

/// One term `amplitude * cos(order * phi + phase)` of a radial outline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    /// Angular frequency (1..=16), distinct among the terms of one shape.
    pub order: u32,
    /// Relative amplitude (the sum of |amplitudes| must stay below 1).
    pub amplitude: f64,
    /// Phase (radians).
    pub phase: f64,
}

/// A closed outline, in material units (pixels at unit scale), centred on the
/// object's origin. The object covers the points where [`Shape::contains`] holds.
///
/// # Example
/// ```
/// use synth::Shape;
/// let s = Shape::rectangle(4.0, 2.0);
/// assert!(s.contains(1.9, 0.9) && !s.contains(2.1, 0.0));
/// assert_eq!(s.area(), 8.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Shape {
    /// Axis-aligned ellipse with semi-axes `rx`, `ry`.
    Ellipse {
        /// Semi-axis along x.
        rx: f64,
        /// Semi-axis along y.
        ry: f64,
    },
    /// Axis-aligned rectangle of size `w x h`, centred.
    Rectangle {
        /// Width.
        w: f64,
        /// Height.
        h: f64,
    },
    /// Simple polygon (even-odd rule), vertices in order.
    Polygon(Vec<[f64; 2]>),
    /// Star-shaped outline `r(phi) = radius * (1 + sum_k a_k cos(k phi + p_k))`
    /// (stars and blobs).
    Radial {
        /// Mean radius.
        radius: f64,
        /// The harmonic terms.
        harmonics: Vec<Harmonic>,
    },
}

impl Shape {
    /// A circle of radius `r`.
    pub fn circle(r: f64) -> Self {
        Shape::Ellipse { rx: r, ry: r }
    }
    /// An ellipse with semi-axes `rx`, `ry`.
    pub fn ellipse(rx: f64, ry: f64) -> Self {
        Shape::Ellipse { rx, ry }
    }
    /// A `w x h` rectangle.
    pub fn rectangle(w: f64, h: f64) -> Self {
        Shape::Rectangle { w, h }
    }
    /// A polygon from its vertices.
    pub fn polygon(vertices: Vec<[f64; 2]>) -> Self {
        Shape::Polygon(vertices)
    }
    /// A smooth star with `points` arms: `r = radius (1 + depth cos(points phi))`.
    pub fn star(radius: f64, points: u32, depth: f64) -> Self {
        Shape::Radial {
            radius,
            harmonics: vec![Harmonic {
                order: points,
                amplitude: depth,
                phase: -PI / 2.0 * points as f64,
            }],
        }
    }
    /// A random-looking blob: harmonics 2, 3 and 5 with amplitudes and phases drawn from `seed`.
    pub fn blob(radius: f64, seed: u64) -> Self {
        let mut g = SplitMix64::new(seed);
        let harmonics = [2u32, 3, 5]
            .iter()
            .map(|&order| Harmonic {
                order,
                amplitude: g.uniform(0.05, 0.14),
                phase: g.uniform(0.0, TAU),
            })
            .collect();
        Shape::Radial { radius, harmonics }
    }

    /// Whether material point `(x, y)` is inside.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        match self {
            Shape::Ellipse { rx, ry } => {
                let (u, v) = (x / rx, y / ry);
                u * u + v * v <= 1.0
            }
            Shape::Rectangle { w, h } => x.abs() <= 0.5 * w && y.abs() <= 0.5 * h,
            Shape::Polygon(pts) => polygon_contains(pts, x, y),
            Shape::Radial { radius, harmonics } => {
                let r2 = x * x + y * y;
                if r2 == 0.0 {
                    return true;
                }
                let rmax =
                    radius * (1.0 + harmonics.iter().map(|h| h.amplitude.abs()).sum::<f64>());
                if r2 > rmax * rmax {
                    return false;
                }
                let r = r2.sqrt();
                radial_radius(*radius, harmonics, x / r, y / r) >= r
            }
        }
    }

    /// Exact area in material units squared. For a radial outline,
    /// `1/2 int r^2 dphi = pi R^2 (1 + 1/2 sum a_k^2)` (the cross terms of
    /// distinct orders integrate to zero).
    pub fn area(&self) -> f64 {
        match self {
            Shape::Ellipse { rx, ry } => PI * rx * ry,
            Shape::Rectangle { w, h } => w * h,
            Shape::Polygon(p) => {
                let n = p.len();
                let s: f64 = (0..n)
                    .map(|i| {
                        let (a, b) = (p[i], p[(i + 1) % n]);
                        a[0] * b[1] - b[0] * a[1]
                    })
                    .sum();
                0.5 * s.abs()
            }
            Shape::Radial { radius, harmonics } => {
                let q: f64 = harmonics.iter().map(|h| h.amplitude * h.amplitude).sum();
                PI * radius * radius * (1.0 + 0.5 * q)
            }
        }
    }

    /// About `n` points along the outline (vertices included for polygons),
    /// used to bound the object after transformation.
    pub fn boundary(&self, n: usize) -> Vec<[f64; 2]> {
        let n = n.max(8);
        match self {
            Shape::Ellipse { rx, ry } => (0..n)
                .map(|i| {
                    let a = TAU * i as f64 / n as f64;
                    [rx * a.cos(), ry * a.sin()]
                })
                .collect(),
            Shape::Rectangle { w, h } => {
                let (x, y) = (0.5 * w, 0.5 * h);
                densify(&[[-x, -y], [x, -y], [x, y], [-x, y]], n)
            }
            Shape::Polygon(p) => densify(p, n),
            Shape::Radial { radius, harmonics } => (0..n)
                .map(|i| {
                    let a = TAU * i as f64 / n as f64;
                    let (c, s) = (a.cos(), a.sin());
                    let r = radial_radius(*radius, harmonics, c, s);
                    [r * c, r * s]
                })
                .collect(),
        }
    }

    /// Checks the parameters.
    pub(crate) fn validate(&self) -> Result<()> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        let ok = match self {
            Shape::Ellipse { rx, ry } => pos(*rx) && pos(*ry),
            Shape::Rectangle { w, h } => pos(*w) && pos(*h),
            Shape::Polygon(p) => {
                p.len() >= 3
                    && p.iter().all(|v| v.iter().all(|c| c.is_finite()))
                    && self.area() > 0.0
            }
            Shape::Radial { radius, harmonics } => {
                let mut orders: Vec<u32> = harmonics.iter().map(|h| h.order).collect();
                orders.sort_unstable();
                orders.dedup();
                pos(*radius)
                    && orders.len() == harmonics.len()
                    && harmonics
                        .iter()
                        .all(|h| (1..=16).contains(&h.order) && h.phase.is_finite())
                    && harmonics.iter().map(|h| h.amplitude.abs()).sum::<f64>() < 1.0
            }
        };
        if ok {
            Ok(())
        } else {
            Err(SynthError::param(
                "shape",
                "sizes must be finite and > 0; polygons need 3+ vertices and non-zero area; radial harmonics need distinct orders 1..=16 with sum |amplitude| < 1",
            ))
        }
    }
}

/// A shape with its trigonometric constants precomputed for fast inside tests.
#[derive(Debug, Clone)]
pub(crate) enum PreparedShape {
    Ellipse {
        irx: f64,
        iry: f64,
    },
    Rectangle {
        hw: f64,
        hh: f64,
    },
    Polygon(Vec<[f64; 2]>),
    /// Radius, max radius squared, terms `(order, a cos p, a sin p)`.
    Radial {
        radius: f64,
        rmax2: f64,
        terms: Vec<(u32, f64, f64)>,
        /// Bound `R sum |a_k| k` on `|dr/dphi|`.
        slope: f64,
    },
}

impl PreparedShape {
    pub(crate) fn new(s: &Shape) -> Self {
        match s {
            Shape::Ellipse { rx, ry } => PreparedShape::Ellipse {
                irx: 1.0 / rx,
                iry: 1.0 / ry,
            },
            Shape::Rectangle { w, h } => PreparedShape::Rectangle {
                hw: 0.5 * w,
                hh: 0.5 * h,
            },
            Shape::Polygon(p) => PreparedShape::Polygon(p.clone()),
            Shape::Radial { radius, harmonics } => {
                let rmax =
                    radius * (1.0 + harmonics.iter().map(|h| h.amplitude.abs()).sum::<f64>());
                PreparedShape::Radial {
                    radius: *radius,
                    rmax2: rmax * rmax,
                    terms: harmonics
                        .iter()
                        .map(|h| {
                            (
                                h.order,
                                h.amplitude * h.phase.cos(),
                                h.amplitude * h.phase.sin(),
                            )
                        })
                        .collect(),
                    slope: radius
                        * harmonics
                            .iter()
                            .map(|h| h.amplitude.abs() * h.order as f64)
                            .sum::<f64>(),
                }
            }
        }
    }

    /// Whether every point within distance `d` of `(x, y)` is inside
    /// (`Some(true)`), every one outside (`Some(false)`), or either (`None`).
    /// Conservative: `Some` is only returned when it is certain.
    #[inline]
    pub(crate) fn classify_disc(&self, x: f64, y: f64, d: f64) -> Option<bool> {
        let (ax, ay) = (x.abs(), y.abs());
        match self {
            PreparedShape::Ellipse { irx, iry } => {
                // Monotone in |x| and |y| per quadrant: test the far and near corners of the box around the disc.
                let (fx, fy) = ((ax + d) * irx, (ay + d) * iry);
                if fx * fx + fy * fy < 1.0 {
                    return Some(true);
                }
                let (nx, ny) = ((ax - d).max(0.0) * irx, (ay - d).max(0.0) * iry);
                (nx * nx + ny * ny > 1.0).then_some(false)
            }
            PreparedShape::Rectangle { hw, hh } => {
                if ax + d < *hw && ay + d < *hh {
                    Some(true)
                } else if ax - d > *hw || ay - d > *hh {
                    Some(false)
                } else {
                    None
                }
            }
            PreparedShape::Radial {
                radius,
                terms,
                slope,
                ..
            } if x * x + y * y > d * d => {
                // Points of the disc lie within angle asin(d/r) <= (pi/2)(d/r)
                // of the centre's direction, where the outline radius differs
                // from r(phi) by at most slope * angle.
                let r = (x * x + y * y).sqrt();
                let rphi = radial_at(*radius, terms, x / r, y / r);
                let spread = slope * std::f64::consts::FRAC_PI_2 * d / r;
                if r + d < rphi - spread {
                    Some(true)
                } else if r - d > rphi + spread {
                    Some(false)
                } else {
                    None
                }
            }
            PreparedShape::Polygon(_) | PreparedShape::Radial { .. } => {
                let (rin, rout) = self.radii();
                let r = (x * x + y * y).sqrt();
                if r + d < rin {
                    Some(true)
                } else if r - d > rout {
                    Some(false)
                } else {
                    None
                }
            }
        }
    }

    /// Radii of a centred disc inside the shape and one containing it.
    fn radii(&self) -> (f64, f64) {
        match self {
            PreparedShape::Radial { radius, rmax2, .. } => {
                let rmax = rmax2.sqrt();
                (2.0 * radius - rmax, rmax)
            }
            PreparedShape::Polygon(p) => {
                let rout = p.iter().map(|v| v[0].hypot(v[1])).fold(0.0, f64::max);
                let rin = if polygon_contains(p, 0.0, 0.0) {
                    (0..p.len())
                        .map(|i| segment_distance(p[i], p[(i + 1) % p.len()]))
                        .fold(f64::MAX, f64::min)
                } else {
                    0.0
                };
                (rin, rout)
            }
            _ => (0.0, f64::MAX),
        }
    }

    /// Same as [`Shape::contains`] (the inside test of the renderer).
    #[inline]
    pub(crate) fn contains(&self, x: f64, y: f64) -> bool {
        match self {
            PreparedShape::Ellipse { irx, iry } => {
                let (u, v) = (x * irx, y * iry);
                u * u + v * v <= 1.0
            }
            PreparedShape::Rectangle { hw, hh } => x.abs() <= *hw && y.abs() <= *hh,
            PreparedShape::Polygon(p) => polygon_contains(p, x, y),
            PreparedShape::Radial {
                radius,
                rmax2,
                terms,
                ..
            } => {
                let r2 = x * x + y * y;
                if r2 == 0.0 {
                    return true;
                }
                if r2 > *rmax2 {
                    return false;
                }
                let r = r2.sqrt();
                radial_at(*radius, terms, x / r, y / r) >= r
            }
        }
    }
}

/// Outline radius in direction `(c, s)` from precomputed terms `(k, a cos p, a sin p)`.
#[inline]
fn radial_at(radius: f64, terms: &[(u32, f64, f64)], c: f64, s: f64) -> f64 {
    let mut f = 1.0;
    for &(order, ac, as_) in terms {
        let (mut re, mut im) = (1.0, 0.0);
        for _ in 0..order {
            (re, im) = (re * c - im * s, re * s + im * c);
        }
        f += re * ac - im * as_;
    }
    radius * f
}

/// `R (1 + sum a_k cos(k phi + p_k))` for the direction `(c, s) = (cos phi, sin phi)`,
/// using `e^{ik phi} = (c + i s)^k` (no trigonometry per call).
fn radial_radius(radius: f64, harmonics: &[Harmonic], c: f64, s: f64) -> f64 {
    let mut r = 1.0;
    for h in harmonics {
        // (c + i s)^order by repeated multiplication (orders are <= 16).
        let (mut re, mut im) = (1.0, 0.0);
        for _ in 0..h.order {
            (re, im) = (re * c - im * s, re * s + im * c);
        }
        let (pc, ps) = (h.phase.cos(), h.phase.sin());
        r += h.amplitude * (re * pc - im * ps);
    }
    radius * r
}

/// Distance from the origin to the segment `a b`.
fn segment_distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (-(a[0] * dx + a[1] * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a[0] + t * dx).hypot(a[1] + t * dy)
}

fn polygon_contains(p: &[[f64; 2]], x: f64, y: f64) -> bool {
    let mut inside = false;
    let mut j = p.len() - 1;
    for i in 0..p.len() {
        let (a, b) = (p[i], p[j]);
        if (a[1] > y) != (b[1] > y) && x < (b[0] - a[0]) * (y - a[1]) / (b[1] - a[1]) + a[0] {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// The polygon's vertices plus evenly spaced points along its edges.
fn densify(p: &[[f64; 2]], n: usize) -> Vec<[f64; 2]> {
    let per = n.div_ceil(p.len()).max(1);
    let mut out = Vec::with_capacity(per * p.len());
    for i in 0..p.len() {
        let (a, b) = (p[i], p[(i + 1) % p.len()]);
        for k in 0..per {
            let t = k as f64 / per as f64;
            out.push([a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Area by counting a fine grid of points inside the shape.
    fn grid_area(s: &Shape, half: f64) -> f64 {
        let n = 800;
        let step = 2.0 * half / n as f64;
        let mut count = 0usize;
        for i in 0..n {
            for j in 0..n {
                let x = -half + (i as f64 + 0.5) * step;
                let y = -half + (j as f64 + 0.5) * step;
                count += s.contains(x, y) as usize;
            }
        }
        count as f64 * step * step
    }

    /// One shape of each kind, about 10 px across.
    fn one_of_each() -> [Shape; 5] {
        [
            Shape::ellipse(9.0, 5.0),
            Shape::rectangle(12.0, 7.0),
            Shape::polygon(vec![[0.0, -9.0], [8.0, 6.0], [-8.0, 6.0]]),
            Shape::star(7.0, 5, 0.3),
            Shape::blob(8.0, 42),
        ]
    }

    #[test]
    fn analytic_areas_match_point_counts() {
        let shapes = one_of_each();
        for s in &shapes {
            s.validate().unwrap();
            let p = PreparedShape::new(s);
            for i in 0..500 {
                let (x, y) = (i as f64 * 0.047 - 11.0, (i * 7 % 23) as f64 - 11.0);
                assert_eq!(p.contains(x, y), s.contains(x, y), "{s:?} at {x},{y}");
            }
            let g = grid_area(s, 12.0);
            assert!(
                (g - s.area()).abs() < 0.01 * s.area(),
                "{s:?}: {g} vs {}",
                s.area()
            );
        }
    }

    #[test]
    fn boundary_points_lie_on_the_outline() {
        for s in [
            Shape::ellipse(9.0, 5.0),
            Shape::star(7.0, 5, 0.3),
            Shape::rectangle(4.0, 6.0),
        ] {
            for p in s.boundary(64) {
                // Just inside and just outside along the ray from the centre.
                let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
                let (u, v) = (p[0] / r, p[1] / r);
                assert!(s.contains(p[0] - 1e-6 * u, p[1] - 1e-6 * v), "{s:?} {p:?}");
                assert!(!s.contains(p[0] + 1e-6 * u, p[1] + 1e-6 * v), "{s:?} {p:?}");
            }
        }
    }

    #[test]
    fn disc_classification_is_conservative() {
        let shapes = one_of_each();
        for s in &shapes {
            let p = PreparedShape::new(s);
            let mut certain = 0;
            for i in 0..4000 {
                let (x, y) = ((i % 80) as f64 * 0.3 - 12.0, (i / 80) as f64 * 0.5 - 12.0);
                let d = 0.3 + (i % 7) as f64 * 0.1;
                if let Some(inside) = p.classify_disc(x, y, d) {
                    certain += 1;
                    for k in 0..32 {
                        let a = k as f64 * std::f64::consts::TAU / 32.0;
                        for r in [0.0, 0.5 * d, d] {
                            assert_eq!(
                                s.contains(x + r * a.cos(), y + r * a.sin()),
                                inside,
                                "{s:?} at {x},{y} d {d}"
                            );
                        }
                    }
                }
            }
            assert!(certain > 1500, "{s:?}: only {certain} certain");
        }
    }

    #[test]
    fn invalid_shapes_are_rejected() {
        let rejected = |s: Shape| {
            matches!(
                s.validate(),
                Err(SynthError::InvalidParameter { name: "shape", .. })
            )
        };
        // Zero radius; star harmonics summing to |a| >= 1; two vertices.
        assert!(rejected(Shape::circle(0.0)));
        assert!(rejected(Shape::star(5.0, 4, 1.2)));
        assert!(rejected(Shape::polygon(vec![[0.0, 0.0], [1.0, 1.0]])));
        assert!(!rejected(Shape::circle(1.0)));
    }
}
