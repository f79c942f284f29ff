//! "No allocation per frame in steady state" (ARCHITECTURE.md, invariants),
//! checked: every per-frame operation a streaming user calls, run over the
//! frames of a synthetic scene with a counting global allocator, must not
//! allocate once it is warmed up.
//!
//! How a case is measured:
//! - the scene's frames (and their gray and float versions) are rendered
//!   before anything is measured;
//! - the case builds its state (detector, workspace, outputs) and runs the
//!   whole sequence forward ([`WARMUP`] + [`FRAMES`] frames): buffers are
//!   sized for the frame, models are past their start-up phases (training
//!   frames, filling windows), and the lists whose length depends on the
//!   content (runs, blobs, regions) have grown to what this scene needs;
//! - then it runs [`FRAMES`] frames backwards from there (frame `n - 2`
//!   down to `WARMUP - 1`, so consecutive frames stay one step apart)
//!   between two readings of the counters: zero allocations and zero
//!   reallocations are required. A window that is not clean is followed by
//!   another (forwards, then backwards; [`WINDOWS`] in all) and one clean
//!   window passes: an allocation per frame shows in every window, while
//!   a one-off growth at 2 threads (a worker that first takes part in a
//!   loop late, rayon's deque growing once) does not recur.
//!
//! Counting: the allocator counts `alloc`, `alloc_zeroed` and `realloc`
//! calls, but only on threads that opted in (a thread-local flag): the test
//! thread and the workers of the case's rayon pool (flagged through
//! `ThreadPool::broadcast`, which also proves every worker has started and
//! finished its own start-up allocations). libtest's own threads are not
//! counted, and the tests of this file take one lock so only one measures
//! at a time. Each case runs inside a 1-thread pool (the sequential paths)
//! and again inside a 2-thread pool (the parallel paths; their results are
//! required to be identical elsewhere, here only their allocations count).
//! The measured loop runs inside one `ThreadPool::install`, so rayon's own
//! job queues are warm (their growth happens on the first frames).
//!
//! Adding a per-frame operation: one line in [`kernel_cases`] (or a
//! detector in the registry, which [`detector_cases`] picks up by itself).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::error::Error;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use detection::postprocess::{Blob, PostParams, PostProcess};
use detection::{Detector, Pipeline, registry};
use imaging::components::{BlobStats, ComponentsScratch, Connectivity};
use imaging::corners::{MoravecParams, TensorParams};
use imaging::filter::GaussianParams;
use imaging::morphology::{MorphWorkspace, StructuringElement};
use imaging::segmentation::{FelzenszwalbParams, MeanShiftParams, Segmentation, Segmenter};
use imaging::{Border, Image, Rgb8};

// ------------------------------------------------------------ the allocator

struct Counting;

static ALLOCS: AtomicU64 = AtomicU64::new(0);
static REALLOCS: AtomicU64 = AtomicU64::new(0);

thread_local! {
    /// Whether allocations of this thread are counted. `const`-initialised
    /// `Cell<bool>`: no lazy initialisation, no destructor, so reading it
    /// inside the allocator neither allocates nor recurses.
    static COUNTED: Cell<bool> = const { Cell::new(false) };
}

fn counted() -> bool {
    COUNTED.try_with(Cell::get).unwrap_or(false)
}

