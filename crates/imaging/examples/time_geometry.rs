//! Times the geometry kernels on a 640x480 gray frame, one thread and all
//! threads. Compare with `crates/imaging/examples/time_geometry.py` (cv2).
//!
//! `cargo run --release -p imaging --example time_geometry`

use imaging::Image;
use imaging::integral::IntegralImage;
use imaging::pyramid::{GaussianPyramid, pyr_down_into, pyr_up_into};
use imaging::resize::resize_bilinear_into;
use imaging::sample::Interpolation;
use imaging::warp::{Affine, Similarity, WarpBorder, remap_into, warp_into};
use std::time::Instant;

/// Minimum wall time over `reps` runs, in microseconds: on a shared, loaded
/// machine the minimum is the least disturbed run (medians mostly measure
/// the other workers).
fn median_us(reps: usize, mut f: impl FnMut()) -> f64 {
    f();
    (0..reps)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e6
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (w, h) = (640usize, 480usize);
    let mut s = 1u32;
    let src = Image::<u8>::from_fn(w, h, |x, y| {
        s ^= s << 13;
        s ^= s >> 17;
        s ^= s << 5;
        ((x * 3 + y * 5) as u32 / 4 + (s >> 28)) as u8
    })?;
    let srcf = src.map(|p| p as f32);
    // Rotation by 5 degrees and scale 0.93 about the centre, as float maps.
    let (a, sc) = (5f64.to_radians(), 0.93);
    let (cx, cy) = (w as f64 / 2.0, h as f64 / 2.0);
    let mx = Image::<f32>::from_fn(w, h, |x, y| {
        (sc * (a.cos() * (x as f64 - cx) - a.sin() * (y as f64 - cy)) + cx) as f32
    })?;
    let my = Image::<f32>::from_fn(w, h, |x, y| {
        (sc * (a.sin() * (x as f64 - cx) + a.cos() * (y as f64 - cy)) + cy) as f32
    })?;
    let m = Affine::from(Similarity::about(cx, cy, 1.0 / sc, -a));
    let mut down = Image::<u8>::new(w / 2, h / 2)?;
    let mut downf = Image::<f32>::new(w / 2, h / 2)?;
    let mut up = Image::<u8>::new(2 * w, 2 * h)?;
    let mut out = Image::<u8>::new(w, h)?;
    let mut small = Image::<u8>::new(w * 2 / 3, h * 2 / 3)?;
    let mut pyr = GaussianPyramid::<f32>::new();
    let mut ii = IntegralImage::new();
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let reps = 200;
    let mut run = |label: &str| {
        let r = [
            (
                "pyr_down_u8",
                median_us(reps, || pyr_down_into(src.as_ref(), down.as_mut()).unwrap()),
            ),
            (
                "pyr_down_f32",
                median_us(reps, || {
                    pyr_down_into(srcf.as_ref(), downf.as_mut()).unwrap()
                }),
            ),
            (
                "pyr_up_u8",
                median_us(reps, || pyr_up_into(src.as_ref(), up.as_mut()).unwrap()),
            ),
            (
                "remap_linear_u8",
                median_us(reps, || {
                    remap_into(
                        src.as_ref(),
                        out.as_mut(),
                        mx.as_ref(),
                        my.as_ref(),
                        Interpolation::Bilinear,
                        WarpBorder::Constant(0),
                    )
                    .unwrap()
                }),
            ),
            (
                "warp_affine_linear_u8",
                median_us(reps, || {
                    warp_into(
                        src.as_ref(),
                        out.as_mut(),
                        &m,
                        Interpolation::Bilinear,
                        WarpBorder::Constant(0),
                    )
                    .unwrap()
                }),
            ),
            (
                "resize_linear_u8",
                median_us(reps, || {
                    resize_bilinear_into(src.as_ref(), small.as_mut()).unwrap()
                }),
            ),
            (
                "integral_sum_sq_u8",
                median_us(reps, || ii.compute(src.as_ref()).unwrap()),
            ),
            (
                "pyramid4_f32",
                median_us(reps, || pyr.build(srcf.as_ref(), 4, 8).unwrap()),
            ),
        ];
        for (name, us) in r {
            println!("{label:8} {name:24} {us:9.1} us");
        }
    };
    one.install(|| run("1thread"));
    run("all");
    Ok(())
}
