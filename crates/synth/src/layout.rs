//! Writing a synthetic sequence to disk in the folder layouts of the
//! benchmarks (see `FORMATS.md`), so benchmark tools and Pursuit's own
//! readers take it as they take the real data.
//!
//! [`write_sequence`] renders one frame (and its flow, for Middlebury) at a
//! time and writes it to every requested layout before rendering the next,
//! so memory stays bounded whatever the length; every file is written
//! atomically (temporary file + rename). Layout roots: a single layout is
//! written directly into `out`; [`Layout::All`] writes each layout into
//! `out/<layout name>` (`middlebury`, `cdnet`, `otb`, `mot`, `masks`).
//! `<Seq>` below is [`LayoutOptions::name`]; `.jpg` frames become `.png`
//! with [`FrameFormat::Png`].
//!
//! - **Middlebury** (flow): `other-data/<Seq>/frameNN.png` (always PNG),
//!   numbered like Middlebury so that frame 10 -> 11 is the GT pair:
//!   `frame07..frame14` for 8 frames, `frame10, frame11` for a pair (the first
//!   number is `10 - min(3, frames - 2)`, beyond 99 the number just widens).
//!   `other-gt-flow/<Seq>/flowNN.flo`: the exact flow from frame NN to NN+1,
//!   for every consecutive pair, known everywhere (no 1e10 markers: the scene
//!   defines the motion of occluded points too), plus
//!   `occlusions/<Seq>/frameNN.png`, as Sintel: 255 where the point at frame
//!   NN is occluded in, or leaves, frame NN+1, 0 elsewhere.
//! - **CDnet** (background subtraction):
//!   `<category>/<Seq>/input/in%06d.jpg` from `in000001`,
//!   `groundtruth/gt%06d.png` (8-bit gray), `ROI.bmp` (8-bit, 255 inside the
//!   spatial ROI), optionally `ROI.jpg`, and `temporalROI.txt` (`first last`:
//!   the frames after the warm-up). GT values: 255 pixels owned by an object
//!   that moves in the world (static objects such as the pillar occluder are
//!   background, as CDnet labels parked cars, whatever the camera does); 50
//!   cast shadow on the background; 170 "unknown", a band of
//!   [`LayoutOptions::unknown_band`] pixels (Chebyshev distance, default 1)
//!   just outside every moving object, where the anti-aliased edge pixels are
//!   (CDnet marks object outlines the same way); 0 static; 85 outside the
//!   spatial ROI, and everywhere in warm-up frames (as CDnet's own frames
//!   before the temporal ROI).
//! - **OTB** (single object): `<Seq>/img/%04d.jpg` from `0001` and
//!   `groundtruth_rect.txt` (`x,y,w,h`, 1-based, via [`formats::write_otb`])
//!   for the target object [`LayoutOptions::target`]: its visible box (pixels
//!   of the id mask) when any pixel shows it, else its full box clipped to the
//!   image (hidden behind an occluder), else `0,0,0,0` (out of view). The OTB
//!   toolkit (`calcSeqErr.m`: `idx = sum(rect_anno > 0, 2) == 4`) leaves such
//!   rows out of the scores; [`formats::read_otb`] reads them as
//!   `(-1, -1, 0, 0)`.
//! - **MOTChallenge** (multi-object): `<Seq>/img1/%06d.jpg` from `000001`,
//!   `seqinfo.ini`, `gt/gt.txt` (`frame,id,x,y,w,h,flag,class,visibility`,
//!   1-based, sorted by id then frame, as MOT17), one row per object and
//!   frame while any part of it is inside the image: the full box (beyond the
//!   image edge and behind occluders too, as MOT annotates) and
//!   [`crate::ObjectTruth::visibility`]. Classes: every synthetic class
//!   maps to 1 (pedestrian, the class the MOT devkit scores) with flag 1,
//!   except [`class::PILLAR`], which maps to
//!   9 (occluder) with flag 0 (ignored). `det/det.txt`
//!   (`frame,-1,x,y,w,h,1,-1,-1,-1`) when [`LayoutOptions::detections`] is
//!   set: the GT boxes of flag-1 objects with at least one visible pixel,
//!   with seeded Gaussian noise and dropouts ([`DetectionNoise`]).
//! - **Masks** (DAVIS style): `<Seq>/JPEGImages/%05d.jpg` from `00000`,
//!   `Annotations/%05d.png` (palette PNG, index = object id, DAVIS palette)
//!   and `ids/%05d.png` (gray, pixel value = id); 0 is background.
//!
//! # Example
//! ```
//! use synth::{Layout, LayoutOptions, Preset, PresetOptions, write_sequence};
//! let scene = Preset::Battery1a.scene(&PresetOptions::new().size(32, 24).frames(3))?;
//! let dir = tempfile::tempdir().unwrap();
//! let summary = write_sequence(&scene, Layout::Otb, dir.path(), &LayoutOptions::new().name("ball"))?;
//! assert_eq!(summary.frames, 3);
//! assert_eq!(formats::read_otb(dir.path().join("ball/groundtruth_rect.txt"))?.len(), 3);
//! # Ok::<(), synth::SynthError>(())
//! ```

