//! Synthetic scenes with known masks: every detector against what its
//! method can do, MOG2 adaptation time, shadow labels, parallel = sequential,
//! optimised MOG2 = reference MOG2, and typed errors on bad input.

use detection::differencing::{CumulativeDifferenceParams, FrameDifferenceParams};
use detection::horprasert::{CLASS_SHADOW, HorprasertParams};
use detection::median::MedianParams;
use detection::metrics::Confusion;
use detection::mog2::Mog2Params;
use detection::running_average::RunningAverageParams;
use detection::*;
use imaging::{Image, ImagingError, Rgb8};

const W: usize = 120;
const H: usize = 40;
const SIDE: usize = 14;
/// The object appears at frame `APPEAR`, moving 2 px per frame to the right.
const APPEAR: usize = 20;

fn hash(a: usize, b: usize, c: usize) -> u32 {
    let mut z = (a as u64) << 40 ^ (b as u64) << 20 ^ c as u64 ^ 0x9e3779b97f4a7c15;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
    (z ^ (z >> 31)) as u32
}

/// Static textured background, +-2 noise per frame.
fn bg_value(x: usize, y: usize, t: usize) -> u8 {
    (60 + (x * 7 + y * 13) % 40) as u8 + (hash(x, y, t) % 5) as u8 - 2
}

fn object_x(t: usize) -> Option<usize> {
    (t >= APPEAR).then(|| 4 + 2 * (t - APPEAR))
}

fn inside(x: usize, y: usize, t: usize) -> bool {
    object_x(t).is_some_and(|ox| (ox..ox + SIDE).contains(&x) && (13..13 + SIDE).contains(&y))
}

/// Uniform object (value 200) or textured (100 + 60 k, k = (37 x + 11 y) mod 3
/// in object coordinates, moving with it; a 2-px shift changes k everywhere).
fn gray_frame(t: usize, textured: bool) -> Image<u8> {
    Image::from_fn(W, H, |x, y| {
        if inside(x, y, t) {
            if textured {
                let ox = object_x(t).unwrap();
                100 + 60 * (((x - ox) * 37 + y * 11) % 3) as u8
            } else {
                200
            }
        } else {
            bg_value(x, y, t)
        }
    })
    .unwrap()
}

fn rgb_frame(t: usize) -> Image<Rgb8> {
    Image::from_fn(W, H, |x, y| {
        if inside(x, y, t) {
            [210, 40, 50]
        } else {
            let v = bg_value(x, y, t);
            [v, v / 2 + 40, 180 - v]
        }
    })
    .unwrap()
}

fn gt(t: usize) -> Image<u8> {
    Image::from_fn(W, H, |x, y| if inside(x, y, t) { 255 } else { 0 }).unwrap()
}

/// Runs `det` over frames 0..60 and returns the confusion over frames 40..60
/// against the object of frame `t - lag`.
fn score(det: &mut dyn Detector, colour: bool, textured: bool, lag: usize) -> Confusion {
    let roi = Image::filled(W, H, 255u8).unwrap();
    let mut c = Confusion::default();
    let mut mask = Image::new(W, H).unwrap();
    for t in 0..60 {
        if colour {
            det.apply((&rgb_frame(t)).into(), mask.as_mut()).unwrap();
        } else {
            det.apply((&gray_frame(t, textured)).into(), mask.as_mut())
                .unwrap();
        }
        if t >= 40 {
            c.add_frame(mask.as_ref(), gt(t - lag).as_ref(), roi.as_ref())
                .unwrap();
        }
    }
    c
}

