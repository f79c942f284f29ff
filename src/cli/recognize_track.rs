//! `pursuit recognize-track`: the thesis framework over a frame sequence,
//! one object-id PNG per frame; `pursuit recognize-track train`: the
//! feature study and a model file.

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use imaging::Image;
use recognize_track::{RecognizeTrack, SpotRecogniser, StaticRecogniser, Variant};
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::progress;

/// Options of `pursuit recognize-track`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct RecognizeTrackArgs {
    #[command(subcommand)]
    sub: Option<Sub>,
    /// Frame sequence: a folder of images, a printf pattern, a `.y4m` or a video.
    #[arg(long, value_name = "SEQ", required = true)]
    input: Option<PathBuf>,
    /// Initial object-id mask of the first frame: a gray or DAVIS palette PNG
    /// (pixel = id, 0 = background), or a folder of per-object folders
    /// (`001/`, `002/`, ...) holding a binary mask named like the first frame.
    #[arg(long, value_name = "MASKS.png", conflicts_with = "auto")]
    init: Option<PathBuf>,
    /// Initialise from static recognition (needs --model); objects enter when recognised.
    #[arg(long, requires = "model")]
    auto: bool,
    /// Trained spot model (from `train` or --save-model); default: train on the first frame and --init.
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// Write the model trained on the first frame here.
    #[arg(long, value_name = "FILE")]
    save_model: Option<PathBuf>,
    /// Configuration: thesis, box-seed, possibility, presence, similarity, affine, kalman, gabor, best.
    #[arg(long, default_value = "best")]
    variant: String,
    /// Output folder: one id PNG per frame, named like the input frame.
    #[arg(long, value_name = "DIR", required = true)]
    out: Option<PathBuf>,
    /// Write DAVIS palette PNGs instead of gray id PNGs.
    #[arg(long)]
    palette: bool,
    /// Also write the figure-18 colouring per frame here (PNG named like
    /// the input frame, with a legend) and all frames as `recognize-track.gif`.
    #[arg(long, value_name = "DIR")]
    viz: Option<PathBuf>,
    /// Seed of the training.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

#[derive(Debug, Subcommand)]
enum Sub {
    /// Feature study (repeated 80/10/10 partitions, Tables 3 and 4) and a model file.
    #[command(
        after_help = "Example:\n  pursuit recognize-track train --input seq/JPEGImages --masks seq/ids --every 5 --model seq.model"
    )]
    Train(TrainArgs),
}

/// Options of `pursuit recognize-track train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Frame sequence.
    #[arg(long, value_name = "SEQ")]
    input: PathBuf,
    /// Folder of id masks named like the frames (gray or palette PNGs).
    #[arg(long, value_name = "DIR")]
    masks: PathBuf,
    /// Use every K-th frame that has a mask.
    #[arg(long, default_value_t = 1)]
    every: usize,
    /// Repeated partitions per feature subset.
    #[arg(long, default_value_t = 5)]
    repeats: usize,
    /// Hidden units (thesis: 180).
    #[arg(long, default_value_t = 180)]
    hidden: usize,
    /// Features of the written model.
    #[arg(long, default_value = "size+mean+variance")]
    features: String,
    /// Write the model trained on all labelled frames here.
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

pub fn help() -> &'static str {
    "Writes one object-id PNG per frame (named like the input frame). Variants: thesis (the thesis's own: \
eq 7 alpha 0.5, predictive eps 1, delta 0.25, theta 0.4), box-seed, possibility, presence, similarity, \
affine, kalman, gabor, best (dense-flow motion + presence control).\n\nExamples:\n  \
pursuit recognize-track --input vos/blackswan/JPEGImages/480p --init vos/blackswan/Annotations/480p/00000.png --out /tmp/bs\n  \
pursuit eval objects --result /tmp/bs --gt vos/blackswan/Annotations/480p\n  \
pursuit recognize-track --input seq --auto --model seq.model --out /tmp/auto --viz /tmp/fig18\n  \
pursuit recognize-track train --input seq/JPEGImages --masks seq/ids --model seq.model"
}

/// Reads an initial mask: a file, or a folder of per-object folders.
pub fn read_init(init: &Path, first_stem: &str) -> Result<Image<u16>> {
    if init.is_dir() {
        let objs =
            formats::object_folders(init).with_context(|| format!("listing {}", init.display()))?;
        if objs.is_empty() {
            bail!("{} has no object folders (001/, 002/, ...)", init.display());
        }
        let list: Vec<(u16, PathBuf)> = objs
            .into_iter()
            .map(|(id, d)| (id, d.join(format!("{first_stem}.png"))))
            .collect();
        Ok(formats::merge_binary_masks(&list)?)
    } else {
        formats::read_object_ids(init).with_context(|| format!("reading {}", init.display()))
    }
}

