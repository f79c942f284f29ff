//! Times RGB -> gray, RGB -> HSV and back-projection on a 640x480 image,
//! single-threaded and with the global rayon pool, for comparison with
//! `cv2.cvtColor` (see the module docs of `imaging::color`).
//!
//! `cargo run --release -p imaging --example time_color`

use imaging::Image;
use std::time::Instant;

fn best_of(reps: usize, mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed().as_secs_f64());
    }
    best * 1e6
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut s = 12345u32;
    let img = Image::<[u8; 3]>::from_fn(640, 480, |_, _| {
        s = s.wrapping_mul(1664525).wrapping_add(1013904223);
        [(s >> 24) as u8, (s >> 16) as u8, (s >> 8) as u8]
    })?;
    let mut gray = Image::<u8>::new(640, 480)?;
    let mut hsv = Image::<[u8; 3]>::new(640, 480)?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let run = |label: &str, gray: &mut Image<u8>, hsv: &mut Image<[u8; 3]>| {
        let g = best_of(200, || {
            imaging::color::rgb_to_gray_into(img.as_ref(), gray.as_mut()).unwrap()
        });
        let h = best_of(100, || {
            imaging::color::rgb_to_hsv_into(img.as_ref(), hsv.as_mut()).unwrap()
        });
        println!("{label}: rgb_to_gray {g:.1} us, rgb_to_hsv {h:.1} us");
    };
    pool.install(|| run("1 thread", &mut gray, &mut hsv));
    run("global pool", &mut gray, &mut hsv);
    Ok(())
}
