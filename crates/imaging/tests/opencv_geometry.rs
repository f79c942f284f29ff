//! Parity with OpenCV for pyramids, warps, remap, resize and integral images.
//!
//! Expected outputs were recorded by `tests/fixtures/geometry/make.py` with
//! OpenCV (version in the fixture's `cv2_version`, 5.1.0) on a 31x23 image that
//! is half noise, half smooth. Pyramids, warps, remaps and integrals must be
//! identical; resize within one level in under 1% of the pixels (OpenCV's
//! scalar tail columns round differently from its vectors).

use imaging::integral::{IntegralImage, integral};
use imaging::pyramid::{pyr_down, pyr_up};
use imaging::resize::resize_bilinear;
use imaging::sample::Interpolation;
use imaging::warp::{Affine, Homography, WarpBorder, remap, warp, warp_inverse_into};
use imaging::{Image, Rect};
use serde_json::Value;

fn fixture() -> Value {
    let text = include_str!("fixtures/geometry/geometry.json");
    serde_json::from_str(text).expect("fixture parses")
}

fn image_f64(v: &Value) -> (usize, usize, Vec<f64>) {
    let w = v["w"].as_u64().unwrap() as usize;
    let h = v["h"].as_u64().unwrap() as usize;
    let d = v["data"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    (w, h, d)
}

fn to_u8(v: &Value) -> Image<u8> {
    let (w, h, d) = image_f64(v);
    Image::from_vec(w, h, d.into_iter().map(|x| x as u8).collect()).unwrap()
}

fn to_f32(v: &Value) -> Image<f32> {
    let (w, h, d) = image_f64(v);
    Image::from_vec(w, h, d.into_iter().map(|x| x as f32).collect()).unwrap()
}

fn floats(v: &Value) -> Vec<f32> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect()
}

fn interp(c: &Value) -> Interpolation {
    match c["interp"].as_str().unwrap() {
        "nearest" => Interpolation::Nearest,
        "linear" => Interpolation::Bilinear,
        "cubic" => Interpolation::bicubic(),
        other => panic!("unknown interp {other}"),
    }
}

fn border<P: Copy>(c: &Value, cval: P) -> WarpBorder<P> {
    match c["border"].as_str().unwrap() {
        "constant" => WarpBorder::Constant(cval),
        "replicate" => WarpBorder::Replicate,
        other => panic!("unknown border {other}"),
    }
}

