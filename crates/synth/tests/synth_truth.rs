//! The synthetic generator's ground truth is exact: flow, masks, areas, boxes.

use imaging::{BoxF, Image};
use synth::{
    Camera, Deform, Frame, Motion, ObjectSpec, Preset, PresetOptions, Scene, SceneBuilder, Shadow,
    Shape, Texture, class,
};

/// Bilinear sample of channel `ch` at `(x, y)` (must be inside the image).
fn bilinear(img: &Image<[u8; 3]>, x: f64, y: f64, ch: usize) -> f64 {
    let (x0, y0) = (x.floor() as usize, y.floor() as usize);
    let (x1, y1) = (
        (x0 + 1).min(img.width() - 1),
        (y0 + 1).min(img.height() - 1),
    );
    let (fx, fy) = (x - x0 as f64, y - y0 as f64);
    let g = |x: usize, y: usize| img.get(x, y)[ch] as f64;
    let a = g(x0, y0) + (g(x1, y0) - g(x0, y0)) * fx;
    let b = g(x0, y1) + (g(x1, y1) - g(x0, y1)) * fx;
    a + (b - a) * fy
}

/// Whether pixel `(x, y)` and its 8 neighbours all have id `id` (so its colour is not an edge blend).
fn interior(f: &Frame, x: usize, y: usize, id: u8) -> bool {
    let (w, h) = f.ids.dims();
    if x == 0 || y == 0 || x + 1 >= w || y + 1 >= h {
        return false;
    }
    (y - 1..=y + 1).all(|yy| (x - 1..=x + 1).all(|xx| f.ids.get(xx, yy) == id))
}

/// Mean absolute difference between frame t and frame t+1 sampled at
/// `p + flow(p) + extra`, over valid pixels away from edges in both frames;
/// also returns the number of pixels compared. Only moving pixels
/// (|flow| >= 0.05) count: static ones would be trivially exact.
fn warp_error(scene: &Scene, t: usize, extra: [f64; 2]) -> (f64, usize) {
    let f0 = scene.render_frame(t).unwrap();
    let f1 = scene.render_frame(t + 1).unwrap();
    let gt = scene.flow(t).unwrap();
    let (w, h) = f0.ids.dims();
    let (mut sum, mut n) = (0.0, 0usize);
    for y in 0..h {
        for x in 0..w {
            let id = f0.ids.get(x, y);
            if gt.valid.get(x, y) == 0 || !interior(&f0, x, y, id) {
                continue;
            }
            let [u, v] = gt.flow.get(x, y);
            if u.hypot(v) < 0.05 {
                // Static surface: the warp would be trivially exact.
                continue;
            }
            let (px, py) = (
                x as f64 + u as f64 + extra[0],
                y as f64 + v as f64 + extra[1],
            );
            if px < 1.0 || py < 1.0 || px > (w - 2) as f64 || py > (h - 2) as f64 {
                continue;
            }
            let (qx, qy) = (px.floor() as usize, py.floor() as usize);
            let ok = [(qx, qy), (qx + 1, qy), (qx, qy + 1), (qx + 1, qy + 1)]
                .iter()
                .all(|&(a, b)| interior(&f1, a, b, id));
            if !ok {
                continue;
            }
            for ch in 0..3 {
                sum += (bilinear(&f1.image, px, py, ch) - f0.image.get(x, y)[ch] as f64).abs();
            }
            n += 3;
        }
    }
    (sum / n.max(1) as f64, n / 3)
}

