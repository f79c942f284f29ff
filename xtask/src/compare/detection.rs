//! Motion detection, Pursuit vs OpenCV: CDnet accuracy and frames per second.
//!
//! Accuracy: every ChangeDetection.net video under `DATA/cdnet/*/*` (found,
//! not listed), all frames in order, scored with the CDnet rules
//! ([`detection::metrics::Confusion`]: frames inside `temporalROI.txt` that
//! have a ground-truth file, pixels inside `ROI.bmp`, a result pixel positive
//! iff 255, so shadows count as background), each method raw and followed by
//! a 5x5 median of the mask. OpenCV's rows (MOG2, KNN, bgsegm MOG, GSOC, CNT,
//! GMG) come from `xtask/scripts/opencv_detection.py accuracy`, run with one
//! thread because GSOC's output depends on the thread count.
//!
//! Decoding: our rows read the JPEGs with `formats` (the `image` crate),
//! as `cargo xtask eval` and any user does. cv2 decodes with libjpeg(-turbo),
//! whose IDCT and chroma upsampling differ by a grey level here and there. So
//! that the comparison is also made on identical pixels, the script dumps its
//! decoded frames and our methods run a second time on them: the column
//! `F cv2-dec` is our F on cv2's pixels, and its difference from `F` is the
//! decoder's effect.
//!
//! Speed: per-frame time (median over frames after a warm-up) of our
//! sample-consensus model (the default method, behind its stabiliser as
//! `pursuit detect` runs it; no post-processing), MOG2, running average, median background and frame
//! differencing (RGB to gray,
//! then two-frame difference, like the cv2 absdiff pipeline), against cv2's
//! MOG2, KNN and absdiff pipeline (`opencv_detection.py speed`), on the first
//! CDnet video at its resolution and at 640x480 (bilinear resize done
//! beforehand), one thread and all threads.
//!
//! Without cv2 our rows still print, with a note, and the run then fails
//! because the OpenCV rows are missing.

use crate::timing::with_threads;
use anyhow::{Context, Result, anyhow, bail, ensure};
use clap::Args;
use detection::metrics::Confusion;
use detection::postprocess::{PostParams, PostProcess};
use detection::{Detector, Pipeline, registry};
use formats::{CdnetVideo, FrameSource};
use imaging::{Border, Image, Rgb8};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Options of the detection part of `cargo xtask compare`.
#[derive(Debug, Clone, Args)]
pub struct DetectionArgs {
    /// Benchmark data folder (`cdnet/<category>/<video>`, the Middlebury frame of the corner check).
    #[arg(long, default_value = "../shared/datasets")]
    pub data: PathBuf,
    /// Run only the motion-detection comparison (skip the kernel table).
    #[arg(long, conflicts_with = "no_detection")]
    pub detection_only: bool,
    /// Skip the motion-detection comparison.
    #[arg(long)]
    pub no_detection: bool,
    /// Timed frames per detector and size (after the warm-up).
    #[arg(long, default_value_t = 100)]
    pub detection_frames: usize,
    /// Warm-up frames before timing.
    #[arg(long, default_value_t = 10)]
    pub detection_warmup: usize,
    /// Write the detection tables as JSON here too.
    #[arg(long)]
    pub detection_json: Option<PathBuf>,
}

/// One CDnet video, ready to score: its name (`category/video`), the
/// evaluated frame numbers, ground truths and the ROI cropped to the frames.
#[derive(Debug)]
pub struct Video {
    /// `category/video`, e.g. `baseline/highway`.
    pub name: String,
    /// The folder.
    pub dir: PathBuf,
    /// Frame size.
    pub dims: (usize, usize),
    /// Frame numbers in reading order (from the file names).
    pub numbers: Vec<u64>,
    /// Ground truth of each scored frame, by frame number.
    pub gts: Vec<(u64, Image<u8>)>,
    /// Spatial ROI (255 inside), cropped or padded with 0 to the frame size.
    pub roi: Image<u8>,
}

