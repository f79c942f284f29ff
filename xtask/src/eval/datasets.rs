//! Reads every benchmark file with Pursuit's own readers: frames, flow
//! ground truth (.flo, KITTI PNG), CDnet ground truth and ROIs, OTB boxes,
//! MOTChallenge text, DAVIS masks. A reader that breaks on real data fails
//! here, before any method is scored.

use super::Row;
use anyhow::{Context, Result};
use formats::{self as io, FrameSource};
use imaging::{Image, Rgb8};
use std::path::Path;

fn count_frames(src: &mut dyn FrameSource) -> Result<(usize, (usize, usize))> {
    let mut frame = Image::<Rgb8>::new(1, 1)?;
    let mut n = 0;
    while src.next_into(&mut frame)?.is_some() {
        n += 1;
    }
    Ok((n, frame.dims()))
}

fn known_fraction(f: &imaging::FlowField) -> f64 {
    let known = f
        .as_slice()
        .iter()
        .filter(|v| !imaging::flow_field::is_unknown(**v))
        .count();
    known as f64 / f.as_slice().len() as f64
}

/// Runs the reading checks.
pub fn run(data: &Path) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    let cap = "datasets";
    for seq in ["RubberWhale", "Dimetrodon", "Grove2", "Urban2", "Venus"] {
        let dir = data.join("middlebury/other-data").join(seq);
        let mut src = io::open_sequence(&dir).with_context(|| format!("{seq} frames"))?;
        let (n, (w, h)) = count_frames(src.as_mut())?;
        let gt = io::flo::read_flo(
            data.join("middlebury/other-gt-flow")
                .join(seq)
                .join("flow10.flo"),
        )?;
        anyhow::ensure!(
            gt.dims() == (w, h),
            "{seq}: flow {:?} vs frames {:?}",
            gt.dims(),
            (w, h)
        );
        rows.push(Row::new(
            cap,
            format!("middlebury/{seq}"),
            &[("frames", n as f64), ("gt_known", known_fraction(&gt))],
        ));
    }
    {
        let gt = io::flo::read_flo(data.join("sintel/training/flow/alley_1/frame_0002.flo"))?;
        let mut src = io::open_sequence(data.join("sintel/training/clean/alley_1"))?;
        let (n, dims) = count_frames(src.as_mut())?;
        anyhow::ensure!(gt.dims() == dims, "sintel: flow size differs from frames");
        rows.push(Row::new(
            cap,
            "sintel/alley_1",
            &[("frames", n as f64), ("gt_known", known_fraction(&gt))],
        ));
    }
    {
        let gt = io::flo::read_kitti_flow(data.join("kitti2012/training/flow_noc/000045_10.png"))?;
        let mut src = io::open_sequence(data.join("kitti2012/training/image_0"))?;
        let (n, dims) = count_frames(src.as_mut())?;
        anyhow::ensure!(gt.dims() == dims, "kitti: flow size differs from frames");
        rows.push(Row::new(
            cap,
            "kitti2012/000045",
            &[("frames", n as f64), ("gt_known", known_fraction(&gt))],
        ));
    }
    for seq in ["baseline/highway", "cameraJitter/traffic"] {
        let video = io::CdnetVideo::open(data.join("cdnet").join(seq))?;
        let mut src = io::open_sequence(video.input_dir())?;
        let mut frame = Image::<Rgb8>::new(1, 1)?;
        let (mut n, mut evaluated, mut motion) = (0usize, 0usize, 0usize);
        while let Some(meta) = src.next_into(&mut frame)? {
            n += 1;
            let number = meta.number_or_index();
            if video.temporal_roi.contains(number) {
                evaluated += 1;
                let gt = video.read_gt(number)?;
                motion += gt.as_slice().iter().filter(|&&v| v == 255).count();
            }
        }
        rows.push(Row::new(
            cap,
            format!("cdnet/{seq}"),
            &[
                ("frames", n as f64),
                ("evaluated", evaluated as f64),
                ("gt_motion_px", motion as f64),
            ],
        ));
    }
    for seq in ["Crossing", "Couple", "Football1", "DragonBaby"] {
        let dir = data.join("otb").join(seq);
        let boxes = io::read_otb(dir.join("groundtruth_rect.txt"))?;
        let mut src = io::open_sequence(dir.join("img"))?;
        let (n, _) = count_frames(src.as_mut())?;
        rows.push(Row::new(
            cap,
            format!("otb/{seq}"),
            &[("frames", n as f64), ("gt_boxes", boxes.len() as f64)],
        ));
    }
    {
        let dir = data.join("motchallenge/MOT17/train/MOT17-04-FRCNN");
        let gt = io::read_mot(dir.join("gt/gt.txt"))?;
        let det = io::read_mot(dir.join("det/det.txt"))?;
        let mut src = io::open_sequence(dir.join("img1"))?;
        let (n, _) = count_frames(src.as_mut())?;
        rows.push(Row::new(
            cap,
            "mot17/MOT17-04-FRCNN",
            &[
                ("frames", n as f64),
                ("gt_rows", gt.len() as f64),
                ("det_rows", det.len() as f64),
            ],
        ));
    }
    for seq in ["blackswan", "car-shadow", "libby"] {
        let ann = data.join("vos").join(seq).join("Annotations/480p");
        let mut masks: Vec<_> = std::fs::read_dir(&ann)?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .collect();
        masks.sort();
        let mut values = std::collections::BTreeSet::new();
        for m in &masks {
            let ids = io::read_object_ids(m)?;
            values.extend(ids.as_slice().iter().copied().filter(|&v| v != 0));
        }
        let objects = values.len();
        let mut src = io::open_sequence(data.join("vos").join(seq).join("JPEGImages/480p"))?;
        let (n, _) = count_frames(src.as_mut())?;
        rows.push(Row::new(
            cap,
            format!("vos/{seq}"),
            &[
                ("frames", n as f64),
                ("masks", masks.len() as f64),
                ("objects", objects as f64),
            ],
        ));
    }
    Ok(rows)
}
