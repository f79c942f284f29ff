//! The timed cases, one closure per operation, on the shared inputs. Names
//! match `xtask/scripts/opencv_compare.py`.

use super::inputs::Inputs;
use anyhow::{Context, Result};
use imaging::filter::{self, GaussianParams};
use imaging::{Border, Image, Rgb8, edges};
use std::path::Path;

/// A named, repeatable operation.
pub struct Case {
    /// Name shared with the OpenCV script.
    pub name: &'static str,
    /// Runs the operation once (outputs preallocated, as a streaming user would).
    pub run: Box<dyn FnMut() + Send>,
}

/// A natural-looking colour frame: frame 10 of the scene generator's
/// `battery-6` preset (textured background, several textured objects).
pub fn natural_frame(w: usize, h: usize) -> Result<Image<Rgb8>> {
    let scene = synth::Preset::Battery6.scene(&synth::PresetOptions::new().size(w, h))?;
    Ok(scene.render_frame(10)?.image)
}

/// A binary mask with many blobs: the gray frame thresholded at its mean.
pub fn blob_mask(gray: imaging::ImageRef<'_, u8>) -> Result<Image<u8>> {
    let mean = gray.rows().flatten().map(|&v| v as u64).sum::<u64>()
        / (gray.width() * gray.height()) as u64;
    Ok(gray.map(|v| if v as u64 > mean { 255 } else { 0 }))
}

/// The resize cases: name and destination size from the source size
/// (`cv2.resize(gray, (w, h), interpolation=cv2.INTER_LINEAR)`).
type SizeFn = fn(usize) -> usize;
const RESIZES: [(&str, (SizeFn, SizeFn)); 2] = [
    ("resize_bilinear_half", (|n| n / 2, |n| n / 2)),
    ("resize_bilinear_up", (|n| n * 3 / 2, |n| n * 3 / 2)),
];

/// The cases whose outputs [`geometry_agreement`] checks against cv2's.
pub const GEOMETRY: [&str; 7] = [
    "remap_bilinear",
    "warp_affine_bilinear",
    "warp_perspective_bilinear",
    "resize_bilinear_half",
    "resize_bilinear_up",
    "integral",
    "integral_sq",
];

