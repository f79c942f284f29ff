//! Frames per second of the framework at 854x480 with three objects
//! (synthetic battery-2 at DAVIS 480p size), one thread and all threads,
//! with the time split per module. `best-farneback` is the best variant
//! with the Farneback flow it used before DIS (issue 12), run in the same
//! session so the ratio is measured on the same load.
//!
//! `cargo bench -p recognize-track --bench speed` (add `-- FRAMES` to
//! change the 30 measured frames).

use flow::dense::{DenseFlow, Farneback, FarnebackParams};
use imaging::Image;
use recognize_track::Variant;
use std::time::Instant;

fn main() {
    let frames: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(30);
    let scene = synth::Preset::Battery2
        .scene(
            &synth::PresetOptions::new()
                .size(854, 480)
                .frames(frames + 1)
                .seed(1),
        )
        .expect("scene");
    let rendered: Vec<synth::Frame> = (0..=frames)
        .map(|t| scene.render_frame(t).expect("frame"))
        .collect();
    let m0: Image<u16> = rendered[0].ids.map(u16::from);
    let ids: Vec<u16> = vec![1, 2, 3];
    let threads = rayon::current_num_threads();
    println!(
        "| variant | threads | fps | static ms | dynamic ms | flow ms | decision ms | presence ms |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (name, v, farneback) in [
        ("thesis", Variant::Thesis, false),
        ("best", Variant::Best, false),
        ("best-farneback", Variant::Best, true),
    ] {
        for n in [1, threads] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .expect("pool");
            pool.install(|| {
                let mut rt = v
                    .build(&[(rendered[0].image.as_ref(), m0.as_ref())], &ids, 0)
                    .expect("train");
                if farneback {
                    let f: Box<dyn DenseFlow + Send> =
                        Box::new(Farneback::new(FarnebackParams::default()).expect("farneback"));
                    rt = rt.with_flow(f);
                }
                rt.init(rendered[0].image.as_ref(), m0.as_ref())
                    .expect("init");
                let t = Instant::now();
                for f in &rendered[1..] {
                    rt.step(f.image.as_ref()).expect("step");
                }
                let secs = t.elapsed().as_secs_f64();
                let tm = rt.times();
                let ms = |d: std::time::Duration| 1e3 * d.as_secs_f64() / tm.frames as f64;
                println!(
                    "| {} | {n} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
                    name,
                    frames as f64 / secs,
                    ms(tm.static_recognition),
                    ms(tm.dynamic_recognition),
                    ms(tm.flow),
                    ms(tm.decision),
                    ms(tm.presence)
                );
            });
        }
    }
}
