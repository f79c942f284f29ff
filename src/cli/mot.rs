//! `pursuit mot`: multi-object tracking from MOTChallenge detections
//! (`det.txt`) or from a motion detector's blobs, written as MOTChallenge
//! results (`frame,id,x,y,w,h,score,-1,-1,-1`, 1-based boxes).

use anyhow::{Context, Result, bail};
use clap::Args;
use detection::postprocess::{Blob, PostParams, PostProcess};
use detection::{Detector, Pipeline, registry};
use estimation::mot::{
    BBox, Detection, TRACKER_NAMES, TRACKER_PARAMS, TrackerConfig, track_sequence,
};
use formats::{MotLayout, MotRecord};
use imaging::Image;
use imaging::geometry::BoxF;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::detect::key_value;

/// Options of `pursuit mot`.
#[derive(Debug, Args)]
pub struct MotArgs {
    /// The sequence: a MOTChallenge folder (with `img1/`) or any frame sequence.
    #[arg(long, value_name = "SEQ")]
    input: PathBuf,
    /// MOTChallenge detections (`frame,-1,x,y,w,h,score,...`); default `SEQ/det/det.txt` when neither this nor --detector is given.
    #[arg(long, value_name = "FILE", conflicts_with = "detector")]
    detections: Option<PathBuf>,
    /// Detect with this motion detector instead (`pursuit detect --help` lists them); its blobs' boxes are the detections, score 1.
    #[arg(long, value_name = "NAME")]
    detector: Option<String>,
    /// Detector parameter (with --detector), repeatable.
    #[arg(long = "detector-set", value_name = "KEY=VALUE")]
    detector_set: Vec<String>,
    /// Smallest blob area in pixels kept as a detection (with --detector).
    #[arg(long, value_name = "PX", default_value_t = 50)]
    min_area: usize,
    /// Tracker configuration (listed below).
    #[arg(long, value_name = "NAME", default_value = "pursuit")]
    tracker: String,
    /// Tracker parameter, repeatable: `--set max_age=10 --set byte=false`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Output MOTChallenge result file.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Also draw every frame with its tracks (box and id in the track's
    /// colour, the trail of the box's foot point, a legend) as
    /// `DIR/%06d.png` and all frames as `DIR/mot.gif`.
    #[arg(long, value_name = "DIR")]
    viz: Option<PathBuf>,
    #[command(flatten)]
    report: super::summary::ReportArgs,
}

/// The tracker table for `--help`.
pub fn trackers_help() -> String {
    let mut s = String::from("Trackers (--tracker NAME):\n");
    for (n, d) in TRACKER_NAMES {
        s.push_str(&format!("  {n:<10} {d}\n"));
    }
    s.push_str("\nParameters (--set KEY=VALUE; defaults depend on the tracker):\n");
    for (k, d) in TRACKER_PARAMS {
        s.push_str(&format!("  {k:<17} {d}\n"));
    }
    s.push_str(
        "\nExamples:\n  pursuit mot --input MOT17/train/MOT17-04-FRCNN --detections MOT17/train/MOT17-04-FRCNN/det/det.txt --out result.txt\n  pursuit mot --input seq/img1 --detector mog2 --tracker sort --out result.txt --viz /tmp/mot-viz\n  pursuit eval mot --result result.txt --gt MOT17/train/MOT17-04-FRCNN/gt/gt.txt",
    );
    s
}

/// The frames folder of a MOTChallenge sequence, or the input itself.
fn frames_of(input: &Path) -> PathBuf {
    let img1 = input.join("img1");
    if img1.is_dir() {
        img1
    } else {
        input.to_path_buf()
    }
}

/// The boxes of a MOTChallenge record as the tracker's type.
pub fn to_bbox(b: BoxF) -> BBox {
    BBox::new(b.x as f64, b.y as f64, b.w as f64, b.h as f64)
}

