//! Synthetic sequences written in the benchmark layouts read back with
//! Pursuit's own readers equal the scene's ground truth.

use std::collections::BTreeSet;
use std::path::Path;
use synth::SynthError;

use formats::{self as io, CdnetVideo, FrameSource};
use imaging::{BoxF, Image, ImagingError, Rect, Rgb8};
use synth::{
    DetectionNoise, FrameFormat, Layout, LayoutOptions, Preset, PresetOptions, Scene,
    write_sequence,
};

fn scene(preset: Preset, frames: usize) -> Scene {
    preset
        .scene(&PresetOptions::new().size(48, 32).frames(frames))
        .unwrap()
}

/// Reads every frame of a folder: (numbers, images).
fn read_frames(dir: &Path) -> (Vec<u64>, Vec<Image<Rgb8>>) {
    let mut src = io::open_sequence(dir).unwrap();
    let mut nums = vec![];
    let mut imgs = vec![];
    let mut f = Image::new(1, 1).unwrap();
    while let Some(meta) = src.next_into(&mut f).unwrap() {
        nums.push(meta.number.unwrap());
        imgs.push(f.clone());
    }
    (nums, imgs)
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

fn close(a: BoxF, b: BoxF) -> bool {
    (a.x - b.x).abs() < 1e-4
        && (a.y - b.y).abs() < 1e-4
        && (a.w - b.w).abs() < 1e-4
        && (a.h - b.h).abs() < 1e-4
}

#[test]
fn middlebury_frames_flow_and_occlusions() {
    let s = scene(Preset::Battery2, 6);
    let dir = tempfile::tempdir().unwrap();
    let sum = write_sequence(&s, Layout::Middlebury, dir.path(), &LayoutOptions::new()).unwrap();
    assert_eq!(sum.frames, 6);
    // 6 frames -> frame07 .. frame12, pairs 07..11, so 10 -> 11 is a GT pair.
    let (nums, imgs) = read_frames(&dir.path().join("other-data/synth"));
    assert_eq!(nums, [7, 8, 9, 10, 11, 12]);
    for (t, img) in imgs.iter().enumerate() {
        assert_eq!(img.as_slice(), s.render_frame(t).unwrap().image.as_slice());
    }
    let gt_dir = dir.path().join("other-gt-flow/synth");
    assert_eq!(
        names(&gt_dir),
        [
            "flow07.flo",
            "flow08.flo",
            "flow09.flo",
            "flow10.flo",
            "flow11.flo"
        ]
    );
    let mut any_occluded = false;
    for t in 0..5 {
        let truth = s.flow(t).unwrap();
        let flo = io::read_flo(gt_dir.join(format!("flow{:02}.flo", t + 7))).unwrap();
        assert_eq!(flo.as_slice(), truth.flow.as_slice(), "flow of frame {t}");
        assert!(
            flo.as_slice()
                .iter()
                .all(|&v| !imaging::flow_field::is_unknown(v))
        );
        let occ = io::load_gray(
            dir.path()
                .join(format!("occlusions/synth/frame{:02}.png", t + 7)),
        )
        .unwrap();
        for (&o, &v) in occ.as_slice().iter().zip(truth.valid.as_slice()) {
            assert_eq!(o, if v == 0 { 255 } else { 0 });
        }
        any_occluded |= occ.as_slice().contains(&255);
    }
    assert!(any_occluded, "crossing objects occlude each other");
    assert_eq!(sum.files, 6 + 5 * 2);
}

#[test]
fn middlebury_pair_is_numbered_from_ten() {
    let s = scene(Preset::Translation, 2);
    let dir = tempfile::tempdir().unwrap();
    write_sequence(
        &s,
        Layout::Middlebury,
        dir.path(),
        &LayoutOptions::new().name("Tr"),
    )
    .unwrap();
    assert_eq!(
        names(&dir.path().join("other-data/Tr")),
        ["frame10.png", "frame11.png"]
    );
    assert_eq!(names(&dir.path().join("other-gt-flow/Tr")), ["flow10.flo"]);
    let flo = io::read_flo(dir.path().join("other-gt-flow/Tr/flow10.flo")).unwrap();
    let [u, v] = flo.get(20, 15);
    assert!(
        (u - 0.37).abs() < 1e-4 && (v + 0.21).abs() < 1e-4,
        "{u} {v}"
    );
}

#[test]
fn cdnet_labels_roi_and_temporal_roi() {
    for band in [1, 2] {
        cdnet_case(band);
    }
}

fn cdnet_case(band: usize) {
    let s = scene(Preset::Background, 6);
    let dir = tempfile::tempdir().unwrap();
    let roi = Rect::new(3, 2, 40, 27);
    let opts = LayoutOptions::new()
        .name("bg")
        .warmup(2)
        .roi(roi)
        .unknown_band(band)
        .format(FrameFormat::Png);
    let sum = write_sequence(&s, Layout::Cdnet, dir.path(), &opts).unwrap();
    let root = dir.path().join("synthetic/bg");
    assert_eq!(sum.roots, [(Layout::Cdnet, root.clone())]);
    let video = CdnetVideo::open(&root).unwrap();
    assert_eq!((video.temporal_roi.first, video.temporal_roi.last), (3, 6));
    let roi_img = video.roi.as_ref().unwrap();
    assert_eq!(roi_img.dims(), (48, 32));
    let inside = |x: usize, y: usize| {
        x >= roi.x && x < roi.x + roi.width && y >= roi.y && y < roi.y + roi.height
    };
    for y in 0..32 {
        for x in 0..48 {
            assert_eq!(roi_img.get(x, y), if inside(x, y) { 255 } else { 0 });
        }
    }
    assert!(io::read_cdnet_roi(root.join("ROI.jpg")).unwrap().dims() == (48, 32));
    let (nums, imgs) = read_frames(&video.input_dir());
    assert_eq!(nums, [1, 2, 3, 4, 5, 6]);
    let mut seen = BTreeSet::new();
    for (t, img) in imgs.iter().enumerate() {
        let f = s.render_frame(t).unwrap();
        assert_eq!(img.as_slice(), f.image.as_slice());
        let gt = video.read_gt(t as u64 + 1).unwrap();
        assert_eq!(gt.dims(), (48, 32));
        if t < 2 {
            assert!(gt.as_slice().iter().all(|&v| v == 85), "warm-up frame {t}");
            continue;
        }
        let shadow = f
            .shadow
            .as_ref()
            .expect("the background preset casts shadows");
        for y in 0..32 {
            for x in 0..48 {
                let v = gt.get(x, y);
                seen.insert(v);
                let obj = f.ids.get(x, y) > 0;
                // Every object of this preset moves.
                let near = (y.saturating_sub(band)..=(y + band).min(31)).any(|yy| {
                    (x.saturating_sub(band)..=(x + band).min(47)).any(|xx| f.ids.get(xx, yy) > 0)
                });
                let want = if !inside(x, y) {
                    85
                } else if obj {
                    255
                } else if near {
                    170
                } else if shadow.get(x, y) > 0 {
                    50
                } else {
                    0
                };
                assert_eq!(v, want, "frame {t} pixel ({x}, {y})");
            }
        }
    }
    assert!(seen.is_subset(&BTreeSet::from([0, 50, 85, 170, 255])));
    // At 48x32 a 2-pixel band covers the thin shadows entirely.
    let expected: &[u8] = if band == 1 {
        &[0, 50, 85, 170, 255]
    } else {
        &[0, 85, 170, 255]
    };
    assert!(expected.iter().all(|v| seen.contains(v)), "{seen:?}");
}

#[test]
fn cdnet_static_occluder_is_background() {
    let s = scene(Preset::Battery1c, 6);
    let dir = tempfile::tempdir().unwrap();
    let opts = LayoutOptions::new().warmup(0).unknown_band(0);
    write_sequence(&s, Layout::Cdnet, dir.path(), &opts).unwrap();
    let video = CdnetVideo::open(dir.path().join("synthetic/synth")).unwrap();
    assert_eq!((video.temporal_roi.first, video.temporal_roi.last), (1, 6));
    for t in 0..6 {
        let f = s.render_frame(t).unwrap();
        let gt = video.read_gt(t as u64 + 1).unwrap();
        for (&g, &id) in gt.as_slice().iter().zip(f.ids.as_slice()) {
            // id 1 is the moving box, id 2 the static pillar.
            assert_eq!(g, if id == 1 { 255 } else { 0 });
        }
    }
}

#[test]
fn otb_boxes_are_the_target_truth() {
    let s = scene(Preset::Battery1c, 12);
    let dir = tempfile::tempdir().unwrap();
    write_sequence(
        &s,
        Layout::Otb,
        dir.path(),
        &LayoutOptions::new().name("Box"),
    )
    .unwrap();
    let root = dir.path().join("Box");
    let (nums, imgs) = read_frames(&root.join("img"));
    assert_eq!(nums, (1..=12).collect::<Vec<u64>>());
    assert!(imgs.iter().all(|i| i.dims() == (48, 32)));
    assert_eq!(names(&root.join("img"))[0], "0001.jpg");
    let boxes = io::read_otb(root.join("groundtruth_rect.txt")).unwrap();
    let lines: Vec<String> = std::fs::read_to_string(root.join("groundtruth_rect.txt"))
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    assert_eq!(boxes.len(), 12);
    let mut kinds = BTreeSet::new();
    for t in 0..12 {
        let truth = &s.render_frame(t).unwrap().objects[0];
        let b = truth.bbox_full;
        let (x0, y0, x1, y1) = (
            b.x.max(0.0),
            b.y.max(0.0),
            (b.x + b.w).min(48.0),
            (b.y + b.h).min(32.0),
        );
        let want = if let Some(v) = truth.bbox_visible {
            kinds.insert("visible");
            v
        } else if x1 > x0 && y1 > y0 {
            kinds.insert("hidden");
            BoxF::new(x0, y0, x1 - x0, y1 - y0)
        } else {
            kinds.insert("absent");
            assert_eq!(lines[t], "0,0,0,0");
            BoxF::new(-1.0, -1.0, 0.0, 0.0)
        };
        assert!(
            close(boxes[t], want),
            "frame {t}: {:?} vs {want:?}",
            boxes[t]
        );
        if truth.bbox_visible.is_some() {
            // Visible boxes are whole pixels: exact after the 1-based round trip.
            assert_eq!(boxes[t], want);
        }
    }
    assert_eq!(kinds.len(), 3, "{kinds:?}");
}

#[test]
fn otb_target_must_exist() {
    let s = scene(Preset::Battery1a, 3);
    let dir = tempfile::tempdir().unwrap();
    let e = write_sequence(&s, Layout::Otb, dir.path(), &LayoutOptions::new().target(2));
    assert!(
        matches!(e, Err(SynthError::InvalidParameter { .. })),
        "{e:?}"
    );
}

#[test]
fn mot_gt_detections_and_seqinfo() {
    let s = scene(Preset::Battery1c, 6);
    let dir = tempfile::tempdir().unwrap();
    let opts = LayoutOptions::new()
        .name("MOT-synth")
        .detections(Some(DetectionNoise::ideal()));
    write_sequence(&s, Layout::Mot, dir.path(), &opts).unwrap();
    let root = dir.path().join("MOT-synth");
    let ini = std::fs::read_to_string(root.join("seqinfo.ini")).unwrap();
    assert_eq!(
        ini,
        "[Sequence]\nname=MOT-synth\nimDir=img1\nframeRate=30\nseqLength=6\n\
         imWidth=48\nimHeight=32\nimExt=.jpg\n"
    );
    let (nums, _) = read_frames(&root.join("img1"));
    assert_eq!(nums, [1, 2, 3, 4, 5, 6]);
    assert_eq!(names(&root.join("img1"))[0], "000001.jpg");
    let gt = io::read_mot(root.join("gt/gt.txt")).unwrap();
    let det = io::read_mot(root.join("det/det.txt")).unwrap();
    let mut want = vec![];
    let mut want_det = vec![];
    for t in 0..6 {
        for o in s.render_frame(t).unwrap().objects {
            if o.in_view_area > 0.0 {
                let pillar = o.id == 2;
                want.push((o.id as i64, t as u32 + 1, o.bbox_full, pillar, o.visibility));
                if !pillar && o.pixels > 0 {
                    want_det.push((t as u32 + 1, o.bbox_full));
                }
            }
        }
    }
    want.sort_by_key(|w| (w.0, w.1));
    assert_eq!(gt.len(), want.len());
    for (r, (id, frame, b, pillar, vis)) in gt.iter().zip(&want) {
        assert_eq!((r.id, r.frame), (*id, *frame));
        assert!(close(r.bbox, *b), "{r:?} vs {b:?}");
        assert_eq!(r.conf, if *pillar { 0.0 } else { 1.0 });
        assert_eq!(r.class, Some(if *pillar { 9 } else { 1 }));
        assert!((r.visibility.unwrap() - vis).abs() < 1e-6);
    }
    assert!(gt.iter().any(|r| r.id == 2) && gt.iter().any(|r| r.id == 1));
    assert_eq!(det.len(), want_det.len());
    for (r, (frame, b)) in det.iter().zip(&want_det) {
        assert_eq!((r.frame, r.id), (*frame, -1));
        assert!(close(r.bbox, *b));
    }
}

#[test]
fn mot_noisy_detections_are_seeded() {
    let s = scene(Preset::Battery2, 8);
    let write = |seed: u64| {
        let dir = tempfile::tempdir().unwrap();
        let opts = LayoutOptions::new().detections(Some(DetectionNoise::new(0.1, 0.3, seed)));
        write_sequence(&s, Layout::Mot, dir.path(), &opts).unwrap();
        let gt = io::read_mot(dir.path().join("synth/gt/gt.txt")).unwrap();
        (
            gt,
            std::fs::read_to_string(dir.path().join("synth/det/det.txt")).unwrap(),
        )
    };
    let (gt, a) = write(7);
    let (_, b) = write(7);
    let (_, c) = write(8);
    assert_eq!(a, b);
    assert_ne!(a, c);
    let det = io::parse_mot(&a, Path::new("det.txt")).unwrap();
    assert!(det.len() < gt.len(), "dropouts remove detections");
    assert!(det.iter().all(|d| d.bbox.w >= 1.0 && d.bbox.h >= 1.0));
    let frames: Vec<u32> = det.iter().map(|d| d.frame).collect();
    assert!(frames.windows(2).all(|w| w[0] <= w[1]), "sorted by frame");
}

#[test]
fn masks_palette_and_ids_equal_the_id_mask() {
    let s = scene(Preset::Battery2, 6);
    let dir = tempfile::tempdir().unwrap();
    write_sequence(&s, Layout::Masks, dir.path(), &LayoutOptions::new()).unwrap();
    let root = dir.path().join("synth");
    let (nums, imgs) = read_frames(&root.join("JPEGImages"));
    assert_eq!(nums, [0, 1, 2, 3, 4, 5]);
    assert!(imgs.iter().all(|i| i.dims() == (48, 32)));
    for t in 0..6 {
        let f = s.render_frame(t).unwrap();
        let want: Vec<u16> = f.ids.as_slice().iter().map(|&v| v as u16).collect();
        for sub in ["Annotations", "ids"] {
            let ids = io::read_object_ids(root.join(format!("{sub}/{t:05}.png"))).unwrap();
            assert_eq!(ids.as_slice(), &want[..], "{sub} frame {t}");
        }
    }
    // The palette PNG shows the DAVIS colours.
    let rgb = io::load_rgb(root.join("Annotations/00000.png")).unwrap();
    let f = s.render_frame(0).unwrap();
    let pal = io::davis_palette();
    for (c, &id) in rgb.as_slice().iter().zip(f.ids.as_slice()) {
        assert_eq!(&c[..], &pal[3 * id as usize..3 * id as usize + 3]);
    }
}

#[test]
fn all_layouts_in_subfolders_and_jpeg_is_close() {
    let s = scene(Preset::Battery1a, 4);
    let dir = tempfile::tempdir().unwrap();
    let sum = write_sequence(&s, Layout::All, dir.path(), &LayoutOptions::new()).unwrap();
    assert!(sum.skipped.is_empty());
    let layouts: Vec<Layout> = sum.roots.iter().map(|r| r.0).collect();
    assert_eq!(layouts, Layout::SINGLE);
    for sub in [
        "middlebury/other-data/synth",
        "cdnet/synthetic/synth/input",
        "otb/synth/img",
    ] {
        assert_eq!(read_frames(&dir.path().join(sub)).0.len(), 4, "{sub}");
    }
    for sub in ["mot/synth/img1", "masks/synth/JPEGImages"] {
        assert_eq!(read_frames(&dir.path().join(sub)).0.len(), 4, "{sub}");
    }
    // JPEG at quality 95 stays close to the rendered frame.
    let f = s.render_frame(0).unwrap();
    let jpg = io::load_rgb(dir.path().join("otb/synth/img/0001.jpg")).unwrap();
    let err: f64 = jpg
        .as_slice()
        .iter()
        .zip(f.image.as_slice())
        .flat_map(|(a, b)| a.iter().zip(b).map(|(&a, &b)| (a as f64 - b as f64).abs()))
        .sum::<f64>()
        / (48.0 * 32.0 * 3.0);
    assert!(err < 6.0, "mean abs JPEG error {err}");
}

#[test]
fn all_skips_otb_without_objects() {
    let s = scene(Preset::Translation, 3);
    let dir = tempfile::tempdir().unwrap();
    let sum = write_sequence(&s, Layout::All, dir.path(), &LayoutOptions::new()).unwrap();
    assert_eq!(sum.skipped.len(), 1);
    assert_eq!(sum.skipped[0].0, Layout::Otb);
    assert!(!dir.path().join("otb").exists());
    assert!(
        io::read_mot(dir.path().join("mot/synth/gt/gt.txt"))
            .unwrap()
            .is_empty()
    );
}

#[test]
fn bad_options_are_rejected_before_writing() {
    let s = scene(Preset::Battery1a, 4);
    let dir = tempfile::tempdir().unwrap();
    // Each option with the parameter it must be rejected for.
    let bad = [
        (LayoutOptions::new().name("a/b"), "name"),
        (LayoutOptions::new().name(".."), "name"),
        (LayoutOptions::new().warmup(4), "warmup"),
        (LayoutOptions::new().jpeg_quality(0), "jpeg_quality"),
        (
            LayoutOptions::new().detections(Some(DetectionNoise::new(0.1, 1.5, 0))),
            "detections",
        ),
    ];
    for (opts, which) in bad {
        let r = write_sequence(&s, Layout::All, dir.path(), &opts);
        assert!(
            matches!(&r, Err(SynthError::InvalidParameter { name, .. }) if *name == which),
            "{opts:?}: {r:?}"
        );
    }
    // A ROI reaching past the 48-pixel-wide frame.
    let opts = LayoutOptions::new().roi(Rect::new(40, 0, 10, 10));
    let r = write_sequence(&s, Layout::All, dir.path(), &opts);
    assert!(
        matches!(
            r,
            Err(SynthError::Imaging(ImagingError::RoiOutOfBounds {
                x: 40,
                image_width: 48,
                ..
            }))
        ),
        "{r:?}"
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn layout_names_round_trip() {
    for l in Layout::SINGLE.into_iter().chain([Layout::All]) {
        assert_eq!(l.name().parse::<Layout>().unwrap(), l);
    }
    let e = "kitti".parse::<Layout>().unwrap_err().to_string();
    assert!(e.contains("middlebury") && e.contains("kitti"), "{e}");
}

#[test]
fn jpeg_and_bmp_writers() {
    let img = Image::from_fn(9, 5, |x, y| [(x * 20) as u8, (y * 40) as u8, 128]).unwrap();
    for q in [0, 101] {
        assert!(matches!(
            io::encode_jpeg_rgb(img.as_ref(), q),
            Err(formats::FormatsError::InvalidParameter { .. })
        ));
    }
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("a.jpg");
    io::save_jpeg_rgb(&p, img.as_ref(), 100).unwrap();
    assert_eq!(
        &std::fs::read(&p).unwrap()[..2],
        &[0xFF, 0xD8],
        "JPEG SOI marker"
    );
    assert_eq!(io::load_rgb(&p).unwrap().dims(), (9, 5));
    let gray = Image::from_fn(7, 3, |x, y| (x * 30 + y) as u8).unwrap();
    let b = dir.path().join("roi.bmp");
    io::save_bmp_gray(&b, gray.as_ref()).unwrap();
    assert_eq!(&std::fs::read(&b).unwrap()[..2], b"BM");
    assert_eq!(io::load_gray(&b).unwrap().as_slice(), gray.as_slice());
}
