//! Dense optical flow against OpenCV (`cargo xtask compare --flow`): on the
//! pairs of `cargo xtask eval` (five Middlebury, Sintel alley_1, KITTI
//! 000045, gray), every method of `flow::dense::registry` with its defaults
//! and every DIS preset (`eval::flow::variants`),
//! and OpenCV's Farneback, DIS (ultrafast, fast, medium), DualTVL1,
//! DeepFlow and DenseRLOF (`xtask/scripts/opencv_flow.py`), EPE, AAE and the
//! fastest time of `--flow-runs`, one thread and all threads, in one run.
//! Then the family ratios (ours / OpenCV's time; under 1 is faster):
//! Farneback / Farneback, TV-L1 / DualTVL1, TV-L1 / DeepFlow, dense
//! Lucas-Kanade / DenseRLOF, each DIS preset / OpenCV's of the same name,
//! ours `fine` and `accurate` / DIS medium, `accurate` / DeepFlow.

use crate::eval::flow::{load, pairs, score, variants};
use crate::timing::with_threads;
use anyhow::{Context, Result, bail};
use clap::Args;
use flow::dense::registry;
use imaging::FlowField;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Options of the flow comparison.
#[derive(Debug, Clone, Args)]
pub struct FlowCompareArgs {
    /// Run only the dense-flow comparison.
    #[arg(long)]
    pub flow: bool,
    /// Benchmark data folder for the flow comparison.
    #[arg(long, default_value = "../shared/datasets")]
    pub flow_data: PathBuf,
    /// Timed runs per method and pair (the fastest is kept).
    #[arg(long, default_value_t = 2)]
    pub flow_runs: usize,
}

/// `(epe, aae, ms one thread, ms all threads)` per (method, pair).
type Table = BTreeMap<(String, String), [f64; 4]>;

fn ours(data: &Path, runs: usize) -> Result<Table> {
    let mut t = Table::new();
    for p in pairs(data) {
        let l = load(&p)?;
        for (label, name, settings) in variants() {
            let mut method = registry::by_name(name, &settings)?;
            let mut out = FlowField::zeros_like(l.a.as_ref());
            let mut best = [f64::INFINITY; 2];
            for (k, threads) in [1, 0].into_iter().enumerate() {
                for _ in 0..=runs.max(1) {
                    let s = Instant::now();
                    with_threads(threads, || {
                        method.compute_into(l.a.as_ref(), l.b.as_ref(), None, out.as_mut())
                    })?;
                    best[k] = best[k].min(s.elapsed().as_secs_f64() * 1e3);
                }
            }
            let s = score(&l, &out)?;
            t.insert(
                (label.clone(), p.name.clone()),
                [s.epe, s.aae, best[0], best[1]],
            );
        }
    }
    Ok(t)
}

fn opencv(python: &str, script: &Path, data: &Path, runs: usize) -> Result<(String, Table)> {
    let mut t = Table::new();
    let mut version = String::new();
    for (k, threads) in [1, 0].into_iter().enumerate() {
        let out = Command::new(python)
            .arg(script)
            .arg("--data")
            .arg(data)
            .arg("--threads")
            .arg(threads.to_string())
            .arg("--runs")
            .arg(runs.to_string())
            .output()
            .with_context(|| format!("running {python} {}", script.display()))?;
        if !out.status.success() {
            bail!(
                "the OpenCV side failed (needs cv2 with contrib: `pip install opencv-contrib-python-headless`): {}",
                String::from_utf8_lossy(&out.stderr).trim()
            );
        }
        let v: serde_json::Value =
            serde_json::from_slice(&out.stdout).context("parsing the OpenCV side's JSON")?;
        version = v["opencv"].as_str().unwrap_or("?").to_string();
        for r in v["rows"].as_array().cloned().unwrap_or_default() {
            let key = (
                format!("cv2 {}", r["method"].as_str().unwrap_or("?")),
                r["pair"].as_str().unwrap_or("?").to_string(),
            );
            let e = t.entry(key).or_insert([0.0; 4]);
            e[0] = r["epe"].as_f64().unwrap_or(f64::NAN);
            e[1] = r["aae"].as_f64().unwrap_or(f64::NAN);
            e[2 + k] = r["ms"].as_f64().unwrap_or(f64::NAN);
        }
    }
    Ok((version, t))
}