// SAFETY: every method forwards to `System` with the caller's arguments; the
// counters are side effects only.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if counted() {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: forwarded unchanged; the caller upholds `alloc`'s contract.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if counted() {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: as `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if counted() {
            REALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: as `alloc`; `ptr` and `layout` come from this allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` was allocated by `System` through this allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// `(allocations, reallocations)` so far, over all counted threads.
fn counts() -> (u64, u64) {
    (
        ALLOCS.load(Ordering::SeqCst),
        REALLOCS.load(Ordering::SeqCst),
    )
}

/// One measurement at a time: the counters are global.
static MEASURE: Mutex<()> = Mutex::new(());

// ------------------------------------------------------------ the frames

/// Frames before the first measured one (with the measured frames, the
/// forward warm-up pass).
const WARMUP: usize = 5;
/// Frames measured (backwards).
const FRAMES: usize = 50;
/// Measured windows before a case is failed (see the module doc).
const WINDOWS: usize = 3;
/// Frame size: above the kernels' parallel thresholds (`1 << 15` pixels),
/// so the 2-thread pool runs their parallel paths.
const W: usize = 320;
const H: usize = 240;

/// The rendered frames of the scene, in the forms the cases read.
struct Frames {
    rgb: Vec<Image<Rgb8>>,
    gray: Vec<Image<u8>>,
    gray_f32: Vec<Image<f32>>,
}

fn frames() -> &'static Frames {
    static F: std::sync::OnceLock<Frames> = std::sync::OnceLock::new();
    F.get_or_init(|| {
        let opts = synth::PresetOptions::new()
            .size(W, H)
            .frames(WARMUP + FRAMES);
        let scene = synth::Preset::Background.scene(&opts).expect("scene");
        let rgb: Vec<Image<Rgb8>> = (0..WARMUP + FRAMES)
            .map(|t| scene.render_frame(t).expect("frame").image)
            .collect();
        let gray: Vec<Image<u8>> = rgb
            .iter()
            .map(|f| imaging::color::rgb_to_gray(f.as_ref()))
            .collect();
        let gray_f32 = gray
            .iter()
            .map(|g| imaging::depth::u8_to_f32(g.as_ref()))
            .collect();
        Frames {
            rgb,
            gray,
            gray_f32,
        }
    })
}

// ------------------------------------------------------------ the cases

type Res = Result<(), Box<dyn Error>>;
/// One frame of a case: `step(frames, t)` processes frame `t`.
type Step = Box<dyn FnMut(&Frames, usize) -> Res>;

/// A named per-frame operation; it must not allocate in steady state.
struct Case {
    name: String,
    /// Builds the case's state (outside the measurement) and returns its step.
    make: Box<dyn Fn() -> Result<Step, Box<dyn Error>> + Send + Sync>,
}

fn case(
    name: &str,
    make: impl Fn() -> Result<Step, Box<dyn Error>> + Send + Sync + 'static,
) -> Case {
    Case {
        name: name.to_string(),
        make: Box::new(make),
    }
}

/// Output and scratch images of the frame size.
fn img<P: imaging::Pixel>() -> Image<P> {
    Image::new(W, H).expect("frame-sized image")
}

/// Every registry method with its defaults, followed by the default
/// post-processing and blob extraction, as `pursuit detect --blobs` runs
/// them on each frame (`src/cli/detect.rs`).
fn detector_cases() -> Vec<Case> {
    registry::methods()
        .iter()
        .map(|m| {
            let name = m.name;
            case(&format!("detect {name} + postprocess + blobs"), move || {
                let detector = registry::by_name(name, &[])?;
                let stage = PostProcess::new(PostParams::default())?;
                let mut pipe = Pipeline::new(detector, stage);
                let mut mask = img::<u8>();
                let mut blobs: Vec<Blob> = Vec::new();
                Ok(Box::new(move |f: &Frames, t| {
                    pipe.apply((&f.rgb[t]).into(), mask.as_mut())?;
                    pipe.stage.blobs_into(mask.as_ref(), &mut blobs)?;
                    Ok(())
                }))
            })
        })
        .collect()
}

/// The default detector as CDnet's cameraJitter exercises it: every frame
/// shifted by a few pixels (so the stabiliser aligns the frame and shifts
/// the mask back) and past the fast start (`fast_start=2`: the steady-state
/// update, which keeps no previous frame), with the default
/// post-processing and blobs. The registry cases above run a still camera
/// inside the fast start.
fn jitter_case() -> Case {
    case(
        "detect sample-consensus (jittered camera, after the fast start) + postprocess + blobs",
        || {
            let shifts = [(0isize, 0isize), (2, 1), (-1, -2), (1, 0), (-2, 2)];
            let jittered: Vec<Image<Rgb8>> = frames()
                .rgb
                .iter()
                .enumerate()
                .map(|(t, f)| {
                    let (dx, dy) = shifts[t % shifts.len()];
                    Image::from_fn(W, H, |x, y| {
                        let sx = (x as isize + dx).clamp(0, W as isize - 1) as usize;
                        let sy = (y as isize + dy).clamp(0, H as isize - 1) as usize;
                        f.row(sy)[sx]
                    })
                })
                .collect::<Result<_, _>>()?;
            let settings = [("fast_start".to_string(), "2".to_string())];
            let detector = registry::by_name("sample-consensus", &settings)?;
            let mut pipe = Pipeline::new(detector, PostProcess::new(PostParams::default())?);
            let mut mask = img::<u8>();
            let mut blobs: Vec<Blob> = Vec::new();
            Ok(Box::new(move |_: &Frames, t| {
                pipe.apply((&jittered[t]).into(), mask.as_mut())?;
                pipe.stage.blobs_into(mask.as_ref(), &mut blobs)?;
                Ok(())
            }))
        },
    )
}

/// The streaming imaging kernels, through their allocation-free forms.
fn kernel_cases() -> Vec<Case> {
    use imaging::{color, corners, filter, morphology, pyramid};
    let square5 = || StructuringElement::rect(5, 5);
    let ellipse5 = || StructuringElement::new(morphology::ElementShape::Ellipse, 5, 5);
    vec![
        case("color rgb_to_gray_into", || {
            let mut d = img::<u8>();
            Ok(Box::new(move |f: &Frames, t| {
                Ok(color::rgb_to_gray_into(f.rgb[t].as_ref(), d.as_mut())?)
            }))
        }),
        case("color rgb_to_hsv_into", || {
            let mut d = img::<Rgb8>();
            Ok(Box::new(move |f: &Frames, t| {
                Ok(color::rgb_to_hsv_into(f.rgb[t].as_ref(), d.as_mut())?)
            }))
        }),
        case("color rgb8_to_luv8_into", || {
            let mut d = img::<Rgb8>();
            Ok(Box::new(move |f: &Frames, t| {
                Ok(color::rgb8_to_luv8_into(f.rgb[t].as_ref(), d.as_mut())?)
            }))
        }),
        case("filter gaussian_blur_into u8 sigma 1.5", || {
            let mut d = img::<u8>();
            let p = GaussianParams::new(1.5);
            Ok(Box::new(move |f: &Frames, t| {
                Ok(filter::gaussian_blur_into(
                    f.gray[t].as_ref(),
                    d.as_mut(),
                    &p,
                )?)
            }))
        }),
        case("filter gaussian_blur_f32_into sigma 1.5", || {
            let mut d = img::<f32>();
            let p = GaussianParams::new(1.5);
            Ok(Box::new(move |f: &Frames, t| {
                Ok(filter::gaussian_blur_f32_into(
                    f.gray_f32[t].as_ref(),
                    d.as_mut(),
                    &p,
                )?)
            }))
        }),
        case("filter box_filter_into 5x5", || {
            let mut d = img::<u8>();
            Ok(Box::new(move |f: &Frames, t| {
                Ok(filter::box_filter_into(
                    f.gray[t].as_ref(),
                    d.as_mut(),
                    5,
                    5,
                    Border::Reflect101,
                )?)
            }))
        }),
        case("filter median_blur_into 3", || {
            let mut d = img::<u8>();
            Ok(Box::new(move |f: &Frames, t| {
                Ok(filter::median_blur_into(
                    f.gray[t].as_ref(),
                    d.as_mut(),
                    3,
                    Border::Replicate,
                )?)
            }))
        }),
        case("filter median_blur_into 7", || {
            let mut d = img::<u8>();
            Ok(Box::new(move |f: &Frames, t| {
                Ok(filter::median_blur_into(
                    f.gray[t].as_ref(),
                    d.as_mut(),
                    7,
                    Border::Replicate,
                )?)
            }))
        }),
        case("edges sobel_into dx 3x3", || {
            let mut d = img::<i16>();
            Ok(Box::new(move |f: &Frames, t| {
                Ok(imaging::edges::sobel_into(
                    f.gray[t].as_ref(),
                    d.as_mut(),
                    1,
                    0,
                    3,
                    Border::Reflect101,
                )?)
            }))
        }),
        case("edges sobel_f32_into dy 3x3", || {
            let mut d = img::<f32>();
            Ok(Box::new(move |f: &Frames, t| {
                Ok(imaging::edges::sobel_f32_into(
                    f.gray_f32[t].as_ref(),
                    d.as_mut(),
                    0,
                    1,
                    3,
                    Border::Reflect101,
                )?)
            }))
        }),
        case("edges Canny::detect_into 50/150", || {
            let mut d = img::<u8>();
            let mut canny =
                imaging::edges::Canny::new(imaging::edges::CannyParams::new(50.0, 150.0));
            Ok(Box::new(move |f: &Frames, t| {
                Ok(canny.detect_into(f.gray[t].as_ref(), d.as_mut())?)
            }))
        }),
        case("threshold hysteresis_threshold_into 60/120", || {
            let mut d = img::<u8>();
            let mut ws = imaging::threshold::HysteresisWorkspace::new();
            Ok(Box::new(move |f: &Frames, t| {
                Ok(imaging::threshold::hysteresis_threshold_into(
                    f.gray[t].as_ref(),
                    d.as_mut(),
                    60u8,
                    120u8,
                    &mut ws,
                )?)
            }))
        }),
        case("edges scharr_into, prewitt_into dx", || {
            let mut d = img::<i16>();
            Ok(Box::new(move |f: &Frames, t| {
                imaging::edges::scharr_into(
                    f.gray[t].as_ref(),
                    d.as_mut(),
                    1,
                    0,
                    Border::Reflect101,
                )?;
                Ok(imaging::edges::prewitt_into(
                    f.gray[t].as_ref(),
                    d.as_mut(),
                    1,
                    0,
                    Border::Reflect101,
                )?)
            }))
        }),
        case("edges roberts_into", || {
            let (mut g1, mut g2) = (img::<i16>(), img::<i16>());
            Ok(Box::new(move |f: &Frames, t| {
                Ok(imaging::edges::roberts_into(
                    f.gray[t].as_ref(),
                    g1.as_mut(),
                    g2.as_mut(),
                    Border::Reflect101,
                )?)
            }))
        }),
        case("edges laplacian_into 3", || {
            let mut d = img::<i16>();
            Ok(Box::new(move |f: &Frames, t| {
                Ok(imaging::edges::laplacian_into(
                    f.gray[t].as_ref(),
                    d.as_mut(),
                    3,
                    Border::Reflect101,
                )?)
            }))
        }),
        case("pyramid pyr_down_into + pyr_up_into", || {
            let (dw, dh) = pyramid::pyr_down_size(W, H);
            let mut down = Image::<u8>::new(dw, dh)?;
            let mut up = Image::<u8>::new(2 * dw, 2 * dh)?;
            Ok(Box::new(move |f: &Frames, t| {
                pyramid::pyr_down_into(f.gray[t].as_ref(), down.as_mut())?;
                pyramid::pyr_up_into(down.as_ref(), up.as_mut())?;
                Ok(())
            }))
        }),
        case("pyramid GaussianPyramid::build 4 levels", || {
            let mut p = pyramid::GaussianPyramid::<u8>::new();
            Ok(Box::new(move |f: &Frames, t| {
                Ok(p.build(f.gray[t].as_ref(), 4, 8)?)
            }))
        }),
        case("morphology erode + dilate 5x5 square", move || {
            let (mut a, mut b) = (img::<u8>(), img::<u8>());
            let mut ws = MorphWorkspace::new();
            let e = square5()?;
            Ok(Box::new(move |f: &Frames, t| {
                ws.erode_into(f.gray[t].as_ref(), a.as_mut(), &e, 1)?;
                ws.dilate_into(a.as_ref(), b.as_mut(), &e, 2)?;
                Ok(())
            }))
        }),
        case("morphology erode + dilate 5x5 ellipse", move || {
            let (mut a, mut b) = (img::<u8>(), img::<u8>());
            let mut ws = MorphWorkspace::new();
            let e = ellipse5()?;
            Ok(Box::new(move |f: &Frames, t| {
                ws.erode_into(f.gray[t].as_ref(), a.as_mut(), &e, 1)?;
                ws.dilate_into(a.as_ref(), b.as_mut(), &e, 2)?;
                Ok(())
            }))
        }),
        case("morphology open_into + close_into 5x5 square", move || {
            let (mut a, mut b) = (img::<u8>(), img::<u8>());
            let mut ws = MorphWorkspace::new();
            let e = square5()?;
            Ok(Box::new(move |f: &Frames, t| {
                ws.open_into(f.gray[t].as_ref(), a.as_mut(), &e, 1)?;
                ws.close_into(a.as_ref(), b.as_mut(), &e, 1)?;
                Ok(())
            }))
        }),
        case(
            "morphology open_into + close_into 5x5 ellipse x2",
            move || {
                let (mut a, mut b) = (img::<u8>(), img::<u8>());
                let mut ws = MorphWorkspace::new();
                let e = ellipse5()?;
                Ok(Box::new(move |f: &Frames, t| {
                    ws.open_into(f.gray[t].as_ref(), a.as_mut(), &e, 2)?;
                    ws.close_into(a.as_ref(), b.as_mut(), &e, 2)?;
                    Ok(())
                }))
            },
        ),
        case(
            "morphology morphology_ex_into gradient f32 3x3",
            move || {
                let mut d = img::<f32>();
                let mut ws = MorphWorkspace::new();
                let e = StructuringElement::rect(3, 3)?;
                Ok(Box::new(move |f: &Frames, t| {
                    Ok(ws.morphology_ex_into(
                        f.gray_f32[t].as_ref(),
                        d.as_mut(),
                        morphology::MorphOp::Gradient,
                        &e,
                        1,
                    )?)
                }))
            },
        ),
        case("morphology fill_holes_into (thresholded frame)", || {
            let (mut bin, mut d) = (img::<u8>(), img::<u8>());
            let mut ws = morphology::HoleFiller::new();
            Ok(Box::new(move |f: &Frames, t| {
                binarise(f.gray[t].as_ref(), &mut bin);
                Ok(ws.fill_holes_into(bin.as_ref(), d.as_mut(), Connectivity::Four)?)
            }))
        }),
        case("components connected_components_into + stats", || {
            let (mut bin, mut labels) = (img::<u8>(), img::<u32>());
            let mut sc = ComponentsScratch::new();
            let mut stats: Vec<BlobStats> = Vec::new();
            Ok(Box::new(move |f: &Frames, t| {
                binarise(f.gray[t].as_ref(), &mut bin);
                imaging::components::connected_components_into(
                    bin.as_ref(),
                    labels.as_mut(),
                    Connectivity::Eight,
                    &mut sc,
                    &mut stats,
                )?;
                Ok(())
            }))
        }),
        case("components remove_small_blobs_into", || {
            let (mut bin, mut d) = (img::<u8>(), img::<u8>());
            let mut sc = ComponentsScratch::new();
            Ok(Box::new(move |f: &Frames, t| {
                binarise(f.gray[t].as_ref(), &mut bin);
                imaging::components::remove_small_blobs_into(
                    bin.as_ref(),
                    d.as_mut(),
                    15,
                    Connectivity::Eight,
                    &mut sc,
                )?;
                Ok(())
            }))
        }),
        case("corners moravec_into window 3", || {
            let mut d = img::<f32>();
            let mut ws = corners::MoravecWorkspace::new();
            let p = MoravecParams::new(3);
            Ok(Box::new(move |f: &Frames, t| {
                Ok(ws.moravec_into(f.gray[t].as_ref(), d.as_mut(), &p)?)
            }))
        }),
        case("corners corner_harris_into 3/3", || {
            let mut d = img::<f32>();
            let p = TensorParams::new(3, 3);
            Ok(Box::new(move |f: &Frames, t| {
                Ok(corners::corner_harris_into(
                    f.gray[t].as_ref(),
                    d.as_mut(),
                    &p,
                    0.04,
                )?)
            }))
        }),
        case("corners corner_min_eigen_val_into 3/3", || {
            let mut d = img::<f32>();
            let p = TensorParams::new(3, 3);
            Ok(Box::new(move |f: &Frames, t| {
                Ok(corners::corner_min_eigen_val_into(
                    f.gray[t].as_ref(),
                    d.as_mut(),
                    &p,
                )?)
            }))
        }),
        case(
            "segmentation Segmenter::mean_shift_into (80x60 view)",
            || {
                let mut seg = Segmenter::new();
                let mut out = Segmentation::placeholder();
                let p = MeanShiftParams::new(3, 8.0);
                Ok(Box::new(move |f: &Frames, t| {
                    let v = f.rgb[t].view(imaging::Rect::new(120, 90, 80, 60))?;
                    Ok(seg.mean_shift_into(v, &p, &mut out)?)
                }))
            },
        ),
        case("segmentation Segmenter::felzenszwalb_into", || {
            let mut seg = Segmenter::new();
            let mut out = Segmentation::placeholder();
            let p = FelzenszwalbParams::new(0.8, 300.0, 20);
            Ok(Box::new(move |f: &Frames, t| {
                Ok(seg.felzenszwalb_into(f.rgb[t].as_ref(), &p, &mut out)?)
            }))
        }),
        case("warp warp_into similarity bilinear", || {
            let mut d = img::<u8>();
            let s = imaging::warp::Similarity::about(W as f64 / 2.0, H as f64 / 2.0, 1.1, 0.1);
            Ok(Box::new(move |f: &Frames, t| {
                Ok(imaging::warp::warp_into(
                    f.gray[t].as_ref(),
                    d.as_mut(),
                    &s,
                    imaging::sample::Interpolation::Bilinear,
                    imaging::warp::WarpBorder::Replicate,
                )?)
            }))
        }),
        // The image shrunk into a trapezoid inside the output: the margins
        // map outside the source, so rows mix groups with shuffled taps,
        // gathered groups with border lanes, and groups wholly outside the
        // constant border.
        case(
            "warp warp_into homography bilinear, constant border",
            || {
                let mut d = img::<u8>();
                let hm = imaging::warp::Homography::new([
                    [0.8, 0.05, 20.0],
                    [-0.03, 0.8, 15.0],
                    [4.0e-4, -2.0e-4, 1.0],
                ]);
                Ok(Box::new(move |f: &Frames, t| {
                    Ok(imaging::warp::warp_into(
                        f.gray[t].as_ref(),
                        d.as_mut(),
                        &hm,
                        imaging::sample::Interpolation::Bilinear,
                        imaging::warp::WarpBorder::Constant(0),
                    )?)
                }))
            },
        ),
        case("warp remap_into bilinear", || {
            let mut d = img::<u8>();
            let mx = Image::<f32>::from_fn(W, H, |x, y| x as f32 + 0.3 + (y % 3) as f32)?;
            let my = Image::<f32>::from_fn(W, H, |x, y| y as f32 - 0.6 + (x % 2) as f32)?;
            Ok(Box::new(move |f: &Frames, t| {
                Ok(imaging::warp::remap_into(
                    f.gray[t].as_ref(),
                    d.as_mut(),
                    mx.as_ref(),
                    my.as_ref(),
                    imaging::sample::Interpolation::Bilinear,
                    imaging::warp::WarpBorder::Constant(0),
                )?)
            }))
        }),
        case("resize resize_bilinear_into 0.6x", || {
            let mut d = Image::<Rgb8>::new(W * 3 / 5, H * 3 / 5)?;
            Ok(Box::new(move |f: &Frames, t| {
                Ok(imaging::resize::resize_bilinear_into(
                    f.rgb[t].as_ref(),
                    d.as_mut(),
                )?)
            }))
        }),
        case("histogram histogram_accumulate rgb 8x8x8", || {
            let b = imaging::histogram::Binning::rgb([8, 8, 8])?;
            let mut h = imaging::histogram::Histogram::zeros(&b.shape())?;
            Ok(Box::new(move |f: &Frames, t| {
                h.values_mut().fill(0.0);
                Ok(imaging::histogram::histogram_accumulate(
                    f.rgb[t].as_ref(),
                    &b,
                    None,
                    &mut h,
                )?)
            }))
        }),
        case("histogram back_project_into + back_project_u8_into", || {
            let b = imaging::histogram::Binning::rgb([8, 8, 8])?;
            let h = imaging::histogram::histogram(frames().rgb[0].as_ref(), &b, None)?;
            let (mut d, mut d8) = (img::<f32>(), img::<u8>());
            Ok(Box::new(move |f: &Frames, t| {
                imaging::histogram::back_project_into(f.rgb[t].as_ref(), &b, &h, 0.01, d.as_mut())?;
                Ok(imaging::histogram::back_project_u8_into(
                    f.rgb[t].as_ref(),
                    &b,
                    &h,
                    0.01,
                    d8.as_mut(),
                )?)
            }))
        }),
        case("histogram kernel_weighted_histogram_into", || {
            let b = imaging::histogram::Binning::rgb([16, 16, 16])?;
            let mut h = imaging::histogram::Histogram::zeros(&b.shape())?;
            let win = imaging::histogram::KernelWindow::new(40.0, 30.0, 20.0, 15.0)?;
            Ok(Box::new(move |f: &Frames, t| {
                Ok(imaging::histogram::kernel_weighted_histogram_into(
                    f.rgb[t].as_ref(),
                    &b,
                    &win,
                    &mut h,
                )?)
            }))
        }),
        case("integral IntegralImage::compute", || {
            let mut ii = imaging::integral::IntegralImage::new();
            Ok(Box::new(move |f: &Frames, t| {
                Ok(ii.compute(f.gray[t].as_ref())?)
            }))
        }),
        case("integral integral_into + integral_sq_into", || {
            let mut sum = Image::<u32>::new(W + 1, H + 1)?;
            let mut sq = Image::<f64>::new(W + 1, H + 1)?;
            Ok(Box::new(move |f: &Frames, t| {
                imaging::integral::integral_into(f.gray[t].as_ref(), sum.as_mut())?;
                Ok(imaging::integral::integral_sq_into(
                    f.gray[t].as_ref(),
                    sq.as_mut(),
                )?)
            }))
        }),
    ]
}

/// Per-frame estimation steps: a Kalman step, a Condensation step and a
/// multi-target tracker frame (`pursuit mot`'s loop) with 50 targets
/// jittering about fixed places (so that running the frames backwards is
/// the same scene: the track list keeps the size it grew to).
fn estimation_cases() -> Vec<Case> {
    use estimation::SplitMix64;
    use estimation::kalman::{ConstantVelocity2D, KalmanFilter};
    use estimation::mot::{BBox, Detection, MultiTracker, TrackerConfig};
    use estimation::particle::{ParticleFilter, Resampling};
    let dets = || -> Vec<Vec<Detection>> {
        let mut rng = SplitMix64::new(1);
        (0..WARMUP + FRAMES)
            .map(|_| {
                (0..50)
                    .map(|k| {
                        let (x, y) = ((k % 10) as f64 * 150.0, (k / 10) as f64 * 200.0);
                        let b = BBox::new(
                            x + rng.gaussian(0.0, 2.0),
                            y + rng.gaussian(0.0, 2.0),
                            40.0,
                            100.0,
                        );
                        Detection {
                            bbox: b,
                            score: 0.9,
                        }
                    })
                    .collect()
            })
            .collect()
    };
    let mut cases = vec![
        case("estimation KalmanFilter step", || {
            let m = ConstantVelocity2D::new(1.0, 0.1);
            let mut kf: KalmanFilter<4, 2> =
                KalmanFilter::from_model(&m, 1.0, nalgebra::Vector4::zeros(), 10.0, 1.0);
            Ok(Box::new(move |_: &Frames, t| {
                Ok(kf.step(Some(&nalgebra::Vector2::new(t as f64, 0.5 * t as f64)))?)
            }))
        }),
        case("estimation ParticleFilter step 1000", || {
            let start: Vec<f64> = (0..1000).map(|i| i as f64 / 100.0).collect();
            let mut pf = ParticleFilter::new(start, Resampling::Systematic, 7)?;
            Ok(Box::new(move |_: &Frames, t| {
                let z = (t % 7) as f64;
                pf.step(
                    |s, r| s + r.gaussian(0.0, 0.5),
                    |s| (-(s - z) * (s - z)).exp(),
                )?;
                Ok(())
            }))
        }),
    ];
    for name in ["sort", "pursuit"] {
        let d = dets();
        cases.push(case(
            &format!("estimation MultiTracker::update_into {name} 50 targets"),
            move || {
                let mut tr = MultiTracker::new(TrackerConfig::by_name(name)?)?;
                let mut out = Vec::new();
                let d = d.clone();
                Ok(Box::new(move |_: &Frames, t| {
                    Ok(tr.update_into(&d[t], &mut out)?)
                }))
            },
        ));
    }
    cases
}

#[test]
fn estimation_steps_do_not_allocate_per_frame() {
    check(estimation_cases());
}

/// Every dense-flow method of `flow::dense::registry` on consecutive frames,
/// warm-started from the previous pair's flow as `pursuit flow --input SEQ
/// --warm` runs them. Iteration counts are cut (`iterations`, `warps`) to
/// keep the debug-build test fast: the buffers a call touches do not depend
/// on them. Each method moves its flow between pyramid levels with
/// `imaging::resize::resize_bilinear_into`; TV-L1 also runs the f32 median;
/// DIS runs its search, densification and variational refinement.
fn dense_flow_cases() -> Vec<Case> {
    /// (method, reduced settings)
    type Light = (&'static str, &'static [(&'static str, &'static str)]);
    let light: [Light; 6] = [
        ("horn-schunck", &[("iterations", "5"), ("warps", "1")]),
        ("lucas-kanade", &[("iterations", "1")]),
        ("farneback", &[("iterations", "2")]),
        ("tvl1", &[("iterations", "3"), ("warps", "1")]),
        // the OpenCV-like preset (search from scale 1, refinement at every
        // scale, the flow upsampled to full size) and the full-resolution
        // one with two linearisations
        ("dis", &[("iterations", "4"), ("refine_iterations", "1")]),
        (
            "dis",
            &[
                ("preset", "accurate"),
                ("iterations", "4"),
                ("refine_iterations", "1"),
                ("warps", "2"),
            ],
        ),
    ];
    light
        .into_iter()
        .map(|(name, set)| {
            case(
                &format!("flow {name} compute_into (warm start)"),
                move || {
                    let set: Vec<(String, String)> = set
                        .iter()
                        .map(|(k, v)| (k.to_string(), v.to_string()))
                        .collect();
                    let mut m = flow::dense::registry::by_name(name, &set)?;
                    let (mut out, mut last) = (img::<[f32; 2]>(), img::<[f32; 2]>());
                    Ok(Box::new(move |f: &Frames, t| {
                        let next = &f.gray[(t + 1) % f.gray.len()];
                        m.compute_into(
                            f.gray[t].as_ref(),
                            next.as_ref(),
                            Some(last.as_ref()),
                            out.as_mut(),
                        )?;
                        std::mem::swap(&mut out, &mut last);
                        Ok(())
                    }))
                },
            )
        })
        .collect()
}

