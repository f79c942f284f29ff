//! Linear and rank filters: separable correlation, Gaussian, box (mean) and
//! median, each with an explicit [`Border`](crate::Border) rule and OpenCV
//! parity where OpenCV defines the operation.

pub mod box_filter;
pub mod gaussian;
pub mod kernel;
pub mod median;
mod median5;
pub mod separable;

pub use box_filter::{box_filter, box_filter_f32, box_filter_f32_into, box_filter_into};
pub use gaussian::{
    GaussianParams, gaussian_blur, gaussian_blur_f32, gaussian_blur_f32_into, gaussian_blur_into,
};
pub use kernel::{
    Depth, deriv_kernel, gaussian_kernel, gaussian_kernel_fixed, gaussian_kernel_fixed_into,
    gaussian_kernel_into, gaussian_ksize,
};
pub use median::{MedianChannel, median_blur, median_blur_into};
pub use separable::{sep_filter, sep_filter_i16_into, sep_filter_into, sep_filter_u8_fixed_into};

#[cfg(test)]
mod props {
    //! Invariants of the filters, checked on random images.
    use super::*;
    use crate::edges;
    use crate::{Border, Image};
    use proptest::prelude::*;

    const KEEPING: [Border; 3] = [Border::Replicate, Border::Reflect101, Border::Reflect];

