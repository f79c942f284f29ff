//! The work resolution (`recognize_track::work`): the best variant run on
//! frames downscaled by 2 gives id images at the input size that track
//! the objects nearly as well as at full size, and rejects frames of
//! another size.

use imaging::Image;
use recognize_track::metrics::{ObjectScore, mean, score_object};
use recognize_track::{RecognizeTrackError, Variant};
use synth::{Preset, PresetOptions};

const SIZE: (usize, usize) = (320, 240);
const FRAMES: usize = 20;

fn scene() -> (Vec<synth::Frame>, Vec<Image<u16>>) {
    let scene = Preset::Battery2
        .scene(
            &PresetOptions::new()
                .size(SIZE.0, SIZE.1)
                .frames(FRAMES)
                .seed(3),
        )
        .unwrap();
    let frames: Vec<synth::Frame> = (0..FRAMES)
        .map(|t| scene.render_frame(t).unwrap())
        .collect();
    let ids = frames.iter().map(|f| f.ids.map(u16::from)).collect();
    (frames, ids)
}

/// Mean J (over objects, then frames 1..) of best at `factor`.
fn run(factor: usize) -> ObjectScore {
    let (frames, gt) = scene();
    let mut ids: Vec<u16> = gt[0].as_slice().to_vec();
    ids.sort_unstable();
    ids.dedup();
    ids.retain(|&i| i != 0);
    let mut rt = Variant::Best
        .build_at(
            &[(frames[0].image.as_ref(), gt[0].as_ref())],
            &ids,
            0,
            factor,
        )
        .unwrap();
    assert_eq!(rt.work_factor(), factor);
    rt.init(frames[0].image.as_ref(), gt[0].as_ref()).unwrap();
    assert_eq!(rt.ids_image().dims(), SIZE);
    let mut per: Vec<Vec<ObjectScore>> = vec![Vec::new(); ids.len()];
    for t in 1..FRAMES {
        let out = rt.step(frames[t].image.as_ref()).unwrap();
        assert_eq!(out.dims(), SIZE, "ids at the input size");
        for (k, &id) in ids.iter().enumerate() {
            per[k].push(score_object(out.as_ref(), gt[t].as_ref(), id));
        }
    }
    assert_eq!(
        rt.labels().dims(),
        (SIZE.0 / factor, SIZE.1 / factor),
        "labels at the work size"
    );
    mean(&per.iter().map(|v| mean(v)).collect::<Vec<_>>())
}

#[test]
fn half_resolution_tracks_nearly_as_well_as_full() {
    let full = run(1);
    let half = run(2);
    println!(
        "battery-2 320x240: J full {:.3}, half {:.3}",
        full.j, half.j
    );
    // Nearest upscaling of a half-size mask misplaces at most a one-pixel
    // band of the input size along each boundary; the objects here are
    // 30-60 px across, so that band costs a few hundredths of J, not more.
    assert!(
        half.j > full.j - 0.08,
        "half {:.3} vs full {:.3}",
        half.j,
        full.j
    );
    // And the half-size run still tracks: well above what copying the
    // first mask would keep of moving objects.
    assert!(half.j > 0.6, "half-size J {:.3}", half.j);
}

#[test]
fn frames_of_another_size_are_rejected() {
    let (frames, gt) = scene();
    let mut rt = Variant::Best
        .build_at(
            &[(frames[0].image.as_ref(), gt[0].as_ref())],
            &[1, 2, 3],
            0,
            2,
        )
        .unwrap();
    rt.init(frames[0].image.as_ref(), gt[0].as_ref()).unwrap();
    let small = Image::<[u8; 3]>::filled(SIZE.0 / 2, SIZE.1 / 2, [0; 3]).unwrap();
    match rt.step(small.as_ref()) {
        Err(RecognizeTrackError::SizeMismatch { expected, .. }) => assert_eq!(expected, SIZE),
        other => panic!("expected a size mismatch, got {other:?}"),
    }
    assert!(
        Variant::Best
            .build_at(&[(frames[0].image.as_ref(), gt[0].as_ref())], &[1], 0, 0)
            .is_err()
    );
}