use std::io::Write;
use std::path::{Path, PathBuf};

use super::rng::{SplitMix64, gaussian_from_hash};
use super::scene::{Scene, class};
use super::{FlowTruth, Frame, ObjectSpec};
use crate::{Result, SynthError};
use formats::{
    MotLayout, MotRecord, encode_jpeg_rgb, save_bmp_gray, save_jpeg_rgb, save_png_gray,
    save_png_rgb, write_atomic_io, write_flo, write_mot, write_object_ids, write_otb,
    write_palette_ids,
};
use imaging::labels::{CDNET_MOTION, CDNET_OUTSIDE_ROI, CDNET_SHADOW, CDNET_STATIC, CDNET_UNKNOWN};
use imaging::{BoxF, GrayImage, Image, Rect, Rgb8};

/// A benchmark folder layout (see the [module docs](self) for the files).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Layout {
    /// Middlebury optical flow: frames, `.flo` GT, occlusion masks.
    Middlebury,
    /// ChangeDetection.net: input frames, GT labels, ROI, temporal ROI.
    Cdnet,
    /// OTB: frames and the target's boxes.
    Otb,
    /// MOTChallenge: frames, `gt.txt`, `seqinfo.ini`, optional `det.txt`.
    Mot,
    /// DAVIS-style object masks: frames, palette and gray id PNGs.
    Masks,
    /// Every layout above, each in `out/<name>`.
    All,
}

impl Layout {
    /// The single layouts, in the order [`Layout::All`] writes them.
    pub const SINGLE: [Layout; 5] = [
        Layout::Middlebury,
        Layout::Cdnet,
        Layout::Otb,
        Layout::Mot,
        Layout::Masks,
    ];

    /// Command-line name (`middlebury`, `cdnet`, `otb`, `mot`, `masks`, `all`);
    /// also the sub-folder of `out` that [`Layout::All`] writes this layout to.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Middlebury => "middlebury",
            Layout::Cdnet => "cdnet",
            Layout::Otb => "otb",
            Layout::Mot => "mot",
            Layout::Masks => "masks",
            Layout::All => "all",
        }
    }

    /// The layout called `name` (case-insensitive), if any.
    pub fn from_name(name: &str) -> Option<Layout> {
        Layout::SINGLE
            .into_iter()
            .chain([Layout::All])
            .find(|l| l.name().eq_ignore_ascii_case(name))
    }

    /// The single layouts this one stands for.
    pub fn parts(self) -> &'static [Layout] {
        match self {
            Layout::Middlebury => &Layout::SINGLE[0..1],
            Layout::Cdnet => &Layout::SINGLE[1..2],
            Layout::Otb => &Layout::SINGLE[2..3],
            Layout::Mot => &Layout::SINGLE[3..4],
            Layout::Masks => &Layout::SINGLE[4..5],
            Layout::All => &Layout::SINGLE,
        }
    }
}

impl std::fmt::Display for Layout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

impl std::str::FromStr for Layout {
    type Err = SynthError;
    fn from_str(s: &str) -> Result<Self> {
        Layout::from_name(s).ok_or_else(|| {
            SynthError::param(
                "layout",
                format!(
                    "unknown layout `{s}`; valid layouts: all, middlebury, cdnet, otb, mot, masks"
                ),
            )
        })
    }
}

