//! Interrupted runs (issue 14): a real SIGINT or SIGTERM sent to a running
//! `pursuit` leaves only complete outputs: the per-frame masks written so
//! far (each a whole PNG) and no temporary file, or, for a command writing
//! one file at the end, the previous file untouched; and one line saying
//! how far the run got.

mod common;
use common::*;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A synthetic CDnet video long enough that the run is still going when
/// the signal comes.
fn video(dir: &Path) -> PathBuf {
    let out = dir.join("synth");
    ok(&pursuit(&[
        "synth",
        "--preset",
        "background",
        "--layout",
        "cdnet",
        "--out",
        out.to_str().unwrap(),
        "--frames",
        "400",
        "--size",
        "160x120",
        "--png",
    ]));
    out.join("synthetic/background/input")
}

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .is_ok_and(|s| s.success());
    assert!(ok, "kill {sig} failed");
}

fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect()
}

#[test]
fn sigint_during_detect_leaves_complete_masks_and_a_summary() {
    let dir = tempfile::tempdir().unwrap();
    let input = video(dir.path());
    let out = dir.path().join("masks");
    let mut child = spawn(&[
        "detect",
        "--input",
        input.to_str().unwrap(),
        "--method",
        "mog2",
        "--out",
        out.to_str().unwrap(),
    ]);
    // Wait until some masks are out, then interrupt.
    let t0 = Instant::now();
    loop {
        // Count finished masks only: a mask being written shows as a
        // temporary first and is not there yet if the signal lands now.
        let n = std::fs::read_dir(&out).map_or(0, |d| {
            d.flatten()
                .filter(|e| !e.file_name().to_string_lossy().contains(".tmp-"))
                .count()
        });
        if n >= 5 {
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no masks after 2 minutes"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "detect ended before the signal"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    signal(&child, "-INT");
    let res = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupted") && err.contains("frames done"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(temporaries(&out).is_empty(), "{:?}", temporaries(&out));
    let masks: Vec<PathBuf> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert!(
        masks.len() >= 5 && masks.len() < 400,
        "{} masks",
        masks.len()
    );
    for m in &masks {
        let img = formats::load_gray(m).unwrap_or_else(|e| panic!("{}: {e}", m.display()));
        assert_eq!((img.width(), img.height()), (160, 120));
    }
}

#[test]
fn sigterm_during_track_keeps_the_previous_result() {
    let dir = tempfile::tempdir().unwrap();
    let input = video(dir.path());
    let out = dir.path().join("boxes.txt");
    std::fs::write(&out, "previous result\n").unwrap();
    let mut child = spawn(&[
        "track",
        "--input",
        input.to_str().unwrap(),
        "--init",
        "40,40,20,20",
        "--tracker",
        "staple",
        "--out",
        out.to_str().unwrap(),
    ]);
    std::thread::sleep(Duration::from_millis(800));
    assert!(
        child.try_wait().unwrap().is_none(),
        "track ended before the signal"
    );
    signal(&child, "-TERM");
    let res = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "previous result\n");
    assert!(
        temporaries(dir.path()).is_empty(),
        "{:?}",
        temporaries(dir.path())
    );
}
