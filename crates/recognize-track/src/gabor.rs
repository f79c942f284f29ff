//! The second static recogniser: local features of the unsegmented image
//! (thesis objective and section 5.1), a Gabor filter bank whose response
//! magnitudes are computed on a subsampled grid, dilated (max over the
//! neighbouring cells), combined with the cell's mean colour and
//! classified per cell by a two-layer perceptron.
//!
//! Gabor pair of wavelength `lambda` and orientation `theta`
//! (Daugman 1985): `g(x, y) = exp(-(x'^2 + y'^2) / (2 sigma^2)) *
//! exp(i 2 pi x' / lambda)`, `x' = x cos theta + y sin theta`, `y' = -x sin
//! theta + y cos theta`, `sigma = 0.56 lambda` (one octave of bandwidth),
//! radius `ceil(2 sigma)`; the feature is the magnitude of the complex
//! response of the zero-mean gray image (even and odd parts).

use crate::error::{RecognizeTrackError, Result, param};
use crate::mlp::{Mlp, TrainParams, TrainReport};
use crate::planes::Planes;
use crate::recogniser::{StaticRecogniser, check_q};
use estimation::SplitMix64;
use imaging::{ImageRef, Rgb8};

/// Settings of [`GaborRecogniser`]. Defaults: wavelengths 4 and 8 px,
/// 4 orientations, a cell of 4 px, dilation over 3x3 cells, colour on, at
/// most 4000 training cells.
///
/// # Example
/// ```
/// use recognize_track::GaborParams;
/// assert_eq!(GaborParams::default().filters(), 8);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct GaborParams {
    /// Wavelengths, pixels.
    pub wavelengths: Vec<f32>,
    /// Orientations in `[0, pi)`.
    pub orientations: usize,
    /// Cell size (subsampling step), pixels.
    pub step: usize,
    /// Dilation radius in cells (0 = none).
    pub dilate: usize,
    /// Append the cell's mean R, G, B.
    pub colour: bool,
    /// Cap on training cells (seeded subsample).
    pub max_train_cells: usize,
}

impl Default for GaborParams {
    fn default() -> Self {
        GaborParams {
            wavelengths: vec![4.0, 8.0],
            orientations: 4,
            step: 4,
            dilate: 1,
            colour: true,
            max_train_cells: 4000,
        }
    }
}

impl GaborParams {
    /// Number of filters.
    pub fn filters(&self) -> usize {
        self.wavelengths.len() * self.orientations
    }
    /// Feature count per cell.
    pub fn features(&self) -> usize {
        self.filters() + if self.colour { 3 } else { 0 }
    }
}

/// One Gabor pair of radius `radius`: its even (cosine) and odd (sine)
/// parts, `2 radius + 1` rows each zero-padded from `2 radius + 1` to
/// `padded` taps (a multiple of [`LANES`]), for [`response`].
#[derive(Debug, Clone)]
struct Kernel {
    radius: usize,
    padded: usize,
    even_p: Vec<f32>,
    odd_p: Vec<f32>,
}

/// Accumulator lanes of [`response`]: eight independent partial sums the
/// compiler keeps in vector registers (a sequential `+=` chain would
/// neither vectorise nor pipeline).
const LANES: usize = 8;

impl Kernel {
    fn new(radius: usize, even: Vec<f32>, odd: Vec<f32>) -> Self {
        let side = 2 * radius + 1;
        let padded = side.next_multiple_of(LANES);
        let pad = |k: &[f32]| {
            let mut v = vec![0f32; side * padded];
            for (d, s) in v.chunks_exact_mut(padded).zip(k.chunks_exact(side)) {
                d[..side].copy_from_slice(s);
            }
            v
        };
        let (even_p, odd_p) = (pad(&even), pad(&odd));
        Kernel {
            radius,
            padded,
            even_p,
            odd_p,
        }
    }
}

