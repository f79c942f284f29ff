//! Frames per second of the framework at 854x480 with three objects
//! (synthetic battery-2 at DAVIS 480p size), one thread and all threads,
//! with the time split per module. `best` runs at its own work
//! resolution (427x240 here, `recognize_track::work`, the size its VOS
//! scores are measured at); `best, full size` is the same variant at
//! 854x480, run in the same session so the ratio is measured on the same
//! load.
//!
//! `cargo bench -p recognize-track --bench speed` (add `-- FRAMES` to
//! change the 30 measured frames).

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
        "| variant | threads | work size | fps | static ms | dynamic ms | flow ms | decision ms | presence ms | resample ms |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (name, v, factor) in [
        ("thesis", Variant::Thesis, None),
        ("best", Variant::Best, None),
        ("best, full size", Variant::Best, Some(1)),
    ] {
        for n in [1, threads] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .expect("pool");
            pool.install(|| {
                let train = [(rendered[0].image.as_ref(), m0.as_ref())];
                let mut rt = match factor {
                    Some(f) => v.build_at(&train, &ids, 0, f),
                    None => v.build(&train, &ids, 0),
                }
                .expect("train");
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
                    "| {} | {n} | {}x{} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
                    name,
                    854 / rt.work_factor(),
                    480 / rt.work_factor(),
                    frames as f64 / secs,
                    ms(tm.static_recognition),
                    ms(tm.dynamic_recognition),
                    ms(tm.flow),
                    ms(tm.decision),
                    ms(tm.presence),
                    ms(tm.resample)
                );
            });
        }
    }
}