/// The CDnet videos under `data/cdnet/*/*` (folders with `input/` and
/// `temporalROI.txt`), sorted by name.
///
/// # Errors
/// I/O errors listing the folders; none found is an error.
pub fn discover(data: &Path) -> Result<Vec<(String, PathBuf)>> {
    let root = data.join("cdnet");
    ensure!(
        root.is_dir(),
        "CDnet data not found at {} (pass --data DIR, the folder holding cdnet/)",
        root.display()
    );
    let mut out = Vec::new();
    let list = |d: &Path| -> Result<Vec<PathBuf>> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(d)
            .with_context(|| format!("listing {}", d.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_dir())
            .collect();
        v.sort();
        Ok(v)
    };
    for cat in list(&root)? {
        for vid in list(&cat)? {
            if vid.join("input").is_dir() && vid.join("temporalROI.txt").is_file() {
                let name = format!(
                    "{}/{}",
                    cat.file_name().unwrap_or_default().to_string_lossy(),
                    vid.file_name().unwrap_or_default().to_string_lossy()
                );
                out.push((name, vid));
            }
        }
    }
    ensure!(
        !out.is_empty(),
        "no CDnet video (cdnet/<category>/<video>/input) under {}",
        data.display()
    );
    Ok(out)
}

impl Video {
    /// Reads the temporal ROI, the ROI and the ground truths of a video folder.
    ///
    /// # Errors
    /// Unreadable files, or ground truth of another size than the frames.
    pub fn open(name: &str, dir: &Path) -> Result<Video> {
        let cd = CdnetVideo::open(dir)?;
        let src = formats::FileListSource::folder(cd.input_dir())?;
        let dims = src.dims();
        let numbers: Vec<u64> = src
            .files()
            .iter()
            .enumerate()
            .map(|(i, p)| {
                p.file_stem()
                    .and_then(|s| s.to_str())
                    .and_then(formats::sequence::trailing_number)
                    .unwrap_or(i as u64)
            })
            .collect();
        let mut gts = Vec::new();
        for &n in &numbers {
            if cd.temporal_roi.contains(n) && cd.gt_path(n).is_file() {
                let gt = cd.read_gt(n)?;
                ensure!(
                    gt.dims() == dims,
                    "{}: ground truth {n} is {:?}, frames are {dims:?}",
                    dir.display(),
                    gt.dims()
                );
                gts.push((n, gt));
            }
        }
        let roi = cd.roi_for(dims.0, dims.1)?;
        Ok(Video {
            name: name.to_string(),
            dir: dir.to_path_buf(),
            dims,
            numbers,
            gts,
            roi,
        })
    }

    fn gt(&self, number: u64) -> Option<&Image<u8>> {
        self.gts
            .binary_search_by_key(&number, |(n, _)| *n)
            .ok()
            .map(|i| &self.gts[i].1)
    }
}

/// Builds a fresh detector.
pub type MakeDetector = Box<dyn Fn() -> Box<dyn Detector>>;

/// Our methods in the accuracy table: every method of `detection::registry`
/// with its defaults (MOG2's are OpenCV's history 500, varThreshold 16,
/// shadows on), and `sample-consensus+post`, which is what `pursuit detect`
/// runs by default (the shared post-processing stage after the detector).
pub fn our_methods() -> Vec<(String, MakeDetector)> {
    let mut out: Vec<(String, MakeDetector)> = registry::methods()
        .iter()
        .map(|m| {
            let name = m.name;
            let make: MakeDetector = Box::new(move || {
                registry::by_name(name, &[]).expect("registry defaults are valid")
            });
            (name.to_string(), make)
        })
        .collect();
    out.push((
        "sample-consensus+post".to_string(),
        Box::new(|| {
            let det =
                registry::by_name("sample-consensus", &[]).expect("registry defaults are valid");
            let stage =
                PostProcess::new(PostParams::default()).expect("default post-processing is valid");
            Box::new(Pipeline::new(det, stage))
        }),
    ));
    out
}