#[cfg(test)]
/// The complex response `(even, odd)` of `ker` centred at `(x, y)` of the
/// `w x h` gray image, borders replicated: the plain definition, one tap
/// at a time. [`response`] must give the same sums.
fn response_reference(
    gray: &[f32],
    w: usize,
    h: usize,
    ker: &Kernel,
    x: usize,
    y: usize,
) -> (f32, f32) {
    let r = ker.radius;
    let side = 2 * r + 1;
    let (mut re, mut im) = (0f32, 0f32);
    for dy in 0..side {
        let yy = (y + dy).saturating_sub(r).min(h - 1);
        let row = &gray[yy * w..(yy + 1) * w];
        for dx in 0..side {
            let xx = (x + dx).saturating_sub(r).min(w - 1);
            re += ker.even_p[dy * ker.padded + dx] * row[xx];
            im += ker.odd_p[dy * ker.padded + dx] * row[xx];
        }
    }
    (re, im)
}

/// A border cell's window copied with replicated borders, and the
/// `(x, y, radius)` it was copied for (the padded width follows from the
/// radius): the kernels of one wavelength share a radius, so consecutive
/// kernels reuse the copy.
#[derive(Debug, Default)]
struct Patch {
    buf: Vec<f32>,
    key: Option<(usize, usize, usize)>,
}

/// The window of `ker` centred at `(x, y)`: `(buffer, first, stride)`
/// with row `dy` of the window at `buffer[first + dy * stride..][..padded]`.
/// Inside the image that is the gray image itself; near a border the
/// window is copied into `patch` with replicated borders (the reference's
/// clamped taps; the padding columns meet zero weights).
#[inline(always)]
fn window<'a>(
    gray: &'a [f32],
    w: usize,
    h: usize,
    ker: &Kernel,
    x: usize,
    y: usize,
    patch: &'a mut Patch,
) -> (&'a [f32], usize, usize) {
    let (r, pw) = (ker.radius, ker.padded);
    if x >= r && x - r + pw <= w && y >= r && y + r < h {
        return (gray, (y - r) * w + x - r, w);
    }
    if patch.key != Some((x, y, r)) {
        patch.buf.clear();
        for dy in 0..2 * r + 1 {
            let yy = (y + dy).saturating_sub(r).min(h - 1);
            let row = &gray[yy * w..(yy + 1) * w];
            patch
                .buf
                .extend((0..pw).map(|dx| row[(x + dx).saturating_sub(r).min(w - 1)]));
        }
        patch.key = Some((x, y, r));
    }
    (&patch.buf, 0, pw)
}

/// Row `dy` of the window of `ker` at `(x, y)` beside the same rows of
/// its even and odd parts, each `padded` floats: what [`response`] and
/// [`response_avx2`] sum over.
#[inline(always)]
fn window_rows<'a>(
    gray: &'a [f32],
    w: usize,
    h: usize,
    ker: &'a Kernel,
    x: usize,
    y: usize,
    patch: &'a mut Patch,
) -> impl Iterator<Item = (&'a [f32], &'a [f32], &'a [f32])> {
    let (buf, first, stride) = window(gray, w, h, ker, x, y, patch);
    let pw = ker.padded;
    (0..2 * ker.radius + 1).map(move |dy| {
        (
            &buf[first + dy * stride..first + dy * stride + pw],
            &ker.even_p[dy * pw..(dy + 1) * pw],
            &ker.odd_p[dy * pw..(dy + 1) * pw],
        )
    })
}

/// [`response_reference`] in [`LANES`] partial sums over the zero-padded
/// kernel rows: the same products, summed in another order. Lane `l`
/// accumulates columns `l, l + 8, ...` of every row in row order, and the
/// lanes are then summed in order, exactly as the AVX2 build
/// ([`response_avx2`]) does, so the two give the same bits.
#[inline(always)]
fn response(
    gray: &[f32],
    w: usize,
    h: usize,
    ker: &Kernel,
    x: usize,
    y: usize,
    patch: &mut Patch,
) -> (f32, f32) {
    let (mut re, mut im) = ([0f32; LANES], [0f32; LANES]);
    for (seg, ke, ko) in window_rows(gray, w, h, ker, x, y, patch) {
        for ((s, e), o) in seg
            .chunks_exact(LANES)
            .zip(ke.chunks_exact(LANES))
            .zip(ko.chunks_exact(LANES))
        {
            for l in 0..LANES {
                re[l] += e[l] * s[l];
                im[l] += o[l] * s[l];
            }
        }
    }
    (re.iter().sum(), im.iter().sum())
}

