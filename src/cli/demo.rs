//! `pursuit demo`: the built-in synthetic scene through the pipeline.
//!
//! Renders a preset of the scene generator, runs each capability on it,
//! and writes `frames/frame_NNNN.png` (annotated frame beside its flow
//! picture), `demo.gif`, `summary.json` and `summary.txt` to the output
//! folder, saying in one line per step what it did and how long it took.

use super::args::{parse_size, preset_by_name};
use super::progress;
use anyhow::{Context, Result};
use clap::Args;
use detection::postprocess::{Blob, PostParams, PostProcess};
use detection::{Detector, Pipeline, registry};
use imaging::{Image, Rgb8, draw};
use std::path::{Path, PathBuf};
use std::time::Instant;
use synth::{Frame, PresetOptions};

/// Options of `pursuit demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output folder (created if missing).
    #[arg(long, default_value = "pursuit-demo")]
    out: PathBuf,
    /// Scene preset (see `pursuit synth --list`).
    #[arg(long, default_value = "battery-2")]
    preset: String,
    /// Number of frames (default: the preset's).
    #[arg(long)]
    frames: Option<usize>,
    /// Frame size as WIDTHxHEIGHT (default: the preset's).
    #[arg(long)]
    size: Option<String>,
    /// Scene seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

struct Step {
    name: &'static str,
    what: String,
    seconds: f64,
}

/// Pixel counts of a detection mask against the ground-truth ids:
/// (true positives, false positives, false negatives); 127 (shadow) is background.
fn mask_counts(mask: &Image<u8>, ids: &Image<u8>) -> (usize, usize, usize) {
    let (mut tp, mut fp, mut fneg) = (0, 0, 0);
    for (&m, &id) in mask.as_slice().iter().zip(ids.as_slice()) {
        match (m == 255, id != 0) {
            (true, true) => tp += 1,
            (true, false) => fp += 1,
            (false, true) => fneg += 1,
            _ => {}
        }
    }
    (tp, fp, fneg)
}

fn f_measure(tp: usize, fp: usize, fneg: usize) -> f64 {
    let d = 2 * tp + fp + fneg;
    if d == 0 {
        0.0
    } else {
        2.0 * tp as f64 / d as f64
    }
}

/// Side-by-side panel: annotated frame | flow picture.
fn compose(
    frame: &Frame,
    flow_rgb: &Image<Rgb8>,
    blobs: &[Blob],
    corners: &[imaging::Point2],
    panel: &mut Image<Rgb8>,
) -> Result<()> {
    let (w, h) = frame.image.dims();
    panel.ensure_size(2 * w, h)?;
    for y in 0..h {
        let row = panel.row_mut(y);
        row[..w].copy_from_slice(frame.image.row(y));
        row[w..].copy_from_slice(flow_rgb.row(y));
    }
    for o in &frame.objects {
        if let Some(b) = o.bbox_visible {
            draw::draw_box(panel.as_mut(), b, [255, 255, 255], 1);
        }
    }
    for (i, b) in blobs.iter().enumerate() {
        let c = draw::palette_color(i as u32 + 1);
        draw::draw_rect(panel.as_mut(), b.bbox, c, 1);
    }
    for c in corners {
        let at = (c.x.round() as i64, c.y.round() as i64);
        draw::draw_marker(
            panel.as_mut(),
            at,
            draw::MarkerKind::TiltedCross,
            5,
            [255, 255, 0],
            1,
        );
    }
    let label = format!(
        "frame {}  blobs {}  corners {}",
        frame.index,
        blobs.len(),
        corners.len()
    );
    draw::draw_text(
        panel.as_mut(),
        (2, 2),
        &label,
        [255, 255, 0],
        1,
        Some([0, 0, 0]),
    );
    draw::draw_text(
        panel.as_mut(),
        (w as i64 + 2, 2),
        "ground-truth flow",
        [0, 0, 0],
        1,
        Some([255, 255, 255]),
    );
    Ok(())
}

/// An animated GIF written frame by frame (nothing is held in memory)
/// through a [`formats::AtomicFile`]: it appears under its name only when
/// [`GifStream::finish`] commits it; dropped unfinished, the temporary file
/// is removed.
struct GifStream {
    enc: gif::Encoder<formats::AtomicFile>,
    dims: (u16, u16),
    frames: usize,
}

