//! Semi-supervised video object segmentation on the five shared VOS
//! sequences (`vos/`, DAVIS 2016 and DAVIS 2017-derived layouts): the
//! thesis framework (its own configuration and every variant of
//! `recognize_track::Variant`) beside three baselines computed here:
//! copying the first mask, propagating the previous mask by dense flow
//! (Farneback, our best dense method on these frames: DIS propagation
//! scored mean J 0.465 at the ultrafast preset, 0.400 fast, 0.447 medium
//! and 0.535 at the best variant's settings against Farneback's 0.535,
//! with libby 0.169 against 0.264), and a colour model
//! plus flow propagation (per-object RGB histograms of the first frame
//! re-deciding a band around the propagated boundary).
//!
//! Protocol: the first frame's masks are given; frames 1..T-2 are scored
//! (DAVIS); J and boundary F per object and frame, averaged over frames,
//! then objects. To fit CI's budget on 2 cores every method runs on the
//! frames downscaled by 2 (bilinear; 427x240 and 256x256), and its masks
//! are upscaled back (nearest) to be scored against the full-size ground
//! truth. Floors (`xtask/eval-floors.json`): the best variant's VOS J and
//! boundary F are held to their measured values minus 0.01 and its mean J
//! to the target 0.65, so CI fails when it stops meeting the
//! target; each of its per-sequence J floors lies above every baseline's J
//! on that sequence (copy, flow, colour + flow: deterministic, like best).
//! The best variant is given the full frames: it downscales them
//! itself, to the same size and in the same way
//! (`recognize_track::work`), so its scores are those of a user's run at
//! 854x480. The `synth/battery-*` rows run the thesis's battery (160x120,
//! 30 frames) for the thesis configuration and the best variant.

use super::Row;
use anyhow::{Context, Result};
use flow::dense::{DenseFlow, Farneback, FarnebackParams};
use imaging::color::rgb_to_gray;
use imaging::resize::resize_bilinear;
use imaging::{FlowVec, Image, RgbImage};
use recognize_track::Variant;
use recognize_track::metrics::{ObjectScore, mean, score_object};
use std::path::Path;

/// One VOS sequence in memory: frames and merged id masks.
struct Vos {
    name: String,
    frames: Vec<RgbImage>,
    gt: Vec<Image<u16>>,
    ids: Vec<u16>,
}

