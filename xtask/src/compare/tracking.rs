//! Single-object tracking against OpenCV on the OTB sequences of the data
//! folder: each of our trackers (`appearance::registry`, defaults, one
//! thread) and OpenCV's legacy MOSSE, KCF, CSRT, MedianFlow and a
//! hue-histogram CamShift (`xtask/scripts/opencv_tracking.py`, with
//! `cv2.setNumThreads(0)`: OpenCV's sequential mode, one thread) run one pass from the first ground-truth box on the same
//! frames in the same run; both sides are scored by `appearance::metrics`
//! (frames where OpenCV reports failure count as misses). Prints success
//! AUC and precision at 20 px per sequence, their means, frames per second
//! of init + update (decoding excluded on both sides; both sides convert to
//! gray inside the tracker: OpenCV's MOSSE the box's sub-window, ours the
//! pixels the window reads), and the speed ratios of the pairs (mosse /
//! MOSSE, kcf / KCF, staple / CSRT). The windows differ: OpenCV's MOSSE
//! filters the box itself (its DFT size), ours about twice the box in each
//! direction (`padding` 2, about 4x the pixels), so the `mosse/pad1` row
//! runs ours at OpenCV's window for a same-work speed comparison.

use crate::eval::tracking::{OtbSequence, load_otb, track};
use anyhow::{Context, Result, bail};
use appearance::{metrics, registry};
use clap::Args;
use imaging::BoxF;
use std::path::Path;
use std::process::Command;

/// Options of the tracking comparison.
#[derive(Debug, Clone, Args)]
pub struct TrackingArgs {
    /// Run only the tracking comparison.
    #[arg(long, conflicts_with = "no_tracking")]
    pub tracking_only: bool,
    /// Skip the tracking comparison.
    #[arg(long)]
    pub no_tracking: bool,
}

/// One tracker's results over the sequences.
struct Scored {
    name: String,
    /// `(auc, precision20)` per sequence.
    per_seq: Vec<(f64, f64)>,
    frames: usize,
    seconds: f64,
}

impl Scored {
    fn mean(&self, i: usize) -> f64 {
        let n = self.per_seq.len().max(1) as f64;
        self.per_seq
            .iter()
            .map(|s| if i == 0 { s.0 } else { s.1 })
            .sum::<f64>()
            / n
    }
    fn fps(&self) -> f64 {
        self.frames as f64 / self.seconds.max(1e-9)
    }
}

/// Our rows: every registry tracker with its defaults, then MOSSE at
/// OpenCV's window (the box, `padding=1`).
/// A row: its name, the registry tracker, and its `key=value` settings.
type ExtraRow = (
    &'static str,
    &'static str,
    &'static [(&'static str, &'static str)],
);

const EXTRA: &[ExtraRow] = &[("mosse/pad1", "mosse", &[("padding", "1")])];

fn ours(seqs: &[OtbSequence]) -> Result<Vec<Scored>> {
    let mut out = Vec::new();
    let plain = registry::trackers()
        .iter()
        .map(|i| (i.name, i.name, &[][..]));
    for (row, name, set) in plain.chain(EXTRA.iter().copied()) {
        let mut s = Scored {
            name: row.to_string(),
            per_seq: vec![],
            frames: 0,
            seconds: 0.0,
        };
        for seq in seqs {
            let set: Vec<(String, String)> = set
                .iter()
                .map(|&(k, v)| (k.to_string(), v.to_string()))
                .collect();
            let mut t = registry::by_name(name, &set)?;
            let (boxes, secs) = track(t.as_mut(), seq)?;
            let sc = metrics::score(&boxes, &seq.gt);
            s.per_seq.push((sc.auc, sc.precision20));
            s.frames += seq.frames.len();
            s.seconds += secs;
        }
        out.push(s);
    }
    Ok(out)
}

