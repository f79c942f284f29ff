//! Dense optical flow on every benchmark pair with ground truth under the
//! data folder: the five Middlebury "other" pairs (frame10 -> frame11), the
//! MPI-Sintel clean `alley_1` pair (frame_0002 -> frame_0003, pixels marked
//! invalid excluded) and the KITTI 2012 pair 000045 (sparse non-occluded
//! ground truth). Frames are converted to gray (as the OpenCV rows of
//! `cargo xtask compare` are); every method of `flow::dense::registry`
//! runs with its defaults in a one-thread pool, and each row reports EPE,
//! AAE (Middlebury rules, `flow::metrics`) and the time in milliseconds.
//! OpenCV's rows come from `cargo xtask compare --flow`.

use super::Row;
use anyhow::{Context, Result};
use flow::dense::registry;
use flow::metrics::FlowScore;
use imaging::{FlowField, GrayImage};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One benchmark pair: frames, truth and an optional validity mask.
pub struct FlowPair {
    /// `middlebury/RubberWhale`, `sintel/alley_1`, `kitti2012/000045`.
    pub name: String,
    /// First frame.
    pub a: PathBuf,
    /// Second frame.
    pub b: PathBuf,
    /// Ground truth (`.flo`, or a KITTI flow PNG).
    pub gt: PathBuf,
    /// 255 = excluded (Sintel's `invalid` mask).
    pub invalid: Option<PathBuf>,
}

/// The pairs present under `data`, in a fixed order.
pub fn pairs(data: &Path) -> Vec<FlowPair> {
    let mut out = Vec::new();
    let mb = data.join("middlebury");
    for s in ["Dimetrodon", "Grove2", "RubberWhale", "Urban2", "Venus"] {
        let dir = mb.join("other-data").join(s);
        let gt = mb.join("other-gt-flow").join(s).join("flow10.flo");
        if gt.is_file() {
            out.push(FlowPair {
                name: format!("middlebury/{s}"),
                a: dir.join("frame10.png"),
                b: dir.join("frame11.png"),
                gt,
                invalid: None,
            });
        }
    }
    let si = data.join("sintel").join("training");
    let gt = si.join("flow/alley_1/frame_0002.flo");
    if gt.is_file() {
        out.push(FlowPair {
            name: "sintel/alley_1".into(),
            a: si.join("clean/alley_1/frame_0002.png"),
            b: si.join("clean/alley_1/frame_0003.png"),
            gt,
            invalid: Some(si.join("invalid/alley_1/frame_0002.png")),
        });
    }
    let ki = data.join("kitti2012").join("training");
    let gt = ki.join("flow_noc/000045_10.png");
    if gt.is_file() {
        out.push(FlowPair {
            name: "kitti2012/000045".into(),
            a: ki.join("image_0/000045_10.png"),
            b: ki.join("image_0/000045_11.png"),
            gt,
            invalid: None,
        });
    }
    out
}

/// Loaded pair: gray frames, truth, validity (255 = scored).
pub struct Loaded {
    /// First frame, gray.
    pub a: GrayImage,
    /// Second frame, gray.
    pub b: GrayImage,
    /// Ground truth.
    pub gt: FlowField,
    /// Scored pixels.
    pub valid: Option<GrayImage>,
}

/// Reads a pair.
pub fn load(p: &FlowPair) -> Result<Loaded> {
    let a = formats::load_gray(&p.a).with_context(|| format!("reading {}", p.a.display()))?;
    let b = formats::load_gray(&p.b).with_context(|| format!("reading {}", p.b.display()))?;
    let gt = if p.gt.extension().is_some_and(|e| e == "png") {
        formats::flo::read_kitti_flow(&p.gt)?
    } else {
        formats::flo::read_flo(&p.gt)?
    };
    let valid = match &p.invalid {
        Some(m) => Some(formats::load_gray(m)?.map(|v| if v > 127 { 0 } else { 255 })),
        None => None,
    };
    Ok(Loaded { a, b, gt, valid })
}

/// Scores `f` against the pair's truth.
pub fn score(l: &Loaded, f: &FlowField) -> Result<FlowScore> {
    Ok(FlowScore::compute(
        f.as_ref(),
        l.gt.as_ref(),
        l.valid.as_ref().map(|v| v.as_ref()),
    )?)
}

/// One evaluated setting: `(row name, method, settings)`.
pub type Variant = (String, &'static str, Vec<(String, String)>);

/// The dense settings evaluated and compared: every registered method at
/// its defaults (row `flow/NAME`), and each DIS preset
/// (`flow/dis-PRESET`): `(row name, method, settings)`.
pub fn variants() -> Vec<Variant> {
    let mut v: Vec<_> = registry::methods()
        .iter()
        .map(|m| (m.name.to_string(), m.name, Vec::new()))
        .collect();
    for p in flow::dense::DisPreset::ALL {
        v.push((
            format!("dis-{}", p.name()),
            "dis",
            vec![("preset".to_string(), p.name().to_string())],
        ));
    }
    v
}

/// Runs every registered method on every pair.
pub fn run(data: &Path) -> Result<Vec<Row>> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let mut rows = Vec::new();
    let mut means: Vec<(String, f64, f64, f64, usize)> = Vec::new();
    for p in pairs(data) {
        let l = load(&p)?;
        for (label, name, settings) in variants() {
            let mut method = registry::by_name(name, &settings)?;
            let mut out = FlowField::zeros_like(l.a.as_ref());
            // one timed run (a warm-up would double the eval's time; the
            // first call's buffer allocation is under 1 % of a run)
            let t = Instant::now();
            pool.install(|| method.compute_into(l.a.as_ref(), l.b.as_ref(), None, out.as_mut()))?;
            let ms = t.elapsed().as_secs_f64() * 1e3;
            let s = score(&l, &out)?;
            rows.push(Row::new(
                format!("flow/{label}"),
                &p.name,
                &[("epe", s.epe), ("aae", s.aae), ("ms_1t", ms)],
            ));
            if p.name.starts_with("middlebury/") {
                match means.iter_mut().find(|e| e.0 == label) {
                    Some(e) => {
                        e.1 += s.epe;
                        e.2 += s.aae;
                        e.3 += ms;
                        e.4 += 1;
                    }
                    None => means.push((label.clone(), s.epe, s.aae, ms, 1)),
                }
            }
        }
    }
    for (name, e, a, t, n) in means {
        let n = n as f64;
        rows.push(Row::new(
            format!("flow/{name}"),
            "middlebury/mean",
            &[("epe", e / n), ("aae", a / n), ("ms_1t", t / n)],
        ));
    }
    Ok(rows)
}
