//! Parity with OpenCV 5.1.0 on recorded fixtures (tests/fixtures/filters/make.py).
//!
//! Tolerances, stated per operation:
//! - 8-bit Gaussian (gray and RGB), box, median (3/5/7/9, gray and RGB), Sobel,
//!   Scharr, Laplacian (`i16`), Otsu level: EXACT equality.
//! - Canny: exact edge maps required (the count of differing pixels is printed).
//! - float Gaussian / Sobel / median: within 1e-3 absolute (values up to ~100).

use imaging::edges::{self, CannyParams, GradientNorm};
use imaging::filter::{self, GaussianParams};
use imaging::threshold;
use imaging::{Border, Image};
use serde_json::Value;

fn load() -> Value {
    let text = include_str!("fixtures/filters/opencv_filters.json");
    serde_json::from_str(text).unwrap()
}

fn border(v: &Value) -> Border {
    match v.as_str().unwrap() {
        "Replicate" => Border::Replicate,
        "Reflect101" => Border::Reflect101,
        "Reflect" => Border::Reflect,
        "Zero" => Border::Zero,
        b => panic!("unknown border {b}"),
    }
}

fn gray(doc: &Value, name: &str) -> Image<u8> {
    let im = &doc["images"][name];
    let s = im["shape"].as_array().unwrap();
    let (h, w) = (
        s[0].as_u64().unwrap() as usize,
        s[1].as_u64().unwrap() as usize,
    );
    let data = im["data"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap() as u8)
        .collect();
    Image::from_vec(w, h, data).unwrap()
}

fn rgb(doc: &Value) -> Image<[u8; 3]> {
    let im = &doc["images"]["rgb"];
    let s = im["shape"].as_array().unwrap();
    let (h, w) = (
        s[0].as_u64().unwrap() as usize,
        s[1].as_u64().unwrap() as usize,
    );
    let d: Vec<u8> = im["data"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap() as u8)
        .collect();
    Image::from_vec(w, h, d.chunks(3).map(|c| [c[0], c[1], c[2]]).collect()).unwrap()
}

fn gray_f(doc: &Value, name: &str) -> Image<f32> {
    let im = &doc["images_f32"][name];
    let s = im["shape"].as_array().unwrap();
    let (h, w) = (
        s[0].as_u64().unwrap() as usize,
        s[1].as_u64().unwrap() as usize,
    );
    let data = im["data"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap() as f32)
        .collect();
    Image::from_vec(w, h, data).unwrap()
}

fn expected_i64(case: &Value) -> Vec<i64> {
    case["output"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_i64().unwrap())
        .collect()
}
fn expected_f64(case: &Value) -> Vec<f64> {
    case["output"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

fn gauss_params(p: &Value) -> GaussianParams {
    let ks = p["ksize"].as_array().unwrap();
    let (kw, kh) = (
        ks[0].as_u64().unwrap() as usize,
        ks[1].as_u64().unwrap() as usize,
    );
    let mut g = GaussianParams::new(p["sigma"].as_f64().unwrap()).with_border(border(&p["border"]));
    if kw > 0 {
        g = g.with_ksize(kw, kh);
    }
    g
}

fn cases<'a>(doc: &'a Value, op: &str) -> Vec<&'a Value> {
    let v: Vec<_> = doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["op"] == op)
        .collect();
    assert!(!v.is_empty(), "no fixture cases for {op}");
    v
}

fn assert_exact(got: Vec<i64>, case: &Value) {
    let want = expected_i64(case);
    assert_eq!(got.len(), want.len(), "output size in {}", case["params"]);
    let diff = got.iter().zip(&want).filter(|(a, b)| a != b).count();
    let maxd = got
        .iter()
        .zip(&want)
        .map(|(a, b)| (a - b).abs())
        .max()
        .unwrap();
    assert_eq!(
        diff, 0,
        "{} differing pixels (max |diff| {maxd}) in {}",
        diff, case["params"]
    );
}

#[test]
fn gaussian_u8_is_bit_exact() {
    let doc = load();
    for c in cases(&doc, "gaussian") {
        let img = gray(&doc, c["input"].as_str().unwrap());
        let out = filter::gaussian_blur(img.as_ref(), &gauss_params(&c["params"])).unwrap();
        assert_exact(out.as_slice().iter().map(|&v| v as i64).collect(), c);
    }
    for c in cases(&doc, "gaussian_rgb") {
        let out = filter::gaussian_blur(rgb(&doc).as_ref(), &gauss_params(&c["params"])).unwrap();
        assert_exact(
            imaging::pixel::channels(out.as_slice())
                .iter()
                .map(|&v| v as i64)
                .collect(),
            c,
        );
    }
}

#[test]
fn gaussian_f32_within_1e3() {
    let doc = load();
    for c in cases(&doc, "gaussian_f32") {
        let img = gray_f(&doc, "random_f");
        let out = filter::gaussian_blur_f32(img.as_ref(), &gauss_params(&c["params"])).unwrap();
        for (a, b) in out.as_slice().iter().zip(expected_f64(c)) {
            assert!(
                (*a as f64 - b).abs() < 1e-3,
                "{a} vs {b} in {}",
                c["params"]
            );
        }
    }
}

