//! Rendering frames and their exact ground truth.
//!
//! Each pixel is the scene evaluated at image points: image point -> world
//! (inverse camera) -> material frame of the front-most object containing it
//! (inverse pose, inverse deformation) -> texture. Conventions:
//!
//! - Pixel centres are at integer coordinates; pixel `(x, y)` covers
//!   `[x - 1/2, x + 1/2] x [y - 1/2, y + 1/2]`.
//! - A pixel whose `s x s` subsamples (regular grid, `s` = supersampling)
//!   and centre all see the same surface takes the colour at its centre (the
//!   interior is point sampled, so textures are exactly the continuous
//!   function at pixel centres); otherwise it is the mean colour of the
//!   subsamples (anti-aliased edges).
//! - `ids` is the owner of the pixel centre: the surface whose colour and
//!   flow that pixel reports. Coverage areas are subsample counts / `s^2`.
//! - Boxes are in the cell convention of [`BoxF`]: pixel `x` spans `[x, x+1)`,
//!   so a visible box is `(min col, min row, cols, rows)` of the id mask and
//!   the full box is the continuous extent shifted by `+1/2`.

use super::motion::{Similarity, apply_coeffs, invert_coeffs};
use super::rng::{gaussian_from_hash, splitmix64};
use super::scene::Scene;
use super::shape::PreparedShape;
use super::texture::NoiseCache;
use super::{FlowTruth, Frame, ObjectTruth};
use crate::{Result, SynthError};
use imaging::{BoxF, FlowVec, Image, ImageMut, Point2, Rgb8};
use rayon::prelude::*;

/// Key of a sample: owner id (0 = background) in the low byte, `SHADOW` when
/// a background sample lies in a shadow.
const SHADOW: u32 = 0x100;
/// Safety margin (pixels) around the sampled bounds of an object.
const MARGIN: f64 = 1.0;

#[derive(Debug, Clone)]
struct ObjState {
    /// Image point -> deformed material point.
    img_to_def: Similarity,
    /// Deformed material point -> image point.
    def_to_img: Similarity,
    deform: Option<[f64; 3]>,
    /// Conservative image bounds `[x0, y0, x1, y1]` (pixel-centre coordinates).
    bounds: [f64; 4],
    full_box: BoxF,
    full_area: f64,
    position: [f64; 2],
    /// Radius, in deformed-material units, of a disc around the material
    /// point of a pixel centre that holds the material points of the whole
    /// pixel square: half the pixel diagonal over the scale, times the
    /// Lipschitz bound `(1 + |a| k)(1 + |b| k)` of the inverse deformation,
    /// plus a relative safety factor.
    margin: f64,
    /// Shadow: image point -> deformed material point of the shifted outline, bounds, darkness.
    shadow: Option<(Similarity, [f64; 4], f32)>,
}

#[derive(Debug, Clone)]
struct FrameState {
    img_to_world: Similarity,
    world_to_img: Similarity,
    objs: Vec<ObjState>,
}

#[derive(Debug, Clone, Copy)]
struct Sample {
    key: u32,
    /// Material point of the owner, or world point for the background.
    m: [f64; 2],
    darkness: f32,
}

/// Bounds `[x0, y0, x1, y1]` of points.
fn bounds_of(pts: impl Iterator<Item = [f64; 2]>) -> [f64; 4] {
    let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
    for p in pts {
        b = [
            b[0].min(p[0]),
            b[1].min(p[1]),
            b[2].max(p[0]),
            b[3].max(p[1]),
        ];
    }
    b
}

#[inline]
fn overlaps(b: &[f64; 4], x: f64, y: f64) -> bool {
    b[0] <= x + 0.5 && b[2] >= x - 0.5 && b[1] <= y + 0.5 && b[3] >= y - 0.5
}

/// The scene and the rendering mode.
#[derive(Debug)]
struct Prepared<'a> {
    scene: &'a Scene,
    /// Plain path: every candidate pixel fully supersampled, textures without cache.
    reference: bool,
    /// Inside tests of the objects (from the scene).
    shapes: &'a [PreparedShape],
}

impl<'a> Prepared<'a> {
    fn new(scene: &'a Scene, reference: bool) -> Self {
        Prepared {
            scene,
            reference,
            shapes: &scene.prepared,
        }
    }

