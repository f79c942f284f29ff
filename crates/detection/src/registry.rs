//! Detectors by name: the table the CLI lists in `--help` and builds from
//! `--method NAME --set key=value`.
//!
//! Every method's parameters are strings here (`key=value`), parsed and
//! range-checked with typed errors: an unknown method lists the valid
//! names, an unknown key lists the method's keys, an unparsable value names
//! the key and what was expected, and an out-of-range value fails in the
//! detector's own constructor (`InvalidParameter`, e.g. a negative learning
//! rate or `n_mixtures=0`).

use crate::differencing::{CumulativeDifferenceParams, FrameDifferenceParams, MovingEdgesParams};
use crate::error::{DetectionError, Result};
use crate::horprasert::HorprasertParams;
use crate::median::MedianParams;
use crate::mog::MogParams;
use crate::mog2::Mog2Params;
use crate::running_average::RunningAverageParams;
use crate::sample_consensus::SampleConsensusParams;
use crate::{
    CumulativeDifference, Detector, FrameDifference, Horprasert, MedianBackground, Mog, Mog2,
    MovingEdges, RunningAverage, SampleConsensus,
};
use std::str::FromStr;

/// One registered detection method (the shared row type).
pub use imaging::registry::MethodInfo;

const METHODS: &[MethodInfo] = &[
    MethodInfo {
        name: "frame-difference",
        description: "two-frame differencing |I_n - I_{n-1}| >= T (edges of moving objects)",
        params: &[("threshold", "25", "T, 1..=255, max over channels")],
    },
    MethodInfo {
        name: "three-frame-difference",
        description: "three-frame differencing (Kameda-Minoh): the object of frame n-1, without uncovered background",
        params: &[("threshold", "25", "T, 1..=255, max over channels")],
    },
    MethodInfo {
        name: "cumulative-difference",
        description: "cumulative difference image over a sliding window (the object's path)",
        params: &[
            ("frames", "5", "window length n, >= 2"),
            ("threshold", "25", "threshold on the weighted sum, > 0"),
        ],
    },
    MethodInfo {
        name: "moving-edges",
        description: "moving edges: Sobel magnitude times frame difference",
        params: &[(
            "threshold",
            "25",
            "T on the geometric mean of edge and difference, > 0",
        )],
    },
    MethodInfo {
        name: "running-average",
        description: "running-average background B = (1-a) B + a F, |F - B| >= T",
        params: &[
            (
                "learning_rate",
                "0.004",
                "a, the weight of the new frame, in [0, 1]",
            ),
            ("threshold", "25", "T, > 0"),
            ("selective", "false", "update only background pixels"),
        ],
    },
    MethodInfo {
        name: "median",
        description: "median of the last K frames as background, |F - median| >= T",
        params: &[
            ("window", "31", "K frames, 1..=255"),
            ("threshold", "25", "T, > 0"),
            (
                "low_threshold",
                "none",
                "hysteresis low threshold, > 0, or none",
            ),
        ],
    },
    MethodInfo {
        name: "mog",
        description: "Stauffer-Grimson / KaewTraKulPong mixture of Gaussians (OpenCV bgsegm MOG)",
        params: &[
            (
                "history",
                "200",
                "frames; automatic rate 1/min(n, history), >= 1",
            ),
            ("n_mixtures", "5", "K Gaussians per pixel, 1..=8"),
            (
                "background_ratio",
                "0.7",
                "weight mass of the background, (0, 1]",
            ),
            ("noise_sigma", "15", "lower bound of sigma, > 0"),
            (
                "var_threshold",
                "6.25",
                "squared match distance in sigmas, > 0",
            ),
            ("learning_rate", "auto", "fixed rate in [0, 1], or auto"),
        ],
    },
    MethodInfo {
        name: "mog2",
        description: "Zivkovic's adaptive mixture with shadows (OpenCV MOG2 semantics)",
        params: &[
            (
                "history",
                "500",
                "frames; automatic rate 1/min(2n, history), >= 1",
            ),
            (
                "var_threshold",
                "16",
                "T_b, squared Mahalanobis threshold, > 0",
            ),
            ("detect_shadows", "true", "label shadows 127"),
            ("n_mixtures", "5", "maximum Gaussians per pixel, 1..=255"),
            (
                "background_ratio",
                "0.9",
                "T_B, weight mass of the background, [0, 1]",
            ),
            (
                "var_threshold_gen",
                "9",
                "T_g, squared distance to update a component, > 0",
            ),
            ("var_init", "15", "variance of a new component, > 0"),
            ("var_min", "4", "lower variance bound, > 0"),
            ("var_max", "75", "upper variance bound, > 0"),
            (
                "complexity_reduction",
                "0.05",
                "c_T, Dirichlet prior, [0, 1]",
            ),
            (
                "shadow_threshold",
                "0.5",
                "tau, darkest shadow ratio, [0, 1]",
            ),
            ("learning_rate", "auto", "fixed rate in [0, 1], or auto"),
        ],
    },
    MethodInfo {
        name: "horprasert",
        description: "Horprasert brightness/chromaticity model with shadows and highlights",
        params: &[
            (
                "training_frames",
                "30",
                "frames to estimate the model, >= 2",
            ),
            ("tau_cd", "8", "chromaticity distortion threshold"),
            ("tau_a1", "6", "upper brightness bound of background"),
            (
                "tau_a2",
                "-6",
                "lower brightness bound of background, < tau_a1",
            ),
            (
                "tau_alo",
                "-40",
                "darker than this is foreground, not shadow",
            ),
            (
                "tau_ahi",
                "40",
                "gray input: brighter than this is foreground",
            ),
            (
                "min_shadow_brightness",
                "0.5",
                "a shadow keeps at least this brightness",
            ),
            ("min_sigma", "2", "floor of s, > 0"),
            (
                "learning_rate",
                "0.005",
                "adaptation rate at background pixels, [0, 1]",
            ),
        ],
    },
    MethodInfo {
        name: "sample-consensus",
        description: "sample-consensus model (ViBe family, with SuBSENSE-style spatial consistency): best on CDnet",
        params: &[
            ("samples", "20", "N samples per pixel, 1..=255"),
            ("radius", "20", "match radius, gray, L1"),
            (
                "radius_color",
                "46",
                "match radius, colour, L1 over 3 channels",
            ),
            (
                "min_matches",
                "2",
                "matches needed for background, 1..=samples",
            ),
            ("subsampling", "16", "phi: update probability 1/phi, >= 1"),
            ("spatial_passes", "8", "3x3 majority passes on the raw mask"),
            (
                "neighbour_matching",
                "true",
                "match the neighbours' samples at edges (jitter)",
            ),
            (
                "fast_start",
                "100",
                "frames of fast blind update at the start",
            ),
            ("fast_subsampling", "2", "phi during the fast start, >= 1"),
            (
                "fast_start_still",
                "true",
                "fast start updates only pixels still since the previous frame",
            ),
            (
                "edge_threshold",
                "400",
                "local contrast needed for neighbour matching",
            ),
            (
                "shadows",
                "true",
                "label cast shadows 127 (colour input): darker copies of a sample",
            ),
            (
                "shadow_tau",
                "0.5",
                "darkest shadow brightness ratio, (0, 1)",
            ),
            (
                "shadow_radius",
                "3",
                "largest colour distortion of a shadow, L1",
            ),
            ("seed", "24301", "seed of the reproducible random choices"),
            (
                "max_shift",
                "3",
                "camera-jitter compensation: largest global shift searched, 0 = off",
            ),
        ],
    },
];

