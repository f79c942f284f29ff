//! Masks: ChangeDetection.net (CDnet 2014) results and ground truth, and
//! object-id masks (plain id PNGs and DAVIS palette PNGs).

use std::path::{Path, PathBuf};

use crate::error::{FormatsError, Result};
use crate::image_file::{PngLayout, RawPng, load_gray, read_png_raw, write_png_rows};
use imaging::image::{Image, ImageRef};
use imaging::labels::{
    BACKGROUND, CDNET_MOTION, CDNET_OUTSIDE_ROI, CDNET_SHADOW, CDNET_STATIC, CDNET_UNKNOWN,
    FOREGROUND, SHADOW,
};

/// Path of the CDnet result mask of frame `number`: `dir/bin%06d.png`.
pub fn cdnet_result_path(dir: impl AsRef<Path>, number: u64) -> PathBuf {
    dir.as_ref().join(format!("bin{number:06}.png"))
}

/// Writes a CDnet result mask `dir/bin%06d.png` (numbered like the input
/// frame, e.g. `in000470.jpg` -> `bin000470.png`), atomically.
///
/// The mask is mapped as: 0 -> 0 (background); 127
/// ([`imaging::labels::SHADOW`]) -> 127 when `keep_shadows`, else 0 (CDnet
/// counts shadows as background); any other value -> 255 (foreground).
/// Returns the path written.
///
/// # Errors
/// [`FormatsError::Io`] if `dir` is missing or not writable.
pub fn write_cdnet_result(
    dir: impl AsRef<Path>,
    number: u64,
    mask: ImageRef<'_, u8>,
    keep_shadows: bool,
) -> Result<PathBuf> {
    let path = cdnet_result_path(dir, number);
    let shadow = if keep_shadows { SHADOW } else { BACKGROUND };
    write_png_rows(
        &path,
        mask.width(),
        mask.height(),
        PngLayout::Gray8,
        |y, b| {
            b.extend(mask.row(y).iter().map(|&v| match v {
                BACKGROUND => BACKGROUND,
                SHADOW => shadow,
                _ => FOREGROUND,
            }))
        },
    )?;
    Ok(path)
}

/// The CDnet ground-truth labels (`groundtruth/gt%06d.png`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CdnetLabel {
    /// 0: static background.
    Static,
    /// 50: hard shadow (counted as background).
    Shadow,
    /// 85: outside the region of interest (not evaluated).
    OutsideRoi,
    /// 170: unknown motion, usually object borders (not evaluated).
    Unknown,
    /// 255: moving object.
    Motion,
}

impl CdnetLabel {
    /// The label of a GT pixel value; values other than 0/50/85/170/255
    /// (which CDnet does not use) map to the nearest label.
    pub fn from_value(v: u8) -> Self {
        match v {
            0..=24 => CdnetLabel::Static,
            25..=67 => CdnetLabel::Shadow,
            68..=127 => CdnetLabel::OutsideRoi,
            128..=212 => CdnetLabel::Unknown,
            _ => CdnetLabel::Motion,
        }
    }

    /// The pixel value CDnet uses for this label.
    pub fn value(self) -> u8 {
        match self {
            CdnetLabel::Static => CDNET_STATIC,
            CdnetLabel::Shadow => CDNET_SHADOW,
            CdnetLabel::OutsideRoi => CDNET_OUTSIDE_ROI,
            CdnetLabel::Unknown => CDNET_UNKNOWN,
            CdnetLabel::Motion => CDNET_MOTION,
        }
    }

    /// Whether CDnet scores this pixel (static, shadow or motion).
    pub fn is_evaluated(self) -> bool {
        matches!(
            self,
            CdnetLabel::Static | CdnetLabel::Shadow | CdnetLabel::Motion
        )
    }
}

/// Reads a CDnet ground-truth PNG as its gray values (0, 50, 85, 170, 255;
/// CDnet stores them as a gray palette, which decodes to the same values).
/// Interpret pixels with [`CdnetLabel::from_value`].
///
/// # Errors
/// As [`crate::load_gray`].
pub fn read_cdnet_gt(path: impl AsRef<Path>) -> Result<Image<u8>> {
    load_gray(path)
}

/// Reads a CDnet `ROI.bmp` (or `ROI.jpg`) as a binary mask: 255 inside the
/// region of interest (pixel > 127), 0 outside.
///
/// # Errors
/// As [`crate::load_gray`].
pub fn read_cdnet_roi(path: impl AsRef<Path>) -> Result<Image<u8>> {
    Ok(load_gray(path)?.map(|v| if v > 127 { 255 } else { 0 }))
}

/// CDnet's `temporalROI.txt`: the first and last evaluated frame numbers (inclusive).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TemporalRoi {
    /// First evaluated frame number.
    pub first: u64,
    /// Last evaluated frame number.
    pub last: u64,
}