fn ids_of(mask: &Image<u16>) -> Vec<u16> {
    let mut seen = vec![false; 65536];
    for &v in mask.as_slice() {
        seen[v as usize] = true;
    }
    (1..65536).filter(|&i| seen[i]).map(|i| i as u16).collect()
}

pub fn run(a: RecognizeTrackArgs) -> Result<()> {
    if let Some(Sub::Train(t)) = a.sub {
        return train(t);
    }
    let input = a.input.expect("clap requires --input");
    let out = a.out.expect("clap requires --out");
    let variant = Variant::from_name(&a.variant)?;
    if a.init.is_none() && !a.auto {
        bail!("give --init MASKS.png or --auto (with --model)");
    }
    let mut src =
        formats::open_sequence(&input).with_context(|| format!("opening {}", input.display()))?;
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let (w, h) = src.dims();
    let mut viz = match &a.viz {
        Some(d) => Some(super::viz::VizOut::create(d, "recognize-track", w, h)?),
        None => None,
    };
    let mut frame = Image::new(w, h)?;
    let Some(meta) = src
        .next_into(&mut frame)
        .with_context(|| format!("reading {}", input.display()))?
    else {
        bail!("{} has no frames", input.display());
    };
    let stem = |name: &str| {
        Path::new(name)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| name.to_string())
    };
    let loaded: Option<SpotRecogniser> = match &a.model {
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            Some(
                SpotRecogniser::from_text(&text)
                    .with_context(|| format!("model {}", p.display()))?,
            )
        }
        None => None,
    };
    let mut rt: RecognizeTrack = if a.auto {
        let rec = loaded.expect("clap: --auto requires --model");
        let ids: Vec<u16> = (1..rec.classes() as u16).collect();
        let mut rt = variant.build_with(Box::new(rec), &ids)?;
        rt.init_auto(frame.as_ref(), 100)
            .context("automatic initialisation")?;
        rt
    } else {
        let init = read_init(a.init.as_ref().expect("checked"), &stem(&meta.name))?;
        if init.dims() != (w, h) {
            bail!(
                "initial mask is {}x{} but the frames are {w}x{h}",
                init.width(),
                init.height()
            );
        }
        let ids = ids_of(&init);
        if ids.is_empty() {
            bail!("the initial mask holds no object (every pixel is 0)");
        }
        let mut rt = match loaded {
            Some(rec) => variant.build_with(Box::new(rec), &ids)?,
            None => {
                let t = Instant::now();
                let rt = variant
                    .build(&[(frame.as_ref(), init.as_ref())], &ids, a.seed)
                    .context("training on the first frame")?;
                eprintln!(
                    "trained on the first frame in {:.1} s",
                    t.elapsed().as_secs_f64()
                );
                rt
            }
        };
        if let Some(p) = &a.save_model {
            let tp = variant.train_params(a.seed);
            let (rec, _) = SpotRecogniser::train(
                &[(frame.as_ref(), init.as_ref())],
                &ids,
                variant.spot_params(),
                &tp,
            )?;
            formats::write_atomic_io(p, |w| {
                std::io::Write::write_all(w, rec.to_text().as_bytes())
            })?;
        }
        rt.init(frame.as_ref(), init.as_ref())?;
        rt
    };
    let write = |name: &str, ids: &Image<u16>| -> Result<()> {
        let p = out.join(format!("{}.png", stem(name)));
        if a.palette {
            formats::write_palette_ids(&p, ids.as_ref())?;
        } else {
            formats::write_object_ids(&p, ids.as_ref())?;
        }
        Ok(())
    };
    write(&meta.name, rt.ids_image())?;
    let mut viz_img = Image::new(w, h)?;
    let pb = progress::bar(src.len_hint().map(|n| n as u64), "recognize-track");
    let mut frames = 1usize;
    let t = Instant::now();
    while let Some(meta) = src
        .next_into(&mut frame)
        .with_context(|| format!("reading {}", input.display()))?
    {
        rt.step(frame.as_ref())
            .with_context(|| format!("frame {}", meta.name))?;
        write(&meta.name, rt.ids_image())?;
        if let Some(v) = viz.as_mut() {
            recognize_track::viz::figure18_into(frame.as_ref(), rt.labels(), &mut viz_img)?;
            let c = recognize_track::viz::COLOURS;
            super::viz::legend(
                viz_img.as_mut(),
                &format!("recognize-track {}  {}", variant.name(), meta.name),
                &[
                    ("certain inside", c[1]),
                    ("uncertain accepted", c[2]),
                    ("uncertain rejected", c[3]),
                    ("outside, probable", c[4]),
                ],
            );
            v.frame_named(&stem(&meta.name), &viz_img)?;
        }
        frames += 1;
        pb.inc(1);
    }
    pb.finish_and_clear();
    if let Some(v) = viz {
        v.finish()?;
    }
    let tm = rt.times();
    let secs = t.elapsed().as_secs_f64();
    println!(
        "wrote {frames} id masks ({} objects, variant {}) to {}; {:.1} fps (static {:.0} ms, dynamic {:.1} ms, flow {:.0} ms, decision {:.1} ms, presence {:.1} ms per frame)",
        rt.ids().len(),
        variant.name(),
        out.display(),
        (frames - 1) as f64 / secs.max(1e-9),
        ms(tm.static_recognition, tm.frames),
        ms(tm.dynamic_recognition, tm.frames),
        ms(tm.flow, tm.frames),
        ms(tm.decision, tm.frames),
        ms(tm.presence, tm.frames),
    );
    Ok(())
}

