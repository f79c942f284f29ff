//! Times the filters on a 640x480 gray frame, one thread and all threads.
//! Run: `cargo run --release -p imaging --example time_filters`
//! (compare with the cv2 one-liner in the helper report / module docs).

use imaging::edges::{self, CannyParams};
use imaging::filter::{self, GaussianParams};
use imaging::{Border, Image};
use std::time::Instant;

#[repr(C)]
struct Timespec {
    sec: i64,
    nsec: i64,
}
unsafe extern "C" {
    fn clock_gettime(clock: i32, tp: *mut Timespec) -> i32;
}

/// CPU time of the calling thread in seconds (`CLOCK_THREAD_CPUTIME_ID`), so
/// that a loaded machine inflates the single-thread numbers less than wall time.
fn thread_cpu() -> Option<f64> {
    let mut t = Timespec { sec: 0, nsec: 0 };
    // SAFETY: `t` is a valid, writable timespec; clock 3 is CLOCK_THREAD_CPUTIME_ID on Linux.
    let rc = unsafe { clock_gettime(3, &mut t) };
    (rc == 0).then_some(t.sec as f64 + t.nsec as f64 * 1e-9)
}

fn time(name: &str, reps: usize, mut f: impl FnMut()) {
    // `TIME_ONLY=substring` restricts the run (for profiling one kernel).
    if let Ok(only) = std::env::var("TIME_ONLY")
        && !name.contains(&only)
    {
        return;
    }
    f();
    let (mut best, mut best_cpu) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..7 {
        let (t, c) = (Instant::now(), thread_cpu());
        for _ in 0..reps {
            f();
        }
        best = best.min(t.elapsed().as_secs_f64() / reps as f64);
        if let (Some(c0), Some(c1)) = (c, thread_cpu()) {
            best_cpu = best_cpu.min((c1 - c0) / reps as f64);
        }
    }
    println!(
        "{name:<28} wall {:9.1} us  thread-cpu {:9.1} us",
        best * 1e6,
        best_cpu * 1e6
    );
}

fn run(img: &Image<u8>) {
    let mut out = Image::<u8>::zeros_like(img.as_ref());
    let mut out16 = Image::<i16>::zeros_like(img.as_ref());
    for k in [5usize, 7, 9] {
        let p = GaussianParams::new(1.1).with_ksize(k, k);
        time(&format!("gaussian {k}x{k} s1.1"), 50, || {
            filter::gaussian_blur_into(img.as_ref(), out.as_mut(), &p).unwrap()
        });
    }
    time("sobel dx ksize3 u8->i16", 50, || {
        edges::sobel_into(img.as_ref(), out16.as_mut(), 1, 0, 3, Border::Reflect101).unwrap()
    });
    time("median 3", 50, || {
        filter::median_blur_into(img.as_ref(), out.as_mut(), 3, Border::Replicate).unwrap()
    });
    time("median 5", 20, || {
        filter::median_blur_into(img.as_ref(), out.as_mut(), 5, Border::Replicate).unwrap()
    });
    time("box 5x5", 50, || {
        filter::box_filter_into(img.as_ref(), out.as_mut(), 5, 5, Border::Reflect101).unwrap()
    });
    time("canny 50/150", 20, || {
        edges::canny_into(img.as_ref(), out.as_mut(), &CannyParams::new(50.0, 150.0)).unwrap()
    });
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut s = 12345u64;
    let img = Image::<u8>::from_fn(640, 480, |x, y| {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (((x / 8 + y / 8) % 2) as u32 * 120 + (s >> 59) as u32 * 8) as u8
    })?;
    println!("== 1 thread");
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()?
        .install(|| run(&img));
    println!("== {} threads", rayon::current_num_threads());
    run(&img);
    Ok(())
}
