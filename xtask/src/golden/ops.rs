//! The operations a golden case can name, and the inputs they start from.
//!
//! Inputs come from the synthetic scene generator: `input = PRESET` with
//! optional `frame`, `size = WxH`, `seed`. Each op produces one output: an
//! image (compared with a tolerance) or a text snapshot (floats rounded to
//! fixed decimals, compared exactly).

use super::case::Case;
use super::compare::Output;
use anyhow::{Context, Result, anyhow, bail};
use imaging::{Border, Image, edges, filter, threshold};
use std::fmt::Write as _;
use synth::{Frame, Preset, PresetOptions};

/// The synthetic scene a case starts from.
fn input_scene(case: &Case) -> Result<synth::Scene> {
    let name = case.str("input")?;
    let preset = Preset::from_name(name).ok_or_else(|| anyhow!("unknown preset `{name}`"))?;
    let mut opts = PresetOptions::new();
    if let Some(size) = case.fields.get("size") {
        let (w, h) = size
            .split_once('x')
            .ok_or_else(|| anyhow!("size `{size}`: expected WxH"))?;
        opts = opts.size(w.parse()?, h.parse()?);
    }
    if let Some(seed) = case.fields.get("seed") {
        opts = opts.seed(seed.parse()?);
    }
    preset.scene(&opts).context("building the scene")
}

/// The synthetic scene a case starts from and its frame `frame` (default 0).
fn input_frame(case: &Case) -> Result<(synth::Scene, Frame)> {
    let scene = input_scene(case)?;
    let t = case.get("frame", 0usize)?;
    let frame = scene.render_frame(t).context("rendering")?;
    Ok((scene, frame))
}

fn gray_of(frame: &Frame) -> Image<u8> {
    imaging::color::rgb_to_gray(frame.image.as_ref())
}

fn border(case: &Case) -> Result<Border> {
    Ok(
        match case.get("border", "reflect101".to_string())?.as_str() {
            "reflect101" => Border::Reflect101,
            "replicate" => Border::Replicate,
            "reflect" => Border::Reflect,
            "zero" => Border::Zero,
            b => bail!("unknown border `{b}`"),
        },
    )
}

/// Saturating absolute value to u8, for showing derivatives as images.
fn abs_u8(img: &Image<i16>) -> Image<u8> {
    img.map(|v| v.unsigned_abs().min(255) as u8)
}

/// Runs a `detection::registry` method (with the default post-processing
/// unless `raw = true`) over frames `0..=frame` of the case's scene; returns
/// the last mask and the pixel F-measure, precision and recall against the
/// scene's object masks over frames `warmup..=frame`.
fn detect(case: &Case) -> Result<(Image<u8>, String)> {
    use detection::Detector;
    use detection::postprocess::{PostParams, PostProcess};
    let scene = input_scene(case)?;
    let method = case.str("method")?;
    let det = detection::registry::by_name(method, &[])?;
    let mut det: Box<dyn Detector> = if case.get("raw", false)? {
        det
    } else {
        Box::new(detection::Pipeline::new(
            det,
            PostProcess::new(PostParams::default())?,
        ))
    };
    let last = case.get("frame", 0usize)?;
    let warmup = case.get("warmup", 0usize)?;
    let mut frame = scene.new_frame();
    let mut mask = Image::<u8>::new(scene.width(), scene.height())?;
    let (mut tp, mut fp, mut fneg) = (0u64, 0u64, 0u64);
    for t in 0..=last {
        scene.render_frame_into(t, &mut frame)?;
        det.apply((&frame.image).into(), mask.as_mut())?;
        if t >= warmup {
            for (&m, &id) in mask.as_slice().iter().zip(frame.ids.as_slice()) {
                match (m == 255, id != 0) {
                    (true, true) => tp += 1,
                    (true, false) => fp += 1,
                    (false, true) => fneg += 1,
                    _ => {}
                }
            }
        }
    }
    let ratio = |a: u64, b: u64| if b == 0 { 0.0 } else { a as f64 / b as f64 };
    let text = format!(
        "{method} over frames {warmup}..={last}: F {:.4} precision {:.4} recall {:.4}\n",
        ratio(2 * tp, 2 * tp + fp + fneg),
        ratio(tp, tp + fp),
        ratio(tp, tp + fneg)
    );
    Ok((mask, text))
}