    fn state(&self, t: f64) -> FrameState {
        let s = self.scene;
        let cam = s.camera_at(t);
        let zoom = cam.scale();
        let objs = s
            .objects
            .iter()
            .zip(&s.boundaries)
            .map(|(o, boundary)| {
                let pose = o.motion.pose_at(t);
                let def_to_img = cam.then_after(&pose);
                let deform = o.deform.map(|d| d.coefficients(t));
                let deformed: Vec<[f64; 2]> = boundary
                    .iter()
                    .map(|&m| match deform {
                        Some(c) => apply_coeffs(c, m),
                        None => m,
                    })
                    .collect();
                let b = bounds_of(deformed.iter().map(|&q| def_to_img.apply(q)));
                let expand =
                    |b: [f64; 4]| [b[0] - MARGIN, b[1] - MARGIN, b[2] + MARGIN, b[3] + MARGIN];
                let shadow = o.shadow.map(|sh| {
                    let shift = Similarity {
                        tx: sh.offset[0],
                        ty: sh.offset[1],
                        ..Similarity::IDENTITY
                    };
                    let fwd = cam.then_after(&shift.then_after(&pose));
                    let sb = bounds_of(deformed.iter().map(|&q| fwd.apply(q)));
                    (fwd.inverse(), expand(sb), sh.darkness)
                });
                let scale = pose.scale() * zoom;
                let lipschitz = deform.map_or(1.0, |c| {
                    (1.0 + (c[0] * c[2]).abs()) * (1.0 + (c[1] * c[2]).abs())
                });
                let margin =
                    std::f64::consts::FRAC_1_SQRT_2 / scale * lipschitz * (1.0 + 1e-6) + 1e-9;
                ObjState {
                    img_to_def: def_to_img.inverse(),
                    def_to_img,
                    deform,
                    bounds: expand(b),
                    full_box: BoxF::new(
                        (b[0] + 0.5) as f32,
                        (b[1] + 0.5) as f32,
                        (b[2] - b[0]) as f32,
                        (b[3] - b[1]) as f32,
                    ),
                    full_area: o.shape.area() * scale * scale,
                    position: cam.apply(o.motion.position_at(t)),
                    margin,
                    shadow,
                }
            })
            .collect();
        FrameState {
            img_to_world: cam.inverse(),
            world_to_img: cam,
            objs,
        }
    }

    /// Material point of object `i` seen at image point `p`, if inside.
    #[inline]
    fn hit(&self, st: &FrameState, i: usize, p: [f64; 2]) -> Option<[f64; 2]> {
        let o = &st.objs[i];
        let q = o.img_to_def.apply(p);
        let m = match o.deform {
            Some(c) => invert_coeffs(c, q),
            None => q,
        };
        self.shapes[i].contains(m[0], m[1]).then_some(m)
    }

    /// The surface seen at image point `p`; `cands` are candidate object
    /// indices back to front, `shadows` candidate shadow casters. When
    /// `counts` is given, adds this sample to the visible (first half) and
    /// in-view (second half) coverage counts.
    #[inline]
    fn classify(
        &self,
        st: &FrameState,
        cands: &[u8],
        shadows: &[u8],
        p: [f64; 2],
        mut counts: Option<&mut [u32]>,
    ) -> Sample {
        let n = st.objs.len();
        let mut owner: Option<Sample> = None;
        for &i in cands.iter().rev() {
            let i = i as usize;
            if let Some(m) = self.hit(st, i, p) {
                match counts.as_deref_mut() {
                    Some(c) => {
                        c[n + i] += 1;
                        if owner.is_none() {
                            c[i] += 1;
                        }
                    }
                    None if owner.is_none() => {
                        return Sample {
                            key: i as u32 + 1,
                            m,
                            darkness: 1.0,
                        };
                    }
                    None => {}
                }
                if owner.is_none() {
                    owner = Some(Sample {
                        key: i as u32 + 1,
                        m,
                        darkness: 1.0,
                    });
                }
            }
        }
        if let Some(s) = owner {
            return s;
        }
        let w = st.img_to_world.apply(p);
        for &i in shadows.iter().rev() {
            let (inv, _, darkness) = st.objs[i as usize].shadow.expect("shadow candidate");
            let q = inv.apply(p);
            let m = match st.objs[i as usize].deform {
                Some(c) => invert_coeffs(c, q),
                None => q,
            };
            if self.shapes[i as usize].contains(m[0], m[1]) {
                return Sample {
                    key: SHADOW,
                    m: w,
                    darkness,
                };
            }
        }
        Sample {
            key: 0,
            m: w,
            darkness: 1.0,
        }
    }

