//! Named scenes: the thesis experiment battery (5.3) and scenes for the
//! other capabilities (flow, focus of expansion, background subtraction,
//! tracking). Geometry is given relative to the image size and the motion
//! relative to the sequence length, so every preset keeps its meaning (an
//! object that enters and exits still does) at any size and length.

use super::motion::{Deform, Motion};
use super::scene::{Camera, Illumination, ObjectSpec, Scene, SceneBuilder, Shadow, class};
use super::shape::Shape;
use super::texture::{NoiseTexture, Texture};
use crate::Result;
use imaging::ImagingError;

/// A preset's name, what it shows, and its default size and length.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PresetInfo {
    /// The preset.
    pub preset: Preset,
    /// Command-line name.
    pub name: &'static str,
    /// One line: what the sequence shows.
    pub description: &'static str,
    /// Default width.
    pub width: usize,
    /// Default height.
    pub height: usize,
    /// Default number of frames.
    pub frames: usize,
}

/// The named scenes. See [`presets`] for names and descriptions.
///
/// # Example
/// ```
/// use synth::{Preset, PresetOptions};
/// let scene = Preset::Battery1b.scene(&PresetOptions::new().size(64, 48).frames(10))?;
/// assert_eq!((scene.width(), scene.height(), scene.frames()), (64, 48, 10));
/// assert_eq!(Preset::from_name("battery-1b"), Some(Preset::Battery1b));
/// # Ok::<(), synth::SynthError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Preset {
    /// Battery 1a: fixed camera, one moving object, always visible.
    Battery1a,
    /// Battery 1b: fixed camera, one object entering and leaving the view.
    Battery1b,
    /// Battery 1c: as 1b, passing behind an occluder.
    Battery1c,
    /// Battery 2: fixed camera, several moving objects.
    Battery2,
    /// Battery 3: moving camera, one static object.
    Battery3,
    /// Battery 4: moving camera, several static objects of one class.
    Battery4,
    /// Battery 5: moving camera, several static objects of different classes.
    Battery5,
    /// Battery 6: moving camera, several objects of different classes, some moving.
    Battery6,
    /// A textured plane translating by a constant sub-pixel displacement.
    Translation,
    /// A textured disc rotating in place over a static background.
    Rotation,
    /// An object growing in place (approaching the camera).
    Looming,
    /// The camera zooming in about an off-centre focus of expansion.
    Zoom,
    /// A deformable blob wobbling as it drifts.
    Deforming,
    /// Static camera, objects crossing with cast shadows (background subtraction).
    Background,
    /// One target to track: fast curved motion, spin, scale change, a partial occluder.
    Tracking,
}

const fn info(
    preset: Preset,
    name: &'static str,
    description: &'static str,
    frames: usize,
) -> PresetInfo {
    PresetInfo {
        preset,
        name,
        description,
        width: 320,
        height: 240,
        frames,
    }
}

static PRESETS: [PresetInfo; 15] = [
    info(
        Preset::Battery1a,
        "battery-1a",
        "fixed camera, one moving object (ball) always in view",
        60,
    ),
    info(
        Preset::Battery1b,
        "battery-1b",
        "fixed camera, one object (box) entering at the left and leaving at the right",
        60,
    ),
    info(
        Preset::Battery1c,
        "battery-1c",
        "as battery-1b, passing behind a static pillar (partial occlusion)",
        60,
    ),
    info(
        Preset::Battery2,
        "battery-2",
        "fixed camera, three moving objects of different classes that cross and occlude",
        60,
    ),
    info(
        Preset::Battery3,
        "battery-3",
        "panning camera, one static object",
        60,
    ),
    info(
        Preset::Battery4,
        "battery-4",
        "panning and zooming camera, four static objects of one class (balls)",
        60,
    ),
    info(
        Preset::Battery5,
        "battery-5",
        "panning camera, four static objects of different classes",
        60,
    ),
    info(
        Preset::Battery6,
        "battery-6",
        "panning camera, four objects of different classes, two of them moving",
        60,
    ),
    info(
        Preset::Translation,
        "translation",
        "textured plane translating by (0.37, -0.21) px per frame: flow is that constant",
        10,
    ),
    info(
        Preset::Rotation,
        "rotation",
        "textured disc spinning in place (0.03 rad/frame) over a static background",
        20,
    ),
    info(
        Preset::Looming,
        "looming",
        "textured box growing from 0.6x to 1.4x in place (translation in depth)",
        30,
    ),
    info(
        Preset::Zoom,
        "zoom",
        "camera zooming in 1x to 1.5x about a focus of expansion at (0.6 w, 0.4 h)",
        30,
    ),
    info(
        Preset::Deforming,
        "deforming",
        "deformable blob wobbling (area-preserving shear) while drifting",
        40,
    ),
    info(
        Preset::Background,
        "background",
        "static camera, objects crossing a textured background with cast shadows (shadow mask)",
        100,
    ),
    info(
        Preset::Tracking,
        "tracking",
        "one target on a fast curved path with spin and scale change, partly hidden by a pillar",
        100,
    ),
];