/// File format of the frames of the CDnet, OTB, MOT and masks layouts
/// (Middlebury frames are always PNG).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrameFormat {
    /// JPEG (`.jpg`), as the benchmarks ship their frames.
    #[default]
    Jpeg,
    /// Lossless PNG (`.png`), for tests that need exact pixels.
    Png,
}

impl FrameFormat {
    fn ext(self) -> &'static str {
        match self {
            FrameFormat::Jpeg => "jpg",
            FrameFormat::Png => "png",
        }
    }
}

/// How `det/det.txt` detections are derived from the ground-truth boxes:
/// each box is dropped with probability `dropout`, else its centre is moved
/// by `N(0, sigma w)`, `N(0, sigma h)` and its size scaled by
/// `1 + N(0, sigma)` per side (clamped to at least 1 px). Random numbers
/// come from [`SplitMix64`] seeded with `seed`, in file order, so the same
/// options give the same file.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct DetectionNoise {
    /// Relative position and size noise (fraction of the box size).
    pub sigma: f32,
    /// Probability of missing a detection, in `[0, 1]`.
    pub dropout: f32,
    /// Seed of the noise.
    pub seed: u64,
}

impl DetectionNoise {
    /// Noise `sigma`, dropout probability `dropout`, seed `seed`.
    pub fn new(sigma: f32, dropout: f32, seed: u64) -> Self {
        DetectionNoise {
            sigma,
            dropout,
            seed,
        }
    }
    /// The ideal detector: the ground-truth boxes exactly, none missing.
    pub fn ideal() -> Self {
        DetectionNoise::new(0.0, 0.0, 0)
    }
}

impl Default for DetectionNoise {
    /// 5 % box noise, 10 % missed detections, seed 0.
    fn default() -> Self {
        DetectionNoise::new(0.05, 0.1, 0)
    }
}

/// Options of [`write_sequence`]; build with [`LayoutOptions::new`] and the
/// builder methods.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct LayoutOptions {
    /// Sequence name `<Seq>` (one path component), default `synth`.
    pub name: String,
    /// Frame file format, default JPEG.
    pub format: FrameFormat,
    /// JPEG quality 1..=100, default 95.
    pub jpeg_quality: u8,
    /// CDnet category folder, default `synthetic`.
    pub category: String,
    /// CDnet warm-up frames left out of `temporalROI.txt`; default
    /// `frames / 4`. Must be less than the number of frames.
    pub warmup: Option<usize>,
    /// CDnet spatial region of interest; default the whole image.
    pub roi: Option<Rect>,
    /// Width of the CDnet "unknown" (170) band outside moving objects, in
    /// pixels; default 1, 0 for none.
    pub unknown_band: usize,
    /// Also write CDnet's `ROI.jpg` (default true).
    pub roi_jpg: bool,
    /// OTB target object id (1-based), default 1.
    pub target: u8,
    /// MOT `det/det.txt` noise; `None` writes no detections. Default
    /// [`DetectionNoise::default`].
    pub detections: Option<DetectionNoise>,
    /// Frame rate written to `seqinfo.ini`, default 30.
    pub frame_rate: u32,
}

impl Default for LayoutOptions {
    fn default() -> Self {
        LayoutOptions {
            name: "synth".into(),
            format: FrameFormat::Jpeg,
            jpeg_quality: 95,
            category: "synthetic".into(),
            warmup: None,
            roi: None,
            unknown_band: 1,
            roi_jpg: true,
            target: 1,
            detections: Some(DetectionNoise::default()),
            frame_rate: 30,
        }
    }
}

