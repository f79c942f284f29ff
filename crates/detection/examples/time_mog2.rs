//! Times the detectors of `cargo xtask compare`'s speed table (MOG2, running
//! average, median background, frame differencing after RGB to gray) the
//! same way: the first 110 frames of CDnet highway at 320x240 and resized
//! to 640x480, median per-frame wall time after 10 warm-up frames, in a
//! one-thread rayon pool and in the global pool; also process CPU time per
//! frame (less sensitive to other jobs on a shared machine).
//! `scripts/time_mog2.py` times cv2's MOG2 and absdiff pipeline likewise.
//!
//! ```text
//! cargo run --release -p detection --example time_mog2 [-- DATA_DIR [FILTER]]
//! python3 crates/detection/scripts/time_mog2.py [DATA_DIR]
//! ```

use detection::{Detector, registry};
use formats::FrameSource;
use imaging::{Image, Rgb8};
use std::time::Instant;

const WARMUP: usize = 10;
const FRAMES: usize = 100;

/// Process CPU time (user + system, all threads) in seconds, from /proc.
fn cpu() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let f: Vec<&str> = s
        .rsplit(')')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect();
    let t = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (t(11) + t(12)) / 100.0
}

/// (median wall seconds per frame, CPU seconds per frame).
fn per_frame(method: &str, frames: &[Image<Rgb8>]) -> (f64, f64) {
    let (w, h) = frames[0].dims();
    let mut mask = Image::<u8>::new(w, h).unwrap();
    let mut gray = Image::<u8>::new(w, h).unwrap();
    let mut det = registry::by_name(method, &[]).unwrap();
    let to_gray = method == "frame-difference";
    let mut times = Vec::new();
    let mut c0 = 0.0;
    for (i, f) in frames.iter().enumerate() {
        if i == WARMUP {
            c0 = cpu();
        }
        let t = Instant::now();
        if to_gray {
            imaging::color::rgb_to_gray_into(f.as_ref(), gray.as_mut()).unwrap();
            det.apply((&gray).into(), mask.as_mut()).unwrap();
        } else {
            det.apply(f.into(), mask.as_mut()).unwrap();
        }
        if i >= WARMUP {
            times.push(t.elapsed().as_secs_f64());
        }
    }
    let c = (cpu() - c0) / times.len() as f64;
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], c)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let data = args
        .next()
        .unwrap_or_else(|| "/work/shared/datasets".to_string());
    let filter = args.next().unwrap_or_default();
    let dir = std::path::Path::new(&data).join("cdnet/baseline/highway/input");
    let mut src = formats::FileListSource::folder(dir).unwrap();
    let (w, h) = src.dims();
    let mut native = Vec::new();
    let mut f = Image::<Rgb8>::new(w, h).unwrap();
    while native.len() < WARMUP + FRAMES && src.next_into(&mut f).unwrap().is_some() {
        native.push(f.clone());
    }
    let vga: Vec<Image<Rgb8>> = native
        .iter()
        .map(|f| imaging::resize::resize_bilinear(f.as_ref(), 640, 480).unwrap())
        .collect();
    println!("| method | size | 1T fps | 1T ms CPU/frame | all fps | all ms CPU/frame |");
    for (frames, label) in [(&native, format!("{w}x{h}")), (&vga, "640x480".into())] {
        for method in ["mog2", "running-average", "median", "frame-difference"] {
            if !method.contains(&filter) {
                continue;
            }
            let mut r = [(0.0, 0.0); 2];
            for (slot, threads) in [1, 0].into_iter().enumerate() {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                r[slot] = pool.install(|| per_frame(method, frames));
            }
            println!(
                "| {method} | {label} | {:.1} | {:.3} | {:.1} | {:.3} |",
                1.0 / r[0].0,
                1e3 * r[0].1,
                1.0 / r[1].0,
                1e3 * r[1].1
            );
        }
    }
}