/// All timed cases.
pub fn all(input: &Inputs) -> Result<Vec<Case>> {
    let mut cases: Vec<Case> = Vec::new();
    {
        let rgb = input.rgb.clone();
        let mut out = Image::<u8>::zeros_like(rgb.as_ref());
        cases.push(Case {
            name: "rgb_to_gray",
            run: Box::new(move || {
                imaging::color::rgb_to_gray_into(rgb.as_ref(), out.as_mut()).expect("sizes match")
            }),
        });
    }
    let g = input.gray.clone();
    let gaussian = |name: &'static str, k: usize, sigma: f64| {
        let g = g.clone();
        let mut out = Image::<u8>::zeros_like(g.as_ref());
        let p = GaussianParams::new(sigma).with_ksize(k, k);
        Case {
            name,
            run: Box::new(move || {
                filter::gaussian_blur_into(g.as_ref(), out.as_mut(), &p).expect("valid")
            }),
        }
    };
    cases.push(gaussian("gaussian_5x5", 5, 1.1));
    cases.push(gaussian("gaussian_9x9", 9, 2.0));
    {
        let g = g.clone();
        let mut out = Image::<i16>::zeros_like(g.as_ref());
        cases.push(Case {
            name: "sobel_dx",
            run: Box::new(move || {
                edges::sobel_into(g.as_ref(), out.as_mut(), 1, 0, 3, Border::Reflect101)
                    .expect("valid")
            }),
        });
    }
    for (name, k) in [("median_3x3", 3), ("median_5x5", 5)] {
        let g = g.clone();
        let mut out = Image::<u8>::zeros_like(g.as_ref());
        cases.push(Case {
            name,
            run: Box::new(move || {
                filter::median_blur_into(g.as_ref(), out.as_mut(), k, Border::Replicate)
                    .expect("valid")
            }),
        });
    }
    {
        let g = g.clone();
        let mut out = Image::<u8>::zeros_like(g.as_ref());
        cases.push(Case {
            name: "box_5x5",
            run: Box::new(move || {
                filter::box_filter_into(g.as_ref(), out.as_mut(), 5, 5, Border::Reflect101)
                    .expect("valid")
            }),
        });
    }
    {
        let g = g.clone();
        let mut out = Image::<u8>::zeros_like(g.as_ref());
        let p = edges::CannyParams::new(50.0, 150.0);
        cases.push(Case {
            name: "canny",
            run: Box::new(move || edges::canny_into(g.as_ref(), out.as_mut(), &p).expect("valid")),
        });
    }
    {
        let g = g.clone();
        let (w, h) = imaging::pyramid::pyr_down_size(g.width(), g.height());
        let mut out = Image::<u8>::new(w, h)?;
        cases.push(Case {
            name: "pyr_down",
            run: Box::new(move || {
                imaging::pyramid::pyr_down_into(g.as_ref(), out.as_mut()).expect("valid")
            }),
        });
    }
    {
        let g = g.clone();
        let (mx, my) = (input.map_x.clone(), input.map_y.clone());
        let mut out = Image::<u8>::zeros_like(g.as_ref());
        cases.push(Case {
            name: "remap_bilinear",
            run: Box::new(move || {
                imaging::warp::remap_into(
                    g.as_ref(),
                    out.as_mut(),
                    mx.as_ref(),
                    my.as_ref(),
                    imaging::sample::Interpolation::Bilinear,
                    imaging::warp::WarpBorder::Replicate,
                )
                .expect("valid")
            }),
        });
    }
    {
        let g = g.clone();
        let m = imaging::warp::Affine::new(input.affine);
        let mut out = Image::<u8>::zeros_like(g.as_ref());
        cases.push(Case {
            name: "warp_affine_bilinear",
            run: Box::new(move || {
                imaging::warp::warp_into(
                    g.as_ref(),
                    out.as_mut(),
                    &m,
                    imaging::sample::Interpolation::Bilinear,
                    imaging::warp::WarpBorder::Constant(0),
                )
                .expect("valid")
            }),
        });
    }
    {
        let g = g.clone();
        let m = imaging::warp::Homography::new(input.homography);
        let mut out = Image::<u8>::zeros_like(g.as_ref());
        cases.push(Case {
            name: "warp_perspective_bilinear",
            run: Box::new(move || {
                imaging::warp::warp_into(
                    g.as_ref(),
                    out.as_mut(),
                    &m,
                    imaging::sample::Interpolation::Bilinear,
                    imaging::warp::WarpBorder::Constant(0),
                )
                .expect("valid")
            }),
        });
    }
    for (name, (w, h)) in RESIZES {
        let g = g.clone();
        let (w, h) = (w(g.width()), h(g.height()));
        let mut out = Image::<u8>::new(w, h)?;
        cases.push(Case {
            name,
            run: Box::new(move || {
                imaging::resize::resize_bilinear_into(g.as_ref(), out.as_mut()).expect("valid")
            }),
        });
    }
    {
        let g = g.clone();
        let mut sum = Image::<u32>::new(g.width() + 1, g.height() + 1)?;
        cases.push(Case {
            name: "integral",
            run: Box::new(move || {
                imaging::integral::integral_into(g.as_ref(), sum.as_mut()).expect("valid")
            }),
        });
    }
    {
        let g = g.clone();
        let mut ii = imaging::integral::IntegralImage::new();
        cases.push(Case {
            name: "integral_sq",
            run: Box::new(move || ii.compute(g.as_ref()).expect("valid")),
        });
    }
    let element = imaging::morphology::StructuringElement::rect(3, 3)?;
    for (name, erode) in [("erode_3x3", true), ("dilate_3x3", false)] {
        let m = input.mask.clone();
        let e = element.clone();
        let mut out = Image::<u8>::zeros_like(m.as_ref());
        cases.push(Case {
            name,
            run: Box::new(move || {
                if erode {
                    imaging::morphology::erode_into(m.as_ref(), out.as_mut(), &e, 1).expect("valid")
                } else {
                    imaging::morphology::dilate_into(m.as_ref(), out.as_mut(), &e, 1)
                        .expect("valid")
                }
            }),
        });
    }
    {
        use imaging::components::{ComponentsScratch, Connectivity, connected_components_into};
        let m = input.mask.clone();
        let mut labels = Image::<u32>::zeros_like(m.as_ref());
        let mut scratch = ComponentsScratch::new();
        let mut stats = Vec::new();
        cases.push(Case {
            name: "components_8",
            run: Box::new(move || {
                connected_components_into(
                    m.as_ref(),
                    labels.as_mut(),
                    Connectivity::Eight,
                    &mut scratch,
                    &mut stats,
                )
                .expect("valid");
            }),
        });
    }
    {
        use imaging::segmentation::{FelzenszwalbParams, Segmentation, Segmenter};
        let rgb = input.rgb.clone();
        let mut segmenter = Segmenter::new();
        let mut seg = Segmentation::placeholder();
        let p = FelzenszwalbParams::new(0.8, 500.0, 20);
        cases.push(Case {
            name: "felzenszwalb",
            run: Box::new(move || {
                segmenter
                    .felzenszwalb_into(rgb.as_ref(), &p, &mut seg)
                    .expect("valid")
            }),
        });
    }
    {
        let g = g.clone();
        let params = imaging::corners::GoodFeaturesParams::new(500, 0.01, 10.0);
        let mut response = Image::<f32>::zeros_like(g.as_ref());
        cases.push(Case {
            name: "good_features",
            run: Box::new(move || {
                imaging::corners::good_features_with_response(
                    g.as_ref(),
                    &params,
                    None,
                    &mut response,
                )
                .expect("valid");
            }),
        });
    }
    {
        // The scene generator (no OpenCV counterpart): one frame with its
        // ground truth, and the flow to the next frame.
        let (w, h) = input.gray.dims();
        let scene = synth::Preset::Battery6.scene(&synth::PresetOptions::new().size(w, h))?;
        let mut frame = scene.new_frame();
        let mut flow = synth::FlowTruth::new(w, h)?;
        let mut t = 0;
        cases.push(Case {
            name: "synth_frame_flow",
            run: Box::new(move || {
                scene.render_frame_into(t % 50, &mut frame).expect("valid");
                scene
                    .flow_into(t % 50, flow.flow.as_mut(), flow.valid.as_mut())
                    .expect("valid");
                t += 1;
            }),
        });
    }
    Ok(cases)
}