/// Runs a case's operation on its input.
pub fn run(case: &Case) -> Result<Output> {
    let op = case.str("op")?;
    match op {
        "detect_mask" => return Ok(Output::Gray(detect(case)?.0)),
        "detect_score" => return Ok(Output::Text(detect(case)?.1)),
        _ => {}
    }
    let (scene, frame) = input_frame(case)?;
    Ok(match op {
        "render" => Output::Rgb(frame.image.clone()),
        "ids" => Output::Gray(frame.ids.map(|v| v.saturating_mul(40))),
        "truth" => Output::Text(truth_text(&frame)),
        "flow_color" => {
            let t = scene.flow(frame.index)?;
            Output::Rgb(imaging::flow_color::flow_to_color(t.flow.as_ref(), None)?)
        }
        "flow_stats" => Output::Text(flow_stats(&scene.flow(frame.index)?)),
        "gray" => Output::Gray(gray_of(&frame)),
        "gaussian_blur" => {
            let p = filter::GaussianParams::new(case.req("sigma")?).with_border(border(case)?);
            Output::Rgb(filter::gaussian_blur(frame.image.as_ref(), &p)?)
        }
        "median_blur" => Output::Rgb(filter::median_blur(
            frame.image.as_ref(),
            case.req("ksize")?,
            Border::Replicate,
        )?),
        "sobel" => {
            let g = gray_of(&frame);
            let d = edges::sobel(
                g.as_ref(),
                case.get("dx", 1)?,
                case.get("dy", 0)?,
                case.get("ksize", 3)?,
                border(case)?,
            )?;
            Output::Gray(abs_u8(&d))
        }
        "laplacian" => {
            let g = gray_of(&frame);
            Output::Gray(abs_u8(&edges::laplacian(
                g.as_ref(),
                case.get("ksize", 3)?,
                border(case)?,
            )?))
        }
        "canny" => {
            let g = gray_of(&frame);
            let p = edges::CannyParams::new(case.req("low")?, case.req("high")?);
            Output::Gray(edges::canny(g.as_ref(), &p)?)
        }
        "otsu" => {
            let g = gray_of(&frame);
            let level = threshold::otsu_level(g.as_ref());
            let mask = threshold::threshold(
                g.as_ref(),
                level as f64,
                255.0,
                threshold::ThresholdType::Binary,
            )?;
            let on = mask.as_slice().iter().filter(|&&v| v != 0).count();
            Output::Text(format!(
                "level {level}\nforeground {on} of {}\n",
                mask.as_slice().len()
            ))
        }
        "hsv" => Output::Rgb(imaging::color::rgb_to_hsv(frame.image.as_ref())),
        "annotate" => Output::Rgb(annotate(&frame)?),
        "pyr_down" => {
            let g = gray_of(&frame);
            let mut out = g;
            for _ in 0..case.get("levels", 1usize)? {
                out = imaging::pyramid::pyr_down(out.as_ref())?;
            }
            Output::Gray(out)
        }
        "warp_similarity" => {
            let (w, h) = frame.image.dims();
            let t = imaging::warp::Similarity::about(
                w as f64 / 2.0,
                h as f64 / 2.0,
                case.req("scale")?,
                case.req::<f64>("degrees")?.to_radians(),
            );
            Output::Rgb(imaging::warp::warp(
                frame.image.as_ref(),
                &t,
                (w, h),
                imaging::sample::Interpolation::Bilinear,
                imaging::warp::WarpBorder::Constant([0, 0, 0]),
            )?)
        }
        "morphology" => {
            let mask = frame.ids.map(|v| if v != 0 { 255 } else { 0 });
            let op = match case.str("morph")? {
                "erode" => imaging::morphology::MorphOp::Erode,
                "dilate" => imaging::morphology::MorphOp::Dilate,
                "open" => imaging::morphology::MorphOp::Open,
                "close" => imaging::morphology::MorphOp::Close,
                "gradient" => imaging::morphology::MorphOp::Gradient,
                m => bail!("unknown morph `{m}`"),
            };
            let shape = match case.get("shape", "rect".to_string())?.as_str() {
                "rect" => imaging::morphology::ElementShape::Rect,
                "ellipse" => imaging::morphology::ElementShape::Ellipse,
                "cross" => imaging::morphology::ElementShape::Cross,
                e => bail!("unknown shape `{e}`"),
            };
            let k = case.get("ksize", 5usize)?;
            let el = imaging::morphology::StructuringElement::new(shape, k, k)?;
            Output::Gray(imaging::morphology::morphology_ex(
                mask.as_ref(),
                op,
                &el,
                1,
            )?)
        }
        "components" => Output::Text(components_text(&frame)?),
        "felzenszwalb" => {
            let p = imaging::segmentation::FelzenszwalbParams::new(
                case.get("sigma", 0.8)?,
                case.req("k")?,
                case.get("min_size", 20usize)?,
            );
            let seg = imaging::segmentation::felzenszwalb(frame.image.as_ref(), &p)?;
            segmentation_text(&seg, &frame)?
        }
        "good_features" => {
            let g = gray_of(&frame);
            let mut p = imaging::corners::GoodFeaturesParams::new(
                case.get("max", 40usize)?,
                case.get("quality", 0.01)?,
                case.get("min_distance", 5.0)?,
            );
            p.use_harris = case.get("harris", false)?;
            let mut pts = imaging::corners::good_features_to_track(g.as_ref(), &p, None)?;
            let refine = case.get("subpix", false)?;
            if refine {
                imaging::corners::corner_sub_pix(
                    g.as_ref(),
                    &mut pts,
                    &imaging::corners::SubPixParams::default(),
                )?;
            }
            let mut s = format!(
                "{} corners{}\n",
                pts.len(),
                if refine { " (sub-pixel refined)" } else { "" }
            );
            for q in &pts {
                let _ = writeln!(s, "{:.2} {:.2}", q.x, q.y);
            }
            Output::Text(s)
        }
        "mean_shift_filter" => {
            let p = imaging::segmentation::MeanShiftParams::new(case.req("hs")?, case.req("hr")?);
            Output::Rgb(imaging::segmentation::mean_shift_filter(
                frame.image.as_ref(),
                &p,
            )?)
        }
        other => bail!("unknown op `{other}`"),
    })
}

