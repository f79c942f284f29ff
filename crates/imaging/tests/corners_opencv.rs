//! Parity with OpenCV 5.1.0 on recorded fixtures (tests/fixtures/corners/make.py):
//! cornerMinEigenVal / cornerHarris maps, goodFeaturesToTrack point lists
//! (same points, same order) and cornerSubPix refinements.

use imaging::corners::*;
use imaging::{Image, Point2};
use serde_json::Value;

fn fixtures() -> Value {
    serde_json::from_str(include_str!("fixtures/corners/corners.json")).unwrap()
}

fn floats(v: &Value) -> Vec<f32> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect()
}

fn points(v: &Value) -> Vec<Point2> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| Point2::new(p[0].as_f64().unwrap() as f32, p[1].as_f64().unwrap() as f32))
        .collect()
}

fn image(case: &Value) -> Image<u8> {
    let w = case["width"].as_u64().unwrap() as usize;
    let h = case["height"].as_u64().unwrap() as usize;
    let px = case["pixels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap() as u8)
        .collect();
    Image::from_vec(w, h, px).unwrap()
}

/// Every value within `rel` of the map's largest magnitude.
fn assert_map_close(ours: &Image<f32>, theirs: &[f32], rel: f32, what: &str) {
    let scale = theirs.iter().fold(0f32, |a, v| a.max(v.abs()));
    for (i, (&a, &b)) in ours.as_slice().iter().zip(theirs).enumerate() {
        assert!(
            (a - b).abs() <= rel * scale,
            "{what}: pixel {i}: ours {a} opencv {b} (scale {scale})"
        );
    }
    assert_eq!(ours.as_slice().len(), theirs.len());
}

#[test]
fn response_maps_match_opencv() {
    let fx = fixtures();
    assert_eq!(fx["opencv"], "5.1.0");
    for (name, case) in fx["cases"].as_object().unwrap() {
        let img = image(case);
        let r = corner_min_eigen_val(img.as_ref(), &TensorParams::new(3, 3)).unwrap();
        assert_map_close(
            &r,
            &floats(&case["min_eig_3_3"]),
            1e-5,
            &format!("{name} min_eig 3/3"),
        );
        let r = corner_min_eigen_val(img.as_ref(), &TensorParams::new(5, 5)).unwrap();
        assert_map_close(
            &r,
            &floats(&case["min_eig_5_5"]),
            1e-5,
            &format!("{name} min_eig 5/5"),
        );
        let r = corner_harris(img.as_ref(), &TensorParams::new(3, 3), 0.04).unwrap();
        assert_map_close(
            &r,
            &floats(&case["harris_3_3"]),
            1e-5,
            &format!("{name} harris 3/3"),
        );
        let r = corner_harris(img.as_ref(), &TensorParams::new(2, 7), 0.06).unwrap();
        assert_map_close(
            &r,
            &floats(&case["harris_2_7"]),
            1e-5,
            &format!("{name} harris 2/7"),
        );
    }
}

fn params_of(p: &Value) -> GoodFeaturesParams {
    let mut g = GoodFeaturesParams::new(
        p["maxCorners"].as_u64().unwrap() as usize,
        p["qualityLevel"].as_f64().unwrap(),
        p["minDistance"].as_f64().unwrap(),
    );
    let block = p.get("blockSize").and_then(Value::as_u64).unwrap_or(3) as usize;
    let grad = p.get("gradientSize").and_then(Value::as_u64).unwrap_or(3) as usize;
    g = g.with_tensor(TensorParams::new(block, grad));
    if p.get("useHarrisDetector").and_then(Value::as_bool) == Some(true) {
        g = g.with_harris(p["k"].as_f64().unwrap());
    }
    g
}

#[test]
fn good_features_match_opencv_points_and_order() {
    let fx = fixtures();
    for (name, case) in fx["cases"].as_object().unwrap() {
        let img = image(case);
        let (w, h) = img.dims();
        let left = Image::<u8>::from_fn(w, h, |x, _| if x < w / 2 { 255 } else { 0 }).unwrap();
        for (key, run) in case["gftt"].as_object().unwrap() {
            let p = params_of(&run["params"]);
            let mask = (key == "masked").then(|| left.as_ref());
            let ours = good_features_to_track(img.as_ref(), &p, mask).unwrap();
            let theirs = points(&run["points"]);
            assert_eq!(ours, theirs, "{name}/{key}");
        }
    }
}

#[test]
fn sub_pix_matches_opencv() {
    let fx = fixtures();
    for (name, case) in fx["cases"].as_object().unwrap() {
        let img = image(case);
        let start = points(&case["subpix_start"]);
        for (key, params) in [
            ("subpix_3", SubPixParams::new(3, 3).with_criteria(40, 0.001)),
            (
                "subpix_4_zz1",
                SubPixParams::new(4, 4)
                    .with_zero_zone(1, 1)
                    .with_criteria(10, 0.0),
            ),
        ] {
            let mut ours = start.clone();
            corner_sub_pix(img.as_ref(), &mut ours, &params).unwrap();
            let theirs = points(&case[key]);
            let worst = ours
                .iter()
                .zip(&theirs)
                .map(|(a, b)| a.distance(b))
                .fold(0f32, f32::max);
            // Required 0.05 px; the same iteration agrees to float rounding.
            assert!(worst <= 1e-3, "{name}/{key}: worst {worst}");
        }
    }
}

/// A 211x163 image from an integer formula (blurred 3x3 as OpenCV): large
/// enough for the parallel selection path, and periodic, so some responses
/// are mathematically tied (mirror-image neighbourhoods). Ours are then
/// exactly equal and ordered by address (OpenCV's comparator), while
/// OpenCV's differ in the last bit by its rounding order; so the lists must
/// be equal up to the order of exactly tied responses: the same points, and
/// at every rank both points have the same response in our map.
#[test]
fn good_features_match_opencv_on_a_larger_periodic_image() {
    let fx = fixtures();
    let case = &fx["formula"];
    let (w, h) = (211, 163);
    let raw = Image::<u8>::from_fn(w, h, |x, y| {
        (((x * 37 + y * 91 + x * y) % 251) / 4 * 4) as u8
    })
    .unwrap();
    let p = imaging::filter::GaussianParams::new(0.0).with_ksize(3, 3);
    let img = imaging::filter::gaussian_blur(raw.as_ref(), &p).unwrap();
    let sum: u64 = img.as_slice().iter().map(|&v| v as u64).sum();
    assert_eq!(
        sum,
        case["blurred_sum"].as_u64().unwrap(),
        "input differs from the fixture's"
    );
    let resp = corner_min_eigen_val(img.as_ref(), &TensorParams::default()).unwrap();
    let key = |p: &Point2| (p.y as usize, p.x as usize);
    for (name, params) in [
        ("a", GoodFeaturesParams::new(300, 0.01, 5.0)),
        ("b", GoodFeaturesParams::new(0, 0.05, 0.0)),
    ] {
        let theirs = points(&case[name]);
        let mut swapped = 0;
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let ours =
                pool.install(|| good_features_to_track(img.as_ref(), &params, None).unwrap());
            assert_eq!(ours.len(), theirs.len(), "{name}");
            let (mut a, mut b) = (ours.clone(), theirs.clone());
            a.sort_by_key(key);
            b.sort_by_key(key);
            assert_eq!(a, b, "{name}: different point sets");
            swapped = 0;
            for (o, t) in ours.iter().zip(&theirs) {
                if o != t {
                    swapped += 1;
                    let (ro, rt) = (
                        resp.get(o.x as usize, o.y as usize),
                        resp.get(t.x as usize, t.y as usize),
                    );
                    assert_eq!(ro, rt, "{name}: {o:?} vs {t:?} are not tied");
                }
            }
        }
        println!(
            "{name}: {} corners, {swapped} ranks differ only by tie order",
            theirs.len()
        );
    }
}
