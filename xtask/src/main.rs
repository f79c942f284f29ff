//! `cargo xtask`: project automation (golden files, evaluation on real data,
//! benchmarks, side-by-side comparison with OpenCV). One module per subcommand.

mod bench;
mod compare;
mod eval;
mod flow_pairs;
mod golden;
mod tidy;
mod timing;

use anyhow::{Result, bail};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};

#[derive(Debug, Parser)]
#[command(name = "cargo xtask", about = "Pursuit project automation")]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

// One value, parsed once per run: the size of the largest variant is no cost.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
enum Cmd {
    /// Golden regression suite: run (default), review pending changes, accept them.
    Golden {
        #[command(subcommand)]
        action: Option<GoldenAction>,
    },
    /// Score every capability on the real benchmark data and check the recorded floors.
    Eval(eval::EvalArgs),
    /// Time Pursuit's kernels on a 640x480 frame, one thread and all threads.
    Bench(bench::BenchArgs),
    /// Time Pursuit and OpenCV (Python cv2) side by side in one run, and report agreement.
    Compare(compare::CompareArgs),
    /// One dense-flow method with settings on the flow pairs (a tuning aid).
    FlowPairs(flow_pairs::FlowPairsArgs),
    /// Check that library code has no unwrap/expect outside tests except the listed invariants.
    Tidy,
}

#[derive(Debug, Subcommand)]
enum GoldenAction {
    /// Run the cases (all, or those whose name contains FILTER).
    Run {
        /// Substring of case names to run.
        filter: Option<String>,
        /// Print passing cases too.
        #[arg(long, short)]
        verbose: bool,
    },
    /// Show each pending result against its truth.
    Review,
    /// Copy pending results over the truths (all, or the named cases).
    Accept {
        /// Case names.
        names: Vec<String>,
    },
}

/// The workspace root (xtask lives one level below it).
pub fn project_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask is inside the workspace")
        .to_path_buf()
}

fn main() -> std::process::ExitCode {
    match real_main() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn real_main() -> Result<()> {
    let cli = Cli::parse();
    let root = project_root();
    match cli.command {
        Cmd::Golden { action } => match action.unwrap_or(GoldenAction::Run {
            filter: None,
            verbose: false,
        }) {
            GoldenAction::Run { filter, verbose } => {
                let failures = golden::run_all(&root, filter.as_deref(), verbose)?;
                if !failures.is_empty() {
                    bail!(
                        "{} golden case(s) differ: inspect with `cargo xtask golden review`",
                        failures.len()
                    );
                }
                Ok(())
            }
            GoldenAction::Review => golden::review(&root),
            GoldenAction::Accept { names } => golden::accept(&root, &names),
        },
        Cmd::Eval(a) => eval::run(&root, a),
        Cmd::Bench(a) => bench::run(a),
        Cmd::Compare(a) => compare::run(&root, a),
        Cmd::FlowPairs(a) => flow_pairs::run(&root, a),
        Cmd::Tidy => tidy::run(&root),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn golden_cases_match() {
        let root = super::project_root();
        let failures = super::golden::run_all(&root, None, false).unwrap();
        assert!(
            failures.is_empty(),
            "golden cases differ: {failures:?}; run `cargo xtask golden review`"
        );
    }
}
