//! Segmentation against ground truth on synthetic images of flat coloured
//! regions (discs, rectangles, a triangle) plus seeded Gaussian noise: the
//! behaviour the Felzenszwalb-Huttenlocher paper shows (regions recovered,
//! larger k -> fewer regions) and mean-shift's smoothing of flat regions.

use imaging::segmentation::metrics::{
    achievable_segmentation_accuracy, boundary_map, boundary_recall, region_count,
    undersegmentation_error,
};
use imaging::segmentation::{
    FelzenszwalbParams, MeanShiftColor, MeanShiftParams, felzenszwalb, mean_shift_filter,
    mean_shift_segment,
};
use imaging::{Image, Rgb8};

/// xorshift64* + Box-Muller: seeded standard normals.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

const COLOURS: [[f64; 3]; 6] = [
    [60.0, 90.0, 150.0],  // background
    [210.0, 60.0, 50.0],  // disc
    [60.0, 200.0, 90.0],  // rectangle
    [230.0, 220.0, 60.0], // triangle
    [140.0, 60.0, 200.0], // small disc
    [20.0, 30.0, 40.0],   // bar
];

/// 160x120 image of six flat regions and its ground-truth labels.
fn scene(noise: f64, seed: u64) -> (Image<Rgb8>, Image<u32>) {
    let (w, h) = (160usize, 120usize);
    let gt = Image::<u32>::from_fn(w, h, |x, y| {
        let (xf, yf) = (x as f64, y as f64);
        if (xf - 45.0).powi(2) + (yf - 50.0).powi(2) < 30.0f64.powi(2) {
            1
        } else if (95..145).contains(&x) && (15..70).contains(&y) {
            2
        } else if (xf - 120.0).powi(2) + (yf - 98.0).powi(2) < 12.0f64.powi(2) {
            4 // a disc inside the triangle
        } else if y > 80 && xf - 20.0 > (120.0 - yf) * 2.0 && x < 155 {
            3
        } else if (5..15).contains(&x) && (10..110).contains(&y) {
            5
        } else {
            0
        }
    })
    .unwrap();
    let mut rng = Rng(seed);
    let mut data = Vec::with_capacity(w * h);
    for &l in gt.as_slice() {
        let c = COLOURS[l as usize];
        data.push([0, 1, 2].map(|k| (c[k] + noise * rng.normal()).round().clamp(0.0, 255.0) as u8));
    }
    let img = Image::from_vec(w, h, data).unwrap();
    (img, gt)
}

#[test]
fn felzenszwalb_recovers_flat_regions() {
    let (img, gt) = scene(10.0, 1);
    let seg = felzenszwalb(img.as_ref(), &FelzenszwalbParams::new(0.8, 300.0, 50)).unwrap();
    let br = boundary_recall(seg.labels.as_ref(), gt.as_ref(), 2).unwrap();
    let ue = undersegmentation_error(seg.labels.as_ref(), gt.as_ref()).unwrap();
    let asa = achievable_segmentation_accuracy(seg.labels.as_ref(), gt.as_ref()).unwrap();
    let n = seg.len();
    println!("FH: regions {n}, boundary recall {br:.4}, UE {ue:.4}, ASA {asa:.4}");
    // Colour steps between regions are >= 90 RGB units, while the smoothed
    // noise (sigma 10 per channel, Gaussian 0.8 -> about 3.5) makes inner
    // edges about 8: no region can leak (UE small), and every true boundary
    // is a region boundary (recall near 1, tolerance 2 px covers the
    // blurred 1-2 px transition). FH over-segments large noisy regions
    // (that costs neither UE nor recall); min_size 50 removes specks, so
    // the count stays within 4x the 6 true regions.
    assert!(br >= 0.95, "boundary recall {br}");
    assert!(ue <= 0.02, "under-segmentation error {ue}");
    assert!(asa >= 0.98, "ASA {asa}");
    assert!((6..=24).contains(&n), "{n} regions");
}