/// One line as `pursuit synth --list` prints it: name, description, default size and length.
impl std::fmt::Display for PresetInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:<12} {} ({}x{}, {} frames)",
            self.name, self.description, self.width, self.height, self.frames
        )
    }
}

/// All presets, in the order `pursuit synth --list` prints them.
pub fn presets() -> &'static [PresetInfo] {
    &PRESETS
}

/// Overrides for a preset: size, length, seed, noise, illumination.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub struct PresetOptions {
    /// Image size (default: the preset's).
    pub size: Option<(usize, usize)>,
    /// Number of frames (default: the preset's).
    pub frames: Option<usize>,
    /// Seed (default 0).
    pub seed: u64,
    /// Sensor noise sigma (default: the preset's, 0 for most).
    pub noise: Option<f32>,
    /// Illumination change (default: none).
    pub illumination: Option<Illumination>,
}

impl PresetOptions {
    /// Defaults everywhere.
    pub fn new() -> Self {
        Self::default()
    }
    /// With image size `width x height`.
    pub fn size(mut self, width: usize, height: usize) -> Self {
        self.size = Some((width, height));
        self
    }
    /// With `n` frames.
    pub fn frames(mut self, n: usize) -> Self {
        self.frames = Some(n);
        self
    }
    /// With seed `seed`.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// With sensor noise of standard deviation `sigma`.
    pub fn noise(mut self, sigma: f32) -> Self {
        self.noise = Some(sigma);
        self
    }
    /// With an illumination change.
    pub fn illumination(mut self, illumination: Illumination) -> Self {
        self.illumination = Some(illumination);
        self
    }
}

/// Palettes for object textures.
const PALETTES: [[[f32; 3]; 3]; 5] = [
    [
        [150.0, 20.0, 20.0],
        [250.0, 110.0, 60.0],
        [230.0, 200.0, 40.0],
    ],
    [
        [20.0, 40.0, 140.0],
        [90.0, 160.0, 250.0],
        [30.0, 200.0, 200.0],
    ],
    [
        [20.0, 110.0, 30.0],
        [150.0, 230.0, 90.0],
        [240.0, 240.0, 120.0],
    ],
    [
        [110.0, 20.0, 130.0],
        [240.0, 120.0, 220.0],
        [250.0, 250.0, 250.0],
    ],
    [
        [40.0, 40.0, 40.0],
        [230.0, 230.0, 230.0],
        [200.0, 60.0, 60.0],
    ],
];

fn tex(palette: usize, seed: u64) -> Texture {
    Texture::Noise(NoiseTexture::new(
        PALETTES[palette % PALETTES.len()],
        4.0,
        3,
        seed,
    ))
}

fn pillar_texture() -> Texture {
    Texture::Stripes {
        colors: [[60.0, 55.0, 50.0], [140.0, 130.0, 120.0]],
        period: 9.0,
        angle: 0.0,
    }
}

/// Size-relative layout helpers.
struct Geo {
    w: f64,
    h: f64,
    /// min(w, h): the unit for object sizes.
    u: f64,
    /// Index of the last frame (at least 1, so rates stay finite).
    last: f64,
}

impl Geo {
    fn x(&self, f: f64) -> f64 {
        f * self.w - 0.5
    }
    fn y(&self, f: f64) -> f64 {
        f * self.h - 0.5
    }
}

