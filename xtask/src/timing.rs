//! Timing helpers shared by `bench` and `compare`.
//!
//! Times are the fastest of repeated runs after a warm-up (on a shared
//! machine the noise only ever adds time, so the minimum is the steadiest
//! estimate), measured once with a one-thread rayon pool and once with the
//! global pool. The OpenCV side (`xtask/scripts/opencv_compare.py`) does the same. On a shared machine
//! absolute times are noise; report ratios measured in one run.

use std::time::{Duration, Instant};

/// Fastest wall time of `f` over `runs` runs after `warmup` runs.
pub fn fastest_time(warmup: usize, runs: usize, mut f: impl FnMut()) -> Duration {
    for _ in 0..warmup {
        f();
    }
    let mut times: Vec<Duration> = (0..runs.max(1))
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed()
        })
        .collect();
    times.sort();
    times[0]
}

/// Runs `f` inside a rayon pool of `threads` threads (0 = all cores).
pub fn with_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("cannot build a rayon thread pool");
    pool.install(f)
}

/// Formats a duration in milliseconds with three decimals.
pub fn ms(d: Duration) -> String {
    format!("{:.3}", d.as_secs_f64() * 1e3)
}