/// `bin = 255 where gray > 128, else 0`: a frame-dependent binary mask for
/// the region kernels.
fn binarise(gray: imaging::ImageRef<'_, u8>, bin: &mut Image<u8>) {
    for (y, row) in bin.as_mut().rows_mut().enumerate() {
        for (d, &s) in row.iter_mut().zip(gray.row(y)) {
            *d = if s > 128 { 255 } else { 0 };
        }
    }
}

// ------------------------------------------------------------ measuring

/// Runs `case` in a fresh `threads`-thread pool: build, [`WARMUP`] frames,
/// then [`FRAMES`] measured frames. Returns the allocations + reallocations
/// of the measured frames.
fn measure(case: &Case, threads: usize) -> Result<(u64, u64), String> {
    let f = frames();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    // Every worker is up (its start-up allocations done) and counted from now on.
    pool.broadcast(|_| COUNTED.with(|c| c.set(true)));
    let r = pool.install(|| -> Result<(u64, u64), String> {
        let err = |t: usize, e: Box<dyn Error>| format!("frame {t}: {e}");
        let mut step = (case.make)().map_err(|e| format!("setup: {e}"))?;
        for t in 0..WARMUP + FRAMES {
            step(f, t).map_err(|e| err(t, e))?;
        }
        COUNTED.with(|c| c.set(true));
        // Up to WINDOWS measured windows, alternately backwards and
        // forwards (consecutive frames stay one step apart); the first
        // clean window ends it. An allocation per frame shows in every
        // window; a one-off growth (a rayon worker that first took part
        // in a loop late, a deque that grew once) only in one.
        let mut first = (0, 0);
        for w in 0..WINDOWS {
            let (a0, r0) = counts();
            if w % 2 == 0 {
                for t in (WARMUP - 1..WARMUP + FRAMES - 1).rev() {
                    step(f, t).map_err(|e| err(t, e))?;
                }
            } else {
                for t in WARMUP..WARMUP + FRAMES {
                    step(f, t).map_err(|e| err(t, e))?;
                }
            }
            let (a1, r1) = counts();
            let got = (a1 - a0, r1 - r0);
            if w == 0 {
                first = got;
            }
            if got == (0, 0) {
                if w > 0 {
                    eprintln!(
                        "  (one-off growth in window 1: {} + {}, then a clean window {})",
                        first.0,
                        first.1,
                        w + 1
                    );
                }
                first = got;
                break;
            }
        }
        COUNTED.with(|c| c.set(false));
        drop(step);
        Ok(first)
    });
    pool.broadcast(|_| COUNTED.with(|c| c.set(false)));
    r
}

