//! The shared post-processing stage of every detector's mask (median
//! filter, opening, closing, minimum blob area, hole filling) and blob
//! extraction (connected components with centroid, area and box), which is
//! what the survey says a detector outputs.
//!
//! Built from `imaging`'s kernels (`morphology::{MorphWorkspace,
//! HoleFiller}`, `components::{remove_small_blobs_into,
//! connected_components_into}`) and one of its own: the median of a 0/255
//! mask is a majority vote, counted with running box sums (the same output
//! as `filter::median_blur_into`, which the tests check). Buffers and
//! workspaces live in [`PostProcess`] and are reused from frame to frame:
//! no allocation per frame once the frame size is known.

use crate::error::{Result, param};
use crate::{MaskStage, SHADOW};
use imaging::components::{BlobStats, ComponentsScratch, Connectivity};
use imaging::morphology::{HoleFiller, MorphWorkspace, StructuringElement};
use imaging::{Image, ImageMut, ImageRef, Point2, Rect};
use rayon::prelude::*;

/// Parameters of [`PostProcess`]. Every step can be switched off (size 0).
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub struct PostParams {
    /// Median filter size (odd, 1..=255; 0 = off). Default 3, the survey's 3x3.
    pub median: usize,
    /// Opening with a `open x open` square (removes specks thinner than it;
    /// 0 = off). Default 0: after the median, a 3x3 opening mostly erodes
    /// thin true objects.
    pub open: usize,
    /// Closing with a `close x close` square (bridges gaps smaller than it;
    /// 0 = off). Default 5: on CDnet it rejoins the parts of a vehicle that
    /// the background colour splits (sample-consensus, highway F 0.975 with
    /// 3 -> 0.986 with 5; traffic 0.690 -> 0.698). As OpenCV's closing, an
    /// object within `close / 2` pixels of the image border grows to it.
    pub close: usize,
    /// Blobs (8-connected) under this many pixels are removed (0 = off). Default 15.
    pub min_area: usize,
    /// Fill background regions not connected (4-connected) to the image
    /// border. Default true: detectors miss the inside of uniform objects
    /// (CDnet traffic F 0.698 -> 0.736 with the 5x5 closing); it also fills
    /// a gap fully enclosed by two touching objects, which is rare.
    pub fill_holes: bool,
    /// Shadow pixels ([`SHADOW`], 127) become background before the steps
    /// (CDnet counts shadows as background). With `false` the steps run on
    /// the foreground and the shadow labels are put back where the cleaned
    /// mask is background. Default true.
    pub shadow_as_background: bool,
}

impl Default for PostParams {
    fn default() -> Self {
        PostParams {
            median: 3,
            open: 0,
            close: 5,
            min_area: 15,
            fill_holes: true,
            shadow_as_background: true,
        }
    }
}

impl PostParams {
    /// Every step off: the stage leaves 0/255 masks unchanged (shadows kept).
    pub fn off() -> Self {
        PostParams {
            median: 0,
            open: 0,
            close: 0,
            min_area: 0,
            fill_holes: false,
            shadow_as_background: false,
        }
    }

    /// Sets one parameter from `key=value` text (the CLI's `--post`).
    ///
    /// # Errors
    /// `InvalidParameter` naming the key for an unknown key or a bad value.
    pub fn set(&mut self, key: &str, value: &str) -> Result<()> {
        let num = |v: &str| {
            v.trim().parse::<usize>().map_err(|_| {
                param(
                    "post",
                    format!("`{key}` needs a non-negative integer, got `{v}`"),
                )
            })
        };
        let flag = |v: &str| match v.trim() {
            "true" | "1" | "yes" | "on" => Ok(true),
            "false" | "0" | "no" | "off" => Ok(false),
            _ => Err(param(
                "post",
                format!("`{key}` needs true or false, got `{v}`"),
            )),
        };
        match key {
            "median" => self.median = num(value)?,
            "open" => self.open = num(value)?,
            "close" => self.close = num(value)?,
            "min_area" => self.min_area = num(value)?,
            "fill_holes" => self.fill_holes = flag(value)?,
            "shadow_as_background" => self.shadow_as_background = flag(value)?,
            _ => {
                return Err(param(
                    "post",
                    format!(
                        "unknown key `{key}` (valid: median, open, close, min_area, fill_holes, shadow_as_background)"
                    ),
                ));
            }
        }
        Ok(())
    }