/// All registered methods, in the order `--help` lists them.
pub fn methods() -> &'static [MethodInfo] {
    METHODS
}

/// The method called `name`, if any.
pub fn info(name: &str) -> Option<&'static MethodInfo> {
    imaging::registry::find(METHODS, name)
}

/// Builds the detector `name` with its defaults overridden by `settings`
/// (`(key, value)` pairs, later ones win).
///
/// # Errors
/// [`DetectionError::UnknownMethod`] (listing the valid names),
/// [`DetectionError::UnknownKey`] (listing the method's keys),
/// [`DetectionError::BadValue`] for a value that does not parse, and the
/// constructor's `InvalidParameter` for a value out of range.
///
/// # Example
/// ```
/// use detection::registry::by_name;
/// let d = by_name("mog2", &[("history".into(), "100".into())])?;
/// assert_eq!(d.name(), "mog2");
/// use detection::DetectionError;
/// assert!(matches!(
///     by_name("mog2", &[("learning_rate".into(), "-0.1".into())]),
///     Err(DetectionError::Imaging(imaging::ImagingError::InvalidParameter { .. }))
/// ));
/// assert!(matches!(
///     by_name("mog2", &[("k".into(), "1".into())]),
///     Err(DetectionError::UnknownKey { .. })
/// ));
/// # Ok::<(), detection::DetectionError>(())
/// ```
pub fn by_name(name: &str, settings: &[(String, String)]) -> Result<Box<dyn Detector>> {
    let Some(info) = info(name) else {
        return Err(DetectionError::UnknownMethod {
            name: name.to_string(),
            valid: imaging::registry::names(METHODS),
        });
    };
    if let Some(k) = info.unknown_key(settings) {
        return Err(DetectionError::UnknownKey {
            method: info.name,
            key: k.to_string(),
            valid: info.keys(),
        });
    }
    Ok(match info.name {
        "frame-difference" | "three-frame-difference" => {
            let mut p = FrameDifferenceParams {
                three_frame: info.name == "three-frame-difference",
                ..Default::default()
            };
            apply(info, settings, |k, v| match k {
                "threshold" => set(&mut p.threshold, v),
                _ => unreachable_key(),
            })?;
            Box::new(FrameDifference::new(p)?)
        }
        "cumulative-difference" => Box::new(CumulativeDifference::new(cumulative_params(
            info, settings,
        )?)?),
        "moving-edges" => {
            let mut p = MovingEdgesParams::default();
            apply(info, settings, |k, v| match k {
                "threshold" => set(&mut p.threshold, v),
                _ => unreachable_key(),
            })?;
            Box::new(MovingEdges::new(p)?)
        }
        "running-average" => Box::new(RunningAverage::new(running_average_params(
            info, settings,
        )?)?),
        "median" => Box::new(MedianBackground::new(median_params(info, settings)?)?),
        "mog" => Box::new(Mog::new(mog_params(info, settings)?)?),
        "mog2" => Box::new(Mog2::new(mog2_params(info, settings)?)?),
        "horprasert" => Box::new(Horprasert::new(horprasert_params(info, settings)?)?),
        _ => {
            let mut st = crate::stabilise::StabiliseParams::default();
            let rest: Vec<(String, String)> = settings
                .iter()
                .filter(|(k, _)| k != "max_shift")
                .cloned()
                .collect();
            apply(info, settings, |k, v| match k {
                "max_shift" => set(&mut st.max_shift, v),
                _ => Ok(()),
            })?;
            let sc = SampleConsensus::new(sample_consensus_params(info, &rest)?)?;
            Box::new(crate::stabilise::Stabilised::new(sc, st)?)
        }
    })
}