/// Measures every case at 1 and 2 threads; fails naming each case over its
/// budget with its counts.
fn check(cases: Vec<Case>) {
    let _guard = MEASURE.lock().unwrap_or_else(|e| e.into_inner());
    frames(); // rendered before anything is measured
    let mut failures = Vec::new();
    for c in &cases {
        for threads in [1, 2] {
            let which = format!(
                "{} ({threads} thread{})",
                c.name,
                if threads == 1 { "" } else { "s" }
            );
            let m = measure(c, threads);
            // The table of counts (shown with `--nocapture`), printed
            // outside the measured frames.
            if let Ok((allocs, reallocs)) = m {
                eprintln!("{which}: {allocs} allocations + {reallocs} reallocations");
            }
            match m {
                Ok((0, 0)) => {}
                Ok((allocs, reallocs)) => failures.push(format!(
                    "{which}: {allocs} allocations + {reallocs} reallocations over {FRAMES} frames (and in each of {WINDOWS} windows), expected none"
                )),
                Err(e) => failures.push(format!("{which}: {e}")),
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} measurements allocate in steady state:\n  {}",
        failures.len(),
        2 * cases.len(),
        failures.join("\n  ")
    );
}

#[test]
fn detectors_do_not_allocate_per_frame() {
    let mut cases = detector_cases();
    assert_eq!(cases.len(), registry::methods().len());
    cases.push(jitter_case());
    check(cases);
}

/// Every tracker of `appearance::registry` with its defaults, initialised
/// on a box of the scene's first frame and updated with every frame, as
/// `pursuit track` runs them.
fn tracker_cases() -> Vec<Case> {
    appearance::registry::trackers()
        .iter()
        .map(|info| {
            let name = info.name;
            case(&format!("track {name} update"), move || {
                let mut t = appearance::registry::by_name(name, &[])?;
                t.init(
                    frames().rgb[0].as_ref(),
                    imaging::BoxF::new(140.0, 100.0, 40.0, 30.0),
                )?;
                Ok(Box::new(move |f: &Frames, i| {
                    t.update(f.rgb[i].as_ref())?;
                    Ok(())
                }))
            })
        })
        .chain(["kalman", "particle"].into_iter().map(|kind| {
            // `pursuit track --filter`: the motion filter around a tracker
            case(&format!("track mosse --filter {kind} update"), move || {
                let inner = appearance::registry::by_name("mosse", &[])?;
                let params = appearance::FilterParams::new(kind.parse()?);
                let mut t = appearance::Filtered::new(inner, params)?;
                appearance::Tracker::init(
                    &mut t,
                    frames().rgb[0].as_ref(),
                    imaging::BoxF::new(140.0, 100.0, 40.0, 30.0),
                )?;
                Ok(Box::new(move |f: &Frames, i| {
                    appearance::Tracker::update(&mut t, f.rgb[i].as_ref())?;
                    Ok(())
                }))
            })
        }))
        .collect()
}

#[test]
fn trackers_do_not_allocate_per_frame() {
    let cases = tracker_cases();
    assert_eq!(cases.len(), appearance::registry::trackers().len() + 2);
    check(cases);
}

#[test]
fn kernels_do_not_allocate_per_frame() {
    check(kernel_cases());
}

/// The counter itself: a step that allocates once per frame is caught, with
/// the case's name and its count in the message.
#[test]
fn an_allocating_step_fails_with_its_name_and_count() {
    let leaky = case("leaky", || {
        let mut keep: Vec<Vec<u8>> = Vec::with_capacity(2 * (WARMUP + FRAMES));
        Ok(Box::new(move |_: &Frames, t| {
            keep.push(vec![t as u8; 16]);
            Ok(())
        }))
    });
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| check(vec![leaky])));
    let msg = r.expect_err("a per-frame allocation must fail the check");
    let msg = msg.downcast_ref::<String>().cloned().unwrap_or_default();
    assert!(
        msg.contains(&format!(
            "leaky (1 thread): {FRAMES} allocations + 0 reallocations"
        )),
        "{msg}"
    );
}

