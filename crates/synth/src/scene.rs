//! Scene description: background, objects in depth order, camera, sensor.

use super::motion::{Deform, Motion, Similarity};
use super::rng::splitmix64;
use super::shape::Shape;
use super::texture::{NoiseTexture, Texture};
use crate::{Result, SynthError};
use imaging::ImagingError;

/// Outline points sampled per object to bound it in each frame.
const BOUNDARY_POINTS: usize = 256;

/// Object class ids used by the presets, and their names ([`class_name`]).
pub mod class {
    /// Round objects (circles, ellipses).
    pub const BALL: u16 = 1;
    /// Boxes (rectangles).
    pub const BOX: u16 = 2;
    /// Stars.
    pub const STAR: u16 = 3;
    /// Irregular, possibly deforming blobs.
    pub const BLOB: u16 = 4;
    /// Static occluders (pillars).
    pub const PILLAR: u16 = 5;
}

/// Name of a preset class id (`"background"` for 0, `"object"` for ids the presets do not use).
pub fn class_name(class: u16) -> &'static str {
    match class {
        0 => "background",
        class::BALL => "ball",
        class::BOX => "box",
        class::STAR => "star",
        class::BLOB => "blob",
        class::PILLAR => "pillar",
        _ => "object",
    }
}

/// A shadow cast by an object onto the background: the object's current
/// outline shifted by `offset` (world units), darkening the background colour
/// by the factor `darkness` (0 = black, 1 = no shadow). Objects are never shaded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shadow {
    /// World-space offset of the shadow from the object.
    pub offset: [f64; 2],
    /// Multiplicative darkening of the background inside the shadow (0..1).
    pub darkness: f32,
}

/// One object: class, outline and texture in its material frame, motion,
/// optional deformation and shadow.
///
/// # Example
/// ```
/// use synth::{Motion, ObjectSpec, Shape, Texture, class};
/// let o = ObjectSpec::new(class::BALL, Shape::circle(10.0), Texture::Flat([255.0, 0.0, 0.0]),
///     Motion::at(50.0, 40.0).velocity(1.0, 0.0));
/// assert_eq!(o.class, class::BALL);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectSpec {
    /// Class id (see [`class`]); reported in the ground truth.
    pub class: u16,
    /// Outline in material units.
    pub shape: Shape,
    /// Texture in material coordinates (moves with the object).
    pub texture: Texture,
    /// Material-to-world motion.
    pub motion: Motion,
    /// Optional non-rigid deformation.
    pub deform: Option<Deform>,
    /// Optional cast shadow.
    pub shadow: Option<Shadow>,
}

impl ObjectSpec {
    /// A rigid object without shadow.
    pub fn new(class: u16, shape: Shape, texture: Texture, motion: Motion) -> Self {
        ObjectSpec {
            class,
            shape,
            texture,
            motion,
            deform: None,
            shadow: None,
        }
    }
    /// The same object, deforming with `deform`.
    pub fn with_deform(mut self, deform: Deform) -> Self {
        self.deform = Some(deform);
        self
    }
    /// The same object, casting `shadow`.
    pub fn with_shadow(mut self, shadow: Shadow) -> Self {
        self.shadow = Some(shadow);
        self
    }
}

/// The camera: `motion.position_at(t)` is the world point seen at image
/// point `anchor`, `motion.angle_at(t)` rotates the view and
/// `motion.scale_at(t)` is the zoom (image pixels per world unit):
/// `x_image = anchor + zoom R(-angle) (x_world - position)`.
///
/// The default is static, unit zoom, anchored at the image centre with the
/// world point `((w-1)/2, (h-1)/2)` there, so world and image coordinates
/// coincide (pixel centres at integers).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Image point the camera position projects to; `None` = image centre.
    pub anchor: Option<[f64; 2]>,
    /// Position, rotation and zoom over time; `None` position = image centre
    /// (only meaningful with the default motion, see [`Camera::fixed`]).
    pub motion: Option<Motion>,
}

impl Camera {
    /// A static camera where world = image coordinates.
    pub fn fixed() -> Self {
        Camera {
            anchor: None,
            motion: None,
        }
    }
    /// A camera moving with `motion`, anchored at the image centre.
    pub fn moving(motion: Motion) -> Self {
        Camera {
            anchor: None,
            motion: Some(motion),
        }
    }
    /// The same camera, anchored at image point `anchor` (the fixed point of a
    /// pure zoom: the focus of expansion).
    pub fn anchored(mut self, anchor: [f64; 2]) -> Self {
        self.anchor = Some(anchor);
        self
    }
}

impl Default for Camera {
    fn default() -> Self {
        Camera::fixed()
    }
}

/// Global illumination change: each rendered value `c` becomes
/// `gain(t) c + offset(t)` with `gain(t) = 1 + gain_slope t + gain_amplitude sin(2 pi t / period)`
/// and `offset(t) = offset_amplitude sin(2 pi t / period)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Illumination {
    /// Linear gain drift per frame.
    pub gain_slope: f32,
    /// Amplitude of the periodic gain change.
    pub gain_amplitude: f32,
    /// Amplitude of the periodic offset (grey levels).
    pub offset_amplitude: f32,
    /// Period of the periodic terms (frames).
    pub period: f32,
}

