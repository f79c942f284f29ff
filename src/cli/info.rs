//! `pursuit info`: what a frame sequence holds, read the way every other
//! subcommand reads it (streamed, one frame at a time).

use super::progress;
use anyhow::Result;
use clap::Args;
use formats::{FrameSource, open_sequence};
use imaging::{Image, Rgb8};
use std::path::PathBuf;

/// Options of `pursuit info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// A folder of images, a printf pattern such as `img/%04d.jpg`, a `.y4m`
    /// file, or any video ffmpeg can read.
    #[arg(long)]
    input: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(a: InfoArgs) -> Result<()> {
    let mut src = open_sequence(&a.input)?;
    let (w, h) = src.dims();
    let bar = progress::bar(src.len_hint().map(|n| n as u64), "info");
    let mut frame = Image::<Rgb8>::new(w, h)?;
    let (mut n, mut first, mut last) = (0usize, None, None);
    let mut sum = [0f64; 3];
    while let Some(meta) = src.next_into(&mut frame)? {
        n += 1;
        let num = meta.number_or_index();
        first.get_or_insert(num);
        last = Some(num);
        for p in frame.as_slice() {
            for c in 0..3 {
                sum[c] += p[c] as f64;
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    let px = (n * w * h).max(1) as f64;
    let mean = sum.map(|s| s / px);
    if a.json {
        println!(
            "{}",
            serde_json::json!({"input": a.input, "frames": n, "width": w, "height": h, "first": first, "last": last, "mean_rgb": mean})
        );
    } else {
        println!(
            "{}: {n} frames of {w}x{h}, numbered {}..{}, mean RGB ({:.1}, {:.1}, {:.1})",
            a.input.display(),
            first.unwrap_or(0),
            last.unwrap_or(0),
            mean[0],
            mean[1],
            mean[2]
        );
    }
    Ok(())
}