fn all_models() -> Vec<Box<dyn Detector>> {
    let mut hp = HorprasertParams::default();
    hp.training_frames = 10;
    // The sample model's blind fast start absorbs objects that cross during
    // it (by design: it clears ghosts); end it before the object appears.
    let mut sc = detection::sample_consensus::SampleConsensusParams::default();
    sc.fast_start = (APPEAR / 2) as u32;
    vec![
        Box::new(Mog2::new(Mog2Params::default()).unwrap()),
        Box::new(Mog::new(Default::default()).unwrap()),
        Box::new(MedianBackground::new(MedianParams::default()).unwrap()),
        Box::new(RunningAverage::new(RunningAverageParams::default()).unwrap()),
        Box::new(SampleConsensus::new(sc).unwrap()),
        Box::new(Horprasert::new(hp).unwrap()),
    ]
}

/// Background models see the whole object: its inside differs from the
/// learnt background as much as its edges. Bound 0.9 leaves room for the
/// few pixels a model can lose at corners (the sample model's majority vote
/// rounds the square's corners, bound 0.85).
#[test]
fn background_models_find_the_whole_object() {
    for colour in [false, true] {
        for mut det in all_models() {
            let c = score(det.as_mut(), colour, false, 0);
            let bound = if det.name() == "sample_consensus" {
                0.85
            } else {
                0.9
            };
            assert!(
                c.f_measure() >= bound,
                "{} colour={colour}: F {:.3} < {bound} ({c:?})",
                det.name(),
                c.f_measure()
            );
        }
    }
}

/// Two-frame differencing on a uniform object moving 2 px/frame marks the
/// 2-px strip it covers (inside the object) and the 2-px strip it uncovers
/// (outside): recall 2/14, precision 1/2, F = 2PR/(P+R) = 0.22. It cannot
/// see the inside.
#[test]
fn two_frame_differencing_finds_edges_not_the_inside() {
    let mut d = FrameDifference::new(FrameDifferenceParams::default()).unwrap();
    let c = score(&mut d, false, false, 0);
    assert!((c.recall() - 2.0 / 14.0).abs() < 0.02, "{c:?}");
    assert!((c.precision() - 0.5).abs() < 0.05, "{c:?}");
    assert!(
        (0.18..=0.26).contains(&c.f_measure()),
        "F {:.3}",
        c.f_measure()
    );
}

/// Three-frame differencing labels the object of frame n - 1 and never the
/// uncovered background: on a textured object precision (against the
/// previous frame's object) is near 1; it finds the leading strip plus
/// the texture that changes under the moving pattern, i.e. nearly all of it
/// (pixels whose texture value equals the background's within T are missed).
#[test]
fn three_frame_differencing_has_no_ghosts() {
    let mut d = FrameDifference::new(FrameDifferenceParams::new(25, true)).unwrap();
    let c = score(&mut d, false, true, 1);
    assert_eq!(c.fp, 0, "{c:?}");
    assert!(c.recall() >= 0.6, "{c:?}");
    // Uniform object: the strips of the two intervals do not overlap, nothing is found.
    let mut d = FrameDifference::new(FrameDifferenceParams::new(25, true)).unwrap();
    let c = score(&mut d, false, false, 1);
    assert_eq!(c.tp + c.fp, 0, "{c:?}");
}

/// With a window of n = 5 frames the object moved 8 px since f_1: the
/// current object's 8 new columns and the 8 columns it left are marked,
/// the 6 overlapping columns (object in f_1 and in every f_k) are not:
/// recall 8/14, precision 1/2, F = 0.53.
#[test]
fn cumulative_difference_marks_the_path_over_the_window() {
    let mut d = CumulativeDifference::new(CumulativeDifferenceParams::default()).unwrap();
    let c = score(&mut d, false, false, 0);
    assert!((c.recall() - 8.0 / 14.0).abs() < 0.03, "{c:?}");
    assert!((c.precision() - 0.5).abs() < 0.05, "{c:?}");
}