fn sorted_pngs_or_jpgs(d: &Path) -> Result<Vec<std::path::PathBuf>> {
    let mut v: Vec<_> = std::fs::read_dir(d)
        .with_context(|| format!("listing {}", d.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    v.sort();
    Ok(v)
}

fn load(data: &Path, name: &str) -> Result<Vos> {
    let root = data.join("vos").join(name);
    let (img_dir, ann) = if root.join("JPEGImages/480p").is_dir() {
        (root.join("JPEGImages/480p"), root.join("Annotations/480p"))
    } else {
        (root.join("JPEGImages"), root.join("Annotations"))
    };
    let objs = formats::object_folders(&ann)?;
    let mut frames = Vec::new();
    let mut gt = Vec::new();
    for f in sorted_pngs_or_jpgs(&img_dir)? {
        let stem = f.file_stem().unwrap().to_string_lossy().into_owned();
        frames.push(formats::load_rgb(&f)?);
        let m = if objs.is_empty() {
            formats::read_object_ids(ann.join(format!("{stem}.png")))?
        } else {
            let list: Vec<_> = objs
                .iter()
                .map(|(id, d)| (*id, d.join(format!("{stem}.png"))))
                .collect();
            formats::merge_binary_masks(&list)?
        };
        gt.push(m);
    }
    let mut ids: Vec<u16> = gt[0].as_slice().to_vec();
    ids.sort_unstable();
    ids.dedup();
    ids.retain(|&i| i != 0);
    Ok(Vos {
        name: format!("vos/{name}"),
        frames,
        gt,
        ids,
    })
}

fn down_rgb(f: &RgbImage) -> Result<RgbImage> {
    Ok(resize_bilinear(f.as_ref(), f.width() / 2, f.height() / 2)?)
}

fn down_ids(m: &Image<u16>) -> Result<Image<u16>> {
    let (w, h) = (m.width() / 2, m.height() / 2);
    Ok(Image::from_fn(w, h, |x, y| {
        m.get(
            (2 * x + 1).min(m.width() - 1),
            (2 * y + 1).min(m.height() - 1),
        )
    })?)
}

fn up_ids(m: &Image<u16>, w: usize, h: usize) -> Result<Image<u16>> {
    Ok(Image::from_fn(w, h, |x, y| {
        m.get(
            (x * m.width() / w).min(m.width() - 1),
            (y * m.height() / h).min(m.height() - 1),
        )
    })?)
}

/// Scores a full-size result list (frame 0 included) against the truth:
/// (mean J, mean boundary F, mean precision, mean recall) over objects.
fn score(seq: &Vos, res: &[Image<u16>]) -> ObjectScore {
    let n = seq.gt.len();
    let range = if n >= 3 { 1..n - 1 } else { 0..n };
    let per: Vec<ObjectScore> = seq
        .ids
        .iter()
        .map(|&id| {
            let v: Vec<ObjectScore> = range
                .clone()
                .map(|t| score_object(res[t].as_ref(), seq.gt[t].as_ref(), id))
                .collect();
            mean(&v)
        })
        .collect();
    mean(&per)
}

/// Backward flows (frame t to t-1) of the small frames, `None` at t = 0.
fn backward_flows(small: &[RgbImage]) -> Result<Vec<Option<Image<FlowVec>>>> {
    let mut fb = Farneback::new(FarnebackParams::default())?;
    let grays: Vec<Image<u8>> = small.iter().map(|f| rgb_to_gray(f.as_ref())).collect();
    let mut out = vec![None];
    for t in 1..small.len() {
        out.push(Some(fb.compute(grays[t].as_ref(), grays[t - 1].as_ref())?));
    }
    Ok(out)
}

fn warp(prev: &Image<u16>, f: &Image<FlowVec>) -> Image<u16> {
    let (w, h) = prev.dims();
    Image::from_fn(w, h, |x, y| {
        let [u, v] = f.get(x, y);
        let sx = (x as f32 + u).round();
        let sy = (y as f32 + v).round();
        if sx < 0.0 || sy < 0.0 || sx >= w as f32 || sy >= h as f32 {
            0
        } else {
            prev.get(sx as usize, sy as usize)
        }
    })
    .expect("non-empty")
}

/// Per-object RGB histograms (8 bins per channel) of frame 0, background last.
fn colour_model(f: &RgbImage, m: &Image<u16>, ids: &[u16]) -> Vec<Vec<f32>> {
    let k = ids.len() + 1;
    let mut h = vec![vec![1.0f32; 512]; k];
    for (p, &id) in f.as_slice().iter().zip(m.as_slice()) {
        let c = ids.iter().position(|&o| o == id).unwrap_or(ids.len());
        h[c][bin(*p)] += 1.0;
    }
    for v in &mut h {
        let s: f32 = v.iter().sum();
        v.iter_mut().for_each(|x| *x /= s);
    }
    h
}

fn bin(p: [u8; 3]) -> usize {
    ((p[0] as usize >> 5) << 6) | ((p[1] as usize >> 5) << 3) | (p[2] as usize >> 5)
}

/// Colour + flow: propagate by flow, then re-decide pixels within 4 px of
/// the propagated boundary by the colour likelihoods (each object against
/// the background).
fn colour_refine(f: &RgbImage, prop: &Image<u16>, ids: &[u16], model: &[Vec<f32>]) -> Image<u16> {
    let (w, h) = prop.dims();
    let r = 4i64;
    Image::from_fn(w, h, |x, y| {
        let here = prop.get(x, y);
        // Nearest differing label within the band: the candidates.
        let mut cand = here;
        'o: for dy in -r..=r {
            for dx in -r..=r {
                let (xx, yy) = (x as i64 + dx, y as i64 + dy);
                if xx >= 0 && yy >= 0 && (xx as usize) < w && (yy as usize) < h {
                    let v = prop.get(xx as usize, yy as usize);
                    if v != here {
                        cand = v;
                        break 'o;
                    }
                }
            }
        }
        if cand == here {
            return here;
        }
        let b = bin(f.get(x, y));
        let lik = |id: u16| {
            let c = ids.iter().position(|&o| o == id).unwrap_or(ids.len());
            model[c][b]
        };
        if lik(cand) > 1.5 * lik(here) {
            cand
        } else {
            here
        }
    })
    .expect("non-empty")
}

/// Runs the objects evaluation.
pub fn run(data: &Path) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    let names = [
        "blackswan",
        "car-shadow",
        "libby",
        "gold-fish",
        "kid-football",
    ];
    let methods = [
        "baseline/copy",
        "baseline/flow",
        "baseline/colour+flow",
        "thesis",
        "best",
    ];
    let mut sums = vec![(0.0, 0.0); methods.len()];
    for name in names {
        let seq = load(data, name).with_context(|| format!("loading vos/{name}"))?;
        let (fw, fh) = seq.frames[0].dims();
        let small: Vec<RgbImage> = seq.frames.iter().map(down_rgb).collect::<Result<_>>()?;
        let m0 = down_ids(&seq.gt[0])?;
        let flows = backward_flows(&small)?;
        let mut results: Vec<Vec<Image<u16>>> = Vec::new();
        // Copy.
        results.push(vec![m0.clone(); small.len()]);
        // Flow propagation.
        let mut prop = vec![m0.clone()];
        for f in flows.iter().skip(1) {
            let next = warp(prop.last().unwrap(), f.as_ref().unwrap());
            prop.push(next);
        }
        results.push(prop);
        // Colour + flow.
        let model = colour_model(&small[0], &m0, &seq.ids);
        let mut cf = vec![m0.clone()];
        for (t, f) in flows.iter().enumerate().skip(1) {
            let p = warp(cf.last().unwrap(), f.as_ref().unwrap());
            cf.push(colour_refine(&small[t], &p, &seq.ids, &model));
        }
        results.push(cf);
        // Ours: the thesis on the eval's small frames, best on the full
        // frames (it downscales to its own work resolution, the same
        // factor 2 here: `Variant::work_factor`).
        for (v, frames, first) in [
            (Variant::Thesis, &small, &m0),
            (Variant::Best, &seq.frames, &seq.gt[0]),
        ] {
            let mut rt = v.build(&[(frames[0].as_ref(), first.as_ref())], &seq.ids, 0)?;
            rt.init(frames[0].as_ref(), first.as_ref())?;
            let mut out = vec![rt.ids_image().clone()];
            for f in &frames[1..] {
                out.push(rt.step(f.as_ref())?.clone());
            }
            results.push(out);
        }
        for (k, (m, res)) in methods.iter().zip(&results).enumerate() {
            let full: Vec<Image<u16>> = res
                .iter()
                .map(|r| up_ids(r, fw, fh))
                .collect::<Result<_>>()?;
            let s = score(&seq, &full);
            sums[k].0 += s.j;
            sums[k].1 += s.boundary_f;
            rows.push(Row::new(
                format!("objects/{m}"),
                seq.name.clone(),
                &[
                    ("j", s.j),
                    ("f", s.boundary_f),
                    ("precision", s.precision),
                    ("recall", s.recall),
                ],
            ));
        }
    }
    for (m, (j, f)) in methods.iter().zip(sums) {
        rows.push(Row::new(
            format!("objects/{m}"),
            "vos/mean",
            &[("j", j / names.len() as f64), ("f", f / names.len() as f64)],
        ));
    }
    rows.extend(battery()?);
    Ok(rows)
}

