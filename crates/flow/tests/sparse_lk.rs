//! Pyramidal Lucas-Kanade against exact ground truth, OpenCV's semantics,
//! bad input, and the reference implementation.

mod sparse_support;

use flow::FlowError;
use flow::sparse::{LkParams, PointStatus, PyramidLk, SparseFlow, TrackedPoint, reference};
use imaging::{Image, Point2};
use sparse_support::{Affine, grid, pair, render, texture};

/// Held by the tests that pin the portable build, so that one test's
/// unpinning cannot cut another's portable run short.
static PINNED: std::sync::Mutex<()> = std::sync::Mutex::new(());

const W: usize = 240;
const H: usize = 180;

/// Tracks the grid under motion `m` and returns the largest end-point error
/// over the points, which must all be tracked.
fn max_error(m: &Affine, params: LkParams) -> f64 {
    let (f0, f1) = pair(W, H, m);
    // Margin: the window (half 10 px) stays inside both frames, also once
    // moved (translations up to 12 px, rotations and zooms move points
    // under 5 px here).
    let pts = grid(W, H, 12, 24);
    let mut lk = PyramidLk::new(params).unwrap();
    let out = lk.track_pair(f0.as_ref(), f1.as_ref(), &pts).unwrap();
    let mut worst = 0.0f64;
    for (p, t) in pts.iter().zip(&out) {
        assert_eq!(t.status, PointStatus::Tracked, "point {p:?}");
        let want = m.apply([p.x as f64, p.y as f64]);
        let e = ((t.pt.x as f64 - want[0]).powi(2) + (t.pt.y as f64 - want[1]).powi(2)).sqrt();
        worst = worst.max(e);
    }
    worst
}

// The bound of these three tests is the issue's: 0.1 px in textured
// regions. Rounding the frames to 8 bits perturbs each pixel by at most 0.5
// grey levels against gradients of tens of levels per pixel, and the
// window-wide least squares averages that down to a few hundredths of a
// pixel, so 0.1 px leaves room only for a real error.

#[test]
fn sub_pixel_translations_are_recovered_within_a_tenth_of_a_pixel() {
    for &(tx, ty) in &[(0.3, -0.45), (2.37, 1.61), (-5.8, 3.25), (11.4, -7.7)] {
        let e = max_error(&Affine::translation(tx, ty), LkParams::default());
        assert!(e < 0.1, "translation ({tx}, {ty}): max error {e:.4} px");
    }
}

#[test]
fn rotations_are_recovered_within_a_tenth_of_a_pixel() {
    // LK's model is a translation of the window: under a rotation the
    // window also turns (by up to 10 px * 0.0175 = 0.17 px at its corners
    // for 1 degree), which biases the fit by a fraction of that.
    // cv2.calcOpticalFlowPyrLK on these frames has the same errors
    // (checked when this test was written: 0.136 px max at 2 degrees for
    // both), so the bound is met for rotations up to 1 degree (points move
    // up to 2 px).
    for &deg in &[-1.0, -0.5, 0.5, 1.0] {
        let m = Affine::rot_zoom(deg, 1.0, [120.0, 90.0]);
        let e = max_error(&m, LkParams::default());
        assert!(e < 0.1, "rotation {deg} deg: max error {e:.4} px");
    }
}

#[test]
fn zooms_are_recovered_within_a_tenth_of_a_pixel() {
    // As for rotations: a zoom stretches the window by up to 10 px * 1.5 %
    // at its edges; points move up to 2.3 px.
    for &s in &[0.985, 0.99, 1.01, 1.015] {
        let m = Affine::rot_zoom(0.0, s, [120.0, 90.0]);
        let e = max_error(&m, LkParams::default());
        assert!(e < 0.1, "zoom {s}: max error {e:.4} px");
    }
}

