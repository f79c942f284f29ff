//! `pursuit detect` and `pursuit eval masks` end to end: a synthetic CDnet
//! layout from `pursuit synth`, detection through the binary, scoring with
//! the CDnet rules, and one-line errors on bad input.

mod common;
use common::*;

use std::path::{Path, PathBuf};

/// Writes a small synthetic CDnet video and returns its folder.
fn cdnet(dir: &Path) -> PathBuf {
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
        "40",
        "--size",
        "96x72",
        "--seed",
        "3",
        "--noise",
        "2",
        "--png",
    ]));
    let video = out.join("synthetic/background");
    assert!(video.join("temporalROI.txt").exists());
    video
}

fn f_measure(json: &str) -> f64 {
    let v: serde_json::Value = serde_json::from_str(json.trim()).unwrap();
    v["f_measure"].as_f64().unwrap()
}

#[test]
fn detect_then_eval_scores_the_synthetic_scene() {
    let dir = tempfile::tempdir().unwrap();
    let video = cdnet(dir.path());
    let input = video.join("input");
    for (method, bound) in [("sample-consensus", 0.75), ("mog2", 0.75)] {
        let res = dir.path().join(method);
        let csv = dir.path().join(format!("{method}.csv"));
        ok(&pursuit(&[
            "detect",
            "--input",
            input.to_str().unwrap(),
            "--method",
            method,
            "--out",
            res.to_str().unwrap(),
            "--blobs",
            csv.to_str().unwrap(),
        ]));
        // Numbered like the input frames (in000001.png -> bin000001.png).
        assert!(res.join("bin000001.png").exists());
        assert!(res.join("bin000040.png").exists());
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("frame,blob,x,y,area,bx,by,bw,bh"));
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        assert!(!rows.is_empty());
        for r in &rows {
            assert_eq!(r.len(), 9);
            // The centroid lies inside the box; the area fits in it.
            let (x, y, area, bx, by, bw, bh) = (r[2], r[3], r[4], r[5], r[6], r[7], r[8]);
            assert!(x >= bx && x < bx + bw && y >= by && y < by + bh, "{r:?}");
            assert!(area <= bw * bh && area >= 15.0, "{r:?}");
        }
        let json = ok(&pursuit(&[
            "eval",
            "masks",
            "--result",
            res.to_str().unwrap(),
            "--gt",
            video.to_str().unwrap(),
            "--json",
        ]));
        let f = f_measure(&json);
        assert!(f > bound, "{method}: F {f}");
        // The text form carries the four measures.
        let line = ok(&pursuit(&[
            "eval",
            "masks",
            "--result",
            res.to_str().unwrap(),
            "--gt",
            video.to_str().unwrap(),
        ]));
        for k in ["Recall", "Precision", "F-measure", "PWC"] {
            assert!(line.contains(k), "{line}");
        }
    }
    // A missing frame inside the temporal ROI is named.
    let res = dir.path().join("mog2");
    std::fs::remove_file(res.join("bin000020.png")).unwrap();
    let out = pursuit(&[
        "eval",
        "masks",
        "--result",
        res.to_str().unwrap(),
        "--gt",
        video.to_str().unwrap(),
    ]);
    assert_one_line_error(&out, "bin000020.png");
}

#[test]
fn eval_counts_shadow_labels_as_background() {
    // One 3x1 frame: GT motion, static, shadow; result 255, 127, 127.
    let dir = tempfile::tempdir().unwrap();
    let gt = dir.path().join("video");
    std::fs::create_dir_all(gt.join("groundtruth")).unwrap();
    std::fs::write(gt.join("temporalROI.txt"), "1 1\n").unwrap();
    let save = |p: PathBuf, v: Vec<u8>| {
        image::GrayImage::from_raw(3, 1, v)
            .unwrap()
            .save(p)
            .unwrap()
    };
    save(gt.join("groundtruth/gt000001.png"), vec![255, 0, 50]);
    let res = dir.path().join("res");
    std::fs::create_dir_all(&res).unwrap();
    save(res.join("bin000001.png"), vec![255, 127, 127]);
    let json = ok(&pursuit(&[
        "eval",
        "masks",
        "--result",
        res.to_str().unwrap(),
        "--gt",
        gt.to_str().unwrap(),
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(json.trim()).unwrap();
    assert_eq!(
        (v["tp"].as_u64(), v["fp"].as_u64(), v["tn"].as_u64()),
        (Some(1), Some(0), Some(2))
    );
    assert_eq!(v["f_measure"].as_f64(), Some(1.0));
}

#[test]
fn help_lists_every_method() {
    let text = ok(&pursuit(&["detect", "--help"]));
    for m in detection::registry::methods() {
        assert!(text.contains(m.name), "{} missing", m.name);
    }
}

#[test]
fn bad_input_is_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert_one_line_error(
        &pursuit(&["detect", "--input", empty.to_str().unwrap(), "--out", o]),
        "empty",
    );
    // Frames that change size mid-sequence.
    let mixed = dir.path().join("mixed");
    std::fs::create_dir_all(&mixed).unwrap();
    image::GrayImage::new(8, 6)
        .save(mixed.join("in000001.png"))
        .unwrap();
    image::GrayImage::new(9, 6)
        .save(mixed.join("in000002.png"))
        .unwrap();
    let m = mixed.to_str().unwrap();
    let r = pursuit(&["detect", "--input", m, "--method", "mog2", "--out", o]);
    assert_one_line_error(&r, "started at (8, 6)");
    let video = mixed.to_str().unwrap();
    assert_one_line_error(
        &pursuit(&["detect", "--input", video, "--method", "mog3", "--out", o]),
        "mog2",
    );
    assert_one_line_error(
        &pursuit(&[
            "detect", "--input", video, "--method", "mog2", "--set", "K=3", "--out", o,
        ]),
        "n_mixtures",
    );
    assert_one_line_error(
        &pursuit(&[
            "detect",
            "--input",
            video,
            "--method",
            "mog2",
            "--set",
            "learning_rate=-0.1",
            "--out",
            o,
        ]),
        "learning_rate",
    );
    assert_one_line_error(
        &pursuit(&[
            "detect",
            "--input",
            video,
            "--method",
            "mog",
            "--set",
            "n_mixtures=0",
            "--out",
            o,
        ]),
        "n_mixtures",
    );
    assert_one_line_error(
        &pursuit(&["detect", "--input", video, "--post", "median=4", "--out", o]),
        "median",
    );
}
