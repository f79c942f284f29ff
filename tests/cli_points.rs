//! `pursuit points` end to end: a synthetic sequence with known motion from
//! `pursuit synth`, KLT tracking through the binary, the point-track CSV
//! read back and checked against the truth, trails drawn, one-line errors.

mod common;
use common::*;

use std::path::{Path, PathBuf};

/// Writes the `translation` preset (a textured plane moving (0.37, -0.21)
/// px per frame) as a CDnet layout and returns its input folder.
fn translation(dir: &Path) -> PathBuf {
    let out = dir.join("synth");
    ok(&pursuit(&[
        "synth",
        "--preset",
        "translation",
        "--layout",
        "cdnet",
        "--out",
        out.to_str().unwrap(),
        "--frames",
        "12",
        "--size",
        "128x96",
        "--png",
    ]));
    out.join("synthetic/translation/input")
}

#[test]
fn points_tracks_the_known_translation() {
    let dir = tempfile::tempdir().unwrap();
    let input = translation(dir.path());
    let csv = dir.path().join("tracks.csv");
    let viz = dir.path().join("viz");
    let stdout = ok(&pursuit(&[
        "points",
        "--input",
        input.to_str().unwrap(),
        "--max-corners",
        "80",
        "--set",
        "fb_threshold=0.5",
        "--out",
        csv.to_str().unwrap(),
        "--viz",
        viz.to_str().unwrap(),
    ]));
    assert!(stdout.contains("over 12 frames"), "{stdout}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("frame,track_id,x,y,status,error\n"));
    let rows = formats::read_point_tracks(&csv).unwrap();
    let frames: std::collections::BTreeSet<u64> = rows.iter().map(|r| r.frame).collect();
    assert_eq!(frames.len(), 12);
    // Per tracklet, consecutive tracked rows move by the preset's constant
    // (0.37, -0.21) px per frame; 0.1 px is the point tracker's bound on
    // exact sub-pixel translations (its library tests), applied here to
    // each frame-to-frame step of the synthetic render.
    let mut by_id: std::collections::BTreeMap<u64, Vec<&formats::PointTrackRecord>> =
        Default::default();
    for r in &rows {
        by_id.entry(r.track_id).or_default().push(r);
    }
    let mut steps = 0;
    for (id, rs) in &by_id {
        for w in rs.windows(2) {
            assert_eq!(w[1].frame, w[0].frame + 1, "tracklet {id} skips a frame");
            assert_eq!(w[0].status, 1, "tracklet {id} has rows after being lost");
            if w[1].status == 1 {
                let (dx, dy) = (w[1].x - w[0].x, w[1].y - w[0].y);
                assert!(
                    (dx - 0.37).abs() < 0.1 && (dy + 0.21).abs() < 0.1,
                    "tracklet {id} frame {}: step ({dx}, {dy})",
                    w[1].frame
                );
                steps += 1;
            }
        }
    }
    assert!(steps > 200, "{steps} steps checked");
    // One trail image per frame, named by frame number, and the animation.
    let pngs = std::fs::read_dir(&viz)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "png")
        })
        .count();
    assert_eq!(pngs, 12);
    assert!(viz.join("points.gif").exists());
    let first = *frames.iter().next().unwrap();
    assert!(viz.join(format!("{first:06}.png")).exists());
}

#[test]
fn bad_points_arguments_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let input = translation(dir.path());
    let csv = dir.path().join("t.csv");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "points",
            "--input",
            input.to_str().unwrap(),
            "--out",
            csv.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        pursuit(&args)
    };
    assert_one_line_error(
        &run(&["--set", "nonsense=3"]),
        "unknown KLT parameter `nonsense`",
    );
    assert_one_line_error(&run(&["--set", "win_size=20"]), "win_size");
    assert_one_line_error(&run(&["--set", "win_size"]), "expected KEY=VALUE");
    assert_one_line_error(&run(&["--max-corners", "0"]), "max_corners");
    assert_one_line_error(&run(&["--set", "win_size=201"]), "does not fit");
    assert!(!csv.exists(), "no half-written output");
    let missing = dir.path().join("missing");
    let out = pursuit(&[
        "points",
        "--input",
        missing.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_one_line_error(&out, "missing");
}
