//! Times the corner detectors on a gray frame, one thread and all threads,
//! and (given OpenCV's points) reports the agreement of our top-N corners.
//!
//! Run: `cargo run --release -p imaging --example time_corners -- [gray.png] [cv_points.txt]`
//! (`cv_points.txt`: one `x y` per line from `cv2.goodFeaturesToTrack(gray, 500,
//! 0.01, 10)`); without a path a synthetic 640x480 frame is used.

use imaging::Image;
use imaging::corners::*;
use std::time::Instant;

fn time(name: &str, reps: usize, mut f: impl FnMut()) {
    f();
    let mut best = f64::INFINITY;
    for _ in 0..7 {
        let t = Instant::now();
        for _ in 0..reps {
            f();
        }
        best = best.min(t.elapsed().as_secs_f64() / reps as f64);
    }
    println!("{name:<30} {:9.1} us", best * 1e6);
}

fn run(img: &Image<u8>) {
    let mut map = Image::<f32>::zeros_like(img.as_ref());
    let tp = TensorParams::default();
    time("cornerMinEigenVal 3/3", 20, || {
        corner_min_eigen_val_into(img.as_ref(), map.as_mut(), &tp).unwrap()
    });
    time("cornerHarris 3/3", 20, || {
        corner_harris_into(img.as_ref(), map.as_mut(), &tp, 0.04).unwrap()
    });
    let gp = GoodFeaturesParams::new(500, 0.01, 10.0);
    let mut pts = Vec::new();
    time("goodFeaturesToTrack 500", 20, || {
        pts = good_features_with_response(img.as_ref(), &gp, None, &mut map).unwrap();
    });
    let start: Vec<_> = pts.iter().map(|c| c.pt).collect();
    let sp = SubPixParams::new(5, 5).with_criteria(40, 0.001);
    time("cornerSubPix 11x11 (500 pts)", 20, || {
        let mut p = start.clone();
        corner_sub_pix(img.as_ref(), &mut p, &sp).unwrap();
    });
    time("moravec 3x3", 20, || {
        moravec_into(img.as_ref(), map.as_mut(), &MoravecParams::default()).unwrap()
    });
    time("kitchen_rosenfeld 3", 20, || {
        kitchen_rosenfeld_into(img.as_ref(), map.as_mut(), &CurvatureParams::new(3)).unwrap()
    });
    time("zuniga_haralick 5", 20, || {
        zuniga_haralick_into(img.as_ref(), map.as_mut(), &CurvatureParams::new(5)).unwrap()
    });
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let img = match args.get(1) {
        Some(p) => imaging::io::image_file::load_gray(p)?,
        None => {
            let mut s = 12345u64;
            Image::<u8>::from_fn(640, 480, |x, y| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (((x / 8 + y / 8) % 2) as u32 * 120 + (s >> 59) as u32 * 8) as u8
            })?
        }
    };
    if let Some(theirs) = args.get(2) {
        let text = std::fs::read_to_string(theirs)?;
        let theirs: Vec<imaging::Point2> = text
            .lines()
            .filter_map(|l| {
                let mut it = l.split_whitespace().map(|v| v.parse::<f32>());
                Some(imaging::Point2::new(it.next()?.ok()?, it.next()?.ok()?))
            })
            .collect();
        let ours = good_features_to_track(
            img.as_ref(),
            &GoodFeaturesParams::new(500, 0.01, 10.0),
            None,
        )?;
        let exact = ours.len() == theirs.len() && ours.iter().zip(&theirs).all(|(a, b)| a == b);
        println!(
            "ours {} corners, opencv {}; agreement within 1 px: {:.4}; identical lists: {exact}",
            ours.len(),
            theirs.len(),
            agreement_within(&ours, &theirs, 1.0)
        );
    }
    println!("== 1 thread");
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()?
        .install(|| run(&img));
    println!("== {} threads", rayon::current_num_threads());
    run(&img);
    Ok(())
}