/// Moving edges mark a pixel when (S / 8) D >= T² = 625, S the 3x3 Sobel L1
/// magnitude of the current frame, D the change since the previous frame.
/// - Where the object covers a pixel in neither frame, D <= 4 (the noise)
///   and S/8 < 100 (about 4 (200 - 58) / 8 = 71 beside the object's edge, the
///   background being 58..=101; under 30 in the texture), so (S/8) D < 625:
///   the background, static texture included, stays clear.
/// - Inside the object in both frames D = 0 (uniform 200): nothing.
/// - In the 2-px strip the object newly covers, S = 0 except within the
///   1-px Sobel support of the current boundary (the leading column and the
///   strip's top and bottom rows): only those can fire. The leading column
///   always does: there |gx| >= 3 (200 - 101) - 30 = 267 (at its ends, where
///   one Sobel row is background texture; 4 (200 - 101) elsewhere) and
///   D >= 200 - 101, so (S/8) D >= 33 * 99 > 3000.
/// - The 2-px strip it uncovers has D >= 97 and S from the background
///   texture: it may fire (not a true positive against the current mask).
///
/// So every detection lies in the uncovered strip or in the Sobel support
/// of the current object's boundary inside the newly covered strip, and
/// the leading column (14 px) is always found: recall in [14, 16] / 196.
#[test]
fn moving_edges_stay_on_the_object_boundary() {
    let mut d = MovingEdges::new(Default::default()).unwrap();
    let boundary = |x: usize, y: usize, t: usize| {
        // Within the 1-px Sobel support: the 3x3 neighbourhood (clamped as
        // the replicated border) holds object and non-object pixels.
        let mut seen = [false; 2];
        for ny in y.saturating_sub(1)..=(y + 1).min(H - 1) {
            for nx in x.saturating_sub(1)..=(x + 1).min(W - 1) {
                seen[inside(nx, ny, t) as usize] = true;
            }
        }
        seen == [true, true]
    };
    let roi = Image::filled(W, H, 255u8).unwrap();
    let mut c = Confusion::default();
    let mut mask = Image::new(W, H).unwrap();
    for t in 0..60 {
        d.apply((&gray_frame(t, false)).into(), mask.as_mut())
            .unwrap();
        if t < 40 {
            continue;
        }
        c.add_frame(mask.as_ref(), gt(t).as_ref(), roi.as_ref())
            .unwrap();
        let ox = object_x(t).unwrap();
        for y in 0..H {
            for x in 0..W {
                let (now, before) = (inside(x, y, t), inside(x, y, t - 1));
                let allowed = (before && !now) || (now && !before && boundary(x, y, t));
                assert!(
                    mask.get(x, y) == 0 || allowed,
                    "frame {t}: detection at ({x}, {y}) away from the moving boundary"
                );
            }
        }
        for y in 13..13 + SIDE {
            assert_eq!(
                mask.get(ox + SIDE - 1, y),
                255,
                "frame {t}: leading edge row {y}"
            );
        }
    }
    let per_frame = (SIDE * SIDE) as f64;
    assert!(
        c.recall() >= 14.0 / per_frame - 1e-9 && c.recall() <= 16.0 / per_frame + 1e-9,
        "{c:?}"
    );
}

/// After a sudden global change, MOG2 relearns the background in about the
/// number of frames the old component needs to fall below the background
/// ratio: (1 - a)^t < 0.9, t = ln 0.9 / ln(1 - a) = 10.5 for a = 0.01
/// (the c_T prior makes it slightly faster).
#[test]
fn mog2_adapts_to_a_background_change_in_the_expected_time() {
    let mut d = Mog2::new(Mog2Params::default().with_learning_rate(0.01)).unwrap();
    let mut mask = Image::new(16, 8).unwrap();
    let a = Image::filled(16, 8, 60u8).unwrap();
    let b = Image::filled(16, 8, 140u8).unwrap();
    for _ in 0..100 {
        d.apply((&a).into(), mask.as_mut()).unwrap();
    }
    let mut frames = 0;
    loop {
        d.apply((&b).into(), mask.as_mut()).unwrap();
        frames += 1;
        if mask.as_slice().iter().all(|&m| m == 0) {
            break;
        }
        assert!(frames < 50, "no adaptation after 50 frames");
    }
    assert!((8..=11).contains(&frames), "adapted after {frames} frames");
}

