//! Planned, reusable 2-D FFTs (rustfft) for the correlation filters and the
//! FFT template matcher: row transforms, a transpose, column transforms, a
//! transpose back, all in buffers owned by the plan, so a transform does not
//! allocate.

use rustfft::num_complex::Complex32;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

use crate::error::{AppearanceError, Result};

/// The four 1-D plans (rows and columns, forward and inverse) and their
/// shared scratch, planned once per size for [`Fft2`] and [`RealFft2`].
struct Plans {
    row_fwd: Arc<dyn Fft<f32>>,
    row_inv: Arc<dyn Fft<f32>>,
    col_fwd: Arc<dyn Fft<f32>>,
    col_inv: Arc<dyn Fft<f32>>,
    scratch: Vec<Complex32>,
}

impl Plans {
    fn new(width: usize, height: usize) -> Self {
        let mut planner = FftPlanner::<f32>::new();
        let row_fwd = planner.plan_fft_forward(width);
        let row_inv = planner.plan_fft_inverse(width);
        let col_fwd = planner.plan_fft_forward(height);
        let col_inv = planner.plan_fft_inverse(height);
        let scratch_len = [&row_fwd, &row_inv, &col_fwd, &col_inv]
            .iter()
            .map(|p| p.get_inplace_scratch_len())
            .max()
            .unwrap_or(0);
        Plans {
            row_fwd,
            row_inv,
            col_fwd,
            col_inv,
            scratch: vec![Complex32::default(); scratch_len],
        }
    }
}

/// A 2-D complex FFT of a fixed `width x height`, row-major data.
///
/// `forward` computes `F(u, v) = sum_xy f(x, y) e^{-2 pi i (ux/W + vy/H)}`;
/// `inverse` is its inverse including the `1 / (W H)` factor, so
/// `inverse(forward(f)) == f` up to rounding.
///
/// # Example
/// ```
/// use appearance::fft::Fft2;
/// use rustfft::num_complex::Complex32;
/// let mut fft = Fft2::new(8, 4)?;
/// let mut data: Vec<Complex32> = (0..32).map(|i| Complex32::new(i as f32, 0.0)).collect();
/// let orig = data.clone();
/// fft.forward(&mut data);
/// assert!((data[0].re - (0..32).sum::<i32>() as f32).abs() < 1e-3);
/// fft.inverse(&mut data);
/// assert!(data.iter().zip(&orig).all(|(a, b)| (a - b).norm() < 1e-3));
/// # Ok::<(), appearance::AppearanceError>(())
/// ```
pub struct Fft2 {
    width: usize,
    height: usize,
    p: Plans,
    transposed: Vec<Complex32>,
}

impl std::fmt::Debug for Fft2 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Fft2({}x{})", self.width, self.height)
    }
}

impl Fft2 {
    /// Plans the transforms of a `width x height` array.
    ///
    /// # Errors
    /// [`AppearanceError::InvalidParameter`] for a zero dimension.
    pub fn new(width: usize, height: usize) -> Result<Self> {
        if width == 0 || height == 0 {
            return Err(AppearanceError::param("fft size", "must be at least 1x1"));
        }
        Ok(Fft2 {
            width,
            height,
            p: Plans::new(width, height),
            transposed: vec![Complex32::default(); width * height],
        })
    }

