//! Helpers shared by the command-line integration tests.
#![allow(dead_code)] // each test file uses a subset

use std::process::{Command, Output};

/// Runs the built `pursuit` binary (no backtraces, so errors are one line).
pub fn pursuit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("the pursuit binary runs")
}

/// Asserts success and returns stdout.
pub fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).expect("utf-8 output")
}

/// Asserts a failure with exactly one `pursuit: error: ...` line on stderr
/// that contains `needle`; returns that line.
pub fn assert_one_line_error(out: &Output, needle: &str) -> String {
    assert!(
        !out.status.success(),
        "expected failure, got {:?}",
        out.status
    );
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "expected one line, got: {err}");
    assert!(lines[0].starts_with("pursuit: error: "), "{err}");
    assert!(lines[0].contains(needle), "`{needle}` not in: {err}");
    lines[0].to_string()
}
