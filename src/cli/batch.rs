//! `pursuit batch`: run one sequence command (`detect`, `flow`, `points`,
//! `track`, `mot`) over every sequence of a folder, several sequences at
//! once, each into `OUT/<sequence>/`, with a manifest of what finished so
//! that a re-run resumes where an interrupted one stopped.
//!
//! # Sequences
//! A folder is a sequence when it has `input/` (CDnet), `img/` (OTB),
//! `img1/` (MOTChallenge) or image files of its own; other folders are
//! searched below, a few levels deep, so `--input datasets/cdnet` finds
//! `baseline/highway` and `cameraJitter/traffic`. A sequence's name is its
//! path below `--input` (`baseline/highway`), and its outputs go to
//! `OUT/baseline/highway/`. Hidden folders and `OUT` itself are skipped.
//!
//! # In-process workers, not child processes
//! The sequences run on `--jobs` worker threads of this process, calling
//! the same functions as the subcommands (arguments parsed by the same
//! parser). That is right because the commands share no per-run global
//! state that one sequence could spoil for another: their inputs and
//! outputs are paths; the process-wide settings (`--no-sync`, the SIGINT
//! handler, the list of unfinished temporary files) are the same for every
//! sequence; and the two globals that are per run are handled here:
//! progress bars and summary lines are turned off ([`progress::set_quiet`],
//! batch reports per sequence instead), and each worker runs its sequence
//! in a rayon pool of its own with `cores / jobs` threads (at least one),
//! so that `--jobs 2` on two cores does not run four busy threads. The
//! results do not depend on the thread count (the parallel kernels split
//! rows, each computed alone), which the tests check.
//!
//! # Atomic, resumable output
//! A sequence is written into a hidden staging folder
//! `OUT/.batch-partial/`, every file through `formats::AtomicFile`; only
//! when the command succeeded is the folder renamed to `OUT/<sequence>`
//! (one rename: the sequence's outputs appear all at once or not at all),
//! and then `OUT/manifest.json` is rewritten atomically with the sequence
//! marked `done`. A run killed at any point leaves complete sequences and
//! the manifest; the next run deletes the staging folder (and any leftover
//! temporary file of the manifest), skips the sequences marked done whose
//! folder exists, and runs the others. A sequence that fails is marked
//! `failed` with its error, the others go on, and the command ends with an
//! error naming the failures; a re-run tries failed sequences again.
//! The manifest holds no times, and sequences are listed by name, so it
//! too is the same whatever `--jobs` is.
//!
//! # One manifest format, shared with `pursuit.ray`
//! `pursuit.ray.run_sequences` (crates/python) finds and names sequences
//! the same way, stages and renames them the same way, and reads and
//! writes this same `manifest.json` (same keys, same bytes), recording
//! its task as the batch command that writes the same files
//! (`pursuit.ray.command_of`): a run interrupted under one is resumed by
//! the other. The schema is in `batch --help` and crates/python/README.md.

use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::ffi::OsString;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use super::{interrupt, progress};

/// The manifest's file name in `OUT`.
const MANIFEST: &str = "manifest.json";
/// The staging folder's name in `OUT`.
const STAGING: &str = ".batch-partial";
/// Folder levels searched below `--input` for sequences.
const MAX_DEPTH: usize = 4;
/// The commands batch runs, with what each writes in `OUT/<sequence>/`.
const COMMANDS: &[(&str, &str)] = &[
    (
        "detect",
        "bin%06d.png masks (CDnet results layout); --blobs NAME and --viz NAME inside it",
    ),
    (
        "flow",
        "one .flo per consecutive pair of frames; --viz NAME inside it",
    ),
    (
        "points",
        "points.csv (frame,track_id,x,y,status,error); --viz NAME inside it",
    ),
    (
        "track",
        "boxes.txt (OTB x,y,w,h); the initial box is the first line of the sequence's groundtruth_rect.txt unless --init is given; --viz NAME inside it",
    ),
    (
        "mot",
        "tracks.txt (MOTChallenge results); detections from the sequence's det/det.txt unless --detector or --detections is given; --viz NAME inside it",
    ),
];