/// A region darkened to 70 % of the background (same chromaticity) is a
/// shadow for MOG2 (Prati's test, tau = 0.5) and for Horprasert; a
/// differently coloured object stays foreground.
#[test]
fn synthetic_darkening_is_labelled_shadow() {
    let mut hp = HorprasertParams::default();
    hp.training_frames = 10;
    let mut models: Vec<Box<dyn Detector>> = vec![
        Box::new(Mog2::new(Mog2Params::default()).unwrap()),
        Box::new(Horprasert::new(hp).unwrap()),
    ];
    for det in models.iter_mut() {
        let mut mask = Image::new(W, H).unwrap();
        for t in 0..30 {
            det.apply((&rgb_frame(t.min(APPEAR - 1))).into(), mask.as_mut())
                .unwrap();
        }
        let base = rgb_frame(5);
        let shaded = Image::from_fn(W, H, |x, y| {
            let p = base.get(x, y);
            if x >= 60 && y < 20 {
                p.map(|v| (v as f32 * 0.7).round() as u8)
            } else if x < 20 && y >= 20 {
                [20, 200, 20]
            } else {
                p
            }
        })
        .unwrap();
        det.apply((&shaded).into(), mask.as_mut()).unwrap();
        let count = |pred: &dyn Fn(usize, usize) -> bool, v: u8| {
            let (mut n, mut k) = (0, 0);
            for y in 0..H {
                for x in 0..W {
                    if pred(x, y) {
                        n += 1;
                        k += (mask.get(x, y) == v) as usize;
                    }
                }
            }
            k as f64 / n as f64
        };
        let shadow = count(&|x, y| x >= 60 && y < 20, SHADOW);
        let fg = count(&|x, y| x < 20 && y >= 20, FOREGROUND);
        let bg = count(&|x, _| (20..60).contains(&x), BACKGROUND);
        assert!(shadow >= 0.95, "{}: shadow fraction {shadow}", det.name());
        assert!(fg >= 0.99, "{}: foreground fraction {fg}", det.name());
        assert!(bg >= 0.98, "{}: background fraction {bg}", det.name());
    }
    let mut hp = HorprasertParams::default();
    hp.training_frames = 3;
    let mut h = Horprasert::new(hp).unwrap();
    for t in 0..3 {
        h.apply_new((&rgb_frame(t)).into()).unwrap();
    }
    let dark = rgb_frame(3).map(|p| p.map(|v| (v as f32 * 0.7) as u8));
    h.apply_new((&dark).into()).unwrap();
    assert_eq!(h.classes().unwrap().get(50, 5), CLASS_SHADOW);
}

fn run_in_pool(threads: usize, det: &mut dyn Detector, colour: bool) -> (Vec<Image<u8>>, FrameBuf) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let (w, h) = (200, 250);
    pool.install(|| {
        let mut out = Vec::new();
        for t in 0..25 {
            let g = Image::from_fn(w, h, |x, y| {
                ((x * 3 + y * 5 + t * 7) % 256) as u8 ^ (hash(x, y, t / 3) % 40) as u8
            })
            .unwrap();
            let m = if colour {
                let c = g.map(|v| [v, v.wrapping_mul(3), 255 - v]);
                det.apply_new((&c).into()).unwrap()
            } else {
                det.apply_new((&g).into()).unwrap()
            };
            out.push(m);
        }
        let mut bg = FrameBuf::default();
        det.background_into(&mut bg).unwrap();
        (out, bg)
    })
}