/// Sparse flow (issue 9): a pyramidal Lucas-Kanade stream, each frame
/// pushed once (pyramid + gradients into the workspace's buffers) and a
/// grid of 300 points tracked from the previous frame, forward and back.
fn sparse_flow_cases() -> Vec<Case> {
    use flow::sparse::{LkParams, PyramidLk, SparseFlow, TrackedPoint};
    vec![
        case(
            "flow PyramidLk push_frame + track_into + track_backward_into (300 points)",
            || {
                let mut lk = PyramidLk::new(LkParams::default())?;
                let pts: Vec<imaging::Point2> = (0..300)
                    .map(|k| {
                        imaging::Point2::new(
                            12.0 + (k % 20) as f32 * 14.7,
                            12.0 + (k / 20) as f32 * 14.1,
                        )
                    })
                    .collect();
                let mut fwd: Vec<TrackedPoint> = Vec::new();
                let mut back: Vec<TrackedPoint> = Vec::new();
                let mut moved: Vec<imaging::Point2> = Vec::new();
                Ok(Box::new(move |f: &Frames, t| {
                    lk.push_frame(f.gray[t].as_ref())?;
                    if lk.frames() >= 2 {
                        lk.track_into(&pts, None, &mut fwd)?;
                        moved.clear();
                        moved.extend(fwd.iter().map(|p| p.pt));
                        lk.track_backward_into(&moved, None, &mut back)?;
                    }
                    Ok(())
                }))
            },
        ),
        // As `pursuit points` runs it: each frame pushed, then the tracklets
        // that ended in it drained (their lives summed, as a caller keeping
        // statistics would).
        case(
            "flow KltTracker::push_frame + drain_finished (defaults)",
            || {
                let mut klt = flow::sparse::KltTracker::new(flow::sparse::KltParams::default())?;
                let mut lives = 0usize;
                Ok(Box::new(move |f: &Frames, t| {
                    klt.push_frame(f.gray[t].as_ref())?;
                    lives += klt.drain_finished().map(|tr| tr.life()).sum::<usize>();
                    std::hint::black_box(lives);
                    Ok(())
                }))
            },
        ),
    ]
}

