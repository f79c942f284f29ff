//! Times rendering and ground-truth flow of every synthetic preset at its
//! default size, and optionally writes the middle frame of each as PPM for a
//! visual check.
//!
//! `cargo run --release -p imaging --example time_synth [out_dir]`
//!
//! Prints wall time per frame in a one-thread rayon pool and in the global
//! pool, and (Linux) the process CPU time per frame of the one-thread run,
//! which is less disturbed by other processes on a shared machine.
use imaging::synth::{FlowTruth, Frame, PresetOptions, presets};
use std::time::Instant;

/// Process CPU time (user + system) in milliseconds, from /proc/self/stat.
fn cpu_ms() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &s[s.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks * 10.0) // USER_HZ = 100 on Linux
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1);
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    for p in presets() {
        let scene = p.preset.scene(&PresetOptions::new())?;
        let mut frame = scene.new_frame();
        let mut gt = FlowTruth::new(scene.width(), scene.height())?;
        let n = scene.frames() - 1;
        let time = |frame: &mut Frame, gt: &mut FlowTruth| -> imaging::Result<[f64; 4]> {
            let (t0, c0) = (Instant::now(), cpu_ms().unwrap_or(0.0));
            for t in 0..n {
                scene.render_frame_into(t, frame)?;
            }
            let (t1, c1) = (Instant::now(), cpu_ms().unwrap_or(0.0));
            for t in 0..n {
                scene.flow_into(t, gt.flow.as_mut(), gt.valid.as_mut())?;
            }
            let (t2, c2) = (Instant::now(), cpu_ms().unwrap_or(0.0));
            let per = |d: std::time::Duration| d.as_secs_f64() * 1e3 / n as f64;
            Ok([
                per(t1 - t0),
                per(t2 - t1),
                (c1 - c0) / n as f64,
                (c2 - c1) / n as f64,
            ])
        };
        let [r1, f1, rc, fc] = one.install(|| time(&mut frame, &mut gt))?;
        let [r, f, _, _] = time(&mut frame, &mut gt)?;
        println!(
            "{:12} render {r1:6.2} ms (1 thread, cpu {rc:5.2}) {r:6.2} ms (pool) | flow {f1:5.2} ms (cpu {fc:5.2}) {f:5.2} ms",
            p.name
        );
        if let Some(dir) = &out {
            scene.render_frame_into(scene.frames() / 2, &mut frame)?;
            let mut bytes = format!("P6\n{} {}\n255\n", scene.width(), scene.height()).into_bytes();
            bytes.extend_from_slice(imaging::pixel::channels(frame.image.as_slice()));
            std::fs::write(format!("{dir}/{}.ppm", p.name), bytes)?;
        }
    }
    Ok(())
}