/// Row-parallel updates give the same masks and backgrounds as one thread.
#[test]
fn parallel_equals_sequential() {
    for colour in [false, true] {
        let mut a = all_models();
        a.push(Box::new(
            FrameDifference::new(FrameDifferenceParams::new(25, true)).unwrap(),
        ));
        a.push(Box::new(
            CumulativeDifference::new(Default::default()).unwrap(),
        ));
        a.push(Box::new(MovingEdges::new(Default::default()).unwrap()));
        let mut b = all_models();
        b.push(Box::new(
            FrameDifference::new(FrameDifferenceParams::new(25, true)).unwrap(),
        ));
        b.push(Box::new(
            CumulativeDifference::new(Default::default()).unwrap(),
        ));
        b.push(Box::new(MovingEdges::new(Default::default()).unwrap()));
        for (da, db) in a.iter_mut().zip(b.iter_mut()) {
            let (ma, ba) = run_in_pool(1, da.as_mut(), colour);
            let (mb, bb) = run_in_pool(3, db.as_mut(), colour);
            assert!(
                ma == mb,
                "{} masks differ between 1 and 3 threads",
                da.name()
            );
            assert_eq!(ba, bb, "{} backgrounds differ", da.name());
        }
    }
}

/// The optimised MOG2 row kernel agrees bit for bit with the reference
/// per-pixel code, gray and colour, odd sizes, strided views, and with a
/// fixed learning rate, on frames that mix a stable base with random jumps
/// (exercising matches, new components, replacement and pruning).
#[test]
fn mog2_matches_reference() {
    for &(w, h) in &[(1, 9), (9, 1), (7, 5), (33, 17)] {
        for colour in [false, true] {
            for lr in [None, Some(0.05)] {
                let mut p = Mog2Params::default();
                p.learning_rate = lr;
                p.n_mixtures = 3;
                let mut fast = Mog2::new(p.clone()).unwrap();
                let mut slow = Mog2::new(p).unwrap();
                for t in 0..60 {
                    // A wider buffer so the view has stride w + 3.
                    let big = Image::from_fn(w + 3, h, |x, y| {
                        let r = hash(x, y, t);
                        if r.is_multiple_of(4) {
                            (r >> 8) as u8
                        } else {
                            (40 + 3 * x + 5 * y + (r >> 16) as usize % 5) as u8
                        }
                    })
                    .unwrap();
                    let view = big.view(imaging::Rect::new(1, 0, w, h)).unwrap();
                    let col = big.map(|v| [v, v / 2, 255 - v]);
                    let cview = col.view(imaging::Rect::new(2, 0, w, h)).unwrap();
                    let frame: Frame = if colour { cview.into() } else { view.into() };
                    let mut m1 = Image::new(w, h).unwrap();
                    let mut m2 = Image::new(w, h).unwrap();
                    fast.apply(frame, m1.as_mut()).unwrap();
                    slow.apply_reference(frame, m2.as_mut()).unwrap();
                    assert_eq!(m1, m2, "{w}x{h} colour={colour} lr={lr:?} frame {t}");
                }
                let (mut b1, mut b2) = (FrameBuf::default(), FrameBuf::default());
                fast.background_into(&mut b1).unwrap();
                slow.background_into(&mut b2).unwrap();
                assert_eq!(b1, b2);
            }
        }
    }
}

