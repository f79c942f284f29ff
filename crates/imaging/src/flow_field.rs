//! Conventions of dense flow fields ([`FlowField`](crate::FlowField)) that
//! every crate reading, scoring or drawing them must share: which vectors
//! mean "unknown".
//!
//! Middlebury's `flowIO` / `colorcode` (Baker et al., IJCV 2011) mark unknown
//! ground truth with a huge component (`UNKNOWN_FLOW = 1e10`) and test it as
//! `fabs(u) > UNKNOWN_FLOW_THRESH || fabs(v) > UNKNOWN_FLOW_THRESH ||
//! isnan(u) || isnan(v)` with `UNKNOWN_FLOW_THRESH = 1e9`. It is defined
//! here, the lowest crate both `formats` (`.flo` and KITTI files) and `flow`
//! (the metrics) depend on, so a vector is unknown to all of them or to none.

use crate::pixel::FlowVec;

/// Flow components whose absolute value is above this are unknown
/// (Middlebury's `UNKNOWN_FLOW_THRESH`); exactly `1e9` is still known.
pub const UNKNOWN_FLOW_THRESH: f32 = 1e9;

/// Whether a flow vector is unknown: a component above
/// [`UNKNOWN_FLOW_THRESH`] in absolute value (infinities included), or NaN.
///
/// # Example
/// ```
/// use imaging::flow_field::{UNKNOWN_FLOW_THRESH, is_unknown};
/// assert!(!is_unknown([UNKNOWN_FLOW_THRESH, -UNKNOWN_FLOW_THRESH]));
/// assert!(is_unknown([1e10, 0.0]));
/// assert!(is_unknown([0.0, f32::NAN]));
/// ```
#[inline]
pub fn is_unknown(f: FlowVec) -> bool {
    // Written so that NaN, for which every comparison is false, is unknown.
    !(f[0].abs() <= UNKNOWN_FLOW_THRESH && f[1].abs() <= UNKNOWN_FLOW_THRESH)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The boundary is Middlebury's `> thresh`: 1e9 itself is known, the
    /// next float above it is not, on either component and either sign.
    #[test]
    fn threshold_boundary_is_strictly_above() {
        let t = UNKNOWN_FLOW_THRESH;
        let above = f32::from_bits(t.to_bits() + 1);
        let below = f32::from_bits(t.to_bits() - 1);
        for s in [1.0f32, -1.0] {
            assert!(!is_unknown([s * t, 0.0]));
            assert!(!is_unknown([0.0, s * t]));
            assert!(!is_unknown([s * below, s * below]));
            assert!(is_unknown([s * above, 0.0]));
            assert!(is_unknown([0.0, s * above]));
        }
        assert!(is_unknown([1e10, 1e10]));
        assert!(is_unknown([f32::INFINITY, 0.0]));
        assert!(is_unknown([0.0, f32::NEG_INFINITY]));
        assert!(is_unknown([f32::NAN, 0.0]));
        assert!(is_unknown([0.0, f32::NAN]));
        assert!(!is_unknown([0.0, 0.0]));
        assert!(!is_unknown([-3.5, 1e8]));
    }
}
