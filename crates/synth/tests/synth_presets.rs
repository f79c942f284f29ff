//! Presets, determinism, options and error handling of the synthetic generator.

use imaging::{Image, ImagingError};
use synth::SynthError;
use synth::{
    FlowTruth, Illumination, Motion, ObjectSpec, Preset, PresetOptions, SceneBuilder, Shape,
    Texture, class, presets,
};

#[test]
fn presets_have_unique_names_and_round_trip() {
    let list = presets();
    assert_eq!(list.len(), 15);
    for (i, p) in list.iter().enumerate() {
        assert_eq!(Preset::from_name(p.name), Some(p.preset));
        assert_eq!(p.preset.name(), p.name);
        assert!(!p.description.is_empty() && !p.description.contains('\n'));
        assert!(list[..i].iter().all(|q| q.name != p.name));
    }
    for name in [
        "battery-1a",
        "battery-1b",
        "battery-1c",
        "battery-2",
        "battery-3",
        "battery-4",
        "battery-5",
        "battery-6",
    ] {
        assert!(Preset::from_name(name).is_some(), "{name} missing");
    }
    assert_eq!(Preset::from_name("nope"), None);
    assert_eq!(
        Preset::Translation.info().to_string(),
        "translation  textured plane translating by (0.37, -0.21) px per frame: flow is that constant (320x240, 10 frames)"
    );
}

#[test]
fn every_preset_renders_at_default_and_tiny_sizes() {
    for p in presets() {
        let scene = p.preset.scene(&PresetOptions::new()).unwrap();
        assert_eq!(
            (scene.width(), scene.height(), scene.frames()),
            (p.width, p.height, p.frames)
        );
        for t in [0, p.frames - 1] {
            let f = scene.render_frame(t).unwrap();
            assert_eq!(f.objects.len(), scene.objects().len());
        }
        scene.flow(p.frames - 2).unwrap();
        for (w, h, n) in [(8, 6, 3), (1, 1, 2), (3, 17, 1)] {
            let s = p
                .preset
                .scene(&PresetOptions::new().size(w, h).frames(n))
                .unwrap();
            for f in s.sequence() {
                let f = f.unwrap();
                assert_eq!(f.image.dims(), (w, h));
                assert_eq!(f.flow.is_some(), f.index + 1 < n);
            }
        }
    }
}

/// Battery semantics: fixed vs moving camera, static vs moving objects, classes.
#[test]
fn battery_presets_have_the_stated_camera_objects_and_classes() {
    let opts = PresetOptions::new().size(64, 48).frames(8);
    let camera_moves = |p: Preset| {
        let s = p.scene(&opts).unwrap();
        s.camera_at(0.0) != s.camera_at(7.0)
    };
    let moving_objects = |p: Preset| {
        let s = p.scene(&opts).unwrap();
        s.objects()
            .iter()
            .filter(|o| o.motion.pose_at(0.0) != o.motion.pose_at(7.0))
            .count()
    };
    let classes = |p: Preset| {
        let s = p.scene(&opts).unwrap();
        let mut c: Vec<u16> = s.objects().iter().map(|o| o.class).collect();
        c.sort_unstable();
        c.dedup();
        (s.objects().len(), c.len())
    };
    for p in [
        Preset::Battery1a,
        Preset::Battery1b,
        Preset::Battery1c,
        Preset::Battery2,
    ] {
        assert!(!camera_moves(p), "{p:?}");
    }
    for p in [
        Preset::Battery3,
        Preset::Battery4,
        Preset::Battery5,
        Preset::Battery6,
    ] {
        assert!(camera_moves(p), "{p:?}");
    }
    assert_eq!(moving_objects(Preset::Battery1a), 1);
    assert_eq!(moving_objects(Preset::Battery1c), 1);
    assert!(moving_objects(Preset::Battery2) >= 2);
    assert_eq!(moving_objects(Preset::Battery3), 0);
    assert_eq!(moving_objects(Preset::Battery4), 0);
    assert_eq!(moving_objects(Preset::Battery5), 0);
    assert!(moving_objects(Preset::Battery6) >= 1);
    assert_eq!(classes(Preset::Battery3).0, 1);
    let (n4, c4) = classes(Preset::Battery4);
    assert!(n4 >= 2 && c4 == 1);
    let (n5, c5) = classes(Preset::Battery5);
    assert!(n5 >= 2 && c5 >= 2);
    let (n6, c6) = classes(Preset::Battery6);
    assert!(n6 >= 2 && c6 >= 2);
}

