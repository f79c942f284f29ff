//! Presence control per object (thesis 5.2, future work): visible,
//! occluded or exited; last position and size; frames unseen; and
//! re-acquisition from static recognition when the object returns (or,
//! for an object not yet seen, when it enters).

use crate::error::{Result, param};
use crate::planes::{Planes, plane_stats};
use imaging::Image;
use imaging::components::{BlobStats, ComponentsScratch, Connectivity, connected_components_into};

/// Where an object is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PresenceState {
    /// Tracked in this frame.
    Visible,
    /// Lost away from the image border: hidden behind something.
    Occluded,
    /// Lost at the image border: left the view.
    Exited,
    /// Never seen yet (no pixel in the initial mask; waiting to enter).
    NotYetSeen,
}

/// One object's presence record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectPresence {
    /// State in the last frame.
    pub state: PresenceState,
    /// Last mass centre seen.
    pub last_centre: (f64, f64),
    /// Reference area (a running mean of the visible areas).
    pub ref_area: f64,
    /// Frames since last seen.
    pub frames_unseen: usize,
}

/// Settings of [`PresenceControl`].
///
/// Defaults: an object whose area drops under 0.15 of its reference area
/// is lost; it is re-acquired by a component of its static class of at
/// least 0.3 of the reference area whose centre is within `40 + 8 *
/// frames_unseen` px of where it was lost (anywhere for an exited or
/// never-seen object); boxes within 3 px of the border count as at the
/// border; never-seen objects need `min_area` px (default 100); an object
/// whose tracked pixels have a mean static probability under 0.2 is lost
/// too.
///
/// # Example
/// ```
/// use recognize_track::PresenceParams;
/// assert_eq!(PresenceParams::default().lost_fraction, 0.15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PresenceParams {
    /// Lost when the area falls under this fraction of the reference.
    pub lost_fraction: f64,
    /// A returning component needs this fraction of the reference area.
    pub reacquire_fraction: f64,
    /// Search radius at loss, pixels.
    pub radius: f64,
    /// Growth of the search radius per unseen frame, pixels.
    pub radius_growth: f64,
    /// Border band, pixels.
    pub border: usize,
    /// Minimum area of an entering (never seen) object.
    pub min_area: usize,
    /// Static probability a re-acquired pixel needs (and must be the winner).
    pub min_probability: f32,
    /// Lost also when the mean static probability `Q_c` over the tracked
    /// pixels falls under this (the certain-inside pixels of the decision
    /// persist without any evidence; this is the evidence check).
    pub min_support: f32,
    /// Measure that support by the object-versus-background evidence
    /// `1 - Q_bg` instead of the object's own class `Q_c`: for objects that
    /// look alike (a shoal of fish) the recogniser cannot tell which object
    /// a pixel is, and its own-class probability is low on a track that is
    /// right; it can still tell object from background. Off by default
    /// (the own class, as before).
    pub support_any_object: bool,
}

impl Default for PresenceParams {
    fn default() -> Self {
        PresenceParams {
            lost_fraction: 0.15,
            reacquire_fraction: 0.3,
            radius: 40.0,
            radius_growth: 8.0,
            border: 3,
            min_area: 100,
            min_probability: 0.5,
            min_support: 0.2,
            support_any_object: false,
        }
    }
}

/// Presence control over `N` objects; see [`PresenceParams`].
#[derive(Debug)]
pub struct PresenceControl {
    params: PresenceParams,
    objects: Vec<ObjectPresence>,
    mask: Image<u8>,
    labels: Image<u32>,
    scratch: ComponentsScratch,
    stats: Vec<BlobStats>,
}

impl PresenceControl {
    /// Presence records for the objects of the initial tracking images `t0`.
    ///
    /// # Errors
    /// [`crate::RecognizeTrackError::InvalidParameter`] for fractions
    /// outside `(0, 1]` or a negative radius.
    pub fn new(params: PresenceParams, t0: &Planes<u8>) -> Result<Self> {
        let ok = |f: f64| f > 0.0 && f <= 1.0;
        if !ok(params.lost_fraction)
            || !ok(params.reacquire_fraction)
            || params.radius.is_nan()
            || params.radius < 0.0
        {
            return Err(param("presence", "fractions in (0, 1], radius >= 0"));
        }
        let (w, h) = t0.dims();
        let objects = (0..t0.count())
            .map(|c| match plane_stats(t0.plane(c), w) {
                Some(s) => ObjectPresence {
                    state: PresenceState::Visible,
                    last_centre: (s.cx, s.cy),
                    ref_area: s.area,
                    frames_unseen: 0,
                },
                None => ObjectPresence {
                    state: PresenceState::NotYetSeen,
                    last_centre: (w as f64 / 2.0, h as f64 / 2.0),
                    ref_area: params.min_area as f64,
                    frames_unseen: 0,
                },
            })
            .collect();
        Ok(PresenceControl {
            params,
            objects,
            mask: Image::new(w, h)?,
            labels: Image::new(w, h)?,
            scratch: ComponentsScratch::new(),
            stats: Vec::new(),
        })
    }