    /// Whether the pixel square around `p` is certainly entirely inside or
    /// entirely outside each candidate object and shadow (see `margin`).
    #[inline]
    fn certain(&self, st: &FrameState, cands: &[u8], shadows: &[u8], p: [f64; 2]) -> bool {
        let test = |i: u8, inv: &Similarity| {
            let o = &st.objs[i as usize];
            let q = inv.apply(p);
            let m = match o.deform {
                Some(c) => invert_coeffs(c, q),
                None => q,
            };
            self.shapes[i as usize]
                .classify_disc(m[0], m[1], o.margin)
                .is_some()
        };
        cands
            .iter()
            .all(|&i| test(i, &st.objs[i as usize].img_to_def))
            && shadows
                .iter()
                .all(|&i| test(i, &st.objs[i as usize].shadow.expect("shadow candidate").0))
    }

    /// Colour of a sample; `caches` = (background, objects) lattice caches.
    #[inline]
    fn colour(&self, s: &Sample, caches: &mut [NoiseCache; 2]) -> [f32; 3] {
        let id = s.key & 0xFF;
        if self.reference {
            return if id == 0 {
                let c = self.scene.background.eval(s.m[0], s.m[1]);
                [c[0] * s.darkness, c[1] * s.darkness, c[2] * s.darkness]
            } else {
                self.scene.objects[(id - 1) as usize]
                    .texture
                    .eval(s.m[0], s.m[1])
            };
        }
        if id == 0 {
            let c = self
                .scene
                .background
                .eval_cached(s.m[0], s.m[1], &mut caches[0], 0);
            [c[0] * s.darkness, c[1] * s.darkness, c[2] * s.darkness]
        } else {
            self.scene.objects[(id - 1) as usize].texture.eval_cached(
                s.m[0],
                s.m[1],
                &mut caches[1],
                id,
            )
        }
    }

