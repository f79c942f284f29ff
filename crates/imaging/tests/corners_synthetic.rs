//! Geometry of the detectors on scenes rendered here with known corners:
//! anti-aliased checkerboards at a sub-pixel offset, polygons, a disk, and
//! repeatability under a 5 degree rotation with noise.

use imaging::corners::*;
use imaging::{Image, Point2};

/// Anti-aliased rendering of an indicator-like scene `f(x, y) in [0, 1]`
/// (pixel centres at integers) by 8x8 supersampling, mapped to `lo..hi`.
fn render(w: usize, h: usize, lo: f32, hi: f32, f: impl Fn(f32, f32) -> f32) -> Image<u8> {
    const S: usize = 8;
    Image::from_fn(w, h, |x, y| {
        let mut acc = 0.0;
        for j in 0..S {
            for i in 0..S {
                let sx = x as f32 - 0.5 + (i as f32 + 0.5) / S as f32;
                let sy = y as f32 - 0.5 + (j as f32 + 0.5) / S as f32;
                acc += f(sx, sy);
            }
        }
        (lo + (hi - lo) * acc / (S * S) as f32).round() as u8
    })
    .unwrap()
}

/// Deterministic Gaussian noise (xorshift + Box-Muller).
fn add_noise(img: &mut Image<u8>, sigma: f32, seed: u64) {
    let mut s = seed | 1;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f32 / (1u64 << 53) as f32
    };
    for v in img.as_mut_slice() {
        let (u1, u2) = (next().max(1e-7), next());
        let n = (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos() * sigma;
        *v = (*v as f32 + n).round().clamp(0.0, 255.0) as u8;
    }
}

fn nearest(p: &Point2, set: &[Point2]) -> f32 {
    set.iter()
        .map(|q| p.distance(q))
        .fold(f32::INFINITY, f32::min)
}

fn detect_refined(img: &Image<u8>, n: usize, q: f64, md: f64, harris: bool) -> Vec<Point2> {
    let mut p = GoodFeaturesParams::new(n, q, md);
    if harris {
        p = p.with_harris(0.04);
    }
    let mut pts = good_features_to_track(img.as_ref(), &p, None).unwrap();
    corner_sub_pix(
        img.as_ref(),
        &mut pts,
        &SubPixParams::new(4, 4).with_criteria(50, 1e-4),
    )
    .unwrap();
    pts
}

/// Checkerboard of 10 px squares offset by (0.3, 0.6): every inner corner
/// is found, and after refinement every detection lies within 0.5 px of a
/// true corner (both detectors).
#[test]
fn checkerboard_corners_within_half_pixel() {
    let (ox, oy, sq) = (0.3f32, 0.6f32, 10.0f32);
    let img = render(64, 56, 30.0, 220.0, |x, y| {
        let (i, j) = (
            ((x - ox) / sq).floor() as i64,
            ((y - oy) / sq).floor() as i64,
        );
        ((i + j).rem_euclid(2)) as f32
    });
    let mut truth = Vec::new();
    for j in 1..6 {
        for i in 1..7 {
            let p = Point2::new(ox + i as f32 * sq, oy + j as f32 * sq);
            if p.x > 4.0 && p.y > 4.0 && p.x < 59.0 && p.y < 51.0 {
                truth.push(p);
            }
        }
    }
    for harris in [false, true] {
        // Detections on the image border (edges meeting the frame) are not corners of the board.
        let pts: Vec<Point2> = detect_refined(&img, 100, 0.1, 5.0, harris)
            .into_iter()
            .filter(|p| p.x > 4.0 && p.y > 4.0 && p.x < 59.0 && p.y < 51.0)
            .collect();
        let worst_found = pts.iter().map(|p| nearest(p, &truth)).fold(0f32, f32::max);
        let worst_missed = truth.iter().map(|t| nearest(t, &pts)).fold(0f32, f32::max);
        println!(
            "checkerboard (harris={harris}): {} corners, worst error {worst_found:.3} px",
            pts.len()
        );
        assert!(
            worst_found <= 0.5,
            "a detection is {worst_found} px from any true corner"
        );
        assert!(
            worst_missed <= 0.5,
            "a true corner is {worst_missed} px from any detection"
        );
    }
}

/// Point-in-convex-polygon (counter-clockwise or clockwise vertices).
fn inside(poly: &[(f32, f32)], x: f32, y: f32) -> bool {
    let n = poly.len();
    let mut sign = 0.0f32;
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        let c = (b.0 - a.0) * (y - a.1) - (b.1 - a.1) * (x - a.0);
        if sign == 0.0 {
            sign = c.signum();
        } else if c * sign < 0.0 {
            return false;
        }
    }
    true
}

