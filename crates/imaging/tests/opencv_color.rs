//! Colour conversion and back-projection against OpenCV outputs recorded by
//! `fixtures/color/make.py` (OpenCV 5.1.0), plus property tests of the
//! colour and drawing kernels.

use imaging::color::*;
use imaging::histogram::{Binning, Histogram, back_project_u8, histogram};
use imaging::{Image, Rgb8, RgbF32};
use proptest::prelude::*;
use serde_json::Value;

struct Fixture {
    v: Value,
    w: usize,
    h: usize,
}

impl Fixture {
    fn load() -> Fixture {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/fixtures/color/color.json"
        );
        let v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        assert_eq!(v["opencv"], "5.1.0");
        let (w, h) = (
            v["width"].as_u64().unwrap() as usize,
            v["height"].as_u64().unwrap() as usize,
        );
        Fixture { v, w, h }
    }
    fn ints(&self, k: &str) -> Vec<u8> {
        self.v[k]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().unwrap() as u8)
            .collect()
    }
    fn floats(&self, k: &str) -> Vec<f32> {
        self.v[k]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap() as f32)
            .collect()
    }
    fn rgb(&self, k: &str) -> Image<Rgb8> {
        let d = self.ints(k);
        Image::from_vec(
            self.w,
            self.h,
            d.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
        )
        .unwrap()
    }
    fn rgbf(&self, k: &str) -> Vec<RgbF32> {
        self.floats(k)
            .chunks(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect()
    }
    fn gray(&self, k: &str) -> Image<u8> {
        Image::from_vec(self.w, self.h, self.ints(k)).unwrap()
    }
}

#[test]
fn rgb_to_gray_is_bit_exact() {
    let f = Fixture::load();
    assert_eq!(rgb_to_gray(f.rgb("rgb").as_ref()), f.gray("gray"));
}

#[test]
fn rgb_to_hsv_u8_is_bit_exact() {
    let f = Fixture::load();
    let ours = rgb_to_hsv(f.rgb("rgb").as_ref());
    let cv = f.rgb("hsv");
    for (i, (a, b)) in ours.as_slice().iter().zip(cv.as_slice()).enumerate() {
        assert_eq!(a, b, "pixel {i}: rgb {:?}", f.rgb("rgb").as_slice()[i]);
    }
}

#[test]
fn hsv_to_rgb_u8_matches() {
    let f = Fixture::load();
    let ours = hsv_to_rgb(f.rgb("hsv_in").as_ref());
    let cv = f.rgb("hsv_to_rgb");
    for (i, (a, b)) in ours.as_slice().iter().zip(cv.as_slice()).enumerate() {
        assert_eq!(a, b, "pixel {i}: hsv {:?}", f.rgb("hsv_in").as_slice()[i]);
    }
}

#[test]
fn rgb_to_hsv_f32_matches() {
    let f = Fixture::load();
    let src = imaging::depth::rgb8_to_f32(f.rgb("rgb").as_ref());
    let ours = rgb_to_hsv_f32(src.as_ref());
    for (i, (a, b)) in ours.as_slice().iter().zip(f.rgbf("hsv_f32")).enumerate() {
        // hue within 1e-3 degrees (mod 360), S, V within 1e-6
        let dh = (a[0] - b[0]).abs();
        assert!(dh.min(360.0 - dh) < 1e-3, "pixel {i}: {a:?} vs {b:?}");
        assert!(
            (a[1] - b[1]).abs() < 1e-6 && (a[2] - b[2]).abs() < 1e-6,
            "pixel {i}: {a:?} vs {b:?}"
        );
    }
}