/// Options of `pursuit batch`.
#[derive(Debug, Args)]
pub struct BatchArgs {
    /// Folder of sequences (CDnet `input/`, OTB `img/`, MOT `img1/`, or folders of frames), searched a few levels deep.
    #[arg(long, value_name = "DIR")]
    input: PathBuf,
    /// Sequences run at once (default: the number of cores).
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Threads of each sequence's parallel kernels (default: cores / jobs, at least 1).
    #[arg(long, value_name = "T")]
    threads: Option<usize>,
    /// Output folder: OUT/<sequence>/ per sequence and OUT/manifest.json.
    #[arg(long, value_name = "OUT")]
    out: PathBuf,
    /// Ignore what the manifest says is done and run every sequence again.
    #[arg(long)]
    restart: bool,
    /// The sequence command and its arguments, without --input and --out.
    #[arg(
        value_name = "COMMAND",
        trailing_var_arg = true,
        allow_hyphen_values = true,
        required = true,
        num_args = 1..
    )]
    command: Vec<OsString>,
}

/// The command table for `--help`.
pub fn batch_help() -> String {
    let mut s = String::from("Commands (and what each writes in OUT/<sequence>/):\n");
    for (name, what) in COMMANDS {
        s.push_str(&format!("  {name:<7} {what}\n"));
    }
    s.push_str(
        "\nSequences start longest first (frames x pixels), so that --jobs workers finish together; outputs and manifest do not depend on --jobs.\n\nOUT/manifest.json (the format pursuit.ray writes too: either resumes the other's run of the same command):\n  {\"pursuit_batch\": 1, \"command\": [COMMAND, ARGS...], \"input\": absolute --input,\n   \"sequences\": [{\"name\": \"baseline/highway\", \"frames\": 600 or null, \"status\": \"done\" | \"failed\" | \"pending\", \"error\": \"...\" if failed}, ...]}\nrewritten atomically after each sequence, sequences by name, no times; a re-run skips the done ones whose folder exists and runs the others.\n\nExamples:\n  pursuit batch --input cdnet --jobs 2 --out res detect --method mog2\n  pursuit batch --input otb --out boxes track --tracker kcf\n  pursuit batch --input MOT17/train --out mot mot --tracker sort",
    );
    s
}

/// Where a sequence's frames are, by its layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Layout {
    /// CDnet: `input/`.
    Cdnet,
    /// OTB: `img/` and `groundtruth_rect.txt`.
    Otb,
    /// MOTChallenge: `img1/` and `det/det.txt`.
    Mot,
    /// Image files in the folder itself.
    Frames,
}

/// One sequence found under `--input`.
#[derive(Debug)]
struct Sequence {
    /// Its path below `--input`, `/`-separated: the manifest key.
    name: String,
    /// The same as a relative path: where its outputs go below `OUT`.
    rel: PathBuf,
    /// Its folder.
    dir: PathBuf,
    layout: Layout,
    /// Frame count, when the sequence opens.
    frames: Option<usize>,
    /// Estimated work (frames x pixels), to start the longest first.
    cost: u64,
}

impl Sequence {
    fn frames_dir(&self) -> PathBuf {
        match self.layout {
            Layout::Cdnet => self.dir.join("input"),
            Layout::Otb => self.dir.join("img"),
            Layout::Mot => self.dir.join("img1"),
            Layout::Frames => self.dir.clone(),
        }
    }
}

fn layout_of(dir: &Path) -> Option<Layout> {
    if dir.join("input").is_dir() {
        return Some(Layout::Cdnet);
    }
    if dir.join("img").is_dir() {
        return Some(Layout::Otb);
    }
    if dir.join("img1").is_dir() {
        return Some(Layout::Mot);
    }
    let has_frames = std::fs::read_dir(dir).ok()?.flatten().any(|e| {
        let p = e.path();
        p.is_file()
            && p.extension().and_then(|x| x.to_str()).is_some_and(|x| {
                formats::sequence::IMAGE_EXTENSIONS.contains(&x.to_ascii_lowercase().as_str())
            })
    });
    has_frames.then_some(Layout::Frames)
}

fn new_sequence(dir: &Path, rel: PathBuf, layout: Layout) -> Sequence {
    let name = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy())
        .collect::<Vec<_>>()
        .join("/");
    let mut s = Sequence {
        name,
        rel,
        dir: dir.to_path_buf(),
        layout,
        frames: None,
        cost: 0,
    };
    if let Ok(src) = formats::open_sequence(s.frames_dir()) {
        let (w, h) = src.dims();
        s.frames = src.len_hint();
        s.cost = (s.frames.unwrap_or(1) as u64).saturating_mul((w * h) as u64);
    }
    s
}