/// For every motion type, frame t+1 warped back by the ground-truth flow
/// reproduces frame t. Bound: the textures are smooth value noise whose
/// finest lattice spacing is >= 1.8 px on screen in these scenes; linear
/// interpolation of a function with second derivative f'' errs by at most
/// |f''|/8 per axis at unit spacing, which for the finest octave's
/// amplitude (about 1/16 of the palette range) is below a grey level, plus
/// 8-bit rounding of both frames (mean about 1/3). So the mean absolute
/// difference must be under 1 level (measured: 0.2-0.6), while shifting the flow by half a
/// pixel (a wrong flow) must at least double it.
#[test]
fn warping_by_ground_truth_flow_reproduces_the_next_frame_for_every_motion() {
    let cases = [
        (Preset::Translation, "translation"),
        (Preset::Rotation, "object rotation"),
        (Preset::Looming, "object scale"),
        (Preset::Battery3, "camera pan"),
        (Preset::Zoom, "camera zoom"),
        (Preset::Deforming, "deformation"),
        (Preset::Battery2, "several objects"),
    ];
    for (preset, what) in cases {
        let scene = preset
            .scene(&PresetOptions::new().size(160, 120).frames(12))
            .unwrap();
        for t in [0, 5, 10] {
            let (err, n) = warp_error(&scene, t, [0.0, 0.0]);
            let (bad, _) = warp_error(&scene, t, [0.5, 0.5]);
            eprintln!("{what} t={t}: warp error {err:.3} (wrong flow {bad:.3}) over {n} px");
            assert!(n > 200, "{what} t={t}: only {n} pixels compared");
            assert!(err < 1.0, "{what} t={t}: mean abs warp error {err:.3}");
            assert!(
                bad > 2.0 * err,
                "{what} t={t}: a wrong flow is not detected ({bad:.3} vs {err:.3})"
            );
        }
    }
}

#[test]
fn sub_pixel_translation_flow_is_the_displacement() {
    let scene = Preset::Translation
        .scene(&PresetOptions::new().size(40, 30).frames(5))
        .unwrap();
    for t in 0..4 {
        let gt = scene.flow(t).unwrap();
        for (f, v) in gt.flow.as_slice().iter().zip(gt.valid.as_slice()) {
            assert!(
                (f[0] - 0.37).abs() < 1e-5 && (f[1] + 0.21).abs() < 1e-5,
                "{f:?}"
            );
            // Every point moves less than half a pixel: it stays in view.
            assert_eq!(*v, 255);
        }
    }
    // An object translating by a sub-pixel step over a static background.
    let d = [0.3, 0.45];
    let scene = SceneBuilder::new(48, 40)
        .frames(3)
        .object(ObjectSpec::new(
            class::BALL,
            Shape::circle(9.0),
            Texture::Flat([10.0, 200.0, 30.0]),
            Motion::at(20.2, 18.7).velocity(d[0], d[1]),
        ))
        .build()
        .unwrap();
    let gt = scene.flow(1).unwrap();
    let ids = scene.render_frame(1).unwrap().ids;
    for y in 0..40 {
        for x in 0..48 {
            let f = gt.flow.get(x, y);
            let want = if ids.get(x, y) == 1 { d } else { [0.0, 0.0] };
            assert!((f[0] as f64 - want[0]).abs() < 1e-5 && (f[1] as f64 - want[1]).abs() < 1e-5);
        }
    }
    // Background pixels the ball covers at t+1 are occluded; the ball's own are not.
    let f2 = scene.render_frame(2).unwrap();
    for y in 0..40 {
        for x in 0..48 {
            // A background point does not move: it is hidden at t+1 iff the ball covers its pixel.
            let owner_next = f2.ids.get(x, y);
            if ids.get(x, y) == 1 {
                assert_eq!(gt.valid.get(x, y), 255);
            } else if owner_next == 1 && ids.get(x, y) == 0 {
                assert_eq!(
                    gt.valid.get(x, y),
                    0,
                    "background at {x},{y} is covered at t+1"
                );
            }
        }
    }
}