/// Raw and 5x5-median confusion of each detector over one video, fed the
/// frames `frames` yields in order (all frames; only frames with ground
/// truth in the temporal ROI are scored).
fn score_stream(
    video: &Video,
    dets: &mut [Box<dyn Detector>],
    mut next: impl FnMut(&mut Image<Rgb8>) -> Result<Option<()>>,
) -> Result<Vec<(Confusion, Confusion)>> {
    let (w, h) = video.dims;
    let mut frame = Image::<Rgb8>::new(w, h)?;
    let mut mask = Image::<u8>::new(w, h)?;
    let mut med = Image::<u8>::new(w, h)?;
    let mut out = vec![(Confusion::default(), Confusion::default()); dets.len()];
    let mut i = 0;
    while next(&mut frame)?.is_some() {
        let n = *video
            .numbers
            .get(i)
            .ok_or_else(|| anyhow!("{}: more frames than files", video.name))?;
        i += 1;
        let gt = video.gt(n);
        for (d, c) in dets.iter_mut().zip(&mut out) {
            d.apply((&frame).into(), mask.as_mut())?;
            if let Some(gt) = gt {
                c.0.add_frame(mask.as_ref(), gt.as_ref(), video.roi.as_ref())?;
                imaging::filter::median_blur_into(
                    mask.as_ref(),
                    med.as_mut(),
                    5,
                    Border::Replicate,
                )?;
                c.1.add_frame(med.as_ref(), gt.as_ref(), video.roi.as_ref())?;
            }
        }
    }
    ensure!(
        i == video.numbers.len(),
        "{}: {i} frames for {} files",
        video.name,
        video.numbers.len()
    );
    Ok(out)
}

/// Scores detectors on a video decoded with `formats`.
fn score_decoded(
    video: &Video,
    dets: &mut [Box<dyn Detector>],
) -> Result<Vec<(Confusion, Confusion)>> {
    let mut src = formats::FileListSource::folder(video.dir.join("input"))?;
    score_stream(video, dets, |f| Ok(src.next_into(f)?.map(|_| ())))
}

/// Scores detectors on frames dumped as raw RGB by the OpenCV script
/// (cv2.imread's pixels).
fn score_raw(
    video: &Video,
    raw: &Path,
    dets: &mut [Box<dyn Detector>],
) -> Result<Vec<(Confusion, Confusion)>> {
    let bytes = std::fs::read(raw).with_context(|| format!("reading {}", raw.display()))?;
    let (w, h) = video.dims;
    ensure!(
        bytes.len() == w * h * 3 * video.numbers.len(),
        "{}: {} bytes, expected {} frames of {w}x{h} RGB",
        raw.display(),
        bytes.len(),
        video.numbers.len()
    );
    let mut chunks = bytes.chunks_exact(w * h * 3);
    score_stream(video, dets, |f| {
        Ok(chunks.next().map(|c| {
            for (p, s) in f.as_mut_slice().iter_mut().zip(c.chunks_exact(3)) {
                *p = [s[0], s[1], s[2]];
            }
        }))
    })
}

/// A detector's confusion on one video: raw, and after a 5x5 median.
pub type RawAndMedian = (Confusion, Confusion);

/// Scores every detector `makes` builds on every CDnet video under `data`
/// (frames decoded once per video, all detectors fed in step): per video
/// `(category/video, [(raw, 5x5-median)] in the order of makes)`.
///
/// # Errors
/// Missing or unreadable data, detector errors.
pub fn score_all(
    data: &Path,
    makes: &[&dyn Fn() -> Box<dyn Detector>],
) -> Result<Vec<(String, Vec<RawAndMedian>)>> {
    let mut out = Vec::new();
    for (name, dir) in discover(data)? {
        let video = Video::open(&name, &dir)?;
        let mut dets: Vec<Box<dyn Detector>> = makes.iter().map(|m| m()).collect();
        out.push((name, score_decoded(&video, &mut dets)?));
    }
    Ok(out)
}

/// One accuracy row.
#[derive(Debug, Clone)]
struct AccRow {
    who: &'static str,
    method: String,
    post: &'static str,
    sequence: String,
    c: Confusion,
    /// Our F on cv2-decoded pixels.
    f_cv2_decoded: Option<f64>,
}

fn confusion_from_json(v: &serde_json::Value) -> Result<Confusion> {
    let g = |k: &str| {
        v[k].as_u64()
            .ok_or_else(|| anyhow!("OpenCV row without `{k}`: {v}"))
    };
    Ok(Confusion {
        tp: g("tp")?,
        fp: g("fp")?,
        tn: g("tn")?,
        fn_: g("fn")?,
    })
}

