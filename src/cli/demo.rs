//! `pursuit demo`: the built-in synthetic scene through the pipeline.

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Options of `pursuit demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, default_value = "pursuit-demo")]
    out: PathBuf,
}

pub fn run(_a: DemoArgs) -> Result<()> {
    Ok(())
}
