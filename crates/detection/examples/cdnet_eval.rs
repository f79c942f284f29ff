//! Runs detectors on a CDnet video folder and prints the CDnet measures.
//!
//! ```text
//! cargo run --release -p detection --example cdnet_eval -- \
//!     /work/shared/datasets/cdnet/baseline/highway [method ...] \
//!     [--raw /tmp/cdnet_highway.rgb] [--ref /tmp/cdnet_highway_mog2.u8] [--threads N]
//! ```
//! Methods: diff2 diff3 cumulative edges ravg median mog mog2 horprasert sample
//! (default: all). `--raw` reads frames decoded by `scripts/cv2_cdnet.py`
//! (identical pixels to OpenCV's decoder); `--ref` compares the MOG2 masks
//! with OpenCV's, pixel by pixel.

use detection::metrics::{Confusion, parse_temporal_roi};
use detection::*;
use imaging::{Image, Rgb8};
use std::path::Path;
use std::time::Instant;

fn make(name: &str) -> Box<dyn Detector> {
    match name {
        "diff2" => Box::new(FrameDifference::new(Default::default()).unwrap()),
        "diff3" => Box::new(
            FrameDifference::new(differencing::FrameDifferenceParams::new(25, true)).unwrap(),
        ),
        "cumulative" => Box::new(CumulativeDifference::new(Default::default()).unwrap()),
        "edges" => Box::new(MovingEdges::new(Default::default()).unwrap()),
        "ravg" => Box::new(RunningAverage::new(Default::default()).unwrap()),
        "median" => Box::new(MedianBackground::new(Default::default()).unwrap()),
        "mog" => Box::new(Mog::new(Default::default()).unwrap()),
        "mog2" => Box::new(Mog2::new(Default::default()).unwrap()),
        "horprasert" => Box::new(Horprasert::new(Default::default()).unwrap()),
        "sample" => Box::new(SampleConsensus::new(Default::default()).unwrap()),
        other => panic!("unknown method {other}"),
    }
}

fn gray(path: &Path) -> Image<u8> {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_luma8();
    Image::from_vec(img.width() as usize, img.height() as usize, img.into_raw()).unwrap()
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut opt = |flag: &str| -> Option<String> {
        let i = args.iter().position(|a| a == flag)?;
        let v = args.remove(i + 1);
        args.remove(i);
        Some(v)
    };
    let raw = opt("--raw");
    let reference = opt("--ref");
    let dump = opt("--dump");
    let threads: Option<usize> = opt("--threads").map(|t| t.parse().unwrap());
    let dir = Path::new(&args[0]).to_path_buf();
    let mut methods: Vec<String> = args[1..].to_vec();
    if methods.is_empty() {
        methods = [
            "diff2",
            "diff3",
            "cumulative",
            "edges",
            "ravg",
            "median",
            "mog",
            "mog2",
            "horprasert",
            "sample",
        ]
        .map(String::from)
        .to_vec();
    }
    let mut inputs: Vec<_> = std::fs::read_dir(dir.join("input"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    inputs.sort();
    let index0: usize = inputs[0].file_stem().unwrap().to_str().unwrap()[2..]
        .parse()
        .unwrap();
    let (first, last) =
        parse_temporal_roi(&std::fs::read_to_string(dir.join("temporalROI.txt")).unwrap()).unwrap();
    let gt0 = gray(&dir.join(format!("groundtruth/gt{index0:06}.png")));
    let (w, h) = gt0.dims();
    let roi_full = gray(&dir.join("ROI.bmp"));
    let roi = roi_full
        .view(imaging::Rect::new(0, 0, w, h))
        .unwrap()
        .to_image();
    let frames: Vec<Image<Rgb8>> = match &raw {
        Some(p) => {
            let bytes = std::fs::read(p).unwrap();
            bytes
                .chunks_exact(w * h * 3)
                .map(|c| {
                    Image::from_vec(
                        w,
                        h,
                        c.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect(),
                    )
                    .unwrap()
                })
                .collect()
        }
        None => inputs
            .iter()
            .map(|p| {
                let img = image::open(p).unwrap().to_rgb8();
                Image::from_vec(w, h, img.pixels().map(|p| p.0).collect()).unwrap()
            })
            .collect(),
    };
    let gts: Vec<Image<u8>> = (0..frames.len())
        .map(|i| gray(&dir.join(format!("groundtruth/gt{:06}.png", index0 + i))))
        .collect();
    let refs: Option<Vec<u8>> = reference.map(|p| std::fs::read(p).unwrap());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .unwrap();
    println!(
        "{}: {} frames {w}x{h}, evaluating {first}..{last}",
        dir.display(),
        frames.len()
    );
    for m in &methods {
        let mut det = make(m);
        let mut masks = vec![Image::<u8>::new(w, h).unwrap(); frames.len()];
        let t = Instant::now();
        pool.install(|| {
            for (f, mask) in frames.iter().zip(masks.iter_mut()) {
                det.apply(f.into(), mask.as_mut()).unwrap();
            }
        });
        let fps = frames.len() as f64 / t.elapsed().as_secs_f64();
        if let Some(d) = &dump {
            for (i, mask) in masks.iter().enumerate().step_by(25) {
                let out = image::GrayImage::from_raw(w as u32, h as u32, mask.as_slice().to_vec())
                    .unwrap();
                out.save(format!("{d}/{m}_{:06}.png", index0 + i)).unwrap();
            }
        }
        let mut c = Confusion::default();
        for (i, (mask, gt)) in masks.iter().zip(&gts).enumerate() {
            if (first..=last).contains(&(index0 + i)) {
                c.add_frame(mask.as_ref(), gt.as_ref(), roi.as_ref())
                    .unwrap();
            }
        }
        print!(
            "  {m:<11} F {:.4}  P {:.3}  R {:.3}  PWC {:.2}  {fps:.0} fps",
            c.f_measure(),
            c.precision(),
            c.recall(),
            c.pwc()
        );
        if let (Some(r), "mog2") = (&refs, m.as_str()) {
            let ours: Vec<u8> = masks
                .iter()
                .flat_map(|m| m.as_slice().iter().copied())
                .collect();
            let same = ours.iter().zip(r).filter(|(a, b)| a == b).count();
            print!(
                "  agreement with cv2 {:.5}",
                same as f64 / ours.len() as f64
            );
        }
        println!();
    }
}