impl LayoutOptions {
    /// The defaults (see the fields).
    pub fn new() -> Self {
        Self::default()
    }
    /// With sequence name `name`.
    pub fn name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }
    /// With frames written as `format`.
    pub fn format(mut self, format: FrameFormat) -> Self {
        self.format = format;
        self
    }
    /// With JPEG quality `q`.
    pub fn jpeg_quality(mut self, q: u8) -> Self {
        self.jpeg_quality = q;
        self
    }
    /// With CDnet category `category`.
    pub fn category(mut self, category: impl Into<String>) -> Self {
        self.category = category.into();
        self
    }
    /// With `n` CDnet warm-up frames.
    pub fn warmup(mut self, n: usize) -> Self {
        self.warmup = Some(n);
        self
    }
    /// With CDnet spatial ROI `roi`.
    pub fn roi(mut self, roi: Rect) -> Self {
        self.roi = Some(roi);
        self
    }
    /// With a CDnet unknown band of `px` pixels.
    pub fn unknown_band(mut self, px: usize) -> Self {
        self.unknown_band = px;
        self
    }
    /// Whether to write CDnet's `ROI.jpg`.
    pub fn roi_jpg(mut self, yes: bool) -> Self {
        self.roi_jpg = yes;
        self
    }
    /// With OTB target object `id`.
    pub fn target(mut self, id: u8) -> Self {
        self.target = id;
        self
    }
    /// With MOT detections (`None`: no `det/det.txt`).
    pub fn detections(mut self, noise: Option<DetectionNoise>) -> Self {
        self.detections = noise;
        self
    }
    /// With frame rate `fps` in `seqinfo.ini`.
    pub fn frame_rate(mut self, fps: u32) -> Self {
        self.frame_rate = fps;
        self
    }
}

/// What [`write_sequence`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WrittenSummary {
    /// Frames rendered.
    pub frames: usize,
    /// Files written.
    pub files: usize,
    /// Each layout written and its sequence folder (e.g. `out/otb/<Seq>`;
    /// for Middlebury the layout root holding `other-data`).
    pub roots: Vec<(Layout, PathBuf)>,
    /// Layouts of [`Layout::All`] that were skipped, and why (OTB when the
    /// scene has no target object).
    pub skipped: Vec<(Layout, String)>,
}

/// Writes `scene` into `out` in `layout`; see the [module docs](self).
///
/// # Errors
/// [`SynthError::InvalidParameter`] for an invalid sequence or category
/// name, a ROI outside the image or empty, a warm-up not shorter than the
/// sequence, a JPEG quality outside 1..=100, bad detection noise, or (for
/// [`Layout::Otb`]) a target id the scene does not have; [`FormatsError::Io`](formats::FormatsError::Io)
/// and encoding errors while writing.
pub fn write_sequence(
    scene: &Scene,
    layout: Layout,
    out: &Path,
    opts: &LayoutOptions,
) -> Result<WrittenSummary> {
    write_sequence_with(scene, layout, out, opts, |_| {})
}

/// [`write_sequence`], calling `progress(frames_done)` after each frame.
///
/// # Errors
/// As [`write_sequence`].
pub fn write_sequence_with(
    scene: &Scene,
    layout: Layout,
    out: &Path,
    opts: &LayoutOptions,
    mut progress: impl FnMut(usize),
) -> Result<WrittenSummary> {
    let n = scene.frames();
    validate(scene, layout, opts)?;
    let mut summary = WrittenSummary {
        frames: n,
        files: 0,
        roots: Vec::new(),
        skipped: Vec::new(),
    };
    let mut writers = Vec::new();
    for &part in layout.parts() {
        let base = if layout == Layout::All {
            out.join(part.name())
        } else {
            out.to_path_buf()
        };
        if part == Layout::Otb && usize::from(opts.target) > scene.objects().len() {
            summary.skipped.push((
                part,
                format!("the scene has no object {} to track", opts.target),
            ));
            continue;
        }
        let w = Writer::create(part, &base, scene, opts, &mut summary.files)?;
        summary.roots.push((part, w.root().to_path_buf()));
        writers.push(w);
    }
    let mut frame = scene.new_frame();
    let mut flow = if n > 1 && writers.iter().any(|w| matches!(w, Writer::Middlebury(_))) {
        Some(FlowTruth::new(scene.width(), scene.height())?)
    } else {
        None
    };
    let moving: Vec<bool> = std::iter::once(false)
        .chain(scene.objects().iter().map(is_moving))
        .collect();
    for t in 0..n {
        scene.render_frame_into(t, &mut frame)?;
        let fl = match &mut flow {
            Some(f) if t + 1 < n => {
                scene.flow_into(t, f.flow.as_mut(), f.valid.as_mut())?;
                Some(&*f)
            }
            _ => None,
        };
        let mut img = FrameImage {
            image: &frame.image,
            format: opts.format,
            quality: opts.jpeg_quality,
            jpeg: None,
        };
        for w in &mut writers {
            w.frame(&frame, fl, &mut img, &moving, &mut summary.files)?;
        }
        progress(t + 1);
    }
    for w in writers {
        w.finish(&mut summary.files)?;
    }
    Ok(summary)
}

