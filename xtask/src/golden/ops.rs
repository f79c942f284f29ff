//! The operations a golden case can name, and the inputs it can start from.

use super::case::Case;
use super::compare::Output;
use anyhow::{Result, bail};

/// Runs a case's operation on its input.
pub fn run(case: &Case) -> Result<Output> {
    let op = case.str("op")?;
    match op {
        other => bail!("unknown op `{other}`"),
    }
}