/// [`response`] with the eight lanes in one AVX register each: the same
/// multiplies and adds per lane in the same order (no FMA), so the same
/// numbers.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn response_avx2(
    gray: &[f32],
    w: usize,
    h: usize,
    ker: &Kernel,
    x: usize,
    y: usize,
    patch: &mut Patch,
) -> (f32, f32) {
    use std::arch::x86_64::{
        _mm256_add_ps, _mm256_loadu_ps, _mm256_mul_ps, _mm256_setzero_ps, _mm256_storeu_ps,
    };
    let (mut re, mut im) = (_mm256_setzero_ps(), _mm256_setzero_ps());
    for (seg, ke, ko) in window_rows(gray, w, h, ker, x, y, patch) {
        for c in (0..seg.len()).step_by(LANES) {
            // SAFETY: `seg`, `ke` and `ko` hold `padded` floats each
            // (`window_rows`; a multiple of LANES), so 8 floats from `c`.
            let (sv, ev, ov) = unsafe {
                (
                    _mm256_loadu_ps(seg.as_ptr().add(c)),
                    _mm256_loadu_ps(ke.as_ptr().add(c)),
                    _mm256_loadu_ps(ko.as_ptr().add(c)),
                )
            };
            re = _mm256_add_ps(re, _mm256_mul_ps(ev, sv));
            im = _mm256_add_ps(im, _mm256_mul_ps(ov, sv));
        }
    }
    let (mut a, mut b) = ([0f32; LANES], [0f32; LANES]);
    // SAFETY: `a` and `b` hold 8 floats each.
    unsafe {
        _mm256_storeu_ps(a.as_mut_ptr(), re);
        _mm256_storeu_ps(b.as_mut_ptr(), im);
    }
    (a.iter().sum(), b.iter().sum())
}

fn kernels(p: &GaborParams) -> Vec<Kernel> {
    let mut v = Vec::new();
    for &lambda in &p.wavelengths {
        let sigma = 0.56 * lambda;
        let r = (2.0 * sigma).ceil() as usize;
        for o in 0..p.orientations {
            let th = std::f32::consts::PI * o as f32 / p.orientations as f32;
            let (s, c) = th.sin_cos();
            let side = 2 * r + 1;
            let (mut even, mut odd) = (vec![0f32; side * side], vec![0f32; side * side]);
            for dy in 0..side {
                for dx in 0..side {
                    let (x, y) = (dx as f32 - r as f32, dy as f32 - r as f32);
                    let xr = x * c + y * s;
                    let yr = -x * s + y * c;
                    let g = (-(xr * xr + yr * yr) / (2.0 * sigma * sigma)).exp();
                    let ph = 2.0 * std::f32::consts::PI * xr / lambda;
                    even[dy * side + dx] = g * ph.cos();
                    odd[dy * side + dx] = g * ph.sin();
                }
            }
            // Zero-mean even part: no response to flat regions.
            let m = even.iter().sum::<f32>() / even.len() as f32;
            even.iter_mut().for_each(|e| *e -= m);
            v.push(Kernel::new(r, even, odd));
        }
    }
    v
}

/// The cell grid of a `w x h` frame: `cols x rows` cells of `step` px,
/// each sampled at its centre `(cx step + step / 2, cy step + step / 2)`
/// (clamped to the image).
#[derive(Debug, Clone, Copy)]
struct Grid {
    w: usize,
    h: usize,
    step: usize,
    cols: usize,
    rows: usize,
}

/// Response magnitudes `|g_k * I|` of every kernel at every cell centre,
/// cell-major (`raw[cell * kernels + k]`), with the AVX2 + FMA build of
/// the same code when `avx2` is asked for and the CPU has it (Rust does
/// not contract `a * b + c` into an FMA, so both builds give the same
/// numbers).
fn raw_responses(
    gray: &[f32],
    g: Grid,
    kernels: &[Kernel],
    raw: &mut [f32],
    patch: &mut Patch,
    avx2: bool,
) {
    // A new image: no copied window is valid any more.
    patch.key = None;
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2,fma")]
        fn avx2_build(
            gray: &[f32],
            g: Grid,
            kernels: &[Kernel],
            raw: &mut [f32],
            patch: &mut Patch,
        ) {
            raw_responses_body(gray, g, kernels, raw, patch, |gray, ker, x, y, patch| {
                response_avx2(gray, g.w, g.h, ker, x, y, patch)
            })
        }
        if avx2 && imaging::simd::avx2_available() {
            // SAFETY: the CPU has AVX2 and FMA, checked just above.
            return unsafe { avx2_build(gray, g, kernels, raw, patch) };
        }
    }
    let _ = avx2;
    raw_responses_body(gray, g, kernels, raw, patch, |gray, ker, x, y, patch| {
        response(gray, g.w, g.h, ker, x, y, patch)
    })
}