fn python_json(python: &str, args: &[&std::ffi::OsStr]) -> Result<serde_json::Value> {
    let out = Command::new(python)
        .args(args)
        .output()
        .with_context(|| format!("running {python}"))?;
    if !out.status.success() {
        bail!(
            "{}",
            String::from_utf8_lossy(&out.stderr)
                .trim()
                .lines()
                .last()
                .unwrap_or("no message")
        );
    }
    serde_json::from_slice(&out.stdout).context("parsing the OpenCV side's JSON")
}

/// Runs the detection comparison and prints its two tables.
///
/// # Errors
/// Missing data or detector errors; and, after printing our rows, an error
/// if the OpenCV side could not run (cv2 missing).
pub fn run(root: &Path, python: &str, a: &DetectionArgs) -> Result<()> {
    let data = if a.data.is_absolute() {
        a.data.clone()
    } else {
        root.join(&a.data)
    };
    let script = root
        .join("xtask")
        .join("scripts")
        .join("opencv_detection.py");
    let found = discover(&data)?;
    let dump = tempfile::tempdir()?;
    let t0 = Instant::now();

    // OpenCV accuracy (one thread, frames dumped for the identical-pixel run).
    let cv_acc = python_json(
        python,
        &[
            script.as_os_str(),
            "accuracy".as_ref(),
            "--data".as_ref(),
            data.as_os_str(),
            "--dump".as_ref(),
            dump.path().as_os_str(),
        ],
    );
    let mut cv_error: Option<String> = None;
    let mut version = "(cv2 unavailable)".to_string();
    let mut rows: Vec<AccRow> = Vec::new();
    match &cv_acc {
        Ok(v) => {
            version = v["opencv"].as_str().unwrap_or("?").to_string();
            for r in v["rows"].as_array().into_iter().flatten() {
                rows.push(AccRow {
                    who: "opencv",
                    method: r["method"].as_str().unwrap_or("?").to_string(),
                    post: if r["post"] == "median5" {
                        "median5"
                    } else {
                        "raw"
                    },
                    sequence: r["sequence"].as_str().unwrap_or("?").to_string(),
                    c: confusion_from_json(r)?,
                    f_cv2_decoded: None,
                });
            }
        }
        Err(e) => cv_error = Some(format!("{e:#}")),
    }

    // Ours, on formats's pixels and (when available) on cv2's.
    let methods = our_methods();
    for (name, dir) in &found {
        let video = Video::open(name, dir)?;
        let mut dets: Vec<_> = methods.iter().map(|(_, m)| m()).collect();
        let ours = score_decoded(&video, &mut dets)?;
        let raw = dump.path().join(format!("{}.rgb", name.replace('/', "_")));
        let on_cv2 = if cv_error.is_none() && raw.is_file() {
            let mut dets: Vec<_> = methods.iter().map(|(_, m)| m()).collect();
            Some(score_raw(&video, &raw, &mut dets)?)
        } else {
            None
        };
        for (i, ((m, _), (c_raw, c_med))) in methods.iter().zip(&ours).enumerate() {
            for (post, c, k) in [("raw", c_raw, 0), ("median5", c_med, 1)] {
                let f2 = on_cv2.as_ref().map(|o| {
                    let p = o[i];
                    if k == 0 { p.0 } else { p.1 }.f_measure()
                });
                rows.push(AccRow {
                    who: "pursuit",
                    method: m.to_string(),
                    post,
                    sequence: name.clone(),
                    c: *c,
                    f_cv2_decoded: f2,
                });
            }
        }
    }
    print_accuracy(&version, &found, &mut rows);
    println!("(accuracy: {:.1} s)\n", t0.elapsed().as_secs_f64());

    // Speed.
    let t1 = Instant::now();
    let speed = time_ours(&found[0], a)?;
    let mut cv_speed = Vec::new();
    if cv_error.is_none() {
        for threads in [1usize, 0] {
            let v = python_json(
                python,
                &[
                    script.as_os_str(),
                    "speed".as_ref(),
                    "--data".as_ref(),
                    data.as_os_str(),
                    "--sequence".as_ref(),
                    found[0].0.as_ref(),
                    "--threads".as_ref(),
                    threads.to_string().as_ref(),
                    "--frames".as_ref(),
                    a.detection_frames.to_string().as_ref(),
                    "--warmup".as_ref(),
                    a.detection_warmup.to_string().as_ref(),
                ],
            );
            match v {
                Ok(v) => cv_speed.push(v["cases"].as_object().cloned().unwrap_or_default()),
                Err(e) => {
                    cv_error = Some(format!("{e:#}"));
                    break;
                }
            }
        }
    }
    let speed_rows = print_speed(&version, &found[0].0, &speed, &cv_speed);
    println!("(speed: {:.1} s)", t1.elapsed().as_secs_f64());

    if let Some(p) = &a.detection_json {
        let acc: Vec<_> = rows
            .iter()
            .map(|r| {
                serde_json::json!({
                    "impl": r.who, "method": r.method, "post": r.post, "sequence": r.sequence,
                    "tp": r.c.tp, "fp": r.c.fp, "fn": r.c.fn_, "tn": r.c.tn,
                    "f": r.c.f_measure(), "precision": r.c.precision(), "recall": r.c.recall(),
                    "pwc": r.c.pwc(), "f_cv2_decoded": r.f_cv2_decoded,
                })
            })
            .collect();
        std::fs::write(
            p,
            serde_json::to_string_pretty(
                &serde_json::json!({"opencv": version, "accuracy": acc, "speed": speed_rows}),
            )?,
        )?;
    }
    if let Some(e) = cv_error {
        println!(
            "\nNOTE: the OpenCV rows are missing: {e}\n      (needs python3 with cv2 and cv2.bgsegm: `pip install opencv-contrib-python-headless`)"
        );
        bail!("detection comparison: OpenCV side unavailable, only Pursuit's rows were measured");
    }
    Ok(())
}