    /// `(width, height)` of the planned transform.
    pub fn dims(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// Number of elements, `width * height`.
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    /// Always false: plans are at least 1x1.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Forward transform in place. `data.len()` must be `width * height`
    /// (checked in debug builds; callers size their buffers from [`Fft2::len`]).
    pub fn forward(&mut self, data: &mut [Complex32]) {
        self.run(data, true);
    }

    /// Inverse transform in place, normalised by `1 / (width * height)`.
    pub fn inverse(&mut self, data: &mut [Complex32]) {
        self.run(data, false);
        let s = 1.0 / (self.width * self.height) as f32;
        for v in data.iter_mut() {
            *v *= s;
        }
    }

    fn run(&mut self, data: &mut [Complex32], forward: bool) {
        debug_assert_eq!(data.len(), self.width * self.height);
        let (w, h) = (self.width, self.height);
        let (row, col) = if forward {
            (&self.p.row_fwd, &self.p.col_fwd)
        } else {
            (&self.p.row_inv, &self.p.col_inv)
        };
        if w > 1 {
            row.process_with_scratch(data, &mut self.p.scratch);
        }
        if h > 1 {
            transpose(data, &mut self.transposed, w, h);
            col.process_with_scratch(&mut self.transposed, &mut self.p.scratch);
            transpose(&self.transposed, data, h, w);
        }
    }
}

/// A 2-D FFT of real `width x height` data (row-major) keeping the half
/// spectrum `u in 0..=width/2` (the rest is its conjugate mirror), stored
/// transposed: `F(u, v)` at `u * height + v` (columns contiguous, so the
/// column transforms need no transpose; element-wise products do not care
/// about the layout).
///
/// Rows are transformed two at a time as one complex row `x + i y` and
/// separated with `X(k) = (Z(k) + conj Z(-k)) / 2`,
/// `Y(k) = (Z(k) - conj Z(-k)) / 2i`; only the `width/2 + 1` half columns
/// are then transformed. About half the work of [`Fft2`] on the same size.
/// `inverse` assumes a Hermitian spectrum (that of a real array, or a
/// product of such spectra) and returns the real array with the
/// `1 / (W H)` factor.
///
/// # Example
/// ```
/// use appearance::fft::RealFft2;
/// use rustfft::num_complex::Complex32;
/// let mut fft = RealFft2::new(6, 5)?;
/// let data: Vec<f32> = (0..30).map(|i| ((i * 7) % 11) as f32).collect();
/// let mut spec = vec![Complex32::default(); fft.spectrum_len()];
/// fft.forward(&data, &mut spec);
/// assert!((spec[0].re - data.iter().sum::<f32>()).abs() < 1e-3);
/// let mut back = vec![0.0; 30];
/// fft.inverse(&mut spec, &mut back);
/// assert!(back.iter().zip(&data).all(|(a, b)| (a - b).abs() < 1e-4));
/// # Ok::<(), appearance::AppearanceError>(())
/// ```
pub struct RealFft2 {
    width: usize,
    height: usize,
    p: Plans,
    /// `ceil(height / 2)` packed rows of `width`.
    rows: Vec<Complex32>,
}

impl std::fmt::Debug for RealFft2 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "RealFft2({}x{})", self.width, self.height)
    }
}

impl RealFft2 {
    /// Plans the transforms of a `width x height` real array.
    ///
    /// # Errors
    /// [`AppearanceError::InvalidParameter`] for a zero dimension.
    pub fn new(width: usize, height: usize) -> Result<Self> {
        if width == 0 || height == 0 {
            return Err(AppearanceError::param("fft size", "must be at least 1x1"));
        }
        Ok(RealFft2 {
            width,
            height,
            p: Plans::new(width, height),
            rows: vec![Complex32::default(); height.div_ceil(2) * width],
        })
    }

