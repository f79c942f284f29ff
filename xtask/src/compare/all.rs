//! `cargo xtask compare --all`: every part of the comparison in one run,
//! collected into one markdown file (machine, versions, commit and date at
//! the top; one section per part, its tables as the part printed them) and,
//! with `--readme`, spliced into README.md between the markers
//! [`BEGIN`] and [`END`].
//!
//! Each part runs as its own `cargo xtask compare --X-only` child process
//! (this executable, the same other options), its output echoed live and
//! captured; a failed part is recorded in the file and makes the command
//! fail, the others still run. Tables are normalised to GitHub markdown (a
//! blank line before each, a delimiter row where a part printed none).

use anyhow::{Context, Result, bail};
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};

/// README marker before the generated table.
pub const BEGIN: &str = "<!-- cargo xtask compare --all: begin -->";
/// README marker after it.
pub const END: &str = "<!-- cargo xtask compare --all: end -->";

/// The parts in run order: section title and the flag that runs only it.
const PARTS: &[(&str, &str)] = &[
    ("Kernels", "--kernels-only"),
    ("Motion detection (CDnet)", "--detection-only"),
    ("Sparse flow (pyramidal Lucas-Kanade)", "--points-only"),
    ("Single-object tracking (OTB)", "--tracking-only"),
    (
        "Estimation (Kalman, assignment, MOT metrics)",
        "--estimation-only",
    ),
    ("Dense flow (Middlebury)", "--flow"),
    ("Whole `pursuit detect` job", "--job-only"),
];

/// Options of this invocation to drop from the children's command line.
const OWN: &[&str] = &["--all", "--readme"];
/// Options with a value to drop (with their value).
const OWN_VALUED: &[&str] = &["--markdown", "--json"];

/// The children's shared options: this invocation's arguments after
/// `compare`, without `--all`, `--readme`, `--markdown FILE`, `--json FILE`.
fn forwarded(args: &[String]) -> Vec<String> {
    let start = args
        .iter()
        .position(|a| a == "compare")
        .map_or(0, |i| i + 1);
    let mut out = Vec::new();
    let mut it = args[start..].iter();
    while let Some(a) = it.next() {
        if OWN.contains(&a.as_str()) {
            continue;
        }
        if OWN_VALUED.contains(&a.as_str()) {
            it.next();
            continue;
        }
        if OWN_VALUED.iter().any(|o| a.starts_with(&format!("{o}="))) {
            continue;
        }
        out.push(a.clone());
    }
    out
}

/// True for a markdown table delimiter row (`|---|:--:|`).
fn is_delimiter(line: &str) -> bool {
    let t = line.trim();
    t.starts_with('|') && t.contains('-') && t.chars().all(|c| matches!(c, '|' | '-' | ':' | ' '))
}

/// Normalises a part's output to markdown: a blank line before every table
/// and after it (the next line opens with one), a delimiter row after a table's first row when missing,
/// every other non-empty line its own paragraph, `## ` headings demoted to
/// `### ` (the part's own section is `## `).
pub fn to_markdown(text: &str) -> String {
    let mut out = String::new();
    let mut in_table = false;
    let mut first_row = false;
    for line in text.lines() {
        let l = line.trim_end();
        let table = l.trim_start().starts_with('|');
        if table {
            if !in_table {
                out.push('\n');
                in_table = true;
                first_row = true;
                out.push_str(l.trim_start());
                out.push('\n');
                continue;
            }
            if first_row && !is_delimiter(l) {
                let cells = l.trim().trim_matches('|').split('|').count();
                out.push('|');
                out.push_str(&"---|".repeat(cells));
                out.push('\n');
            }
            first_row = false;
            out.push_str(l.trim_start());
            out.push('\n');
            continue;
        }
        // A table ends at the first other line (which opens with a blank line).
        in_table = false;
        if l.trim().is_empty() {
            continue;
        }
        let l = match l.strip_prefix("## ") {
            Some(rest) => format!("### {rest}"),
            None => l.to_string(),
        };
        out.push('\n');
        out.push_str(&l);
        out.push('\n');
    }
    out
}

fn command_line(cmd: &str, args: &[&str]) -> String {
    Command::new(cmd)
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "?".into())
}

