//! `cargo bench -p flow --bench sparse_lk`: pyramidal Lucas-Kanade on a
//! 640x480 synthetic pair (a smooth texture moved by (1.3, -0.7) px), 100,
//! 500 and 2000 points, pyramid building included and excluded, one thread;
//! and the pair's preparation alone (both pyramids, one point tracked).
//! Prints the fastest of 20 runs; the OpenCV comparison is `cargo xtask
//! compare --points-only`.

use flow::sparse::{LkParams, PyramidLk, SparseFlow};
use imaging::{Image, Point2};
use std::time::{Duration, Instant};

fn fastest(runs: usize, mut f: impl FnMut()) -> Duration {
    f();
    (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed()
        })
        .min()
        .unwrap_or_default()
}

fn main() {
    let tex = |x: f32, y: f32| {
        128.0
            + 40.0 * (0.21 * x + 0.05 * y).sin()
            + 30.0 * (0.4 * y - 0.3 * x).cos()
            + 20.0 * (0.7 * x + 0.5 * y).sin()
    };
    let f0 = Image::<u8>::from_fn(640, 480, |x, y| tex(x as f32, y as f32) as u8).unwrap();
    let f1 =
        Image::<u8>::from_fn(640, 480, |x, y| tex(x as f32 - 1.3, y as f32 + 0.7) as u8).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let mut lk = PyramidLk::new(LkParams::default()).unwrap();
        let mut out = Vec::new();
        let one = [Point2::new(320.0, 240.0)];
        let pair = fastest(20, || {
            lk.reset();
            lk.push_frame(f0.as_ref()).unwrap();
            lk.push_frame(f1.as_ref()).unwrap();
            lk.track_into(&one, None, &mut out).unwrap();
        });
        println!(
            "pair prepared (both pyramids, the first's gradients) and one point tracked: {:>8.3} ms",
            pair.as_secs_f64() * 1e3
        );
        for n in [100usize, 500, 2000] {
            let pts: Vec<Point2> = (0..n)
                .map(|k| Point2::new(20.0 + (k * 37 % 600) as f32, 20.0 + (k * 53 % 440) as f32))
                .collect();
            let with = fastest(20, || {
                lk.reset();
                lk.push_frame(f0.as_ref()).unwrap();
                lk.push_frame(f1.as_ref()).unwrap();
                lk.track_into(&pts, None, &mut out).unwrap();
            });
            let without = fastest(20, || lk.track_into(&pts, None, &mut out).unwrap());
            println!(
                "{n:>5} points: {:>8.3} ms with pyramids, {:>8.3} ms without ({:.2} us/point)",
                with.as_secs_f64() * 1e3,
                without.as_secs_f64() * 1e3,
                without.as_secs_f64() * 1e6 / n as f64
            );
        }
    });
}