fn print_accuracy(version: &str, found: &[(String, PathBuf)], rows: &mut [AccRow]) {
    println!(
        "Motion detection on CDnet, Pursuit vs OpenCV {version} (CDnet rules; * = best F of the sequence; \
         `F cv2-dec` = ours on cv2-decoded pixels)"
    );
    println!(
        "| {:<28} | {:<7} | {:<22} | {:>7} | {:>9} | {:>7} | {:>6} | {:>9} |",
        "method", "post", "sequence", "F", "precision", "recall", "PWC", "F cv2-dec"
    );
    println!(
        "|{:-<30}|{:-<9}|{:-<24}|{:-<9}|{:-<11}|{:-<9}|{:-<8}|{:-<11}|",
        "", "", "", "", "", "", "", ""
    );
    for (seq, _) in found {
        let best = rows
            .iter()
            .filter(|r| &r.sequence == seq)
            .map(|r| r.c.f_measure())
            .fold(f64::NEG_INFINITY, f64::max);
        let mut these: Vec<&AccRow> = rows.iter().filter(|r| &r.sequence == seq).collect();
        these.sort_by(|a, b| (a.who, &a.method, a.post).cmp(&(b.who, &b.method, b.post)));
        for r in these {
            let f = r.c.f_measure();
            let mark = if f == best { "*" } else { " " };
            println!(
                "| {:<28} | {:<7} | {:<22} | {:>6.3}{mark} | {:>9.3} | {:>7.3} | {:>6.2} | {:>9} |",
                format!("{} {}", r.who, r.method),
                r.post,
                r.sequence,
                f,
                r.c.precision(),
                r.c.recall(),
                r.c.pwc(),
                r.f_cv2_decoded
                    .map_or("-".to_string(), |v| format!("{v:.3}"))
            );
        }
    }
}