#[test]
fn rgb_to_luv_matches() {
    let f = Fixture::load();
    let src = imaging::depth::rgb8_to_f32(f.rgb("rgb").as_ref());
    let ours = rgb_to_luv(src.as_ref());
    let mut worst = 0.0f32;
    for (a, b) in ours.as_slice().iter().zip(f.rgbf("luv_f32")) {
        for k in 0..3 {
            worst = worst.max((a[k] - b[k]).abs());
        }
    }
    assert!(worst < 0.05, "largest L*u*v* difference {worst}");
    let ours8 = rgb8_to_luv8(f.rgb("rgb").as_ref());
    let cv8 = f.rgb("luv_u8");
    for (i, (a, b)) in ours8.as_slice().iter().zip(cv8.as_slice()).enumerate() {
        for k in 0..3 {
            assert!(
                (a[k] as i32 - b[k] as i32).abs() <= 1,
                "pixel {i}: {a:?} vs {b:?}"
            );
        }
    }
}

#[test]
fn hue_histogram_and_back_projection_match_calc_back_project() {
    let f = Fixture::load();
    let hsv = f.rgb("hsv");
    let mask = f.gray("mask");
    let b = Binning::hue(30).unwrap();
    let hist = histogram(hsv.as_ref(), &b, Some(mask.as_ref())).unwrap();
    assert_eq!(hist.values(), f.floats("hue_hist").as_slice());
    // Back-projecting OpenCV's own normalised histogram is bit-exact.
    let cv_norm = Histogram::from_values(&[30], f.floats("hue_hist_norm")).unwrap();
    let bp = back_project_u8(hsv.as_ref(), &b, &cv_norm, 1.0).unwrap();
    assert_eq!(bp, f.gray("hue_backproject"));
    // Our own min-max normalisation agrees within one level.
    let mut ours = hist.clone();
    ours.normalize_min_max(0.0, 255.0);
    for (a, c) in ours.values().iter().zip(cv_norm.values()) {
        assert!((a - c).abs() < 1e-3, "{a} vs {c}");
    }
    let bp = back_project_u8(hsv.as_ref(), &b, &ours, 1.0).unwrap();
    for (a, c) in bp.as_slice().iter().zip(f.ints("hue_backproject")) {
        assert!((*a as i32 - c as i32).abs() <= 1);
    }
}

#[test]
fn hue_saturation_and_rgb_histograms_match_calc_hist() {
    let f = Fixture::load();
    let hsv = f.rgb("hsv");
    let b = Binning::hue_saturation(18, 16).unwrap();
    let hist = histogram(hsv.as_ref(), &b, None).unwrap();
    assert_eq!(hist.values(), f.floats("hs_hist").as_slice());
    let cv_norm = Histogram::from_values(&[18, 16], f.floats("hs_hist_norm")).unwrap();
    assert_eq!(
        back_project_u8(hsv.as_ref(), &b, &cv_norm, 1.0).unwrap(),
        f.gray("hs_backproject")
    );
    let rgb = histogram(
        f.rgb("rgb").as_ref(),
        &Binning::rgb([4, 4, 4]).unwrap(),
        None,
    )
    .unwrap();
    assert_eq!(rgb.values(), f.floats("rgb_hist_4").as_slice());
}

