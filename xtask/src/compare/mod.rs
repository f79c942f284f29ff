//! `cargo xtask compare`: Pursuit and OpenCV side by side, same machine, same run.
//!
//! The comparison has parts, run in this order:
//!
//! - kernels: the Rust side writes its inputs to a temporary folder, times
//!   each case with one thread and with all threads, then runs
//!   `xtask/scripts/opencv_compare.py` on the same files for cv2's times, and
//!   prints one table with the ratios (ours / OpenCV: below 1 means faster);
//!   agreement checks (e.g. corner positions against goodFeaturesToTrack)
//!   print below the table;
//! - detection ([`detection`]): CDnet accuracy and frames per second;
//! - points ([`points`]): sparse Lucas-Kanade against calcOpticalFlowPyrLK;
//! - tracking ([`tracking`]): single-object trackers against OpenCV's;
//! - estimation ([`estimation`]): Kalman steps, Hungarian, MOT against
//!   filterpy, cv2, scipy and py-motmetrics;
//! - dense flow ([`flow`]): Middlebury EPE and time per pair against
//!   OpenCV's dense methods; slow, so only with `--flow` (which, like the
//!   `--X-only` flags, runs only the parts asked for);
//! - job ([`job`]): whole `pursuit detect` jobs against OpenCV's raw MOG2
//!   loop in Python, one and two cores.
//!
//! `--X-only` runs only part X (several may be given); `--no-X` skips it.
//! `--all` runs every part, dense flow included, each as its own child
//! process, and writes them all as one markdown file ([`all`]).
//! A failing part (e.g. cv2 missing) is reported and the others still run;
//! the command fails if any part failed.

pub mod all;
pub mod cases;
pub mod detection;
pub mod estimation;
pub mod flow;
pub mod inputs;
pub mod job;
pub mod points;
pub mod tracking;

use crate::timing::{cpu_model, fastest_time_over, median, with_threads};
use anyhow::{Context, Result, bail};
use clap::Args;
use std::path::Path;
use std::process::Command;

/// Options of `cargo xtask compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Frame size as WIDTHxHEIGHT.
    #[arg(long, default_value = "640x480")]
    size: String,
    /// Timed runs per case (the fastest is reported).
    #[arg(long, default_value_t = 30)]
    runs: usize,
    /// Each kernel case, on each side, runs on until this many seconds
    /// have passed (at least --runs runs): the fastest of a longer window
    /// is steadier for kernels of a fraction of a millisecond.
    #[arg(long, default_value_t = 0.2)]
    min_time: f64,
    /// Repeats of the whole interleaved sequence; the table shows the median
    /// over repeats of each time and of each ratio (3 gives the "median of
    /// three runs" the README reports).
    #[arg(long, default_value_t = 1)]
    repeat: usize,
    /// Python interpreter with cv2.
    #[arg(long, default_value = "python3")]
    python: String,
    /// Write the table as JSON here too.
    #[arg(long)]
    json: Option<std::path::PathBuf>,
    /// Only cases whose name contains this.
    filter: Option<String>,
    /// Run only the kernel table (with any other `--X-only`).
    #[arg(long, conflicts_with = "no_kernels")]
    kernels_only: bool,
    /// Skip the kernel table.
    #[arg(long)]
    no_kernels: bool,
    /// Run every part (dense flow included) and write one markdown file
    /// with all their tables (see --markdown, --readme).
    #[arg(long)]
    all: bool,
    /// With --all: the markdown file to write.
    #[arg(long, value_name = "FILE", default_value = "target/compare-all.md")]
    markdown: std::path::PathBuf,
    /// With --all: also replace README.md's generated benchmark block.
    #[arg(long, requires = "all")]
    readme: bool,
    #[command(flatten)]
    detection: detection::DetectionArgs,
    #[command(flatten)]
    points: points::PointsArgs,
    #[command(flatten)]
    tracking: tracking::TrackingArgs,
    #[command(flatten)]
    estimation: estimation::EstimationArgs,
    #[command(flatten)]
    flow: flow::FlowCompareArgs,
    #[command(flatten)]
    job: job::JobArgs,
}

