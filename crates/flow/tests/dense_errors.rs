//! Bad input to the dense methods gives typed errors, never a panic:
//! frames of different sizes, a 1x1 image, NaN in an initial flow, an
//! output of the wrong size, out-of-range parameters, unknown names.

use flow::FlowError;
use flow::dense::{DenseFlow, registry};
use imaging::{FlowField, Image};

fn every_method() -> Vec<Box<dyn DenseFlow + Send>> {
    registry::methods()
        .iter()
        .map(|m| registry::by_name(m.name, &[]).unwrap())
        .collect()
}

#[test]
fn frames_of_different_sizes() {
    let (a, b) = (
        Image::<u8>::new(16, 12).unwrap(),
        Image::<u8>::new(16, 13).unwrap(),
    );
    for mut m in every_method() {
        let r = m.compute(a.as_ref(), b.as_ref());
        assert!(
            matches!(
                r,
                Err(FlowError::FrameSizeMismatch {
                    first: (16, 12),
                    second: (16, 13)
                })
            ),
            "{}: {r:?}",
            m.name()
        );
    }
}

#[test]
fn a_one_pixel_image() {
    let a = Image::<u8>::new(1, 1).unwrap();
    for mut m in every_method() {
        let r = m.compute(a.as_ref(), a.as_ref());
        assert!(
            matches!(
                r,
                Err(FlowError::ImageTooSmall {
                    width: 1,
                    height: 1,
                    ..
                })
            ),
            "{}: {r:?}",
            m.name()
        );
    }
}

#[test]
fn nan_in_the_initial_flow() {
    let a = Image::<u8>::from_fn(16, 12, |x, y| (x * 13 + y * 7) as u8).unwrap();
    let mut init = FlowField::new(16, 12).unwrap();
    init.set(5, 3, [f32::NAN, 0.0]);
    let mut out = FlowField::new(16, 12).unwrap();
    for mut m in every_method() {
        let r = m.compute_into(a.as_ref(), a.as_ref(), Some(init.as_ref()), out.as_mut());
        assert!(
            matches!(r, Err(FlowError::NonFiniteFlow { x: 5, y: 3 })),
            "{}: {r:?}",
            m.name()
        );
    }
}

#[test]
fn an_output_of_the_wrong_size() {
    let a = Image::<u8>::new(16, 12).unwrap();
    let mut out = FlowField::new(8, 12).unwrap();
    for mut m in every_method() {
        let r = m.compute_into(a.as_ref(), a.as_ref(), None, out.as_mut());
        assert!(
            matches!(
                r,
                Err(FlowError::Imaging(
                    imaging::ImagingError::SizeMismatch { .. }
                ))
            ),
            "{}: {r:?}",
            m.name()
        );
    }
}

#[test]
fn unknown_method_key_and_value() {
    let r = registry::by_name("deepflow", &[]);
    assert!(matches!(r, Err(FlowError::UnknownMethod { .. })));
    let r = registry::by_name("tvl1", &[("lamda".into(), "0.1".into())]);
    assert!(matches!(
        r,
        Err(FlowError::BadSetting { method: "tvl1", .. })
    ));
    let r = registry::by_name("farneback", &[("winsize".into(), "big".into())]);
    assert!(matches!(
        r,
        Err(FlowError::BadSetting {
            method: "farneback",
            ..
        })
    ));
}

#[test]
fn out_of_range_parameters() {
    for (m, k, v) in [
        ("horn-schunck", "lambda", "0"),
        ("horn-schunck", "levels", "0"),
        ("farneback", "poly_n", "6"),
        ("farneback", "pyr_scale", "1.5"),
        ("tvl1", "tau", "0.5"),
        ("tvl1", "median", "4"),
        ("lucas-kanade", "window_sigma", "-1"),
        ("dis", "patch_size", "3"),
        ("dis", "patch_size", "17"),
        ("dis", "patch_stride", "0"),
        ("dis", "patch_stride", "9"),
        ("dis", "iterations", "0"),
        ("dis", "omega", "2"),
        ("dis", "warps", "0"),
        ("dis", "step", "0"),
        ("dis", "finest_scale", "11"),
    ] {
        let r = registry::by_name(m, &[(k.into(), v.into())]);
        assert!(
            matches!(r, Err(FlowError::InvalidParameter { .. })),
            "{m} {k}={v}: {:?}",
            r.err()
        );
    }
}

#[test]
fn dis_presets_by_name_and_a_bad_one() {
    for p in ["ultrafast", "fast", "medium", "fine", "accurate"] {
        let m = registry::by_name("dis", &[("preset".into(), p.into())]).expect(p);
        assert_eq!(m.name(), "dis");
    }
    let r = registry::by_name("dis", &[("preset".into(), "turbo".into())]);
    assert!(
        matches!(
            r,
            Err(FlowError::BadSetting {
                method: "dis",
                ref key,
                ..
            }) if key == "preset"
        ),
        "{:?}",
        r.err()
    );
}

/// The smallest accepted frames (and thin ones, smaller than a DIS patch
/// or a pyramid level) give a finite field of the right size, no panic.
#[test]
fn tiny_and_thin_frames_give_finite_flow() {
    for (w, h) in [(2, 2), (2, 9), (9, 2), (5, 3), (7, 7), (17, 5)] {
        let a = Image::<u8>::from_fn(w, h, |x, y| (x * 37 + y * 91) as u8).unwrap();
        let b = Image::<u8>::from_fn(w, h, |x, y| (x * 37 + y * 91 + 20) as u8).unwrap();
        for mut m in every_method() {
            let f = m
                .compute(a.as_ref(), b.as_ref())
                .unwrap_or_else(|e| panic!("{} {w}x{h}: {e}", m.name()));
            assert_eq!(f.dims(), (w, h));
            assert!(
                f.as_slice()
                    .iter()
                    .all(|v| v[0].is_finite() && v[1].is_finite()),
                "{} {w}x{h}: non-finite flow",
                m.name()
            );
        }
    }
}