/// Connected components of the object mask and the Hu invariants of each blob.
fn components_text(frame: &Frame) -> Result<String> {
    let mask = frame.ids.map(|v| if v != 0 { 255 } else { 0 });
    let c = imaging::components::connected_components(
        mask.as_ref(),
        imaging::components::Connectivity::Eight,
    )?;
    let mut s = String::new();
    let _ = writeln!(s, "{} blobs", c.count());
    for (i, b) in c.stats.iter().enumerate() {
        let label = i as u32 + 1;
        let blob = c.labels.map(|l| if l == label { 255u8 } else { 0 });
        let hu = imaging::moments::hu_moments(&imaging::moments::moments(blob.as_ref(), true));
        let _ = writeln!(
            s,
            "blob {label}: area {} box [{} {} {} {}] centroid ({:.2}, {:.2}) hu1..3 [{:.4e} {:.4e} {:.4e}]",
            b.area,
            b.bbox.x,
            b.bbox.y,
            b.bbox.width,
            b.bbox.height,
            b.centroid_x,
            b.centroid_y,
            hu[0],
            hu[1],
            hu[2]
        );
    }
    Ok(s)
}

/// Region statistics of a segmentation, and how well it recovers the object masks.
fn segmentation_text(seg: &imaging::segmentation::Segmentation, frame: &Frame) -> Result<Output> {
    use imaging::segmentation::metrics;
    let gt = frame.ids.map(|v| v as u32);
    let recall = metrics::boundary_recall(seg.labels.as_ref(), gt.as_ref(), 2)?;
    let use_err = metrics::undersegmentation_error(seg.labels.as_ref(), gt.as_ref())?;
    let mut sizes: Vec<usize> = seg.regions.iter().map(|r| r.size).collect();
    sizes.sort_unstable_by(|a, b| b.cmp(a));
    let top: Vec<String> = sizes.iter().take(8).map(|s| s.to_string()).collect();
    Ok(Output::Text(format!(
        "regions {}\nlargest {}\nboundary recall (2 px) {:.4}\nundersegmentation error {:.4}\n",
        seg.len(),
        top.join(" "),
        recall,
        use_err
    )))
}

/// Per-object ground truth as text, floats to two decimals.
fn truth_text(frame: &Frame) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "frame {} ({}x{})",
        frame.index,
        frame.image.width(),
        frame.image.height()
    );
    for o in &frame.objects {
        let b = o.bbox_full;
        let _ = write!(
            s,
            "id {} class {} full [{:.2} {:.2} {:.2} {:.2}] visibility {:.3} pixels {}",
            o.id, o.class, b.x, b.y, b.w, b.h, o.visibility, o.pixels
        );
        match (o.bbox_visible, o.centroid) {
            (Some(v), Some(c)) => {
                let _ = writeln!(
                    s,
                    " visible [{:.2} {:.2} {:.2} {:.2}] centroid ({:.2}, {:.2})",
                    v.x, v.y, v.w, v.h, c.x, c.y
                );
            }
            _ => {
                let _ = writeln!(s, " not visible");
            }
        }
    }
    s
}

fn flow_stats(t: &synth::FlowTruth) -> String {
    let n = t.flow.as_slice().len() as f64;
    let (mut su, mut sv, mut smax) = (0f64, 0f64, 0f64);
    for v in t.flow.as_slice() {
        su += v[0] as f64;
        sv += v[1] as f64;
        smax = smax.max((v[0] as f64).hypot(v[1] as f64));
    }
    let valid = t.valid.as_slice().iter().filter(|&&v| v != 0).count();
    format!(
        "mean u {:.3} v {:.3}\nmax magnitude {:.3}\nvalid {} of {}\n",
        su / n,
        sv / n,
        smax,
        valid,
        n as usize
    )
}

/// The frame with its ground-truth boxes, ids and class names drawn on it.
fn annotate(frame: &Frame) -> Result<Image<imaging::Rgb8>> {
    let mut img = frame.image.clone();
    for o in &frame.objects {
        let Some(b) = o.bbox_visible else { continue };
        let c = imaging::draw::palette_color(o.id as u32);
        imaging::draw::draw_box(img.as_mut(), b, c, 1);
        let label = format!("{} {}", o.id, synth::class_name(o.class));
        imaging::draw::draw_text(
            img.as_mut(),
            (b.x as i64, b.y as i64 - 9),
            &label,
            c,
            1,
            Some([0, 0, 0]),
        );
    }
    Ok(img)
}