/// Agreement checks with OpenCV printed under the timing table: our
/// goodFeaturesToTrack against cv2's on a real Middlebury frame (fraction
/// of our corners within 1 px of one of OpenCV's, and the reverse).
pub fn agreement(script: &Path, python: &str, data: &Path) -> Result<()> {
    let frame = data.join("middlebury/other-data/RubberWhale/frame10.png");
    if !frame.exists() {
        println!(
            "corner agreement: skipped, {} not found (pass --data)",
            frame.display()
        );
        return Ok(());
    }
    let gray = formats::load_gray(&frame)?;
    let params = imaging::corners::GoodFeaturesParams::new(500, 0.01, 10.0);
    let ours = imaging::corners::good_features_to_track(gray.as_ref(), &params, None)?;
    // Both sides see the same gray pixels: ours (bit-exact with
    // cv2.cvtColor), written as a gray PNG for cv2 to read.
    let dir = tempfile::tempdir()?;
    let gray_path = dir.path().join("gray.png");
    formats::save_png_gray(&gray_path, gray.as_ref())?;
    let out = std::process::Command::new(python)
        .arg(script)
        .arg("--gftt")
        .arg(&gray_path)
        .output()?;
    anyhow::ensure!(
        out.status.success(),
        "cv2 goodFeaturesToTrack failed: {}",
        String::from_utf8_lossy(&out.stderr).trim()
    );
    let pts: Vec<[f32; 2]> = serde_json::from_slice(&out.stdout)?;
    let theirs: Vec<imaging::Point2> = pts
        .iter()
        .map(|p| imaging::Point2::new(p[0], p[1]))
        .collect();
    let a = imaging::corners::agreement_within(&ours, &theirs, 1.0);
    let b = imaging::corners::agreement_within(&theirs, &ours, 1.0);
    let same_order =
        ours.len() == theirs.len() && ours.iter().zip(&theirs).all(|(p, q)| p.distance(q) < 1e-3);
    println!(
        "\ngoodFeaturesToTrack(500, 0.01, 10) on middlebury/RubberWhale/frame10: {} ours, {} cv2; \
         ours within 1 px of cv2's: {:.4}; cv2's within 1 px of ours: {:.4}; identical list in the same order: {}",
        ours.len(),
        theirs.len(),
        a,
        b,
        same_order
    );
    Ok(())
}

/// Reads `len` little-endian values of `N` bytes each from a raw dump.
fn read_raw<const N: usize, T>(path: &Path, from: fn([u8; N]) -> T) -> Result<Vec<T>> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    Ok(bytes
        .chunks_exact(N)
        .map(|c| from(c.try_into().expect("N bytes")))
        .collect())
}