fn to_boxf(b: BBox) -> BoxF {
    BoxF::new(b.x as f32, b.y as f32, b.w as f32, b.h as f32)
}

fn detect_blobs(a: &MotArgs, name: &str) -> Result<(Vec<(u32, Detection)>, u32)> {
    let settings = a
        .detector_set
        .iter()
        .map(|s| key_value(s, "--detector-set"))
        .collect::<Result<Vec<_>>>()?;
    let detector = registry::by_name(name, &settings)?;
    let stage = PostProcess::new(PostParams::default())?;
    let mut pipe = Pipeline::new(detector, stage);
    let seq = frames_of(&a.input);
    let src = formats::open_sequence(&seq).with_context(|| format!("opening {}", seq.display()))?;
    let (w, h) = src.dims();
    let mut dets = Vec::new();
    let pb = a.report.bar(src.len_hint(), "detect");
    let mut n = 0u32;
    // Detector on this thread, decoding ahead (nothing to encode per frame).
    super::pipeline::run(
        src,
        || Ok((Image::<u8>::new(w, h)?, Vec::<Blob>::new())),
        |meta, frame, (mask, blobs)| {
            n += 1;
            pipe.apply(frame.into(), mask.as_mut())
                .with_context(|| format!("frame {}", meta.name))?;
            pipe.stage.blobs_into(mask.as_ref(), blobs)?;
            dets.extend(blobs.iter().filter(|b| b.area >= a.min_area).map(|b| {
                let d = Detection {
                    bbox: BBox::new(
                        b.bbox.x as f64,
                        b.bbox.y as f64,
                        b.bbox.width as f64,
                        b.bbox.height as f64,
                    ),
                    score: 1.0,
                };
                (n, d)
            }));
            Ok(())
        },
        |_, _| Ok(()),
        &pb,
    )
    .with_context(|| format!("reading {}", seq.display()))?;
    pb.finish_and_clear();
    Ok((dets, n))
}

pub fn run(a: MotArgs) -> Result<()> {
    let mut config = TrackerConfig::by_name(&a.tracker)?;
    for s in &a.set {
        let (k, v) = key_value(s, "--set")?;
        config.set(&k, &v)?;
    }
    if !a.input.exists() {
        bail!("input {} does not exist", a.input.display());
    }
    let t = Instant::now();
    let (dets, frames, source) = match &a.detector {
        Some(name) => {
            let (m, n) = detect_blobs(&a, name)?;
            (m, n, format!("detector {name}"))
        }
        None => {
            let path = a
                .detections
                .clone()
                .unwrap_or_else(|| a.input.join("det/det.txt"));
            let records = formats::read_mot(&path)
                .with_context(|| format!("reading detections {}", path.display()))?;
            // The frames to track: those of the sequence when it can be
            // listed (a MOT excerpt may have detections past its frames),
            // else every frame the detections mention.
            let seq = frames_of(&a.input);
            let listed = formats::open_sequence(&seq).ok().and_then(|s| s.len_hint());
            let last = records.iter().map(|r| r.frame).max().unwrap_or(0);
            let frames = listed.map_or(last, |n| n as u32);
            let dets: Vec<(u32, Detection)> = records
                .iter()
                .map(|r| {
                    (
                        r.frame,
                        Detection {
                            bbox: to_bbox(r.bbox),
                            score: r.conf as f64,
                        },
                    )
                })
                .collect();
            (dets, frames, path.display().to_string())
        }
    };
    if frames == 0 {
        bail!("no frames to track in {}", a.input.display());
    }
    let records: Vec<MotRecord> = track_sequence(config, &dets, frames)?
        .iter()
        .map(|(f, o)| MotRecord::new(*f, o.id as i64, to_boxf(o.bbox), o.score as f32))
        .collect();
    formats::write_mot(&a.out, &records, MotLayout::Results)
        .with_context(|| format!("writing {}", a.out.display()))?;
    let secs = t.elapsed().as_secs_f64();
    if let Some(d) = &a.viz {
        draw_tracks(&frames_of(&a.input), &records, d, &a.tracker, &a.report)?;
    }
    let ids: std::collections::BTreeSet<i64> = records.iter().map(|r| r.id).collect();
    let line = format!(
        "tracked {frames} frames ({source}, tracker {}): {} boxes, {} tracks -> {} in {secs:.2} s",
        a.tracker,
        records.len(),
        ids.len(),
        a.out.display()
    );
    let size = formats::open_sequence(frames_of(&a.input))
        .map(|s| s.dims())
        .unwrap_or((0, 0));
    a.report.finish(
        &line,
        &super::summary::Summary {
            command: "mot",
            input: &a.input,
            output: &a.out,
            frames: frames as usize,
            dims: size,
            seconds: secs,
            model_seconds: secs,
            details: serde_json::json!({
                "tracker": a.tracker, "boxes": records.len(), "tracks": ids.len(),
            }),
        },
    )?;
    Ok(())
}