/// A quadrilateral and a triangle with vertex angles from 54 to 100
/// degrees: each vertex is detected within 0.5 px after refinement.
/// (The corner of a wedge is at the vertex; refinement converges to the
/// point where the two edge lines meet.)
#[test]
fn polygon_vertices_within_half_pixel() {
    let quad = [(12.3f32, 14.6f32), (41.2, 10.4), (45.7, 38.1), (15.8, 42.9)];
    let tri = [(56.4f32, 14.2f32), (88.1, 18.7), (71.3, 42.5)];
    let img = render(96, 56, 40.0, 210.0, |x, y| {
        (inside(&quad, x, y) || inside(&tri, x, y)) as u8 as f32
    });
    let pts = detect_refined(&img, 20, 0.05, 6.0, false);
    let truth: Vec<Point2> = quad
        .iter()
        .chain(&tri)
        .map(|&(x, y)| Point2::new(x, y))
        .collect();
    for t in &truth {
        let d = nearest(t, &pts);
        println!(
            "vertex ({:.1}, {:.1}): nearest detection {d:.3} px",
            t.x, t.y
        );
        assert!(d <= 0.5, "vertex {t:?} is {d} px from any detection");
    }
}

/// Repeatability: the strongest 60 corners of a textured scene, re-detected
/// after a 5 degree rotation about the image centre plus noise (sigma 3):
/// the fraction re-found within 1.5 px after mapping by the true rotation
/// is printed and must be at least 0.8.
#[test]
fn repeatability_under_rotation_and_noise() {
    let (w, h) = (120usize, 100usize);
    let (cx, cy) = (w as f32 / 2.0, h as f32 / 2.0);
    let scene = |x: f32, y: f32| {
        // Checkerboard of 13 px squares plus two rectangles and a triangle.
        let (i, j) = ((x / 13.0).floor() as i64, (y / 13.0).floor() as i64);
        let mut v = ((i + j).rem_euclid(2)) as f32 * 0.5;
        if inside(
            &[(20.0, 20.0), (50.0, 24.0), (47.0, 45.0), (22.0, 40.0)],
            x,
            y,
        ) {
            v = 1.0;
        }
        if inside(&[(70.0, 55.0), (100.0, 60.0), (80.0, 85.0)], x, y) {
            v = 0.8;
        }
        v
    };
    let at = |angle: f32, seed: u64| {
        let (s, c) = angle.to_radians().sin_cos();
        // Sample the scene through the inverse rotation.
        let mut img = render(w, h, 20.0, 230.0, |x, y| {
            let (dx, dy) = (x - cx, y - cy);
            scene(cx + c * dx + s * dy, cy - s * dx + c * dy)
        });
        add_noise(&mut img, 3.0, seed);
        img
    };
    let (a, b) = (at(0.0, 11), at(5.0, 12));
    let pa = detect_refined(&a, 60, 0.02, 6.0, false);
    let pb = detect_refined(&b, 120, 0.01, 3.0, false);
    let (s, c) = 5f32.to_radians().sin_cos();
    let margin = 8.0;
    let mut kept = 0;
    let mut hit = 0;
    for p in &pa {
        let (dx, dy) = (p.x - cx, p.y - cy);
        let q = Point2::new(cx + c * dx - s * dy, cy + s * dx + c * dy);
        if q.x < margin || q.y < margin || q.x > w as f32 - margin || q.y > h as f32 - margin {
            continue;
        }
        kept += 1;
        if nearest(&q, &pb) <= 1.5 {
            hit += 1;
        }
    }
    let rate = hit as f32 / kept as f32;
    println!("repeatability (5 deg, sigma 3): {hit}/{kept} = {rate:.3}");
    assert!(kept >= 30, "too few corners to measure ({kept})");
    assert!(rate >= 0.8, "repeatability {rate}");
}

/// Zuniga-Haralick returns the isophote curvature: on the edge of a
/// blurred disk (sigma 3) of radius 16 it is 1/16 in magnitude (within 15%), while
/// Kitchen-Rosenfeld is that times the gradient magnitude.
#[test]
fn curvature_on_a_disk() {
    let (c, r) = (32.0f32, 16.0f32);
    let disk = render(64, 64, 40.0, 200.0, |x, y| {
        ((x - c).hypot(y - c) < r) as u8 as f32
    });
    let blurred =
        imaging::filter::gaussian_blur(disk.as_ref(), &imaging::filter::GaussianParams::new(3.0))
            .unwrap();
    let zh = zuniga_haralick(
        blurred.as_ref(),
        &CurvatureParams::new(5).with_min_gradient(5.0),
    )
    .unwrap();
    let kr = kitchen_rosenfeld(
        blurred.as_ref(),
        &CurvatureParams::new(3).with_min_gradient(5.0),
    )
    .unwrap();
    let mut n = 0;
    for k in 0..16 {
        let t = k as f32 * std::f32::consts::TAU / 16.0;
        let (x, y) = (
            (c + r * t.cos()).round() as usize,
            (c + r * t.sin()).round() as usize,
        );
        let z = zh.get(x, y).abs();
        println!(
            "angle {k}: ZH {z:.4} (1/r = {:.4}), KR {:.3}",
            1.0 / r,
            kr.get(x, y)
        );
        assert!((z - 1.0 / r).abs() <= 0.15 / r, "ZH at angle {k}: {z}");
        let g = kr.get(x, y).abs();
        assert!(g > 5.0 / r * 0.5, "KR at angle {k}: {g}");
        n += 1;
    }
    assert_eq!(n, 16);
    // Far from the edge both are 0 (gradient below threshold).
    assert_eq!(zh.get(32, 32), 0.0);
    assert_eq!(kr.get(2, 2), 0.0);
}