/// The thesis's synthetic battery: mean J, precision, recall per case for
/// the thesis configuration and the best variant (each object initialised
/// on the first frame it is visible in).
fn battery() -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    for preset in [
        "battery-1a",
        "battery-1b",
        "battery-1c",
        "battery-2",
        "battery-3",
        "battery-5",
    ] {
        let p = synth::Preset::from_name(preset).expect("preset");
        let scene = p.scene(
            &synth::PresetOptions::new()
                .size(160, 120)
                .frames(30)
                .seed(1),
        )?;
        for v in [Variant::Thesis, Variant::Best] {
            let s = recognize_track_battery(&scene, v)?;
            rows.push(Row::new(
                format!("objects/{}", v.name()),
                format!("synth/{preset}"),
                &[("j", s.j), ("precision", s.precision), ("recall", s.recall)],
            ));
        }
    }
    Ok(rows)
}

/// Runs `v` on a synthetic scene: trained and initialised on the first
/// frame where a tracked object shows, scored on every later frame per object (objects out of view
/// score 1 when the result is empty too).
pub fn recognize_track_battery(scene: &synth::Scene, v: Variant) -> Result<ObjectScore> {
    let frames: Vec<synth::Frame> = (0..scene.frames())
        .map(|t| scene.render_frame(t))
        .collect::<std::result::Result<_, _>>()?;
    let ids_img: Vec<Image<u16>> = frames.iter().map(|f| f.ids.map(u16::from)).collect();
    // Tracked objects: non-pillar objects (pillars are scenery) showing at
    // least 150 px, from the first frame where one does (an object may
    // enter after frame 0), as the crate's battery test.
    let tracked = |t: usize| -> Vec<u16> {
        frames[t]
            .objects
            .iter()
            .filter(|o| o.class != synth::class::PILLAR && o.pixels >= 150)
            .map(|o| u16::from(o.id))
            .collect()
    };
    let start = (0..frames.len())
        .find(|&t| !tracked(t).is_empty())
        .context("no object shows in the scene")?;
    let ids = tracked(start);
    let m0 = ids_img[start].map(|v| if ids.contains(&v) { v } else { 0 });
    let mut rt = v.build(&[(frames[start].image.as_ref(), m0.as_ref())], &ids, 0)?;
    rt.init(frames[start].image.as_ref(), m0.as_ref())?;
    let mut per: Vec<Vec<ObjectScore>> = vec![Vec::new(); ids.len()];
    for (f, g) in frames.iter().zip(&ids_img).skip(start + 1) {
        let out = rt.step(f.image.as_ref())?;
        for (k, &id) in ids.iter().enumerate() {
            per[k].push(score_object(out.as_ref(), g.as_ref(), id));
        }
    }
    Ok(mean(&per.iter().map(|v| mean(v)).collect::<Vec<_>>()))
}
