//! Motion detection on every ChangeDetection.net video under the data
//! folder: F-measure, precision, recall and PWC per method and video, with
//! the CDnet rules (`detection::metrics`). Every method of
//! `detection::registry` runs with its defaults three ways: `raw` (the
//! detector's masks), `median5` (raw followed by a 5x5 median, as the
//! OpenCV rows of `cargo xtask compare` are) and `default` (the shared
//! post-processing stage that `pursuit detect` applies). OpenCV's rows come
//! from `cargo xtask compare`.

use super::Row;
use crate::compare::detection::score_all;
use anyhow::Result;
use detection::postprocess::{PostParams, PostProcess};
use detection::{Detector, Pipeline, registry};
use std::path::Path;

type Make = Box<dyn Fn() -> Box<dyn Detector>>;

fn build(name: &'static str, post: bool) -> Make {
    Box::new(move || {
        let det = registry::by_name(name, &[]).expect("registry defaults are valid");
        if post {
            let stage =
                PostProcess::new(PostParams::default()).expect("default post-processing is valid");
            Box::new(Pipeline::new(det, stage))
        } else {
            det
        }
    })
}

/// Runs every method.
pub fn run(data: &Path) -> Result<Vec<Row>> {
    let names: Vec<&'static str> = registry::methods().iter().map(|m| m.name).collect();
    let mut makes: Vec<Make> = Vec::new();
    for &n in &names {
        makes.push(build(n, false));
        makes.push(build(n, true));
    }
    let refs: Vec<&dyn Fn() -> Box<dyn Detector>> = makes.iter().map(|m| m.as_ref()).collect();
    let mut rows = Vec::new();
    for (video, scores) in score_all(data, &refs)? {
        for (i, name) in names.iter().enumerate() {
            let (raw, med) = scores[2 * i];
            let (post, _) = scores[2 * i + 1];
            for (variant, c) in [("raw", raw), ("median5", med), ("default", post)] {
                rows.push(Row::new(
                    format!("detection/{name}/{variant}"),
                    format!("cdnet/{video}"),
                    &[
                        ("f", c.f_measure()),
                        ("precision", c.precision()),
                        ("recall", c.recall()),
                        ("pwc", c.pwc()),
                    ],
                ));
            }
        }
    }
    Ok(rows)
}
