//! Times erode / dilate (3x3 rect) and 8-connected components on a 640x480
//! frame, one thread and all threads. Input: `/tmp/morph_gray.pgm` and
//! `/tmp/morph_mask.pgm` if present (so OpenCV can time the same frames),
//! else a synthetic frame. Prints microseconds per call (median of runs).
//!
//! `cargo run --release -p imaging --example time_morph`

use imaging::Image;
use imaging::components::{BlobStats, ComponentsScratch, Connectivity, connected_components_into};
use imaging::morphology::{ElementShape, StructuringElement, dilate_into, erode_into};
use std::time::Instant;

fn read_pgm(path: &str) -> Option<Image<u8>> {
    let bytes = std::fs::read(path).ok()?;
    let text = String::from_utf8_lossy(&bytes[..20.min(bytes.len())]).to_string();
    let mut it = text.split_ascii_whitespace();
    (it.next()? == "P5").then_some(())?;
    let w: usize = it.next()?.parse().ok()?;
    let h: usize = it.next()?.parse().ok()?;
    let data = bytes[bytes.len() - w * h..].to_vec();
    Image::from_vec(w, h, data).ok()
}

fn median_us(mut f: impl FnMut()) -> f64 {
    for _ in 0..20 {
        f();
    }
    let mut t = Vec::new();
    for _ in 0..15 {
        let n = 50;
        let s = Instant::now();
        for _ in 0..n {
            f();
        }
        t.push(s.elapsed().as_secs_f64() * 1e6 / n as f64);
    }
    t.sort_by(|a, b| a.partial_cmp(b).unwrap());
    t[t.len() / 2]
}

fn main() {
    let gray = read_pgm("/tmp/morph_gray.pgm").unwrap_or_else(|| {
        Image::from_fn(640, 480, |x, y| ((x * 7 + y * 13) ^ (x * y)) as u8).unwrap()
    });
    let mask = read_pgm("/tmp/morph_mask.pgm")
        .unwrap_or_else(|| gray.map(|v| if v > 128 { 255 } else { 0 }));
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    one.install(|| bench("1 thread", &gray, &mask));
    bench("all threads", &gray, &mask);
}

fn bench(label: &str, gray: &Image<u8>, mask: &Image<u8>) {
    let e = StructuringElement::rect(3, 3).unwrap();
    let mut out = Image::<u8>::zeros_like(gray.as_ref());
    let mut labels = Image::<u32>::zeros_like(mask.as_ref());
    let mut sc = ComponentsScratch::new();
    let mut stats: Vec<BlobStats> = Vec::new();
    let er = median_us(|| erode_into(gray.as_ref(), out.as_mut(), &e, 1).unwrap());
    let di = median_us(|| dilate_into(gray.as_ref(), out.as_mut(), &e, 1).unwrap());
    let cc = median_us(|| {
        connected_components_into(
            mask.as_ref(),
            labels.as_mut(),
            Connectivity::Eight,
            &mut sc,
            &mut stats,
        )
        .unwrap();
    });
    let big = StructuringElement::rect(21, 21).unwrap();
    let er21 = median_us(|| erode_into(gray.as_ref(), out.as_mut(), &big, 1).unwrap());
    let ell = StructuringElement::new(ElementShape::Ellipse, 5, 5).unwrap();
    let ell5 = median_us(|| erode_into(gray.as_ref(), out.as_mut(), &ell, 1).unwrap());
    println!(
        "{label}: erode3x3 {er:.1} us, dilate3x3 {di:.1} us, cc8 {cc:.1} us ({} blobs), erode rect21 {er21:.1} us, erode ellipse5 {ell5:.1} us",
        stats.len()
    );
}