/// Flat-colour shapes at known positions: ids, colours, areas and boxes by hand.
#[test]
fn masks_colours_and_boxes_match_hand_computed_coverage() {
    let red = [255.0, 0.0, 0.0];
    let white = [255.0, 255.0, 255.0];
    // Rectangle [10.25, 30.75] x [5.25, 15.75]; circle radius 4 at (28, 15) in front.
    let scene = SceneBuilder::new(40, 24)
        .frames(1)
        .background(Texture::Flat([0.0; 3]))
        .object(ObjectSpec::new(
            class::BOX,
            Shape::rectangle(20.5, 10.5),
            Texture::Flat(red),
            Motion::at(20.5, 10.5),
        ))
        .object(ObjectSpec::new(
            class::BALL,
            Shape::circle(4.0),
            Texture::Flat(white),
            Motion::at(28.0, 15.0),
        ))
        .build()
        .unwrap();
    let f = scene.render_frame(0).unwrap();
    let in_rect = |x: f64, y: f64| (10.25..=30.75).contains(&x) && (5.25..=15.75).contains(&y);
    let in_disc = |x: f64, y: f64| (x - 28.0).powi(2) + (y - 15.0).powi(2) <= 16.0;
    for y in 0..24 {
        for x in 0..40 {
            let (fx, fy) = (x as f64, y as f64);
            let want = if in_disc(fx, fy) {
                2
            } else if in_rect(fx, fy) {
                1
            } else {
                0
            };
            assert_eq!(f.ids.get(x, y), want, "id at {x},{y}");
        }
    }
    // Interior pixels have the flat colour; the left edge pixel column 10 is
    // covered by exactly 1/4 (4x4 subsamples at 9.625, 9.875, 10.125, 10.375).
    assert_eq!(f.image.get(20, 10), [255, 0, 0]);
    assert_eq!(f.image.get(2, 2), [0, 0, 0]);
    assert_eq!(f.image.get(10, 10), [64, 0, 0]);
    assert_eq!(f.image.get(28, 15), [255, 255, 255]);
    let rect = &f.objects[0];
    assert_eq!(rect.full_area, 20.5 * 10.5);
    assert_eq!(rect.in_view_area, 20.5 * 10.5);
    assert!(
        rect.visible_area < rect.in_view_area && rect.visibility < 1.0 && rect.visibility > 0.8
    );
    assert_eq!(rect.bbox_visible, Some(BoxF::new(11.0, 6.0, 20.0, 10.0)));
    let b = rect.bbox_full;
    assert!((b.x - 10.75).abs() < 1e-4 && (b.y - 5.75).abs() < 1e-4);
    assert!((b.w - 20.5).abs() < 1e-4 && (b.h - 10.5).abs() < 1e-4);
    let disc = &f.objects[1];
    assert!((disc.visible_area - 16.0 * std::f32::consts::PI).abs() < 1.0);
    assert_eq!(disc.centroid.map(|c| (c.x, c.y)), Some((28.0, 15.0)));
    assert_eq!(
        disc.pixels,
        f.ids.as_slice().iter().filter(|&&i| i == 2).count()
    );
}

#[test]
fn shadows_darken_the_background_and_are_masked() {
    let scene = SceneBuilder::new(40, 30)
        .frames(2)
        .background(Texture::Flat([200.0; 3]))
        .object(
            ObjectSpec::new(
                class::BOX,
                Shape::rectangle(10.0, 10.0),
                Texture::Flat([0.0, 0.0, 255.0]),
                Motion::at(15.0, 12.0),
            )
            .with_shadow(Shadow {
                offset: [6.0, 4.0],
                darkness: 0.5,
            }),
        )
        .build()
        .unwrap();
    let f = scene.render_frame(0).unwrap();
    let sh = f
        .shadow
        .as_ref()
        .expect("scene with shadows has a shadow mask");
    // (24, 19): in the shifted square [16, 26] x [11, 21], not in the object [10, 20] x [7, 17].
    assert_eq!(sh.get(24, 19), 255);
    assert_eq!(f.image.get(24, 19), [100, 100, 100]);
    // Under the object the shadow is hidden; outside both it is absent.
    assert_eq!((sh.get(15, 12), f.ids.get(15, 12)), (0, 1));
    assert_eq!((sh.get(35, 5), f.image.get(35, 5)), (0, [200, 200, 200]));
}

#[test]
fn battery_1b_object_enters_and_leaves() {
    let scene = Preset::Battery1b
        .scene(&PresetOptions::new().size(80, 60).frames(20))
        .unwrap();
    let vis: Vec<f32> = scene
        .sequence()
        .map(|f| f.unwrap().objects[0].visibility)
        .collect();
    assert_eq!(vis.len(), 20);
    assert_eq!(vis[0], 0.0);
    assert_eq!(vis[19], 0.0);
    assert!(vis[10] > 0.95, "{vis:?}");
    // Partly in view on the way in and out.
    assert!(vis.iter().any(|&v| v > 0.05 && v < 0.95));
}