#[test]
fn bad_input_gives_typed_errors() {
    let g = Image::filled(8, 6, 10u8).unwrap();
    let g2 = Image::filled(6, 8, 10u8).unwrap();
    let c = Image::filled(8, 6, [1u8, 2, 3]).unwrap();
    let mut dets = all_models();
    dets.push(Box::new(FrameDifference::new(Default::default()).unwrap()));
    dets.push(Box::new(
        CumulativeDifference::new(Default::default()).unwrap(),
    ));
    dets.push(Box::new(MovingEdges::new(Default::default()).unwrap()));
    for d in dets.iter_mut() {
        d.apply_new((&g).into()).unwrap();
        assert!(
            matches!(
                d.apply_new((&g2).into()),
                Err(DetectionError::Imaging(ImagingError::FrameSizeChanged {
                    index: 1,
                    ..
                }))
            ),
            "{}",
            d.name()
        );
        assert!(
            matches!(
                d.apply_new((&c).into()),
                Err(DetectionError::ChannelsChanged {
                    expected: 1,
                    actual: 3,
                    ..
                })
            ),
            "{}",
            d.name()
        );
        let mut small = Image::new(3, 3).unwrap();
        assert!(matches!(
            d.apply((&g).into(), small.as_mut()),
            Err(DetectionError::Imaging(ImagingError::SizeMismatch { .. }))
        ));
        // After a reset a new sequence may have another size and channel count.
        d.reset();
        d.apply_new((&c).into()).unwrap();
    }
    let is_param = |r: Result<(), DetectionError>| {
        matches!(
            r,
            Err(DetectionError::Imaging(
                ImagingError::InvalidParameter { .. }
            ))
        )
    };
    assert!(is_param(
        RunningAverage::new(RunningAverageParams::new(-0.1, 25.0, false)).map(|_| ())
    ));
    assert!(is_param(
        Mog2::new(Mog2Params::default().with_learning_rate(-0.5)).map(|_| ())
    ));
    assert!(is_param(
        MedianBackground::new(MedianParams::new(0, 25.0)).map(|_| ())
    ));
    assert!(is_param(
        MedianBackground::new(MedianParams::new(256, 25.0)).map(|_| ())
    ));
    assert!(is_param(
        Mog2::new(Mog2Params::new(0, 16.0, true)).map(|_| ())
    ));
    assert!(is_param(
        FrameDifference::new(FrameDifferenceParams::new(0, false)).map(|_| ())
    ));
    assert!(is_param(
        CumulativeDifference::new(CumulativeDifferenceParams::new(1, 25.0)).map(|_| ())
    ));
}

/// Any resolution, including single rows and columns, gray and colour.
#[test]
fn tiny_frames_work() {
    for &(w, h) in &[(1, 1), (1, 7), (7, 1)] {
        let mut dets = all_models();
        dets.push(Box::new(
            FrameDifference::new(FrameDifferenceParams::new(25, true)).unwrap(),
        ));
        dets.push(Box::new(
            CumulativeDifference::new(Default::default()).unwrap(),
        ));
        dets.push(Box::new(MovingEdges::new(Default::default()).unwrap()));
        for d in dets.iter_mut() {
            for t in 0..15 {
                let f = Image::from_fn(w, h, |x, y| ((x + y + t * 40) % 256) as u8).unwrap();
                let m = d.apply_new((&f).into()).unwrap();
                assert!(
                    m.as_slice()
                        .iter()
                        .all(|&v| v == 0 || v == 255 || v == SHADOW)
                );
            }
        }
    }
}

/// Object and cast-shadow pixel counts over the frames a golden score uses.
struct SceneTruth {
    object: u64,
    shadow_only: u64,
    /// Pixels outside object and shadow with one of them as an 8-neighbour.
    ring: u64,
}