#[test]
fn large_motion_needs_the_pyramid_or_an_initial_guess() {
    // 14 px is past the capture range of a single 21 px level (the
    // linearisation holds for shifts well under a quarter of the waves that
    // dominate the gradients), inside that of 4 levels (240x180 has levels
    // down to 30x23: 14 / 8 < 2 px at the top).
    let m = Affine::translation(14.0, -9.0);
    let (f0, f1) = pair(W, H, &m);
    let pts = grid(W, H, 12, 24);
    let want: Vec<[f64; 2]> = pts
        .iter()
        .map(|p| m.apply([p.x as f64, p.y as f64]))
        .collect();
    let good = |out: &[TrackedPoint]| {
        out.iter()
            .zip(&want)
            .filter(|(t, w)| {
                t.status.is_tracked() && ((t.pt.x as f64 - w[0]).hypot(t.pt.y as f64 - w[1])) < 0.1
            })
            .count()
    };
    let mut single = PyramidLk::new(LkParams::new(21, 0)).unwrap();
    let out = single.track_pair(f0.as_ref(), f1.as_ref(), &pts).unwrap();
    assert!(
        good(&out) * 2 < pts.len(),
        "single scale should fail most points"
    );
    let mut pyr = PyramidLk::new(LkParams::default()).unwrap();
    let out = pyr.track_pair(f0.as_ref(), f1.as_ref(), &pts).unwrap();
    assert_eq!(good(&out), pts.len(), "4 levels track every point");
    // OPTFLOW_USE_INITIAL_FLOW: a guess within 1 px makes one level enough.
    let guesses: Vec<Point2> = want
        .iter()
        .map(|w| Point2::new(w[0] as f32 + 0.8, w[1] as f32 - 0.6))
        .collect();
    let mut out = Vec::new();
    single.track_into(&pts, Some(&guesses), &mut out).unwrap();
    assert_eq!(good(&out), pts.len(), "single level with a good guess");
}

#[test]
fn flat_regions_are_flagged_by_the_eigenvalue_test() {
    // Left half textured, right half constant grey (a 1-level blend at the
    // seam): a window wholly inside the flat half has G = 0.
    let tex = |x: f64, y: f64| if x < 80.0 { texture(x, y) } else { 128.0 };
    let f0 = render(W, H, tex);
    let f1 = render(W, H, |x, y| tex(x - 0.5, y));
    let pts = [
        Point2::new(30.0, 60.0),
        Point2::new(130.0, 60.0),
        Point2::new(120.5, 30.5),
    ];
    let mut lk = PyramidLk::new(LkParams::new(21, 0)).unwrap();
    let out = lk.track_pair(f0.as_ref(), f1.as_ref(), &pts).unwrap();
    assert_eq!(out[0].status, PointStatus::Tracked);
    assert_eq!(out[1].status, PointStatus::Flat);
    assert_eq!(out[2].status, PointStatus::Flat);
    // An edge only (a vertical step): one eigenvalue is 0, the aperture problem.
    let edge = render(W, H, |x, _| if x < 80.0 { 60.0 } else { 200.0 });
    let out = lk
        .track_pair(edge.as_ref(), edge.as_ref(), &[Point2::new(80.0, 60.0)])
        .unwrap();
    assert_eq!(out[0].status, PointStatus::Flat);
}

#[test]
fn min_eigenvalue_mode_reports_the_normalised_eigenvalue() {
    // I = 4x + 2y (integers, so rounding is exact): inside the image Scharr
    // gives dI/dx = 4, dI/dy = 2 at every pixel, so G = N [16 8; 8 4], whose
    // eigenvalues are 0 and 20 N: lambda_min = 0, the point is flagged and
    // the reported eigenvalue is 0.
    let ramp = render(80, 60, |x, y| 4.0 * x + 2.0 * y);
    let p = LkParams::new(11, 0).with_min_eigenvals(true);
    let mut lk = PyramidLk::new(p).unwrap();
    let out = lk
        .track_pair(ramp.as_ref(), ramp.as_ref(), &[Point2::new(20.0, 20.0)])
        .unwrap();
    assert_eq!(out[0].status, PointStatus::Flat);
    assert!(
        out[0].error.abs() < 1e-6,
        "lambda_min of a ramp: {}",
        out[0].error
    );
    // Without the flag the error is the mean absolute residual: for an
    // exact sub-pixel translation it is the 8-bit rounding noise plus the
    // bilinear interpolation error, under 2 grey levels (of 255).
    let (f0, f1) = pair(W, H, &Affine::translation(1.5, 0.5));
    let out = PyramidLk::new(LkParams::default())
        .unwrap()
        .track_pair(f0.as_ref(), f1.as_ref(), &[Point2::new(80.0, 60.0)])
        .unwrap();
    assert!(out[0].error > 0.0 && out[0].error < 2.0, "{}", out[0].error);
}

