//! Border handling: what a kernel reads outside the image.

/// How pixels outside the image are defined.
///
/// Names follow OpenCV's `BORDER_*` constants; the default, `Reflect101`, is
/// OpenCV's default too, so filters match `cv2` outputs at the border.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
#[non_exhaustive]
pub enum Border {
    /// `aaa|abcd|ddd`: the edge pixel repeats.
    Replicate,
    /// `dcb|abcd|cba`: mirror without repeating the edge pixel (OpenCV `BORDER_REFLECT_101`).
    #[default]
    Reflect101,
    /// `cba|abcd|dcb`: mirror repeating the edge pixel (OpenCV `BORDER_REFLECT`).
    Reflect,
    /// Zero outside.
    Zero,
}

impl Border {
    /// Maps a possibly outside index `i` onto `0..n`, or `None` for
    /// [`Border::Zero`] outside. `n` must be at least 1.
    ///
    /// # Example
    /// ```
    /// use imaging::Border;
    /// assert_eq!(Border::Reflect101.index(-1, 5), Some(1));
    /// assert_eq!(Border::Replicate.index(7, 5), Some(4));
    /// assert_eq!(Border::Reflect.index(-1, 5), Some(0));
    /// assert_eq!(Border::Zero.index(5, 5), None);
    /// ```
    #[inline]
    pub fn index(self, i: isize, n: usize) -> Option<usize> {
        let n = n as isize;
        if (0..n).contains(&i) {
            return Some(i as usize);
        }
        match self {
            Border::Zero => None,
            Border::Replicate => Some(i.clamp(0, n - 1) as usize),
            Border::Reflect101 => {
                if n == 1 {
                    return Some(0);
                }
                let period = 2 * (n - 1);
                let mut j = i.rem_euclid(period);
                if j >= n {
                    j = period - j;
                }
                Some(j as usize)
            }
            Border::Reflect => {
                let period = 2 * n;
                let mut j = i.rem_euclid(period);
                if j >= n {
                    j = period - 1 - j;
                }
                Some(j as usize)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflect101_far_outside() {
        // n = 4: ... 2 1 | 0 1 2 3 | 2 1 0 1 2 3 ...
        let got: Vec<_> = (-4..10)
            .map(|i| Border::Reflect101.index(i, 4).unwrap())
            .collect();
        assert_eq!(got, vec![2, 3, 2, 1, 0, 1, 2, 3, 2, 1, 0, 1, 2, 3]);
        assert_eq!(Border::Reflect101.index(-3, 1), Some(0));
    }

    #[test]
    fn reflect_repeats_the_edge() {
        let got: Vec<_> = (-3..6)
            .map(|i| Border::Reflect.index(i, 3).unwrap())
            .collect();
        assert_eq!(got, vec![2, 1, 0, 0, 1, 2, 2, 1, 0]);
    }
}