/// Frames of trail drawn per track by `--viz`.
const TRAIL: usize = 30;

/// `--viz`: a second pass over the frames drawing each frame's records
/// (a MOT result is known only once the whole sequence is tracked).
fn draw_tracks(
    seq: &Path,
    records: &[MotRecord],
    dir: &Path,
    tracker: &str,
    report: &super::summary::ReportArgs,
) -> Result<()> {
    use imaging::draw::{draw_box, draw_line, draw_text, palette_color};
    use std::collections::{BTreeMap, HashMap, VecDeque};
    let src = formats::open_sequence(seq)
        .with_context(|| format!("--viz needs the frames: opening {}", seq.display()))?;
    let (w, h) = src.dims();
    let mut by_frame: BTreeMap<u32, Vec<&MotRecord>> = BTreeMap::new();
    for r in records {
        by_frame.entry(r.frame).or_default().push(r);
    }
    let mut viz = super::viz::VizOut::create(dir, "mot", w, h)?;
    let mut trails: HashMap<i64, VecDeque<(i64, i64)>> = HashMap::new();
    let pb = report.bar(src.len_hint(), "mot --viz");
    super::pipeline::run(
        src,
        || Ok(Image::<imaging::Rgb8>::new(w, h)?),
        |_, frame, copy| {
            copy.as_mut_slice().copy_from_slice(frame.as_slice());
            Ok(())
        },
        |meta, img| {
            let number = meta.index as u32 + 1;
            let now = by_frame.get(&number).map_or(&[][..], |v| v.as_slice());
            trails.retain(|id, _| now.iter().any(|r| r.id == *id));
            for r in now {
                let c = palette_color(r.id.unsigned_abs() as u32);
                let b = r.bbox; // 0-based in memory (1-based only in the file)
                let foot = ((b.x + b.w / 2.0).round() as i64, (b.y + b.h).round() as i64);
                let tr = trails.entry(r.id).or_default();
                tr.push_back(foot);
                if tr.len() > TRAIL {
                    tr.pop_front();
                }
                for seg in tr.make_contiguous().windows(2) {
                    draw_line(img.as_mut(), seg[0], seg[1], c, 1);
                }
                draw_box(img.as_mut(), b, c, 2);
                let at = (b.x.round() as i64, b.y.round() as i64 - 9);
                draw_text(img.as_mut(), at, &r.id.to_string(), c, 1, Some([0, 0, 0]));
            }
            super::viz::legend(
                img.as_mut(),
                &format!("mot {tracker}  frame {number}  {} tracks", now.len()),
                &[
                    ("box + id (colour = id)", palette_color(1)),
                    ("foot trail", palette_color(2)),
                ],
            );
            viz.frame(number as u64, img)
        },
        &pb,
    )
    .with_context(|| format!("reading {}", seq.display()))?;
    pb.finish_and_clear();
    viz.finish()?;
    Ok(())
}