    /// Candidate objects and shadow casters for the pixel at `(x, y)`.
    #[inline]
    fn candidates<'b>(
        st: &FrameState,
        x: f64,
        y: f64,
        cands: &'b mut [u8; 256],
        shadows: &'b mut [u8; 256],
    ) -> (usize, usize) {
        let (mut nc, mut ns) = (0, 0);
        for (i, o) in st.objs.iter().enumerate() {
            if overlaps(&o.bounds, x, y) {
                cands[nc] = i as u8;
                nc += 1;
            }
            if o.shadow.is_some_and(|s| overlaps(&s.1, x, y)) {
                shadows[ns] = i as u8;
                ns += 1;
            }
        }
        (nc, ns)
    }

    #[allow(clippy::too_many_arguments)]
    fn render_row(
        &self,
        st: &FrameState,
        t: usize,
        y: usize,
        rgb: &mut [Rgb8],
        ids: &mut [u8],
        mut shadow: Option<&mut [u8]>,
        counts: &mut [u32],
    ) {
        let s = self.scene;
        let ss = s.supersample;
        let inv_ss = 1.0 / ss as f64;
        let inv_n = 1.0 / (ss * ss) as f32;
        let (gain, offset) = s.illumination.at(t);
        let noise_seed = splitmix64(s.seed ^ 0xA0A0_5EED);
        let sigma = s.noise_sigma;
        let (mut cands, mut shadows) = ([0u8; 256], [0u8; 256]);
        let mut caches = [NoiseCache::new(), NoiseCache::new()];
        let mut subs = [Sample {
            key: 0,
            m: [0.0; 2],
            darkness: 1.0,
        }; 64];
        let fy = y as f64;
        for x in 0..rgb.len() {
            let fx = x as f64;
            let (nc, ns) = Self::candidates(st, fx, fy, &mut cands, &mut shadows);
            let (cands, shadows) = (&cands[..nc], &shadows[..ns]);
            let centre = self.classify(st, cands, shadows, [fx, fy], None);
            let c = if nc == 0 && ns == 0 {
                self.colour(&centre, &mut caches)
            } else {
                // Shortcut: when the disc around the pixel centre that holds
                // the whole pixel square is certainly inside or outside every
                // candidate (and shadow), the pixel is uniformly covered and
                // needs no subsamples: same result as supersampling, cheaper.
                let uniform_by_bounds =
                    !self.reference && self.certain(st, cands, shadows, [fx, fy]);
                if uniform_by_bounds {
                    let full = (ss * ss) as u32;
                    let n = st.objs.len();
                    let mut front = true;
                    for &i in cands.iter().rev() {
                        if self.hit(st, i as usize, [fx, fy]).is_some() {
                            counts[n + i as usize] += full;
                            if front {
                                counts[i as usize] += full;
                                front = false;
                            }
                        }
                    }
                }
                let mut uniform = true;
                if !uniform_by_bounds {
                    for j in 0..ss {
                        for i in 0..ss {
                            let p = [
                                fx - 0.5 + (i as f64 + 0.5) * inv_ss,
                                fy - 0.5 + (j as f64 + 0.5) * inv_ss,
                            ];
                            let sm = self.classify(st, cands, shadows, p, Some(counts));
                            uniform &= sm.key == centre.key;
                            subs[j * ss + i] = sm;
                        }
                    }
                }
                if uniform {
                    self.colour(&centre, &mut caches)
                } else {
                    let mut acc = [0.0f32; 3];
                    for sm in &subs[..ss * ss] {
                        let c = self.colour(sm, &mut caches);
                        acc = [acc[0] + c[0], acc[1] + c[1], acc[2] + c[2]];
                    }
                    [acc[0] * inv_n, acc[1] * inv_n, acc[2] * inv_n]
                }
            };
            ids[x] = (centre.key & 0xFF) as u8;
            if let Some(sh) = shadow.as_deref_mut() {
                sh[x] = if centre.key == SHADOW { 255 } else { 0 };
            }
            let mut out = [0u8; 3];
            for ch in 0..3 {
                let mut v = gain * c[ch] + offset;
                if sigma > 0.0 {
                    let idx = (((t * s.height + y) * s.width + x) * 3 + ch) as u64;
                    v += sigma
                        * gaussian_from_hash(splitmix64(
                            noise_seed ^ idx.wrapping_mul(0xD1B5_4A32_D192_ED03),
                        ));
                }
                // Round half up and saturate (truncation of a non-negative value is floor).
                out[ch] = (v + 0.5).clamp(0.0, 255.0) as u8;
            }
            rgb[x] = out;
        }
    }

    fn flow_row(
        &self,
        st0: &FrameState,
        st1: &FrameState,
        y: usize,
        flow: &mut [FlowVec],
        valid: &mut [u8],
    ) {
        let (w, h) = (self.scene.width as f64, self.scene.height as f64);
        let (mut cands, mut shadows) = ([0u8; 256], [0u8; 256]);
        let fy = y as f64;
        for x in 0..flow.len() {
            let fx = x as f64;
            let p = [fx, fy];
            let (nc, _) = Self::candidates(st0, fx, fy, &mut cands, &mut shadows);
            let s0 = self.classify(st0, &cands[..nc], &[], p, None);
            let owner = s0.key & 0xFF;
            let p1 = if owner == 0 {
                st1.world_to_img.apply(s0.m)
            } else {
                let o1 = &st1.objs[owner as usize - 1];
                let q1 = match o1.deform {
                    Some(c) => apply_coeffs(c, s0.m),
                    None => s0.m,
                };
                o1.def_to_img.apply(q1)
            };
            flow[x] = [(p1[0] - fx) as f32, (p1[1] - fy) as f32];
            let inside = p1[0] >= -0.5 && p1[0] < w - 0.5 && p1[1] >= -0.5 && p1[1] < h - 0.5;
            let same = inside && {
                let (nc, _) = Self::candidates(st1, p1[0], p1[1], &mut cands, &mut shadows);
                self.classify(st1, &cands[..nc], &[], p1, None).key & 0xFF == owner
            };
            valid[x] = if same { 255 } else { 0 };
        }
    }
}

impl Frame {
    fn check_size(&mut self, scene: &Scene) -> Result<()> {
        let (w, h) = (scene.width, scene.height);
        self.image.ensure_size(w, h)?;
        self.ids.ensure_size(w, h)?;
        if scene.has_shadows() {
            match &mut self.shadow {
                Some(s) => s.ensure_size(w, h)?,
                None => self.shadow = Some(Image::new(w, h)?),
            }
        } else {
            self.shadow = None;
        }
        Ok(())
    }
}

