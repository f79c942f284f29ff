//! `pursuit track`: run a single-object tracker over a frame sequence from
//! an initial box and write one OTB `x,y,w,h` line per frame.
//!
//! Convention: boxes in and out are OTB's, 1-based (the first pixel is
//! (1, 1)), like `groundtruth_rect.txt`: `--init` takes the first line of a
//! ground-truth file as is, and `--out` scores directly with `pursuit eval
//! boxes`. Frame 1's line is the initial box (clipped to the frame, see
//! `appearance::tracker`).

use anyhow::{Context, Result, bail};
use appearance::{Tracker, registry};
use clap::Args;
use imaging::{BoxF, Image};
use std::path::PathBuf;

use super::{pipeline, summary};

/// Options of `pursuit track`.
#[derive(Debug, Args)]
pub struct TrackArgs {
    /// Frame sequence: a folder of images (OTB `img/`), a printf pattern, a `.y4m` or a video.
    #[arg(long, value_name = "SEQ")]
    input: PathBuf,
    /// Initial box `x,y,w,h`, OTB convention (1-based top-left corner, width, height).
    #[arg(long, value_name = "X,Y,W,H", allow_hyphen_values = true)]
    init: String,
    /// Tracker (listed below).
    #[arg(long, value_name = "NAME", default_value = "staple")]
    tracker: String,
    /// Tracker parameter, repeatable: `--set learning_rate=0.2`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Output boxes, one OTB `x,y,w,h` line per frame.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Motion filter around the tracker: `kalman` (constant-velocity box) or
    /// `particle` (Condensation); it predicts the search window and carries
    /// the tracker through occlusions (lost frames report the prediction).
    #[arg(long, value_name = "KIND", value_parser = ["kalman", "particle"])]
    filter: Option<String>,
    /// Also write every frame with its box and the trail of its centre
    /// drawn as `DIR/%06d.png` (green: tracking, yellow: uncertain, red:
    /// lost; a legend names the tracker) and all frames as `DIR/track.gif`.
    #[arg(long, value_name = "DIR")]
    viz: Option<PathBuf>,
    #[command(flatten)]
    report: summary::ReportArgs,
}

/// The tracker table for `--help`.
pub fn trackers_help() -> String {
    let mut s = String::from(
        "Trackers (--tracker NAME; parameters with --set KEY=VALUE, default in brackets):\n",
    );
    for t in registry::trackers() {
        s.push_str(&format!("  {:<10} {}\n", t.name, t.description));
        for (k, d, what) in t.params {
            s.push_str(&format!("      {k} [{d}]: {what}\n"));
        }
    }
    s.push_str(
        "\nBoxes in and out are OTB's x,y,w,h, 1-based.\n\nExamples:\n  pursuit track --input otb/Crossing/img --init 205,151,17,50 --tracker staple --out crossing.txt\n  pursuit eval boxes --result crossing.txt --gt otb/Crossing/groundtruth_rect.txt\n  pursuit track --input seq/ --init 10,20,30,40 --tracker mosse --set psr_lost=5.7 --out b.txt --viz /tmp/viz\n  pursuit track --input seq/ --init 10,20,30,40 --tracker mosse --filter kalman --out b.txt",
    );
    s
}

/// Frames of box-centre trail drawn by `--viz`.
const TRAIL: usize = 30;

pub(super) fn parse_init(s: &str) -> Result<BoxF> {
    Ok(formats::parse_init_box(s, "--init")?)
}

fn key_value(s: &str) -> Result<(String, String)> {
    match s.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() => Ok((k.trim().to_string(), v.trim().to_string())),
        _ => bail!("--set `{s}`: expected KEY=VALUE"),
    }
}