/// Runs the comparison and prints the tables.
pub fn run(root: &Path, python: &str, a: &FlowCompareArgs) -> Result<()> {
    let data = if a.flow_data.is_absolute() {
        a.flow_data.clone()
    } else {
        root.join(&a.flow_data)
    };
    let mut table = ours(&data, a.flow_runs)?;
    let script = root.join("xtask").join("scripts").join("opencv_flow.py");
    let version = match opencv(python, &script, &data, a.flow_runs) {
        Ok((v, t)) => {
            table.extend(t);
            v
        }
        Err(e) => {
            eprintln!("NOTE: the OpenCV rows are missing: {e:#}");
            "-".into()
        }
    };
    // Middlebury means
    let mut mean: BTreeMap<String, ([f64; 4], usize)> = BTreeMap::new();
    for ((m, p), v) in &table {
        if p.starts_with("middlebury/") {
            let e = mean.entry(m.clone()).or_insert(([0.0; 4], 0));
            for (a, b) in e.0.iter_mut().zip(v) {
                *a += b;
            }
            e.1 += 1;
        }
    }
    for (m, (s, n)) in mean {
        table.insert((m, "middlebury/mean".into()), s.map(|v| v / n as f64));
    }
    println!(
        "## dense flow, ours and OpenCV {version} (gray frames, ms = fastest of {} runs)",
        a.flow_runs
    );
    println!(
        "| {:<18} | {:<20} | {:>7} | {:>7} | {:>9} | {:>9} |",
        "method", "pair", "EPE", "AAE", "ms 1T", "ms all"
    );
    let mut keys: Vec<_> = table.keys().cloned().collect();
    keys.sort_by(|a, b| (&a.1, &a.0).cmp(&(&b.1, &b.0)));
    for k in &keys {
        let v = table[k];
        println!(
            "| {:<18} | {:<20} | {:>7.3} | {:>7.2} | {:>9.1} | {:>9.1} |",
            k.0, k.1, v[0], v[1], v[2], v[3]
        );
    }
    println!("\n## family ratios, Middlebury mean (ours / OpenCV; time under 1 is faster)");
    println!(
        "| {:<30} | {:>9} | {:>9} | {:>9} |",
        "ours vs OpenCV", "EPE", "time 1T", "time all"
    );
    for (o, c) in [
        ("farneback", "cv2 farneback"),
        ("tvl1", "cv2 dualtvl1"),
        ("tvl1", "cv2 deepflow"),
        ("tvl1", "cv2 dis_medium"),
        ("lucas-kanade", "cv2 denserlof"),
        ("dis-ultrafast", "cv2 dis_ultrafast"),
        ("dis-fast", "cv2 dis_fast"),
        ("dis-medium", "cv2 dis_medium"),
        ("dis-fine", "cv2 dis_medium"),
        ("dis-accurate", "cv2 dis_medium"),
        ("dis-accurate", "cv2 deepflow"),
        ("horn-schunck", "cv2 dis_medium"),
    ] {
        let key = |m: &str| (m.to_string(), "middlebury/mean".to_string());
        if let (Some(x), Some(y)) = (table.get(&key(o)), table.get(&key(c))) {
            println!(
                "| {:<30} | {:>9.3} | {:>9.2} | {:>9.2} |",
                format!("{o} / {c}"),
                x[0] / y[0],
                x[2] / y[2],
                x[3] / y[3]
            );
        }
    }
    Ok(())
}
