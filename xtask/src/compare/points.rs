//! Sparse flow against OpenCV (issue 9), in one run:
//! - accuracy: on every Middlebury pair, the same Shi-Tomasi corners
//!   (`goodFeaturesToTrack(500, 0.01, 10)` rules, ours) tracked by our
//!   `PyramidLk` and by `cv2.calcOpticalFlowPyrLK` with the same
//!   parameters (OpenCV's defaults); mean end-point error against
//!   `flow10.flo` over the points each side tracked, and over the points
//!   both tracked;
//! - speed: 100, 500 and 2000 corners of Middlebury Grove2 (640x480)
//!   tracked from frame10 to frame11, pyramid building included (both
//!   frames prepared, as a pair call) and excluded (ours: both frames
//!   pushed beforehand; OpenCV's Python binding cannot take prebuilt
//!   pyramids, so its time is estimated as the pair call minus the same
//!   call with one point, which builds the same pyramids: the former
//!   estimate, minus `cv2.buildOpticalFlowPyramid` of both frames, came
//!   out near zero for 100 points since that call, returning new Python
//!   arrays, costs more than the pair call's own building), one thread
//!   and all, fastest of `--runs`.

use crate::eval::points::{MIDDLEBURY, endpoint_errors, middlebury_pair};
use crate::timing::{fastest_time, with_threads};
use anyhow::{Context, Result, bail};
use clap::Args;
use flow::sparse::{LkParams, PointStatus, PyramidLk, SparseFlow, TrackedPoint};
use imaging::Point2;
use imaging::corners::{GoodFeaturesParams, good_features_to_track};
use std::path::Path;
use std::process::Command;

/// Options of the sparse-flow comparison.
#[derive(Debug, Clone, Args)]
pub struct PointsArgs {
    /// Run only the sparse-flow comparison.
    #[arg(long)]
    pub points_only: bool,
    /// Skip the sparse-flow comparison.
    #[arg(long, conflicts_with = "points_only")]
    pub no_points: bool,
}

fn write_points(path: &Path, pts: &[Point2]) -> Result<()> {
    let s: String = pts.iter().map(|p| format!("{} {}\n", p.x, p.y)).collect();
    std::fs::write(path, s).with_context(|| format!("writing {}", path.display()))
}