/// `(max |a - b|, number of differing elements, number of elements)`.
fn differences(a: &[f64], b: &[f64]) -> (f64, usize, usize) {
    if a.len() != b.len() {
        return (f64::INFINITY, a.len().max(b.len()), a.len().max(b.len()));
    }
    let (mut m, mut n) = (0f64, 0);
    for (p, q) in a.iter().zip(b) {
        let d = (p - q).abs();
        m = m.max(d);
        n += (d != 0.0) as usize;
    }
    (m, n, a.len())
}

/// Agreement of the geometry cases (warps, resizes, integral images) with
/// cv2 on the compare inputs: cv2's outputs are dumped by the script
/// (`--dump`) and compared element by element with ours, printed one line a
/// case (maximum difference in levels, and how many elements differ), for
/// the cases in `only`.
pub fn geometry_agreement(
    input: &Inputs,
    only: &[String],
    script: &Path,
    python: &str,
    dir: &Path,
) -> Result<()> {
    use imaging::integral::{IntegralImage, integral};
    use imaging::sample::Interpolation;
    use imaging::warp::{Affine, Homography, WarpBorder, remap, warp};
    let g = input.gray.as_ref();
    let (w, h) = g.dims();
    let u8s = |i: Image<u8>| i.as_slice().iter().map(|&v| v as f64).collect::<Vec<_>>();
    let mut ours: Vec<(&str, Vec<Vec<f64>>)> = Vec::new();
    let remapped = remap(
        g,
        input.map_x.as_ref(),
        input.map_y.as_ref(),
        Interpolation::Bilinear,
        WarpBorder::Replicate,
    )?;
    ours.push(("remap_bilinear", vec![u8s(remapped)]));
    let c0 = WarpBorder::Constant(0);
    let aff = warp(
        g,
        &Affine::new(input.affine),
        (w, h),
        Interpolation::Bilinear,
        c0,
    )?;
    ours.push(("warp_affine_bilinear", vec![u8s(aff)]));
    let per = warp(
        g,
        &Homography::new(input.homography),
        (w, h),
        Interpolation::Bilinear,
        c0,
    )?;
    ours.push(("warp_perspective_bilinear", vec![u8s(per)]));
    for (name, (fw, fh)) in RESIZES {
        let r = imaging::resize::resize_bilinear(g, fw(w), fh(h))?;
        ours.push((name, vec![u8s(r)]));
    }
    let sum: Vec<f64> = integral(g)?.as_slice().iter().map(|&v| v as f64).collect();
    ours.push(("integral", vec![sum.clone()]));
    let mut ii = IntegralImage::new();
    ii.compute(g)?;
    ours.push(("integral_sq", vec![sum, ii.sq_table().as_slice().to_vec()]));

    ours.retain(|o| only.iter().any(|n| n == o.0));
    let out_dir = tempfile::tempdir()?;
    let names: Vec<&str> = ours.iter().map(|o| o.0).collect();
    let out = std::process::Command::new(python)
        .arg(script)
        .arg("--dir")
        .arg(dir)
        .arg("--dump")
        .arg(out_dir.path())
        .args(&names)
        .output()?;
    anyhow::ensure!(
        out.status.success(),
        "cv2 output dump failed: {}",
        String::from_utf8_lossy(&out.stderr).trim()
    );
    println!("\nAgreement with cv2 on the same inputs (max |ours - cv2|, elements that differ):");
    for (name, outputs) in &ours {
        let mut parts = Vec::new();
        for (i, o) in outputs.iter().enumerate() {
            let path = out_dir.path().join(format!("{name}.{i}.bin"));
            // Outputs 0 of u8 cases are u8; integral sums are i32; squared sums f64.
            let theirs: Vec<f64> = if name.starts_with("integral") && i == 0 {
                read_raw(&path, |b: [u8; 4]| i32::from_le_bytes(b) as f64)?
            } else if name.starts_with("integral") {
                read_raw(&path, f64::from_le_bytes)?
            } else {
                read_raw(&path, |b: [u8; 1]| b[0] as f64)?
            };
            let (m, n, len) = differences(o, &theirs);
            parts.push(format!("max {m}, {n} of {len} differ"));
        }
        println!("  {name}: {}", parts.join("; "));
    }
    Ok(())
}
