//! Dense methods by name: the table the CLI lists in `--help` and builds
//! from `--method NAME --set key=value`. Unknown names, unknown keys and
//! unparsable values are typed errors ([`FlowError::UnknownMethod`],
//! [`FlowError::BadSetting`]); out-of-range values fail in the method's
//! constructor ([`FlowError::InvalidParameter`]).

use super::{
    DenseFlow, DenseLucasKanade, DenseLucasKanadeParams, Dis, DisParams, DisPreset, Farneback,
    FarnebackParams, HornSchunck, HornSchunckParams, TvL1, TvL1Params,
};
use crate::error::FlowError;
use std::str::FromStr;

/// One registered dense method (the shared row type).
pub use imaging::registry::MethodInfo;

const METHODS: &[MethodInfo] = &[
    MethodInfo {
        name: "horn-schunck",
        description: "Horn-Schunck relaxation (course notes 001, Alg. 16.1), coarse to fine with warping",
        params: &[
            ("lambda", "15", "smoothness weight (intensity units)"),
            ("iterations", "200", "relaxation sweeps per warp"),
            ("epsilon", "0", "stop when sum E^2 < epsilon"),
            (
                "levels",
                "4",
                "pyramid levels (1 = the single-scale method)",
            ),
            ("warps", "2", "linearisations per level"),
            ("sigma", "1", "Gaussian pre-smoothing"),
        ],
    },
    MethodInfo {
        name: "lucas-kanade",
        description: "dense pyramidal Lucas-Kanade (Gaussian-windowed least squares per pixel)",
        params: &[
            ("window_sigma", "3", "Gaussian window sigma (px)"),
            ("levels", "5", "pyramid levels"),
            ("iterations", "5", "Gauss-Newton iterations per level"),
            ("min_eigen", "1", "smallest eigenvalue for an update"),
        ],
    },
    MethodInfo {
        name: "farneback",
        description: "Farneback polynomial expansion (OpenCV calcOpticalFlowFarneback defaults)",
        params: &[
            ("pyr_scale", "0.5", "scale between levels"),
            ("levels", "5", "levels besides full resolution"),
            ("winsize", "13", "averaging box side"),
            ("iterations", "10", "iterations per level"),
            ("poly_n", "5", "expansion neighbourhood: 5 or 7"),
            ("poly_sigma", "1.1", "expansion Gaussian sigma"),
        ],
    },
    MethodInfo {
        name: "tvl1",
        description: "TV-L1 (Zach-Pock-Bischof duality, Wedel et al. median, IPOL 2013 defaults)",
        params: &[
            ("lambda", "0.4", "data weight (IPOL: 0.15)"),
            ("theta", "0.3", "coupling"),
            ("tau", "0.25", "dual step (<= 0.25)"),
            ("epsilon", "0.01", "stop on mean change of u"),
            ("iterations", "30", "inner iterations per warp"),
            ("warps", "5", "linearisations per level"),
            ("levels", "5", "pyramid levels"),
            (
                "median",
                "5",
                "median filter side after each warp (0 = none)",
            ),
            ("sigma", "0.7", "Gaussian pre-smoothing"),
        ],
    },
    MethodInfo {
        name: "dis",
        description: "DIS dense inverse search (Kroeger et al. 2016) with variational refinement",
        params: &[
            (
                "preset",
                "medium",
                "ultrafast, fast, medium (OpenCV's), fine, accurate (other keys override it)",
            ),
            (
                "coarsest_scale",
                "auto",
                "coarsest scale (auto: motion up to 1/4 of the image)",
            ),
            (
                "finest_scale",
                "1",
                "finest pyramid scale searched (0 = full)",
            ),
            ("patch_size", "8", "patch side (4..=16)"),
            ("patch_stride", "3", "distance between patches"),
            ("iterations", "25", "Gauss-Newton steps per patch"),
            ("step", "0.125", "fraction of each Gauss-Newton step taken"),
            ("mean_norm", "true", "subtract each patch's mean residual"),
            ("propagation", "true", "try the neighbours' displacements"),
            (
                "refine_iterations",
                "5",
                "variational fixed-point iterations per scale (0 = none)",
            ),
            (
                "sor_iterations",
                "5",
                "SOR sweeps per fixed-point iteration",
            ),
            ("alpha", "20", "refinement smoothness weight"),
            ("gamma", "10", "refinement gradient-constancy weight"),
            ("delta", "5", "refinement brightness-constancy weight"),
            ("omega", "1.6", "SOR relaxation"),
        ],
    },
];

/// Every registered method, in `--help` order.
pub fn methods() -> &'static [MethodInfo] {
    METHODS
}

/// The method called `name`, if registered.
pub fn info(name: &str) -> Option<&'static MethodInfo> {
    imaging::registry::find(METHODS, name)
}

fn parse<T: FromStr>(method: &'static str, key: &str, value: &str) -> Result<T, FlowError> {
    value.parse().map_err(|_| FlowError::BadSetting {
        method,
        key: key.to_string(),
        reason: format!("`{value}` is not a valid {}", std::any::type_name::<T>()),
    })
}