    fn validate(&self) -> Result<()> {
        if self.median != 0 && (self.median.is_multiple_of(2) || self.median > 255) {
            return Err(param("median", "must be 0 (off) or odd and at most 255"));
        }
        if self.open > 255 || self.close > 255 {
            return Err(param("open", "element sizes must be at most 255"));
        }
        Ok(())
    }
}

/// One blob of a cleaned mask: an 8-connected foreground (255) component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blob {
    /// 1-based label, in the order of imaging's labeller (the same labels
    /// as OpenCV's `connectedComponentsWithStats`).
    pub id: u32,
    /// Mean pixel position (0-based pixel centres).
    pub centroid: Point2,
    /// Pixel count.
    pub area: usize,
    /// Tightest box holding the blob.
    pub bbox: Rect,
}

impl Blob {
    fn from_stats(id: usize, s: &BlobStats) -> Self {
        Blob {
            id: id as u32,
            centroid: s.centroid(),
            area: s.area,
            bbox: s.bbox,
        }
    }
}

/// The post-processing stage: median, opening, closing, minimum area, hole
/// filling in that order, on a 0/255 mask; a [`MaskStage`], so
/// `Pipeline::new(detector, PostProcess::new(p)?)` cleans any detector.
///
/// # Example
/// ```
/// use detection::MaskStage;
/// use detection::postprocess::{PostParams, PostProcess};
/// let mut m = imaging::Image::<u8>::new(20, 20)?;
/// for y in 5..11 { for x in 5..12 { m.set(x, y, 255); } }
/// m.set(8, 8, 0); // a pinhole
/// m.set(17, 17, 255); // a speck
/// let mut post = PostProcess::new(PostParams::default())?;
/// post.process(m.as_mut())?;
/// assert_eq!((m.get(8, 8), m.get(17, 17)), (255, 0));
/// let blobs = post.blobs(m.as_ref())?;
/// assert_eq!(blobs.len(), 1);
/// assert_eq!(blobs[0].bbox, imaging::Rect::new(5, 5, 7, 6));
/// # Ok::<(), detection::DetectionError>(())
/// ```
#[derive(Debug)]
pub struct PostProcess {
    p: PostParams,
    open: Option<StructuringElement>,
    close: Option<StructuringElement>,
    a: Image<u8>,
    b: Image<u8>,
    shadows: Image<u8>,
    labels: Image<u32>,
    cc: ComponentsScratch,
    stats: Vec<BlobStats>,
    morph: MorphWorkspace<u8>,
    holes: HoleFiller,
    columns: MedianScratch,
}