    /// The records, by object.
    pub fn objects(&self) -> &[ObjectPresence] {
        &self.objects
    }

    /// Updates the records from this frame's tracking images `t` and, for
    /// lost objects, re-acquires them from the static recognition `q`
    /// (writing the component into `t`). Returns a bit set (per object,
    /// up to 64) of the objects re-acquired this frame, whose motion state
    /// the decision should forget.
    ///
    /// # Errors
    /// Kernel errors (none for planes of one size).
    pub fn update(&mut self, q: &Planes<f32>, t: &mut Planes<u8>) -> Result<u64> {
        let (w, h) = t.dims();
        let n = t.count();
        let p = self.params;
        let mut reacquired = 0u64;
        for c in 0..n {
            let o = &mut self.objects[c];
            let s = plane_stats(t.plane(c), w);
            if o.state == PresenceState::Visible {
                let area = q.area();
                let (mut sum, mut cnt) = (0f32, 0u32);
                let (k, any) = if p.support_any_object {
                    (q.count() - 1, true)
                } else {
                    (c, false)
                };
                for (&tv, &qv) in t
                    .plane(c)
                    .iter()
                    .zip(&q.as_slice()[k * area..(k + 1) * area])
                {
                    if tv != 0 {
                        sum += if any { 1.0 - qv } else { qv };
                        cnt += 1;
                    }
                }
                let supported = cnt > 0 && sum / cnt as f32 >= p.min_support;
                match s {
                    Some(s) if supported && s.area >= p.lost_fraction * o.ref_area => {
                        o.last_centre = (s.cx, s.cy);
                        o.ref_area = 0.8 * o.ref_area + 0.2 * s.area;
                        o.frames_unseen = 0;
                        continue;
                    }
                    _ => {
                        let near = |v: usize, hi: usize| v <= p.border || v + p.border + 1 >= hi;
                        let lc = o.last_centre;
                        let border_lost = match s {
                            Some(s) => {
                                let (x0, y0, x1, y1) = s.bbox;
                                near(x0, w) || near(x1, w) || near(y0, h) || near(y1, h)
                            }
                            None => {
                                let (fx, fy) = (lc.0 / w as f64, lc.1 / h as f64);
                                !(0.1..=0.9).contains(&fx) || !(0.1..=0.9).contains(&fy)
                            }
                        };
                        o.state = if border_lost {
                            PresenceState::Exited
                        } else {
                            PresenceState::Occluded
                        };
                        o.frames_unseen = 0;
                        t.plane_mut(c).fill(0);
                    }
                }
            }
            // Lost: try to re-acquire from the static winner mask.
            o.frames_unseen += 1;
            let area = q.area();
            let qs = q.as_slice();
            let classes = q.count();
            let ts = t.as_slice();
            for (i, m) in self.mask.as_mut_slice().iter_mut().enumerate() {
                let v = qs[c * area + i];
                let mut win = v >= p.min_probability;
                if win {
                    for k in 0..classes {
                        if k != c && qs[k * area + i] > v {
                            win = false;
                            break;
                        }
                    }
                }
                // Not on pixels another object holds.
                if win {
                    for k in 0..n {
                        if k != c && ts[k * area + i] != 0 {
                            win = false;
                            break;
                        }
                    }
                }
                *m = u8::from(win);
            }
            connected_components_into(
                self.mask.as_ref(),
                self.labels.as_mut(),
                Connectivity::Eight,
                &mut self.scratch,
                &mut self.stats,
            )?;
            let o = &mut self.objects[c];
            let need = match o.state {
                PresenceState::NotYetSeen => p.min_area as f64,
                _ => p.reacquire_fraction * o.ref_area,
            };
            let radius = p.radius + p.radius_growth * o.frames_unseen as f64;
            let mut best: Option<(usize, usize)> = None;
            for (l, b) in self.stats.iter().enumerate() {
                if (b.area as f64) < need {
                    continue;
                }
                if o.state == PresenceState::Occluded {
                    let d = ((b.centroid_x - o.last_centre.0).powi(2)
                        + (b.centroid_y - o.last_centre.1).powi(2))
                    .sqrt();
                    if d > radius {
                        continue;
                    }
                }
                if best.is_none_or(|(_, a)| b.area > a) {
                    best = Some((l + 1, b.area));
                }
            }
            if let Some((l, _)) = best {
                let b = self.stats[l - 1];
                let plane = t.plane_mut(c);
                for (o, &lab) in plane.iter_mut().zip(self.labels.as_slice()) {
                    *o = u8::from(lab as usize == l);
                }
                let o = &mut self.objects[c];
                if o.state == PresenceState::NotYetSeen {
                    o.ref_area = b.area as f64;
                }
                o.state = PresenceState::Visible;
                o.last_centre = (b.centroid_x, b.centroid_y);
                o.frames_unseen = 0;
                if c < 64 {
                    reacquired |= 1 << c;
                }
            }
        }
        Ok(reacquired)
    }
}