#[test]
fn sparse_flow_does_not_allocate_per_frame() {
    check(sparse_flow_cases());
}

#[test]
fn dense_flow_does_not_allocate_per_frame() {
    check(dense_flow_cases());
}

/// recognize-track (issue 12): the framework's per-frame step (spots,
/// perceptron, eq 28, eq 7, the predictive decision, presence control, the
/// id image), the thesis configuration and the best variant (dense-flow
/// motion), trained on frame 0 with a box of the scene as the object.
fn recognize_track_cases() -> Vec<Case> {
    use recognize_track::Variant;
    [
        Variant::Thesis,
        Variant::Kalman,
        Variant::BoxSeed,
        Variant::Best,
    ]
    .into_iter()
    .map(|v| {
        case(&format!("recognize-track {} step", v.name()), move || {
            let f = frames();
            let m0 = Image::<u16>::from_fn(W, H, |x, y| {
                u16::from((100..180).contains(&x) && (80..160).contains(&y))
            })?;
            let mut rt = v.build(&[(f.rgb[0].as_ref(), m0.as_ref())], &[1], 0)?;
            rt.init(f.rgb[0].as_ref(), m0.as_ref())?;
            Ok(Box::new(move |f: &Frames, t| {
                rt.step(f.rgb[t].as_ref())?;
                Ok(())
            }))
        })
    })
    .chain(std::iter::once(case(
        "recognize-track best at work factor 2 (downscale, step, upscale)",
        || {
            use recognize_track::work::{downscale_frame_into, downscale_ids_into};
            let f = frames();
            let m0 = Image::<u16>::from_fn(W, H, |x, y| {
                u16::from((100..180).contains(&x) && (80..160).contains(&y))
            })?;
            let (mut sf, mut sm) = (Image::new(1, 1)?, Image::new(1, 1)?);
            downscale_frame_into(f.rgb[0].as_ref(), 2, &mut sf)?;
            downscale_ids_into(m0.as_ref(), 2, &mut sm)?;
            let mut rt = recognize_track::Variant::Best
                .build(&[(sf.as_ref(), sm.as_ref())], &[1], 0)?
                .with_work_factor(2)?;
            rt.init(f.rgb[0].as_ref(), m0.as_ref())?;
            Ok(Box::new(move |f: &Frames, t| {
                rt.step(f.rgb[t].as_ref())?;
                Ok(())
            }))
        },
    )))
    .collect()
}

#[test]
fn recognize_track_does_not_allocate_per_frame() {
    check(recognize_track_cases());
}