/// The sequences under `root` (or `root` itself when it is one), by name.
fn discover(root: &Path, skip: Option<&Path>) -> Result<Vec<Sequence>> {
    if let Some(layout) = layout_of(root) {
        let name = root
            .canonicalize()
            .ok()
            .and_then(|p| p.file_name().map(PathBuf::from))
            .unwrap_or_else(|| PathBuf::from("sequence"));
        return Ok(vec![new_sequence(root, name, layout)]);
    }
    let mut found = Vec::new();
    walk(root, Path::new(""), 1, skip, &mut found)?;
    found.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(found)
}

fn walk(
    dir: &Path,
    rel: &Path,
    depth: usize,
    skip: Option<&Path>,
    found: &mut Vec<Sequence>,
) -> Result<()> {
    let mut subs: Vec<(OsString, PathBuf)> = std::fs::read_dir(dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .flatten()
        .map(|e| (e.file_name(), e.path()))
        .filter(|(n, p)| !n.to_string_lossy().starts_with('.') && p.is_dir())
        .collect();
    subs.sort();
    for (n, p) in subs {
        if skip.is_some_and(|k| p.canonicalize().is_ok_and(|c| c == k)) {
            continue;
        }
        let r = rel.join(&n);
        if let Some(layout) = layout_of(&p) {
            found.push(new_sequence(&p, r, layout));
        } else if depth < MAX_DEPTH {
            walk(&p, &r, depth + 1, skip, found)?;
        }
    }
    Ok(())
}

/// The command and its arguments, checked once, turned into each
/// sequence's command line.
#[derive(Debug, Clone)]
struct Plan {
    name: String,
    args: Vec<OsString>,
    has_init: bool,
}

/// Options whose value is an output path: placed in the sequence's folder.
fn output_options(command: &str) -> &'static [&'static str] {
    match command {
        "detect" => &["--blobs", "--viz"],
        "flow" | "mot" | "points" | "track" => &["--viz"],
        _ => &[],
    }
}

impl Plan {
    fn new(command: &[OsString]) -> Result<Plan> {
        let Some((first, rest)) = command.split_first() else {
            bail!("give the sequence command to run, e.g. `detect --method mog2`");
        };
        let name = first.to_string_lossy().into_owned();
        if !COMMANDS.iter().any(|(n, _)| *n == name) {
            let names: Vec<&str> = COMMANDS.iter().map(|(n, _)| *n).collect();
            bail!(
                "unknown command `{name}` for batch; it runs: {}",
                names.join(", ")
            );
        }
        let args = rest.to_vec();
        let flag = |a: &OsString, f: &str| {
            let a = a.to_string_lossy();
            a == f || a.starts_with(&format!("{f}="))
        };
        for a in &args {
            if flag(a, "--input") || flag(a, "--out") {
                bail!(
                    "`{}` is set by batch for each sequence; give `pursuit batch --input DIR --out OUT {name} ...` without it",
                    a.to_string_lossy()
                );
            }
        }
        if name == "flow" && args.first().is_some_and(|a| a == "analyze") {
            bail!(
                "`flow analyze` is not a sequence command; batch runs `flow` over each sequence's frames"
            );
        }
        let has_init = args.iter().any(|a| flag(a, "--init"));
        Ok(Plan {
            name,
            args,
            has_init,
        })
    }