/// Whether an object moves in the world (pose or shape changes over time).
fn is_moving(o: &ObjectSpec) -> bool {
    let m = &o.motion;
    m.velocity != [0.0; 2]
        || m.acceleration != [0.0; 2]
        || m.sway != [0.0; 2]
        || m.spin != 0.0
        || m.scale_rate != 0.0
        || o.deform.is_some_and(|d| d.amplitude != 0.0)
}

fn check_component(what: &'static str, s: &str) -> Result<()> {
    let ok = !s.is_empty()
        && s != "."
        && s != ".."
        && !s.contains(['/', '\\'])
        && Path::new(s).components().count() == 1;
    if ok {
        Ok(())
    } else {
        Err(SynthError::param(
            what,
            format!("`{s}` must be a single, non-empty folder name"),
        ))
    }
}

fn validate(scene: &Scene, layout: Layout, opts: &LayoutOptions) -> Result<()> {
    let parts = layout.parts();
    check_component("name", &opts.name)?;
    if !(1..=100).contains(&opts.jpeg_quality) {
        return Err(SynthError::param(
            "jpeg_quality",
            format!("must be in 1..=100, got {}", opts.jpeg_quality),
        ));
    }
    if parts.contains(&Layout::Cdnet) {
        check_component("category", &opts.category)?;
        let warmup = warmup(scene, opts);
        if warmup >= scene.frames() {
            return Err(SynthError::param(
                "warmup",
                format!(
                    "{warmup} warm-up frames leave none to evaluate in a {}-frame sequence",
                    scene.frames()
                ),
            ));
        }
        if let Some(r) = opts.roi {
            if r.width == 0 || r.height == 0 {
                return Err(SynthError::param("roi", "the ROI is empty"));
            }
            r.check_inside(scene.width(), scene.height())?;
        }
    }
    let objects = scene.objects().len();
    if layout == Layout::Otb && (opts.target == 0 || opts.target as usize > objects) {
        let has = match objects {
            0 => "the scene has no objects".to_string(),
            1 => "the scene has object 1 only".to_string(),
            n => format!("the scene has objects 1..={n}"),
        };
        return Err(SynthError::param(
            "target",
            format!("object {} does not exist: {has}", opts.target),
        ));
    }
    if opts.target == 0 {
        return Err(SynthError::param("target", "object ids start at 1"));
    }
    if parts.contains(&Layout::Mot)
        && let Some(d) = opts.detections
        && !(d.sigma.is_finite() && d.sigma >= 0.0 && (0.0..=1.0).contains(&d.dropout))
    {
        return Err(SynthError::param(
            "detections",
            format!(
                "sigma must be finite and >= 0 and dropout in [0, 1], got {} and {}",
                d.sigma, d.dropout
            ),
        ));
    }
    Ok(())
}

fn warmup(scene: &Scene, opts: &LayoutOptions) -> usize {
    opts.warmup.unwrap_or(scene.frames() / 4)
}

fn mkdir(dir: &Path) -> Result<()> {
    Ok(std::fs::create_dir_all(dir).map_err(|e| formats::FormatsError::io(dir, e))?)
}

/// The current frame's image, JPEG-encoded at most once for all layouts.
struct FrameImage<'a> {
    image: &'a Image<Rgb8>,
    format: FrameFormat,
    quality: u8,
    jpeg: Option<Vec<u8>>,
}

impl FrameImage<'_> {
    /// Writes the frame to `dir/<stem>.<ext>`.
    fn write(&mut self, dir: &Path, stem: &str, files: &mut usize) -> Result<()> {
        let path = dir.join(format!("{stem}.{}", self.format.ext()));
        match self.format {
            FrameFormat::Png => save_png_rgb(&path, self.image.as_ref())?,
            FrameFormat::Jpeg => {
                let bytes = match &self.jpeg {
                    Some(b) => b,
                    None => self
                        .jpeg
                        .insert(encode_jpeg_rgb(self.image.as_ref(), self.quality)?),
                };
                write_atomic_io(&path, |w| w.write_all(bytes))?;
            }
        }
        *files += 1;
        Ok(())
    }
}