impl Illumination {
    /// No change (gain 1, offset 0).
    pub const NONE: Illumination = Illumination {
        gain_slope: 0.0,
        gain_amplitude: 0.0,
        offset_amplitude: 0.0,
        period: 1.0,
    };
    /// A periodic flicker of the given gain and offset amplitudes.
    pub fn flicker(gain_amplitude: f32, offset_amplitude: f32, period: f32) -> Self {
        Illumination {
            gain_slope: 0.0,
            gain_amplitude,
            offset_amplitude,
            period,
        }
    }
    /// `(gain, offset)` at frame `t`.
    pub fn at(&self, t: usize) -> (f32, f32) {
        let w = (std::f64::consts::TAU * t as f64 / self.period as f64).sin() as f32;
        (
            1.0 + self.gain_slope * t as f32 + self.gain_amplitude * w,
            self.offset_amplitude * w,
        )
    }
}

impl Default for Illumination {
    fn default() -> Self {
        Illumination::NONE
    }
}

/// A natural-looking default background: earthy fractal noise, finest cell 4 px.
pub fn default_background(seed: u64) -> Texture {
    Texture::Noise(NoiseTexture::new(
        [
            [70.0, 80.0, 55.0],
            [185.0, 175.0, 140.0],
            [90.0, 120.0, 160.0],
        ],
        4.0,
        5,
        seed,
    ))
}

/// A synthetic scene: image size, length, background, objects (back to front;
/// object `i` has id `i + 1`), camera, sensor noise and illumination.
/// Rendering and ground truth are in [`super::render`]; build one with
/// [`SceneBuilder`] or a [`super::Preset`].
///
/// # Example
/// ```
/// use synth::{Motion, ObjectSpec, SceneBuilder, Shape, Texture, class};
/// let scene = SceneBuilder::new(64, 48)
///     .frames(5)
///     .object(ObjectSpec::new(class::BOX, Shape::rectangle(20.0, 10.0),
///         Texture::Flat([250.0, 0.0, 0.0]), Motion::at(31.5, 23.5).velocity(1.0, 0.0)))
///     .build()?;
/// let frame = scene.render_frame(2)?;
/// assert_eq!(frame.ids.get(33, 23), 1);
/// assert_eq!(frame.image.get(33, 23), [250, 0, 0]);
/// # Ok::<(), synth::SynthError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Scene {
    pub(crate) width: usize,
    pub(crate) height: usize,
    pub(crate) frames: usize,
    pub(crate) seed: u64,
    pub(crate) background: Texture,
    pub(crate) objects: Vec<ObjectSpec>,
    pub(crate) camera: Motion,
    pub(crate) anchor: [f64; 2],
    pub(crate) noise_sigma: f32,
    pub(crate) illumination: Illumination,
    pub(crate) supersample: usize,
    /// Inside-test forms of the object shapes (same order as `objects`).
    pub(crate) prepared: Vec<super::shape::PreparedShape>,
    /// Outline samples of the object shapes, for per-frame bounds.
    pub(crate) boundaries: Vec<Vec<[f64; 2]>>,
}

impl Scene {
    /// Image width.
    pub fn width(&self) -> usize {
        self.width
    }
    /// Image height.
    pub fn height(&self) -> usize {
        self.height
    }
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.frames
    }
    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }
    /// The objects, back to front (id = index + 1), textures already reseeded.
    pub fn objects(&self) -> &[ObjectSpec] {
        &self.objects
    }
    /// Whether any object casts a shadow (frames then carry a shadow mask).
    pub fn has_shadows(&self) -> bool {
        self.objects.iter().any(|o| o.shadow.is_some())
    }
    /// The world-to-image similarity of the camera at frame `t`.
    pub fn camera_at(&self, t: f64) -> Similarity {
        let c = self.camera.position_at(t);
        let r = Similarity::new(self.camera.scale_at(t), -self.camera.angle_at(t), 0.0, 0.0);
        let rc = r.apply(c);
        Similarity {
            tx: self.anchor[0] - rc[0],
            ty: self.anchor[1] - rc[1],
            ..r
        }
    }
}

/// Builds a [`Scene`], validating every parameter.
#[derive(Debug, Clone)]
pub struct SceneBuilder {
    width: usize,
    height: usize,
    frames: usize,
    seed: u64,
    background: Option<Texture>,
    objects: Vec<ObjectSpec>,
    camera: Camera,
    noise_sigma: f32,
    illumination: Illumination,
    supersample: usize,
}

