//! Per-call timings of the correlation trackers' `init` and `update` on a
//! synthetic 360x240 sequence with an OTB-sized box (a 25x62 textured
//! object translating 1 px a frame):
//! `cargo run --release -p appearance --example cf_speed [TRACKER ...]`.

use appearance::{Tracker, registry};
use imaging::{BoxF, Image, Rgb8};
use std::time::Instant;

fn frame(t: usize) -> Image<Rgb8> {
    let (ox, oy) = (150 + t, 90 + t / 2);
    Image::from_fn(360, 240, |x, y| {
        let inside = x >= ox && x < ox + 25 && y >= oy && y < oy + 62;
        let v = if inside {
            (((x - ox) * 37 + (y - oy) * 91) % 200 + 40) as u8
        } else {
            ((x * 13 + y * 7 + (x * y) % 17) % 120) as u8
        };
        [v, v / 2 + 20, 255 - v]
    })
    .expect("frame")
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let names: Vec<String> = std::env::args().skip(1).collect();
    let names = if names.is_empty() {
        vec!["mosse".to_string(), "kcf".to_string()]
    } else {
        names
    };
    plan_time();
    let frames: Vec<Image<Rgb8>> = (0..100).map(frame).collect();
    if std::env::var_os("INIT_ONLY").is_some() {
        let mut t = registry::by_name(&names[0], &[])?;
        for _ in 0..2000 {
            t.init(frames[0].as_ref(), BoxF::new(150.0, 90.0, 25.0, 62.0))?;
        }
        return Ok(());
    }
    for name in &names {
        let mut t = registry::by_name(name, &[])?;
        let reps = 20;
        let (mut ti, mut tu) = (0.0f64, 0.0f64);
        for _ in 0..reps {
            let s = Instant::now();
            t.init(frames[0].as_ref(), BoxF::new(150.0, 90.0, 25.0, 62.0))?;
            ti += s.elapsed().as_secs_f64();
            let s = Instant::now();
            for f in &frames[1..] {
                t.update(f.as_ref())?;
            }
            tu += s.elapsed().as_secs_f64();
        }
        let nu = (reps * (frames.len() - 1)) as f64;
        println!(
            "{name}: init {:.1} us, update {:.1} us ({:.0} updates/s)",
            ti / reps as f64 * 1e6,
            tu / nu * 1e6,
            nu / tu
        );
    }
    Ok(())
}

#[allow(dead_code)]
fn plan_time() {
    let s = Instant::now();
    for _ in 0..20 {
        let _ = appearance::fft::RealFft2::new(50, 125);
    }
    println!(
        "RealFft2::new(50, 125): {:.1} us",
        s.elapsed().as_secs_f64() / 20.0 * 1e6
    );
}
