//! `pursuit flow`: dense optical flow between two frames or along a
//! sequence (Middlebury `.flo` out, optional colour-coded PNG), and
//! `pursuit flow analyze FILE.flo`, the motion-form report of a field.

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use flow::dense::registry;
use flow::motion_form::{MotionFormParams, analyze};
use imaging::{FlowField, Image};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of `pursuit flow`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct FlowArgs {
    #[command(subcommand)]
    what: Option<FlowWhat>,
    /// First frame (any image; converted to gray).
    #[arg(value_name = "FRAME1", requires = "frame2")]
    frame1: Option<PathBuf>,
    /// Second frame, the same size.
    #[arg(value_name = "FRAME2")]
    frame2: Option<PathBuf>,
    /// A frame sequence instead of two frames: one `.flo` per consecutive
    /// pair in `--out DIR`, named after the first frame of the pair.
    #[arg(long, value_name = "SEQ", conflicts_with = "frame1")]
    input: Option<PathBuf>,
    /// Dense method (listed below).
    #[arg(long, value_name = "NAME", default_value = "tvl1")]
    method: String,
    /// Method parameter, repeatable: `--set lambda=0.2 --set warps=8`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Output `.flo` (two frames) or folder (sequence).
    #[arg(long, value_name = "PATH")]
    out: Option<PathBuf>,
    /// Also write the flow colour-coded (Middlebury wheel) as PNG (two
    /// frames); with --input a folder: per pair the first frame with flow
    /// arrows beside the colour coding, a legend, and all pairs as `flow.gif`.
    #[arg(long, value_name = "FILE.png|DIR")]
    viz: Option<PathBuf>,
    /// With --input: start each pair from the previous pair's flow.
    #[arg(long)]
    warm: bool,
    #[command(flatten)]
    report: super::summary::ReportArgs,
}

#[derive(Debug, Subcommand)]
enum FlowWhat {
    /// Motion-form report of a `.flo` field: divergence, curl, deformation,
    /// focus of expansion with its confidence, time to contact, dominant motion.
    #[command(after_help = "Example:\n  pursuit flow analyze /tmp/zoom.flo")]
    Analyze {
        /// The flow field (.flo).
        #[arg(value_name = "FILE.flo")]
        file: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
}

/// The method table for `--help`.
pub fn methods_help() -> String {
    let mut s = String::from(
        "Methods (--method NAME; parameters with --set KEY=VALUE, default in brackets):\n",
    );
    for m in registry::methods() {
        s.push_str(&format!("  {:<24} {}\n", m.name, m.description));
        for (k, d, what) in m.params {
            s.push_str(&format!("      {k} [{d}]: {what}\n"));
        }
    }
    s.push_str(
        "\nExamples:\n  pursuit flow frame10.png frame11.png --method tvl1 --out flow10.flo --viz flow10.png\n  pursuit flow a.png b.png --method farneback --set winsize=15 --out ab.flo\n  pursuit flow --input seq/ --method horn-schunck --out flows/ --viz /tmp/flow-viz\n  pursuit flow analyze flow10.flo",
    );
    s
}

fn key_value(s: &str) -> Result<(String, String)> {
    match s.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() => Ok((k.trim().to_string(), v.trim().to_string())),
        _ => bail!("--set `{s}`: expected KEY=VALUE"),
    }
}

pub fn run(a: FlowArgs) -> Result<()> {
    if let Some(FlowWhat::Analyze { file, json }) = &a.what {
        return run_analyze(file, *json);
    }
    let settings = a
        .set
        .iter()
        .map(|s| key_value(s))
        .collect::<Result<Vec<_>>>()?;
    let mut method = registry::by_name(&a.method, &settings)?;
    let Some(out) = &a.out else {
        bail!("--out is required (a .flo file, or a folder with --input)");
    };
    if let Some(seq) = &a.input {
        return run_sequence(
            method.as_mut(),
            seq,
            out,
            a.warm,
            a.viz.as_deref(),
            &a.report,
        );
    }
    let (Some(f1), Some(f2)) = (&a.frame1, &a.frame2) else {
        bail!("give two frames (FRAME1 FRAME2) or --input SEQ");
    };
    let i1 = formats::load_gray(f1).with_context(|| format!("reading {}", f1.display()))?;
    let i2 = formats::load_gray(f2).with_context(|| format!("reading {}", f2.display()))?;
    let t = Instant::now();
    let flow = method.compute(i1.as_ref(), i2.as_ref())?;
    let ms = t.elapsed().as_secs_f64() * 1e3;
    formats::write_flo(out, flow.as_ref())?;
    if let Some(v) = &a.viz {
        let rgb = imaging::flow_color::flow_to_color(flow.as_ref(), None)?;
        formats::save_png_rgb(v, rgb.as_ref())?;
    }
    println!(
        "wrote {} ({}x{}, {}) in {ms:.1} ms",
        out.display(),
        flow.width(),
        flow.height(),
        a.method
    );
    Ok(())
}

