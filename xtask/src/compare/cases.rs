//! The timed cases, one closure per operation, on the shared inputs. Names
//! match `xtask/scripts/opencv_compare.py`.

use super::inputs::Inputs;
use anyhow::Result;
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
