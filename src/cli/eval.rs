//! `pursuit eval`: score results against benchmark ground truth.

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// Score results against ground truth, with the benchmarks' own rules (FORMATS.md).
#[derive(Debug, Args)]
pub struct EvalArgs {
    #[command(subcommand)]
    what: EvalWhat,
}

#[derive(Debug, Subcommand)]
enum EvalWhat {
    /// Dense flow: average end-point error and angular error (Middlebury rules).
    #[command(
        after_help = "Example:\n  pursuit eval flow --result out/flow10.flo --gt other-gt-flow/RubberWhale/flow10.flo"
    )]
    Flow {
        /// Estimated flow (.flo).
        #[arg(long)]
        result: PathBuf,
        /// Ground-truth flow (.flo, or a KITTI flow PNG).
        #[arg(long)]
        gt: PathBuf,
        /// Print JSON instead of a text line.
        #[arg(long)]
        json: bool,
    },
}

pub fn run(args: EvalArgs) -> Result<()> {
    match args.what {
        EvalWhat::Flow { result, gt, json } => {
            let est = imaging::io::flo::read_flo(&result)?;
            let truth = if gt
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("png"))
            {
                imaging::io::flo::read_kitti_flow(&gt)?
            } else {
                imaging::io::flo::read_flo(&gt)?
            };
            let e = flow::metrics::FlowError::compute(est.as_ref(), truth.as_ref(), None)
                .with_context(|| format!("scoring {}", result.display()))?;
            if json {
                println!(
                    "{}",
                    serde_json::json!({"epe": e.epe, "aae": e.aae, "r1": e.r1, "r3": e.r3, "pixels": e.pixels})
                );
            } else {
                println!(
                    "EPE {:.4} px  AAE {:.4} deg  >1px {:.2}%  >3px {:.2}%  ({} px)",
                    e.epe,
                    e.aae,
                    100.0 * e.r1,
                    100.0 * e.r3,
                    e.pixels
                );
            }
            Ok(())
        }
    }
}
