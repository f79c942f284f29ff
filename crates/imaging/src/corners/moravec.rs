//! Moravec (1980) interest operator: the minimum, over a few unit shifts,
//! of the windowed sum of squared differences between the image and its
//! shifted copy. High only where every direction changes the patch.

use crate::border::Border;
use crate::error::{ImagingError, Result};
use crate::filter::separable::{for_each_row, sep_filter_into};
use crate::image::{Image, ImageMut, ImageRef};

/// The unit shifts Moravec's operator compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MoravecShifts {
    /// `(1,0), (0,1), (1,1), (-1,1)`: Moravec's four principal directions.
    #[default]
    Four,
    /// The four above and their opposites (all 8 neighbours).
    Eight,
}

impl MoravecShifts {
    fn list(self) -> &'static [(isize, isize)] {
        const ALL: [(isize, isize); 8] = [
            (1, 0),
            (0, 1),
            (1, 1),
            (-1, 1),
            (-1, 0),
            (0, -1),
            (-1, -1),
            (1, -1),
        ];
        match self {
            MoravecShifts::Four => &ALL[..4],
            MoravecShifts::Eight => &ALL,
        }
    }
}

/// Parameters of [`moravec`].
///
/// # Example
/// ```
/// use imaging::corners::{MoravecParams, MoravecShifts};
/// let p = MoravecParams::new(5).with_shifts(MoravecShifts::Eight);
/// assert_eq!(p.window, 5);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct MoravecParams {
    /// Odd side of the summation window (Moravec used 3 to 9; default 3).
    pub window: usize,
    /// Shift set.
    pub shifts: MoravecShifts,
    /// Border rule for shifted pixels and window sums.
    pub border: Border,
}

impl Default for MoravecParams {
    fn default() -> Self {
        MoravecParams {
            window: 3,
            shifts: MoravecShifts::Four,
            border: Border::Reflect101,
        }
    }
}

impl MoravecParams {
    /// A `window x window` operator with four shifts, reflect-101 border.
    pub fn new(window: usize) -> Self {
        MoravecParams {
            window,
            ..Default::default()
        }
    }
    /// Replaces the shift set.
    pub fn with_shifts(mut self, shifts: MoravecShifts) -> Self {
        self.shifts = shifts;
        self
    }
    /// Replaces the border rule.
    pub fn with_border(mut self, border: Border) -> Self {
        self.border = border;
        self
    }
}

/// Moravec cornerness `min_s sum_{q in W(p)} D_s(q)` with
/// `D_s(q) = (I~(q + s) - I(q))^2`, `I~` the image extended by the border
/// rule, and the window sum taken over `D_s` extended by the same rule.
/// Output (same size as `src`) is in squared grey levels, exact for windows
/// up to 15x15 (integer sums below 2^24).
///
/// # Errors
/// [`ImagingError::SizeMismatch`] if `dst` differs in size,
/// [`ImagingError::InvalidParameter`] for an even or zero window.
pub fn moravec_into(
    src: ImageRef<'_, u8>,
    mut dst: ImageMut<'_, f32>,
    params: &MoravecParams,
) -> Result<()> {
    dst.expect_dims(src.dims(), "moravec destination")?;
    if params.window % 2 == 0 {
        return Err(ImagingError::param("window", "must be odd"));
    }
    let (w, h) = src.dims();
    let ones = vec![1f32; params.window];
    let mut diff = Image::<f32>::zeros_like(src);
    let mut sum = Image::<f32>::zeros_like(src);
    dst.fill(f32::INFINITY);
    let border = params.border;
    for &(u, v) in params.shifts.list() {
        for_each_row(
            diff.as_mut(),
            || (),
            |_, y, out| {
                let row = src.row(y);
                let Some(ys) = border.index(y as isize + v, h) else {
                    for (o, &p) in out.iter_mut().zip(row) {
                        *o = (p as f32) * (p as f32);
                    }
                    return;
                };
                let srow = src.row(ys);
                let sq = |a: u8, b: u8| {
                    let d = a as f32 - b as f32;
                    d * d
                };
                // Interior columns: x + u inside the row.
                let lo = (-u).max(0) as usize;
                let hi = (w as isize - u.max(0)).max(lo as isize) as usize;
                for x in (0..lo).chain(hi.max(lo)..w) {
                    let q = border.index(x as isize + u, w).map_or(0, |xs| srow[xs]);
                    out[x] = sq(q, row[x]);
                }
                let shifted = &srow[(lo as isize + u) as usize..(hi as isize + u) as usize];
                for ((o, &a), &b) in out[lo..hi].iter_mut().zip(shifted).zip(&row[lo..hi]) {
                    *o = sq(a, b);
                }
            },
        );
        sep_filter_into(diff.as_ref(), sum.as_mut(), &ones, &ones, border)?;
        for y in 0..h {
            for (d, &s) in dst.row_mut(y).iter_mut().zip(sum.row(y)) {
                *d = d.min(s);
            }
        }
    }
    Ok(())
}

/// Allocating form of [`moravec_into`].
///
/// # Errors
/// As [`moravec_into`].
///
/// # Example
/// ```
/// use imaging::{Image, corners::{moravec, MoravecParams}};
/// let img = Image::<u8>::from_fn(16, 16, |x, y| if x >= 8 && y >= 8 { 100 } else { 0 })?;
/// let m = moravec(img.as_ref(), &MoravecParams::default())?;
/// assert!(m.get(8, 8) > 0.0);   // corner
/// assert_eq!(m.get(12, 8), 0.0); // on an edge one shift costs nothing
/// # Ok::<(), imaging::ImagingError>(())
/// ```
pub fn moravec(src: ImageRef<'_, u8>, params: &MoravecParams) -> Result<Image<f32>> {
    let mut dst = Image::zeros_like(src);
    moravec_into(src, dst.as_mut(), params)?;
    Ok(dst)
}

/// Plain per-pixel reference of [`moravec_into`].
#[cfg(any(test, feature = "reference"))]
pub fn moravec_reference(src: ImageRef<'_, u8>, params: &MoravecParams) -> Image<f32> {
    let (w, h) = src.dims();
    let b = params.border;
    let r = (params.window / 2) as isize;
    let px = |x: isize, y: isize| match (b.index(x, w), b.index(y, h)) {
        (Some(x), Some(y)) => src.get(x, y) as f64,
        _ => 0.0,
    };
    Image::from_fn(w, h, |x, y| {
        let mut best = f64::INFINITY;
        for &(u, v) in params.shifts.list() {
            let mut e = 0.0;
            for j in -r..=r {
                for i in -r..=r {
                    let (Some(qx), Some(qy)) =
                        (b.index(x as isize + i, w), b.index(y as isize + j, h))
                    else {
                        continue;
                    };
                    let d = px(qx as isize + u, qy as isize + v) - src.get(qx, qy) as f64;
                    e += d * d;
                }
            }
            best = best.min(e);
        }
        best as f32
    })
    .unwrap()
}