    /// The command line of one sequence, writing into `stage`.
    fn argv(&self, seq: &Sequence, stage: &Path) -> Result<Vec<OsString>> {
        let mut v: Vec<OsString> = vec![self.name.clone().into()];
        let outs = output_options(&self.name);
        let mut it = self.args.iter();
        while let Some(a) = it.next() {
            let s = a.to_string_lossy();
            if let Some(f) = outs.iter().find(|f| s == **f) {
                v.push(a.clone());
                let val = it.next().ok_or_else(|| {
                    anyhow!("{f} needs a value (a name inside the sequence's folder)")
                })?;
                v.push(inside(stage, Path::new(val), f)?.into());
            } else if let Some((f, val)) = outs.iter().find_map(|f| {
                s.strip_prefix(&format!("{f}="))
                    .map(|val| (*f, val.to_string()))
            }) {
                v.push(f.into());
                v.push(inside(stage, Path::new(&val), f)?.into());
            } else {
                v.push(a.clone());
            }
        }
        let input = match (self.name.as_str(), seq.layout) {
            ("mot", Layout::Mot) => seq.dir.clone(),
            _ => seq.frames_dir(),
        };
        v.push("--input".into());
        v.push(input.into());
        v.push("--out".into());
        v.push(
            match self.name.as_str() {
                "points" => stage.join("points.csv"),
                "track" => stage.join("boxes.txt"),
                "mot" => stage.join("tracks.txt"),
                _ => stage.to_path_buf(),
            }
            .into(),
        );
        if self.name == "track" && !self.has_init {
            let gt = seq.dir.join("groundtruth_rect.txt");
            let text = std::fs::read_to_string(&gt).map_err(|e| {
                anyhow!(
                    "no initial box: reading {}: {e} (give --init X,Y,W,H to use one box for every sequence)",
                    gt.display()
                )
            })?;
            let first = text
                .lines()
                .map(str::trim)
                .find(|l| !l.is_empty())
                .ok_or_else(|| anyhow!("no initial box: {} is empty", gt.display()))?;
            v.push("--init".into());
            v.push(first.into());
        }
        Ok(v)
    }

    /// Parses a sample command line, so that a bad argument fails the
    /// whole run at once instead of every sequence.
    fn check(&self, input: &Path) -> Result<()> {
        let probe = Sequence {
            name: String::new(),
            rel: PathBuf::new(),
            dir: input.to_path_buf(),
            layout: Layout::Frames,
            frames: None,
            cost: 0,
        };
        let mut p = self.clone();
        if p.name == "track" && !p.has_init {
            // The probe has no ground truth; any box parses.
            p.args.extend(["--init".into(), "1,1,1,1".into()]);
            p.has_init = true;
        }
        let argv = p.argv(&probe, Path::new("probe"))?;
        super::parse_args(&argv).map(|_| ())
    }
}

/// `value` placed inside `stage`; only a relative name without `..` makes sense.
fn inside(stage: &Path, value: &Path, flag: &str) -> Result<PathBuf> {
    if value.is_absolute()
        || value
            .components()
            .any(|c| !matches!(c, std::path::Component::Normal(_)))
    {
        bail!(
            "{flag} `{}`: in batch, give a name inside each sequence's output folder (no absolute path, no ..)",
            value.display()
        );
    }
    Ok(stage.join(value))
}

/// What the manifest records of one sequence.
#[derive(Debug, Clone, PartialEq)]
enum Status {
    Pending,
    Done,
    Failed(String),
}

/// `OUT/manifest.json`: the run's command and the state of every sequence.
#[derive(Debug)]
struct Manifest {
    path: PathBuf,
    command: Vec<String>,
    input: String,
    /// By name: status and frame count.
    sequences: BTreeMap<String, (Status, Option<usize>)>,
}

impl Manifest {
    fn to_json(&self) -> Value {
        let seqs: Vec<Value> = self
            .sequences
            .iter()
            .map(|(name, (st, frames))| {
                let mut v = json!({ "name": name, "frames": frames });
                match st {
                    Status::Pending => v["status"] = json!("pending"),
                    Status::Done => v["status"] = json!("done"),
                    Status::Failed(e) => {
                        v["status"] = json!("failed");
                        v["error"] = json!(e);
                    }
                }
                v
            })
            .collect();
        json!({
            "pursuit_batch": 1,
            "command": self.command,
            "input": self.input,
            "sequences": seqs,
        })
    }

    /// Rewrites the file atomically.
    fn save(&self) -> Result<()> {
        let text = serde_json::to_string_pretty(&self.to_json())? + "\n";
        formats::write_atomic_io(&self.path, |w| w.write_all(text.as_bytes()))
            .with_context(|| format!("writing {}", self.path.display()))
    }

