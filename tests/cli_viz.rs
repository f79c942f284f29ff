//! `--viz DIR` of every sequence command: one annotated PNG per output
//! frame, named like it, and one animated GIF holding the same frames;
//! no GIF when the command fails.

mod common;
use common::*;

use std::path::{Path, PathBuf};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A small synthetic scene in every layout; returns its root.
fn scene(dir: &Path) -> PathBuf {
    let out = dir.join("synth");
    ok(&pursuit(&[
        "synth",
        "--preset",
        "battery-2",
        "--out",
        s(&out),
        "--frames",
        "10",
        "--size",
        "160x120",
        "--seed",
        "2",
        "--png",
        "--no-sync",
    ]));
    out
}

fn pngs(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "png"))
        .collect();
    v.sort();
    v
}

/// The frames of a GIF as RGBA.
fn gif_frames(path: &Path) -> (usize, usize, Vec<Vec<u8>>) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let (w, h) = (dec.width() as usize, dec.height() as usize);
    let mut frames = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        assert_eq!(
            (f.width as usize, f.height as usize),
            (w, h),
            "partial frame"
        );
        frames.push(f.buffer.to_vec());
    }
    (w, h, frames)
}

/// Checks `viz` holds `n` PNGs of `w x h` and `<command>.gif` with the same
/// `n` frames (equal up to the GIF's 256-colour quantisation), and that the
/// PNGs are annotated: they differ from the plain frames in `plain` (the
/// input frame of the same name; for flow the panel is twice as wide and
/// its left half is the first frame of the pair).
fn check(viz: &Path, command: &str, n: usize, w: usize, h: usize, plain: &Path, ext: &str) {
    let files = pngs(viz);
    assert_eq!(files.len(), n, "{command}: PNGs {files:?}");
    let (gw, gh, frames) = gif_frames(&viz.join(format!("{command}.gif")));
    assert_eq!((gw, gh), (w, h), "{command}: GIF size");
    assert_eq!(frames.len(), n, "{command}: GIF frames");
    for (p, g) in files.iter().zip(&frames) {
        let img = formats::load_rgb(p).unwrap();
        assert_eq!(img.dims(), (w, h), "{command}: {}", p.display());
        let rgb: Vec<u8> = img.as_slice().iter().flatten().copied().collect();
        let rgba: Vec<u8> = g.chunks(4).flat_map(|c| [c[0], c[1], c[2]]).collect();
        let mad = rgb
            .iter()
            .zip(&rgba)
            .map(|(a, b)| (*a as f64 - *b as f64).abs())
            .sum::<f64>()
            / rgb.len() as f64;
        assert!(mad < 12.0, "{command}: GIF frame off its PNG by {mad:.1}");
        // Annotated: many pixels differ from the input frame.
        let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
        let src = std::fs::read_dir(plain)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|q| {
                q.extension().is_some_and(|x| x == ext)
                    && q.file_stem()
                        .unwrap()
                        .to_string_lossy()
                        .trim_start_matches(|c: char| !c.is_ascii_digit())
                        .parse::<u64>()
                        .ok()
                        == stem
                            .trim_start_matches(|c: char| !c.is_ascii_digit())
                            .parse::<u64>()
                            .ok()
            })
            .unwrap_or_else(|| panic!("{command}: no input frame for {stem}"));
        let orig = formats::load_rgb(&src).unwrap();
        let (ow, _) = orig.dims();
        let mut changed = 0usize;
        for y in 0..h {
            for (a, b) in img.as_ref().row(y)[..ow].iter().zip(orig.as_ref().row(y)) {
                if a.iter().zip(b).any(|(x, y)| x.abs_diff(*y) > 30) {
                    changed += 1;
                }
            }
        }
        assert!(
            changed > 300,
            "{command}: only {changed} pixels annotated in {stem}"
        );
    }
}

#[test]
fn every_sequence_command_writes_annotated_pngs_and_a_gif() {
    let dir = tempfile::tempdir().unwrap();
    let root = scene(dir.path());
    let img1 = root.join("mot/battery-2/img1");
    let v = |name: &str| dir.path().join("viz").join(name);
    let o = |name: &str| dir.path().join("out").join(name);

    ok(&pursuit(&[
        "detect",
        "--input",
        s(&img1),
        "--out",
        s(&o("d")),
        "--viz",
        s(&v("detect")),
        "--quiet",
    ]));
    check(&v("detect"), "detect", 10, 160, 120, &img1, "png");

    ok(&pursuit(&[
        "flow",
        "--input",
        s(&img1),
        "--method",
        "farneback",
        "--out",
        s(&o("f")),
        "--viz",
        s(&v("flow")),
        "--quiet",
    ]));
    check(&v("flow"), "flow", 9, 320, 120, &img1, "png");

    ok(&pursuit(&[
        "points",
        "--input",
        s(&img1),
        "--out",
        s(&o("p.csv")),
        "--viz",
        s(&v("points")),
        "--quiet",
    ]));
    check(&v("points"), "points", 10, 160, 120, &img1, "png");

    let otb = root.join("otb/battery-2");
    let init = std::fs::read_to_string(otb.join("groundtruth_rect.txt")).unwrap();
    let init = init.lines().next().unwrap().replace(['\t', ' '], ",");
    ok(&pursuit(&[
        "track",
        "--input",
        s(&otb.join("img")),
        "--init",
        &init,
        "--tracker",
        "kcf",
        "--out",
        s(&o("t.txt")),
        "--viz",
        s(&v("track")),
        "--quiet",
    ]));
    check(&v("track"), "track", 10, 160, 120, &otb.join("img"), "png");

    ok(&pursuit(&[
        "mot",
        "--input",
        s(&root.join("mot/battery-2")),
        "--out",
        s(&o("m.txt")),
        "--viz",
        s(&v("mot")),
        "--quiet",
    ]));
    check(&v("mot"), "mot", 10, 160, 120, &img1, "png");
}

#[test]
fn a_failed_command_leaves_no_gif() {
    let dir = tempfile::tempdir().unwrap();
    let root = scene(dir.path());
    let viz = dir.path().join("viz");
    // A box outside the frame fails at the first frame, after --viz started.
    let out = pursuit(&[
        "track",
        "--input",
        s(&root.join("otb/battery-2/img")),
        "--init",
        "5000,5000,10,10",
        "--tracker",
        "kcf",
        "--out",
        s(&dir.path().join("t.txt")),
        "--viz",
        s(&viz),
    ]);
    assert!(!out.status.success());
    assert!(!viz.join("track.gif").exists());
    assert!(!dir.path().join("t.txt").exists());
}