impl PostProcess {
    /// A stage with `p`.
    ///
    /// # Errors
    /// `InvalidParameter` for an even or oversized median, or element sizes above 255.
    pub fn new(p: PostParams) -> Result<Self> {
        p.validate()?;
        let el = |k: usize| -> Result<Option<StructuringElement>> {
            Ok(if k > 1 {
                Some(StructuringElement::rect(k, k)?)
            } else {
                None
            })
        };
        Ok(PostProcess {
            open: el(p.open)?,
            close: el(p.close)?,
            p,
            a: Image::new(1, 1)?,
            b: Image::new(1, 1)?,
            shadows: Image::new(1, 1)?,
            labels: Image::new(1, 1)?,
            cc: ComponentsScratch::new(),
            stats: Vec::new(),
            morph: MorphWorkspace::new(),
            holes: HoleFiller::new(),
            columns: MedianScratch::default(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &PostParams {
        &self.p
    }

    /// Blobs of `mask` (255 = foreground; shadows and other values are
    /// background) into `out`, replacing its contents; no allocation in
    /// steady state.
    ///
    /// # Errors
    /// None in practice (sizes agree by construction).
    pub fn blobs_into(&mut self, mask: ImageRef<'_, u8>, out: &mut Vec<Blob>) -> Result<()> {
        let (w, h) = mask.dims();
        self.a.ensure_size(w, h)?;
        self.labels.ensure_size(w, h)?;
        for (y, r) in self.a.as_mut().rows_mut().enumerate() {
            for (d, &s) in r.iter_mut().zip(mask.row(y)) {
                *d = if s == 255 { 255 } else { 0 };
            }
        }
        imaging::components::connected_components_into(
            self.a.as_ref(),
            self.labels.as_mut(),
            Connectivity::Eight,
            &mut self.cc,
            &mut self.stats,
        )?;
        out.clear();
        // Room for as many blobs as the labeller holds without growing.
        out.reserve(self.stats.capacity());
        out.extend(
            self.stats
                .iter()
                .enumerate()
                .map(|(i, s)| Blob::from_stats(i + 1, s)),
        );
        Ok(())
    }

    /// Allocating [`PostProcess::blobs_into`].
    ///
    /// # Errors
    /// As [`PostProcess::blobs_into`].
    pub fn blobs(&mut self, mask: ImageRef<'_, u8>) -> Result<Vec<Blob>> {
        let mut v = Vec::new();
        self.blobs_into(mask, &mut v)?;
        Ok(v)
    }
}

impl MaskStage for PostProcess {
    fn process(&mut self, mut mask: ImageMut<'_, u8>) -> Result<()> {
        let (w, h) = mask.dims();
        let p = &self.p;
        self.a.ensure_size(w, h)?;
        self.b.ensure_size(w, h)?;
        let keep_shadows = !p.shadow_as_background;
        if keep_shadows {
            self.shadows.ensure_size(w, h)?;
            self.shadows.as_mut().copy_from(mask.as_ref())?;
        }
        // Foreground = anything but background and shadow.
        for (y, r) in self.a.as_mut().rows_mut().enumerate() {
            for (d, &s) in r.iter_mut().zip(mask.row(y)) {
                *d = if s == 0 || s == SHADOW { 0 } else { 255 };
            }
        }
        // Each step reads `a` and writes `b`, then the two swap: `a` holds the result.
        let (a, b) = (&mut self.a, &mut self.b);
        if p.median > 1 {
            binary_median_into(a.as_ref(), b.as_mut(), p.median, &mut self.columns);
            std::mem::swap(a, b);
        }
        let m = &mut self.morph;
        if let Some(e) = &self.open {
            m.erode_into(a.as_ref(), b.as_mut(), e, 1)?;
            m.dilate_into(b.as_ref(), a.as_mut(), e, 1)?;
        }
        if let Some(e) = &self.close {
            m.dilate_into(a.as_ref(), b.as_mut(), e, 1)?;
            m.erode_into(b.as_ref(), a.as_mut(), e, 1)?;
        }
        if p.min_area > 1 {
            imaging::components::remove_small_blobs_into(
                a.as_ref(),
                b.as_mut(),
                p.min_area,
                Connectivity::Eight,
                &mut self.cc,
            )?;
            std::mem::swap(a, b);
        }
        if p.fill_holes {
            self.holes
                .fill_holes_into(a.as_ref(), b.as_mut(), Connectivity::Four)?;
            std::mem::swap(a, b);
        }
        for (y, r) in mask.rows_mut().enumerate() {
            r.copy_from_slice(a.row(y));
            if keep_shadows {
                for (d, &s) in r.iter_mut().zip(self.shadows.row(y)) {
                    if *d == 0 && s == SHADOW {
                        *d = SHADOW;
                    }
                }
            }
        }
        Ok(())
    }
}

/// Reusable buffers of [`binary_median_into`] (they grow only with the width).
#[derive(Debug, Clone, Default)]
pub(crate) struct MedianScratch {
    /// Column counts of the general path (the 3x3 path needs none).
    columns: Vec<u16>,
}

/// The `k x k` median (odd `k`, replicated border) of a mask whose pixels
/// are all 0 or 255: 255 where at least `(k * k + 1) / 2` pixels of the
/// window are 255, i.e. `filter::median_blur_into(src, dst, k,
/// Border::Replicate)` for such masks. Column counts of the `k` rows around
/// each output row are kept in `columns` and slid down one row at a time;
/// each output row is then a running sum along the row. O(1) per pixel
/// whatever `k`; `columns` is reused (it grows only with the width).
pub(crate) fn binary_median_into(
    src: ImageRef<'_, u8>,
    mut dst: ImageMut<'_, u8>,
    k: usize,
    scratch: &mut MedianScratch,
) {
    let (w, h) = src.dims();
    if k == 3 {
        return majority3_into(src, dst);
    }
    let columns = &mut scratch.columns;
    let r = (k / 2) as isize;
    let need = (k * k).div_ceil(2) as u32;
    let clamp = |i: isize, n: usize| i.clamp(0, n as isize - 1) as usize;
    // 0 or 255 -> 0 or 1.
    let add = |cols: &mut [u16], row: &[u8]| {
        for (c, &v) in cols.iter_mut().zip(row) {
            *c += u16::from(v >> 7);
        }
    };
    columns.clear();
    columns.resize(w, 0);
    for i in -r..=r {
        add(columns, src.row(clamp(i, h)));
    }
    for y in 0..h {
        let cols = &columns[..];
        let mut sum: u32 = (-r..=r).map(|j| u32::from(cols[clamp(j, w)])).sum();
        for (x, o) in dst.row_mut(y).iter_mut().enumerate() {
            *o = if sum >= need { 255 } else { 0 };
            let x = x as isize;
            sum = sum + u32::from(cols[clamp(x + r + 1, w)]) - u32::from(cols[clamp(x - r, w)]);
        }
        if y + 1 < h {
            let (out, inc) = (
                src.row(clamp(y as isize - r, h)),
                src.row(clamp(y as isize + r + 1, h)),
            );
            for ((c, &o), &i) in columns.iter_mut().zip(out).zip(inc) {
                *c = *c - u16::from(o >> 7) + u16::from(i >> 7);
            }
        }
    }
}

/// The two encodings of [`vote3_into`]'s masks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Votes {
    /// One 0/255 mask: 255 where at least 5 of the 3x3 window are 255.
    Single,
    /// Two 0/1 masks in bits 0 and 4 (values 0, 1, 16, 17): each bit the
    /// 3x3 vote of its mask.
    Dual,
}

/// The 3x3 case of [`binary_median_into`] (the post-processing's median):
/// output pixel `x` is 255 where at least 5 of the 3x3 window around it
/// are (borders replicated).
fn majority3_into(src: ImageRef<'_, u8>, dst: ImageMut<'_, u8>) {
    vote3_into(src, dst, Votes::Single)
}

/// Two 3x3 majority votes in one pass: each pixel of `src` carries two
/// 0/1 masks, one in bit 0 and one in bit 4 (values 0, 1, 16, 17), and
/// each bit of `dst` is the 3x3 vote of that mask (borders replicated),
/// as [`majority3_into`] gives for each mask alone. Why: the sum of the
/// nine values counts the first mask in its low nibble and the second in
/// its high one (at most 9 each, no carry), so one pass of the same
/// arithmetic votes both; sample-consensus votes its foreground and its
/// shadow masks 8 times a frame, in half the passes and synchronisations.
pub(crate) fn dual_majority3_into(src: ImageRef<'_, u8>, dst: ImageMut<'_, u8>) {
    vote3_into(src, dst, Votes::Dual)
}

/// The 3x3 votes of `src` into `dst` in either encoding. Rows are
/// independent (rayon over rows, the same result at any thread count);
/// each row is [`vote3_row`].
fn vote3_into(src: ImageRef<'_, u8>, mut dst: ImageMut<'_, u8>, votes: Votes) {
    let (w, h) = src.dims();
    let avx2 = imaging::simd::avx2_enabled();
    dst.par_rows_mut()
        .with_min_len(crate::frame::rows_per_task(w))
        .for_each(|(y, out)| {
            let rows = [y.saturating_sub(1), y, (y + 1).min(h - 1)].map(|r| src.row(r));
            vote3_row(avx2, rows, out, votes);
        });
}

/// One output row of [`vote3_into`] from its three source rows: the
/// inner pixels as straight-line `u8` arithmetic over shifted contiguous
/// runs, which the compiler vectorises (32 pixels per AVX2 instruction
/// with `avx2`, which must only be true on an AVX2 CPU: pass
/// `imaging::simd::avx2_enabled()`; 16 with SSE2); the two border pixels
/// replicate their column. The general sliding-sum path of
/// [`binary_median_into`] has a serial dependency along the row; both give
/// the median (the tests compare them with `filter::median_blur`).
fn vote3_row(avx2: bool, rows: [&[u8]; 3], out: &mut [u8], votes: Votes) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        fn avx2_build(rows: [&[u8]; 3], out: &mut [u8], votes: Votes) {
            vote3_row_body(rows, out, votes)
        }
        if avx2 && imaging::simd::avx2_available() {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { avx2_build(rows, out, votes) };
        }
    }
    let _ = avx2;
    vote3_row_body(rows, out, votes)
}

/// The body of [`vote3_row`], compiled for the baseline and for AVX2. The
/// nine values are added wrapping: 0/255 terms are 0 or -1 (mod 256), so
/// the sum is minus their count, with no shift per term; the dual
/// encoding sums to at most 9 x 17 = 153, each nibble its mask's count.
#[inline(always)]
fn vote3_row_body(rows: [&[u8]; 3], out: &mut [u8], votes: Votes) {
    match votes {
        Votes::Single => vote3_runs(rows, out, |s| if s.wrapping_neg() >= 5 { 255 } else { 0 }),
        Votes::Dual => vote3_runs(rows, out, |s| {
            u8::from(s & 15 >= 5) | (u8::from(s >> 4 >= 5) << 4)
        }),
    }
}

/// [`vote3_row_body`] for one `vote` of the wrapping 9-sum.
#[inline(always)]
fn vote3_runs(rows: [&[u8]; 3], out: &mut [u8], vote: impl Fn(u8) -> u8) {
    let w = out.len();
    let [a, b, c] = rows.map(|r| &r[..w]);
    let col = |x: usize| a[x].wrapping_add(b[x]).wrapping_add(c[x]);
    if w == 1 {
        out[0] = vote(col(0).wrapping_mul(3));
        return;
    }
    out[0] = vote(col(0).wrapping_mul(2).wrapping_add(col(1)));
    out[w - 1] = vote(col(w - 2).wrapping_add(col(w - 1).wrapping_mul(2)));
    let n = w - 2;
    let inner = out[1..w - 1].iter_mut();
    let (a0, a1, a2) = (&a[..n], &a[1..n + 1], &a[2..n + 2]);
    let (b0, b1, b2) = (&b[..n], &b[1..n + 1], &b[2..n + 2]);
    let (c0, c1, c2) = (&c[..n], &c[1..n + 1], &c[2..n + 2]);
    for (i, o) in inner.enumerate() {
        let s = a0[i]
            .wrapping_add(a1[i])
            .wrapping_add(a2[i])
            .wrapping_add(b0[i])
            .wrapping_add(b1[i])
            .wrapping_add(b2[i])
            .wrapping_add(c0[i])
            .wrapping_add(c1[i])
            .wrapping_add(c2[i]);
        *o = vote(s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dual vote is the two separate 3x3 votes of its masks, and the
    /// single vote the first mask's (counted by their definition), on both
    /// builds, on random masks of several
    /// densities and sizes, including 1-pixel-wide and -high ones.
    #[test]
    fn the_3x3_votes_are_their_definition() {
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let builds = [false, imaging::simd::avx2_available()];
        for (w, h, density) in [
            (70, 9, 2),
            (33, 5, 4),
            (1, 6, 2),
            (7, 1, 3),
            (64, 3, 5),
            (2, 2, 2),
        ] {
            let fg: Vec<u8> = (0..w * h)
                .map(|_| if next() % density == 0 { 255 } else { 0 })
                .collect();
            let sh: Vec<u8> = (0..w * h)
                .map(|_| if next() % 3 == 0 { 255 } else { 0 })
                .collect();
            let vote = |m: &[u8]| {
                // The vote by its definition: at least 5 of the 9
                // (replicated) neighbours set.
                let mut out = Image::<u8>::new(w, h).unwrap();
                for y in 0..h {
                    for x in 0..w {
                        let mut n = 0;
                        for dy in -1i64..=1 {
                            for dx in -1i64..=1 {
                                let yy = (y as i64 + dy).clamp(0, h as i64 - 1) as usize;
                                let xx = (x as i64 + dx).clamp(0, w as i64 - 1) as usize;
                                n += usize::from(m[yy * w + xx] != 0);
                            }
                        }
                        out.set(x, y, if n >= 5 { 255 } else { 0 });
                    }
                }
                out
            };
            let (vf, vs) = (vote(&fg), vote(&sh));
            let dual: Vec<u8> = fg
                .iter()
                .zip(&sh)
                .map(|(&f, &s)| (f & 1) | ((s & 1) << 4))
                .collect();
            for avx2 in builds {
                let mut out = vec![0u8; w * h];
                for y in 0..h {
                    let rows =
                        [y.saturating_sub(1), y, (y + 1).min(h - 1)].map(|r| &dual[r * w..][..w]);
                    vote3_row(avx2, rows, &mut out[y * w..][..w], Votes::Dual);
                }
                for (i, &o) in out.iter().enumerate() {
                    let want =
                        u8::from(vf.as_slice()[i] != 0) | (u8::from(vs.as_slice()[i] != 0) << 4);
                    assert_eq!(o, want, "{w}x{h} pixel {i} avx2 {avx2}");
                }
                // The single 0/255 encoding of the same kernel.
                for y in 0..h {
                    let rows =
                        [y.saturating_sub(1), y, (y + 1).min(h - 1)].map(|r| &fg[r * w..][..w]);
                    vote3_row(avx2, rows, &mut out[y * w..][..w], Votes::Single);
                }
                assert_eq!(&out[..], vf.as_slice(), "{w}x{h} single avx2 {avx2}");
            }
            let mut whole = Image::<u8>::new(w, h).unwrap();
            dual_majority3_into(
                ImageRef::from_slice(&dual, w, h, w).unwrap(),
                whole.as_mut(),
            );
            let want: Vec<u8> = vf
                .as_slice()
                .iter()
                .zip(vs.as_slice())
                .map(|(&f, &s)| u8::from(f != 0) | (u8::from(s != 0) << 4))
                .collect();
            assert_eq!(whole.as_slice(), &want[..], "{w}x{h}");
        }
    }

    #[test]
    fn binary_median_is_the_median_filter_on_masks() {
        let mut s = 0x2545_f491_4f6c_dd1du64;
        let mut columns = MedianScratch::default();
        for (w, h, k, density) in [
            (17, 13, 3, 128u8),
            (17, 13, 5, 100),
            (1, 9, 3, 128),
            (9, 1, 7, 160),
            (40, 31, 9, 90),
            (6, 5, 15, 128), // window larger than the image
            // The vectorised 3x3 path: widths past one and two SIMD blocks,
            // one pixel, one column, two columns (no inner pixel), a
            // height past one rayon task (`rows_per_task`).
            (77, 19, 3, 128),
            (33, 4, 3, 60),
            (1, 1, 3, 128),
            (1, 6, 3, 128),
            (2, 2, 3, 100),
            (3, 7000, 3, 128),
        ] {
            let m = Image::<u8>::from_fn(w, h, |_, _| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                if (s >> 56) as u8 > density { 255 } else { 0 }
            })
            .unwrap();
            let theirs =
                imaging::filter::median_blur(m.as_ref(), k, imaging::Border::Replicate).unwrap();
            // Both builds of the 3x3 row kernel (the portable one pinned on
            // an AVX2 machine too).
            for path in imaging::simd::paths() {
                let _pinned = imaging::simd::force(path);
                let mut ours = Image::<u8>::new(w, h).unwrap();
                binary_median_into(m.as_ref(), ours.as_mut(), k, &mut columns);
                assert_eq!(ours, theirs, "{w}x{h} k={k} {path:?}");
            }
        }
    }

    #[test]
    fn a_reused_stage_gives_fresh_results_across_sizes() {
        let p = PostParams {
            open: 3,
            shadow_as_background: false,
            ..PostParams::default()
        };
        let mut reused = PostProcess::new(p.clone()).unwrap();
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        for (w, h) in [(30, 20), (30, 20), (13, 41), (30, 20)] {
            let m = Image::<u8>::from_fn(w, h, |x, y| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                // Blocks of foreground with noise and some shadow.
                match ((x / 6 + y / 5) % 3, (s >> 60) as u8) {
                    (0, n) if n > 2 => 255,
                    (1, n) if n > 12 => SHADOW,
                    (_, n) if n > 13 => 255,
                    _ => 0,
                }
            })
            .unwrap();
            let (mut a, mut b) = (m.clone(), m.clone());
            reused.process(a.as_mut()).unwrap();
            PostProcess::new(p.clone())
                .unwrap()
                .process(b.as_mut())
                .unwrap();
            assert_eq!(a, b, "{w}x{h}");
            let fresh = PostProcess::new(p.clone())
                .unwrap()
                .blobs(a.as_ref())
                .unwrap();
            let mut blobs = Vec::new();
            reused.blobs_into(a.as_ref(), &mut blobs).unwrap();
            assert_eq!(blobs, fresh);
        }
    }

    fn mask(w: usize, h: usize, on: &[(usize, usize)], v: u8) -> Image<u8> {
        let mut m = Image::new(w, h).unwrap();
        for &(x, y) in on {
            m.set(x, y, v);
        }
        m
    }

    fn rect_pixels(x0: usize, y0: usize, w: usize, h: usize) -> Vec<(usize, usize)> {
        (y0..y0 + h)
            .flat_map(|y| (x0..x0 + w).map(move |x| (x, y)))
            .collect()
    }

    #[test]
    fn off_is_identity_and_keeps_shadows() {
        let mut m = mask(7, 5, &[(1, 1), (3, 2)], 255);
        m.set(5, 4, SHADOW);
        let before = m.clone();
        PostProcess::new(PostParams::off())
            .unwrap()
            .process(m.as_mut())
            .unwrap();
        assert_eq!(m, before);
    }

    #[test]
    fn min_area_drops_small_blobs_only() {
        let mut on = rect_pixels(0, 0, 4, 4); // 16 px
        on.extend(rect_pixels(8, 8, 3, 3)); // 9 px
        let mut m = mask(12, 12, &on, 255);
        let mut p = PostParams::off();
        p.min_area = 10;
        PostProcess::new(p).unwrap().process(m.as_mut()).unwrap();
        let n = m.as_slice().iter().filter(|&&v| v == 255).count();
        assert_eq!(n, 16);
        assert_eq!(m.get(9, 9), 0);
    }

    #[test]
    fn close_bridges_a_one_pixel_gap_and_holes_fill() {
        // Two 3x5 bars separated by one empty column.
        let mut on = rect_pixels(2, 2, 3, 5);
        on.extend(rect_pixels(6, 2, 3, 5));
        let mut m = mask(11, 9, &on, 255);
        let mut p = PostParams::off();
        p.close = 3;
        PostProcess::new(p).unwrap().process(m.as_mut()).unwrap();
        assert_eq!(m.get(5, 4), 255);
        // A ring with a 1-pixel hole is filled.
        let mut ring = rect_pixels(1, 1, 5, 5);
        ring.retain(|&q| q != (3, 3));
        let mut m = mask(7, 7, &ring, 255);
        let mut p = PostParams::off();
        p.fill_holes = true;
        PostProcess::new(p).unwrap().process(m.as_mut()).unwrap();
        assert_eq!(m.get(3, 3), 255);
        assert_eq!(m.get(0, 0), 0);
    }

    #[test]
    fn shadows_become_background_or_survive_outside_objects() {
        let mut m = mask(9, 9, &rect_pixels(0, 0, 9, 3), SHADOW);
        for (x, y) in rect_pixels(2, 4, 5, 5) {
            m.set(x, y, 255);
        }
        let mut p = PostParams::default();
        let mut a = m.clone();
        PostProcess::new(p.clone())
            .unwrap()
            .process(a.as_mut())
            .unwrap();
        assert!(a.as_slice().iter().all(|&v| v == 0 || v == 255));
        assert_eq!((a.get(4, 1), a.get(3, 6)), (0, 255));
        p.shadow_as_background = false;
        PostProcess::new(p).unwrap().process(m.as_mut()).unwrap();
        assert_eq!((m.get(4, 1), m.get(3, 6)), (SHADOW, 255));
    }

    #[test]
    fn blobs_have_hand_computed_stats() {
        let mut on = rect_pixels(1, 1, 2, 3); // area 6, centroid (1.5, 2)
        on.push((6, 0)); // area 1
        let mut m = mask(8, 5, &on, 255);
        m.set(7, 4, SHADOW); // not a blob
        let b = PostProcess::new(PostParams::off())
            .unwrap()
            .blobs(m.as_ref())
            .unwrap();
        assert_eq!(b.len(), 2);
        let mut ids: Vec<u32> = b.iter().map(|b| b.id).collect();
        ids.sort();
        assert_eq!(ids, [1, 2]);
        let big = b.iter().find(|b| b.area == 6).unwrap();
        let dot = b.iter().find(|b| b.area == 1).unwrap();
        assert_eq!(big.bbox, Rect::new(1, 1, 2, 3));
        assert_eq!(big.centroid, Point2::new(1.5, 2.0));
        assert_eq!(dot.bbox, Rect::new(6, 0, 1, 1));
    }

    #[test]
    fn bad_parameters_are_typed_errors() {
        let mut p = PostParams::off();
        p.median = 4;
        assert!(matches!(
            PostProcess::new(p),
            Err(crate::DetectionError::Imaging(
                imaging::ImagingError::InvalidParameter { .. }
            ))
        ));
        let mut p = PostParams::default();
        assert!(matches!(
            p.set("median", "x"),
            Err(crate::DetectionError::Imaging(
                imaging::ImagingError::InvalidParameter { .. }
            ))
        ));
        assert!(matches!(
            p.set("dilate", "3"),
            Err(crate::DetectionError::Imaging(
                imaging::ImagingError::InvalidParameter { .. }
            ))
        ));
        p.set("min_area", "40").unwrap();
        assert_eq!(p.min_area, 40);
    }
}