impl GifStream {
    fn create(path: &Path, width: usize, height: usize) -> Result<Self> {
        let dims = (u16::try_from(width)?, u16::try_from(height)?);
        let file = formats::AtomicFile::create(path)?;
        let mut enc = gif::Encoder::new(file, dims.0, dims.1, &[]).context("GIF header")?;
        enc.set_repeat(gif::Repeat::Infinite)
            .context("GIF header")?;
        Ok(GifStream {
            enc,
            dims,
            frames: 0,
        })
    }

    fn push(&mut self, img: &Image<Rgb8>) -> Result<()> {
        let bytes: &[u8] = imaging::pixel::channels(img.as_slice());
        let mut f = gif::Frame::from_rgb_speed(self.dims.0, self.dims.1, bytes, 20);
        f.delay = 8;
        self.enc.write_frame(&f).context("writing a GIF frame")?;
        self.frames += 1;
        Ok(())
    }

    fn finish(self) -> Result<usize> {
        let file = self.enc.into_inner().context("finishing the GIF")?;
        file.commit()?;
        Ok(self.frames)
    }
}

pub fn run(a: DemoArgs) -> Result<()> {
    let preset = preset_by_name(&a.preset)?;
    let mut opts = PresetOptions::new().seed(a.seed);
    if let Some(n) = a.frames {
        opts = opts.frames(n);
    }
    if let Some(s) = &a.size {
        let (w, h) = parse_size(s)?;
        opts = opts.size(w, h);
    }
    let scene = preset.scene(&opts)?;
    let (w, h) = (scene.width(), scene.height());
    let n = scene.frames();
    let frames_dir = a.out.join("frames");
    std::fs::create_dir_all(&frames_dir)
        .with_context(|| format!("creating {}", frames_dir.display()))?;
    println!(
        "scene      preset {} ({}), {n} frames of {w}x{h}, seed {}",
        preset.name(),
        preset.description(),
        a.seed
    );

    let mut steps = Vec::new();
    let (mut t_render, mut t_flow, mut t_detect, mut t_draw, mut t_write) =
        (0f64, 0f64, 0f64, 0f64, 0f64);
    let mut frame = scene.new_frame();
    let mut flow = synth::FlowTruth::new(w, h)?;
    let mut flow_rgb = Image::<Rgb8>::new(w, h)?;
    let mut gray = Image::<u8>::new(w, h)?;
    let method = "sample-consensus";
    let mut detector = Pipeline::new(
        registry::by_name(method, &[])?,
        PostProcess::new(PostParams::default())?,
    );
    let mut mask = Image::<u8>::new(w, h)?;
    let mut blobs = Vec::new();
    let mut panel = Image::<Rgb8>::new(2 * w, h)?;
    let gif_path = a.out.join("demo.gif");
    let mut gif = GifStream::create(&gif_path, 2 * w, h)?;
    let mut t_gif = 0f64;
    let (mut hits, mut gt_visible) = (0usize, 0usize);
    let (mut mask_tp, mut mask_fp, mut mask_fn) = (0usize, 0usize, 0usize);
    let corner_params = imaging::corners::GoodFeaturesParams::new(60, 0.01, 8.0);
    let mut response = Image::<f32>::new(w, h)?;
    let mut corner_points = Vec::new();
    let (mut corner_total, mut t_corners) = (0usize, 0f64);
    let bar = progress::bar(Some(n as u64), "demo");
    for t in 0..n {
        let s = Instant::now();
        scene.render_frame_into(t, &mut frame)?;
        t_render += s.elapsed().as_secs_f64();

        let s = Instant::now();
        if t + 1 < n {
            scene.flow_into(t, flow.flow.as_mut(), flow.valid.as_mut())?;
            imaging::flow_color::flow_to_color_into(flow.flow.as_ref(), None, flow_rgb.as_mut())?;
        }
        t_flow += s.elapsed().as_secs_f64();

        let s = Instant::now();
        detector.apply((&frame.image).into(), mask.as_mut())?;
        detector.stage.blobs_into(mask.as_ref(), &mut blobs)?;
        t_detect += s.elapsed().as_secs_f64();
        let (tp, fp, fneg) = mask_counts(&mask, &frame.ids);
        mask_tp += tp;
        mask_fp += fp;
        mask_fn += fneg;
        if t > 0 {
            for o in frame.objects.iter().filter(|o| o.pixels > 0) {
                gt_visible += 1;
                let c = o.centroid.unwrap_or(o.position);
                if blobs.iter().any(|b| {
                    b.bbox
                        .contains(c.x.max(0.0) as usize, c.y.max(0.0) as usize)
                }) {
                    hits += 1;
                }
            }
        }

        let s = Instant::now();
        imaging::color::rgb_to_gray_into(frame.image.as_ref(), gray.as_mut())?;
        let corners = imaging::corners::good_features_with_response(
            gray.as_ref(),
            &corner_params,
            None,
            &mut response,
        )?;
        corner_points.clear();
        corner_points.extend(corners.iter().map(|c| c.pt));
        corner_total += corner_points.len();
        t_corners += s.elapsed().as_secs_f64();

        let s = Instant::now();
        compose(&frame, &flow_rgb, &blobs, &corner_points, &mut panel)?;
        t_draw += s.elapsed().as_secs_f64();

        let s = Instant::now();
        formats::save_png_rgb(frames_dir.join(format!("frame_{t:04}.png")), panel.as_ref())?;
        t_write += s.elapsed().as_secs_f64();
        if t % 2 == 0 {
            let s = Instant::now();
            gif.push(&panel)?;
            t_gif += s.elapsed().as_secs_f64();
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    let per = |t: f64| t * 1e3 / n as f64;
    for (name, what, secs) in [
        (
            "render",
            format!(
                "rendered {n} frames with exact ground truth ({:.2} ms/frame)",
                per(t_render)
            ),
            t_render,
        ),
        (
            "flow",
            format!(
                "ground-truth flow of {} frame pairs in the Middlebury colour code ({:.2} ms/frame)",
                n - 1,
                per(t_flow)
            ),
            t_flow,
        ),
        (
            "detect",
            format!(
                "{method} + post-processing: mask F-measure {:.3} against the object masks, {hits} of {gt_visible} visible objects hit by a blob ({:.2} ms/frame)",
                f_measure(mask_tp, mask_fp, mask_fn),
                per(t_detect)
            ),
            t_detect,
        ),
        (
            "corners",
            format!(
                "Shi-Tomasi good features to track, {:.1} per frame ({:.2} ms/frame)",
                corner_total as f64 / n as f64,
                per(t_corners)
            ),
            t_corners,
        ),
        (
            "annotate",
            format!(
                "drew ground-truth boxes, blobs and labels ({:.2} ms/frame)",
                per(t_draw)
            ),
            t_draw,
        ),
        (
            "frames",
            format!("wrote {n} PNGs to {}", frames_dir.display()),
            t_write,
        ),
    ] {
        println!("{name:<10} {what} ({:.1} ms)", secs * 1e3);
        steps.push(Step {
            name,
            what,
            seconds: secs,
        });
    }

    let s = Instant::now();
    let gif_frames = gif.finish()?;
    t_gif += s.elapsed().as_secs_f64();
    let what = format!("wrote {} ({gif_frames} frames)", gif_path.display());
    println!("{:<10} {what} ({:.1} ms)", "gif", t_gif * 1e3);
    steps.push(Step {
        name: "gif",
        what,
        seconds: t_gif,
    });

    let summary = serde_json::json!({
        "preset": preset.name(),
        "frames": n,
        "width": w,
        "height": h,
        "seed": a.seed,
        "detection": {
            "method": method,
            "f_measure": f_measure(mask_tp, mask_fp, mask_fn),
            "objects_hit": hits,
            "objects_visible": gt_visible,
        },
        "steps": steps.iter().map(|s| serde_json::json!({"step": s.name, "what": s.what, "seconds": s.seconds})).collect::<Vec<_>>(),
    });
    let json_path = a.out.join("summary.json");
    formats::write_atomic_io(&json_path, |w| {
        use std::io::Write;
        writeln!(
            w,
            "{}",
            serde_json::to_string_pretty(&summary).unwrap_or_default()
        )
    })?;
    let text: String = steps
        .iter()
        .map(|s| format!("{:<10} {} ({:.1} ms)\n", s.name, s.what, s.seconds * 1e3))
        .collect();
    formats::write_atomic_io(a.out.join("summary.txt"), |w| {
        use std::io::Write;
        w.write_all(text.as_bytes())
    })?;
    println!("summary    {} and summary.txt", json_path.display());
    Ok(())
}
