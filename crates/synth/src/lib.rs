//! # synth: deterministic synthetic scenes with exact ground truth
//!
//! The demo's input, the golden tests' source and the test data of every
//! layer: a library crate of the layers above uses it only as a
//! dev-dependency.
//!
//! A [`Scene`] is a textured background (a continuous procedural function of
//! world coordinates), objects in depth order (outline and texture in their
//! own material frame, a similarity motion over time, optionally an exactly
//! invertible deformation and a cast shadow), a camera (a similarity over
//! time: pan, rotation, zoom), sensor noise and illumination change. Frames
//! are rendered by evaluating the scene at each pixel's image point, so the
//! ground truth is exact by construction:
//!
//! - **flow** ([`Scene::flow_into`]): the surface point at each pixel centre
//!   moved by its own motion and reprojected; a pure sub-pixel translation
//!   gives exactly the displacement. A validity mask marks points that leave
//!   the image or become occluded;
//! - **ids** ([`Frame::ids`]): the owner of each pixel centre (0 = background);
//! - **per-object truth** ([`ObjectTruth`]): visible and full boxes, coverage
//!   areas, visibility, centroid, class;
//! - **shadow mask** ([`Frame::shadow`]) when objects cast shadows.
//!
//! Randomness (textures, blob shapes, noise) is hashed from the seed and
//! coordinates with integer arithmetic ([`rng`]), so the same seed gives the
//! same bytes at any thread count; rows render in parallel.
//!
//! [`Preset`]s cover the thesis experiment battery (cases 1a-c, 2-6) and
//! scenes for flow, focus of expansion, background subtraction and tracking;
//! [`presets()`] lists them. [`Scene::sequence`] streams frames one at a time,
//! each with its flow to the next; [`write_sequence`] writes any scene in
//! the benchmark folder layouts ([`layout`]).
//!
//! # Example
//! ```
//! use synth::{Preset, PresetOptions};
//! let scene = Preset::Translation.scene(&PresetOptions::new().size(32, 24).frames(2))?;
//! let gt = scene.flow(0)?;
//! let [u, v] = gt.flow.get(10, 10);
//! assert!((u - 0.37).abs() < 1e-5 && (v + 0.21).abs() < 1e-5);
//! # Ok::<(), synth::SynthError>(())
//! ```

#![deny(missing_docs)]

pub mod error;
pub mod layout;
pub mod motion;
pub mod presets;
pub mod render;
pub mod rng;
pub mod scene;
pub mod shape;
pub mod texture;

pub use error::{Result, SynthError};
pub use layout::{
    DetectionNoise, FrameFormat, Layout, LayoutOptions, WrittenSummary, write_sequence,
    write_sequence_with,
};
pub use motion::{Deform, Motion, Similarity};
pub use presets::{Preset, PresetInfo, PresetOptions, presets};
pub use render::Sequence;
pub use rng::SplitMix64;
pub use scene::{
    Camera, Illumination, ObjectSpec, Scene, SceneBuilder, Shadow, class, class_name,
    default_background,
};
pub use shape::{Harmonic, Shape};
pub use texture::{NoiseTexture, Texture};

use imaging::{BoxF, FlowField, GrayImage, Image, Point2, RgbImage};

/// Ground truth of one object in one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectTruth {
    /// Object id (1-based, its value in [`Frame::ids`]).
    pub id: u8,
    /// Class id (see [`class`]).
    pub class: u16,
    /// Box of the pixels whose centre it owns (cell convention, see
    /// [`render`]); `None` when no pixel shows it.
    pub bbox_visible: Option<BoxF>,
    /// Box of the whole object, including parts outside the image or hidden.
    pub bbox_full: BoxF,
    /// Visible area in pixels (subsample coverage, occlusion removed).
    pub visible_area: f32,
    /// Area inside the image, ignoring occlusion by other objects.
    pub in_view_area: f32,
    /// Exact area of the whole object in pixels (shape area x scale^2).
    pub full_area: f32,
    /// `visible_area / full_area`, in `[0, 1]`.
    pub visibility: f32,
    /// Number of pixels in the id mask.
    pub pixels: usize,
    /// Mean of the owned pixel centres; `None` when not visible.
    pub centroid: Option<Point2>,
    /// Image position of the object's origin (visible or not).
    pub position: Point2,
}

/// Dense ground-truth flow from one frame to the next, with its validity mask.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowTruth {
    /// `(u, v)` per pixel, in pixels.
    pub flow: FlowField,
    /// 255 where the point stays visible in the next frame, 0 where it is
    /// occluded or leaves the image.
    pub valid: GrayImage,
}

impl FlowTruth {
    /// Zeroed buffers of size `width x height`.
    ///
    /// # Errors
    /// As [`Image::new`].
    pub fn new(width: usize, height: usize) -> Result<Self> {
        Ok(FlowTruth {
            flow: Image::new(width, height)?,
            valid: Image::new(width, height)?,
        })
    }
}

/// One rendered frame with its ground truth. Make one with
/// [`Scene::new_frame`] and refill it with [`Scene::render_frame_into`].
#[derive(Debug, Clone)]
pub struct Frame {
    /// Frame index.
    pub index: usize,
    /// The colour image.
    pub image: RgbImage,
    /// Owner of each pixel centre: 0 background, `i + 1` for object `i`.
    pub ids: GrayImage,
    /// 255 where a cast shadow darkens the visible background (present when
    /// the scene has shadows).
    pub shadow: Option<GrayImage>,
    /// Truth of every object of the scene (visible or not), by id.
    pub objects: Vec<ObjectTruth>,
    /// Flow to the next frame, filled by [`Scene::sequence`].
    pub flow: Option<FlowTruth>,
    /// Coverage-count scratch (rows x 2 objects).
    counts: Vec<u32>,
}