/// Our median per-frame seconds: (method, size label, 1T, all threads).
type Timings = Vec<(&'static str, String, f64, f64)>;

fn time_ours(video: &(String, PathBuf), a: &DetectionArgs) -> Result<Timings> {
    let n = a.detection_warmup + a.detection_frames.max(1);
    let mut src = formats::FileListSource::folder(video.1.join("input"))?;
    let (w, h) = src.dims();
    let mut native = Vec::new();
    let mut f = Image::<Rgb8>::new(w, h)?;
    while native.len() < n && src.next_into(&mut f)?.is_some() {
        native.push(f.clone());
    }
    let vga: Vec<Image<Rgb8>> = native
        .iter()
        .map(|f| imaging::resize::resize_bilinear(f.as_ref(), 640, 480))
        .collect::<imaging::Result<_>>()?;
    let mut out = Vec::new();
    for (frames, label) in [(&native, format!("{w}x{h}")), (&vga, "640x480".to_string())] {
        for method in [
            "sample_consensus",
            "mog2",
            "running_average",
            "median",
            "frame_difference",
        ] {
            let t1 = with_threads(1, || per_frame(method, frames, a.detection_warmup))?;
            let tn = with_threads(0, || per_frame(method, frames, a.detection_warmup))?;
            out.push((method, label.clone(), t1, tn));
        }
    }
    Ok(out)
}

/// Median seconds per frame of `method` over `frames` (cycled), after `warmup` frames.
fn per_frame(method: &str, frames: &[Image<Rgb8>], warmup: usize) -> Result<f64> {
    let (w, h) = frames[0].dims();
    let mut mask = Image::<u8>::new(w, h)?;
    let mut gray = Image::<u8>::new(w, h)?;
    let mut times = Vec::with_capacity(frames.len());
    let registry_name = match method {
        "sample_consensus" => "sample-consensus",
        "running_average" => "running-average",
        "frame_difference" => "frame-difference",
        other => other,
    };
    let mut det = registry::by_name(registry_name, &[])?;
    let to_gray = method == "frame_difference";
    for (i, f) in frames.iter().enumerate() {
        let t = Instant::now();
        if to_gray {
            // Same pipeline as cv2's: colour to gray, then |I_n - I_{n-1}| >= 25.
            imaging::color::rgb_to_gray_into(f.as_ref(), gray.as_mut())?;
            det.apply((&gray).into(), mask.as_mut())?;
        } else {
            det.apply(f.into(), mask.as_mut())?;
        }
        let dt = t.elapsed().as_secs_f64();
        if i >= warmup.min(frames.len() - 1) {
            times.push(dt);
        }
    }
    times.sort_by(f64::total_cmp);
    Ok(times[times.len() / 2])
}

fn print_speed(
    version: &str,
    seq: &str,
    ours: &Timings,
    cv: &[serde_json::Map<String, serde_json::Value>],
) -> Vec<serde_json::Value> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "\nMotion detection speed on {seq}, Pursuit vs OpenCV {version}, frames per second \
         (median per-frame time), {cores} cores; x = ours fps / cv2 fps (above 1: ours faster)"
    );
    println!(
        "| {:<17} | {:<14} | {:<8} | {:>8} | {:>8} | {:>6} | {:>8} | {:>8} | {:>6} |",
        "ours", "cv2", "size", "ours 1T", "cv2 1T", "x", "ours all", "cv2 all", "x"
    );
    println!(
        "|{:-<19}|{:-<16}|{:-<10}|{:-<10}|{:-<10}|{:-<8}|{:-<10}|{:-<10}|{:-<8}|",
        "", "", "", "", "", "", "", "", ""
    );
    let cv_fps = |threads: usize, key: &str| -> Option<f64> {
        cv.get(threads)
            .and_then(|m| m.get(key))
            .and_then(|v| v.as_f64())
            .map(|s| 1.0 / s)
    };
    let fmt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.1}"));
    let ratio = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => format!("{:.2}", a / b),
        _ => "-".to_string(),
    };
    let mut labels: Vec<String> = ours.iter().map(|o| o.1.clone()).collect();
    labels.dedup();
    let mut json = Vec::new();
    for size in &labels {
        let pairs: [(Option<&str>, Option<&str>); 6] = [
            (Some("sample_consensus"), None),
            (Some("mog2"), Some("mog2")),
            (None, Some("knn")),
            (Some("running_average"), None),
            (Some("median"), None),
            (Some("frame_difference"), Some("absdiff")),
        ];
        for (o, c) in pairs {
            let mine = o.and_then(|o| ours.iter().find(|r| r.0 == o && &r.1 == size));
            let (o1, on) = (mine.map(|r| 1.0 / r.2), mine.map(|r| 1.0 / r.3));
            let key = c.map(|c| format!("{c}@{size}"));
            let c1 = key.as_deref().and_then(|k| cv_fps(0, k));
            let cn = key.as_deref().and_then(|k| cv_fps(1, k));
            println!(
                "| {:<17} | {:<14} | {:<8} | {:>8} | {:>8} | {:>6} | {:>8} | {:>8} | {:>6} |",
                o.unwrap_or("-"),
                c.map_or("-".to_string(), |c| if c == "absdiff" {
                    "absdiff pipe".to_string()
                } else {
                    c.to_string()
                }),
                size,
                fmt(o1),
                fmt(c1),
                ratio(o1, c1),
                fmt(on),
                fmt(cn),
                ratio(on, cn)
            );
            json.push(serde_json::json!({
                "ours": o, "cv2": c, "size": size,
                "ours_1t_fps": o1, "cv2_1t_fps": c1, "ours_all_fps": on, "cv2_all_fps": cn,
            }));
        }
    }
    json
}