#[test]
fn same_seed_same_bytes_different_seed_different_bytes() {
    let opts = PresetOptions::new().size(48, 36).frames(4).noise(3.0);
    for preset in [Preset::Battery6, Preset::Background, Preset::Deforming] {
        let a = preset.scene(&opts.seed(7)).unwrap();
        let b = preset.scene(&opts.seed(7)).unwrap();
        let c = preset.scene(&opts.seed(8)).unwrap();
        for t in 0..3 {
            let (fa, fb, fc) = (
                a.render_frame(t).unwrap(),
                b.render_frame(t).unwrap(),
                c.render_frame(t).unwrap(),
            );
            assert_eq!(fa.image, fb.image);
            assert_eq!(fa.ids, fb.ids);
            assert_eq!(fa.objects, fb.objects);
            assert_ne!(fa.image, fc.image);
            assert_eq!(a.flow(t).unwrap(), b.flow(t).unwrap());
        }
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let scene = Preset::Battery2
        .scene(&PresetOptions::new().size(96, 72).frames(3).noise(2.0))
        .unwrap();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap();
    let run = |pool: &rayon::ThreadPool| {
        pool.install(|| (scene.render_frame(1).unwrap(), scene.flow(1).unwrap()))
    };
    let ((f1, g1), (f3, g3)) = (run(&one), run(&three));
    assert_eq!(
        (f1.image, f1.ids, f1.objects),
        (f3.image, f3.ids, f3.objects)
    );
    assert_eq!(g1, g3);
}

#[test]
fn reused_frame_buffers_give_the_same_result() {
    let scene = Preset::Background
        .scene(&PresetOptions::new().size(40, 30).frames(5))
        .unwrap();
    let mut frame = scene.new_frame();
    let mut gt = FlowTruth::new(40, 30).unwrap();
    for t in [3, 1, 3] {
        scene.render_frame_into(t, &mut frame).unwrap();
        scene
            .flow_into(t, gt.flow.as_mut(), gt.valid.as_mut())
            .unwrap();
        let fresh = scene.render_frame(t).unwrap();
        assert_eq!(frame.image, fresh.image);
        assert_eq!(frame.shadow, fresh.shadow);
        assert_eq!(gt, scene.flow(t).unwrap());
    }
    // A buffer from another scene is resized.
    let other = Preset::Battery1a
        .scene(&PresetOptions::new().size(9, 5).frames(2))
        .unwrap();
    other.render_frame_into(0, &mut frame).unwrap();
    assert_eq!(frame.image.dims(), (9, 5));
    assert!(frame.shadow.is_none());
}

#[test]
fn noise_and_illumination_options() {
    let flat = |noise: f32, il: Illumination| {
        SceneBuilder::new(64, 64)
            .frames(10)
            .background(Texture::Flat([100.0; 3]))
            .noise(noise)
            .illumination(il)
            .build()
            .unwrap()
    };
    let clean = flat(0.0, Illumination::NONE).render_frame(0).unwrap();
    assert!(clean.image.as_slice().iter().all(|&p| p == [100, 100, 100]));
    // Noise: zero mean, standard deviation close to sigma.
    let noisy = flat(5.0, Illumination::NONE).render_frame(0).unwrap();
    let vals: Vec<f64> = noisy
        .image
        .as_slice()
        .iter()
        .flat_map(|p| p.map(|c| c as f64 - 100.0))
        .collect();
    let mean = vals.iter().sum::<f64>() / vals.len() as f64;
    let sd = (vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / vals.len() as f64).sqrt();
    assert!(
        mean.abs() < 0.2 && (sd - 5.0).abs() < 0.3,
        "mean {mean}, sd {sd}"
    );
    // Noise differs between frames.
    let s = flat(5.0, Illumination::NONE);
    assert_ne!(
        s.render_frame(1).unwrap().image,
        s.render_frame(2).unwrap().image
    );
    // Illumination: gain 1 + 0.2 sin(2 pi t / 8), offset 10 sin(...) -> at t = 2: 1.2 * 100 + 10.
    let lit = flat(0.0, Illumination::flicker(0.2, 10.0, 8.0))
        .render_frame(2)
        .unwrap();
    assert_eq!(lit.image.get(5, 5), [130, 130, 130]);
}

#[test]
fn invalid_input_is_an_error_not_a_panic() {
    let obj = |shape: Shape, motion: Motion| {
        ObjectSpec::new(class::BALL, shape, Texture::Flat([0.0; 3]), motion)
    };
    assert!(matches!(
        SceneBuilder::new(0, 5).build(),
        Err(SynthError::Imaging(ImagingError::ZeroSize { .. }))
    ));
    assert!(matches!(
        SceneBuilder::new(5, 5).frames(0).build(),
        Err(SynthError::InvalidParameter { name: "frames", .. })
    ));
    assert!(matches!(
        SceneBuilder::new(5, 5).noise(-1.0).build(),
        Err(SynthError::InvalidParameter { name: "noise", .. })
    ));
    assert!(matches!(
        SceneBuilder::new(5, 5).supersample(9).build(),
        Err(SynthError::InvalidParameter {
            name: "supersample",
            ..
        })
    ));
    assert!(matches!(
        SceneBuilder::new(5, 5)
            .object(obj(Shape::circle(-1.0), Motion::at(0.0, 0.0)))
            .build(),
        Err(SynthError::InvalidParameter { name: "shape", .. })
    ));
    // A scale that reaches zero within the sequence.
    let shrinking = Motion::at(0.0, 0.0).scaling(1.0, -0.2);
    assert!(matches!(
        SceneBuilder::new(5, 5)
            .frames(10)
            .object(obj(Shape::circle(1.0), shrinking))
            .build(),
        Err(SynthError::InvalidParameter { name: "motion", .. })
    ));
    assert!(matches!(
        SceneBuilder::new(5, 5)
            .object(obj(Shape::circle(1.0), Motion::at(f64::NAN, 0.0)))
            .build(),
        Err(SynthError::InvalidParameter { name: "motion", .. })
    ));
    assert!(matches!(
        Preset::Battery1a.scene(&PresetOptions::new().size(0, 4)),
        Err(SynthError::Imaging(ImagingError::ZeroSize {
            width: 0,
            height: 4
        }))
    ));
    assert!(matches!(
        Preset::Battery1a.scene(&PresetOptions::new().frames(0)),
        Err(SynthError::InvalidParameter { name: "frames", .. })
    ));
    let scene = Preset::Battery1a
        .scene(&PresetOptions::new().size(8, 6).frames(3))
        .unwrap();
    // Frames 0..3; flow needs the next frame too, so it ends at 1.
    assert!(matches!(
        scene.render_frame(3),
        Err(SynthError::InvalidParameter { name: "t", .. })
    ));
    assert!(matches!(
        scene.flow(2),
        Err(SynthError::InvalidParameter { name: "t", .. })
    ));
    let mut small = FlowTruth::new(7, 6).unwrap();
    let mut valid = Image::<u8>::new(8, 6).unwrap();
    assert!(matches!(
        scene.flow_into(0, small.flow.as_mut(), valid.as_mut()),
        Err(SynthError::Imaging(ImagingError::SizeMismatch { .. }))
    ));
    assert!(matches!(
        scene.flow_into(0, small.flow.as_mut(), small.valid.as_mut()),
        Err(SynthError::Imaging(ImagingError::SizeMismatch {
            expected: (8, 6),
            actual: (7, 6),
            what: "flow"
        }))
    ));
}

/// The fast renderer (lattice cache, corner-uniform pixels) matches the plain
/// reference renderer on every preset.
#[test]
fn fast_renderer_matches_the_reference_renderer() {
    for p in presets() {
        let scene = p
            .preset
            .scene(&PresetOptions::new().size(72, 54).frames(6).noise(1.0))
            .unwrap();
        for t in [0, 3, 5] {
            let fast = scene.render_frame(t).unwrap();
            let slow = scene.render_frame_reference(t).unwrap();
            assert_eq!(fast.ids, slow.ids, "{} t={t}", p.name);
            assert_eq!(fast.shadow, slow.shadow, "{} t={t}", p.name);
            assert_eq!(fast.objects, slow.objects, "{} t={t}", p.name);
            assert_eq!(fast.image, slow.image, "{} t={t}", p.name);
        }
    }
}
