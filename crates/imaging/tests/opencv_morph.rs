//! Parity with OpenCV 5.1.0 (fixtures recorded by tests/fixtures/morph/make.py):
//! structuring elements, erode/dilate/open/close/gradient/top-hat/black-hat,
//! connectedComponentsWithStats, moments and HuMoments.

use imaging::Image;
use imaging::components::{Connectivity, connected_components};
use imaging::moments::{Moments, hu_moments, moments, moments_f32};
use imaging::morphology::{ElementShape, MorphOp, StructuringElement, morphology_ex};
use serde_json::Value;

fn fixture() -> Value {
    let text = include_str!("fixtures/morph/morph.json");
    serde_json::from_str(text).expect("valid fixture json")
}

fn shape(name: &str) -> ElementShape {
    match name {
        "rect" => ElementShape::Rect,
        "ellipse" => ElementShape::Ellipse,
        "cross" => ElementShape::Cross,
        other => panic!("unknown shape {other}"),
    }
}

fn usize_of(v: &Value) -> usize {
    v.as_u64().expect("integer") as usize
}

fn image_u8(v: &Value) -> Image<u8> {
    let data = v["data"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_u64().unwrap() as u8)
        .collect();
    Image::from_vec(usize_of(&v["width"]), usize_of(&v["height"]), data).unwrap()
}

fn image_f32(v: &Value) -> Image<f32> {
    let data = v["data"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_f64().unwrap() as f32)
        .collect();
    Image::from_vec(usize_of(&v["width"]), usize_of(&v["height"]), data).unwrap()
}

fn element_of(c: &Value) -> StructuringElement {
    let a = c["anchor"].as_array().unwrap();
    StructuringElement::with_anchor(
        shape(c["shape"].as_str().unwrap()),
        usize_of(&c["width"]),
        usize_of(&c["height"]),
        (usize_of(&a[0]), usize_of(&a[1])),
    )
    .unwrap()
}

#[test]
fn structuring_elements_match_get_structuring_element() {
    let fx = fixture();
    let cases = fx["elements"].as_array().unwrap();
    assert!(cases.len() > 100);
    for c in cases {
        let e = element_of(c);
        let want: Vec<u8> = c["mask"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap() as u8)
            .collect();
        assert_eq!(e.mask(), &want[..], "element {c:?}");
    }
}

fn op_of(name: &str) -> MorphOp {
    match name {
        "erode" => MorphOp::Erode,
        "dilate" => MorphOp::Dilate,
        "open" => MorphOp::Open,
        "close" => MorphOp::Close,
        "gradient" => MorphOp::Gradient,
        "tophat" => MorphOp::TopHat,
        "blackhat" => MorphOp::BlackHat,
        other => panic!("unknown op {other}"),
    }
}

#[test]
fn morphology_matches_morphology_ex() {
    let fx = fixture();
    let gray = image_u8(&fx["gray"]);
    let binary = image_u8(&fx["binary"]);
    let flt = image_f32(&fx["float"]);
    let mut checked = 0;
    for c in fx["morph"].as_array().unwrap() {
        let e = element_of(c);
        let op = op_of(c["op"].as_str().unwrap());
        let it = usize_of(&c["iterations"]);
        let out = c["out"].as_array().unwrap();
        let what = format!(
            "{} {} {}x{} anchor {} {} x{}",
            c["src"], c["shape"], c["width"], c["height"], c["anchor"], c["op"], it
        );
        match c["src"].as_str().unwrap() {
            "float" => {
                let got = morphology_ex(flt.as_ref(), op, &e, it).unwrap();
                let want: Vec<f32> = out.iter().map(|v| v.as_f64().unwrap() as f32).collect();
                assert_eq!(got.as_slice(), &want[..], "{what}");
            }
            name => {
                let src = if name == "gray" { &gray } else { &binary };
                let got = morphology_ex(src.as_ref(), op, &e, it).unwrap();
                let want: Vec<u8> = out.iter().map(|v| v.as_u64().unwrap() as u8).collect();
                assert_eq!(got.as_slice(), &want[..], "{what}");
            }
        }
        checked += 1;
    }
    assert!(checked > 200, "only {checked} cases");
}