fn ms(d: std::time::Duration, n: usize) -> f64 {
    1e3 * d.as_secs_f64() / n.max(1) as f64
}

fn train(a: TrainArgs) -> Result<()> {
    use recognize_track::mlp::TrainParams;
    use recognize_track::study::{feature_study, table3_sets};
    use recognize_track::{FeatureSet, SpotParams, SpotSamples};
    let mut src = formats::open_sequence(&a.input)
        .with_context(|| format!("opening {}", a.input.display()))?;
    let (w, h) = src.dims();
    let mut frame = Image::new(w, h)?;
    let mut labelled: Vec<(Image<[u8; 3]>, Image<u16>)> = Vec::new();
    let mut k = 0usize;
    while let Some(meta) = src.next_into(&mut frame)? {
        let stem = Path::new(&meta.name)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mp = a.masks.join(format!("{stem}.png"));
        if mp.exists() {
            if k.is_multiple_of(a.every.max(1)) {
                let m = formats::read_object_ids(&mp)?;
                if m.dims() != (w, h) {
                    bail!(
                        "{} is {}x{}, the frames are {w}x{h}",
                        mp.display(),
                        m.width(),
                        m.height()
                    );
                }
                labelled.push((frame.clone(), m));
            }
            k += 1;
        }
    }
    if labelled.is_empty() {
        bail!(
            "no frame of {} has a mask in {}",
            a.input.display(),
            a.masks.display()
        );
    }
    let mut ids: Vec<u16> = labelled.iter().flat_map(|(_, m)| ids_of(m)).collect();
    ids.sort_unstable();
    ids.dedup();
    if ids.is_empty() {
        bail!("the masks hold no object: a training set needs at least two classes");
    }
    let sp = SpotParams::default();
    let mut samples = SpotSamples::default();
    for (f, m) in &labelled {
        samples.extend(SpotRecogniser::samples(f.as_ref(), m.as_ref(), &ids, &sp)?);
    }
    let samples = SpotRecogniser::filter_small(&samples, sp.min_train_size, ids.len() + 1);
    println!(
        "{} labelled frames, {} objects, {} spots",
        labelled.len(),
        ids.len(),
        samples.labels.len()
    );
    let tp = TrainParams {
        hidden: a.hidden,
        seed: a.seed,
        ..TrainParams::default()
    };
    let rows = feature_study(&samples, &table3_sets(), a.repeats, &tp, ids.len() + 1)?;
    println!("| features | train | validation | test |\n|---|---|---|---|");
    for r in &rows {
        println!(
            "| {} | {:.3} | {:.3} | {:.3} |",
            r.features.name(),
            r.train,
            r.validation,
            r.test
        );
    }
    let features = FeatureSet::parse(&a.features)?;
    let params = SpotParams { features, ..sp };
    let pairs: Vec<_> = labelled
        .iter()
        .map(|(f, m)| (f.as_ref(), m.as_ref()))
        .collect();
    let (mut rec, rep) = SpotRecogniser::train(&pairs, &ids, params, &tp)?;
    let mut g = recognize_track::ReclassGain::default();
    for (f, m) in &pairs {
        let r = rec.reclassification_gain(*f, *m, &ids, params.reclassify.unwrap_or((2.5, 8.0)))?;
        g.spots += r.spots;
        g.errors += r.errors;
        g.fixed += r.fixed;
        g.broken += r.broken;
    }
    println!(
        "model {}: train accuracy {:.3}, validation {:.3}; eq 28 on the labelled frames: {} spots, {} errors, {} fixed ({:.1} %), {} broken ({:.2} % of correct)",
        features.name(),
        rep.train_accuracy,
        rep.validation_accuracy,
        g.spots,
        g.errors,
        g.fixed,
        100.0 * g.fixed as f64 / g.errors.max(1) as f64,
        g.broken,
        100.0 * g.broken as f64 / (g.spots - g.errors).max(1) as f64
    );
    if let Some(p) = &a.model {
        formats::write_atomic_io(p, |w| {
            std::io::Write::write_all(w, rec.to_text().as_bytes())
        })?;
        println!("wrote {}", p.display());
    }
    Ok(())
}

