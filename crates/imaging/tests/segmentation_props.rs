//! Invariants of the segmenters on random images of odd sizes (1xN, Nx1,
//! views with stride != width): optimised == reference, compact raster-order
//! labels, pixel lists partition the image, min_size honoured, region
//! statistics consistent, thread count irrelevant, scratch reuse harmless.

use imaging::segmentation::reference::{felzenszwalb_ref, mean_shift_filter_ref};
use imaging::segmentation::{
    FelzenszwalbParams, MeanShiftColor, MeanShiftParams, Segmentation, Segmenter, mean_shift_filter,
};
use imaging::{Image, ImageRef, ImagingError, Rect, Rgb8};
use proptest::prelude::*;

/// Blocky random image (few colours + small noise) so that regions form.
fn image(w: usize, h: usize, seed: u64) -> Image<Rgb8> {
    let mut s = seed | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    let palette: Vec<Rgb8> = (0..4)
        .map(|_| [next() as u8, next() as u8, next() as u8])
        .collect();
    let cells: Vec<usize> = (0..64).map(|_| next() as usize % 4).collect();
    Image::from_fn(w, h, |x, y| {
        let c = palette[cells[(x / 5 % 8) + 8 * (y / 4 % 8)]];
        let n = (next() % 9) as i32 - 4;
        c.map(|v| (v as i32 + n).clamp(0, 255) as u8)
    })
    .unwrap()
}

