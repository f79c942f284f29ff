//! ChangeDetection.net (CDnet) evaluation: confusion counts and the
//! standard measures.
//!
//! Rules (Goyette et al., *changedetection.net: A new change detection
//! benchmark dataset*, CVPRW 2012): only frames inside `temporalROI.txt`
//! (read by `formats::TemporalRoi`; the caller picks the frames) and pixels
//! where `ROI.bmp` is nonzero count. Ground truth 255 is motion
//! (positive); 0 (static) and 50 (hard shadow) are negative; 85 (outside
//! ROI) and 170 (unknown motion) are ignored. A result pixel is positive
//! when it is 255 — shadow labels (127) count as background, as in the
//! CDnet comparator, which counts a result pixel as foreground only at 255.

use crate::error::Result;
use imaging::ImageRef;
use imaging::labels::{CDNET_MOTION, CDNET_OUTSIDE_ROI, CDNET_UNKNOWN, FOREGROUND};

/// Confusion counts over the evaluated pixels of one or more frames.
///
/// # Example
/// ```
/// use detection::metrics::Confusion;
/// use imaging::Image;
/// let gt = Image::<u8>::from_vec(4, 1, vec![255, 0, 50, 170])?;
/// let res = Image::<u8>::from_vec(4, 1, vec![255, 255, 0, 255])?;
/// let roi = Image::<u8>::filled(4, 1, 255)?;
/// let mut c = Confusion::default();
/// c.add_frame(res.as_ref(), gt.as_ref(), roi.as_ref())?;
/// assert_eq!((c.tp, c.fp, c.tn, c.fn_), (1, 1, 1, 0));
/// assert!((c.f_measure() - 2.0 / 3.0).abs() < 1e-12);
/// # Ok::<(), detection::DetectionError>(())
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Confusion {
    /// True positives.
    pub tp: u64,
    /// False positives.
    pub fp: u64,
    /// True negatives.
    pub tn: u64,
    /// False negatives.
    pub fn_: u64,
}

impl Confusion {
    /// Adds one frame: `result` (255 = foreground, anything else background),
    /// `gt` (CDnet labels) and `roi` (nonzero = evaluated), all the same size.
    ///
    /// # Errors
    /// `ImagingError::SizeMismatch` if the three differ in size.
    pub fn add_frame(
        &mut self,
        result: ImageRef<'_, u8>,
        gt: ImageRef<'_, u8>,
        roi: ImageRef<'_, u8>,
    ) -> Result<()> {
        gt.expect_dims(result.dims(), "ground truth")?;
        roi.expect_dims(result.dims(), "ROI")?;
        let mut c = [0u64; 4]; // tp fp tn fn
        for ((r, g), m) in result.rows().zip(gt.rows()).zip(roi.rows()) {
            for ((&r, &g), &m) in r.iter().zip(g).zip(m) {
                if m == 0 || g == CDNET_OUTSIDE_ROI || g == CDNET_UNKNOWN {
                    continue;
                }
                let pos = r == FOREGROUND;
                let truth = g == CDNET_MOTION;
                let idx = match (pos, truth) {
                    (true, true) => 0,
                    (true, false) => 1,
                    (false, false) => 2,
                    (false, true) => 3,
                };
                c[idx] += 1;
            }
        }
        self.tp += c[0];
        self.fp += c[1];
        self.tn += c[2];
        self.fn_ += c[3];
        Ok(())
    }

    /// Adds another set of counts.
    pub fn merge(&mut self, other: &Confusion) {
        self.tp += other.tp;
        self.fp += other.fp;
        self.tn += other.tn;
        self.fn_ += other.fn_;
    }