fn opencv(
    python: &str,
    root: &Path,
    data: &Path,
    seqs: &[OtbSequence],
) -> Result<(String, Vec<Scored>)> {
    let script = root
        .join("xtask")
        .join("scripts")
        .join("opencv_tracking.py");
    let out = Command::new(python)
        .arg(&script)
        .arg("--data")
        .arg(data)
        .arg("--threads")
        .arg("0")
        .args(seqs.iter().map(|s| &s.name))
        .output()
        .with_context(|| format!("running {python} {}", script.display()))?;
    if !out.status.success() {
        bail!(
            "the OpenCV side failed (needs cv2 with contrib: `pip install opencv-contrib-python-headless`): {}",
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).context("parsing the OpenCV JSON")?;
    let version = v["opencv"].as_str().unwrap_or("?").to_string();
    let mut scored: Vec<Scored> = Vec::new();
    for seq in seqs {
        let Some(res) = v["sequences"][&seq.name].as_object() else {
            bail!("the OpenCV side has no results for {}", seq.name);
        };
        for (tname, r) in res {
            let boxes: Vec<BoxF> = r["boxes"]
                .as_array()
                .map(|a| {
                    a.iter()
                        .map(|b| match b.as_array() {
                            Some(b) if b.len() == 4 => {
                                let f = |i: usize| b[i].as_f64().unwrap_or(f64::NAN) as f32;
                                BoxF::new(f(0), f(1), f(2), f(3))
                            }
                            _ => BoxF::new(f32::NAN, f32::NAN, f32::NAN, f32::NAN),
                        })
                        .collect()
                })
                .unwrap_or_default();
            let sc = metrics::score(&boxes, &seq.gt);
            let secs = r["seconds"].as_f64().unwrap_or(f64::NAN);
            let entry = match scored.iter_mut().position(|s| &s.name == tname) {
                Some(i) => &mut scored[i],
                None => {
                    scored.push(Scored {
                        name: tname.clone(),
                        per_seq: vec![],
                        frames: 0,
                        seconds: 0.0,
                    });
                    scored.last_mut().expect("just pushed")
                }
            };
            entry.per_seq.push((sc.auc, sc.precision20));
            entry.frames += seq.frames.len();
            entry.seconds += secs;
        }
    }
    Ok((version, scored))
}

/// Runs the comparison and prints the tables.
pub fn run(root: &Path, python: &str, data: &Path) -> Result<()> {
    let seqs = load_otb(data)?;
    if seqs.is_empty() {
        bail!("no OTB sequence under {}", data.join("otb").display());
    }
    let mine = ours(&seqs)?;
    let (version, theirs) = match opencv(python, root, data, &seqs) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("NOTE: the OpenCV rows are missing: {e:#}");
            (String::from("-"), Vec::new())
        }
    };
    println!(
        "\nSingle-object tracking, OTB one-pass from the first box; ours 1 thread, OpenCV {version} 1 thread (setNumThreads(0))"
    );
    print!("| {:<16} |", "tracker");
    for s in &seqs {
        print!(" {:>20} |", s.name.trim_start_matches("otb/"));
    }
    println!(" {:>9} | {:>9} | {:>9} |", "mean AUC", "mean P20", "fps");
    for (side, rows) in [("", &mine), ("cv2 ", &theirs)] {
        for r in rows.iter() {
            print!("| {:<16} |", format!("{side}{}", r.name));
            for (a, p) in &r.per_seq {
                print!(" {:>20} |", format!("{a:.3} / {p:.3}"));
            }
            println!(
                " {:>9.3} | {:>9.3} | {:>9.1} |",
                r.mean(0),
                r.mean(1),
                r.fps()
            );
        }
    }
    println!("(per sequence: AUC / precision at 20 px)");
    let find = |rows: &[Scored], n: &str| rows.iter().find(|r| r.name == n).map(Scored::fps);
    for (a, b) in [
        ("mosse", "MOSSE"),
        ("mosse/pad1", "MOSSE"),
        ("kcf", "KCF"),
        ("staple", "CSRT"),
        ("camshift", "CamShift-hue"),
    ] {
        if let (Some(x), Some(y)) = (find(&mine, a), find(&theirs, b)) {
            println!("speed {a} / cv2 {b}: {:.2}x", x / y);
        }
    }
    Ok(())
}