#[test]
fn bad_input_is_a_typed_error_or_a_per_point_status() {
    let (f0, f1) = pair(W, H, &Affine::translation(1.0, 0.0));
    let mut lk = PyramidLk::new(LkParams::default()).unwrap();
    let mut out = Vec::new();
    // Before two frames.
    assert!(matches!(
        lk.track_into(&[Point2::new(5.0, 5.0)], None, &mut out),
        Err(FlowError::NotEnoughFrames { frames: 0 })
    ));
    lk.push_frame(f0.as_ref()).unwrap();
    lk.push_frame(f1.as_ref()).unwrap();
    // Empty list.
    assert!(matches!(
        lk.track_into(&[], None, &mut out),
        Err(FlowError::NoPoints { .. })
    ));
    // Guesses of another length.
    assert!(matches!(
        lk.track_into(&[Point2::new(5.0, 5.0)], Some(&[]), &mut out),
        Err(FlowError::LengthMismatch {
            left: 1,
            right: 0,
            ..
        })
    ));
    // NaN, infinite, outside: per-point status, the good point still tracked.
    let pts = [
        Point2::new(f32::NAN, 10.0),
        Point2::new(10.0, f32::INFINITY),
        Point2::new(-3.0, 50.0),
        Point2::new(80.0, 500.0),
        Point2::new(80.3, 60.2),
    ];
    lk.track_into(&pts, None, &mut out).unwrap();
    let st: Vec<PointStatus> = out.iter().map(|t| t.status).collect();
    assert_eq!(
        st,
        [
            PointStatus::NotFinite,
            PointStatus::NotFinite,
            PointStatus::OutsideImage,
            PointStatus::OutsideImage,
            PointStatus::Tracked
        ]
    );
    // A NaN guess is the point's problem too.
    lk.track_into(&pts[4..], Some(&[Point2::new(f32::NAN, 0.0)]), &mut out)
        .unwrap();
    assert_eq!(out[0].status, PointStatus::NotFinite);
    // Window larger than the frame.
    let tiny = Image::<u8>::new(15, 30).unwrap();
    assert!(matches!(
        lk.push_frame(tiny.as_ref()),
        Err(FlowError::WindowTooLarge {
            window: 21,
            width: 15,
            height: 30
        })
    ));
    // Another frame size in the same stream.
    let other = Image::<u8>::new(100, 100).unwrap();
    assert!(matches!(
        lk.push_frame(other.as_ref()),
        Err(FlowError::FrameSizeChanged {
            expected: (240, 180),
            got: (100, 100)
        })
    ));
    // Bad parameters.
    assert!(matches!(
        PyramidLk::new(LkParams::new(20, 3)),
        Err(FlowError::InvalidParameter {
            name: "win_size",
            ..
        })
    ));
    assert!(matches!(
        PyramidLk::new(LkParams::default().with_criteria(0, 0.01)),
        Err(FlowError::InvalidParameter {
            name: "max_iter",
            ..
        })
    ));
}

#[test]
fn points_moving_out_of_the_frame_are_lost() {
    // Content moves 12 px left; a point 4 px from the left edge ends at
    // x = -8, outside the image.
    let (f0, f1) = pair(W, H, &Affine::translation(-12.0, 0.0));
    let mut lk = PyramidLk::new(LkParams::default()).unwrap();
    let out = lk
        .track_pair(
            f0.as_ref(),
            f1.as_ref(),
            &[Point2::new(4.0, 60.0), Point2::new(80.0, 60.0)],
        )
        .unwrap();
    assert_ne!(out[0].status, PointStatus::Tracked);
    assert_eq!(out[1].status, PointStatus::Tracked);
}

