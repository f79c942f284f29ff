//! Times rendering and ground-truth flow of every synthetic preset, and
//! optionally writes frame 0 of each as PPM for a visual check.
//!
//! `cargo run --release -p imaging --example time_synth [out_dir]`
use imaging::synth::{PresetOptions, presets};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1);
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    for p in presets() {
        let scene = p.preset.scene(&PresetOptions::new())?;
        let mut frame = scene.new_frame();
        let mut gt = imaging::synth::FlowTruth::new(scene.width(), scene.height())?;
        let n = scene.frames().min(10) - 1;
        let time = |frame: &mut imaging::synth::Frame, gt: &mut imaging::synth::FlowTruth| -> Result<(f64, f64), imaging::ImagingError> {
            let t0 = Instant::now();
            for t in 0..n {
                scene.render_frame_into(t, frame)?;
            }
            let t1 = Instant::now();
            for t in 0..n {
                scene.flow_into(t, gt.flow.as_mut(), gt.valid.as_mut())?;
            }
            let t2 = Instant::now();
            Ok(((t1 - t0).as_secs_f64() * 1e3 / n as f64, (t2 - t1).as_secs_f64() * 1e3 / n as f64))
        };
        let (r1, f1) = one.install(|| time(&mut frame, &mut gt))?;
        let (r, f) = time(&mut frame, &mut gt)?;
        println!("{:12} render {r1:6.2} ms (1 thread) {r:6.2} ms (pool), flow {f1:6.2} / {f:6.2} ms", p.name);
        if let Some(dir) = &out {
            scene.render_frame_into(scene.frames() / 2, &mut frame)?;
            let mut bytes = format!("P6\n{} {}\n255\n", scene.width(), scene.height()).into_bytes();
            bytes.extend_from_slice(imaging::pixel::channels(frame.image.as_slice()));
            std::fs::write(format!("{dir}/{}.ppm", p.name), bytes)?;
        }
    }
    Ok(())
}
