//! `pursuit detect`: run a motion detector over a frame sequence and write
//! CDnet-layout masks (`bin%06d.png`, numbered like the input frames) and,
//! optionally, one CSV row per blob.

use anyhow::{Context, Result, bail};
use clap::Args;
use detection::postprocess::{Blob, PostParams, PostProcess};
use detection::{Detector, Pipeline, registry};
use imaging::Image;
use std::io::Write;
use std::path::PathBuf;

use super::{pipeline, summary};

/// The default detection method of `pursuit detect` (and the demo).
pub const DEFAULT_METHOD: &str = "sample-consensus";

/// Options of `pursuit detect`.
#[derive(Debug, Args)]
pub struct DetectArgs {
    /// Frame sequence: a folder of images, a printf pattern (`in%06d.jpg`), a `.y4m` or a video.
    #[arg(long, value_name = "SEQ")]
    input: PathBuf,
    /// Detection method (listed below).
    #[arg(long, value_name = "NAME", default_value = DEFAULT_METHOD)]
    method: String,
    /// Method parameter, repeatable: `--set history=200 --set var_threshold=25`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Post-processing parameter, repeatable: median=3, open=0, close=5,
    /// min_area=15, fill_holes=true, shadow_as_background=true (the defaults).
    #[arg(long = "post", value_name = "KEY=VALUE")]
    post: Vec<String>,
    /// No post-processing: the detector's raw masks (e.g. for OpenCV parity).
    #[arg(long, conflicts_with = "post")]
    raw: bool,
    /// Keep shadow labels (127) in the output masks instead of background.
    #[arg(long)]
    shadows: bool,
    /// Output folder for `bin%06d.png` (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Also write the blobs of every mask as CSV: `frame,blob,x,y,area,bx,by,bw,bh`.
    #[arg(long, value_name = "FILE")]
    blobs: Option<PathBuf>,
    /// Annotated frames (`NNNNNN.png`: the mask over the frame, shadows,
    /// blob boxes with ids, a legend) and all of them as `detect.gif`.
    #[arg(long, value_name = "DIR")]
    viz: Option<PathBuf>,
    #[command(flatten)]
    report: summary::ReportArgs,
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
        "\nChoosing a method: the default, sample-consensus, is at or near the best here on every \
         scene measured (F, default post-processing): CDnet traffic 0.732 and highway 0.979 (mog2 \
         0.504 / 0.797, OpenCV's best 0.720 / 0.971), synthetic battery-1a 0.982, battery-2 0.837, \
         shadows scene `background` 0.971 (mog2 0.980, 0.835, 0.988): it labels cast shadows 127 \
         (`--set shadows=false` to keep them foreground). mog2 is the choice for a static camera \
         with deep shadows (its per-pixel variance fits them more tightly).\n",
    );
    s.push_str(
        "\nExamples:\n  pursuit detect --input cdnet/baseline/highway/input --method sample-consensus --out /tmp/highway\n  pursuit detect --input seq/ --method mog2 --set history=200 --raw --shadows --out masks/ --blobs blobs.csv\n  pursuit detect --input seq/ --method mog2 --out masks/ --viz /tmp/detect-viz",
    );
    s
}

pub(super) fn key_value(s: &str, what: &str) -> Result<(String, String)> {
    match s.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() => Ok((k.trim().to_string(), v.trim().to_string())),
        _ => bail!("{what} `{s}`: expected KEY=VALUE"),
    }
}

pub fn run(a: DetectArgs) -> Result<()> {
    let settings = a
        .set
        .iter()
        .map(|s| key_value(s, "--set"))
        .collect::<Result<Vec<_>>>()?;
    let mut post = if a.raw {
        PostParams::off()
    } else {
        PostParams::default()
    };
    for s in &a.post {
        let (k, v) = key_value(s, "--post")?;
        post.set(&k, &v)?;
    }
    if a.shadows {
        post.shadow_as_background = false;
    }
    let detector = registry::by_name(&a.method, &settings)?;
    let stage = PostProcess::new(post)?;
    let mut pipe = Pipeline::new(detector, stage);
    let src = formats::open_sequence(&a.input)
        .with_context(|| format!("opening {}", a.input.display()))?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let mut csv = match &a.blobs {
        Some(p) => {
            let mut f = formats::AtomicFile::create(p)?;
            writeln!(f.writer(), "frame,blob,x,y,area,bx,by,bw,bh")
                .with_context(|| format!("writing {}", p.display()))?;
            Some(f)
        }
        None => None,
    };
    let (w, h) = src.dims();
    let want_viz = a.viz.is_some();
    let want_blobs = csv.is_some() || want_viz;
    let mut viz = match &a.viz {
        Some(d) => Some(super::viz::VizOut::create(d, "detect", w, h)?),
        None => None,
    };
    let title = format!("detect {}", a.method);
    let pb = a.report.bar(src.len_hint(), "detect");
    let mut blob_count = 0usize;
    // Model on this thread; decoding ahead and PNG/CSV writing behind.
    let stats = pipeline::run(
        src,
        || {
            let copy = Image::<imaging::Rgb8>::new(
                if want_viz { w } else { 1 },
                if want_viz { h } else { 1 },
            )?;
            Ok((Image::<u8>::new(w, h)?, Vec::<Blob>::new(), copy))
        },
        |meta, frame, (mask, blobs, copy)| {
            pipe.apply(frame.into(), mask.as_mut())
                .with_context(|| format!("frame {}", meta.name))?;
            if want_blobs {
                pipe.stage.blobs_into(mask.as_ref(), blobs)?;
            }
            if want_viz {
                copy.as_mut_slice().copy_from_slice(frame.as_slice());
            }
            Ok(())
        },
        |meta, (mask, blobs, copy)| {
            let number = meta.number_or_index();
            formats::write_cdnet_result(&a.out, number, mask.as_ref(), a.shadows)?;
            if let Some(f) = csv.as_mut() {
                let wr = f.writer();
                for b in blobs.iter() {
                    writeln!(
                        wr,
                        "{number},{},{:.2},{:.2},{},{},{},{},{}",
                        b.id,
                        b.centroid.x,
                        b.centroid.y,
                        b.area,
                        b.bbox.x,
                        b.bbox.y,
                        b.bbox.width,
                        b.bbox.height
                    )
                    .context("writing the blobs CSV")?;
                }
                blob_count += blobs.len();
            }
            if let Some(v) = viz.as_mut() {
                super::viz::draw_detection(copy, mask.as_ref(), blobs, &title, number)?;
                v.frame(number, copy)?;
            }
            Ok(())
        },
        &pb,
    )
    .with_context(|| format!("reading {}", a.input.display()))?;
    pb.finish_and_clear();
    if let Some(f) = csv {
        f.commit()?;
    }
    if let Some(v) = viz {
        v.finish()?;
    }
    let n = stats.frames;
    if n == 0 {
        bail!("{} has no frames", a.input.display());
    }
    let line = format!(
        "wrote {n} masks ({w}x{h}, {}{}) to {} in {:.1} s ({:.1} fps)",
        a.method,
        if a.raw { ", raw" } else { "" },
        a.out.display(),
        stats.seconds,
        stats.fps()
    );
    a.report.finish(
        &line,
        &summary::Summary {
            command: "detect",
            input: &a.input,
            output: &a.out,
            frames: n,
            dims: (w, h),
            seconds: stats.seconds,
            model_seconds: stats.model_seconds,
            details: serde_json::json!({
                "method": a.method, "raw": a.raw,
                "blobs": a.blobs.as_ref().map(|_| blob_count),
            }),
        },
    )?;
    Ok(())
}