type SetResult = std::result::Result<(), String>;

fn unreachable_key() -> SetResult {
    // Keys were checked against the table before; a key in the table but
    // not handled here is a bug of this module, reported as a bad value.
    Err("parameter listed but not handled (bug)".into())
}

/// Runs `f(key, value)` for every setting, turning its message into [`DetectionError::BadValue`].
fn apply(
    info: &'static MethodInfo,
    settings: &[(String, String)],
    mut f: impl FnMut(&str, &str) -> SetResult,
) -> Result<()> {
    for (k, v) in settings {
        f(k, v).map_err(|reason| DetectionError::BadValue {
            method: info.name,
            key: k.clone(),
            value: v.clone(),
            reason,
        })?;
    }
    Ok(())
}

trait Value: Sized {
    fn parse_value(v: &str) -> std::result::Result<Self, String>;
}

macro_rules! number_value {
    ($($t:ty => $what:literal),*) => {$(
        impl Value for $t {
            fn parse_value(v: &str) -> std::result::Result<Self, String> {
                <$t>::from_str(v.trim()).map_err(|_| format!("expected {}", $what))
            }
        }
    )*};
}
number_value!(u8 => "an integer in 0..=255", u32 => "a non-negative integer",
    u64 => "a non-negative integer", usize => "a non-negative integer", f32 => "a number");

impl Value for f64 {
    fn parse_value(v: &str) -> std::result::Result<Self, String> {
        f64::from_str(v.trim()).map_err(|_| "expected a number".into())
    }
}

impl Value for bool {
    fn parse_value(v: &str) -> std::result::Result<Self, String> {
        match v.trim().to_ascii_lowercase().as_str() {
            "true" | "1" | "yes" | "on" => Ok(true),
            "false" | "0" | "no" | "off" => Ok(false),
            _ => Err("expected true or false".into()),
        }
    }
}

/// `auto` / `none` -> `None`, else a number.
impl<T: Value> Value for Option<T> {
    fn parse_value(v: &str) -> std::result::Result<Self, String> {
        match v.trim().to_ascii_lowercase().as_str() {
            "auto" | "none" => Ok(None),
            _ => T::parse_value(v)
                .map(Some)
                .map_err(|e| format!("{e}, or auto / none")),
        }
    }
}

fn set<T: Value>(dst: &mut T, v: &str) -> SetResult {
    *dst = T::parse_value(v)?;
    Ok(())
}

