//! Times Felzenszwalb-Huttenlocher and mean-shift on a 640x480 colour frame,
//! one thread and the global pool.
//! Run: `cargo run --release -p imaging --example time_segmentation [frame.png]`
//! (default input: a synthetic 640x480 image; pass e.g. a Middlebury frame;
//! `FH_ONLY=1` times Felzenszwalb-Huttenlocher only).

use imaging::segmentation::{
    FelzenszwalbParams, MeanShiftColor, MeanShiftParams, Segmentation, Segmenter,
    mean_shift_filter_into,
};
use imaging::{Image, Rgb8};
use std::time::Instant;

#[repr(C)]
struct Timespec {
    sec: i64,
    nsec: i64,
}
unsafe extern "C" {
    fn clock_gettime(clock: i32, tp: *mut Timespec) -> i32;
}

/// CPU time of the calling thread in seconds (`CLOCK_THREAD_CPUTIME_ID`).
fn thread_cpu() -> Option<f64> {
    let mut t = Timespec { sec: 0, nsec: 0 };
    // SAFETY: `t` is a valid, writable timespec; clock 3 is CLOCK_THREAD_CPUTIME_ID on Linux.
    let rc = unsafe { clock_gettime(3, &mut t) };
    (rc == 0).then_some(t.sec as f64 + t.nsec as f64 * 1e-9)
}

fn time(name: &str, reps: usize, mut f: impl FnMut()) {
    f();
    let (mut best, mut best_cpu) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..5 {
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
        "{name:<34} wall {:9.2} ms  thread-cpu {:9.2} ms",
        best * 1e3,
        best_cpu * 1e3
    );
}

fn run(img: &Image<Rgb8>, tag: &str) {
    let mut seg = Segmentation::placeholder();
    let mut s = Segmenter::new();
    let p = FelzenszwalbParams::default();
    s.felzenszwalb_into(img.as_ref(), &p, &mut seg).unwrap();
    println!("FH default params: {} regions", seg.len());
    time(&format!("felzenszwalb s0.8 k500 m20 {tag}"), 5, || {
        s.felzenszwalb_into(img.as_ref(), &p, &mut seg).unwrap()
    });
    if std::env::var("FH_ONLY").is_ok() {
        return;
    }
    let mp = MeanShiftParams::new(10, 20.0).with_color(MeanShiftColor::Rgb);
    let mut out = Image::<Rgb8>::zeros_like(img.as_ref());
    time(&format!("mean_shift_filter sp10 sr20 {tag}"), 1, || {
        mean_shift_filter_into(img.as_ref(), out.as_mut(), &mp).unwrap()
    });
    time(&format!("mean_shift_segment sp7 sr6.5 {tag}"), 1, || {
        s.mean_shift_into(img.as_ref(), &MeanShiftParams::default(), &mut seg)
            .unwrap()
    });
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let img = match std::env::args().nth(1) {
        Some(p) => imaging::io::load_rgb(p)?,
        None => Image::from_fn(640, 480, |x, y| {
            let v = ((x * 7 + y * 13) ^ (x * y)) as u8;
            [v, v.wrapping_mul(3), ((x / 40 + y / 40) * 30) as u8]
        })?,
    };
    println!("input {}x{}", img.width(), img.height());
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    one.install(|| run(&img, "1 thread"));
    run(&img, "global pool");
    Ok(())
}