/// The body of [`raw_responses`], over one response function.
#[inline(always)]
fn raw_responses_body(
    gray: &[f32],
    g: Grid,
    kernels: &[Kernel],
    raw: &mut [f32],
    patch: &mut Patch,
    resp: impl Fn(&[f32], &Kernel, usize, usize, &mut Patch) -> (f32, f32),
) {
    let nf = kernels.len();
    for cy in 0..g.rows {
        let y = (cy * g.step + g.step / 2).min(g.h - 1);
        for cx in 0..g.cols {
            let x = (cx * g.step + g.step / 2).min(g.w - 1);
            let out = &mut raw[(cy * g.cols + cx) * nf..(cy * g.cols + cx + 1) * nf];
            for (o, ker) in out.iter_mut().zip(kernels) {
                let (re, im) = resp(gray, ker, x, y, patch);
                *o = (re * re + im * im).sqrt();
            }
        }
    }
}

/// Per-cell features of a frame.
#[derive(Debug)]
struct CellFeatures {
    kernels: Vec<Kernel>,
    gray: Vec<f32>,
    raw: Vec<f32>,
    feats: Vec<f32>,
    /// A border cell's window with replicated borders ([`window`]).
    patch: Patch,
    cols: usize,
    rows: usize,
}

impl CellFeatures {
    fn new(p: &GaborParams) -> Self {
        CellFeatures {
            kernels: kernels(p),
            gray: Vec::new(),
            raw: Vec::new(),
            feats: Vec::new(),
            patch: Patch::default(),
            cols: 0,
            rows: 0,
        }
    }

    fn compute(&mut self, frame: ImageRef<'_, Rgb8>, p: &GaborParams) {
        let (w, h) = frame.dims();
        let step = p.step;
        self.cols = w.div_ceil(step);
        self.rows = h.div_ceil(step);
        self.gray.resize(w * h, 0.0);
        for y in 0..h {
            for (g, px) in self.gray[y * w..(y + 1) * w].iter_mut().zip(frame.row(y)) {
                *g = 0.299 * px[0] as f32 + 0.587 * px[1] as f32 + 0.114 * px[2] as f32;
            }
        }
        let nf = p.filters();
        let nd = p.features();
        let cells = self.cols * self.rows;
        self.raw.resize(cells * nf, 0.0);
        let grid = Grid {
            w,
            h,
            step,
            cols: self.cols,
            rows: self.rows,
        };
        raw_responses(
            &self.gray,
            grid,
            &self.kernels,
            &mut self.raw,
            &mut self.patch,
            true,
        );
        self.feats.resize(cells * nd, 0.0);
        let d = p.dilate as isize;
        for cy in 0..self.rows {
            for cx in 0..self.cols {
                let o = (cy * self.cols + cx) * nd;
                for k in 0..nf {
                    let mut m = 0f32;
                    for dy in -d..=d {
                        let yy = cy as isize + dy;
                        if yy < 0 || yy >= self.rows as isize {
                            continue;
                        }
                        for dx in -d..=d {
                            let xx = cx as isize + dx;
                            if xx < 0 || xx >= self.cols as isize {
                                continue;
                            }
                            m = m.max(self.raw[(yy as usize * self.cols + xx as usize) * nf + k]);
                        }
                    }
                    self.feats[o + k] = m;
                }
                if p.colour {
                    let mut s = [0f32; 3];
                    let mut n = 0f32;
                    for y in cy * step..((cy + 1) * step).min(h) {
                        for px in &frame.row(y)[cx * step..((cx + 1) * step).min(w)] {
                            for j in 0..3 {
                                s[j] += px[j] as f32;
                            }
                            n += 1.0;
                        }
                    }
                    for (d, &v) in self.feats[o + nf..o + nf + 3].iter_mut().zip(&s) {
                        *d = v / n;
                    }
                }
            }
        }
    }
}