fn opencv(
    python: &str,
    script: &Path,
    job: &Path,
    threads: usize,
    runs: usize,
) -> Result<serde_json::Value> {
    let out = Command::new(python)
        .arg(script)
        .arg("--job")
        .arg(job)
        .arg("--threads")
        .arg(threads.to_string())
        .arg("--runs")
        .arg(runs.to_string())
        .output()
        .with_context(|| format!("running {python} {}", script.display()))?;
    if !out.status.success() {
        bail!(
            "the OpenCV side failed (is cv2 installed?): {}",
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    serde_json::from_slice(&out.stdout).context("parsing the OpenCV side's JSON")
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// Runs the sparse-flow comparison on `data` (the benchmark folder).
pub fn run(root: &Path, python: &str, data: &Path, runs: usize) -> Result<()> {
    let script = root.join("xtask").join("scripts").join("opencv_points.py");
    let dir = tempfile::tempdir()?;
    let prm = LkParams::default();
    let params = serde_json::json!({
        "win_size": prm.win_size, "max_level": prm.max_level, "max_iter": prm.max_iter,
        "epsilon": prm.epsilon, "min_eig_threshold": prm.min_eig_threshold,
    });
    let mut lk = PyramidLk::new(prm)?;

    // Accuracy.
    let mut pairs = Vec::new();
    let mut jobs = Vec::new();
    for seq in MIDDLEBURY {
        let p = middlebury_pair(data, seq)?;
        let (f0, f1, pts) = (
            dir.path().join(format!("{seq}0.png")),
            dir.path().join(format!("{seq}1.png")),
            dir.path().join(format!("{seq}.txt")),
        );
        formats::save_png_gray(&f0, p.f0.as_ref())?;
        formats::save_png_gray(&f1, p.f1.as_ref())?;
        write_points(&pts, &p.points)?;
        jobs.push(serde_json::json!({"name": seq, "f0": f0, "f1": f1, "points": pts}));
        pairs.push((seq, p));
    }
    let job = dir.path().join("accuracy.json");
    std::fs::write(
        &job,
        serde_json::to_string(&serde_json::json!({"params": params, "pairs": jobs}))?,
    )?;
    let cv = opencv(python, &script, &job, 0, 1)?;
    println!(
        "Sparse flow vs OpenCV {}: Middlebury, goodFeaturesToTrack(500, 0.01, 10) corners of frame10, \
         winSize 21, maxLevel 3, 30 iterations / 0.01, minEigThreshold 1e-4; mean end-point error (px)",
        cv["opencv"].as_str().unwrap_or("?")
    );
    println!(
        "| {:<12} | {:>6} | {:>8} | {:>8} | {:>9} | {:>9} | {:>7} | {:>9} | {:>9} |",
        "sequence",
        "points",
        "ours ok",
        "cv2 ok",
        "ours EPE",
        "cv2 EPE",
        "both",
        "ours both",
        "cv2 both"
    );
    for (seq, p) in &pairs {
        let ours = lk.track_pair(p.f0.as_ref(), p.f1.as_ref(), &p.points)?;
        let theirs: Vec<TrackedPoint> = cv["accuracy"][*seq]
            .as_array()
            .context("OpenCV accuracy rows")?
            .iter()
            .map(|r| TrackedPoint {
                pt: Point2::new(
                    r[0].as_f64().unwrap_or(f64::NAN) as f32,
                    r[1].as_f64().unwrap_or(f64::NAN) as f32,
                ),
                status: if r[2].as_i64() == Some(1) {
                    PointStatus::Tracked
                } else {
                    PointStatus::LeftImage
                },
                error: 0.0,
            })
            .collect();
        let both: Vec<bool> = ours
            .iter()
            .zip(&theirs)
            .map(|(a, b)| a.status.is_tracked() && b.status.is_tracked())
            .collect();
        let only_both = |v: &[TrackedPoint]| -> Vec<TrackedPoint> {
            v.iter()
                .zip(&both)
                .map(|(t, &b)| {
                    if b {
                        *t
                    } else {
                        TrackedPoint {
                            status: PointStatus::LeftImage,
                            ..*t
                        }
                    }
                })
                .collect()
        };
        let e_ours = endpoint_errors(&p.points, &ours, &p.gt);
        let e_cv = endpoint_errors(&p.points, &theirs, &p.gt);
        let b_ours = endpoint_errors(&p.points, &only_both(&ours), &p.gt);
        let b_cv = endpoint_errors(&p.points, &only_both(&theirs), &p.gt);
        let ok = |v: &[TrackedPoint]| v.iter().filter(|t| t.status.is_tracked()).count();
        println!(
            "| {:<12} | {:>6} | {:>8} | {:>8} | {:>9.4} | {:>9.4} | {:>7} | {:>9.4} | {:>9.4} |",
            seq,
            p.points.len(),
            ok(&ours),
            ok(&theirs),
            mean(&e_ours),
            mean(&e_cv),
            b_ours.len(),
            mean(&b_ours),
            mean(&b_cv)
        );
    }

    // Speed on Grove2 (640x480).
    let g = &pairs
        .iter()
        .find(|(s, _)| *s == "Grove2")
        .context("Grove2")?
        .1;
    let mut timing = Vec::new();
    let mut sets = Vec::new();
    for n in [100usize, 500, 2000] {
        let pts =
            good_features_to_track(g.f0.as_ref(), &GoodFeaturesParams::new(n, 0.001, 3.0), None)?;
        let path = dir.path().join(format!("grove2_{n}.txt"));
        write_points(&path, &pts)?;
        timing.push(serde_json::json!({
            "name": n.to_string(), "f0": dir.path().join("Grove20.png"),
            "f1": dir.path().join("Grove21.png"), "points": path,
        }));
        sets.push((n, pts));
    }
    let job = dir.path().join("timing.json");
    std::fs::write(
        &job,
        serde_json::to_string(&serde_json::json!({"params": params, "timing": timing}))?,
    )?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "\nSparse flow speed: Grove2 640x480 frame10 -> frame11, fastest of {runs} runs, {cores} cores \
         (ms; ratio = ours / OpenCV, below 1 is faster)"
    );
    println!(
        "| {:<6} | {:<12} | {:>8} | {:>8} | {:>6} | {:>8} | {:>8} | {:>6} |",
        "points", "pyramids", "ours 1T", "cv2 1T", "ratio", "ours all", "cv2 all", "ratio"
    );
    let mut out = Vec::new();
    let c1 = opencv(python, &script, &job, 1, runs)?;
    let cn = opencv(python, &script, &job, 0, runs)?;
    for (n, pts) in &sets {
        let actual = pts.len();
        let mut with = || {
            lk.reset();
            lk.push_frame(g.f0.as_ref()).expect("frame");
            lk.push_frame(g.f1.as_ref()).expect("frame");
            lk.track_into(pts, None, &mut out).expect("track");
        };
        let w1 = with_threads(1, || fastest_time(2, runs, &mut with)).as_secs_f64();
        let wn = with_threads(0, || fastest_time(2, runs, &mut with)).as_secs_f64();
        lk.reset();
        lk.push_frame(g.f0.as_ref())?;
        lk.push_frame(g.f1.as_ref())?;
        let mut without = || lk.track_into(pts, None, &mut out).expect("track");
        let o1 = with_threads(1, || fastest_time(2, runs, &mut without)).as_secs_f64();
        let on = with_threads(0, || fastest_time(2, runs, &mut without)).as_secs_f64();
        for (label, key, a1, an) in [
            ("included", "with_pyr", w1, wn),
            ("excluded*", "without_pyr", o1, on),
        ] {
            let t1 = c1["timing"][n.to_string()][key]
                .as_f64()
                .unwrap_or(f64::NAN);
            let tn = cn["timing"][n.to_string()][key]
                .as_f64()
                .unwrap_or(f64::NAN);
            println!(
                "| {:<6} | {:<12} | {:>8.3} | {:>8.3} | {:>6.2} | {:>8.3} | {:>8.3} | {:>6.2} |",
                actual,
                label,
                a1 * 1e3,
                t1 * 1e3,
                a1 / t1,
                an * 1e3,
                tn * 1e3,
                an / tn
            );
        }
    }
    let former: Vec<String> = sets
        .iter()
        .map(|(n, _)| {
            let v = c1["timing"][n.to_string()]["without_pyr_build"]
                .as_f64()
                .unwrap_or(f64::NAN);
            format!("{n}: {:.3}", v * 1e3)
        })
        .collect();
    println!(
        "(* OpenCV's time without pyramids is its pair call minus the same call with one point; \
         the former estimate, minus buildOpticalFlowPyramid of both frames, 1T ms: {})",
        former.join(", ")
    );
    Ok(())
}
