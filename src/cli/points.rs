//! `pursuit points`: KLT point tracking over a frame sequence (Shi-Tomasi
//! features, pyramidal Lucas-Kanade, forward-backward and residual checks,
//! re-detection), written as a point-track CSV
//! (`frame,track_id,x,y,status,error`, FORMATS.md) and optionally drawn as
//! tracklet trails.

use anyhow::{Context, Result, bail};
use clap::Args;
use flow::sparse::{KltParams, KltTracker};
use formats::{PointTrackRecord, PointTrackWriter};
use imaging::draw::{MarkerKind, draw_line, draw_marker, palette_color};
use imaging::{Image, Point2};
use std::collections::HashMap;
use std::path::PathBuf;

use super::{pipeline, summary};

/// Trail length drawn by `--viz`, in frames.
const TRAIL: usize = 12;

/// Options of `pursuit points`.
#[derive(Debug, Args)]
pub struct PointsArgs {
    /// Frame sequence: a folder of images, a printf pattern (`in%06d.jpg`), a `.y4m` or a video.
    #[arg(long, value_name = "SEQ")]
    input: PathBuf,
    /// Tracklets kept alive at most (Shi-Tomasi maxCorners).
    #[arg(long, value_name = "N", default_value_t = 500)]
    max_corners: usize,
    /// Tracker parameter, repeatable: `--set win_size=15 --set fb_threshold=0.5` (listed below).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Output point-track CSV (`frame,track_id,x,y,status,error`).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Also draw every frame with its tracklet trails (one colour per
    /// tracklet id, a cross at the current point, a legend) as
    /// `DIR/%06d.png`, and all frames as `DIR/points.gif`.
    #[arg(long, value_name = "DIR")]
    viz: Option<PathBuf>,
    #[command(flatten)]
    report: summary::ReportArgs,
}

/// The parameter table for `--help`.
pub fn params_help() -> String {
    let mut s = String::from("Parameters (--set KEY=VALUE, default in brackets):\n");
    for (k, d, what) in KltParams::KEYS {
        s.push_str(&format!("  {k} [{d}]: {what}\n"));
    }
    s.push_str(
        "\nExamples:\n  pursuit points --input otb/Crossing/img --out crossing.csv\n  pursuit points --input seq/ --max-corners 200 --set fb_threshold=0.5 --set residual=ssd --out tracks.csv --viz trails/",
    );
    s
}

pub fn run(a: PointsArgs) -> Result<()> {
    let mut params = KltParams::default();
    params.max_corners = a.max_corners;
    for s in &a.set {
        match s.split_once('=') {
            Some((k, v)) if !k.trim().is_empty() => params.set(k.trim(), v.trim())?,
            _ => bail!("--set `{s}`: expected KEY=VALUE"),
        }
    }
    let mut klt = KltTracker::new(params)?;
    let src = formats::open_sequence(&a.input)
        .with_context(|| format!("opening {}", a.input.display()))?;
    let mut viz = match &a.viz {
        Some(d) => {
            let (w, h) = src.dims();
            Some(super::viz::VizOut::create(d, "points", w, h)?)
        }
        None => None,
    };
    let mut csv = PointTrackWriter::create(&a.out)?;
    let (w, h) = src.dims();
    let mut gray = Image::<u8>::new(w, h)?;
    let mut trails: HashMap<u64, Vec<Point2>> = HashMap::new();
    let pb = a.report.bar(src.len_hint(), "points");
    let want_viz = a.viz.is_some();
    // KLT on this thread; decoding ahead, CSV rows and --viz trails behind.
    let mut ended = 0usize;
    let stats = pipeline::run(
        src,
        || {
            Ok((
                Vec::<flow::sparse::KltPoint>::new(),
                Image::<imaging::Rgb8>::new(w, h)?,
            ))
        },
        |meta, frame, (records, copy)| {
            imaging::color::rgb_to_gray_into(frame.as_ref(), gray.as_mut())?;
            klt.push_frame(gray.as_ref())
                .with_context(|| format!("frame {}", meta.name))?;
            records.clear();
            records.extend_from_slice(klt.records());
            // Ended tracklets are drained every frame (memory stays flat
            // on long streams); only their number is kept.
            ended += klt.drain_finished().count();
            if want_viz {
                copy.as_mut_slice().copy_from_slice(frame.as_slice());
            }
            Ok(())
        },
        |meta, (records, frame)| {
            let number = meta.number_or_index();
            for r in records.iter() {
                csv.write(&PointTrackRecord {
                    frame: number,
                    track_id: r.id,
                    x: r.pt.x,
                    y: r.pt.y,
                    status: u8::from(r.tracked),
                    error: r.error,
                })?;
            }
            if let Some(v) = viz.as_mut() {
                for r in records.iter() {
                    if r.tracked {
                        let tr = trails.entry(r.id).or_default();
                        tr.push(r.pt);
                        if tr.len() > TRAIL {
                            tr.remove(0);
                        }
                    } else {
                        trails.remove(&r.id);
                    }
                }
                let at = |p: Point2| (p.x.round() as i64, p.y.round() as i64);
                for (id, tr) in &trails {
                    let c = palette_color(*id as u32);
                    for s in tr.windows(2) {
                        draw_line(frame.as_mut(), at(s[0]), at(s[1]), c, 1);
                    }
                    if let Some(&p) = tr.last() {
                        draw_marker(frame.as_mut(), at(p), MarkerKind::Cross, 5, c, 1);
                    }
                }
                let live = records.iter().filter(|r| r.tracked).count();
                super::viz::legend(
                    frame.as_mut(),
                    &format!("points KLT  frame {number}  {live} tracked"),
                    &[("trail (colour = id)", palette_color(1))],
                );
                v.frame(number, frame)?;
            }
            Ok(())
        },
        &pb,
    )
    .with_context(|| format!("reading {}", a.input.display()))?;
    pb.finish_and_clear();
    let n = stats.frames;
    if n == 0 {
        bail!("{}: no frames", a.input.display());
    }
    csv.finish()?;
    if let Some(v) = viz {
        v.finish()?;
    }
    let kills = klt.kills();
    let secs = stats.seconds;
    let total = ended + klt.into_tracklets().len();
    let line = format!(
        "tracked {} tracklets over {n} frames ({w}x{h}) in {secs:.1} s ({:.1} fps) -> {}; killed: lost {}, forward-backward {}, previous patch {}, initial patch {}",
        total,
        n as f64 / secs.max(1e-9),
        a.out.display(),
        kills.lost,
        kills.forward_backward,
        kills.previous_patch,
        kills.initial_patch
    );
    a.report.finish(
        &line,
        &summary::Summary {
            command: "points",
            input: &a.input,
            output: &a.out,
            frames: n,
            dims: (w, h),
            seconds: stats.seconds,
            model_seconds: stats.model_seconds,
            details: serde_json::json!({"tracklets": total}),
        },
    )?;
    Ok(())
}