/// Ground-truth frames of an object-mask folder: `(stem, id image)` in
/// name order. The folder holds id PNGs (gray or palette), or per-object
/// folders `001/`, `002/` of binary masks (merged by name).
pub fn read_gt_folder(gt: &Path) -> Result<Vec<(String, Image<u16>)>> {
    let objs = formats::object_folders(gt).with_context(|| format!("listing {}", gt.display()))?;
    let pngs = |d: &Path| -> Result<Vec<PathBuf>> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(d)
            .with_context(|| format!("listing {}", d.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")))
            .collect();
        v.sort();
        Ok(v)
    };
    let stem = |p: &Path| {
        p.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    let mut out = Vec::new();
    if objs.is_empty() {
        for p in pngs(gt)? {
            out.push((
                stem(&p),
                formats::read_object_ids(&p).with_context(|| format!("reading {}", p.display()))?,
            ));
        }
    } else {
        for p in pngs(&objs[0].1)? {
            let name = p.file_name().expect("file").to_owned();
            let list: Vec<(u16, PathBuf)> =
                objs.iter().map(|(id, d)| (*id, d.join(&name))).collect();
            out.push((stem(&p), formats::merge_binary_masks(&list)?));
        }
    }
    if out.is_empty() {
        bail!("{} holds no ground-truth PNG", gt.display());
    }
    Ok(out)
}

/// `pursuit eval objects`: per object J, precision, recall, boundary F
/// (means over the scored frames), and their means over objects.
pub fn eval_objects(result: &Path, gt: &Path, json: bool, all_frames: bool) -> Result<()> {
    use recognize_track::metrics::{ObjectScore, mean, score_object};
    let truth = read_gt_folder(gt)?;
    let mut ids: Vec<u16> = truth.iter().flat_map(|(_, m)| ids_of(m)).collect();
    ids.sort_unstable();
    ids.dedup();
    let n = truth.len();
    let range = if all_frames || n < 3 { 0..n } else { 1..n - 1 };
    let mut per: Vec<Vec<ObjectScore>> = vec![Vec::new(); ids.len()];
    for (name, g) in &truth[range.clone()] {
        let p = result.join(format!("{name}.png"));
        let r = formats::read_object_ids(&p)
            .with_context(|| format!("reading result {}", p.display()))?;
        if r.dims() != g.dims() {
            bail!(
                "{} is {}x{} but its ground truth is {}x{}",
                p.display(),
                r.width(),
                r.height(),
                g.width(),
                g.height()
            );
        }
        for (k, &id) in ids.iter().enumerate() {
            per[k].push(score_object(r.as_ref(), g.as_ref(), id));
        }
    }
    let objs: Vec<ObjectScore> = per.iter().map(|v| mean(v)).collect();
    let m = mean(&objs);
    if json {
        let o: Vec<_> = ids
            .iter()
            .zip(&objs)
            .map(|(id, s)| serde_json::json!({"id": id, "j": s.j, "precision": s.precision, "recall": s.recall, "f": s.boundary_f}))
            .collect();
        println!(
            "{}",
            serde_json::json!({"frames": range.len(), "objects": o, "mean": {"j": m.j, "precision": m.precision, "recall": m.recall, "f": m.boundary_f}})
        );
    } else {
        println!("| object | J | precision | recall | boundary F |\n|---|---|---|---|---|");
        for (id, s) in ids.iter().zip(&objs) {
            println!(
                "| {id} | {:.4} | {:.4} | {:.4} | {:.4} |",
                s.j, s.precision, s.recall, s.boundary_f
            );
        }
        println!(
            "| mean | {:.4} | {:.4} | {:.4} | {:.4} |",
            m.j, m.precision, m.recall, m.boundary_f
        );
        println!(
            "({} frames scored{})",
            range.len(),
            if all_frames {
                ""
            } else {
                ": the first and last skipped, as DAVIS"
            }
        );
    }
    Ok(())
}