impl Scene {
    /// A frame buffer of this scene's size, ready for [`Scene::render_frame_into`].
    pub fn new_frame(&self) -> Frame {
        let blank =
            |v: u8| Image::filled(self.width, self.height, v).expect("scene size was validated");
        Frame {
            index: 0,
            image: Image::filled(self.width, self.height, [0u8; 3])
                .expect("scene size was validated"),
            ids: blank(0),
            shadow: self.has_shadows().then(|| blank(0)),
            objects: Vec::new(),
            flow: None,
            counts: Vec::new(),
        }
    }

    fn check_t(&self, t: usize, what: &'static str, need_next: bool) -> Result<()> {
        let limit = if need_next {
            self.frames.saturating_sub(1)
        } else {
            self.frames
        };
        if t >= limit {
            return Err(SynthError::param(
                what,
                format!(
                    "frame {t} is out of range (the scene has {} frames)",
                    self.frames
                ),
            ));
        }
        Ok(())
    }

    /// Renders frame `t` into `frame` (buffers resized if needed, reused
    /// otherwise): image, id mask, shadow mask, per-object truth. Leaves
    /// `frame.flow` untouched. Rows are rendered in parallel; the result is
    /// identical at any thread count.
    ///
    /// # Errors
    /// [`SynthError::InvalidParameter`] if `t >= frames`.
    pub fn render_frame_into(&self, t: usize, frame: &mut Frame) -> Result<()> {
        self.render_impl(t, frame, false)
    }

    /// Reference renderer for tests: every pixel near an object fully
    /// supersampled (no uniform-pixel shortcut) and textures evaluated
    /// without the lattice cache. Same output as [`Scene::render_frame`].
    ///
    /// # Errors
    /// As [`Scene::render_frame_into`].
    #[cfg(any(test, feature = "reference"))]
    pub fn render_frame_reference(&self, t: usize) -> Result<Frame> {
        let mut f = self.new_frame();
        self.render_impl(t, &mut f, true)?;
        Ok(f)
    }

    fn render_impl(&self, t: usize, frame: &mut Frame, reference: bool) -> Result<()> {
        self.check_t(t, "t", false)?;
        frame.check_size(self)?;
        let prep = Prepared::new(self, reference);
        let st = prep.state(t as f64);
        let n = self.objects.len();
        let chunk = (2 * n).max(1);
        frame.counts.clear();
        frame.counts.resize(chunk * self.height, 0);
        let w = self.width;
        let rows = frame
            .image
            .as_mut_slice()
            .par_chunks_mut(w)
            .zip(frame.ids.as_mut_slice().par_chunks_mut(w))
            .zip(frame.counts.par_chunks_mut(chunk))
            .enumerate();
        match &mut frame.shadow {
            Some(sh) => rows.zip(sh.as_mut_slice().par_chunks_mut(w)).for_each(
                |((y, ((rgb, ids), c)), sh)| prep.render_row(&st, t, y, rgb, ids, Some(sh), c),
            ),
            None => {
                rows.for_each(|(y, ((rgb, ids), c))| prep.render_row(&st, t, y, rgb, ids, None, c))
            }
        }
        // Per-object truth: coverage counts (integers, exact) and id-mask statistics.
        let mut vis = vec![0u64; n];
        let mut inview = vec![0u64; n];
        for c in frame.counts.chunks(chunk) {
            for i in 0..n {
                vis[i] += c[i] as u64;
                inview[i] += c[n + i] as u64;
            }
        }
        let mut stats = vec![(usize::MAX, usize::MAX, 0usize, 0usize, 0u64, 0u64, 0u64); n];
        for (y, row) in frame.ids.as_slice().chunks(w).enumerate() {
            for (x, &id) in row.iter().enumerate() {
                if id > 0 {
                    let s = &mut stats[id as usize - 1];
                    s.0 = s.0.min(x);
                    s.1 = s.1.min(y);
                    s.2 = s.2.max(x);
                    s.3 = s.3.max(y);
                    s.4 += x as u64;
                    s.5 += y as u64;
                    s.6 += 1;
                }
            }
        }
        let per_sample = 1.0 / (self.supersample * self.supersample) as f64;
        frame.index = t;
        frame.objects.clear();
        for (i, (o, os)) in self.objects.iter().zip(&st.objs).enumerate() {
            let s = stats[i];
            let visible_area = vis[i] as f64 * per_sample;
            frame.objects.push(ObjectTruth {
                id: i as u8 + 1,
                class: o.class,
                bbox_visible: (s.6 > 0).then(|| {
                    BoxF::new(
                        s.0 as f32,
                        s.1 as f32,
                        (s.2 - s.0 + 1) as f32,
                        (s.3 - s.1 + 1) as f32,
                    )
                }),
                bbox_full: os.full_box,
                visible_area: visible_area as f32,
                in_view_area: (inview[i] as f64 * per_sample) as f32,
                full_area: os.full_area as f32,
                visibility: (visible_area / os.full_area).clamp(0.0, 1.0) as f32,
                pixels: s.6 as usize,
                centroid: (s.6 > 0).then(|| {
                    Point2::new(
                        (s.4 as f64 / s.6 as f64) as f32,
                        (s.5 as f64 / s.6 as f64) as f32,
                    )
                }),
                position: Point2::new(os.position[0] as f32, os.position[1] as f32),
            });
        }
        Ok(())
    }