impl Preset {
    /// Every preset.
    pub fn all() -> impl Iterator<Item = Preset> {
        PRESETS.iter().map(|p| p.preset)
    }
    /// Name, description, defaults.
    pub fn info(self) -> &'static PresetInfo {
        PRESETS
            .iter()
            .find(|p| p.preset == self)
            .expect("every preset is listed")
    }
    /// Command-line name.
    pub fn name(self) -> &'static str {
        self.info().name
    }
    /// One-line description.
    pub fn description(self) -> &'static str {
        self.info().description
    }
    /// The preset called `name`, if any.
    pub fn from_name(name: &str) -> Option<Preset> {
        PRESETS.iter().find(|p| p.name == name).map(|p| p.preset)
    }

    /// Builds the scene with `options` applied.
    ///
    /// # Errors
    /// As [`SceneBuilder::build`] (zero size, zero frames, negative noise).
    pub fn scene(self, options: &PresetOptions) -> Result<Scene> {
        let info = self.info();
        let (w, h) = options.size.unwrap_or((info.width, info.height));
        let frames = options.frames.unwrap_or(info.frames);
        if w == 0 || h == 0 {
            return Err(ImagingError::ZeroSize {
                width: w,
                height: h,
            }
            .into());
        }
        let g = Geo {
            w: w as f64,
            h: h as f64,
            u: w.min(h) as f64,
            last: frames.saturating_sub(1).max(1) as f64,
        };
        let mut b = SceneBuilder::new(w, h)
            .frames(frames)
            .seed(options.seed)
            .illumination(options.illumination.unwrap_or_default());
        let default_noise = if self == Preset::Background { 2.0 } else { 0.0 };
        b = b.noise(options.noise.unwrap_or(default_noise));
        let centre = [g.x(0.5), g.y(0.5)];
        let pan = |dx: f64, dy: f64| {
            Motion::at(centre[0], centre[1]).velocity(dx * g.w / g.last, dy * g.h / g.last)
        };
        let (u, last) = (g.u, g.last);
        b = match self {
            Preset::Battery1a => b.object(ObjectSpec::new(
                class::BALL,
                Shape::ellipse(0.12 * u, 0.1 * u),
                tex(0, 1),
                Motion::at(centre[0], centre[1])
                    .sway(0.28 * g.w, 0.22 * g.h, last)
                    .rotation(0.0, 0.02),
            )),
            Preset::Battery1b | Preset::Battery1c => {
                let r = 0.3 * u;
                let crossing = Motion::at(-r, g.y(0.5))
                    .velocity((g.w + 2.0 * r) / last, 0.0)
                    .sway(0.0, 0.05 * g.h, last);
                let b = b.object(ObjectSpec::new(
                    class::BOX,
                    Shape::rectangle(0.25 * u, 0.16 * u),
                    tex(1, 2),
                    crossing,
                ));
                if self == Preset::Battery1c {
                    b.object(ObjectSpec::new(
                        class::PILLAR,
                        Shape::rectangle(0.1 * g.w, 0.7 * g.h),
                        pillar_texture(),
                        Motion::at(g.x(0.55), g.y(0.5)),
                    ))
                } else {
                    b
                }
            }
            Preset::Battery2 => b
                .object(ObjectSpec::new(
                    class::BALL,
                    Shape::circle(0.1 * u),
                    tex(0, 3),
                    Motion::at(g.x(0.15), g.y(0.35))
                        .velocity(0.7 * g.w / last, 0.3 * g.h / last)
                        .rotation(0.0, 0.03),
                ))
                .object(ObjectSpec::new(
                    class::STAR,
                    Shape::star(0.11 * u, 5, 0.3),
                    tex(2, 4),
                    Motion::at(g.x(0.85), g.y(0.4))
                        .velocity(-0.7 * g.w / last, 0.1 * g.h / last)
                        .rotation(0.0, -0.04),
                ))
                .object(
                    ObjectSpec::new(
                        class::BLOB,
                        Shape::blob(0.1 * u, 5),
                        tex(3, 5),
                        Motion::at(g.x(0.5), g.y(0.85))
                            .velocity(0.05 * g.w / last, -0.6 * g.h / last),
                    )
                    .with_deform(Deform::new(0.02 * u, 0.4 * u, 25.0)),
                ),
            Preset::Battery3 => b
                .camera(Camera::moving(
                    Motion::at(g.x(0.35), centre[1]).velocity(0.3 * g.w / last, 0.05 * g.h / last),
                ))
                .object(ObjectSpec::new(
                    class::BOX,
                    Shape::rectangle(0.3 * u, 0.2 * u),
                    tex(1, 6),
                    Motion::at(centre[0], centre[1]).rotation(0.2, 0.0),
                )),
            Preset::Battery4 => {
                let spots = [(0.3, 0.3), (0.7, 0.35), (0.35, 0.72), (0.68, 0.7)];
                let cam = Motion::at(g.x(0.42), g.y(0.48))
                    .velocity(0.16 * g.w / last, 0.04 * g.h / last)
                    .scaling(1.0, 0.2 / last);
                spots
                    .iter()
                    .enumerate()
                    .fold(b.camera(Camera::moving(cam)), |b, (i, &(fx, fy))| {
                        b.object(ObjectSpec::new(
                            class::BALL,
                            Shape::circle((0.07 + 0.01 * i as f64) * u),
                            tex(i, 10 + i as u64),
                            Motion::at(g.x(fx), g.y(fy)),
                        ))
                    })
            }
            Preset::Battery5 | Preset::Battery6 => {
                let b = b.camera(Camera::moving(pan(0.25, -0.06)));
                let moving = self == Preset::Battery6;
                let v = |vx: f64, vy: f64| {
                    if moving {
                        [vx * g.w / last, vy * g.h / last]
                    } else {
                        [0.0; 2]
                    }
                };
                let (v0, v2) = (v(0.3, 0.1), v(-0.2, 0.15));
                b.object(ObjectSpec::new(
                    class::BALL,
                    Shape::circle(0.08 * u),
                    tex(0, 20),
                    Motion::at(g.x(0.3), g.y(0.3)).velocity(v0[0], v0[1]),
                ))
                .object(ObjectSpec::new(
                    class::BOX,
                    Shape::rectangle(0.2 * u, 0.13 * u),
                    tex(1, 21),
                    Motion::at(g.x(0.7), g.y(0.35)).rotation(-0.3, 0.0),
                ))
                .object(ObjectSpec::new(
                    class::STAR,
                    Shape::star(0.09 * u, 5, 0.3),
                    tex(2, 22),
                    Motion::at(g.x(0.55), g.y(0.7))
                        .velocity(v2[0], v2[1])
                        .rotation(0.0, if moving { 0.03 } else { 0.0 }),
                ))
                .object(ObjectSpec::new(
                    class::BLOB,
                    Shape::blob(0.08 * u, 23),
                    tex(3, 23),
                    Motion::at(g.x(0.25), g.y(0.72)),
                ))
            }
            Preset::Translation => b.camera(Camera::moving(
                Motion::at(centre[0], centre[1]).velocity(-0.37, 0.21),
            )),
            Preset::Rotation => b.object(ObjectSpec::new(
                class::BALL,
                Shape::circle(0.38 * u),
                tex(4, 30),
                Motion::at(centre[0], centre[1]).rotation(0.0, 0.03),
            )),
            Preset::Looming => b.object(ObjectSpec::new(
                class::BOX,
                Shape::rectangle(0.4 * u, 0.3 * u),
                tex(1, 31),
                Motion::at(centre[0], centre[1]).scaling(0.6, 0.8 / last),
            )),
            Preset::Zoom => {
                let foe = [g.x(0.6), g.y(0.4)];
                b.camera(
                    Camera::moving(Motion::at(foe[0], foe[1]).scaling(1.0, 0.5 / last))
                        .anchored(foe),
                )
                .object(ObjectSpec::new(
                    class::BOX,
                    Shape::rectangle(0.2 * u, 0.15 * u),
                    tex(1, 32),
                    Motion::at(g.x(0.3), g.y(0.6)),
                ))
                .object(ObjectSpec::new(
                    class::BALL,
                    Shape::circle(0.08 * u),
                    tex(0, 33),
                    Motion::at(g.x(0.75), g.y(0.3)),
                ))
            }
            Preset::Deforming => b.object(
                ObjectSpec::new(
                    class::BLOB,
                    Shape::blob(0.22 * u, 34),
                    tex(2, 34),
                    Motion::at(g.x(0.4), g.y(0.5)).velocity(0.2 * g.w / last, 0.0),
                )
                .with_deform(Deform::new(0.04 * u, 0.5 * u, 24.0)),
            ),
            Preset::Background => {
                let shadow = Shadow {
                    offset: [0.05 * u, 0.04 * u],
                    darkness: 0.55,
                };
                let r = 0.25 * u;
                b.object(
                    ObjectSpec::new(
                        class::BLOB,
                        Shape::blob(0.1 * u, 40),
                        tex(0, 40),
                        Motion::at(-r, g.y(0.3)).velocity((g.w + 2.0 * r) / last, 0.0),
                    )
                    .with_deform(Deform::new(0.015 * u, 0.3 * u, 20.0))
                    .with_shadow(shadow),
                )
                .object(
                    ObjectSpec::new(
                        class::BOX,
                        Shape::rectangle(0.22 * u, 0.14 * u),
                        tex(1, 41),
                        Motion::at(g.w + r, g.y(0.7)).velocity(-(g.w + 2.0 * r) / last, 0.0),
                    )
                    .with_shadow(shadow),
                )
                .object(
                    ObjectSpec::new(
                        class::BALL,
                        Shape::circle(0.07 * u),
                        tex(2, 42),
                        Motion::at(g.x(0.5), -r).velocity(0.1 * g.w / last, (g.h + 2.0 * r) / last),
                    )
                    .with_shadow(shadow),
                )
            }
            Preset::Tracking => b
                .object(ObjectSpec::new(
                    class::STAR,
                    Shape::star(0.1 * u, 6, 0.2),
                    tex(3, 50),
                    Motion::at(centre[0], centre[1])
                        .sway(0.3 * g.w, 0.25 * g.h, last)
                        .rotation(0.0, 0.05)
                        .scaling(1.0, -0.3 / last),
                ))
                .object(ObjectSpec::new(
                    class::PILLAR,
                    Shape::rectangle(0.06 * g.w, 0.5 * g.h),
                    pillar_texture(),
                    Motion::at(g.x(0.72), g.y(0.55)),
                )),
        };
        b.build()
    }
}