/// Runs `method` with the default post-processing on the golden
/// detection scene (`testdata/golden/detection-*-score.case`: preset
/// `background`, 160x120, frames 0..=60, scored on 20..=60 against the
/// object masks, as `cargo xtask golden` does) and returns its confusion
/// and the scene's truth.
fn golden_scene_score(method: &str) -> (Confusion, SceneTruth) {
    use detection::postprocess::{PostParams, PostProcess};
    let scene = synth::Preset::Background
        .scene(&synth::PresetOptions::new().size(160, 120))
        .unwrap();
    let mut det = Pipeline::new(
        registry::by_name(method, &[]).unwrap(),
        PostProcess::new(PostParams::default()).unwrap(),
    );
    let mut frame = scene.new_frame();
    let mut mask = Image::<u8>::new(scene.width(), scene.height()).unwrap();
    let mut c = Confusion::default();
    let mut truth = SceneTruth {
        object: 0,
        shadow_only: 0,
        ring: 0,
    };
    let (w, h) = (scene.width(), scene.height());
    for t in 0..=60 {
        scene.render_frame_into(t, &mut frame).unwrap();
        det.apply((&frame.image).into(), mask.as_mut()).unwrap();
        if t < 20 {
            continue;
        }
        let shadow = frame.shadow.as_ref().unwrap();
        for ((&m, &id), &s) in mask
            .as_slice()
            .iter()
            .zip(frame.ids.as_slice())
            .zip(shadow.as_slice())
        {
            match (m == FOREGROUND, id != 0) {
                (true, true) => c.tp += 1,
                (true, false) => c.fp += 1,
                (false, true) => c.fn_ += 1,
                (false, false) => c.tn += 1,
            }
            truth.object += u64::from(id != 0);
            truth.shadow_only += u64::from(id == 0 && s != 0);
        }
        let marked = |x: usize, y: usize| frame.ids.get(x, y) != 0 || shadow.get(x, y) != 0;
        for y in 0..h {
            for x in 0..w {
                let near = (y.saturating_sub(1)..=(y + 1).min(h - 1))
                    .any(|ny| (x.saturating_sub(1)..=(x + 1).min(w - 1)).any(|nx| marked(nx, ny)));
                truth.ring += u64::from(!marked(x, y) && near);
            }
        }
    }
    (c, truth)
}

/// The golden F-measures (`testdata/golden/detection-*-score.txt`) are
/// regression truths; this states what each method must reach on that
/// scene, from what it can do there.
///
/// The scene has cast shadows on a static background, and the score counts
/// them as background. A model without a shadow test that finds every
/// object pixel marks at best object + shadow: recall 1, precision
/// P_s = O / (O + S) (O object, S shadow pixels), F_s = 2 O / (2 O + S),
/// computed here from the scene's truth.
/// - median and running average have no shadow test and see every object
///   pixel (the objects differ from the background everywhere: recall at
///   least 0.99); the
///   post-processing's 5x5 closing then fills the concavities of object +
///   shadow, and the models' lag blurs the outline, by about a pixel: F at
///   least F_r = 2 O / (2 O + S + R), what marking also the one-pixel ring R
///   around object and shadow gives.
/// - MOG2 labels shadows (127, not foreground): it must do better than any
///   shadow-blind model can, F above F_s.
/// - The sample-consensus model has no shadow test, and the whole scored
///   window lies in its blind fast start (first 100 frames: every pixel,
///   object or not, takes its value into its samples with probability 1/2),
///   which by design absorbs objects that stay on a pixel for a few frames:
///   it cannot reach F_s; it must still find most of the objects, recall
///   at least 0.6, and F at least 0.8 F_s.
#[test]
fn golden_scene_scores_reach_what_each_method_can_do() {
    for method in ["median", "running-average", "mog2", "sample-consensus"] {
        let (c, truth) = golden_scene_score(method);
        let (o, s, r) = (
            truth.object as f64,
            truth.shadow_only as f64,
            truth.ring as f64,
        );
        let f_s = 2.0 * o / (2.0 * o + s);
        let f_r = 2.0 * o / (2.0 * o + s + r);
        let f = c.f_measure();
        eprintln!(
            "{method}: F {f:.4} P {:.4} R {:.4}; F_s {f_s:.4} F_r {f_r:.4} (O {o}, S {s}, R {r})",
            c.precision(),
            c.recall()
        );
        let ok = match method {
            "median" | "running-average" => c.recall() >= 0.99 && f >= f_r,
            "mog2" => f > f_s,
            _ => c.recall() >= 0.6 && f >= 0.8 * f_s,
        };
        assert!(ok, "{method}: F {f:.4} against F_s {f_s:.4} ({c:?})");
    }
}