    /// Reads a manifest written by an earlier run.
    fn load(path: &Path) -> Result<Manifest> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let bad = |why: &str| {
            anyhow!(
                "{}: not a batch manifest ({why}); remove it or use another --out",
                path.display()
            )
        };
        let v: Value = serde_json::from_str(&text).map_err(|e| bad(&e.to_string()))?;
        if v["pursuit_batch"] != json!(1) {
            return Err(bad("no \"pursuit_batch\": 1"));
        }
        let command = v["command"]
            .as_array()
            .and_then(|a| {
                a.iter()
                    .map(|s| s.as_str().map(String::from))
                    .collect::<Option<Vec<_>>>()
            })
            .ok_or_else(|| bad("no command"))?;
        let input = v["input"]
            .as_str()
            .ok_or_else(|| bad("no input"))?
            .to_string();
        let mut sequences = BTreeMap::new();
        for s in v["sequences"]
            .as_array()
            .ok_or_else(|| bad("no sequences"))?
        {
            let name = s["name"]
                .as_str()
                .ok_or_else(|| bad("a sequence without a name"))?;
            let st = match s["status"].as_str() {
                Some("done") => Status::Done,
                Some("failed") => Status::Failed(s["error"].as_str().unwrap_or("").to_string()),
                Some("pending") => Status::Pending,
                _ => return Err(bad("a sequence without a valid status")),
            };
            let frames = s["frames"].as_u64().map(|n| n as usize);
            sequences.insert(name.to_string(), (st, frames));
        }
        Ok(Manifest {
            path: path.to_path_buf(),
            command,
            input,
            sequences,
        })
    }
}

/// One line for an error and its causes (as `main` prints them).
fn one_line(e: &anyhow::Error) -> String {
    let mut msg = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !msg.contains(&c) {
            msg.push_str(": ");
            msg.push_str(&c);
        }
    }
    msg.replace('\n', " ")
}

/// Prints a per-sequence line above the bar on a terminal, on stdout otherwise.
fn report(pb: &indicatif::ProgressBar, line: String) {
    if pb.is_hidden() {
        println!("{line}");
    } else {
        pb.println(line);
    }
}

/// Syncs a folder, so that a rename in it survives a power loss (Unix).
fn sync_dir(dir: &Path) -> Result<()> {
    if formats::default_durability() == formats::Durability::Durable {
        #[cfg(unix)]
        std::fs::File::open(dir)
            .and_then(|f| f.sync_all())
            .with_context(|| format!("syncing {}", dir.display()))?;
    }
    Ok(())
}

/// Runs one sequence into `stage` and moves the result to `OUT/<name>`.
fn run_one(plan: &Plan, seq: &Sequence, stage: &Path, out: &Path) -> Result<()> {
    if stage.exists() {
        std::fs::remove_dir_all(stage).with_context(|| format!("removing {}", stage.display()))?;
    }
    std::fs::create_dir_all(stage).with_context(|| format!("creating {}", stage.display()))?;
    let argv = plan.argv(seq, stage)?;
    let command = super::parse_args(&argv)?;
    let ran = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| super::dispatch(command)));
    match ran {
        Ok(r) => r?,
        Err(p) => {
            let why = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into());
            bail!("the command panicked: {why}");
        }
    }
    let dest = out.join(&seq.rel);
    if dest.exists() {
        std::fs::remove_dir_all(&dest)
            .with_context(|| format!("removing the old {}", dest.display()))?;
    }
    let parent = dest.parent().unwrap_or(out);
    std::fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
    sync_dir(stage)?;
    std::fs::rename(stage, &dest)
        .with_context(|| format!("moving the outputs to {}", dest.display()))?;
    sync_dir(parent)
}

/// The order the workers take sequences in: longest first (estimated work,
/// frames x pixels, so a 600-frame sequence starts before 100-frame ones of
/// the same size and the last to finish is a short one: with two workers
/// the long one runs beside all the others instead of after them), ties
/// by name; a sequence that did not open (no estimate) last. The order
/// changes only which worker runs what and when, never an output or the
/// manifest (sequences are listed by name there).
fn dispatch_order(todo: &mut [&Sequence]) {
    todo.sort_by(|x, y| y.cost.cmp(&x.cost).then_with(|| x.name.cmp(&y.name)));
}