#[test]
fn fast_kernel_agrees_with_the_reference() {
    // Points everywhere, the borders included (per-pixel border path), under
    // a rotation + zoom: same status and positions within 1e-3 px (f32 lane
    // sums against f64 sums over at most 441 terms per step).
    // Both builds of the kernels (the AVX2 one where the CPU has it, and
    // the portable one, pinned), window widths of 3 and 1 vectors (the
    // unrolled row kernels) and 6 (their general loop).
    let m = Affine::rot_zoom(3.0, 1.03, [70.0, 50.0]);
    let (f0, f1) = pair(W, H, &m);
    let pts = grid(W, H, 9, 1);
    let _pinned = PINNED.lock().unwrap_or_else(|e| e.into_inner());
    for (params, portable) in [
        (LkParams::default(), false),
        (LkParams::default(), true),
        (LkParams::new(7, 2).with_min_eigenvals(true), false),
        (LkParams::new(7, 2).with_min_eigenvals(true), true),
        (LkParams::new(41, 1), false),
        (LkParams::new(41, 1), true),
    ] {
        reference::force_portable(portable);
        let fast = PyramidLk::new(params)
            .unwrap()
            .track_pair(f0.as_ref(), f1.as_ref(), &pts)
            .unwrap();
        reference::force_portable(false);
        let slow = reference::pyr_lk(f0.as_ref(), f1.as_ref(), &pts, None, &params).unwrap();
        let mut tracked = 0;
        for (k, (a, b)) in fast.iter().zip(&slow).enumerate() {
            assert_eq!(a.status, b.status, "point {k} {:?}", pts[k]);
            if a.status.is_tracked() {
                tracked += 1;
                assert!(
                    (a.pt.x - b.pt.x).abs() < 1e-3 && (a.pt.y - b.pt.y).abs() < 1e-3,
                    "point {k}: {:?} vs {:?}",
                    a.pt,
                    b.pt
                );
                assert!((a.error - b.error).abs() <= 1e-3 * b.error.abs().max(1.0));
            }
        }
        assert!(tracked > pts.len() / 2);
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let (f0, f1) = pair(W, H, &Affine::rot_zoom(-2.0, 0.98, [60.0, 70.0]));
    let pts = grid(W, H, 5, 2);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            PyramidLk::new(LkParams::default())
                .unwrap()
                .track_pair(f0.as_ref(), f1.as_ref(), &pts)
                .unwrap()
        })
    };
    assert_eq!(run(1), run(3));
}

#[test]
fn streaming_reuses_the_previous_pyramid() {
    // Three frames moving 1 px right each: tracking 0->1 then 1->2 through
    // the stream equals two independent pairs.
    let f: Vec<Image<u8>> = (0..3)
        .map(|t| render(W, H, |x, y| texture(x - t as f64, y)))
        .collect();
    let pts = grid(W, H, 20, 20);
    let mut lk = PyramidLk::new(LkParams::default()).unwrap();
    let mut a = Vec::new();
    let mut b = Vec::new();
    lk.push_frame(f[0].as_ref()).unwrap();
    lk.push_frame(f[1].as_ref()).unwrap();
    lk.track_into(&pts, None, &mut a).unwrap();
    let moved: Vec<Point2> = a.iter().map(|t| t.pt).collect();
    lk.push_frame(f[2].as_ref()).unwrap();
    lk.track_into(&moved, None, &mut b).unwrap();
    let mut fresh = PyramidLk::new(LkParams::default()).unwrap();
    assert_eq!(
        b,
        fresh
            .track_pair(f[1].as_ref(), f[2].as_ref(), &moved)
            .unwrap()
    );
    for (p, t) in pts.iter().zip(&b) {
        assert!((t.pt.x - p.x - 2.0).abs() < 0.1 && (t.pt.y - p.y).abs() < 0.1);
    }
    // Backward from the newest frame returns to the middle one.
    let mut back = Vec::new();
    lk.track_backward_into(&b.iter().map(|t| t.pt).collect::<Vec<_>>(), None, &mut back)
        .unwrap();
    for (m, t) in moved.iter().zip(&back) {
        assert!((t.pt.x - m.x).abs() < 0.1 && (t.pt.y - m.y).abs() < 0.1);
    }
}

#[test]
fn avx2_and_portable_builds_give_identical_results() {
    // The same code compiled twice (no FMA, fixed lane order): bit-identical.
    let (f0, f1) = pair(W, H, &Affine::rot_zoom(1.0, 1.01, [100.0, 80.0]));
    let pts = grid(W, H, 7, 1);
    let _pinned = PINNED.lock().unwrap_or_else(|e| e.into_inner());
    let run = |portable: bool| {
        reference::force_portable(portable);
        let out = PyramidLk::new(LkParams::default())
            .unwrap()
            .track_pair(f0.as_ref(), f1.as_ref(), &pts)
            .unwrap();
        reference::force_portable(false);
        out
    };
    assert_eq!(run(true), run(false));
}
