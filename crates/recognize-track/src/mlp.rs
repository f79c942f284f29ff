//! The two-layer perceptron of the thesis's static recogniser (section
//! 4.5.1): one hidden layer of `tanh` units, outputs giving a-posteriori
//! class probabilities, trained by backpropagation with learning rate,
//! momentum and early stopping on a validation split.
//!
//! Forward pass, for a standardised feature vector `x`:
//! `h = tanh(W1 x + b1)`, `z = W2 h + b2`, and either
//! `y = softmax(z)` (cross-entropy loss, gradient `y - t`; the default:
//! its outputs are a-posteriori probabilities by construction) or
//! `y = sigmoid(z)` (the thesis's output units, the seed's "sine" read as
//! sigmoid; squared-error loss, gradient `(y - t) y (1 - y)`; outputs are
//! renormalised to sum 1 when used as probabilities).
//!
//! Training (`Mlp::train`) works on minibatches as dense matrices through
//! `faer` (`H = tanh(X W1^T + b1)`, `dW2 = dZ^T H`, `dW1 = dA^T X`), with
//! gradients summed over the batch (so the learning rate has the meaning
//! of the thesis's per-sample rate 0.003), classical momentum
//! `v = mu v - lr g`, per-class weights `n / (K n_k)` against the
//! imbalance of background and object samples, a seeded shuffle every
//! epoch, and early stopping: the weights with the lowest validation loss
//! are kept, training stops after `patience` epochs without improvement.
//! Inference ([`Mlp::forward_into`]) is a plain loop into caller buffers,
//! checked against the faer forward pass in the tests.

use crate::error::{RecognizeTrackError, Result, param};
use estimation::SplitMix64;
use faer::Mat;

/// Output units of the perceptron.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputActivation {
    /// Softmax with cross-entropy (default).
    Softmax,
    /// Sigmoid units with squared error (the thesis's choice).
    Sigmoid,
}

/// Training settings; defaults are the thesis's (180 hidden units,
/// learning rate 0.003, momentum 0, 500 epochs) plus our early stopping
/// (10 % validation, patience 30) and batch size 16.
///
/// # Example
/// ```
/// use recognize_track::mlp::TrainParams;
/// let p = TrainParams { hidden: 32, ..TrainParams::default() };
/// assert_eq!(p.learning_rate, 0.003);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainParams {
    /// Hidden units.
    pub hidden: usize,
    /// Learning rate.
    pub learning_rate: f32,
    /// Momentum.
    pub momentum: f32,
    /// Maximum epochs.
    pub epochs: usize,
    /// Minibatch size.
    pub batch: usize,
    /// Fraction of the samples held out for early stopping (0 disables it).
    pub validation: f32,
    /// Epochs without validation improvement before stopping.
    pub patience: usize,
    /// Output units.
    pub output: OutputActivation,
    /// Seed of the initial weights, the split and the shuffles.
    pub seed: u64,
}

impl Default for TrainParams {
    fn default() -> Self {
        TrainParams {
            hidden: 180,
            learning_rate: 0.003,
            momentum: 0.0,
            epochs: 500,
            batch: 16,
            validation: 0.1,
            patience: 30,
            output: OutputActivation::Softmax,
            seed: 0,
        }
    }
}

/// What training did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainReport {
    /// Epochs run.
    pub epochs: usize,
    /// Epoch whose weights were kept.
    pub best_epoch: usize,
    /// Accuracy on the training part.
    pub train_accuracy: f64,
    /// Accuracy on the validation part (NaN without one).
    pub validation_accuracy: f64,
}