/// Runs every part and writes the markdown to `markdown` (and README.md's
/// block with `readme`).
pub fn run(root: &Path, python: &str, markdown: &Path, readme: bool) -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let shared = forwarded(&args);
    let exe = std::env::current_exe().context("finding the xtask executable")?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut doc = String::new();
    doc.push_str(&format!(
        "Made by `cargo xtask compare --all{}{}` on {} (commit {}).\n\n\
         Machine: {}, {cores} cores; {}; Python {} with OpenCV {}.\n\
         Ratios are ours / OpenCV's (time: under 1 is faster), both measured in this run.\n",
        if shared.is_empty() { "" } else { " " },
        shared.join(" "),
        command_line("date", &["-u", "+%Y-%m-%d %H:%M UTC"]),
        command_line(
            "git",
            &[
                "-C",
                &root.to_string_lossy(),
                "rev-parse",
                "--short",
                "HEAD"
            ]
        ),
        super::cpu_model(),
        command_line("rustc", &["-V"]),
        command_line(
            python,
            &["-c", "import platform; print(platform.python_version())"]
        ),
        command_line(python, &["-c", "import cv2; print(cv2.__version__)"]),
    ));
    let mut failed = Vec::new();
    for (title, flag) in PARTS {
        eprintln!("xtask compare --all: {title} ({flag})");
        let t = std::time::Instant::now();
        let mut child = Command::new(&exe)
            .arg("compare")
            .arg(flag)
            .args(&shared)
            .current_dir(root)
            .stdout(Stdio::piped())
            .spawn()
            .with_context(|| format!("running {} compare {flag}", exe.display()))?;
        let mut text = String::new();
        if let Some(out) = child.stdout.take() {
            for line in BufReader::new(out).lines() {
                let line = line.context("reading a part's output")?;
                println!("{line}");
                text.push_str(&line);
                text.push('\n');
            }
        }
        let status = child.wait()?;
        let secs = t.elapsed().as_secs_f64();
        doc.push_str(&format!(
            "\n## {title}\n\n`cargo xtask compare {flag}`, {secs:.0} s.\n"
        ));
        doc.push_str(&to_markdown(&text));
        if !status.success() {
            doc.push_str(&format!(
                "\n**This part failed** ({status}); see its log.\n"
            ));
            failed.push(*title);
        }
    }
    write_atomic(markdown, &doc)?;
    eprintln!("xtask compare --all: wrote {}", markdown.display());
    if readme {
        let path = root.join("README.md");
        let text = std::fs::read_to_string(&path).context("reading README.md")?;
        let new = splice(&text, &doc)?;
        write_atomic(&path, &new)?;
        eprintln!("xtask compare --all: updated {}", path.display());
    }
    if failed.is_empty() {
        Ok(())
    } else {
        bail!("{} part(s) failed: {}", failed.len(), failed.join(", "))
    }
}

/// Replaces the text between [`BEGIN`] and [`END`] in `readme` by `block`.
pub fn splice(readme: &str, block: &str) -> Result<String> {
    let (Some(b), Some(e)) = (readme.find(BEGIN), readme.find(END)) else {
        bail!("README.md has no `{BEGIN}` ... `{END}` block");
    };
    if e < b {
        bail!("README.md's compare markers are out of order");
    }
    let head = &readme[..b + BEGIN.len()];
    let tail = &readme[e..];
    Ok(format!("{head}\n{}\n{tail}", block.trim()))
}

fn write_atomic(path: &Path, text: &str) -> Result<()> {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
    }
    formats::write_atomic_io(path, |w| std::io::Write::write_all(w, text.as_bytes()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_get_blank_lines_and_a_delimiter_row() {
        let text = "header line\n| a | b |\n| 1 | 2 |\nafter\n## sub\n| x |\n|---|\n| 3 |\n";
        let md = to_markdown(text);
        assert_eq!(
            md,
            "\nheader line\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\nafter\n\n### sub\n\n| x |\n|---|\n| 3 |\n"
        );
    }

    #[test]
    fn own_options_are_not_forwarded() {
        let args: Vec<String> = [
            "xtask",
            "compare",
            "--all",
            "--runs",
            "5",
            "--markdown",
            "m.md",
            "--readme",
            "--json=j",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        assert_eq!(forwarded(&args), ["--runs", "5"]);
    }

    #[test]
    fn splice_replaces_only_the_block() {
        let r = format!("top\n{BEGIN}\nold\n{END}\nbottom\n");
        let s = splice(&r, "new table\n").unwrap();
        assert_eq!(s, format!("top\n{BEGIN}\nnew table\n{END}\nbottom\n"));
        assert!(splice("no markers", "x").is_err());
    }
}