#[derive(Debug)]
struct MiddleburyWriter {
    root: PathBuf,
    data: PathBuf,
    gt: PathBuf,
    occ: PathBuf,
    first: usize,
    scratch: GrayImage,
}

#[derive(Debug)]
struct CdnetWriter {
    root: PathBuf,
    input: PathBuf,
    gt: PathBuf,
    /// First evaluated frame number (1-based).
    first: usize,
    roi: GrayImage,
    band: usize,
    labels: GrayImage,
    motion: GrayImage,
    dilated: GrayImage,
}

#[derive(Debug)]
struct OtbWriter {
    root: PathBuf,
    img: PathBuf,
    target: u8,
    width: f32,
    height: f32,
    boxes: Vec<BoxF>,
}

#[derive(Debug)]
struct MotWriter {
    root: PathBuf,
    img: PathBuf,
    /// Ground-truth records in frame order, sorted by (id, frame) at the end.
    gt: Vec<MotRecord>,
    det: Option<(DetectionNoise, SplitMix64, Vec<MotRecord>)>,
}

#[derive(Debug)]
struct MasksWriter {
    root: PathBuf,
    img: PathBuf,
    ann: PathBuf,
    ids_dir: PathBuf,
    ids: Image<u16>,
}

#[derive(Debug)]
enum Writer {
    Middlebury(MiddleburyWriter),
    Cdnet(CdnetWriter),
    Otb(OtbWriter),
    Mot(MotWriter),
    Masks(MasksWriter),
}

impl Writer {
    /// Creates the folders and writes the per-sequence files known upfront.
    fn create(
        part: Layout,
        base: &Path,
        scene: &Scene,
        opts: &LayoutOptions,
        files: &mut usize,
    ) -> Result<Writer> {
        let (w, h, n) = (scene.width(), scene.height(), scene.frames());
        let seq = &opts.name;
        Ok(match part {
            Layout::Middlebury => {
                let data = base.join("other-data").join(seq);
                let gt = base.join("other-gt-flow").join(seq);
                let occ = base.join("occlusions").join(seq);
                for d in [&data, &gt, &occ] {
                    mkdir(d)?;
                }
                Writer::Middlebury(MiddleburyWriter {
                    root: base.to_path_buf(),
                    data,
                    gt,
                    occ,
                    first: 10 - 3.min(n.saturating_sub(2)),
                    scratch: Image::new(w, h)?,
                })
            }
            Layout::Cdnet => {
                let root = base.join(&opts.category).join(seq);
                let (input, gt) = (root.join("input"), root.join("groundtruth"));
                mkdir(&input)?;
                mkdir(&gt)?;
                let r = opts.roi.unwrap_or(Rect::new(0, 0, w, h));
                let roi = Image::from_fn(w, h, |x, y| {
                    let inside = x >= r.x && x < r.x + r.width && y >= r.y && y < r.y + r.height;
                    if inside { 255u8 } else { 0 }
                })?;
                save_bmp_gray(root.join("ROI.bmp"), roi.as_ref())?;
                *files += 1;
                if opts.roi_jpg {
                    let rgb = roi.map(|v| [v; 3]);
                    save_jpeg_rgb(root.join("ROI.jpg"), rgb.as_ref(), opts.jpeg_quality)?;
                    *files += 1;
                }
                let first = warmup(scene, opts) + 1;
                write_atomic_io(root.join("temporalROI.txt"), |f| writeln!(f, "{first} {n}"))?;
                *files += 1;
                Writer::Cdnet(CdnetWriter {
                    root,
                    input,
                    gt,
                    first,
                    roi,
                    band: opts.unknown_band,
                    labels: Image::new(w, h)?,
                    motion: Image::new(w, h)?,
                    dilated: Image::new(w, h)?,
                })
            }
            Layout::Otb => {
                let root = base.join(seq);
                let img = root.join("img");
                mkdir(&img)?;
                Writer::Otb(OtbWriter {
                    root,
                    img,
                    target: opts.target,
                    width: w as f32,
                    height: h as f32,
                    boxes: Vec::with_capacity(n),
                })
            }
            Layout::Mot => {
                let root = base.join(seq);
                let img = root.join("img1");
                mkdir(&img)?;
                mkdir(&root.join("gt"))?;
                let ext = opts.format.ext();
                let fps = opts.frame_rate;
                write_atomic_io(root.join("seqinfo.ini"), |f| {
                    write!(
                        f,
                        "[Sequence]\nname={seq}\nimDir=img1\nframeRate={fps}\nseqLength={n}\n\
                         imWidth={w}\nimHeight={h}\nimExt=.{ext}\n"
                    )
                })?;
                *files += 1;
                let det = opts
                    .detections
                    .map(|d| (d, SplitMix64::new(d.seed), Vec::new()));
                if det.is_some() {
                    mkdir(&root.join("det"))?;
                }
                Writer::Mot(MotWriter {
                    root,
                    img,
                    gt: Vec::new(),
                    det,
                })
            }
            Layout::Masks | Layout::All => {
                let root = base.join(seq);
                let (img, ann, ids_dir) = (
                    root.join("JPEGImages"),
                    root.join("Annotations"),
                    root.join("ids"),
                );
                for d in [&img, &ann, &ids_dir] {
                    mkdir(d)?;
                }
                Writer::Masks(MasksWriter {
                    root,
                    img,
                    ann,
                    ids_dir,
                    ids: Image::new(w, h)?,
                })
            }
        })
    }

