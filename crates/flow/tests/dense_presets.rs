//! Every dense method on synthetic scenes with exact flow (the
//! `translation`, `rotation`, `looming`, `zoom` and `deforming` presets at
//! 160x120, and two objects moving differently over a static background):
//! the mean end-point error over the pixels the truth marks visible in
//! both frames (over the moving object's pixels for the object presets,
//! where the motion is) must stay under a bound per method and scene.
//!
//! How the bounds were set: each is the EPE measured when the method was
//! written (`cargo test -p flow --test dense_presets -- --nocapture` prints
//! the table) plus about 30 % for platform float differences, rounded up;
//! and each test also asserts the bound is under half the EPE of the zero
//! field, so a method that stops estimating motion fails however the bound
//! drifts.

use flow::dense::{
    DenseFlow, DenseLucasKanade, DenseLucasKanadeParams, Dis, DisParams, DisPreset, Farneback,
    FarnebackParams, HornSchunck, HornSchunckParams, TvL1, TvL1Params,
};
use flow::metrics::FlowScore;
use imaging::{FlowField, GrayImage, Image, color::rgb_to_gray};
use synth::{
    Motion, NoiseTexture, ObjectSpec, Preset, PresetOptions, Scene, SceneBuilder, Shape, Texture,
    class, default_background,
};

struct Pair {
    a: GrayImage,
    b: GrayImage,
    gt: FlowField,
    valid: GrayImage,
}

fn from_scene(scene: &Scene, t: usize, object_only: bool) -> Pair {
    let fa = scene.render_frame(t).expect("frame t");
    let fb = scene.render_frame(t + 1).expect("frame t+1");
    let truth = scene.flow(t).expect("flow t");
    let mut valid = truth.valid;
    if object_only {
        for (v, &id) in valid.as_mut_slice().iter_mut().zip(fa.ids.as_slice()) {
            if id == 0 {
                *v = 0;
            }
        }
    }
    Pair {
        a: rgb_to_gray(fa.image.as_ref()),
        b: rgb_to_gray(fb.image.as_ref()),
        gt: truth.flow,
        valid,
    }
}

fn preset(p: Preset, t: usize) -> Pair {
    let scene = p
        .scene(&PresetOptions::new().size(160, 120))
        .expect("preset scene");
    let object_only = matches!(p, Preset::Rotation | Preset::Looming | Preset::Deforming);
    from_scene(&scene, t, object_only)
}

/// Two textured objects, one moving right-down by (1.6, 0.8) px/frame, the
/// other left by 1.2 px/frame, over a static background (scored on the
/// objects' pixels).
fn two_objects() -> Pair {
    let tex = |seed| {
        Texture::Noise(NoiseTexture::new(
            [
                [150.0, 20.0, 20.0],
                [250.0, 110.0, 60.0],
                [230.0, 200.0, 40.0],
            ],
            4.0,
            3,
            seed,
        ))
    };
    let scene = SceneBuilder::new(160, 120)
        .frames(4)
        .background(default_background(7))
        .object(ObjectSpec::new(
            class::BOX,
            Shape::rectangle(40.0, 30.0),
            tex(1),
            Motion::at(50.0, 45.0).velocity(1.6, 0.8),
        ))
        .object(ObjectSpec::new(
            class::BALL,
            Shape::circle(18.0),
            tex(2),
            Motion::at(115.0, 75.0).velocity(-1.2, 0.0),
        ))
        .build()
        .expect("scene");
    from_scene(&scene, 1, true)
}

fn score(m: &mut dyn DenseFlow, p: &Pair) -> (f64, f64) {
    let f = m.compute(p.a.as_ref(), p.b.as_ref()).expect("flow");
    let s = FlowScore::compute(f.as_ref(), p.gt.as_ref(), Some(p.valid.as_ref())).expect("score");
    let zero = Image::zeros_like(p.gt.as_ref());
    let z =
        FlowScore::compute(zero.as_ref(), p.gt.as_ref(), Some(p.valid.as_ref())).expect("score");
    (s.epe, z.epe)
}