    fn ratio(a: u64, b: u64) -> f64 {
        if b == 0 { 0.0 } else { a as f64 / b as f64 }
    }
    /// Evaluated pixels.
    pub fn total(&self) -> u64 {
        self.tp + self.fp + self.tn + self.fn_
    }
    /// Recall TP / (TP + FN) (0 when undefined).
    pub fn recall(&self) -> f64 {
        Self::ratio(self.tp, self.tp + self.fn_)
    }
    /// Precision TP / (TP + FP) (0 when undefined).
    pub fn precision(&self) -> f64 {
        Self::ratio(self.tp, self.tp + self.fp)
    }
    /// Specificity TN / (TN + FP).
    pub fn specificity(&self) -> f64 {
        Self::ratio(self.tn, self.tn + self.fp)
    }
    /// False positive rate FP / (FP + TN).
    pub fn fpr(&self) -> f64 {
        Self::ratio(self.fp, self.fp + self.tn)
    }
    /// False negative rate FN / (TP + FN).
    pub fn fnr(&self) -> f64 {
        Self::ratio(self.fn_, self.tp + self.fn_)
    }
    /// Percentage of wrong classifications, 100 (FN + FP) / total.
    pub fn pwc(&self) -> f64 {
        100.0 * Self::ratio(self.fn_ + self.fp, self.total())
    }
    /// F-measure 2 P R / (P + R) = 2 TP / (2 TP + FP + FN) (0 when undefined).
    pub fn f_measure(&self) -> f64 {
        Self::ratio(2 * self.tp, 2 * self.tp + self.fp + self.fn_)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use imaging::Image;

    #[test]
    fn cdnet_rules_by_hand() {
        // gt:  255 255 0 0 50 50 85 170 255
        // res: 255 0  255 0 255 0 255 255 127 ; roi all but last pixel... last is inside too
        let gt = Image::from_vec(9, 1, vec![255, 255, 0, 0, 50, 50, 85, 170, 255]).unwrap();
        let res = Image::from_vec(9, 1, vec![255, 0, 255, 0, 255, 0, 255, 255, 127]).unwrap();
        let roi = Image::filled(9, 1, 1u8).unwrap();
        let mut c = Confusion::default();
        c.add_frame(res.as_ref(), gt.as_ref(), roi.as_ref())
            .unwrap();
        // 255/255 tp; 0/255 fn; 255/0 fp; 0/0 tn; 255/50 fp; 0/50 tn; 85,170 ignored; 127/255 fn
        assert_eq!(
            c,
            Confusion {
                tp: 1,
                fp: 2,
                tn: 2,
                fn_: 2
            }
        );
        assert!((c.recall() - 1.0 / 3.0).abs() < 1e-12);
        assert!((c.precision() - 1.0 / 3.0).abs() < 1e-12);
        assert!((c.pwc() - 100.0 * 4.0 / 7.0).abs() < 1e-9);
        assert!((c.fpr() - 0.5).abs() < 1e-12);
        assert!((c.fnr() - 2.0 / 3.0).abs() < 1e-12);
        assert!((c.specificity() - 0.5).abs() < 1e-12);
        // Outside the spatial ROI nothing counts.
        let roi0 = Image::filled(9, 1, 0u8).unwrap();
        let mut z = Confusion::default();
        z.add_frame(res.as_ref(), gt.as_ref(), roi0.as_ref())
            .unwrap();
        assert_eq!(z.total(), 0);
        assert_eq!(z.f_measure(), 0.0);
    }

    #[test]
    fn size_mismatch_is_an_error() {
        let a = Image::<u8>::new(3, 2).unwrap();
        let b = Image::<u8>::new(2, 3).unwrap();
        let mut c = Confusion::default();
        assert!(matches!(
            c.add_frame(a.as_ref(), b.as_ref(), a.as_ref()),
            Err(crate::DetectionError::Imaging(
                imaging::ImagingError::SizeMismatch {
                    expected: (3, 2),
                    actual: (2, 3),
                    what: "ground truth"
                }
            ))
        ));
        // Nothing was counted.
        assert_eq!(c, Confusion::default());
    }
}
