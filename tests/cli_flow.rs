//! `pursuit flow` end to end on a synthetic Middlebury layout written by
//! `pursuit synth` (exact ground truth): two frames to `.flo` + PNG, scored
//! by `pursuit eval flow`; a sequence to one `.flo` per pair; the
//! motion-form report; one-line errors on bad input.

mod common;
use common::*;

use std::path::{Path, PathBuf};

/// Writes the `translation` preset (constant (0.37, -0.21) px/frame) as a
/// Middlebury layout; returns (frames folder, ground-truth folder).
fn layout(dir: &Path, preset: &str) -> (PathBuf, PathBuf) {
    let out = dir.join(preset);
    ok(&pursuit(&[
        "synth",
        "--preset",
        preset,
        "--layout",
        "middlebury",
        "--out",
        out.to_str().unwrap(),
        "--frames",
        "4",
        "--size",
        "96x72",
    ]));
    let data = std::fs::read_dir(out.join("other-data"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let seq = data.file_name().unwrap().to_owned();
    (data, out.join("other-gt-flow").join(seq))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn two_frames_to_flo_and_png_then_scored() {
    let dir = tempfile::tempdir().unwrap();
    let (data, gt) = layout(dir.path(), "translation");
    for method in ["horn-schunck", "farneback", "tvl1", "lucas-kanade", "dis"] {
        let flo = dir.path().join(format!("{method}.flo"));
        let png = dir.path().join(format!("{method}.png"));
        ok(&pursuit(&[
            "flow",
            s(&data.join("frame10.png")),
            s(&data.join("frame11.png")),
            "--method",
            method,
            "--out",
            s(&flo),
            "--viz",
            s(&png),
        ]));
        assert!(png.is_file());
        let json = ok(&pursuit(&[
            "eval",
            "flow",
            "--result",
            s(&flo),
            "--gt",
            s(&gt.join("flow10.flo")),
            "--json",
        ]));
        let v: serde_json::Value = serde_json::from_str(json.trim()).unwrap();
        let epe = v["epe"].as_f64().unwrap();
        // The motion is 0.43 px; the library tests bound every method's
        // EPE on this preset under 0.14 px at 160x120. At 96x72 more of the
        // frame is border, so allow 0.2: still under half the zero field's 0.43.
        assert!(epe < 0.2, "{method}: EPE {epe}");
    }
}

#[test]
fn settings_are_applied_and_bad_ones_are_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let (data, _) = layout(dir.path(), "translation");
    let (a, b) = (data.join("frame10.png"), data.join("frame11.png"));
    let flo = dir.path().join("x.flo");
    ok(&pursuit(&[
        "flow",
        s(&a),
        s(&b),
        "--method",
        "tvl1",
        "--set",
        "warps=2",
        "--out",
        s(&flo),
    ]));
    let out = pursuit(&[
        "flow",
        s(&a),
        s(&b),
        "--method",
        "tvl1",
        "--set",
        "warpz=2",
        "--out",
        s(&flo),
    ]);
    assert_one_line_error(&out, "warpz");
    let out = pursuit(&[
        "flow",
        s(&a),
        s(&b),
        "--method",
        "deepflow",
        "--out",
        s(&flo),
    ]);
    assert_one_line_error(&out, "unknown flow method `deepflow`");
    let out = pursuit(&[
        "flow",
        s(&a),
        s(&b),
        "--method",
        "farneback",
        "--set",
        "poly_n=6",
        "--out",
        s(&flo),
    ]);
    assert_one_line_error(&out, "poly_n");
}

#[test]
fn a_sequence_gives_one_flo_per_pair_named_after_the_first_frame() {
    let dir = tempfile::tempdir().unwrap();
    let (data, _) = layout(dir.path(), "translation");
    let out = dir.path().join("flows");
    ok(&pursuit(&[
        "flow",
        "--input",
        s(&data),
        "--method",
        "farneback",
        "--warm",
        "--out",
        s(&out),
    ]));
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    // 4 frames numbered frame08..frame11 (10 - min(3, frames - 2) = 8)
    assert_eq!(names, ["frame08.flo", "frame09.flo", "frame10.flo"]);
}

#[test]
fn analyze_reports_the_motion_form() {
    let dir = tempfile::tempdir().unwrap();
    let (_, gt) = layout(dir.path(), "translation");
    let text = ok(&pursuit(&["flow", "analyze", s(&gt.join("flow10.flo"))]));
    assert!(text.contains("dominant motion  translation"), "{text}");
    let (_, gt) = layout(dir.path(), "zoom");
    let json = ok(&pursuit(&[
        "flow",
        "analyze",
        s(&gt.join("flow10.flo")),
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(json.trim()).unwrap();
    assert_eq!(v["class"], "expansion");
    // zoom about (0.6 w, 0.4 h) = pixel (57.1, 28.3) at 96x72
    let (x, y) = (
        v["foe"]["x"].as_f64().unwrap(),
        v["foe"]["y"].as_f64().unwrap(),
    );
    assert!((x - 57.1).abs() < 2.0 && (y - 28.3).abs() < 2.0, "{v}");
}

#[test]
fn bad_input_is_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let (data, _) = layout(dir.path(), "translation");
    let small = dir.path().join("small.png");
    // a frame of another size: the synthetic 48x36 layout
    let out2 = dir.path().join("s2");
    ok(&pursuit(&[
        "synth",
        "--preset",
        "translation",
        "--layout",
        "middlebury",
        "--out",
        s(&out2),
        "--frames",
        "2",
        "--size",
        "48x36",
    ]));
    let d2 = std::fs::read_dir(out2.join("other-data"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    std::fs::copy(d2.join("frame10.png"), &small).unwrap();
    let flo = dir.path().join("x.flo");
    let out = pursuit(&[
        "flow",
        s(&data.join("frame10.png")),
        s(&small),
        "--method",
        "horn-schunck",
        "--out",
        s(&flo),
    ]);
    assert_one_line_error(&out, "frame sizes differ");
    assert!(!flo.exists(), "no output on error");
    let bad = dir.path().join("bad.flo");
    std::fs::write(&bad, b"PIEH\x01\x00").unwrap();
    let out = pursuit(&["flow", "analyze", s(&bad)]);
    assert_one_line_error(&out, "bad.flo");
    let out = pursuit(&[
        "flow",
        s(&dir.path().join("missing.png")),
        s(&small),
        "--out",
        s(&flo),
    ]);
    assert_one_line_error(&out, "missing.png");
}