fn check_structure(seg: &Segmentation, src: ImageRef<'_, Rgb8>, min_size: usize) {
    let (w, h) = src.dims();
    let n = seg.len();
    assert!(n >= 1);
    // Compact, raster order of first pixel.
    let mut next = 0u32;
    for &l in seg.labels.as_slice() {
        assert!(l <= next, "label {l} before {next}");
        if l == next {
            next += 1;
        }
    }
    assert_eq!(next as usize, n);
    // Pixel lists partition the image and match the labels.
    let mut seen = vec![false; w * h];
    let mut total = 0;
    for (i, r) in seg.regions.iter().enumerate() {
        let px = seg.region_pixels(i);
        assert_eq!(px.len(), r.size);
        total += r.size;
        let (mut sx, mut sy) = (0f64, 0f64);
        for &p in px {
            assert!(!seen[p as usize]);
            seen[p as usize] = true;
            assert_eq!(seg.labels.as_slice()[p as usize], i as u32);
            let (x, y) = (p as usize % w, p as usize / w);
            assert!(r.bbox.contains(x, y));
            sx += x as f64;
            sy += y as f64;
        }
        assert!((r.centroid.x as f64 - sx / r.size as f64).abs() < 1e-3);
        assert!((r.centroid.y as f64 - sy / r.size as f64).abs() < 1e-3);
        if n > 1 {
            assert!(r.size >= min_size, "region {i} of {} < {min_size}", r.size);
        }
    }
    assert_eq!(total, w * h);
    // Mean colour = colour_stats mean on the same image.
    let stats = seg.color_stats(src).unwrap();
    for (r, s) in seg.regions.iter().zip(&stats) {
        for k in 0..3 {
            assert!((r.mean_color[k] - s.mean[k]).abs() < 1e-3);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn felzenszwalb_matches_reference(w in 1usize..40, h in 1usize..30, seed in any::<u64>(),
                                       k in 0.0f32..800.0, min in 1usize..30, sigma in 0.0f64..1.5) {
        let img = image(w, h, seed);
        let p = FelzenszwalbParams::new(sigma, k, min);
        let mut s = Segmenter::new();
        let seg = s.felzenszwalb(img.as_ref(), &p).unwrap();
        let r = felzenszwalb_ref(img.as_ref(), &p).unwrap();
        prop_assert_eq!(seg.labels.as_slice(), r.as_slice());
        check_structure(&seg, img.as_ref(), min);
    }

    #[test]
    fn felzenszwalb_on_views(w in 3usize..30, h in 3usize..20, seed in any::<u64>()) {
        let big = image(w + 5, h + 3, seed);
        let rect = Rect::new(2, 1, w, h);
        let view = big.view(rect).unwrap();
        let owned = view.to_image();
        let p = FelzenszwalbParams::new(0.8, 200.0, 5);
        let a = Segmenter::new().felzenszwalb(view, &p).unwrap();
        let b = Segmenter::new().felzenszwalb(owned.as_ref(), &p).unwrap();
        prop_assert_eq!(a.labels.as_slice(), b.labels.as_slice());
        prop_assert_eq!(&a.regions, &b.regions);
        check_structure(&a, view, 5);
    }

    #[test]
    fn mean_shift_matches_reference(w in 1usize..24, h in 1usize..20, seed in any::<u64>(),
                                    sp in 0usize..6, sr in 1.0f32..60.0, iters in 1usize..8) {
        let img = image(w, h, seed);
        let p = MeanShiftParams::new(sp, sr).with_color(MeanShiftColor::Rgb).with_max_iter(iters);
        let a = mean_shift_filter(img.as_ref(), &p).unwrap();
        let b = mean_shift_filter_ref(img.as_ref(), &p).unwrap();
        prop_assert_eq!(a.as_slice(), b.as_slice());
    }

    #[test]
    fn mean_shift_segments_are_valid(w in 1usize..30, h in 1usize..24, seed in any::<u64>(), min in 1usize..40) {
        let img = image(w, h, seed);
        let p = MeanShiftParams::new(3, 12.0).with_min_size(min);
        let mut seg = Segmentation::placeholder();
        Segmenter::new().mean_shift_into(img.as_ref(), &p, &mut seg).unwrap();
        check_structure(&seg, img.as_ref(), min);
    }
}

#[test]
fn one_thread_equals_pool() {
    let img = image(67, 45, 99);
    let p = MeanShiftParams::new(4, 20.0).with_color(MeanShiftColor::Rgb);
    let fp = FelzenszwalbParams::default();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let (a, fa) = one.install(|| {
        (
            mean_shift_filter(img.as_ref(), &p).unwrap(),
            Segmenter::new().felzenszwalb(img.as_ref(), &fp).unwrap(),
        )
    });
    let four = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .unwrap();
    let (b, fb) = four.install(|| {
        (
            mean_shift_filter(img.as_ref(), &p).unwrap(),
            Segmenter::new().felzenszwalb(img.as_ref(), &fp).unwrap(),
        )
    });
    assert_eq!(a.as_slice(), b.as_slice());
    assert_eq!(fa.labels.as_slice(), fb.labels.as_slice());
}

#[test]
fn segmenter_reuse_across_sizes() {
    let p = FelzenszwalbParams::new(0.8, 150.0, 8);
    let mut s = Segmenter::new();
    let mut seg = Segmentation::placeholder();
    for (w, h, seed) in [(40, 30, 1u64), (17, 9, 2), (40, 30, 3), (1, 13, 4)] {
        let img = image(w, h, seed);
        s.felzenszwalb_into(img.as_ref(), &p, &mut seg).unwrap();
        let fresh = Segmenter::new().felzenszwalb(img.as_ref(), &p).unwrap();
        assert_eq!(seg.labels.as_slice(), fresh.labels.as_slice());
        assert_eq!(seg.regions, fresh.regions);
        assert_eq!(seg.pixels, fresh.pixels);
    }
}

#[test]
fn color_stats_from_another_image() {
    let labels = Image::<u32>::from_vec(3, 2, vec![0, 0, 1, 0, 1, 1]).unwrap();
    let a = Image::<Rgb8>::filled(3, 2, [0, 0, 0]).unwrap();
    let seg = Segmentation::from_labels(labels.as_ref(), a.as_ref()).unwrap();
    let b = Image::<Rgb8>::from_vec(
        3,
        2,
        vec![
            [10, 0, 0],
            [20, 0, 0],
            [1, 2, 3],
            [30, 0, 0],
            [3, 2, 1],
            [2, 2, 2],
        ],
    )
    .unwrap();
    let st = seg.color_stats(b.as_ref()).unwrap();
    // Region 0: R = {10, 20, 30}: mean 20, variance (100 + 0 + 100) / 3.
    assert_eq!(st[0].mean, [20.0, 0.0, 0.0]);
    assert!((st[0].variance[0] - 200.0 / 3.0).abs() < 1e-4);
    // Region 1: R = {1, 3, 2}, G = {2, 2, 2}, B = {3, 1, 2}.
    assert_eq!(st[1].mean, [2.0, 2.0, 2.0]);
    assert!((st[1].variance[0] - 2.0 / 3.0).abs() < 1e-5);
    assert_eq!(st[1].variance[1], 0.0);
    assert_eq!(seg.regions[0].mean_color, [0.0; 3]);
    let small = Image::<Rgb8>::filled(2, 2, [0; 3]).unwrap();
    assert!(matches!(
        seg.color_stats(small.as_ref()),
        Err(ImagingError::SizeMismatch { actual: (2, 2), .. })
    ));
}

#[test]
fn bad_parameters_are_errors() {
    let img = image(8, 8, 5);
    let mut s = Segmenter::new();
    assert!(matches!(
        s.felzenszwalb(img.as_ref(), &FelzenszwalbParams::new(-1.0, 10.0, 1)),
        Err(ImagingError::InvalidParameter { name: "sigma", .. })
    ));
    assert!(matches!(
        s.felzenszwalb(img.as_ref(), &FelzenszwalbParams::new(0.5, f32::NAN, 1)),
        Err(ImagingError::InvalidParameter { name: "k", .. })
    ));
    assert!(matches!(
        mean_shift_filter(img.as_ref(), &MeanShiftParams::new(3, 0.0)),
        Err(ImagingError::InvalidParameter {
            name: "color_radius",
            ..
        })
    ));
    assert!(matches!(
        mean_shift_filter(img.as_ref(), &MeanShiftParams::new(3, 5.0).with_max_iter(0)),
        Err(ImagingError::InvalidParameter {
            name: "max_iter",
            ..
        })
    ));
    let mut dst = Image::<Rgb8>::filled(7, 8, [0; 3]).unwrap();
    assert!(matches!(
        imaging::segmentation::mean_shift_filter_into(
            img.as_ref(),
            dst.as_mut(),
            &MeanShiftParams::default()
        ),
        Err(ImagingError::SizeMismatch {
            expected: (8, 8),
            actual: (7, 8),
            ..
        })
    ));
}
