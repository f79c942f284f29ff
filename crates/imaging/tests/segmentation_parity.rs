//! Parity with recorded reference outputs (tests/fixtures/segmentation/make.py):
//! - `skimage.segmentation.felzenszwalb` (scikit-image 0.26.0): region count
//!   within 15% and Rand index (pairwise label agreement) >= 0.99. Not exact
//!   by design: skimage merges on `w < Int + tau` where the paper and its
//!   reference code use `<=`, breaks weight ties with numpy's unstable
//!   argsort, and smooths in f64 on [0, 1] data (we use f32 on 0..255).
//! - `cv2.pyrMeanShiftFiltering(maxLevel=0)` (OpenCV 5.1.0): exact equality
//!   of the filtered image (the count of differing pixels is printed).

use imaging::segmentation::metrics::{rand_index, region_count};
use imaging::segmentation::{
    FelzenszwalbParams, MeanShiftColor, MeanShiftParams, felzenszwalb, mean_shift_filter,
};
use imaging::{Border, Image, Rgb8};
use serde_json::Value;

fn load() -> Value {
    serde_json::from_str(include_str!("fixtures/segmentation/segmentation.json")).unwrap()
}

fn ints(v: &Value) -> Vec<u64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect()
}

fn rgb(doc: &Value, w: usize, h: usize) -> Image<Rgb8> {
    let d = ints(doc);
    let px = d
        .chunks(3)
        .map(|c| [c[0] as u8, c[1] as u8, c[2] as u8])
        .collect();
    Image::from_vec(w, h, px).unwrap()
}

#[test]
fn felzenszwalb_agrees_with_skimage() {
    let doc = load();
    let f = &doc["felzenszwalb"];
    let (w, h) = (
        f["width"].as_u64().unwrap() as usize,
        f["height"].as_u64().unwrap() as usize,
    );
    let img = rgb(&f["image"], w, h);
    for case in f["cases"].as_array().unwrap() {
        let k = case["scale"].as_f64().unwrap() as f32;
        let sigma = case["sigma"].as_f64().unwrap();
        let min = case["min_size"].as_u64().unwrap() as usize;
        let expect_n = case["n_regions"].as_u64().unwrap() as usize;
        let sk = Image::from_vec(
            w,
            h,
            ints(&case["labels"]).iter().map(|&v| v as u32).collect(),
        )
        .unwrap();
        assert_eq!(region_count(sk.as_ref()), expect_n);
        let p = FelzenszwalbParams::new(sigma, k, min).with_border(Border::Reflect);
        let seg = felzenszwalb(img.as_ref(), &p).unwrap();
        let ri = rand_index(seg.labels.as_ref(), sk.as_ref()).unwrap();
        println!(
            "k {k} sigma {sigma} min {min}: ours {} regions, skimage {expect_n}, Rand index {ri:.5}",
            seg.len()
        );
        let tol = (expect_n as f64 * 0.15).ceil() as usize;
        assert!(
            seg.len().abs_diff(expect_n) <= tol,
            "{} vs {expect_n}",
            seg.len()
        );
        assert!(ri >= 0.99, "Rand index {ri}");
    }
}

#[test]
fn mean_shift_filter_equals_opencv() {
    let doc = load();
    let m = &doc["mean_shift"];
    let (w, h) = (
        m["width"].as_u64().unwrap() as usize,
        m["height"].as_u64().unwrap() as usize,
    );
    let img = rgb(&m["image"], w, h);
    for case in m["cases"].as_array().unwrap() {
        let sp = case["sp"].as_u64().unwrap() as usize;
        let sr = case["sr"].as_f64().unwrap() as f32;
        let expect = rgb(&case["output"], w, h);
        let p = MeanShiftParams::new(sp, sr).with_color(MeanShiftColor::Rgb);
        let out = mean_shift_filter(img.as_ref(), &p).unwrap();
        let diff = out
            .as_slice()
            .iter()
            .zip(expect.as_slice())
            .filter(|(a, b)| a != b)
            .count();
        println!("sp {sp} sr {sr}: {diff} of {} pixels differ", w * h);
        assert_eq!(diff, 0);
    }
}