/// A trained two-layer perceptron with its input standardisation.
///
/// # Example
/// ```
/// use recognize_track::mlp::{Mlp, TrainParams};
/// // Two separable classes on one feature.
/// let x: Vec<Vec<f32>> = (0..40).map(|i| vec![i as f32]).collect();
/// let y: Vec<usize> = (0..40).map(|i| usize::from(i >= 20)).collect();
/// let p = TrainParams { hidden: 8, learning_rate: 0.05, validation: 0.0, epochs: 200, ..Default::default() };
/// let (mlp, report) = Mlp::train(&x, &y, 2, &p)?;
/// assert!(report.train_accuracy > 0.9);
/// assert_eq!(mlp.classify(&[35.0]), 1);
/// # Ok::<(), recognize_track::RecognizeTrackError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Mlp {
    n_in: usize,
    n_hidden: usize,
    n_out: usize,
    /// Row-major `n_hidden x n_in`.
    w1: Vec<f32>,
    b1: Vec<f32>,
    /// Row-major `n_out x n_hidden`.
    w2: Vec<f32>,
    b2: Vec<f32>,
    output: OutputActivation,
    mean: Vec<f32>,
    scale: Vec<f32>,
}

fn softmax_inplace(z: &mut [f32]) {
    let m = z.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut s = 0.0;
    for v in z.iter_mut() {
        *v = (*v - m).exp();
        s += *v;
    }
    for v in z.iter_mut() {
        *v /= s;
    }
}

fn sigmoid(v: f32) -> f32 {
    1.0 / (1.0 + (-v).exp())
}

impl Mlp {
    /// Inputs.
    pub fn inputs(&self) -> usize {
        self.n_in
    }
    /// Hidden units.
    pub fn hidden(&self) -> usize {
        self.n_hidden
    }
    /// Outputs (classes).
    pub fn outputs(&self) -> usize {
        self.n_out
    }

    /// Class probabilities of one raw (unstandardised) feature vector into
    /// `out` (`outputs()` values summing to 1); `hidden` is scratch of
    /// `hidden()` values. No allocation.
    pub fn forward_into(&self, x: &[f32], hidden: &mut [f32], out: &mut [f32]) {
        // Four hidden units at a time: four independent sums (each in the
        // order of the one-unit loop below, so the same numbers) that the
        // CPU overlaps instead of waiting on one chain of adds.
        let n = self.n_in;
        let (x, mean, scale) = (&x[..n], &self.mean[..n], &self.scale[..n]);
        let blocks = self.n_hidden / 4;
        for b in 0..blocks {
            let j = 4 * b;
            let w = &self.w1[j * n..(j + 4) * n];
            let (w0, rest) = w.split_at(n);
            let (w1, rest) = rest.split_at(n);
            let (w2, w3) = rest.split_at(n);
            let mut a = [self.b1[j], self.b1[j + 1], self.b1[j + 2], self.b1[j + 3]];
            for i in 0..n {
                let d = x[i] - mean[i];
                a[0] += w0[i] * d * scale[i];
                a[1] += w1[i] * d * scale[i];
                a[2] += w2[i] * d * scale[i];
                a[3] += w3[i] * d * scale[i];
            }
            for (h, a) in hidden[j..j + 4].iter_mut().zip(a) {
                *h = fast_tanh(a);
            }
        }
        for (j, h) in hidden
            .iter_mut()
            .enumerate()
            .take(self.n_hidden)
            .skip(4 * blocks)
        {
            let w = &self.w1[j * n..(j + 1) * n];
            let mut a = self.b1[j];
            for i in 0..n {
                a += w[i] * (x[i] - mean[i]) * scale[i];
            }
            *h = fast_tanh(a);
        }
        for (k, o) in out.iter_mut().enumerate().take(self.n_out) {
            let w = &self.w2[k * self.n_hidden..(k + 1) * self.n_hidden];
            let mut a = self.b2[k];
            for (wj, hj) in w.iter().zip(hidden.iter()) {
                a += wj * hj;
            }
            *o = a;
        }
        let out = &mut out[..self.n_out];
        match self.output {
            OutputActivation::Softmax => softmax_inplace(out),
            OutputActivation::Sigmoid => {
                let mut s = 0.0;
                for v in out.iter_mut() {
                    *v = sigmoid(*v);
                    s += *v;
                }
                let s = s.max(1e-12);
                for v in out.iter_mut() {
                    *v /= s;
                }
            }
        }
    }