pub fn run(a: TrackArgs) -> Result<()> {
    let settings = a
        .set
        .iter()
        .map(|s| key_value(s))
        .collect::<Result<Vec<_>>>()?;
    let init = parse_init(&a.init)?;
    let mut tracker = registry::by_name(&a.tracker, &settings)?;
    if let Some(kind) = &a.filter {
        let params = appearance::FilterParams::new(kind.parse()?);
        tracker = Box::new(appearance::Filtered::new(tracker, params)?);
    }
    let src = formats::open_sequence(&a.input)
        .with_context(|| format!("opening {}", a.input.display()))?;
    let (w, h) = src.dims();
    let mut viz = match &a.viz {
        Some(d) => Some(super::viz::VizOut::create(d, "track", w, h)?),
        None => None,
    };
    let title = format!(
        "track {}{}",
        a.tracker,
        a.filter
            .as_ref()
            .map_or(String::new(), |f| format!(" + {f}"))
    );
    let mut trail: std::collections::VecDeque<(i64, i64)> =
        std::collections::VecDeque::with_capacity(TRAIL + 1);
    let mut boxes: Vec<BoxF> = Vec::with_capacity(src.len_hint().unwrap_or(0));
    let pb = a.report.bar(src.len_hint(), "track");
    let mut lost = 0usize;
    let want_viz = a.viz.is_some();
    // Tracker on this thread; decoding ahead and --viz drawing/PNG writing behind.
    let stats = pipeline::run(
        src,
        || {
            Ok((
                BoxF::new(0.0, 0.0, 1.0, 1.0),
                appearance::TrackState::Tracking,
                Image::<imaging::Rgb8>::new(w, h)?,
            ))
        },
        |meta, frame, (b, state, copy)| {
            (*b, *state) = if boxes.is_empty() {
                let b = tracker.init(frame.as_ref(), init).with_context(|| {
                    format!("initialising `{}` on frame {}", a.tracker, meta.name)
                })?;
                (b, appearance::TrackState::Tracking)
            } else {
                let r = tracker
                    .update(frame.as_ref())
                    .with_context(|| format!("frame {}", meta.name))?;
                (r.bbox, r.state)
            };
            if *state == appearance::TrackState::Lost {
                lost += 1;
            }
            boxes.push(*b);
            if want_viz {
                copy.as_mut_slice().copy_from_slice(frame.as_slice());
            }
            Ok(())
        },
        |meta, (b, state, copy)| {
            if let Some(v) = viz.as_mut() {
                const TRACKING: imaging::Rgb8 = [0, 255, 0];
                const UNCERTAIN: imaging::Rgb8 = [255, 220, 0];
                const LOST: imaging::Rgb8 = [255, 0, 0];
                let colour = match state {
                    appearance::TrackState::Tracking => TRACKING,
                    appearance::TrackState::Uncertain => UNCERTAIN,
                    appearance::TrackState::Lost => LOST,
                };
                let (cx, cy) = b.center();
                trail.push_back((cx.round() as i64, cy.round() as i64));
                if trail.len() > TRAIL {
                    trail.pop_front();
                }
                for seg in trail.make_contiguous().windows(2) {
                    imaging::draw::draw_line(copy.as_mut(), seg[0], seg[1], [0, 200, 255], 1);
                }
                imaging::draw::draw_box(copy.as_mut(), *b, colour, 2);
                let number = meta.index as u64 + 1;
                super::viz::legend(
                    copy.as_mut(),
                    &format!("{title}  frame {number}"),
                    &[
                        ("tracking", TRACKING),
                        ("uncertain", UNCERTAIN),
                        ("lost", LOST),
                        ("trail", [0, 200, 255]),
                    ],
                );
                v.frame(number, copy)?;
            }
            Ok(())
        },
        &pb,
    )
    .with_context(|| format!("reading {}", a.input.display()))?;
    pb.finish_and_clear();
    if boxes.is_empty() {
        bail!("{} has no frames", a.input.display());
    }
    formats::write_otb(&a.out, &boxes)?;
    if let Some(v) = viz {
        v.finish()?;
    }
    let line = format!(
        "wrote {} boxes ({}) to {} ({lost} frames lost; {:.1} fps tracking, {:.1} fps job)",
        boxes.len(),
        tracker.name(),
        a.out.display(),
        boxes.len() as f64 / f64::max(stats.model_seconds, 1e-9),
        stats.fps()
    );
    a.report.finish(
        &line,
        &summary::Summary {
            command: "track",
            input: &a.input,
            output: &a.out,
            frames: stats.frames,
            dims: (w, h),
            seconds: stats.seconds,
            model_seconds: stats.model_seconds,
            details: serde_json::json!({"tracker": a.tracker, "lost_frames": lost}),
        },
    )?;
    Ok(())
}