fn check(m: &mut dyn DenseFlow, bounds: [f64; 6]) {
    let scenes = [
        ("translation", preset(Preset::Translation, 3)),
        ("rotation", preset(Preset::Rotation, 5)),
        ("looming", preset(Preset::Looming, 10)),
        ("zoom", preset(Preset::Zoom, 10)),
        ("deforming", preset(Preset::Deforming, 10)),
        ("two-objects", two_objects()),
    ];
    let mut failures = Vec::new();
    for ((name, p), bound) in scenes.iter().zip(bounds) {
        let (e, z) = score(m, p);
        println!(
            "{:<14} {:<12} epe {e:.4} (zero field {z:.4}, bound {bound})",
            m.name(),
            name
        );
        if bound >= 0.5 * z {
            failures.push(format!(
                "{name}: bound {bound} is not under half the zero-field EPE {z}"
            ));
        }
        if e.is_nan() || e > bound {
            failures.push(format!("{name}: EPE {e:.4} > {bound}"));
        }
    }
    assert!(failures.is_empty(), "{}: {failures:?}", m.name());
}

#[test]
fn horn_schunck_coarse_to_fine_recovers_the_presets() {
    let mut m = HornSchunck::new(HornSchunckParams::default()).unwrap();
    check(&mut m, BOUNDS_HS);
}

#[test]
fn lucas_kanade_recovers_the_presets() {
    let mut m = DenseLucasKanade::new(DenseLucasKanadeParams::default()).unwrap();
    check(&mut m, BOUNDS_LK);
}

#[test]
fn farneback_recovers_the_presets() {
    let mut m = Farneback::new(FarnebackParams::default()).unwrap();
    check(&mut m, BOUNDS_FB);
}

#[test]
fn tvl1_recovers_the_presets() {
    let mut m = TvL1::new(TvL1Params::default()).unwrap();
    check(&mut m, BOUNDS_TV);
}

#[test]
fn dis_medium_recovers_the_presets() {
    let mut m = Dis::new(DisParams::preset(DisPreset::Medium)).unwrap();
    check(&mut m, BOUNDS_DIS_MEDIUM);
}

#[test]
fn dis_fine_recovers_the_presets() {
    let mut m = Dis::new(DisParams::preset(DisPreset::Fine)).unwrap();
    check(&mut m, BOUNDS_DIS_FINE);
}

/// The single-scale method of the notes handles the sub-pixel translation
/// (0.43 px) but not the two objects' 1.2-1.8 px: what the coarse-to-fine
/// variant is for.
#[test]
fn single_scale_horn_schunck_needs_small_motion() {
    let mut m = HornSchunck::new(HornSchunckParams::single_scale()).unwrap();
    let (e, z) = score(&mut m, &preset(Preset::Translation, 3));
    println!("single-scale translation {e:.4} zero {z:.4}");
    assert!(e < 0.25 * z, "translation EPE {e} vs zero {z}");
    let p = two_objects();
    let (es, _) = score(&mut m, &p);
    let mut c2f = HornSchunck::new(HornSchunckParams::default()).unwrap();
    let (ec, _) = score(&mut c2f, &p);
    println!("two objects: single {es:.4} coarse-to-fine {ec:.4}");
    assert!(
        ec < 0.7 * es,
        "coarse to fine {ec} should beat single scale {es} on large motion"
    );
}

// (translation, rotation, looming, zoom, deforming, two objects)
const BOUNDS_HS: [f64; 6] = [0.03, 0.13, 0.10, 0.06, 0.37, 0.11];
const BOUNDS_LK: [f64; 6] = [0.14, 0.09, 0.20, 0.35, 0.18, 0.13];
const BOUNDS_FB: [f64; 6] = [0.08, 0.12, 0.14, 0.27, 0.27, 0.06];
const BOUNDS_TV: [f64; 6] = [0.03, 0.13, 0.10, 0.04, 0.22, 0.12];
// DIS at 160x120: the medium preset searches at half resolution (its
// rotation and looming errors are the patch grid's), fine at full
const BOUNDS_DIS_MEDIUM: [f64; 6] = [0.03, 0.25, 0.22, 0.07, 0.41, 0.18];
const BOUNDS_DIS_FINE: [f64; 6] = [0.06, 0.12, 0.13, 0.10, 0.25, 0.08];