impl TemporalRoi {
    /// Whether frame `number` is evaluated.
    pub fn contains(&self, number: u64) -> bool {
        (self.first..=self.last).contains(&number)
    }

    /// Parses the text of a `temporalROI.txt` (two integers separated by
    /// white space); `path` only names it in errors.
    ///
    /// # Errors
    /// [`FormatsError::Format`] unless there are exactly two integers with `first <= last`.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let bad = |why: &str| FormatsError::Format {
            path: path.to_path_buf(),
            reason: format!("line 1: {why} (expected `first last`)"),
        };
        let nums: Vec<&str> = text.split_whitespace().collect();
        let [a, b] = nums[..] else {
            return Err(bad("need exactly two numbers"));
        };
        let first = a.parse().map_err(|_| bad("not an integer"))?;
        let last = b.parse().map_err(|_| bad("not an integer"))?;
        if first > last {
            return Err(bad("first frame after last"));
        }
        Ok(TemporalRoi { first, last })
    }

    /// Reads a `temporalROI.txt` file.
    ///
    /// # Errors
    /// [`FormatsError::Io`], or as [`TemporalRoi::parse`].
    pub fn read(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| FormatsError::io(path, e))?;
        Self::parse(&text, path)
    }
}

/// One CDnet video folder: `input/in%06d.jpg`, `groundtruth/gt%06d.png`,
/// `ROI.bmp` and `temporalROI.txt`.
#[derive(Debug, Clone)]
pub struct CdnetVideo {
    /// The video folder (e.g. `dataset/baseline/highway`).
    pub root: PathBuf,
    /// Evaluated frame range.
    pub temporal_roi: TemporalRoi,
    /// Spatial region of interest (255 inside), if `ROI.bmp` exists.
    pub roi: Option<Image<u8>>,
}

impl CdnetVideo {
    /// Reads `temporalROI.txt` and `ROI.bmp` of a video folder.
    ///
    /// # Errors
    /// Errors of [`TemporalRoi::read`] and [`read_cdnet_roi`].
    pub fn open(root: impl AsRef<Path>) -> Result<Self> {
        let root = root.as_ref().to_path_buf();
        let temporal_roi = TemporalRoi::read(root.join("temporalROI.txt"))?;
        let roi_path = root.join("ROI.bmp");
        let roi = if roi_path.exists() {
            Some(read_cdnet_roi(&roi_path)?)
        } else {
            None
        };
        Ok(CdnetVideo {
            root,
            temporal_roi,
            roi,
        })
    }

    /// The input folder `root/input`.
    pub fn input_dir(&self) -> PathBuf {
        self.root.join("input")
    }

    /// Path of the ground truth of frame `number`: `root/groundtruth/gt%06d.png`.
    pub fn gt_path(&self, number: u64) -> PathBuf {
        self.root
            .join("groundtruth")
            .join(format!("gt{number:06}.png"))
    }

    /// Reads the ground truth of frame `number`.
    ///
    /// # Errors
    /// As [`read_cdnet_gt`].
    pub fn read_gt(&self, number: u64) -> Result<Image<u8>> {
        read_cdnet_gt(self.gt_path(number))
    }

    /// The spatial ROI fitted to `width x height` frames (255 inside): the
    /// top-left part of `ROI.bmp` when it is larger (CDnet's
    /// cameraJitter/traffic ships a 352x240 ROI for 320x240 frames), padded
    /// with 0 (outside) when smaller, all 255 when there is no `ROI.bmp`.
    ///
    /// # Errors
    /// [`ImagingError::ZeroSize`](imaging::ImagingError::ZeroSize) for a zero size.
    pub fn roi_for(&self, width: usize, height: usize) -> Result<Image<u8>> {
        Ok(match &self.roi {
            Some(r) => Image::from_fn(width, height, |x, y| {
                if x < r.width() && y < r.height() {
                    r.get(x, y)
                } else {
                    0
                }
            }),
            None => Image::filled(width, height, 255),
        }?)
    }
}

/// The DAVIS / PASCAL VOC colour palette: entry `i` (`3 i..3 i + 3`) is the
/// colour of object `i` (index 0 black, 1 (128, 0, 0), 2 (0, 128, 0), ...),
/// built by spreading the bits of `i` over the high bits of R, G and B.
pub fn davis_palette() -> [u8; 768] {
    let mut pal = [0u8; 768];
    for i in 0..256usize {
        let (mut r, mut g, mut b) = (0u8, 0u8, 0u8);
        let mut c = i;
        for j in 0..8 {
            r |= ((c & 1) as u8) << (7 - j);
            g |= (((c >> 1) & 1) as u8) << (7 - j);
            b |= (((c >> 2) & 1) as u8) << (7 - j);
            c >>= 3;
        }
        pal[3 * i..3 * i + 3].copy_from_slice(&[r, g, b]);
    }
    pal
}

