//! Times MOG2 on raw 640x480 RGB frames written by `scripts/time_mog2.py`
//! (the same frames OpenCV is timed on), in a one-thread rayon pool and in
//! the global pool.
//!
//! ```text
//! python3 crates/detection/scripts/time_mog2.py   # writes /tmp/mog2_640.rgb, prints cv2 fps
//! cargo run --release -p detection --example time_mog2
//! ```

use detection::{Detector, Mog2, mog2::Mog2Params};
use imaging::{Image, Rgb8};
use std::time::Instant;

fn main() {
    let (w, h) = (640, 480);
    let bytes = std::fs::read("/tmp/mog2_640.rgb").expect("run scripts/time_mog2.py first");
    let frames: Vec<Image<Rgb8>> = bytes
        .chunks_exact(w * h * 3)
        .map(|c| {
            Image::from_vec(
                w,
                h,
                c.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect(),
            )
            .unwrap()
        })
        .collect();
    // Process CPU time (user + system, all threads) from /proc, in seconds:
    // less sensitive than wall time to other jobs on a shared machine.
    let cpu = || -> f64 {
        let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
        let f: Vec<&str> = s
            .rsplit(')')
            .next()
            .unwrap_or("")
            .split_whitespace()
            .collect();
        let t = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
        (t(11) + t(12)) / 100.0
    };
    for threads in [1, 0] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let n = pool.current_num_threads();
        let mut best = f64::MAX;
        let c0 = cpu();
        for _ in 0..3 {
            let mut det = Mog2::new(Mog2Params::default()).unwrap();
            let mut mask = Image::<u8>::new(w, h).unwrap();
            let t = Instant::now();
            pool.install(|| {
                for f in &frames {
                    det.apply(f.into(), mask.as_mut()).unwrap();
                }
            });
            best = best.min(t.elapsed().as_secs_f64());
        }
        let cpu_per_frame = (cpu() - c0) / (3 * frames.len()) as f64;
        println!(
            "pursuit MOG2 threads={n}: {:.1} fps wall (best of 3), {:.2} ms CPU per frame",
            frames.len() as f64 / best,
            1e3 * cpu_per_frame
        );
    }
}
