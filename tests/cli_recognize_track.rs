//! `pursuit recognize-track` and `pursuit eval objects` end to end on a
//! synthetic DAVIS layout written by `pursuit synth`, plus one-line errors
//! on bad input.

mod common;
use common::*;

use std::path::{Path, PathBuf};

/// Writes battery-2 (three moving objects) in the DAVIS layout; returns the sequence folder.
fn davis(dir: &Path, preset: &str) -> PathBuf {
    let out = dir.join("synth");
    ok(&pursuit(&[
        "synth",
        "--preset",
        preset,
        "--layout",
        "masks",
        "--out",
        out.to_str().unwrap(),
        "--frames",
        "16",
        "--size",
        "160x120",
        "--seed",
        "1",
    ]));
    let seq = out.join(preset);
    assert!(seq.join("ids/00000.png").exists());
    seq
}

fn json(s: &str) -> serde_json::Value {
    serde_json::from_str(s.trim()).unwrap()
}

#[test]
fn recognize_track_then_eval_objects_scores_battery_2() {
    let dir = tempfile::tempdir().unwrap();
    let seq = davis(dir.path(), "battery-2");
    // Baseline: the first mask copied to every frame, scored the same way.
    let copy = dir.path().join("copy");
    std::fs::create_dir_all(&copy).unwrap();
    let first = formats::read_object_ids(seq.join("Annotations/00000.png")).unwrap();
    for t in 0..16 {
        formats::write_object_ids(copy.join(format!("{t:05}.png")), first.as_ref()).unwrap();
    }
    let eval = |res: &Path| {
        json(&ok(&pursuit(&[
            "eval",
            "objects",
            "--result",
            res.to_str().unwrap(),
            "--gt",
            seq.join("ids").to_str().unwrap(),
            "--json",
        ])))
    };
    let copy_j = eval(&copy)["mean"]["j"].as_f64().unwrap();
    for variant in ["thesis", "best"] {
        let out = dir.path().join(variant);
        let viz = dir.path().join(format!("viz-{variant}"));
        let line = ok(&pursuit(&[
            "recognize-track",
            "--input",
            seq.join("JPEGImages").to_str().unwrap(),
            "--init",
            seq.join("Annotations/00000.png").to_str().unwrap(),
            "--variant",
            variant,
            "--out",
            out.to_str().unwrap(),
            "--viz",
            viz.to_str().unwrap(),
        ]));
        assert!(line.contains("wrote 16 id masks (3 objects"), "{line}");
        assert!(out.join("00015.png").exists() && viz.join("00015.png").exists());
        assert!(viz.join("recognize-track.gif").exists());
        let ids = formats::read_object_ids(out.join("00007.png")).unwrap();
        assert_eq!(ids.dims(), (160, 120));
        let s = eval(&out);
        assert_eq!(s["frames"], 14);
        assert_eq!(s["objects"].as_array().unwrap().len(), 3);
        let j = s["mean"]["j"].as_f64().unwrap();
        let f = s["mean"]["f"].as_f64().unwrap();
        eprintln!("{variant}: mean J {j:.4}, boundary F {f:.4} (copy: J {copy_j:.4})");
        // Tracking the moving objects must beat leaving the first mask in place,
        // and keep at least half of each object's area overlapping on average.
        assert!(
            j > copy_j && j >= 0.5,
            "{variant}: mean J {j}, copy {copy_j}"
        );
        assert!(f > 0.4, "{variant}: boundary F {f}");
    }
}

#[test]
fn bad_input_is_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let seq = davis(dir.path(), "battery-1a");
    let small = dir.path().join("small.png");
    let img = imaging::Image::<u16>::filled(10, 10, 1).unwrap();
    formats::write_object_ids(&small, img.as_ref()).unwrap();
    let frames = seq.join("JPEGImages");
    let out = dir.path().join("o");
    let e = pursuit(&[
        "recognize-track",
        "--input",
        frames.to_str().unwrap(),
        "--init",
        small.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_one_line_error(&e, "10x10");
    let empty = dir.path().join("empty.png");
    formats::write_object_ids(
        &empty,
        imaging::Image::<u16>::new(160, 120).unwrap().as_ref(),
    )
    .unwrap();
    let e = pursuit(&[
        "recognize-track",
        "--input",
        frames.to_str().unwrap(),
        "--init",
        empty.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_one_line_error(&e, "no object");
    let e = pursuit(&[
        "recognize-track",
        "--input",
        frames.to_str().unwrap(),
        "--init",
        seq.join("ids/00000.png").to_str().unwrap(),
        "--variant",
        "nope",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_one_line_error(&e, "valid: thesis");
    let e = pursuit(&[
        "eval",
        "objects",
        "--result",
        out.to_str().unwrap(),
        "--gt",
        dir.path().join("none").to_str().unwrap(),
    ]);
    assert_one_line_error(&e, "none");
}
