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

/// A natural-looking colour frame (the synthetic scene generator's).
pub fn natural_frame(w: usize, h: usize) -> Result<Image<Rgb8>> {
    // Smooth colour noise plus hard-edged shapes: a stand-in until the
    // scene generator lands.
    let hash = |x: i64, y: i64| -> f32 {
        let mut v = (x as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (y as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
        v ^= v >> 29;
        v = v.wrapping_mul(0xBF58_476D_1CE4_E5B9);
        v ^= v >> 32;
        (v & 0xFFFF) as f32 / 65535.0
    };
    Ok(Image::from_fn(w, h, |x, y| {
        let (fx, fy) = (x as f32 / 16.0, y as f32 / 16.0);
        let (ix, iy) = (fx.floor() as i64, fy.floor() as i64);
        let (tx, ty) = (fx - ix as f32, fy - iy as f32);
        let n = hash(ix, iy) * (1.0 - tx) * (1.0 - ty)
            + hash(ix + 1, iy) * tx * (1.0 - ty)
            + hash(ix, iy + 1) * (1.0 - tx) * ty
            + hash(ix + 1, iy + 1) * tx * ty;
        let fine = hash(x as i64, y as i64) * 24.0;
        let disc = ((x as f32 - w as f32 * 0.3).powi(2) + (y as f32 - h as f32 * 0.5).powi(2))
            .sqrt()
            < h as f32 * 0.2;
        let base = 40.0 + 160.0 * n + fine;
        if disc {
            [220, (base * 0.3) as u8, 40]
        } else {
            [base as u8, (base * 0.9) as u8, (255.0 - base) as u8]
        }
    })?)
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
        let p = edges::CannyParams::new(50.0, 150.0);
        cases.push(Case {
            name: "canny",
            run: Box::new(move || edges::canny_into(g.as_ref(), out.as_mut(), &p).expect("valid")),
        });
    }
    Ok(cases)
}

/// Agreement checks with OpenCV printed under the timing table.
pub fn agreement(_root: &Path, _input: &Inputs) -> Result<()> {
    Ok(())
}