    /// `(width, height)` of the real array.
    pub fn dims(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// Number of real elements, `width * height`.
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    /// Always false: plans are at least 1x1.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Number of half-spectrum elements, `(width / 2 + 1) * height`.
    pub fn spectrum_len(&self) -> usize {
        (self.width / 2 + 1) * self.height
    }

    /// Forward transform of `data` (`len()` reals) into `spec`
    /// (`spectrum_len()`, transposed half spectrum).
    pub fn forward(&mut self, data: &[f32], spec: &mut [Complex32]) {
        let (w, h) = (self.width, self.height);
        let wc = w / 2 + 1;
        debug_assert_eq!(data.len(), w * h);
        debug_assert_eq!(spec.len(), wc * h);
        let pairs = h.div_ceil(2);
        for (j, z) in self.rows.chunks_exact_mut(w).take(pairs).enumerate() {
            let a = &data[2 * j * w..(2 * j + 1) * w];
            if 2 * j + 1 < h {
                let b = &data[(2 * j + 1) * w..(2 * j + 2) * w];
                for ((z, &x), &y) in z.iter_mut().zip(a).zip(b) {
                    *z = Complex32::new(x, y);
                }
            } else {
                for (z, &x) in z.iter_mut().zip(a) {
                    *z = Complex32::new(x, 0.0);
                }
            }
        }
        if w > 1 {
            self.p
                .row_fwd
                .process_with_scratch(&mut self.rows, &mut self.p.scratch);
        }
        for (j, z) in self.rows.chunks_exact(w).take(pairs).enumerate() {
            let (y0, y1) = (2 * j, 2 * j + 1);
            if y1 < h {
                for k in 0..wc {
                    let zk = z[k];
                    let zm = z[if k == 0 { 0 } else { w - k }].conj();
                    // X = (zk + zm) / 2, Y = (zk - zm) / (2 i)
                    let s = zk + zm;
                    let d = zk - zm;
                    spec[k * h + y0] = Complex32::new(0.5 * s.re, 0.5 * s.im);
                    spec[k * h + y1] = Complex32::new(0.5 * d.im, -0.5 * d.re);
                }
            } else {
                for k in 0..wc {
                    spec[k * h + y0] = z[k];
                }
            }
        }
        if h > 1 {
            self.p
                .col_fwd
                .process_with_scratch(spec, &mut self.p.scratch);
        }
    }

    /// Inverse transform of the half spectrum `spec` (overwritten) into
    /// `out` (`len()` reals), normalised by `1 / (width * height)`.
    pub fn inverse(&mut self, spec: &mut [Complex32], out: &mut [f32]) {
        let (w, h) = (self.width, self.height);
        let wc = w / 2 + 1;
        debug_assert_eq!(out.len(), w * h);
        debug_assert_eq!(spec.len(), wc * h);
        if h > 1 {
            self.p
                .col_inv
                .process_with_scratch(spec, &mut self.p.scratch);
        }
        let pairs = h.div_ceil(2);
        // the DC and (even width) Nyquist terms of a real row are real
        let real_at = |k: usize| k == 0 || 2 * k == w;
        for (j, z) in self.rows.chunks_exact_mut(w).take(pairs).enumerate() {
            let (y0, y1) = (2 * j, 2 * j + 1);
            for k in 0..wc {
                let mut x = spec[k * h + y0];
                let mut y = if y1 < h {
                    spec[k * h + y1]
                } else {
                    Complex32::default()
                };
                if real_at(k) {
                    x.im = 0.0;
                    y.im = 0.0;
                }
                // Z(k) = X(k) + i Y(k); Z(-k) = conj X(k) + i conj Y(k)
                z[k] = Complex32::new(x.re - y.im, x.im + y.re);
                if k > 0 && !real_at(k) {
                    z[w - k] = Complex32::new(x.re + y.im, y.re - x.im);
                }
            }
        }
        if w > 1 {
            self.p
                .row_inv
                .process_with_scratch(&mut self.rows, &mut self.p.scratch);
        }
        let s = 1.0 / (w * h) as f32;
        for (j, z) in self.rows.chunks_exact(w).take(pairs).enumerate() {
            let (y0, y1) = (2 * j, 2 * j + 1);
            for (o, v) in out[y0 * w..(y0 + 1) * w].iter_mut().zip(z) {
                *o = v.re * s;
            }
            if y1 < h {
                for (o, v) in out[y1 * w..(y1 + 1) * w].iter_mut().zip(z) {
                    *o = v.im * s;
                }
            }
        }
    }
}

/// `dst (w rows of h) = src (h rows of w)` transposed.
fn transpose(src: &[Complex32], dst: &mut [Complex32], w: usize, h: usize) {
    for y in 0..h {
        let row = &src[y * w..(y + 1) * w];
        for (x, &v) in row.iter().enumerate() {
            dst[x * h + y] = v;
        }
    }
}

/// The smallest `n' >= n` whose prime factors are only 2, 3 and 5 (fast
/// transform lengths, like OpenCV's `getOptimalDFTSize`).
pub fn fast_size(n: usize) -> usize {
    let mut m = n.max(1);
    loop {
        let mut k = m;
        for p in [2, 3, 5] {
            while k.is_multiple_of(p) {
                k /= p;
            }
        }
        if k == 1 {
            return m;
        }
        m += 1;
    }
}

/// The length `2^a` or `3 * 2^a` nearest to `x` (in ratio) and at least
/// `min` (and 4): the transform lengths rustfft's AVX kernels run fastest
/// (a 48 x 128 real transform costs about a third of a 50 x 125 one, measured
/// in `mosse::fft_sizes`), for windows whose size is a choice rather than
/// a constraint (a search window of about `padding` times the box).
pub fn nearest_fast_size(x: f32, min: usize) -> usize {
    let min = min.max(4);
    let mut best = usize::MAX;
    let mut best_err = f32::INFINITY;
    let mut p = 4usize;
    while p <= (4 * min).max(2 * x.max(1.0) as usize + 8) {
        for c in [p, 3 * p / 2] {
            if c < min {
                continue;
            }
            let err = (c as f32 / x.max(1.0)).ln().abs();
            if err < best_err || (err == best_err && c < best) {
                best_err = err;
                best = c;
            }
        }
        p *= 2;
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Direct DFT, the definition, as the reference.
    fn dft(data: &[Complex32], w: usize, h: usize) -> Vec<Complex32> {
        let mut out = vec![Complex32::default(); w * h];
        for v in 0..h {
            for u in 0..w {
                let mut s = rustfft::num_complex::Complex64::default();
                for y in 0..h {
                    for x in 0..w {
                        let a = -2.0
                            * std::f64::consts::PI
                            * ((u * x) as f64 / w as f64 + (v * y) as f64 / h as f64);
                        let d = data[y * w + x];
                        s += rustfft::num_complex::Complex64::new(d.re as f64, d.im as f64)
                            * rustfft::num_complex::Complex64::from_polar(1.0, a);
                    }
                }
                out[v * w + u] = Complex32::new(s.re as f32, s.im as f32);
            }
        }
        out
    }

    #[test]
    fn forward_matches_the_direct_dft_and_inverse_undoes_it() {
        let (w, h) = (6, 5);
        let data: Vec<Complex32> = (0..w * h)
            .map(|i| Complex32::new(((i * 7) % 11) as f32 - 5.0, ((i * 3) % 4) as f32))
            .collect();
        let mut f = data.clone();
        let mut plan = Fft2::new(w, h).unwrap();
        plan.forward(&mut f);
        for (a, b) in f.iter().zip(dft(&data, w, h)) {
            assert!((a - b).norm() < 1e-3, "{a} vs {b}");
        }
        plan.inverse(&mut f);
        for (a, b) in f.iter().zip(&data) {
            assert!((a - b).norm() < 1e-4);
        }
    }

    #[test]
    fn nearest_fast_sizes_are_two_or_three_smooth_and_close() {
        assert_eq!(nearest_fast_size(50.0, 25), 48);
        assert_eq!(nearest_fast_size(124.0, 62), 128);
        assert_eq!(nearest_fast_size(56.0, 28), 64);
        // never under the minimum (a window of one box side)
        assert_eq!(nearest_fast_size(50.0, 50), 64);
        assert_eq!(nearest_fast_size(1.0, 1), 4);
        for n in 4..400usize {
            let s = nearest_fast_size(n as f32, n / 2);
            let odd = s >> s.trailing_zeros();
            assert!(odd == 1 || odd == 3, "{n}: {s}");
            assert!(
                s >= n / 2 && (s as f32 / n as f32) < 1.45 && (s as f32 / n as f32) > 0.74,
                "{n}: {s}"
            );
        }
    }

    #[test]
    fn fast_sizes_have_only_small_factors() {
        assert_eq!(fast_size(1), 1);
        assert_eq!(fast_size(7), 8);
        assert_eq!(fast_size(61), 64);
        assert_eq!(fast_size(97), 100);
        assert!(matches!(
            Fft2::new(0, 3),
            Err(AppearanceError::InvalidParameter { .. })
        ));
    }

    /// The real transform against the complex one (the reference) on odd
    /// and even sizes: the same half spectrum, and an exact round trip.
    #[test]
    fn real_fft_matches_the_complex_fft_and_round_trips() {
        for (w, h) in [(6, 5), (7, 4), (1, 3), (5, 1), (50, 125), (9, 9)] {
            let data: Vec<f32> = (0..w * h)
                .map(|i| ((i * 7919 + 13) % 97) as f32 / 9.7 - 5.0)
                .collect();
            let mut full: Vec<Complex32> = data.iter().map(|&v| Complex32::new(v, 0.0)).collect();
            Fft2::new(w, h).unwrap().forward(&mut full);
            let mut rf = RealFft2::new(w, h).unwrap();
            let mut spec = vec![Complex32::default(); rf.spectrum_len()];
            rf.forward(&data, &mut spec);
            let scale = full.iter().map(|v| v.norm()).fold(1.0, f32::max);
            for u in 0..w / 2 + 1 {
                for v in 0..h {
                    let (a, b) = (spec[u * h + v], full[v * w + u]);
                    assert!(
                        (a - b).norm() < 1e-5 * scale,
                        "{w}x{h} ({u},{v}): {a} vs {b}"
                    );
                }
            }
            let mut back = vec![0.0; w * h];
            rf.inverse(&mut spec, &mut back);
            for (a, b) in back.iter().zip(&data) {
                assert!((a - b).abs() < 1e-4, "{w}x{h}: {a} vs {b}");
            }
        }
    }

    /// The inverse of a product of two real arrays' spectra (a circular
    /// correlation) equals the real part of the complex path.
    #[test]
    fn real_inverse_of_a_product_matches_the_complex_path() {
        let (w, h) = (10, 7);
        let x: Vec<f32> = (0..w * h).map(|i| ((i * 31) % 17) as f32 - 8.0).collect();
        let y: Vec<f32> = (0..w * h).map(|i| ((i * 11) % 13) as f32 - 6.0).collect();
        let mut c = Fft2::new(w, h).unwrap();
        let mut xf: Vec<Complex32> = x.iter().map(|&v| Complex32::new(v, 0.0)).collect();
        let mut yf: Vec<Complex32> = y.iter().map(|&v| Complex32::new(v, 0.0)).collect();
        c.forward(&mut xf);
        c.forward(&mut yf);
        let mut p: Vec<Complex32> = xf.iter().zip(&yf).map(|(a, b)| a * b.conj()).collect();
        c.inverse(&mut p);
        let mut r = RealFft2::new(w, h).unwrap();
        let (mut xs, mut ys) = (
            vec![Complex32::default(); r.spectrum_len()],
            vec![Complex32::default(); r.spectrum_len()],
        );
        r.forward(&x, &mut xs);
        r.forward(&y, &mut ys);
        for (a, b) in xs.iter_mut().zip(&ys) {
            *a *= b.conj();
        }
        let mut out = vec![0.0; w * h];
        r.inverse(&mut xs, &mut out);
        for (a, b) in out.iter().zip(&p) {
            assert!((a - b.re).abs() < 1e-3, "{a} vs {}", b.re);
        }
    }
}
