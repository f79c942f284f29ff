//! The golden suite: data-driven regression cases.
//!
//! Each case is a small file `testdata/golden/<name>.case` naming its input,
//! the operation and its parameters (`key = value` lines, `#` comments).
//! Its truth sits beside it: `<name>.txt` for text snapshots (statistics,
//! boxes; floats rounded in the output so the comparison is exact) or
//! `<name>.png` for images (compared with the case's `tolerance`, the
//! largest allowed per-channel difference).
//!
//! `cargo xtask golden` runs every case; a failure writes what it got to
//! `target/golden/pending/` and says what changed. `cargo xtask golden review`
//! shows each pending change, and `cargo xtask golden accept [NAME...]`
//! copies pending results over the truths: review before accepting, since a
//! changed truth is a changed promise. The same cases run under plain
//! `cargo test` (xtask's `golden_cases_match` test).

mod case;
mod compare;
mod ops;

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};

pub use case::Case;

/// Where the cases and truths live.
pub fn cases_dir(root: &Path) -> PathBuf {
    root.join("testdata").join("golden")
}

/// Where failing results are written for review.
pub fn pending_dir(root: &Path) -> PathBuf {
    root.join("target").join("golden").join("pending")
}

/// The outcome of one case.
#[derive(Debug)]
pub enum Outcome {
    /// Output equals the truth (within tolerance).
    Pass,
    /// Output differs; the message says how; the result is pending.
    Fail(String),
    /// No truth yet; the result is pending.
    New,
}

/// Lists the case files, sorted by name.
pub fn list_cases(root: &Path) -> Result<Vec<PathBuf>> {
    let dir = cases_dir(root);
    let mut out: Vec<PathBuf> = std::fs::read_dir(&dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "case"))
        .collect();
    out.sort();
    Ok(out)
}

/// Runs one case, compares with its truth, writes a pending result when it differs.
pub fn run_case(root: &Path, path: &Path) -> Result<Outcome> {
    let case = Case::load(path)?;
    let output = ops::run(&case).with_context(|| format!("case {}", case.name))?;
    let truth_path = cases_dir(root).join(format!("{}.{}", case.name, output.extension()));
    let pending = pending_dir(root).join(format!("{}.{}", case.name, output.extension()));
    let verdict = if truth_path.exists() {
        match compare::compare(&output, &truth_path, case.tolerance()?)? {
            None => {
                let _ = std::fs::remove_file(&pending);
                return Ok(Outcome::Pass);
            }
            Some(msg) => Outcome::Fail(msg),
        }
    } else {
        Outcome::New
    };
    std::fs::create_dir_all(pending_dir(root))?;
    output.write(&pending)?;
    Ok(verdict)
}

/// Runs every case (or those whose name contains `filter`); returns the failures.
pub fn run_all(root: &Path, filter: Option<&str>, verbose: bool) -> Result<Vec<String>> {
    let mut failures = Vec::new();
    let mut n = 0;
    for path in list_cases(root)? {
        let name = path
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        if filter.is_some_and(|f| !name.contains(f)) {
            continue;
        }
        n += 1;
        match run_case(root, &path)? {
            Outcome::Pass => {
                if verbose {
                    println!("ok      {name}");
                }
            }
            Outcome::Fail(msg) => {
                println!("FAILED  {name}: {msg}");
                failures.push(name);
            }
            Outcome::New => {
                println!("NEW     {name}: no truth yet; review with `cargo xtask golden review`");
                failures.push(name);
            }
        }
    }
    if n == 0 {
        bail!("no golden case matched");
    }
    println!(
        "golden: {} passed, {} failed",
        n - failures.len(),
        failures.len()
    );
    Ok(failures)
}

/// Prints every pending result against its truth.
pub fn review(root: &Path) -> Result<()> {
    let mut paths: Vec<PathBuf> = match std::fs::read_dir(pending_dir(root)) {
        Ok(entries) => entries.filter_map(|e| e.ok().map(|e| e.path())).collect(),
        Err(_) => Vec::new(),
    };
    paths.sort();
    if paths.is_empty() {
        println!("nothing pending");
        return Ok(());
    }
    for p in paths {
        let file = p
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        let truth = cases_dir(root).join(&file);
        println!("== {file}");
        println!("{}", compare::describe(&p, &truth)?);
    }
    println!("accept with `cargo xtask golden accept [NAME...]` after reading each change");
    Ok(())
}

/// Copies pending results (all, or the named cases) over their truths.
pub fn accept(root: &Path, names: &[String]) -> Result<()> {
    let entries: Vec<PathBuf> = match std::fs::read_dir(pending_dir(root)) {
        Ok(entries) => entries.filter_map(|e| e.ok().map(|e| e.path())).collect(),
        Err(_) => Vec::new(),
    };
    let mut n = 0;
    for p in entries {
        let stem = p
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        if !names.is_empty() && !names.contains(&stem) {
            continue;
        }
        let dst = cases_dir(root).join(p.file_name().unwrap_or_default());
        std::fs::copy(&p, &dst).with_context(|| format!("writing {}", dst.display()))?;
        std::fs::remove_file(&p)?;
        println!("accepted {}", dst.display());
        n += 1;
    }
    println!("{n} truth file(s) updated");
    Ok(())
}