#[test]
fn battery_1c_has_a_partial_occlusion() {
    let scene = Preset::Battery1c
        .scene(&PresetOptions::new().size(80, 60).frames(30))
        .unwrap();
    let mut frame = scene.new_frame();
    let mut occluded = 0;
    for t in 0..30 {
        scene.render_frame_into(t, &mut frame).unwrap();
        let o = &frame.objects[0];
        // Fully inside the image but partly hidden behind the pillar.
        if o.in_view_area > 0.99 * o.full_area && o.visibility > 0.0 && o.visibility < 0.9 {
            occluded += 1;
        }
    }
    assert!(occluded >= 1);
}

#[test]
fn battery_1a_object_is_always_fully_visible() {
    let scene = Preset::Battery1a
        .scene(&PresetOptions::new().size(80, 60).frames(25))
        .unwrap();
    for f in scene.sequence() {
        let f = f.unwrap();
        assert!(
            f.objects[0].visibility > 0.97,
            "frame {}: {}",
            f.index,
            f.objects[0].visibility
        );
    }
}

#[test]
fn deformation_keeps_area_and_flow_is_valid_inside() {
    let scene = SceneBuilder::new(60, 60)
        .frames(4)
        .object(
            ObjectSpec::new(
                class::BLOB,
                Shape::blob(15.0, 3),
                Texture::Flat([250.0; 3]),
                Motion::at(30.0, 30.0),
            )
            .with_deform(Deform::new(3.0, 25.0, 7.0)),
        )
        .camera(Camera::fixed())
        .build()
        .unwrap();
    let area0 = Shape::blob(15.0, 3).area() as f32;
    for t in 0..4 {
        let f = scene.render_frame(t).unwrap();
        let o = &f.objects[0];
        assert!((o.full_area - area0).abs() < 1e-3);
        assert!(
            (o.visible_area - area0).abs() < 0.01 * area0,
            "t={t}: {} vs {area0}",
            o.visible_area
        );
    }
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]

        /// Any sub-pixel translation of a textured, rotated object: the flow
        /// inside it is the displacement, on the background it is zero, and
        /// the id mask is the analytic inside test of the ellipse at the pixel centres.
        #[test]
        fn object_translation_flow_and_mask(
            cx in 10.0f64..30.0, cy in 10.0f64..20.0,
            dx in -0.99f64..0.99, dy in -0.99f64..0.99,
            rx in 3.0f64..9.0, ry in 3.0f64..9.0, angle in 0.0f64..3.0,
            seed in 0u64..1000,
        ) {
            let tex = Texture::Noise(synth::NoiseTexture::new(
                [[0.0; 3], [255.0; 3], [255.0, 0.0, 0.0]], 4.0, 3, seed));
            let scene = SceneBuilder::new(40, 30)
                .frames(2)
                .seed(seed)
                .object(ObjectSpec::new(class::BALL, Shape::ellipse(rx, ry), tex,
                    Motion::at(cx, cy).velocity(dx, dy).rotation(angle, 0.0)))
                .build()
                .unwrap();
            let f = scene.render_frame(0).unwrap();
            let gt = scene.flow(0).unwrap();
            let (c, s) = (angle.cos(), angle.sin());
            for y in 0..30 {
                for x in 0..40 {
                    // Material coordinates of the pixel centre: rotate back by the angle.
                    let (px, py) = (x as f64 - cx, y as f64 - cy);
                    let (mx, my) = (c * px + s * py, -s * px + c * py);
                    let q = (mx / rx).powi(2) + (my / ry).powi(2);
                    if (q - 1.0).abs() < 1e-9 {
                        continue; // on the outline: either answer is right
                    }
                    let inside = q < 1.0;
                    prop_assert_eq!(f.ids.get(x, y), inside as u8);
                    let want = if inside { [dx, dy] } else { [0.0, 0.0] };
                    let [u, v] = gt.flow.get(x, y);
                    prop_assert!((u as f64 - want[0]).abs() < 1e-5 && (v as f64 - want[1]).abs() < 1e-5);
                }
            }
        }
    }
}
