//! `cargo xtask bench`: Pursuit's own kernel timings, without OpenCV.
//!
//! Uses the same cases and inputs as `compare`, so the two tables line up.

use crate::compare::{cases, inputs};
use crate::timing::{fastest_time, ms, with_threads};
use anyhow::Result;
use clap::Args;

/// Options of `cargo xtask bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Frame size as WIDTHxHEIGHT.
    #[arg(long, default_value = "640x480")]
    size: String,
    /// Timed runs per case (the fastest is reported).
    #[arg(long, default_value_t = 30)]
    runs: usize,
    /// Only cases whose name contains this.
    filter: Option<String>,
}

/// Runs the benchmark table.
pub fn run(a: BenchArgs) -> Result<()> {
    let (w, h) = inputs::parse_size(&a.size)?;
    let input = inputs::Inputs::generate(w, h)?;
    println!(
        "{:<26} {:>10} {:>10} {:>8}",
        "case", "1 thread", "all", "speedup"
    );
    for mut case in cases::all(&input)? {
        if a.filter.as_deref().is_some_and(|f| !case.name.contains(f)) {
            continue;
        }
        let t1 = with_threads(1, || fastest_time(3, a.runs, &mut case.run));
        let tn = with_threads(0, || fastest_time(3, a.runs, &mut case.run));
        println!(
            "{:<26} {:>10} {:>10} {:>7.2}x",
            case.name,
            ms(t1),
            ms(tn),
            t1.as_secs_f64() / tn.as_secs_f64()
        );
    }
    println!(
        "(times in ms, fastest of {} runs; {}x{}; CPU: {})",
        a.runs,
        w,
        h,
        crate::timing::cpu_model()
    );
    Ok(())
}