/// The Gabor local-feature recogniser.
///
/// # Example
/// ```
/// use imaging::Image;
/// use recognize_track::{GaborParams, GaborRecogniser, Planes, StaticRecogniser, mlp::TrainParams};
/// // Stripes (object 1) on a flat background.
/// let img = Image::<[u8; 3]>::from_fn(64, 48, |x, y| {
///     if x >= 32 { let v = if (x / 2) % 2 == 0 { 220 } else { 30 }; [v, v, v] } else { [120, 120, 120] }
/// })?;
/// let ids = Image::<u16>::from_fn(64, 48, |x, _| u16::from(x >= 32))?;
/// let tp = TrainParams { hidden: 8, epochs: 200, learning_rate: 0.02, validation: 0.0, ..TrainParams::default() };
/// let (mut g, _) = GaborRecogniser::train(&[(img.as_ref(), ids.as_ref())], &[1], GaborParams::default(), &tp)?;
/// let mut q = Planes::new(64, 48, 2)?;
/// g.recognise_into(img.as_ref(), &mut q)?;
/// assert!(q.get(0, 50, 20) > 0.5 && q.get(1, 10, 20) > 0.5);
/// # Ok::<(), recognize_track::RecognizeTrackError>(())
/// ```
#[derive(Debug)]
pub struct GaborRecogniser {
    params: GaborParams,
    mlp: Mlp,
    cells: CellFeatures,
    probs: Vec<f32>,
    hidden: Vec<f32>,
}

impl GaborRecogniser {
    /// A recogniser from a trained perceptron.
    ///
    /// # Errors
    /// [`RecognizeTrackError::InvalidParameter`] for no filter, a zero
    /// step, or a perceptron of another input count.
    pub fn new(params: GaborParams, mlp: Mlp) -> Result<Self> {
        if params.filters() == 0
            || params.step == 0
            || params.wavelengths.iter().any(|&l| l.is_nan() || l < 2.0)
        {
            return Err(param(
                "gabor",
                "need filters, wavelengths >= 2 and a step > 0",
            ));
        }
        if mlp.inputs() != params.features() {
            return Err(param("mlp", "inputs must equal the Gabor feature count"));
        }
        Ok(GaborRecogniser {
            cells: CellFeatures::new(&params),
            params,
            mlp,
            probs: Vec::new(),
            hidden: Vec::new(),
        })
    }

    /// Trains on `(frame, id mask)` pairs; a cell's class is the mask id at
    /// its centre.
    ///
    /// # Errors
    /// [`RecognizeTrackError::SizeMismatch`] for a mask of another size,
    /// [`RecognizeTrackError::NoObjects`] for no ids, and as [`Mlp::train`].
    pub fn train(
        frames: &[(ImageRef<'_, Rgb8>, ImageRef<'_, u16>)],
        ids: &[u16],
        params: GaborParams,
        train: &TrainParams,
    ) -> Result<(Self, TrainReport)> {
        if ids.is_empty() {
            return Err(RecognizeTrackError::NoObjects);
        }
        let mut cf = CellFeatures::new(&params);
        let (mut x, mut y) = (Vec::new(), Vec::new());
        let nd = params.features();
        for (f, m) in frames {
            if f.dims() != m.dims() {
                return Err(RecognizeTrackError::SizeMismatch {
                    what: "mask",
                    expected: f.dims(),
                    actual: m.dims(),
                });
            }
            cf.compute(*f, &params);
            let (w, h) = f.dims();
            for cy in 0..cf.rows {
                for cx in 0..cf.cols {
                    let px = (cx * params.step + params.step / 2).min(w - 1);
                    let py = (cy * params.step + params.step / 2).min(h - 1);
                    let id = m.row(py)[px];
                    let c = ids
                        .iter()
                        .position(|&o| o == id && id != 0)
                        .unwrap_or(ids.len());
                    let o = (cy * cf.cols + cx) * nd;
                    x.push(cf.feats[o..o + nd].to_vec());
                    y.push(c);
                }
            }
        }
        if x.len() > params.max_train_cells {
            let mut idx: Vec<usize> = (0..x.len()).collect();
            crate::mlp::shuffle(&mut idx, &mut SplitMix64::new(train.seed ^ 0x9e37));
            // Keep every object cell (they are few), fill with the rest.
            let mut keep: Vec<usize> = idx.iter().copied().filter(|&i| y[i] < ids.len()).collect();
            keep.truncate(params.max_train_cells / 2);
            for &i in &idx {
                if keep.len() >= params.max_train_cells {
                    break;
                }
                if y[i] == ids.len() {
                    keep.push(i);
                }
            }
            x = keep.iter().map(|&i| x[i].clone()).collect();
            y = keep.iter().map(|&i| y[i]).collect();
        }
        let (mlp, rep) = Mlp::train(&x, &y, ids.len() + 1, train)?;
        Ok((Self::new(params, mlp)?, rep))
    }
}