    /// Most probable class of one raw feature vector (allocates scratch: for
    /// tests and one-off calls).
    pub fn classify(&self, x: &[f32]) -> usize {
        let mut h = vec![0.0; self.n_hidden];
        let mut o = vec![0.0; self.n_out];
        self.forward_into(x, &mut h, &mut o);
        argmax(&o)
    }

    /// Standardised design matrix of `rows` (one sample per row) for faer.
    fn design(&self, x: &[Vec<f32>], rows: &[usize]) -> Mat<f32> {
        Mat::from_fn(rows.len(), self.n_in, |r, i| {
            (x[rows[r]][i] - self.mean[i]) * self.scale[i]
        })
    }

    /// Batch forward pass through faer: (hidden activations, outputs).
    fn forward_mat(&self, xb: &Mat<f32>, w1: &Mat<f32>, w2: &Mat<f32>) -> (Mat<f32>, Mat<f32>) {
        let mut h = xb * w1.transpose();
        for j in 0..h.ncols() {
            for r in 0..h.nrows() {
                h[(r, j)] = (h[(r, j)] + self.b1[j]).tanh();
            }
        }
        let mut z = &h * w2.transpose();
        let mut row = vec![0f32; self.n_out];
        for r in 0..z.nrows() {
            for k in 0..self.n_out {
                row[k] = z[(r, k)] + self.b2[k];
            }
            match self.output {
                OutputActivation::Softmax => softmax_inplace(&mut row),
                OutputActivation::Sigmoid => row.iter_mut().for_each(|v| *v = sigmoid(*v)),
            }
            for k in 0..self.n_out {
                z[(r, k)] = row[k];
            }
        }
        (h, z)
    }