fn opencv_times(
    python: &str,
    script: &Path,
    dir: &Path,
    threads: usize,
    runs: usize,
    min_time: f64,
    names: &[String],
) -> Result<(String, serde_json::Map<String, serde_json::Value>)> {
    let out = Command::new(python)
        .arg(script)
        .arg("--dir")
        .arg(dir)
        .arg("--threads")
        .arg(threads.to_string())
        .arg("--runs")
        .arg(runs.to_string())
        .arg("--min-time")
        .arg(min_time.to_string())
        .args(names)
        .output()
        .with_context(|| format!("running {python} {}", script.display()))?;
    if !out.status.success() {
        bail!(
            "the OpenCV side failed (is cv2 installed? `pip install opencv-contrib-python-headless`): {}",
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).context("parsing the OpenCV side's JSON")?;
    let version = v["opencv"].as_str().unwrap_or("?").to_string();
    let cases = v["cases"].as_object().cloned().unwrap_or_default();
    Ok((version, cases))
}

/// Runs the selected parts in order (see the module docs).
pub fn run(root: &Path, a: CompareArgs) -> Result<()> {
    if a.all {
        let md = if a.markdown.is_absolute() {
            a.markdown.clone()
        } else {
            root.join(&a.markdown)
        };
        return all::run(root, &a.python, &md, a.readme);
    }
    let python = a.python.clone();
    let det = a.detection.clone();
    let data = if det.data.is_absolute() {
        det.data.clone()
    } else {
        root.join(&det.data)
    };
    let (pts, trk, est) = (a.points.clone(), a.tracking.clone(), a.estimation.clone());
    let (kernels_only, no_kernels) = (a.kernels_only, a.no_kernels);
    let flw = a.flow.clone();
    let job = a.job.clone();
    let only = [
        kernels_only,
        det.detection_only,
        pts.points_only,
        trk.tracking_only,
        est.estimation_only,
        flw.flow,
        job.job_only,
    ];
    let any_only = only.iter().any(|&o| o);
    let want = |only: bool, skip: bool| if any_only { only } else { !skip };
    let runs = a.runs;
    let mut failed: Vec<&str> = Vec::new();
    let mut part = |name: &'static str, on: bool, f: &mut dyn FnMut() -> Result<()>| {
        if on && let Err(e) = f() {
            eprintln!("xtask: {name} comparison failed: {e:#}\n");
            failed.push(name);
        }
    };
    let mut kernels_args = Some(a);
    part("kernel", want(kernels_only, no_kernels), &mut || {
        run_kernels(root, kernels_args.take().expect("kernels run once"))
    });
    part(
        "detection",
        want(det.detection_only, det.no_detection),
        &mut || detection::run(root, &python, &det),
    );
    part(
        "sparse-flow",
        want(pts.points_only, pts.no_points),
        &mut || points::run(root, &python, &data, runs),
    );
    part(
        "tracking",
        want(trk.tracking_only, trk.no_tracking),
        &mut || tracking::run(root, &python, &data),
    );
    part(
        "estimation",
        want(est.estimation_only, est.no_estimation),
        &mut || estimation::run(root, &python, &est),
    );
    // Dense flow is slow (DeepFlow, TV-L1 on Middlebury): only on request.
    part("dense-flow", want(flw.flow, true), &mut || {
        flow::run(root, &python, &flw)
    });
    part("job", want(job.job_only, job.no_job), &mut || {
        job::run(root, &python, &data, &job)
    });
    if failed.is_empty() {
        Ok(())
    } else {
        bail!("{} part(s) failed: {}", failed.len(), failed.join(", "))
    }
}