    fn image(max: usize) -> impl Strategy<Value = Image<u8>> {
        (1..max, 1..max).prop_flat_map(|(w, h)| {
            proptest::collection::vec(any::<u8>(), w * h)
                .prop_map(move |d| Image::from_vec(w, h, d).unwrap())
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Both 1-D fixed-point kernels sum to exactly 2^8, so with any border
        /// that reads image pixels a constant image is returned unchanged,
        /// bit for bit; the float path returns it within 1e-4 relative.
        #[test]
        fn gaussian_keeps_constants(w in 1usize..30, h in 1usize..30, c in any::<u8>(), s in 0.3f64..4.0, b in 0usize..3) {
            let img = Image::<u8>::filled(w, h, c).unwrap();
            let out = gaussian_blur(img.as_ref(), &GaussianParams::new(s).with_border(KEEPING[b])).unwrap();
            prop_assert!(out.as_slice().iter().all(|&v| v == c));
            let f = Image::<f32>::filled(w, h, c as f32).unwrap();
            let out = gaussian_blur_f32(f.as_ref(), &GaussianParams::new(s).with_border(KEEPING[b])).unwrap();
            prop_assert!(out.as_slice().iter().all(|&v| (v - c as f32).abs() <= 1e-4 * c as f32 + 1e-5));
        }

        /// Every output pixel is a weighted sum of its (border-reflected)
        /// window, with fixed-point taps summing to exactly 2^8 per axis and
        /// one rounding at the end. Summed over the image, input pixel `j`
        /// therefore contributes `in(j) c(j)`, `c(j)` the total weight all
        /// windows give it: 1 in the interior, other values only in the
        /// border bands where the reflection folds taps back. So
        /// `mean(out) = sum_j in(j) c(j) / N` up to the rounding of each
        /// pixel, at most 0.5. `c` is computed here from the taps and the
        /// border rule alone (`c = cx(x) cy(y)`, the filter being separable),
        /// not from the filter's loops.
        #[test]
        fn gaussian_moves_the_mean_only_through_the_border_weights(img in image(40), s in 0.3f64..2.0, b in 0usize..3) {
            let p = GaussianParams::new(s).with_border(KEEPING[b]);
            let k = gaussian_ksize(s, Depth::U8).unwrap();
            let taps = gaussian_kernel_fixed(k, s).unwrap();
            prop_assert_eq!(taps.iter().map(|&t| t as u32).sum::<u32>(), 256);
            let weights = |n: usize| {
                let mut c = vec![0f64; n];
                let r = (k / 2) as isize;
                for x in 0..n as isize {
                    for (i, &t) in taps.iter().enumerate() {
                        let j = KEEPING[b].index(x + i as isize - r, n).unwrap();
                        c[j] += t as f64 / 256.0;
                    }
                }
                c
            };
            let (w, h) = img.dims();
            let (cx, cy) = (weights(w), weights(h));
            let n = (w * h) as f64;
            let mut predicted = 0f64;
            for (y, wy) in cy.iter().enumerate() {
                for (x, wx) in cx.iter().enumerate() {
                    predicted += img.get(x, y) as f64 * wx * wy;
                }
            }
            predicted /= n;
            let out = gaussian_blur(img.as_ref(), &p).unwrap();
            let mean = out.as_slice().iter().map(|&x| x as f64).sum::<f64>() / n;
            prop_assert!((mean - predicted).abs() <= 0.5 + 1e-9, "mean {} predicted {}", mean, predicted);
        }

        /// A box filter of a constant image is that constant; the mean filter
        /// output lies between the image minimum and maximum.
        #[test]
        fn box_bounds(img in image(30), kw in 1usize..8, kh in 1usize..8, b in 0usize..3, c in any::<u8>()) {
            let out = box_filter(img.as_ref(), kw, kh, KEEPING[b]).unwrap();
            let (lo, hi) = (*img.as_slice().iter().min().unwrap(), *img.as_slice().iter().max().unwrap());
            prop_assert!(out.as_slice().iter().all(|&v| v >= lo && v <= hi));
            let flat = Image::<u8>::filled(img.width(), img.height(), c).unwrap();
            let out = box_filter(flat.as_ref(), kw, kh, KEEPING[b]).unwrap();
            prop_assert!(out.as_slice().iter().all(|&v| v == c));
        }

        /// Median: constant in, constant out; output within [min, max]; and it
        /// commutes with the order-reversing map v -> 255 - v (odd windows).
        #[test]
        fn median_invariants(img in image(30), k in prop::sample::select(vec![3usize, 5, 7, 9]), b in 0usize..3) {
            let out = median_blur(img.as_ref(), k, KEEPING[b]).unwrap();
            let (lo, hi) = (*img.as_slice().iter().min().unwrap(), *img.as_slice().iter().max().unwrap());
            prop_assert!(out.as_slice().iter().all(|&v| v >= lo && v <= hi));
            let inv = img.map(|v| 255 - v);
            let out_inv = median_blur(inv.as_ref(), k, KEEPING[b]).unwrap();
            prop_assert!(out.as_slice().iter().zip(out_inv.as_slice()).all(|(&a, &b)| a == 255 - b));
            let c = Image::<u8>::filled(img.width(), img.height(), lo).unwrap();
            prop_assert!(median_blur(c.as_ref(), k, KEEPING[b]).unwrap().as_slice().iter().all(|&v| v == lo));
        }

        /// Derivatives of a constant image vanish for borders that read the image.
        #[test]
        fn derivatives_of_constants_vanish(w in 1usize..20, h in 1usize..20, c in any::<u8>(), b in 0usize..3) {
            let img = Image::<u8>::filled(w, h, c).unwrap();
            for (dx, dy, k) in [(1, 0, 3), (0, 1, 5), (2, 1, 7), (1, 0, 1)] {
                let g = edges::sobel(img.as_ref(), dx, dy, k, KEEPING[b]).unwrap();
                prop_assert!(g.as_slice().iter().all(|&v| v == 0));
            }
            prop_assert!(edges::laplacian(img.as_ref(), 3, KEEPING[b]).unwrap().as_slice().iter().all(|&v| v == 0));
        }
    }

    #[test]
    fn threads_do_not_change_results() {
        let img =
            Image::<u8>::from_fn(256, 160, |x, y| ((x * 7 + y * 13) ^ (x * y)) as u8).unwrap();
        let run = || {
            (
                gaussian_blur(img.as_ref(), &GaussianParams::new(1.3)).unwrap(),
                median_blur(img.as_ref(), 3, Border::Replicate).unwrap(),
                median_blur(img.as_ref(), 7, Border::Replicate).unwrap(),
                edges::sobel(img.as_ref(), 1, 1, 5, Border::Reflect).unwrap(),
                box_filter(img.as_ref(), 5, 3, Border::Reflect101).unwrap(),
            )
        };
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(run);
        let four = rayon::ThreadPoolBuilder::new()
            .num_threads(4)
            .build()
            .unwrap()
            .install(run);
        assert!(one == four);
    }
}