    /// Trains on `x` (one feature vector per sample, all of one length) with
    /// labels `y` in `0..classes`; see the module docs for the method.
    ///
    /// # Errors
    /// [`RecognizeTrackError::OneClass`] when fewer than two classes have
    /// samples; [`RecognizeTrackError::InvalidParameter`] for empty or ragged
    /// input, labels out of range, a zero hidden layer, batch or epoch
    /// count, or a non-finite feature.
    pub fn train(
        x: &[Vec<f32>],
        y: &[usize],
        classes: usize,
        p: &TrainParams,
    ) -> Result<(Mlp, TrainReport)> {
        if x.is_empty() || x.len() != y.len() {
            return Err(param(
                "samples",
                "need as many labels as feature vectors, at least one",
            ));
        }
        let d = x[0].len();
        if d == 0 || x.iter().any(|v| v.len() != d) {
            return Err(param(
                "samples",
                "feature vectors must share one non-zero length",
            ));
        }
        if x.iter().any(|v| v.iter().any(|f| !f.is_finite())) {
            return Err(param("samples", "features must be finite"));
        }
        if y.iter().any(|&c| c >= classes) {
            return Err(param("labels", format!("labels must be < {classes}")));
        }
        if p.hidden == 0 || p.batch == 0 || p.epochs == 0 {
            return Err(param("train", "hidden, batch and epochs must be > 0"));
        }
        if !p.learning_rate.is_finite()
            || p.learning_rate <= 0.0
            || !(0.0..1.0).contains(&p.momentum)
        {
            return Err(param("train", "learning rate > 0 and momentum in [0, 1)"));
        }
        let mut counts = vec![0usize; classes];
        for &c in y {
            counts[c] += 1;
        }
        let present = counts.iter().filter(|&&n| n > 0).count();
        if present < 2 {
            return Err(RecognizeTrackError::OneClass { classes: present });
        }
        // Standardisation.
        let n = x.len();
        let mut mean = vec![0f32; d];
        let mut scale = vec![0f32; d];
        for i in 0..d {
            let m = x.iter().map(|v| v[i] as f64).sum::<f64>() / n as f64;
            let var = x.iter().map(|v| (v[i] as f64 - m).powi(2)).sum::<f64>() / n as f64;
            mean[i] = m as f32;
            scale[i] = if var > 1e-12 {
                (1.0 / var.sqrt()) as f32
            } else {
                0.0
            };
        }
        let mut rng = SplitMix64::new(p.seed);
        // Split: a seeded, stratified hold-out.
        let mut order: Vec<usize> = (0..n).collect();
        shuffle(&mut order, &mut rng);
        let (mut train, mut val) = (Vec::new(), Vec::new());
        let mut seen = vec![0usize; classes];
        for &i in &order {
            let c = y[i];
            let want_val = (counts[c] as f32 * p.validation).floor() as usize;
            if seen[c] < want_val && counts[c] - want_val >= 1 {
                val.push(i);
            } else {
                train.push(i);
            }
            seen[c] += 1;
        }
        let class_w: Vec<f32> = counts
            .iter()
            .map(|&k| {
                if k > 0 {
                    n as f32 / (present as f32 * k as f32)
                } else {
                    0.0
                }
            })
            .collect();
        let nh = p.hidden;
        let (r1, r2) = ((1.0 / d as f64).sqrt(), (1.0 / nh as f64).sqrt());
        let mut w1 = Mat::<f32>::from_fn(nh, d, |_, _| ((rng.uniform() * 2.0 - 1.0) * r1) as f32);
        let mut w2 = Mat::<f32>::from_fn(classes, nh, |_, _| {
            ((rng.uniform() * 2.0 - 1.0) * r2) as f32
        });
        let mut mlp = Mlp {
            n_in: d,
            n_hidden: nh,
            n_out: classes,
            w1: Vec::new(),
            b1: vec![0.0; nh],
            w2: Vec::new(),
            b2: vec![0.0; classes],
            output: p.output,
            mean,
            scale,
        };
        let mut v_w1 = Mat::<f32>::zeros(nh, d);
        let mut v_w2 = Mat::<f32>::zeros(classes, nh);
        let (mut v_b1, mut v_b2) = (vec![0f32; nh], vec![0f32; classes]);
        let xv = mlp.design(x, &val);
        let mut best = (
            f64::INFINITY,
            0usize,
            w1.clone(),
            w2.clone(),
            mlp.b1.clone(),
            mlp.b2.clone(),
        );
        let mut epochs_run = 0;
        for epoch in 0..p.epochs {
            epochs_run = epoch + 1;
            shuffle(&mut train, &mut rng);
            for chunk in train.chunks(p.batch) {
                let xb = mlp.design(x, chunk);
                let (h, yb) = mlp.forward_mat(&xb, &w1, &w2);
                // Output deltas, weighted per class.
                let mut dz = Mat::<f32>::zeros(chunk.len(), classes);
                for (r, &i) in chunk.iter().enumerate() {
                    let wgt = class_w[y[i]];
                    for k in 0..classes {
                        let t = if y[i] == k { 1.0 } else { 0.0 };
                        let yk = yb[(r, k)];
                        dz[(r, k)] = wgt
                            * match p.output {
                                OutputActivation::Softmax => yk - t,
                                OutputActivation::Sigmoid => (yk - t) * yk * (1.0 - yk),
                            };
                    }
                }
                let g_w2 = dz.transpose() * &h;
                let mut da = &dz * &w2;
                for j in 0..nh {
                    for r in 0..chunk.len() {
                        let hv = h[(r, j)];
                        da[(r, j)] *= 1.0 - hv * hv;
                    }
                }
                let g_w1 = da.transpose() * &xb;
                let (lr, mu) = (p.learning_rate, p.momentum);
                for k in 0..classes {
                    let g: f32 = (0..chunk.len()).map(|r| dz[(r, k)]).sum();
                    v_b2[k] = mu * v_b2[k] - lr * g;
                    mlp.b2[k] += v_b2[k];
                }
                for j in 0..nh {
                    let g: f32 = (0..chunk.len()).map(|r| da[(r, j)]).sum();
                    v_b1[j] = mu * v_b1[j] - lr * g;
                    mlp.b1[j] += v_b1[j];
                }
                for j in 0..w2.ncols() {
                    for k in 0..classes {
                        v_w2[(k, j)] = mu * v_w2[(k, j)] - lr * g_w2[(k, j)];
                        w2[(k, j)] += v_w2[(k, j)];
                    }
                }
                for i in 0..d {
                    for j in 0..nh {
                        v_w1[(j, i)] = mu * v_w1[(j, i)] - lr * g_w1[(j, i)];
                        w1[(j, i)] += v_w1[(j, i)];
                    }
                }
            }
            let score = if val.is_empty() {
                -(epoch as f64)
            } else {
                let (_, yv) = mlp.forward_mat(&xv, &w1, &w2);
                let mut loss = 0.0;
                for (r, &i) in val.iter().enumerate() {
                    loss -= class_w[y[i]] as f64 * (yv[(r, y[i])].max(1e-7) as f64).ln();
                }
                loss
            };
            if score < best.0 {
                best = (
                    score,
                    epoch,
                    w1.clone(),
                    w2.clone(),
                    mlp.b1.clone(),
                    mlp.b2.clone(),
                );
            } else if !val.is_empty() && epoch - best.1 >= p.patience {
                break;
            }
        }
        let (_, best_epoch, bw1, bw2, bb1, bb2) = best;
        mlp.w1 = (0..nh * d).map(|t| bw1[(t / d, t % d)]).collect();
        mlp.w2 = (0..classes * nh).map(|t| bw2[(t / nh, t % nh)]).collect();
        mlp.b1 = bb1;
        mlp.b2 = bb2;
        let train_accuracy = mlp.accuracy(x, y, &train);
        let validation_accuracy = if val.is_empty() {
            f64::NAN
        } else {
            mlp.accuracy(x, y, &val)
        };
        Ok((
            mlp,
            TrainReport {
                epochs: epochs_run,
                best_epoch,
                train_accuracy,
                validation_accuracy,
            },
        ))
    }