/// The kernel timing table.
fn run_kernels(root: &Path, a: CompareArgs) -> Result<()> {
    let (w, h) = inputs::parse_size(&a.size)?;
    let input = inputs::Inputs::generate(w, h)?;
    let dir = tempfile::tempdir()?;
    input.write(dir.path())?;
    let mut cases = cases::all(&input)?;
    cases.retain(|c| a.filter.as_deref().is_none_or(|f| c.name.contains(f)));
    let names: Vec<String> = cases.iter().map(|c| c.name.to_string()).collect();
    let script = root.join("xtask").join("scripts").join("opencv_compare.py");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());

    // Interleaved per case (ours, then OpenCV's, one thread then all), so
    // both sides of a ratio see the same load on a shared machine; the whole
    // sequence is repeated `--repeat` times.
    let repeat = a.repeat.max(1);
    let mt = a.min_time.max(0.0);
    let window = std::time::Duration::from_secs_f64(mt);
    let mut samples: Vec<Vec<[Option<f64>; 4]>> = vec![Vec::new(); cases.len()];
    let mut version = String::new();
    for _ in 0..repeat {
        for (k, (case, name)) in cases.iter_mut().zip(&names).enumerate() {
            let one = std::slice::from_ref(name);
            let t1 = with_threads(1, || fastest_time_over(3, a.runs, window, &mut case.run));
            let (v, c1) = opencv_times(&a.python, &script, dir.path(), 1, a.runs, mt, one)?;
            let tn = with_threads(0, || fastest_time_over(3, a.runs, window, &mut case.run));
            let (_, cn) = opencv_times(&a.python, &script, dir.path(), 0, a.runs, mt, one)?;
            version = v;
            samples[k].push([
                Some(t1.as_secs_f64()),
                c1.get(case.name).and_then(|v| v.as_f64()),
                Some(tn.as_secs_f64()),
                cn.get(case.name).and_then(|v| v.as_f64()),
            ]);
        }
    }

    println!(
        "Pursuit vs OpenCV {version}, {w}x{h}, fastest of >= {} runs over >= {mt} s, median of {repeat} repeat(s), \
         {cores} cores, CPU: {} (ms; ratio = ours / OpenCV)",
        a.runs,
        cpu_model()
    );
    println!(
        "| {:<26} | {:>9} | {:>9} | {:>6} | {:>9} | {:>9} | {:>6} |",
        "case", "ours 1T", "cv2 1T", "ratio", "ours all", "cv2 all", "ratio"
    );
    println!(
        "|{:-<28}|{:-<11}|{:-<11}|{:-<8}|{:-<11}|{:-<11}|{:-<8}|",
        "", "", "", "", "", "", ""
    );
    let mut rows = Vec::new();
    for (case, s) in cases.iter().zip(&samples) {
        let col = |i: usize| median(s.iter().filter_map(|r| r[i]).collect());
        let ratio = |i: usize, j: usize| {
            median(
                s.iter()
                    .filter_map(|r| Some(r[i]? / r[j]?))
                    .collect::<Vec<f64>>(),
            )
        };
        let (t1, c1, tn, cn) = (col(0), col(1), col(2), col(3));
        let (r1, rn) = (ratio(0, 1), ratio(2, 3));
        let fmt = |v: Option<f64>| v.map_or("-".to_string(), |s| format!("{:.3}", s * 1e3));
        let fr = |v: Option<f64>| v.map_or("-".to_string(), |r| format!("{r:.2}"));
        println!(
            "| {:<26} | {:>9} | {:>9} | {:>6} | {:>9} | {:>9} | {:>6} |",
            case.name,
            fmt(t1),
            fmt(c1),
            fr(r1),
            fmt(tn),
            fmt(cn),
            fr(rn)
        );
        rows.push(serde_json::json!({
            "case": case.name, "ours_1t_s": t1, "cv2_1t_s": c1,
            "ours_all_s": tn, "cv2_all_s": cn, "ratio_1t": r1, "ratio_all": rn,
            "samples": s.iter().map(|r| r.to_vec()).collect::<Vec<_>>(),
        }));
    }
    let data = if a.detection.data.is_absolute() {
        a.detection.data.clone()
    } else {
        root.join(&a.detection.data)
    };
    if names.iter().any(|n| cases::GEOMETRY.contains(&n.as_str())) {
        cases::geometry_agreement(&input, &names, &script, &a.python, dir.path())?;
    }
    cases::agreement(&script, &a.python, &data)?;
    if let Some(p) = a.json {
        std::fs::write(
            &p,
            serde_json::to_string_pretty(
                &serde_json::json!({"opencv": version, "cpu": cpu_model(), "rows": rows}),
            )?,
        )?;
    }
    Ok(())
}