fn run_sequence(
    method: &mut (dyn flow::dense::DenseFlow + Send),
    seq: &Path,
    out: &Path,
    warm: bool,
    viz_dir: Option<&Path>,
    report: &super::summary::ReportArgs,
) -> Result<()> {
    let src = formats::open_sequence(seq).with_context(|| format!("opening {}", seq.display()))?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let (w, h) = src.dims();
    let (mut prev, mut cur) = (Image::<u8>::new(w, h)?, Image::<u8>::new(w, h)?);
    let mut last = FlowField::new(w, h)?;
    let mut prev_name = String::new();
    let mut frames = 0usize;
    let mut n = 0usize;
    let pb = report.bar(src.len_hint(), "flow");
    let want_viz = viz_dir.is_some();
    let mut viz = match viz_dir {
        Some(d) => Some(super::viz::VizOut::create(d, "flow", 2 * w, h)?),
        None => None,
    };
    let (vw, vh) = if want_viz { (w, h) } else { (1, 1) };
    let mut prev_rgb = Image::<imaging::Rgb8>::new(vw, vh)?;
    let (mut colour, mut panel) = (Image::new(vw, vh)?, Image::new(2 * vw, vh)?);
    let title = format!("flow {}", method.name());
    // Flow on this thread; decoding ahead and .flo writing behind.
    let stats = super::pipeline::run(
        src,
        || {
            let copy = Image::<imaging::Rgb8>::new(vw, vh)?;
            Ok((String::new(), FlowField::new(w, h)?, false, copy))
        },
        |meta, rgb, (stem, flow, has, copy)| {
            imaging::color::rgb_to_gray_into(rgb.as_ref(), cur.as_mut())?;
            *has = frames > 0;
            if *has {
                let init = (warm && n > 0).then(|| last.as_ref());
                method
                    .compute_into(prev.as_ref(), cur.as_ref(), init, flow.as_mut())
                    .with_context(|| format!("frame {}", meta.name))?;
                stem.clear();
                let p = Path::new(&prev_name);
                match p.file_stem() {
                    Some(s) => stem.push_str(&s.to_string_lossy()),
                    None => stem.push_str(&prev_name),
                }
                if warm {
                    last.as_mut_slice().copy_from_slice(flow.as_slice());
                }
                n += 1;
                if want_viz {
                    copy.as_mut_slice().copy_from_slice(prev_rgb.as_slice());
                }
            }
            if want_viz {
                prev_rgb.as_mut_slice().copy_from_slice(rgb.as_slice());
            }
            std::mem::swap(&mut prev, &mut cur);
            prev_name.clear();
            prev_name.push_str(&meta.name);
            frames += 1;
            Ok(())
        },
        |_, (stem, flow, has, copy)| {
            if *has {
                formats::write_flo(out.join(format!("{stem}.flo")), flow.as_ref())?;
                if let Some(v) = viz.as_mut() {
                    super::viz::draw_flow(
                        copy.as_ref(),
                        flow.as_ref(),
                        &mut colour,
                        &mut panel,
                        &format!("{title} {stem}"),
                    )?;
                    v.frame_named(stem, &panel)?;
                }
            }
            Ok(())
        },
        &pb,
    )
    .with_context(|| format!("reading {}", seq.display()))?;
    pb.finish_and_clear();
    if frames == 0 {
        bail!("{}: no frames", seq.display());
    }
    if let Some(v) = viz {
        v.finish()?;
    }
    let line = format!(
        "wrote {n} flow fields ({w}x{h}) to {} in {:.1} s",
        out.display(),
        stats.seconds
    );
    report.finish(
        &line,
        &super::summary::Summary {
            command: "flow",
            input: seq,
            output: out,
            frames,
            dims: (w, h),
            seconds: stats.seconds,
            model_seconds: stats.model_seconds,
            details: serde_json::json!({"method": method.name(), "pairs": n}),
        },
    )?;
    Ok(())
}

fn run_analyze(file: &Path, json: bool) -> Result<()> {
    let f = formats::read_flo(file).with_context(|| format!("reading {}", file.display()))?;
    let r = analyze(f.as_ref(), None, &MotionFormParams::default())?;
    let foe = r.foe.map(|e| (e.x, e.y, e.confidence));
    if json {
        let v = serde_json::json!({
            "class": r.class.name(),
            "divergence": r.divergence,
            "curl": r.curl,
            "deformation": r.deformation,
            "mean": r.mean,
            "foe": foe.map(|(x, y, c)| serde_json::json!({"x": x, "y": y, "confidence": c})),
            "time_to_contact": r.time_to_contact,
            "pixels": r.pixels,
        });
        println!("{v}");
        return Ok(());
    }
    println!("dominant motion  {}", r.class.name());
    println!(
        "mean flow        ({:.4}, {:.4}) px/frame",
        r.mean[0], r.mean[1]
    );
    println!("divergence       {:.6} /frame", r.divergence);
    println!("curl             {:.6} /frame", r.curl);
    println!("deformation      {:.6} /frame", r.deformation);
    match foe {
        Some((x, y, c)) => println!("focus of expansion ({x:.2}, {y:.2}) px, confidence {c:.3}"),
        None => println!("focus of expansion none (vectors parallel or no motion)"),
    }
    match r.time_to_contact {
        Some(t) => println!("time to contact  {t:.2} frames"),
        None => println!("time to contact  none (not expanding)"),
    }
    println!("pixels           {}", r.pixels);
    Ok(())
}
