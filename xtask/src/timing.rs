//! Timing helpers shared by `bench` and `compare`.
//!
//! Times are the fastest of repeated runs after a warm-up (on a shared
//! machine the noise only ever adds time, so the minimum is the steadiest
//! estimate), measured once with a one-thread rayon pool and once with the
//! global pool. The OpenCV side (`xtask/scripts/opencv_compare.py`) does the same. On a shared machine
//! absolute times are noise; report ratios measured in one run.

use std::time::{Duration, Instant};

/// Fastest wall time of `f` over `runs` runs after `warmup` runs.
pub fn fastest_time(warmup: usize, runs: usize, f: impl FnMut()) -> Duration {
    fastest_time_over(warmup, runs, Duration::ZERO, f)
}

/// Fastest wall time of `f` over at least `runs` runs after `warmup` runs,
/// running on until `min_window` has passed: a kernel of 0.1 ms timed 20
/// times is measured over 2 ms, short enough for one burst of another
/// tenant's load to cover every run; a window of 100 ms or more lets the
/// minimum find the quiet runs. The OpenCV side's `--min-time` is the same.
pub fn fastest_time_over(
    warmup: usize,
    runs: usize,
    min_window: Duration,
    mut f: impl FnMut(),
) -> Duration {
    for _ in 0..warmup {
        f();
    }
    let start = Instant::now();
    let mut best = Duration::MAX;
    let mut n = 0;
    while n < runs.max(1) || start.elapsed() < min_window {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed());
        n += 1;
    }
    best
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

/// Median of `v` (the mean of the two middle values for an even count);
/// `None` when empty.
pub fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    })
}

/// The CPU's model name, family and model numbers, and whether it has AVX2 / AVX-512 (from
/// `/proc/cpuinfo`; "unknown" elsewhere), printed beside every timing table
/// since ratios differ between CPUs.
pub fn cpu_model() -> String {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let field = |key: &str| {
        info.lines()
            .filter_map(|l| l.split_once(':'))
            .find(|(k, _)| k.trim() == key)
            .map(|(_, v)| v.trim().to_string())
    };
    let model = field("model name").unwrap_or_else(|| "unknown".into());
    let flags = field("flags").unwrap_or_default();
    let has = |f: &str| flags.split_whitespace().any(|x| x == f);
    let simd = match (has("avx512f"), has("avx2")) {
        (true, _) => "AVX-512",
        (false, true) => "AVX2",
        _ => "no AVX2",
    };
    // A virtual machine may name only the brand ("AMD EPYC"): the family
    // and model numbers tell its generations apart (family 23 model 1 is
    // Zen 1, whose 256-bit operations run as two 128-bit halves).
    let family = match (field("cpu family"), field("model")) {
        (Some(f), Some(m)) => format!("family {f} model {m}, "),
        _ => String::new(),
    };
    format!("{model} ({family}{simd})")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(vec![]), None);
        assert_eq!(median(vec![3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), Some(2.5));
    }
}