    fn root(&self) -> &Path {
        match self {
            Writer::Middlebury(m) => &m.root,
            Writer::Cdnet(c) => &c.root,
            Writer::Otb(o) => &o.root,
            Writer::Mot(m) => &m.root,
            Writer::Masks(m) => &m.root,
        }
    }

    fn frame(
        &mut self,
        f: &Frame,
        flow: Option<&FlowTruth>,
        img: &mut FrameImage<'_>,
        moving: &[bool],
        files: &mut usize,
    ) -> Result<()> {
        let t = f.index;
        match self {
            Writer::Middlebury(m) => {
                let num = m.first + t;
                save_png_rgb(m.data.join(format!("frame{num:02}.png")), f.image.as_ref())?;
                *files += 1;
                if let Some(fl) = flow {
                    write_flo(m.gt.join(format!("flow{num:02}.flo")), fl.flow.as_ref())?;
                    for (o, &v) in m.scratch.as_mut_slice().iter_mut().zip(fl.valid.as_slice()) {
                        *o = if v == 0 { 255 } else { 0 };
                    }
                    save_png_gray(m.occ.join(format!("frame{num:02}.png")), m.scratch.as_ref())?;
                    *files += 2;
                }
            }
            Writer::Cdnet(c) => {
                let num = t + 1;
                img.write(&c.input, &format!("in{num:06}"), files)?;
                c.label(f, moving, num);
                save_png_gray(c.gt.join(format!("gt{num:06}.png")), c.labels.as_ref())?;
                *files += 1;
            }
            Writer::Otb(o) => {
                img.write(&o.img, &format!("{:04}", t + 1), files)?;
                let truth = &f.objects[o.target as usize - 1];
                let b = truth.bbox_visible.or_else(|| {
                    let b = truth.bbox_full;
                    let (x0, y0) = (b.x.max(0.0), b.y.max(0.0));
                    let (x1, y1) = ((b.x + b.w).min(o.width), (b.y + b.h).min(o.height));
                    (x1 > x0 && y1 > y0).then(|| BoxF::new(x0, y0, x1 - x0, y1 - y0))
                });
                // Absent: written as 0,0,0,0 (1-based), see the module docs.
                o.boxes
                    .push(b.unwrap_or_else(|| BoxF::new(-1.0, -1.0, 0.0, 0.0)));
            }
            Writer::Mot(m) => {
                let frame = t as u32 + 1;
                img.write(&m.img, &format!("{frame:06}"), files)?;
                for o in f.objects.iter().filter(|o| o.in_view_area > 0.0) {
                    let pillar = o.class == class::PILLAR;
                    let rec = MotRecord {
                        frame,
                        id: o.id as i64,
                        bbox: o.bbox_full,
                        conf: if pillar { 0.0 } else { 1.0 },
                        class: Some(if pillar { 9 } else { 1 }),
                        visibility: Some(o.visibility),
                    };
                    m.gt.push(rec);
                    if let Some((noise, rng, det)) = &mut m.det
                        && !pillar
                        && o.pixels > 0
                        && let Some(b) = noisy_box(o.bbox_full, noise, rng)
                    {
                        det.push(MotRecord::new(frame, -1, b, 1.0));
                    }
                }
            }
            Writer::Masks(m) => {
                let stem = format!("{t:05}");
                img.write(&m.img, &stem, files)?;
                for (o, &v) in m.ids.as_mut_slice().iter_mut().zip(f.ids.as_slice()) {
                    *o = v as u16;
                }
                write_palette_ids(m.ann.join(format!("{stem}.png")), m.ids.as_ref())?;
                write_object_ids(m.ids_dir.join(format!("{stem}.png")), m.ids.as_ref())?;
                *files += 2;
            }
        }
        Ok(())
    }