#[cfg(test)]
mod tests {
    use super::*;
    use formats::image_file::{save_bmp_gray, save_png_gray, save_png_rgb};

    /// A 4x2 CDnet video: frames 1..=3, temporal ROI 2..3, a ROI wider than
    /// the frames with one pixel outside, one moving pixel appearing in frame 2.
    fn tiny_video(root: &Path) {
        let v = root.join("cdnet").join("cat").join("vid");
        std::fs::create_dir_all(v.join("input")).unwrap();
        std::fs::create_dir_all(v.join("groundtruth")).unwrap();
        std::fs::write(v.join("temporalROI.txt"), "2 3\n").unwrap();
        let mut roi = Image::<u8>::filled(6, 2, 255).unwrap();
        roi.set(0, 1, 0);
        save_bmp_gray(v.join("ROI.bmp"), roi.as_ref()).unwrap();
        let still = Image::<Rgb8>::filled(4, 2, [10, 10, 10]).unwrap();
        let mut moved = still.clone();
        moved.set(1, 0, [200, 200, 200]);
        for (n, f) in [(1, &still), (2, &moved), (3, &moved)] {
            save_png_rgb(v.join(format!("input/in{n:06}.png")), f.as_ref()).unwrap();
        }
        // Frame 1 is outside the temporal ROI: its (all-motion) truth must not count.
        let all = Image::<u8>::filled(4, 2, 255).unwrap();
        let mut gt2 = Image::<u8>::new(4, 2).unwrap();
        gt2.set(1, 0, 255);
        gt2.set(2, 0, 255);
        gt2.set(3, 1, 170);
        let mut gt3 = Image::<u8>::new(4, 2).unwrap();
        gt3.set(1, 0, 255);
        for (n, g) in [(1, &all), (2, &gt2), (3, &gt3)] {
            save_png_gray(v.join(format!("groundtruth/gt{n:06}.png")), g.as_ref()).unwrap();
        }
    }

    #[test]
    fn scores_follow_the_cdnet_rules() {
        let dir = tempfile::tempdir().unwrap();
        tiny_video(dir.path());
        let make = || -> Box<dyn Detector> {
            Box::new(detection::FrameDifference::new(Default::default()).unwrap())
        };
        // Frame 2: mask 255 only at (1,0); evaluated 8 - ROI (0,1) - 170 (3,1) = 6
        // pixels: tp (1,0), fn (2,0), tn 4. Frame 3: nothing moves; 7 evaluated:
        // fn (1,0), tn 6.
        let scored = score_all(dir.path(), &[&make]).unwrap();
        assert_eq!(scored.len(), 1);
        assert_eq!(scored[0].0, "cat/vid");
        let (raw, med) = scored[0].1[0];
        let want = Confusion {
            tp: 1,
            fp: 0,
            tn: 10,
            fn_: 2,
        };
        assert_eq!(raw, want);
        // The 5x5 median (replicated border) removes the lone pixel.
        assert_eq!(
            med,
            Confusion {
                tp: 0,
                fp: 0,
                tn: 10,
                fn_: 3
            }
        );
    }

    #[test]
    fn missing_data_is_a_clear_error() {
        let dir = tempfile::tempdir().unwrap();
        let e = discover(dir.path()).unwrap_err().to_string();
        assert!(e.contains("CDnet data not found"), "{e}");
        std::fs::create_dir_all(dir.path().join("cdnet/cat/empty")).unwrap();
        let e = discover(dir.path()).unwrap_err().to_string();
        assert!(e.contains("no CDnet video"), "{e}");
    }
}