fn rgb_image() -> impl Strategy<Value = Image<Rgb8>> {
    (1usize..12, 1usize..12).prop_flat_map(|(w, h)| {
        proptest::collection::vec(any::<[u8; 3]>(), w * h)
            .prop_map(move |d| Image::from_vec(w, h, d).unwrap())
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn hsv_round_trip_within_one_level(img in rgb_image()) {
        let back = hsv_to_rgb(rgb_to_hsv(img.as_ref()).as_ref());
        // 8-bit HSV quantises hue to 2 degrees, so the error is larger for
        // saturated, bright colours; float HSV must round-trip within 1 level.
        let f = imaging::depth::rgb8_to_f32(img.as_ref());
        let backf = hsv_f32_to_rgb(rgb_to_hsv_f32(f.as_ref()).as_ref());
        for ((a, b), c) in img.as_slice().iter().zip(backf.as_slice()).zip(back.as_slice()) {
            for k in 0..3 {
                prop_assert!((a[k] as f32 - b[k]).abs() <= 1.0, "{a:?} -> {b:?}");
                // hue step of 2 degrees moves a channel by at most 255 * 2 / 60 = 8.5 levels
                prop_assert!((a[k] as i32 - c[k] as i32).abs() <= 9, "{a:?} -> {c:?}");
            }
        }
    }

    #[test]
    fn drawing_never_panics(
        x0 in any::<i64>(), y0 in any::<i64>(), x1 in any::<i64>(), y1 in any::<i64>(),
        small in (-20i64..20, -20i64..20, -20i64..20, -20i64..20),
        r in any::<u32>(), t in 0u32..40, big_t in any::<u32>(),
        bx in any::<f32>(), by in any::<f32>(), bw in any::<f32>(), bh in any::<f32>(),
        text in "[ -~\n]{0,12}", scale in any::<u32>(),
    ) {
        use imaging::draw::*;
        let mut img = Image::<u8>::new(9, 7).unwrap();
        for (p0, p1) in [((x0, y0), (x1, y1)), ((small.0, small.1), (small.2, small.3)), ((x0, small.1), (small.2, y1))] {
            draw_line(img.as_mut(), p0, p1, 1, t);
            draw_line(img.as_mut(), p0, p1, 1, big_t);
            draw_arrow(img.as_mut(), p0, p1, 2, t, 0.2);
            draw_polyline(img.as_mut(), &[p0, p1, (small.0, small.3)], true, 3, t);
            draw_marker(img.as_mut(), p0, MarkerKind::Square, r, 4, t);
            draw_circle(img.as_mut(), p0, r, 5, t);
            draw_circle(img.as_mut(), p1, r % 30, 5, t);
            draw_circle(img.as_mut(), p1, r % 30, 5, big_t);
            fill_circle(img.as_mut(), p0, r % 30, 6);
            fill_circle(img.as_mut(), p1, r, 6);
            draw_text(img.as_mut(), p0, &text, 7, scale, Some(8));
            draw_text(img.as_mut(), (small.0, small.1), &text, 7, scale % 4, None);
        }
        let b = imaging::BoxF::new(bx, by, bw, bh);
        draw_box(img.as_mut(), b, 9, big_t);
        fill_box(img.as_mut(), b, 9);
        draw_rect(img.as_mut(), imaging::Rect::new(x0 as usize, y0 as usize, x1 as usize, y1 as usize), 10, t);
        fill_rect(img.as_mut(), imaging::Rect::new(small.0.unsigned_abs() as usize, 2, usize::MAX, usize::MAX), 11);
    }

    #[test]
    fn kernel_histogram_sums_to_one_and_is_mirror_symmetric(
        row in (0usize..6).prop_flat_map(|k| proptest::collection::vec(any::<u8>(), 2 * k + 1)),
        hx in 0.5f32..6.0, hy in 0.5f32..3.0, prof in 0usize..3,
    ) {
        use imaging::histogram::{BinRange, KernelProfile, KernelWindow, kernel_weighted_histogram};
        // Any row of odd width w and its mirror image, the window centred on
        // the middle pixel (w - 1) / 2: the kernel weight depends on |x - cx|
        // only, so pixel x of the row and pixel w - 1 - x of the mirror get
        // the same weight and the two histograms agree bin by bin. (The row
        // is arbitrary, not a palindrome, so a weight that is not symmetric
        // about the centre, e.g. a half-pixel offset, makes them differ.)
        let w = row.len();
        let img = Image::from_vec(w, 1, row.clone()).unwrap();
        let mut rev = row;
        rev.reverse();
        let mirrored = Image::from_vec(w, 1, rev).unwrap();
        let profile = [KernelProfile::Epanechnikov, KernelProfile::Uniform, KernelProfile::Gaussian { sigma: 0.5 }][prof];
        let win = KernelWindow::new((w / 2) as f32, 0.0, hx, hy).unwrap().with_profile(profile);
        let b = Binning::gray(BinRange::full(8).unwrap()).unwrap();
        let h1 = kernel_weighted_histogram(img.as_ref(), &b, &win).unwrap();
        let h2 = kernel_weighted_histogram(mirrored.as_ref(), &b, &win).unwrap();
        prop_assert!((h1.sum() - 1.0).abs() < 1e-5);
        for (a, c) in h1.values().iter().zip(h2.values()) {
            prop_assert!((a - c).abs() < 1e-6);
        }
    }
}
