//! The optimised kernels against their plain references, and the parallel
//! paths against the sequential ones (bit-identical at any thread count).

use flow::dense::horn_schunck::reference::horn_schunck_single;
use flow::dense::{DenseFlow, HornSchunck, HornSchunckParams, registry};
use imaging::Image;

fn pattern(w: usize, h: usize, dx: f32, dy: f32) -> Image<u8> {
    Image::from_fn(w, h, |x, y| {
        let (x, y) = (x as f32 - dx, y as f32 - dy);
        (128.0 + 50.0 * (x * 0.21).sin() * (y * 0.17).cos() + 30.0 * ((x + y) * 0.09).sin()) as u8
    })
    .unwrap()
}

/// The row kernel of the single-scale relaxation equals the per-pixel
/// transcription of eq. 16.14 (same derivative rule, no smoothing): f32
/// sums in a different order differ by a few ulps per sweep, so 1e-4 px
/// after 50 sweeps.
#[test]
fn single_scale_horn_schunck_matches_the_reference() {
    let (a, b) = (pattern(40, 30, 0.0, 0.0), pattern(40, 30, 0.4, 0.2));
    let mut p = HornSchunckParams::single_scale();
    p.sigma = 0.0;
    p.iterations = 50;
    p.lambda = 7.0;
    let mut hs = HornSchunck::new(p).unwrap();
    let fast = hs.compute(a.as_ref(), b.as_ref()).unwrap();
    let slow = horn_schunck_single(a.as_ref(), b.as_ref(), 7.0, 50);
    let worst = fast
        .as_slice()
        .iter()
        .zip(slow.as_slice())
        .map(|(f, s)| (f[0] - s[0]).abs().max((f[1] - s[1]).abs()))
        .fold(0f32, f32::max);
    assert!(worst < 1e-4, "max difference {worst}");
    assert_eq!(hs.last_iterations(), 50);
}

/// The spec's stop: with epsilon above the first sweep's summed error the
/// relaxation stops after one sweep.
#[test]
fn epsilon_stops_the_relaxation() {
    let (a, b) = (pattern(40, 30, 0.0, 0.0), pattern(40, 30, 0.4, 0.2));
    let mut p = HornSchunckParams::single_scale();
    p.epsilon = 1e12;
    let mut hs = HornSchunck::new(p).unwrap();
    hs.compute(a.as_ref(), b.as_ref()).unwrap();
    assert_eq!(hs.last_iterations(), 1);
    p.epsilon = 0.0;
    let mut hs = HornSchunck::new(p).unwrap();
    hs.compute(a.as_ref(), b.as_ref()).unwrap();
    assert_eq!(hs.last_iterations(), p.iterations);
}

/// Every method gives the same bits with 1 and 2 threads, on frames large
/// enough (200x120) that the row-parallel paths run.
#[test]
fn parallel_results_equal_sequential_results() {
    let (a, b) = (pattern(200, 120, 0.0, 0.0), pattern(200, 120, 1.3, -0.6));
    for m in registry::methods() {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                registry::by_name(m.name, &[])
                    .unwrap()
                    .compute(a.as_ref(), b.as_ref())
                    .unwrap()
            })
        };
        let (one, two) = (run(1), run(2));
        assert!(
            one.as_slice() == two.as_slice(),
            "{}: 1 and 2 threads differ",
            m.name
        );
    }
}

/// Warm start: starting from the true flow of a pure translation, one
/// single-scale pass stays near it, nearer than the pass from zero.
#[test]
fn warm_start_from_the_previous_flow_is_used() {
    let (a, b) = (pattern(64, 48, 0.0, 0.0), pattern(64, 48, 2.0, 0.0));
    let init = Image::<[f32; 2]>::filled(64, 48, [2.0, 0.0]).unwrap();
    let mut p = HornSchunckParams::single_scale();
    p.iterations = 20;
    let mut hs = HornSchunck::new(p).unwrap();
    let mut out = Image::<[f32; 2]>::new(64, 48).unwrap();
    hs.compute_into(a.as_ref(), b.as_ref(), Some(init.as_ref()), out.as_mut())
        .unwrap();
    let warm = out.get(32, 24);
    let cold = hs.compute(a.as_ref(), b.as_ref()).unwrap().get(32, 24);
    // 2 px strains the single-scale linearisation from zero (it measured
    // 1.72 here), not the one about the warm start
    assert!((warm[0] - 2.0).abs() < 0.1, "warm {warm:?}");
    assert!(
        (warm[0] - 2.0).abs() < 0.5 * (cold[0] - 2.0).abs(),
        "warm {warm:?} cold {cold:?}"
    );
}

/// Every registered method gives the same field on the portable and the
/// AVX2 builds of its kernels (bit for bit: the builds run the same
/// operations in the same order).
#[test]
fn portable_and_avx2_builds_agree() {
    let (a, b) = (pattern(96, 72, 0.0, 0.0), pattern(96, 72, 1.3, -0.7));
    for m in flow::dense::registry::methods() {
        let run = |portable: bool| {
            let _g = portable.then(|| imaging::simd::force(imaging::simd::Path::Portable));
            let mut method = flow::dense::registry::by_name(m.name, &[]).unwrap();
            method.compute(a.as_ref(), b.as_ref()).unwrap()
        };
        let (p, f) = (run(true), run(false));
        assert_eq!(p.as_slice(), f.as_slice(), "{}", m.name);
    }
}
