//! `pursuit synth`: write a synthetic sequence with exact ground truth in
//! the benchmark layouts (Middlebury, CDnet, OTB, MOTChallenge, DAVIS masks).

use anyhow::{Context, Result, bail};
use clap::Args;
use std::path::PathBuf;
use synth::{
    DetectionNoise, FrameFormat, Layout, LayoutOptions, PresetOptions, presets, write_sequence_with,
};

use super::args::{parse_size, preset_by_name, preset_names};
use super::progress;

/// Options of `pursuit synth`.
#[derive(Debug, Args)]
pub struct SynthArgs {
    /// Print the presets, one a line, with what each shows, and exit.
    #[arg(long)]
    list: bool,
    /// Preset scene to render (see --list).
    #[arg(long, value_name = "NAME")]
    preset: Option<String>,
    /// Output folder (created if missing). A single layout is written into
    /// it directly; `all` writes one sub-folder per layout.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Benchmark layout: all, middlebury, cdnet, otb, mot or masks.
    #[arg(long, default_value = "all", value_name = "LAYOUT")]
    layout: String,
    /// Number of frames (default: the preset's).
    #[arg(long, value_name = "N")]
    frames: Option<usize>,
    /// Image size WIDTHxHEIGHT, e.g. 320x240 (default: the preset's).
    #[arg(long, value_name = "WxH")]
    size: Option<String>,
    /// Seed of textures, shapes and noise.
    #[arg(long, default_value_t = 0, value_name = "S")]
    seed: u64,
    /// Sensor noise standard deviation, in gray levels (default: the preset's).
    #[arg(long, value_name = "SIGMA")]
    noise: Option<f32>,
    /// Sequence folder name (default: the preset name).
    #[arg(long)]
    name: Option<String>,
    /// Write frames as PNG instead of JPEG (CDnet, OTB, MOT, masks).
    #[arg(long)]
    png: bool,
    /// CDnet warm-up frames left out of temporalROI.txt (default: a quarter).
    #[arg(long, value_name = "N")]
    warmup: Option<usize>,
    /// OTB target object id (default 1).
    #[arg(long, default_value_t = 1, value_name = "ID")]
    target: u8,
    /// MOT det/det.txt: exact ground-truth boxes instead of noisy ones with dropouts.
    #[arg(long)]
    ideal_detector: bool,
}

pub fn run(a: SynthArgs) -> Result<()> {
    if a.list {
        for p in presets() {
            println!("{p}");
        }
        return Ok(());
    }
    let Some(name) = a.preset.as_deref() else {
        bail!(
            "--preset NAME is required; valid presets: {}",
            preset_names()
        );
    };
    let preset = preset_by_name(name)?;
    let Some(out) = a.out.as_ref() else {
        bail!("--out DIR is required: the folder to write the sequence to");
    };
    let layout: Layout = a.layout.parse()?;
    let mut po = PresetOptions::new().seed(a.seed);
    if let Some(s) = &a.size {
        let (w, h) = parse_size(s)?;
        po = po.size(w, h);
    }
    if let Some(n) = a.frames {
        if n == 0 {
            bail!("bad --frames 0: a sequence needs at least one frame");
        }
        po = po.frames(n);
    }
    if let Some(sigma) = a.noise {
        if !(sigma.is_finite() && sigma >= 0.0) {
            bail!("bad --noise {sigma}: the standard deviation must be finite and >= 0");
        }
        po = po.noise(sigma);
    }
    let scene = preset
        .scene(&po)
        .with_context(|| format!("building preset `{name}`"))?;
    let mut opts = LayoutOptions::new()
        .name(a.name.clone().unwrap_or_else(|| preset.name().to_string()))
        .target(a.target)
        .format(if a.png {
            FrameFormat::Png
        } else {
            FrameFormat::Jpeg
        });
    if let Some(w) = a.warmup {
        opts = opts.warmup(w);
    }
    if a.ideal_detector {
        opts = opts.detections(Some(DetectionNoise::ideal()));
    }
    let pb = progress::bar(Some(scene.frames() as u64), "synth");
    let summary = write_sequence_with(&scene, layout, out, &opts, |done| {
        pb.set_position(done as u64)
    })
    .with_context(|| format!("writing `{name}` to {}", out.display()))?;
    pb.finish_and_clear();
    println!(
        "wrote {} frames of `{name}` ({}x{}), {} files",
        summary.frames,
        scene.width(),
        scene.height(),
        summary.files
    );
    for (l, root) in &summary.roots {
        println!("  {l:<10} {}", root.display());
    }
    for (l, why) in &summary.skipped {
        println!("  {l:<10} skipped: {why}");
    }
    Ok(())
}
