//! `cargo xtask flow-pairs`: one dense method, with `--set key=value`
//! settings, on the flow pairs of `cargo xtask eval` (five Middlebury,
//! Sintel alley_1, KITTI 000045): EPE, AAE and the fastest time of
//! `--runs` on one thread, per pair and as the Middlebury mean. The tool
//! parameters are chosen with (on the pairs named by `--only`) and checked
//! against (on the rest).

use crate::eval::flow::{load, pairs, score};
use anyhow::{Context, Result, bail};
use clap::Args;
use flow::dense::registry;
use imaging::FlowField;
use std::path::PathBuf;
use std::time::Instant;

/// Options of `cargo xtask flow-pairs`.
#[derive(Debug, Clone, Args)]
pub struct FlowPairsArgs {
    /// Method name (as `pursuit flow --method`).
    #[arg(long, default_value = "dis")]
    method: String,
    /// Settings `key=value` (repeatable).
    #[arg(long = "set")]
    set: Vec<String>,
    /// Benchmark data folder.
    #[arg(long, default_value = "../shared/datasets")]
    data: PathBuf,
    /// Timed runs per pair (the fastest is kept).
    #[arg(long, default_value_t = 3)]
    runs: usize,
    /// Only pairs whose name contains this.
    #[arg(long)]
    only: Option<String>,
}

/// Runs the method and prints one line per pair and the Middlebury mean.
pub fn run(root: &std::path::Path, a: FlowPairsArgs) -> Result<()> {
    let data = if a.data.is_absolute() {
        a.data.clone()
    } else {
        root.join(&a.data)
    };
    let mut settings = Vec::new();
    for s in &a.set {
        let Some((k, v)) = s.split_once('=') else {
            bail!("--set {s}: expected key=value");
        };
        settings.push((k.to_string(), v.to_string()));
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let mut method = registry::by_name(&a.method, &settings)?;
    let (mut se, mut sa, mut st, mut n) = (0.0, 0.0, 0.0, 0usize);
    for p in pairs(&data) {
        if a.only.as_deref().is_some_and(|o| !p.name.contains(o)) {
            continue;
        }
        let l = load(&p).with_context(|| p.name.clone())?;
        let mut out = FlowField::zeros_like(l.a.as_ref());
        let mut best = f64::INFINITY;
        for _ in 0..a.runs.max(1) {
            let t = Instant::now();
            pool.install(|| method.compute_into(l.a.as_ref(), l.b.as_ref(), None, out.as_mut()))?;
            best = best.min(t.elapsed().as_secs_f64() * 1e3);
        }
        let s = score(&l, &out)?;
        println!(
            "{:<22} epe {:>7.4} aae {:>6.3} ms {:>8.2}",
            p.name, s.epe, s.aae, best
        );
        if p.name.starts_with("middlebury/") {
            se += s.epe;
            sa += s.aae;
            st += best;
            n += 1;
        }
    }
    if n > 0 {
        let k = n as f64;
        println!(
            "{:<22} epe {:>7.4} aae {:>6.3} ms {:>8.2}",
            "middlebury/mean",
            se / k,
            sa / k,
            st / k
        );
    }
    Ok(())
}