fn cumulative_params(
    info: &'static MethodInfo,
    s: &[(String, String)],
) -> Result<CumulativeDifferenceParams> {
    let mut p = CumulativeDifferenceParams::default();
    apply(info, s, |k, v| match k {
        "frames" => set(&mut p.frames, v),
        "threshold" => set(&mut p.threshold, v),
        _ => unreachable_key(),
    })?;
    Ok(p)
}

fn running_average_params(
    info: &'static MethodInfo,
    s: &[(String, String)],
) -> Result<RunningAverageParams> {
    let mut p = RunningAverageParams::default();
    apply(info, s, |k, v| match k {
        "learning_rate" => set(&mut p.learning_rate, v),
        "threshold" => set(&mut p.threshold, v),
        "selective" => set(&mut p.selective, v),
        _ => unreachable_key(),
    })?;
    Ok(p)
}

fn median_params(info: &'static MethodInfo, s: &[(String, String)]) -> Result<MedianParams> {
    let mut p = MedianParams::default();
    apply(info, s, |k, v| match k {
        "window" => set(&mut p.window, v),
        "threshold" => set(&mut p.threshold, v),
        "low_threshold" => set(&mut p.low_threshold, v),
        _ => unreachable_key(),
    })?;
    Ok(p)
}

fn mog_params(info: &'static MethodInfo, s: &[(String, String)]) -> Result<MogParams> {
    let mut p = MogParams::default();
    apply(info, s, |k, v| match k {
        "history" => set(&mut p.history, v),
        "n_mixtures" => set(&mut p.n_mixtures, v),
        "background_ratio" => set(&mut p.background_ratio, v),
        "noise_sigma" => set(&mut p.noise_sigma, v),
        "var_threshold" => set(&mut p.var_threshold, v),
        "learning_rate" => set(&mut p.learning_rate, v),
        _ => unreachable_key(),
    })?;
    Ok(p)
}

fn mog2_params(info: &'static MethodInfo, s: &[(String, String)]) -> Result<Mog2Params> {
    let mut p = Mog2Params::default();
    apply(info, s, |k, v| match k {
        "history" => set(&mut p.history, v),
        "var_threshold" => set(&mut p.var_threshold, v),
        "detect_shadows" => set(&mut p.detect_shadows, v),
        "n_mixtures" => set(&mut p.n_mixtures, v),
        "background_ratio" => set(&mut p.background_ratio, v),
        "var_threshold_gen" => set(&mut p.var_threshold_gen, v),
        "var_init" => set(&mut p.var_init, v),
        "var_min" => set(&mut p.var_min, v),
        "var_max" => set(&mut p.var_max, v),
        "complexity_reduction" => set(&mut p.complexity_reduction, v),
        "shadow_threshold" => set(&mut p.shadow_threshold, v),
        "learning_rate" => set(&mut p.learning_rate, v),
        _ => unreachable_key(),
    })?;
    Ok(p)
}

fn horprasert_params(
    info: &'static MethodInfo,
    s: &[(String, String)],
) -> Result<HorprasertParams> {
    let mut p = HorprasertParams::default();
    apply(info, s, |k, v| match k {
        "training_frames" => set(&mut p.training_frames, v),
        "tau_cd" => set(&mut p.tau_cd, v),
        "tau_a1" => set(&mut p.tau_a1, v),
        "tau_a2" => set(&mut p.tau_a2, v),
        "tau_alo" => set(&mut p.tau_alo, v),
        "tau_ahi" => set(&mut p.tau_ahi, v),
        "min_shadow_brightness" => set(&mut p.min_shadow_brightness, v),
        "min_sigma" => set(&mut p.min_sigma, v),
        "learning_rate" => set(&mut p.learning_rate, v),
        _ => unreachable_key(),
    })?;
    Ok(p)
}