#[test]
fn box_u8_is_exact() {
    let doc = load();
    for c in cases(&doc, "box") {
        let img = gray(&doc, c["input"].as_str().unwrap());
        let ks = c["params"]["ksize"].as_array().unwrap();
        let out = filter::box_filter(
            img.as_ref(),
            ks[0].as_u64().unwrap() as usize,
            ks[1].as_u64().unwrap() as usize,
            border(&c["params"]["border"]),
        )
        .unwrap();
        assert_exact(out.as_slice().iter().map(|&v| v as i64).collect(), c);
    }
}

#[test]
fn median_is_exact() {
    let doc = load();
    for c in cases(&doc, "median") {
        let img = gray(&doc, c["input"].as_str().unwrap());
        let k = c["params"]["ksize"].as_u64().unwrap() as usize;
        let out = filter::median_blur(img.as_ref(), k, Border::Replicate).unwrap();
        assert_exact(out.as_slice().iter().map(|&v| v as i64).collect(), c);
    }
    for c in cases(&doc, "median_rgb") {
        let k = c["params"]["ksize"].as_u64().unwrap() as usize;
        let out = filter::median_blur(rgb(&doc).as_ref(), k, Border::Replicate).unwrap();
        assert_exact(
            imaging::pixel::channels(out.as_slice())
                .iter()
                .map(|&v| v as i64)
                .collect(),
            c,
        );
    }
    for c in cases(&doc, "median_f32") {
        let k = c["params"]["ksize"].as_u64().unwrap() as usize;
        let out =
            filter::median_blur(gray_f(&doc, "random_f").as_ref(), k, Border::Replicate).unwrap();
        for (a, b) in out.as_slice().iter().zip(expected_f64(c)) {
            assert!((*a as f64 - b).abs() < 1e-3);
        }
    }
}

#[test]
fn derivatives_are_exact() {
    let doc = load();
    for c in cases(&doc, "sobel") {
        let p = &c["params"];
        let img = gray(&doc, c["input"].as_str().unwrap());
        let u = |k: &str| p[k].as_u64().unwrap() as usize;
        let out = edges::sobel(
            img.as_ref(),
            u("dx"),
            u("dy"),
            u("ksize"),
            border(&p["border"]),
        )
        .unwrap();
        assert_exact(out.as_slice().iter().map(|&v| v as i64).collect(), c);
    }
    for c in cases(&doc, "scharr") {
        let p = &c["params"];
        let img = gray(&doc, c["input"].as_str().unwrap());
        let u = |k: &str| p[k].as_u64().unwrap() as usize;
        let out = edges::scharr(img.as_ref(), u("dx"), u("dy"), border(&p["border"])).unwrap();
        assert_exact(out.as_slice().iter().map(|&v| v as i64).collect(), c);
    }
    for c in cases(&doc, "laplacian") {
        let p = &c["params"];
        let img = gray(&doc, c["input"].as_str().unwrap());
        let out = edges::laplacian(
            img.as_ref(),
            p["ksize"].as_u64().unwrap() as usize,
            border(&p["border"]),
        )
        .unwrap();
        assert_exact(out.as_slice().iter().map(|&v| v as i64).collect(), c);
    }
    for c in cases(&doc, "sobel_f32") {
        let p = &c["params"];
        let out = edges::sobel_f32(
            gray_f(&doc, "random_f").as_ref(),
            1,
            0,
            3,
            border(&p["border"]),
        )
        .unwrap();
        for (a, b) in out.as_slice().iter().zip(expected_f64(c)) {
            assert!((*a as f64 - b).abs() < 1e-3);
        }
    }
}

#[test]
fn canny_edge_maps_match() {
    let doc = load();
    let (mut total, mut differ) = (0usize, 0usize);
    for c in cases(&doc, "canny") {
        let p = &c["params"];
        let img = gray(&doc, c["input"].as_str().unwrap());
        let norm = if p["l2"].as_bool().unwrap() {
            GradientNorm::L2
        } else {
            GradientNorm::L1
        };
        let params = CannyParams::new(p["low"].as_f64().unwrap(), p["high"].as_f64().unwrap())
            .with_norm(norm);
        let out = edges::canny(img.as_ref(), &params).unwrap();
        let want = expected_i64(c);
        assert_eq!(want.len(), out.as_slice().len());
        let d = out
            .as_slice()
            .iter()
            .zip(&want)
            .filter(|(a, b)| **a as i64 != **b)
            .count();
        total += want.len();
        differ += d;
        assert_eq!(d, 0, "canny {} {}", c["input"], p);
    }
    assert!(total > 0);
    println!("canny agreement: {} of {} pixels differ", differ, total);
}

#[test]
fn otsu_level_matches() {
    let doc = load();
    for c in cases(&doc, "otsu") {
        let img = gray(&doc, c["input"].as_str().unwrap());
        assert_eq!(
            threshold::otsu_level(img.as_ref()) as f64,
            c["value"].as_f64().unwrap(),
            "{}",
            c["input"]
        );
    }
}