#[test]
fn connected_components_match_opencv() {
    let fx = fixture();
    let src = image_u8(&fx["cc_src"]);
    for c in fx["cc"].as_array().unwrap() {
        let conn = if usize_of(&c["connectivity"]) == 4 {
            Connectivity::Four
        } else {
            Connectivity::Eight
        };
        let cc = connected_components(src.as_ref(), conn).unwrap();
        let n = usize_of(&c["n"]);
        assert!(n > 10, "fixture should have many blobs");
        assert_eq!(cc.count() + 1, n, "{conn:?} count");
        let labels: Vec<u32> = c["labels"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap() as u32)
            .collect();
        assert_eq!(cc.labels.as_slice(), &labels[..], "{conn:?} labels");
        let stats = c["stats"].as_array().unwrap();
        let cents = c["centroids"].as_array().unwrap();
        for (l, s) in cc.stats.iter().enumerate() {
            let row: Vec<usize> = stats[l + 1]
                .as_array()
                .unwrap()
                .iter()
                .map(usize_of)
                .collect();
            assert_eq!(
                [s.bbox.x, s.bbox.y, s.bbox.width, s.bbox.height, s.area],
                [row[0], row[1], row[2], row[3], row[4]],
                "{conn:?} label {}",
                l + 1
            );
            let cxy = cents[l + 1].as_array().unwrap();
            assert!((s.centroid_x - cxy[0].as_f64().unwrap()).abs() < 1e-9);
            assert!((s.centroid_y - cxy[1].as_f64().unwrap()).abs() < 1e-9);
        }
    }
}

fn moments_vec(m: &Moments) -> [f64; 24] {
    [
        m.m00, m.m10, m.m01, m.m20, m.m11, m.m02, m.m30, m.m21, m.m12, m.m03, m.mu20, m.mu11,
        m.mu02, m.mu30, m.mu21, m.mu12, m.mu03, m.nu20, m.nu11, m.nu02, m.nu30, m.nu21, m.nu12,
        m.nu03,
    ]
}

#[test]
fn moments_and_hu_match_opencv() {
    let fx = fixture();
    let gray = image_u8(&fx["gray"]);
    let mask = image_u8(&fx["shape_mask"]);
    let flt = image_f32(&fx["float_pos"]);
    for c in fx["moments"].as_array().unwrap() {
        let binary = c["binary"].as_bool().unwrap();
        let m = match c["src"].as_str().unwrap() {
            "gray" => moments(gray.as_ref(), binary),
            "shape_mask" => moments(mask.as_ref(), binary),
            _ => moments_f32(flt.as_ref()),
        };
        let want: Vec<f64> = c["moments"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let got = moments_vec(&m);
        // Central moments lose digits to cancellation in both implementations;
        // compare against the size of the terms they are computed from.
        let scale = [
            1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, want[3], want[4], want[5], want[6],
            want[7], want[8], want[9], 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0,
        ];
        for (k, ((&g, &w), &s)) in got.iter().zip(&want).zip(&scale).enumerate() {
            let tol = 1e-10 * w.abs().max(s.abs()) + 1e-12;
            assert!((g - w).abs() <= tol, "{c:?} moment {k}: {g} vs {w}");
        }
        let hu = hu_moments(&m);
        for (k, (&g, w)) in hu.iter().zip(c["hu"].as_array().unwrap()).enumerate() {
            let w = w.as_f64().unwrap();
            assert!(
                (g - w).abs() <= 1e-7 * w.abs() + 1e-14,
                "{} hu[{k}]: {g} vs {w}",
                c["src"]
            );
        }
    }
}

#[test]
fn connected_components_match_opencv_on_a_vga_mask() {
    let fx = fixture();
    let png = image::open(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/morph/cc_big.png"
    ))
    .expect("fixture png");
    let src = imaging::interop::from_dynamic_gray(&png).unwrap();
    assert_eq!(src.dims(), (640, 480));
    for c in fx["cc_big"].as_array().unwrap() {
        let conn = if usize_of(&c["connectivity"]) == 4 {
            Connectivity::Four
        } else {
            Connectivity::Eight
        };
        let cc = connected_components(src.as_ref(), conn).unwrap();
        assert_eq!(cc.count() + 1, usize_of(&c["n"]), "{conn:?}");
        let checksum: u64 = cc
            .labels
            .as_slice()
            .iter()
            .enumerate()
            .map(|(i, &l)| u64::from(l) * (i as u64 % 1_000_003))
            .sum();
        assert_eq!(checksum, c["checksum"].as_u64().unwrap(), "{conn:?} labels");
        let stats = c["stats"].as_array().unwrap();
        let cents = c["centroids"].as_array().unwrap();
        for (l, s) in cc.stats.iter().enumerate() {
            let row: Vec<usize> = stats[l + 1]
                .as_array()
                .unwrap()
                .iter()
                .map(usize_of)
                .collect();
            assert_eq!(
                [s.bbox.x, s.bbox.y, s.bbox.width, s.bbox.height, s.area],
                [row[0], row[1], row[2], row[3], row[4]]
            );
            let cxy = cents[l + 1].as_array().unwrap();
            assert!((s.centroid_x - cxy[0].as_f64().unwrap()).abs() < 1e-9);
            assert!((s.centroid_y - cxy[1].as_f64().unwrap()).abs() < 1e-9);
        }
    }
}