#[test]
fn larger_k_gives_fewer_regions() {
    let (img, _) = scene(10.0, 2);
    let counts: Vec<usize> = [2.0f32, 8.0, 32.0, 128.0, 512.0, 8192.0, 65536.0]
        .iter()
        .map(|&k| {
            felzenszwalb(img.as_ref(), &FelzenszwalbParams::new(0.8, k, 1))
                .unwrap()
                .len()
        })
        .collect();
    println!("regions over k sweep: {counts:?}");
    assert!(
        counts.windows(2).all(|w| w[1] < w[0]),
        "not strictly decreasing: {counts:?}"
    );
}

#[test]
fn min_size_is_respected() {
    let (img, _) = scene(25.0, 3);
    for min in [1usize, 10, 100, 1000] {
        let seg = felzenszwalb(img.as_ref(), &FelzenszwalbParams::new(0.8, 50.0, min)).unwrap();
        let smallest = seg.regions.iter().map(|r| r.size).min().unwrap();
        assert!(smallest >= min, "min_size {min}: region of {smallest}");
    }
}

/// Population variance of each GT region's pixels away from boundaries
/// (3 px), summed over channels, averaged over regions.
fn inner_variance(img: &Image<Rgb8>, gt: &Image<u32>) -> f64 {
    let b = boundary_map(gt.as_ref());
    let (w, h) = gt.dims();
    let near = |x: usize, y: usize| {
        (y.saturating_sub(3)..(y + 4).min(h))
            .any(|yy| (x.saturating_sub(3)..(x + 4).min(w)).any(|xx| b.get(xx, yy) != 0))
    };
    let mut sums = [[0f64; 7]; 6];
    for y in 0..h {
        for x in 0..w {
            if near(x, y) {
                continue;
            }
            let s = &mut sums[gt.get(x, y) as usize];
            let p = img.get(x, y);
            for k in 0..3 {
                s[k] += p[k] as f64;
                s[3 + k] += (p[k] as f64).powi(2);
            }
            s[6] += 1.0;
        }
    }
    let vars: Vec<f64> = sums
        .iter()
        .filter(|s| s[6] > 0.0)
        .map(|s| {
            (0..3)
                .map(|k| s[3 + k] / s[6] - (s[k] / s[6]).powi(2))
                .sum::<f64>()
        })
        .collect();
    vars.iter().sum::<f64>() / vars.len() as f64
}

#[test]
fn mean_shift_flattens_flat_regions() {
    let (img, gt) = scene(10.0, 4);
    let before = inner_variance(&img, &gt);
    let p = MeanShiftParams::new(5, 30.0).with_color(MeanShiftColor::Rgb);
    let out = mean_shift_filter(img.as_ref(), &p).unwrap();
    let after = inner_variance(&out, &gt);
    println!("inner variance before {before:.1}, after {after:.2}");
    // Noise variance 3 * 100 = 300. Each mode is the mean of ~100 window
    // pixels of the same region (colour ball 30 > 3 noise sigmas of the
    // 3-channel distance ~ 17), so its variance is ~300/100; require 20x.
    assert!(before > 250.0);
    assert!(after * 20.0 < before, "variance {before} -> {after}");
}

#[test]
fn mean_shift_segmentation_recovers_regions() {
    let (img, gt) = scene(8.0, 5);
    for color in [MeanShiftColor::Rgb, MeanShiftColor::Luv] {
        let hr = if color == MeanShiftColor::Rgb {
            30.0
        } else {
            20.0
        };
        let p = MeanShiftParams::new(6, hr)
            .with_color(color)
            .with_min_size(50);
        let seg = mean_shift_segment(img.as_ref(), &p).unwrap();
        let br = boundary_recall(seg.labels.as_ref(), gt.as_ref(), 2).unwrap();
        let ue = undersegmentation_error(seg.labels.as_ref(), gt.as_ref()).unwrap();
        let n = region_count(seg.labels.as_ref());
        println!("mean shift {color:?}: regions {n}, boundary recall {br:.4}, UE {ue:.4}");
        assert!(br >= 0.95, "{color:?} recall {br}");
        assert!(ue <= 0.03, "{color:?} UE {ue}");
        assert!((6..=15).contains(&n), "{color:?} {n} regions");
    }
}