    /// Fraction of the samples `idx` classified as labelled.
    pub fn accuracy(&self, x: &[Vec<f32>], y: &[usize], idx: &[usize]) -> f64 {
        if idx.is_empty() {
            return f64::NAN;
        }
        let mut h = vec![0.0; self.n_hidden];
        let mut o = vec![0.0; self.n_out];
        let ok = idx
            .iter()
            .filter(|&&i| {
                self.forward_into(&x[i], &mut h, &mut o);
                argmax(&o) == y[i]
            })
            .count();
        ok as f64 / idx.len() as f64
    }

    /// Writes the model as text (one `key values...` line each).
    pub fn to_text(&self) -> String {
        let join = |v: &[f32]| {
            v.iter()
                .map(|x| format!("{x:e}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        format!(
            "mlp {} {} {} {}\nmean {}\nscale {}\nw1 {}\nb1 {}\nw2 {}\nb2 {}\n",
            self.n_in,
            self.n_hidden,
            self.n_out,
            match self.output {
                OutputActivation::Softmax => "softmax",
                OutputActivation::Sigmoid => "sigmoid",
            },
            join(&self.mean),
            join(&self.scale),
            join(&self.w1),
            join(&self.b1),
            join(&self.w2),
            join(&self.b2)
        )
    }

    /// Reads [`Mlp::to_text`] output.
    ///
    /// # Errors
    /// [`RecognizeTrackError::Model`] on any malformed line or length.
    pub fn from_text(text: &str) -> Result<Mlp> {
        let bad = |m: &str| RecognizeTrackError::Model(m.to_string());
        let mut lines = text.lines();
        let head: Vec<&str> = lines
            .next()
            .ok_or_else(|| bad("empty"))?
            .split_whitespace()
            .collect();
        if head.len() != 5 || head[0] != "mlp" {
            return Err(bad("first line must be `mlp IN HIDDEN OUT ACTIVATION`"));
        }
        let num = |s: &str| s.parse::<usize>().map_err(|_| bad("bad size"));
        let (n_in, n_hidden, n_out) = (num(head[1])?, num(head[2])?, num(head[3])?);
        let output = match head[4] {
            "softmax" => OutputActivation::Softmax,
            "sigmoid" => OutputActivation::Sigmoid,
            _ => return Err(bad("activation must be softmax or sigmoid")),
        };
        let mut vec_of = |key: &str, len: usize| -> Result<Vec<f32>> {
            let l = lines.next().ok_or_else(|| bad("truncated"))?;
            let mut it = l.split_whitespace();
            if it.next() != Some(key) {
                return Err(bad(&format!("expected line `{key}`")));
            }
            let v: Vec<f32> = it
                .map(|s| s.parse::<f32>().map_err(|_| bad("bad number")))
                .collect::<Result<_>>()?;
            if v.len() != len || v.iter().any(|x| !x.is_finite()) {
                return Err(bad(&format!("`{key}` needs {len} finite values")));
            }
            Ok(v)
        };
        Ok(Mlp {
            mean: vec_of("mean", n_in)?,
            scale: vec_of("scale", n_in)?,
            w1: vec_of("w1", n_hidden * n_in)?,
            b1: vec_of("b1", n_hidden)?,
            w2: vec_of("w2", n_out * n_hidden)?,
            b2: vec_of("b2", n_out)?,
            n_in,
            n_hidden,
            n_out,
            output,
        })
    }
}

/// Index of the largest value (first on ties).
pub fn argmax(v: &[f32]) -> usize {
    let mut best = 0;
    for (i, &x) in v.iter().enumerate() {
        if x > v[best] {
            best = i;
        }
    }
    best
}

pub(crate) fn shuffle<T>(v: &mut [T], rng: &mut SplitMix64) {
    for i in (1..v.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        v.swap(i, j);
    }
}

/// `tanh` as a rational function of odd degree 13 over even degree 6 on
/// `|x| <= 7.9053` (where `tanh` rounds to 1 in `f32`), clamped outside:
/// the minimax form Eigen evaluates (`generic_fast_tanh_float`), here in
/// scalar code the compiler inlines. Absolute error under `4e-7`, tested
/// against `f64::tanh`; it replaces libm's `tanhf`, which cost a sixth of
/// the best variant's frame time in the hidden layers of the per-cell
/// Gabor perceptron. Training keeps `f32::tanh`.
#[inline]
pub(crate) fn fast_tanh(x: f32) -> f32 {
    const CLAMP: f32 = 7.905_311;
    const A: [f32; 7] = [
        4.893_524_6e-3,
        6.372_619e-4,
        1.485_722_4e-5,
        5.122_297e-8,
        -8.604_672e-11,
        2.000_188e-13,
        -2.760_768_5e-16,
    ];
    const B: [f32; 4] = [4.893_525e-3, 2.268_434_6e-3, 1.185_347e-4, 1.198_258_4e-6];
    if x.abs() < 4e-4 {
        return x;
    }
    let x = x.clamp(-CLAMP, CLAMP);
    let x2 = x * x;
    let mut p = A[6];
    for &c in A[..6].iter().rev() {
        p = p * x2 + c;
    }
    let mut q = B[3];
    for &c in B[..3].iter().rev() {
        q = q * x2 + c;
    }
    x * p / q
}

#[cfg(test)]
mod tests {
    #[test]
    fn fast_tanh_is_within_4e_7_of_tanh() {
        let mut worst = 0f64;
        for i in -240_000..=240_000 {
            let x = i as f32 * 5e-5;
            let e = (f64::from(super::fast_tanh(x)) - f64::from(x).tanh()).abs();
            worst = worst.max(e);
        }
        assert!(worst < 4e-7, "max error {worst:e}");
        // Saturated far out, and odd.
        assert!((1.0 - super::fast_tanh(1e6)).abs() < 4e-7);
        assert_eq!(super::fast_tanh(-1e6), -super::fast_tanh(1e6));
        assert!(super::fast_tanh(f32::NAN).is_nan());
    }

    use super::*;

    fn blobs(n: usize, seed: u64) -> (Vec<Vec<f32>>, Vec<usize>) {
        let mut r = SplitMix64::new(seed);
        let centres = [[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]];
        let mut x = Vec::new();
        let mut y = Vec::new();
        for i in 0..n {
            let c = i % 3;
            x.push(vec![
                (centres[c][0] + r.normal()) as f32,
                (centres[c][1] + r.normal()) as f32,
            ]);
            y.push(c);
        }
        (x, y)
    }

    #[test]
    fn learns_three_gaussian_blobs_and_is_seeded() {
        let (x, y) = blobs(300, 1);
        let p = TrainParams {
            hidden: 16,
            learning_rate: 0.01,
            ..Default::default()
        };
        let (m, rep) = Mlp::train(&x, &y, 3, &p).unwrap();
        // Bayes accuracy of these blobs is about 0.97.
        assert!(rep.train_accuracy > 0.9, "{rep:?}");
        assert!(rep.validation_accuracy > 0.85, "{rep:?}");
        let (m2, _) = Mlp::train(&x, &y, 3, &p).unwrap();
        assert_eq!(m, m2);
    }

    #[test]
    fn sigmoid_outputs_learn_too() {
        let (x, y) = blobs(300, 2);
        let p = TrainParams {
            hidden: 16,
            learning_rate: 0.05,
            output: OutputActivation::Sigmoid,
            ..Default::default()
        };
        let (_, rep) = Mlp::train(&x, &y, 3, &p).unwrap();
        assert!(rep.train_accuracy > 0.85, "{rep:?}");
    }

    #[test]
    fn plain_forward_agrees_with_faer_forward() {
        let (x, y) = blobs(60, 3);
        let p = TrainParams {
            hidden: 7,
            epochs: 5,
            ..Default::default()
        };
        let (m, _) = Mlp::train(&x, &y, 3, &p).unwrap();
        let w1 = Mat::<f32>::from_fn(7, 2, |j, i| m.w1[j * 2 + i]);
        let w2 = Mat::<f32>::from_fn(3, 7, |k, j| m.w2[k * 7 + j]);
        let rows: Vec<usize> = (0..60).collect();
        let (_, ym) = m.forward_mat(&m.design(&x, &rows), &w1, &w2);
        let (mut h, mut o) = (vec![0.0; 7], vec![0.0; 3]);
        for r in 0..60 {
            m.forward_into(&x[r], &mut h, &mut o);
            for k in 0..3 {
                assert!((o[k] - ym[(r, k)]).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn one_class_is_a_typed_error() {
        let x = vec![vec![1.0], vec![2.0]];
        let e = Mlp::train(&x, &[1, 1], 3, &TrainParams::default()).unwrap_err();
        assert!(matches!(e, RecognizeTrackError::OneClass { classes: 1 }));
        let e = Mlp::train(&x, &[0, 5], 3, &TrainParams::default()).unwrap_err();
        assert!(matches!(e, RecognizeTrackError::InvalidParameter { .. }));
    }

    #[test]
    fn text_round_trip() {
        let (x, y) = blobs(30, 4);
        let (m, _) = Mlp::train(
            &x,
            &y,
            3,
            &TrainParams {
                hidden: 5,
                epochs: 3,
                ..Default::default()
            },
        )
        .unwrap();
        let back = Mlp::from_text(&m.to_text()).unwrap();
        for v in &x {
            assert_eq!(m.classify(v), back.classify(v));
        }
        assert!(matches!(
            Mlp::from_text("mlp 1 2"),
            Err(RecognizeTrackError::Model(_))
        ));
    }
}