fn raw_to_ids(raw: RawPng, path: &Path) -> Result<Image<u16>> {
    Ok(match raw.color {
        png::ColorType::Indexed | png::ColorType::Grayscale => {
            Image::from_vec(raw.width, raw.height, raw.samples)
        }
        png::ColorType::GrayscaleAlpha => Image::from_vec(
            raw.width,
            raw.height,
            raw.samples.chunks_exact(2).map(|c| c[0]).collect(),
        ),
        other => {
            return Err(FormatsError::Format {
                path: path.to_path_buf(),
                reason: format!("object-id masks are gray or palette PNGs, this one is {other:?}"),
            });
        }
    }?)
}

/// Reads an object-id mask: the palette index of a palette PNG (DAVIS
/// format; the colours are ignored) or the value of a gray PNG (8 or 16
/// bit; 0 = background).
///
/// # Errors
/// [`FormatsError::Io`], [`FormatsError::Decode`], and
/// [`FormatsError::Format`] for colour (RGB) PNGs, whose colours are not ids.
pub fn read_object_ids(path: impl AsRef<Path>) -> Result<Image<u16>> {
    let path = path.as_ref();
    raw_to_ids(read_png_raw(path)?, path)
}

/// Writes an object-id mask as a gray PNG (8-bit when every id is <= 255,
/// else 16-bit), atomically.
///
/// # Errors
/// As [`crate::save_png_gray`].
pub fn write_object_ids(path: impl AsRef<Path>, ids: ImageRef<'_, u16>) -> Result<()> {
    let wide = ids.rows().any(|r| r.iter().any(|&v| v > 255));
    let layout = if wide {
        PngLayout::Gray16
    } else {
        PngLayout::Gray8
    };
    write_png_rows(path.as_ref(), ids.width(), ids.height(), layout, |y, b| {
        if wide {
            b.extend(ids.row(y).iter().flat_map(|v| v.to_be_bytes()));
        } else {
            b.extend(ids.row(y).iter().map(|&v| v as u8));
        }
    })
}

/// Writes an object-id mask as a DAVIS palette PNG (index = id, colours from
/// [`davis_palette`]), atomically.
///
/// # Errors
/// [`FormatsError::InvalidParameter`] if an id exceeds 255; as
/// [`crate::save_png_gray`].
pub fn write_palette_ids(path: impl AsRef<Path>, ids: ImageRef<'_, u16>) -> Result<()> {
    if let Some(v) = ids.rows().flat_map(|r| r.iter()).find(|&&v| v > 255) {
        return Err(FormatsError::param(
            "ids",
            format!("palette PNGs hold ids 0..=255, found {v}"),
        ));
    }
    let pal = davis_palette();
    write_png_rows(
        path.as_ref(),
        ids.width(),
        ids.height(),
        PngLayout::Indexed(&pal),
        |y, b| b.extend(ids.row(y).iter().map(|&v| v as u8)),
    )
}

/// Reads the per-object binary masks of one frame and merges them into an
/// id mask: for each `(id, path)`, pixels > 127 of that mask get `id`
/// (later entries win where masks overlap). This reads the DAVIS 2017
/// layout that stores `Annotations/<001, 002, ...>/<frame>.png`.
///
/// # Errors
/// [`FormatsError::InvalidParameter`] for an empty list,
/// [`ImagingError::SizeMismatch`](imaging::ImagingError::SizeMismatch) if the masks differ in size; read errors.
pub fn merge_binary_masks(masks: &[(u16, PathBuf)]) -> Result<Image<u16>> {
    let mut out: Option<Image<u16>> = None;
    for (id, path) in masks {
        let m = load_gray(path)?;
        let ids = out.get_or_insert_with(|| Image::zeros_like(m.as_ref()));
        m.as_ref().expect_dims(ids.dims(), "object mask")?;
        for (o, &v) in ids.as_mut_slice().iter_mut().zip(m.as_slice()) {
            if v > 127 {
                *o = *id;
            }
        }
    }
    out.ok_or_else(|| FormatsError::param("masks", "no object masks given"))
}

/// The object folders of a per-object annotation folder: numeric sub-folder
/// names (`001`, `002`, ...) as ids, sorted by id.
///
/// # Errors
/// [`FormatsError::Io`] if the folder cannot be listed.
pub fn object_folders(annotations: impl AsRef<Path>) -> Result<Vec<(u16, PathBuf)>> {
    let dir = annotations.as_ref();
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).map_err(|e| FormatsError::io(dir, e))? {
        let p = e.map_err(|e| FormatsError::io(dir, e))?.path();
        if let Some(id) = p
            .file_name()
            .and_then(|n| n.to_str())
            .filter(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
            .and_then(|n| n.parse().ok())
            .filter(|_| p.is_dir())
        {
            out.push((id, p));
        }
    }
    out.sort();
    Ok(out)
}