    fn finish(self, files: &mut usize) -> Result<()> {
        match self {
            Writer::Otb(o) => {
                write_otb(o.root.join("groundtruth_rect.txt"), &o.boxes)?;
                *files += 1;
            }
            Writer::Mot(mut m) => {
                m.gt.sort_by_key(|r| (r.id, r.frame));
                write_mot(
                    m.root.join("gt").join("gt.txt"),
                    &m.gt,
                    MotLayout::GroundTruth,
                )?;
                *files += 1;
                if let Some((_, _, det)) = m.det {
                    write_mot(m.root.join("det").join("det.txt"), &det, MotLayout::Results)?;
                    *files += 1;
                }
            }
            _ => {}
        }
        Ok(())
    }
}

/// A ground-truth box with detection noise, or `None` when dropped.
fn noisy_box(b: BoxF, noise: &DetectionNoise, rng: &mut SplitMix64) -> Option<BoxF> {
    if noise.dropout > 0.0 && rng.next_f64() < noise.dropout as f64 {
        return None;
    }
    if noise.sigma == 0.0 {
        return Some(b);
    }
    let mut g = || gaussian_from_hash(rng.next_u64()) * noise.sigma;
    let (cx, cy) = b.center();
    let (cx, cy) = (cx + g() * b.w, cy + g() * b.h);
    let (w, h) = ((b.w * (1.0 + g())).max(1.0), (b.h * (1.0 + g())).max(1.0));
    Some(BoxF::from_center(cx, cy, w, h))
}

impl CdnetWriter {
    /// Fills `self.labels` with the CDnet GT of frame `number` (1-based).
    fn label(&mut self, f: &Frame, moving: &[bool], number: usize) {
        if number < self.first {
            self.labels.as_mut_slice().fill(CDNET_OUTSIDE_ROI);
            return;
        }
        let (w, h) = (f.ids.width(), f.ids.height());
        for (m, &id) in self.motion.as_mut_slice().iter_mut().zip(f.ids.as_slice()) {
            *m = u8::from(moving.get(id as usize).copied().unwrap_or(false));
        }
        // Separable dilation of the motion mask by a (2 band + 1)^2 square:
        // rows into `dilated`, then columns while labelling.
        let b = self.band;
        for y in 0..h {
            let src = self.motion.row(y);
            let dst = self.dilated.row_mut(y);
            for (x, d) in dst.iter_mut().enumerate() {
                let (lo, hi) = (x.saturating_sub(b), (x + b).min(w - 1));
                *d = src[lo..=hi].iter().copied().max().unwrap_or(0);
            }
        }
        let dilated = &self.dilated;
        for (y, out) in self.labels.as_mut_slice().chunks_exact_mut(w).enumerate() {
            let (lo, hi) = (y.saturating_sub(b), (y + b).min(h - 1));
            let roi = self.roi.row(y);
            let mot = self.motion.row(y);
            let sh = f.shadow.as_ref().map(|s| s.row(y));
            for x in 0..w {
                let near = (lo..=hi).any(|yy| dilated.row(yy)[x] != 0);
                out[x] = if roi[x] == 0 {
                    CDNET_OUTSIDE_ROI
                } else if mot[x] != 0 {
                    CDNET_MOTION
                } else if near {
                    CDNET_UNKNOWN
                } else if sh.is_some_and(|s| s[x] != 0) {
                    CDNET_SHADOW
                } else {
                    CDNET_STATIC
                };
            }
        }
    }
}