fn sample_consensus_params(
    info: &'static MethodInfo,
    s: &[(String, String)],
) -> Result<SampleConsensusParams> {
    let mut p = SampleConsensusParams::default();
    apply(info, s, |k, v| match k {
        "samples" => set(&mut p.samples, v),
        "radius" => set(&mut p.radius, v),
        "radius_color" => set(&mut p.radius_color, v),
        "min_matches" => set(&mut p.min_matches, v),
        "subsampling" => set(&mut p.subsampling, v),
        "spatial_passes" => set(&mut p.spatial_passes, v),
        "neighbour_matching" => set(&mut p.neighbour_matching, v),
        "fast_start" => set(&mut p.fast_start, v),
        "fast_subsampling" => set(&mut p.fast_subsampling, v),
        "fast_start_still" => set(&mut p.fast_start_still, v),
        "edge_threshold" => set(&mut p.edge_threshold, v),
        "shadows" => set(&mut p.shadows, v),
        "shadow_tau" => set(&mut p.shadow_tau, v),
        "shadow_radius" => set(&mut p.shadow_radius, v),
        "seed" => set(&mut p.seed, v),
        _ => unreachable_key(),
    })?;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn defaults(info: &MethodInfo) -> Vec<(String, String)> {
        info.params
            .iter()
            .map(|p| (p.0.to_string(), p.1.to_string()))
            .collect()
    }

    #[test]
    fn every_method_builds_with_its_listed_defaults() {
        for m in methods() {
            let d = by_name(m.name, &defaults(m));
            assert!(d.is_ok(), "{}: {:?}", m.name, d.err());
        }
    }

    #[test]
    fn listed_defaults_are_the_struct_defaults() {
        let i = |n| info(n).unwrap();
        assert_eq!(
            mog2_params(i("mog2"), &defaults(i("mog2"))).unwrap(),
            Mog2Params::default()
        );
        assert_eq!(
            mog_params(i("mog"), &defaults(i("mog"))).unwrap(),
            MogParams::default()
        );
        assert_eq!(
            sample_consensus_params(
                i("sample-consensus"),
                &defaults(i("sample-consensus"))[..defaults(i("sample-consensus")).len() - 1]
            )
            .unwrap(),
            SampleConsensusParams::default()
        );
        assert_eq!(
            horprasert_params(i("horprasert"), &defaults(i("horprasert"))).unwrap(),
            HorprasertParams::default()
        );
        assert_eq!(
            median_params(i("median"), &defaults(i("median"))).unwrap(),
            MedianParams::default()
        );
        assert_eq!(
            running_average_params(i("running-average"), &defaults(i("running-average"))).unwrap(),
            RunningAverageParams::default()
        );
        assert_eq!(
            cumulative_params(
                i("cumulative-difference"),
                &defaults(i("cumulative-difference"))
            )
            .unwrap(),
            CumulativeDifferenceParams::default()
        );
    }

    #[test]
    fn typed_errors() {
        let kv = |k: &str, v: &str| vec![(k.to_string(), v.to_string())];
        let e = by_name("mog3", &[]).unwrap_err();
        assert!(matches!(e, DetectionError::UnknownMethod { .. }));
        assert!(e.to_string().contains("mog2") && e.to_string().contains("sample-consensus"));
        let e = by_name("mog2", &kv("K", "3")).unwrap_err();
        assert!(matches!(e, DetectionError::UnknownKey { .. }));
        assert!(e.to_string().contains("n_mixtures"));
        let e = by_name("mog2", &kv("history", "ten")).unwrap_err();
        assert!(matches!(e, DetectionError::BadValue { .. }));
        for (m, k, v) in [
            ("mog2", "learning_rate", "-0.5"),
            ("mog", "learning_rate", "-1"),
            ("running-average", "learning_rate", "-0.01"),
            ("mog2", "n_mixtures", "0"),
            ("mog", "n_mixtures", "0"),
            ("median", "window", "0"),
            ("frame-difference", "threshold", "0"),
        ] {
            let e = by_name(m, &kv(k, v)).unwrap_err();
            assert!(
                matches!(
                    e,
                    DetectionError::Imaging(imaging::ImagingError::InvalidParameter { .. })
                ),
                "{m} {k}={v}: {e}"
            );
        }
        // A negative integer does not even parse.
        assert!(matches!(
            by_name("mog2", &kv("history", "-3")).unwrap_err(),
            DetectionError::BadValue { .. }
        ));
    }

    #[test]
    fn settings_take_effect() {
        // Three-frame differencing stays empty one frame longer than two-frame.
        let f = imaging::Image::<u8>::filled(4, 4, 0).unwrap();
        let mut g = f.clone();
        g.set(1, 1, 255);
        let mut d2 = by_name("frame-difference", &[]).unwrap();
        let mut d3 = by_name("three-frame-difference", &[]).unwrap();
        for d in [&mut d2, &mut d3] {
            d.apply_new((&f).into()).unwrap();
        }
        assert_eq!(d2.apply_new((&g).into()).unwrap().get(1, 1), 255);
        assert_eq!(d3.apply_new((&g).into()).unwrap().get(1, 1), 0);
        let mut hi = by_name("frame-difference", &[("threshold".into(), "255".into())]).unwrap();
        hi.apply_new((&f).into()).unwrap();
        g.set(1, 1, 254);
        assert_eq!(hi.apply_new((&g).into()).unwrap().get(1, 1), 0);
    }
}