    /// Frame `t`, freshly allocated (see [`Scene::render_frame_into`]).
    ///
    /// # Errors
    /// As [`Scene::render_frame_into`].
    pub fn render_frame(&self, t: usize) -> Result<Frame> {
        let mut f = self.new_frame();
        self.render_frame_into(t, &mut f)?;
        Ok(f)
    }

    /// Exact ground-truth flow from frame `t` to `t + 1` at every pixel
    /// centre: the surface point seen there at `t` (front-most object or
    /// background) moved by that surface's own motion (pose, deformation) to
    /// `t + 1` and projected with the camera of `t + 1`; `flow = p(t+1) - p(t)`.
    /// `valid` is 255 where that point is still visible at `t + 1` (inside
    /// the image and the front-most surface there), 0 where it leaves the
    /// image or becomes occluded. Shadows do not move surfaces: they do not
    /// affect the flow.
    ///
    /// # Errors
    /// [`SynthError::InvalidParameter`] if `t + 1 >= frames`;
    /// [`ImagingError::SizeMismatch`](imaging::ImagingError::SizeMismatch) if an output is not the scene's size.
    pub fn flow_into(
        &self,
        t: usize,
        mut flow: ImageMut<'_, FlowVec>,
        mut valid: ImageMut<'_, u8>,
    ) -> Result<()> {
        self.check_t(t, "t", true)?;
        flow.as_ref()
            .expect_dims((self.width, self.height), "flow")?;
        valid
            .as_ref()
            .expect_dims((self.width, self.height), "valid")?;
        let prep = Prepared::new(self, false);
        let (st0, st1) = (prep.state(t as f64), prep.state(t as f64 + 1.0));
        flow.par_rows_mut()
            .zip(valid.par_rows_mut())
            .for_each(|((y, f), (_, v))| prep.flow_row(&st0, &st1, y, f, v));
        Ok(())
    }

    /// Ground-truth flow from frame `t` to `t + 1`, freshly allocated (see [`Scene::flow_into`]).
    ///
    /// # Errors
    /// As [`Scene::flow_into`].
    pub fn flow(&self, t: usize) -> Result<FlowTruth> {
        let mut f = FlowTruth::new(self.width, self.height)?;
        self.flow_into(t, f.flow.as_mut(), f.valid.as_mut())?;
        Ok(f)
    }

    /// Streams the sequence: frame `t` with its forward flow to `t + 1`
    /// (`None` on the last frame), one frame at a time.
    pub fn sequence(&self) -> Sequence<'_> {
        Sequence {
            scene: self,
            next: 0,
        }
    }
}

/// Iterator over a scene's frames with ground truth; see [`Scene::sequence`].
///
/// Each item is rendered when pulled, so memory stays bounded whatever the length.
#[derive(Debug, Clone)]
pub struct Sequence<'a> {
    scene: &'a Scene,
    next: usize,
}

impl Iterator for Sequence<'_> {
    type Item = Result<Frame>;
    fn next(&mut self) -> Option<Self::Item> {
        if self.next >= self.scene.frames {
            return None;
        }
        let t = self.next;
        self.next += 1;
        let item = self.scene.render_frame(t).and_then(|mut f| {
            if t + 1 < self.scene.frames {
                f.flow = Some(self.scene.flow(t)?);
            }
            Ok(f)
        });
        Some(item)
    }
    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.scene.frames - self.next.min(self.scene.frames);
        (n, Some(n))
    }
}

impl ExactSizeIterator for Sequence<'_> {}
