//! `pursuit synth` end to end: the built binary lists presets, writes a
//! sequence, and rejects bad input with one readable line.

mod common;
use common::*;

#[test]
fn list_prints_every_preset() {
    let out = pursuit(&["synth", "--list"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let presets = synth::presets();
    assert_eq!(lines.len(), presets.len());
    for (line, p) in lines.iter().zip(presets) {
        assert!(line.starts_with(p.name), "{line}");
        assert!(line.contains(p.description), "{line}");
    }
}

#[test]
fn writes_a_small_sequence() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let r = pursuit(&[
        "synth",
        "--preset",
        "battery-2",
        "--out",
        out,
        "--frames",
        "4",
        "--size",
        "40x30",
        "--seed",
        "3",
        "--noise",
        "1.5",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let stdout = String::from_utf8(r.stdout).unwrap();
    assert!(stdout.starts_with("wrote 4 frames"), "{stdout}");
    let flo = formats::read_flo(
        dir.path()
            .join("middlebury/other-gt-flow/battery-2/flow10.flo"),
    )
    .unwrap();
    assert_eq!(flo.dims(), (40, 30));
    let gt = formats::read_mot(dir.path().join("mot/battery-2/gt/gt.txt")).unwrap();
    assert!(!gt.is_empty());
    let boxes = formats::read_otb(dir.path().join("otb/battery-2/groundtruth_rect.txt")).unwrap();
    assert_eq!(boxes.len(), 4);
    assert!(
        dir.path()
            .join("cdnet/synthetic/battery-2/temporalROI.txt")
            .exists()
    );
    assert!(
        dir.path()
            .join("masks/battery-2/Annotations/00003.png")
            .exists()
    );

    // A single layout goes straight into --out.
    let one = tempfile::tempdir().unwrap();
    let r = pursuit(&[
        "synth",
        "--preset",
        "translation",
        "--layout",
        "middlebury",
        "--frames",
        "2",
        "--size",
        "16x12",
        "--out",
        one.path().to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(
        one.path()
            .join("other-data/translation/frame10.png")
            .exists()
    );
}

fn one_line_error(args: &[&str]) -> String {
    let r = pursuit(args);
    assert!(!r.status.success());
    let err = String::from_utf8(r.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    err
}

#[test]
fn unknown_preset_names_the_valid_ones() {
    let dir = tempfile::tempdir().unwrap();
    let err = one_line_error(&[
        "synth",
        "--preset",
        "nope",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(err.contains("nope"), "{err}");
    for p in synth::presets() {
        assert!(err.contains(p.name), "{err}");
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn bad_size_and_layout_are_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let err = one_line_error(&[
        "synth",
        "--preset",
        "battery-1a",
        "--out",
        out,
        "--size",
        "40by30",
    ]);
    assert!(err.contains("--size") && err.contains("40by30"), "{err}");
    let err = one_line_error(&[
        "synth",
        "--preset",
        "battery-1a",
        "--out",
        out,
        "--size",
        "0x30",
    ]);
    assert!(err.contains("--size"), "{err}");
    let err = one_line_error(&[
        "synth",
        "--preset",
        "battery-1a",
        "--out",
        out,
        "--layout",
        "kitti",
    ]);
    assert!(err.contains("kitti") && err.contains("cdnet"), "{err}");
}

#[test]
fn help_has_an_example() {
    let r = pursuit(&["synth", "--help"]);
    assert!(r.status.success());
    let text = String::from_utf8(r.stdout).unwrap();
    assert!(text.contains("pursuit synth --preset"), "{text}");
}

/// `pursuit synth --list` is a public interface (scripts read it): its
/// exact text is pinned by a reviewed snapshot.
#[test]
fn list_output_is_stable() {
    let out = pursuit(&["synth", "--list"]);
    assert!(out.status.success());
    insta::assert_snapshot!("synth_list", String::from_utf8(out.stdout).unwrap());
}
