//! `cargo xtask eval`: score every capability on the real benchmark data.
//!
//! The data is read in place from `../shared/datasets` (or `--data DIR`)
//! and never copied. Each capability is a module that returns rows of named
//! metrics; `--check` compares them with the floors recorded in
//! `xtask/eval-floors.json` (`"capability :: sequence :: metric": minimum`,
//! or a maximum for error metrics whose key ends in `_max`), and fails when a
//! score drops under its floor. `--json FILE` writes every row.

mod datasets;
mod detection;
pub mod flow;
pub mod mot;
pub mod objects;
pub mod points;
pub mod tracking;

use anyhow::{Context, Result, bail};
use clap::Args;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Options of `cargo xtask eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// The benchmark data folder.
    #[arg(long, default_value = "../shared/datasets")]
    data: PathBuf,
    /// Fail when a score is under its recorded floor.
    #[arg(long)]
    check: bool,
    /// Only capabilities whose name contains this.
    #[arg(long)]
    only: Option<String>,
    /// Write all rows as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
}

/// One scored item: a capability run on one sequence.
#[derive(Debug, Clone)]
pub struct Row {
    /// Capability and method, e.g. `datasets` or `detection/mog2`.
    pub capability: String,
    /// Sequence name.
    pub sequence: String,
    /// Metric name -> value.
    pub metrics: BTreeMap<String, f64>,
}

impl Row {
    /// A row with the given metrics.
    pub fn new(
        capability: impl Into<String>,
        sequence: impl Into<String>,
        metrics: &[(&str, f64)],
    ) -> Row {
        Row {
            capability: capability.into(),
            sequence: sequence.into(),
            metrics: metrics.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        }
    }
}

type Capability = fn(&Path) -> Result<Vec<Row>>;

fn capabilities() -> Vec<(&'static str, Capability)> {
    vec![
        ("datasets", datasets::run),
        ("detection", detection::run),
        ("points", points::run),
        ("mot", mot::run),
        ("tracking", tracking::run),
        ("flow", flow::run),
        ("objects", objects::run),
    ]
}

/// Runs the evaluation.
pub fn run(root: &Path, a: EvalArgs) -> Result<()> {
    let data = if a.data.is_absolute() {
        a.data.clone()
    } else {
        root.join(&a.data)
    };
    if !data.is_dir() {
        bail!(
            "benchmark data not found at {} (pass --data DIR)",
            data.display()
        );
    }
    let mut rows = Vec::new();
    for (name, f) in capabilities() {
        if a.only.as_deref().is_some_and(|o| !name.contains(o)) {
            continue;
        }
        let t = std::time::Instant::now();
        let got = f(&data).with_context(|| format!("evaluating {name}"))?;
        print_table(name, &got);
        println!("({name}: {:.1} s)\n", t.elapsed().as_secs_f64());
        rows.extend(got);
    }
    if let Some(p) = &a.json {
        let v: Vec<_> = rows
            .iter()
            .map(|r| serde_json::json!({"capability": r.capability, "sequence": r.sequence, "metrics": r.metrics}))
            .collect();
        std::fs::write(p, serde_json::to_string_pretty(&v)?)?;
    }
    if a.check {
        check_floors(root, &rows, a.only.is_some())?;
    }
    Ok(())
}

fn print_table(name: &str, rows: &[Row]) {
    let mut keys: Vec<&String> = rows.iter().flat_map(|r| r.metrics.keys()).collect();
    keys.sort();
    keys.dedup();
    println!("## {name}");
    print!("| {:<36} | {:<28} |", "method", "sequence");
    for k in &keys {
        print!(" {k:>10} |");
    }
    println!();
    for r in rows {
        print!("| {:<36} | {:<28} |", r.capability, r.sequence);
        for k in &keys {
            match r.metrics.get(*k) {
                Some(v) if v.fract() == 0.0 && v.abs() < 1e9 => print!(" {:>10} |", *v as i64),
                Some(v) => print!(" {v:>10.4} |"),
                None => print!(" {:>10} |", "-"),
            }
        }
        println!();
    }
}

/// Checks every recorded floor against `rows`. With `partial` (an
/// `--only` run) floors of capability families that did not run (`flow`,
/// `objects`, ...: the capability's part before its first `/`) are skipped
/// and counted, not failed; a family that ran must still have every row.
fn check_floors(root: &Path, rows: &[Row], partial: bool) -> Result<()> {
    let path = root.join("xtask").join("eval-floors.json");
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let floors: BTreeMap<String, f64> =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    let family = |c: &str| c.split('/').next().unwrap_or(c).to_string();
    let ran: std::collections::BTreeSet<String> =
        rows.iter().map(|r| family(&r.capability)).collect();
    let mut bad = Vec::new();
    let mut checked = 0;
    let mut skipped = 0;
    for (key, &floor) in &floors {
        let (key_base, is_max) = match key.strip_suffix("_max") {
            Some(k) => (k, true),
            None => (key.as_str(), false),
        };
        let parts: Vec<&str> = key_base.split(" :: ").collect();
        let [capability, sequence, metric] = parts[..] else {
            bail!(
                "{}: key `{key}` is not `capability :: sequence :: metric`",
                path.display()
            );
        };
        if partial && !ran.contains(&family(capability)) {
            skipped += 1;
            continue;
        }
        let Some(row) = rows
            .iter()
            .find(|r| r.capability == capability && r.sequence == sequence)
        else {
            bad.push(format!(
                "{key}: no such result (capability or sequence missing)"
            ));
            continue;
        };
        let Some(&v) = row.metrics.get(metric) else {
            bad.push(format!("{key}: metric missing"));
            continue;
        };
        checked += 1;
        let ok = if is_max { v <= floor } else { v >= floor };
        if !ok {
            bad.push(format!(
                "{key}: {v:.4} is {} the recorded {floor}",
                if is_max { "above" } else { "under" }
            ));
        }
    }
    if partial {
        println!(
            "eval floors: {checked} checked, {} failed, {skipped} skipped (not run under --only)",
            bad.len()
        );
    } else {
        println!("eval floors: {checked} checked, {} failed", bad.len());
    }
    if !bad.is_empty() {
        bail!("scores regressed:\n  {}", bad.join("\n  "));
    }
    Ok(())
}