pub fn run(a: BatchArgs) -> Result<()> {
    let jobs = match a.jobs {
        Some(0) => bail!("--jobs must be at least 1"),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    if a.threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    let plan = Plan::new(&a.command)?;
    if !a.input.exists() {
        bail!("input folder {} does not exist", a.input.display());
    }
    if !a.input.is_dir() {
        bail!("input {} is not a folder of sequences", a.input.display());
    }
    plan.check(&a.input)?;
    let input_abs = a
        .input
        .canonicalize()
        .with_context(|| format!("resolving {}", a.input.display()))?;
    let out_canon = a.out.canonicalize().ok();
    let sequences = discover(&a.input, out_canon.as_deref())?;
    if sequences.is_empty() {
        bail!(
            "no sequences in {}: looked for folders with input/ (CDnet), img/ (OTB), img1/ (MOT) or image files, {MAX_DEPTH} levels deep",
            a.input.display()
        );
    }

    // The output folder: new, empty, or an earlier batch of the same command.
    let manifest_path = a.out.join(MANIFEST);
    let command: Vec<String> = a
        .command
        .iter()
        .map(|s| s.to_string_lossy().into_owned())
        .collect();
    let input = input_abs.display().to_string();
    let previous = if manifest_path.exists() {
        let m = Manifest::load(&manifest_path)?;
        if !a.restart && (m.command != command || m.input != input) {
            bail!(
                "{} holds a batch of `{}` over {}, not `{}` over {}: use another --out, or --restart to run every sequence again",
                a.out.display(),
                m.command.join(" "),
                m.input,
                command.join(" "),
                input
            );
        }
        Some(m)
    } else {
        if a.out.is_dir()
            && std::fs::read_dir(&a.out)
                .with_context(|| format!("reading {}", a.out.display()))?
                .next()
                .is_some()
        {
            bail!(
                "{} is not empty and has no {MANIFEST}: not a batch output folder; use a new or empty --out",
                a.out.display()
            );
        }
        None
    };
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    // Leftovers of an interrupted run: the staging folder and temporary manifests.
    let staging = a.out.join(STAGING);
    if staging.exists() {
        std::fs::remove_dir_all(&staging)
            .with_context(|| format!("removing {}", staging.display()))?;
    }
    for e in std::fs::read_dir(&a.out)
        .with_context(|| format!("reading {}", a.out.display()))?
        .flatten()
    {
        let n = e.file_name().to_string_lossy().into_owned();
        if n.starts_with(&format!(".{MANIFEST}.tmp-")) {
            let _ = std::fs::remove_file(e.path());
        }
    }

    let mut sequences_state = BTreeMap::new();
    let mut before = 0usize;
    let mut todo: Vec<&Sequence> = Vec::new();
    for s in &sequences {
        let done = !a.restart
            && previous
                .as_ref()
                .and_then(|m| m.sequences.get(&s.name))
                .is_some_and(|(st, _)| *st == Status::Done)
            && a.out.join(&s.rel).is_dir();
        if done {
            before += 1;
            sequences_state.insert(s.name.clone(), (Status::Done, s.frames));
        } else {
            sequences_state.insert(s.name.clone(), (Status::Pending, s.frames));
            todo.push(s);
        }
    }
    // Sequences of an earlier run no longer found keep their record.
    if let Some(m) = &previous {
        for (n, v) in &m.sequences {
            sequences_state
                .entry(n.clone())
                .or_insert_with(|| v.clone());
        }
    }
    let manifest = Mutex::new(Manifest {
        path: manifest_path,
        command,
        input,
        sequences: sequences_state,
    });
    manifest.lock().unwrap_or_else(|e| e.into_inner()).save()?;

    dispatch_order(&mut todo);
    let workers = jobs.min(todo.len()).max(1);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = a.threads.unwrap_or((cores / workers).max(1));
    std::fs::create_dir_all(&staging).with_context(|| format!("creating {}", staging.display()))?;
    interrupt::remove_on_interrupt(&staging);
    let pb = progress::bar_of(Some(todo.len() as u64), "batch", "sequences");
    progress::set_quiet();

    let next = AtomicUsize::new(0);
    let frames_done = AtomicUsize::new(0);
    let t0 = Instant::now();
    let fatal: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    std::thread::scope(|scope| {
        for w in 0..workers {
            let (todo, plan, manifest, next, pb, staging, out) =
                (&todo, &plan, &manifest, &next, &pb, &staging, &a.out);
            let (frames_done, fatal) = (&frames_done, &fatal);
            scope.spawn(move || {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .stack_size(8 << 20)
                    .thread_name(move |i| format!("batch-{w}-{i}"))
                    .build();
                let pool = match pool {
                    Ok(p) => p,
                    Err(e) => {
                        *fatal.lock().unwrap_or_else(|e| e.into_inner()) =
                            Some(anyhow!("starting worker {w}: {e}"));
                        return;
                    }
                };
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(seq) = todo.get(i) else { break };
                    let stage = staging.join(format!("{i:04}"));
                    let t = Instant::now();
                    let r = pool.install(|| run_one(plan, seq, &stage, out));
                    let secs = t.elapsed().as_secs_f64();
                    if interrupt::interrupted() {
                        // The handler removes the staging folder and exits.
                        break;
                    }
                    let status = match &r {
                        Ok(()) => {
                            frames_done.fetch_add(seq.frames.unwrap_or(0), Ordering::SeqCst);
                            report(
                                pb,
                                format!(
                                    "done    {}  ({} frames, {secs:.1} s)",
                                    seq.name,
                                    seq.frames.map_or("?".into(), |n| n.to_string())
                                ),
                            );
                            Status::Done
                        }
                        Err(e) => {
                            let _ = std::fs::remove_dir_all(&stage);
                            let msg = one_line(e);
                            report(pb, format!("failed  {}: {msg}", seq.name));
                            Status::Failed(msg)
                        }
                    };
                    let mut m = manifest.lock().unwrap_or_else(|e| e.into_inner());
                    m.sequences.insert(seq.name.clone(), (status, seq.frames));
                    if let Err(e) = m.save() {
                        *fatal.lock().unwrap_or_else(|e| e.into_inner()) = Some(e);
                        // Without a manifest nothing more can be recorded: stop.
                        next.store(usize::MAX / 2, Ordering::SeqCst);
                    }
                    drop(m);
                    pb.inc(1);
                }
            });
        }
    });
    interrupt::wait_for_exit();
    pb.finish_and_clear();
    let _ = std::fs::remove_dir_all(&staging);
    if let Some(e) = fatal.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    let secs = t0.elapsed().as_secs_f64();
    let frames = frames_done.load(Ordering::SeqCst);
    let m = manifest.into_inner().unwrap_or_else(|e| e.into_inner());
    let failed: Vec<(&String, &String)> = sequences
        .iter()
        .filter_map(|s| match m.sequences.get(&s.name) {
            Some((Status::Failed(e), _)) => Some((&s.name, e)),
            _ => None,
        })
        .collect();
    println!(
        "batch {}: {} sequences, {} run now ({frames} frames in {secs:.2} s, {:.1} frames/s, {workers} jobs x {threads} threads), {before} done before, {} failed -> {}",
        plan.name,
        sequences.len(),
        todo.len(),
        frames as f64 / secs.max(1e-9),
        failed.len(),
        a.out.display()
    );
    if let Some((name, e)) = failed.first() {
        bail!(
            "{} of {} sequences failed (see {}); first: {name}: {e}",
            failed.len(),
            sequences.len(),
            a.out.join(MANIFEST).display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seq(name: &str, frames: Option<usize>, w: u64, h: u64) -> Sequence {
        Sequence {
            name: name.into(),
            rel: PathBuf::from(name),
            dir: PathBuf::from(name),
            layout: Layout::Frames,
            frames,
            cost: frames.map_or(0, |n| n as u64 * w * h),
        }
    }

    #[test]
    fn the_longest_sequence_is_dispatched_first() {
        // The shared data: CDnet highway (600 frames) and traffic (101),
        // OTB sequences of 81-140 frames, one that does not open.
        let all = [
            seq("cdnet/baseline/highway", Some(600), 320, 240),
            seq("cdnet/cameraJitter/traffic", Some(101), 320, 240),
            seq("otb/Couple", Some(140), 320, 240),
            seq("otb/Crossing", Some(120), 360, 360),
            seq("otb/Football1", Some(81), 352, 288),
            seq("otb/broken", None, 0, 0),
            seq("otb/Twin", Some(140), 320, 240),
        ];
        let mut todo: Vec<&Sequence> = all.iter().collect();
        todo.reverse();
        dispatch_order(&mut todo);
        let names: Vec<&str> = todo.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "cdnet/baseline/highway",
                "otb/Crossing",
                "otb/Couple",
                "otb/Twin",
                "otb/Football1",
                "cdnet/cameraJitter/traffic",
                "otb/broken",
            ]
        );
    }
}