impl SceneBuilder {
    /// A `width x height` scene of 30 frames, seed 0, default background,
    /// fixed camera, no noise, 4x4 supersampling.
    pub fn new(width: usize, height: usize) -> Self {
        SceneBuilder {
            width,
            height,
            frames: 30,
            seed: 0,
            background: None,
            objects: Vec::new(),
            camera: Camera::fixed(),
            noise_sigma: 0.0,
            illumination: Illumination::NONE,
            supersample: 4,
        }
    }
    /// Number of frames (at least 1).
    pub fn frames(mut self, n: usize) -> Self {
        self.frames = n;
        self
    }
    /// Seed: mixed into every texture and the sensor noise.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Background texture (world coordinates); default [`default_background`].
    pub fn background(mut self, texture: Texture) -> Self {
        self.background = Some(texture);
        self
    }
    /// Adds an object in front of the previous ones.
    pub fn object(mut self, object: ObjectSpec) -> Self {
        self.objects.push(object);
        self
    }
    /// The camera.
    pub fn camera(mut self, camera: Camera) -> Self {
        self.camera = camera;
        self
    }
    /// Standard deviation of additive Gaussian sensor noise (grey levels, per channel).
    pub fn noise(mut self, sigma: f32) -> Self {
        self.noise_sigma = sigma;
        self
    }
    /// Illumination change over time.
    pub fn illumination(mut self, illumination: Illumination) -> Self {
        self.illumination = illumination;
        self
    }
    /// Supersampling factor per axis for anti-aliased edges and coverage (1..=8).
    pub fn supersample(mut self, n: usize) -> Self {
        self.supersample = n;
        self
    }

    /// The scene.
    ///
    /// # Errors
    /// [`ImagingError::ZeroSize`] (as [`SynthError::Imaging`]) for a zero width or height;
    /// [`SynthError::InvalidParameter`] for zero frames, more than 255
    /// objects, a bad shape, texture, motion (non-finite, or a scale or zoom
    /// that reaches 0 within the sequence), deformation or shadow, negative or
    /// non-finite noise, bad illumination, or supersampling outside 1..=8.
    pub fn build(self) -> Result<Scene> {
        if self.width == 0 || self.height == 0 {
            return Err(ImagingError::ZeroSize {
                width: self.width,
                height: self.height,
            }
            .into());
        }
        imaging::Image::<u8>::new(self.width, self.height)?;
        if self.frames == 0 {
            return Err(SynthError::param("frames", "must be at least 1"));
        }
        if self.objects.len() > 255 {
            return Err(SynthError::param(
                "objects",
                "at most 255 objects (ids are u8)",
            ));
        }
        if !(1..=8).contains(&self.supersample) {
            return Err(SynthError::param("supersample", "must be in 1..=8"));
        }
        if !(self.noise_sigma.is_finite() && self.noise_sigma >= 0.0) {
            return Err(SynthError::param("noise", "sigma must be finite and >= 0"));
        }
        let il = self.illumination;
        if ![
            il.gain_slope,
            il.gain_amplitude,
            il.offset_amplitude,
            il.period,
        ]
        .iter()
        .all(|v| v.is_finite())
            || il.period <= 0.0
        {
            return Err(SynthError::param(
                "illumination",
                "values must be finite, period > 0",
            ));
        }
        let last = (self.frames - 1) as f64;
        let background = self
            .background
            .unwrap_or_else(|| default_background(0))
            .reseeded(splitmix64(self.seed));
        background.validate("background")?;
        let mut objects = Vec::with_capacity(self.objects.len());
        for (i, o) in self.objects.into_iter().enumerate() {
            o.shape.validate()?;
            o.texture.validate("object texture")?;
            if !o.motion.is_valid(last) {
                return Err(SynthError::param(
                    "motion",
                    format!(
                        "object {}: values must be finite and the scale positive over the sequence",
                        i + 1
                    ),
                ));
            }
            if o.deform.is_some_and(|d| !d.is_valid()) {
                return Err(SynthError::param(
                    "deform",
                    "wavelength and period must be > 0",
                ));
            }
            if o.shadow.is_some_and(|s| {
                !(s.offset.iter().all(|v| v.is_finite()) && (0.0..=1.0).contains(&s.darkness))
            }) {
                return Err(SynthError::param(
                    "shadow",
                    "offset finite, darkness in 0..=1",
                ));
            }
            let salt = splitmix64(self.seed ^ splitmix64(i as u64 + 1));
            objects.push(ObjectSpec {
                texture: o.texture.reseeded(salt),
                ..o
            });
        }
        let centre = [
            (self.width as f64 - 1.0) / 2.0,
            (self.height as f64 - 1.0) / 2.0,
        ];
        let anchor = self.camera.anchor.unwrap_or(centre);
        let camera = self
            .camera
            .motion
            .unwrap_or(Motion::at(centre[0], centre[1]));
        if !camera.is_valid(last) || !anchor.iter().all(|v| v.is_finite()) {
            return Err(SynthError::param(
                "camera",
                "values must be finite and the zoom positive over the sequence",
            ));
        }
        let prepared = objects
            .iter()
            .map(|o| super::shape::PreparedShape::new(&o.shape))
            .collect();
        let boundaries = objects
            .iter()
            .map(|o| o.shape.boundary(BOUNDARY_POINTS))
            .collect();
        Ok(Scene {
            prepared,
            boundaries,
            width: self.width,
            height: self.height,
            frames: self.frames,
            seed: self.seed,
            background,
            objects,
            camera,
            anchor,
            noise_sigma: self.noise_sigma,
            illumination: il,
            supersample: self.supersample,
        })
    }
}