impl StaticRecogniser for GaborRecogniser {
    fn classes(&self) -> usize {
        self.mlp.outputs()
    }

    fn recognise_into(&mut self, frame: ImageRef<'_, Rgb8>, q: &mut Planes<f32>) -> Result<()> {
        let classes = self.classes();
        check_q(frame, q, classes)?;
        self.cells.compute(frame, &self.params);
        let nd = self.params.features();
        let cells = self.cells.cols * self.cells.rows;
        self.probs.resize(cells * classes, 0.0);
        self.hidden.resize(self.mlp.hidden(), 0.0);
        for k in 0..cells {
            self.mlp.forward_into(
                &self.cells.feats[k * nd..(k + 1) * nd],
                &mut self.hidden,
                &mut self.probs[k * classes..(k + 1) * classes],
            );
        }
        let (w, h) = frame.dims();
        let (step, cols) = (self.params.step, self.cells.cols);
        for (c, plane) in q.planes_mut().enumerate() {
            for y in 0..h {
                let crow = (y / step) * cols;
                for (x, o) in plane[y * w..(y + 1) * w].iter_mut().enumerate() {
                    *o = self.probs[(crow + x / step) * classes + c];
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lane-summed responses equal the one-tap-at-a-time definition
    /// at every position of a textured image, borders included (same
    /// products in another order: equal to f32 rounding).
    #[test]
    fn lane_sums_equal_the_reference_everywhere() {
        let (w, h) = (47, 31);
        let mut s = 0x9e37_79b9u32;
        let gray: Vec<f32> = (0..w * h)
            .map(|_| {
                s ^= s << 13;
                s ^= s >> 17;
                s ^= s << 5;
                (s % 256) as f32
            })
            .collect();
        let ks = kernels(&GaborParams::default());
        let mut fast_paths = 0;
        let mut patch = Patch::default();
        for ker in &ks {
            for y in 0..h {
                for x in 0..w {
                    let (a, b) = response(&gray, w, h, ker, x, y, &mut patch);
                    let (ra, rb) = response_reference(&gray, w, h, ker, x, y);
                    let scale = 1e-4 * (1.0 + ra.abs().max(rb.abs()));
                    assert!(
                        (a - ra).abs() <= scale && (b - rb).abs() <= scale,
                        "({x}, {y}): {a} {b} vs {ra} {rb}"
                    );
                    let r = ker.radius;
                    fast_paths +=
                        usize::from(x >= r && x - r + ker.padded <= w && y >= r && y + r < h);
                }
            }
        }
        assert!(fast_paths > 0, "the lane path ran");
        // Both builds of the whole grid give the same numbers.
        let g = Grid {
            w,
            h,
            step: 4,
            cols: w.div_ceil(4),
            rows: h.div_ceil(4),
        };
        let n = g.cols * g.rows * ks.len();
        let (mut a, mut b) = (vec![0f32; n], vec![0f32; n]);
        raw_responses(&gray, g, &ks, &mut a, &mut patch, false);
        raw_responses(&gray, g, &ks, &mut b, &mut patch, true);
        assert_eq!(a, b);
        // A second frame through the same scratch: its own border windows.
        let other: Vec<f32> = gray.iter().map(|v| 255.0 - v).collect();
        let mut c = vec![0f32; n];
        raw_responses(&other, g, &ks, &mut c, &mut patch, true);
        let mut fresh = Patch::default();
        raw_responses(&other, g, &ks, &mut b, &mut fresh, true);
        assert_eq!(c, b);
    }
}