fn affine(c: &Value) -> Affine {
    let m: Vec<f64> = c["m"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    Affine::new([[m[0], m[1], m[2]], [m[3], m[4], m[5]]])
}

fn maps(c: &Value) -> (Image<f32>, Image<f32>) {
    let (w, h) = (
        c["mw"].as_u64().unwrap() as usize,
        c["mh"].as_u64().unwrap() as usize,
    );
    (
        Image::from_vec(w, h, floats(&c["map_x"])).unwrap(),
        Image::from_vec(w, h, floats(&c["map_y"])).unwrap(),
    )
}

/// (max |diff|, count of differing pixels).
fn diff_u8(a: &Image<u8>, b: &Image<u8>) -> (i32, usize) {
    assert_eq!(a.dims(), b.dims());
    let mut m = 0;
    let mut n = 0;
    for (p, q) in a.as_slice().iter().zip(b.as_slice()) {
        let d = (*p as i32 - *q as i32).abs();
        m = m.max(d);
        n += (d != 0) as usize;
    }
    (m, n)
}

fn diff_f32(a: &Image<f32>, b: &Image<f32>) -> (f32, f32) {
    assert_eq!(a.dims(), b.dims());
    let mut m = 0f32;
    let mut s = 0f32;
    for (p, q) in a.as_slice().iter().zip(b.as_slice()) {
        m = m.max((p - q).abs());
        s += (p - q).abs();
    }
    (m, s / a.as_slice().len() as f32)
}

#[test]
fn all_cases_match_opencv() {
    let fx = fixture();
    assert_eq!(fx["cv2_version"].as_str(), Some("5.1.0"));
    let src = to_u8(&fx["src"]);
    let srcf = to_f32(&fx["srcf"]);
    let mut checked = 0;
    let mut failures: Vec<String> = Vec::new();
    macro_rules! check {
        ($cond:expr, $($fmt:tt)*) => {
            let ok: bool = $cond;
            if !ok {
                failures.push(format!($($fmt)*));
            }
        };
    }
    for c in fx["cases"].as_array().unwrap() {
        let name = c["name"].as_str().unwrap();
        let op = c["op"].as_str().unwrap();
        let cval = c["cval"].as_u64().unwrap_or(0) as u8;
        match op {
            "pyr_down" | "pyr_up" => {
                let (w, h) = (
                    c["sw"].as_u64().unwrap() as usize,
                    c["sh"].as_u64().unwrap() as usize,
                );
                let v = src.view(Rect::new(0, 0, w, h)).unwrap();
                let got = if op == "pyr_down" {
                    pyr_down(v)
                } else {
                    pyr_up(v)
                }
                .unwrap();
                let (m, n) = diff_u8(&got, &to_u8(c));
                check!(
                    n == 0,
                    "{name}: pyramids must be exact for u8: max {m}, {n} differ"
                );
            }
            "pyr_down_f32" => {
                let (m, _) = diff_f32(&pyr_down(srcf.as_ref()).unwrap(), &to_f32(c));
                check!(m < 1e-3, "{name}: {m}");
            }
            "warp_affine" | "warp_affine_inverse" | "warp_perspective" => {
                let want = to_u8(c);
                let dims = want.dims();
                let (it, b) = (interp(c), border(c, cval));
                let got = match op {
                    "warp_affine" => warp(src.as_ref(), &affine(c), dims, it, b).unwrap(),
                    "warp_affine_inverse" => {
                        let mut d = Image::new(dims.0, dims.1).unwrap();
                        warp_inverse_into(src.as_ref(), d.as_mut(), &affine(c), it, b).unwrap();
                        d
                    }
                    _ => {
                        let m: Vec<f64> = c["m"]
                            .as_array()
                            .unwrap()
                            .iter()
                            .map(|x| x.as_f64().unwrap())
                            .collect();
                        let h = Homography::new([
                            [m[0], m[1], m[2]],
                            [m[3], m[4], m[5]],
                            [m[6], m[7], m[8]],
                        ]);
                        warp(src.as_ref(), &h, dims, it, b).unwrap()
                    }
                };
                let (m, n) = diff_u8(&got, &want);
                // OpenCV 5.1 also uses exact positions and f32 blending: on this
                // fixture every pixel is identical (the spec asks for within one
                // level; a rounding tie could flip one pixel by 1 in general).
                check!(n == 0, "{name}: max {m}, {n} differ");
            }
            "warp_affine_f32" => {
                let want = to_f32(c);
                let got = warp(
                    srcf.as_ref(),
                    &affine(c),
                    want.dims(),
                    interp(c),
                    WarpBorder::Replicate,
                )
                .unwrap();
                let (m, mean) = diff_f32(&got, &want);
                check!(m < 1e-3 && mean < 1e-4, "{name}: max {m}, mean {mean}");
            }
            "remap" | "remap_f32" => {
                let (mx, my) = maps(c);
                if op == "remap" {
                    let want = to_u8(c);
                    let got = remap(
                        src.as_ref(),
                        mx.as_ref(),
                        my.as_ref(),
                        interp(c),
                        border(c, cval),
                    )
                    .unwrap();
                    let (m, n) = diff_u8(&got, &want);
                    check!(
                        (m, n) == (0, 0),
                        "{name}: remap must be exact: max {m}, {n} differ"
                    );
                } else {
                    let want = to_f32(c);
                    let got = remap(
                        srcf.as_ref(),
                        mx.as_ref(),
                        my.as_ref(),
                        interp(c),
                        WarpBorder::Replicate,
                    )
                    .unwrap();
                    let (m, mean) = diff_f32(&got, &want);
                    check!(m < 1e-3 && mean < 1e-4, "{name}: max {m}, mean {mean}");
                }
            }
            "resize" => {
                let want = to_u8(c);
                let got = resize_bilinear(src.as_ref(), want.width(), want.height()).unwrap();
                let (m, n) = diff_u8(&got, &want);
                // OpenCV's vector rounding everywhere; its scalar tail columns
                // round differently: one level, in under 1% of the pixels.
                check!(
                    m <= 1 && n * 100 <= want.as_slice().len(),
                    "{name}: max {m}, {n} differ"
                );
            }
            "resize_f32" => {
                let want = to_f32(c);
                let got = resize_bilinear(srcf.as_ref(), want.width(), want.height()).unwrap();
                let (m, _) = diff_f32(&got, &want);
                check!(m < 1e-3, "{name}: max {m}");
            }
            "integral_sum" => {
                let want = to_f32(c).map(|v| v as u32);
                check!(integral(src.as_ref()).unwrap() == want, "{name}");
            }
            "integral_sq" => {
                let (_, _, want) = image_f64(c);
                let mut ii = IntegralImage::new();
                ii.compute(src.as_ref()).unwrap();
                check!(ii.sq_table().as_slice() == &want[..], "{name}");
            }
            other => panic!("unknown op {other}"),
        }
        checked += 1;
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert_eq!(checked, 38);
}