/// Builds the method `name` with its defaults overridden by `settings`
/// (`(key, value)` pairs, as `--set key=value` gives them).
///
/// # Errors
/// [`FlowError::UnknownMethod`], [`FlowError::BadSetting`] (unknown key or
/// unparsable value), [`FlowError::InvalidParameter`] (out of range).
///
/// # Example
/// ```
/// use flow::dense::registry;
/// let m = registry::by_name("farneback", &[("winsize".into(), "15".into())])?;
/// assert_eq!(m.name(), "farneback");
/// assert!(matches!(registry::by_name("nope", &[]), Err(flow::FlowError::UnknownMethod { .. })));
/// # Ok::<(), flow::FlowError>(())
/// ```
pub fn by_name(
    name: &str,
    settings: &[(String, String)],
) -> Result<Box<dyn DenseFlow + Send>, FlowError> {
    let Some(m) = info(name) else {
        return Err(FlowError::UnknownMethod {
            name: name.to_string(),
            valid: imaging::registry::names(METHODS),
        });
    };
    let unknown = |key: &str| FlowError::BadSetting {
        method: m.name,
        key: key.to_string(),
        reason: format!("no such parameter (keys: {})", m.keys()),
    };
    let n = m.name;
    Ok(match n {
        "horn-schunck" => {
            let mut p = HornSchunckParams::default();
            for (k, v) in settings {
                match k.as_str() {
                    "lambda" => p.lambda = parse(n, k, v)?,
                    "iterations" => p.iterations = parse(n, k, v)?,
                    "epsilon" => p.epsilon = parse(n, k, v)?,
                    "levels" => p.levels = parse(n, k, v)?,
                    "warps" => p.warps = parse(n, k, v)?,
                    "sigma" => p.sigma = parse(n, k, v)?,
                    _ => return Err(unknown(k)),
                }
            }
            Box::new(HornSchunck::new(p)?)
        }
        "lucas-kanade" => {
            let mut p = DenseLucasKanadeParams::default();
            for (k, v) in settings {
                match k.as_str() {
                    "window_sigma" => p.window_sigma = parse(n, k, v)?,
                    "levels" => p.levels = parse(n, k, v)?,
                    "iterations" => p.iterations = parse(n, k, v)?,
                    "min_eigen" => p.min_eigen = parse(n, k, v)?,
                    _ => return Err(unknown(k)),
                }
            }
            Box::new(DenseLucasKanade::new(p)?)
        }
        "farneback" => {
            let mut p = FarnebackParams::default();
            for (k, v) in settings {
                match k.as_str() {
                    "pyr_scale" => p.pyr_scale = parse(n, k, v)?,
                    "levels" => p.levels = parse(n, k, v)?,
                    "winsize" => p.winsize = parse(n, k, v)?,
                    "iterations" => p.iterations = parse(n, k, v)?,
                    "poly_n" => p.poly_n = parse(n, k, v)?,
                    "poly_sigma" => p.poly_sigma = parse(n, k, v)?,
                    _ => return Err(unknown(k)),
                }
            }
            Box::new(Farneback::new(p)?)
        }
        "dis" => {
            let mut p = DisParams::default();
            if let Some((_, v)) = settings.iter().rev().find(|(k, _)| k == "preset") {
                let preset = DisPreset::from_name(v).ok_or_else(|| FlowError::BadSetting {
                    method: n,
                    key: "preset".into(),
                    reason: format!(
                        "`{v}` is not a preset (ultrafast, fast, medium, fine, accurate)"
                    ),
                })?;
                p = DisParams::preset(preset);
            }
            for (k, v) in settings {
                match k.as_str() {
                    "preset" => {}
                    "finest_scale" => p.finest_scale = parse(n, k, v)?,
                    "coarsest_scale" => {
                        p.coarsest_scale = if v == "auto" {
                            None
                        } else {
                            Some(parse(n, k, v)?)
                        }
                    }
                    "patch_size" => p.patch_size = parse(n, k, v)?,
                    "patch_stride" => p.patch_stride = parse(n, k, v)?,
                    "iterations" => p.iterations = parse(n, k, v)?,
                    "step" => p.step = parse(n, k, v)?,
                    "mean_norm" => p.mean_normalization = parse(n, k, v)?,
                    "propagation" => p.spatial_propagation = parse(n, k, v)?,
                    "refine_iterations" => p.refine.fixed_point_iterations = parse(n, k, v)?,
                    "sor_iterations" => p.refine.sor_iterations = parse(n, k, v)?,
                    "warps" => p.refine.warps = parse(n, k, v)?,
                    "kappa" => p.refine.kappa = parse(n, k, v)?,
                    "alpha" => p.refine.alpha = parse(n, k, v)?,
                    "gamma" => p.refine.gamma = parse(n, k, v)?,
                    "delta" => p.refine.delta = parse(n, k, v)?,
                    "omega" => p.refine.omega = parse(n, k, v)?,
                    _ => return Err(unknown(k)),
                }
            }
            Box::new(Dis::new(p)?)
        }
        _ => {
            let mut p = TvL1Params::default();
            for (k, v) in settings {
                match k.as_str() {
                    "lambda" => p.lambda = parse(n, k, v)?,
                    "theta" => p.theta = parse(n, k, v)?,
                    "tau" => p.tau = parse(n, k, v)?,
                    "epsilon" => p.epsilon = parse(n, k, v)?,
                    "iterations" => p.iterations = parse(n, k, v)?,
                    "warps" => p.warps = parse(n, k, v)?,
                    "levels" => p.levels = parse(n, k, v)?,
                    "median" => p.median = parse(n, k, v)?,
                    "sigma" => p.sigma = parse(n, k, v)?,
                    _ => return Err(unknown(k)),
                }
            }
            Box::new(TvL1::new(p)?)
        }
    })
}
