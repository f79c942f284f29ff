//! Motion detection on every ChangeDetection.net video under the data
//! folder: F-measure, precision, recall and PWC per method and video, raw
//! and followed by a 5x5 median, with the CDnet rules
//! (`detection::metrics`). OpenCV's rows come from `cargo xtask compare`.

use super::Row;
use crate::compare::detection::{our_methods, score_all};
use anyhow::Result;
use detection::Detector;
use std::path::Path;

/// Runs every method.
pub fn run(data: &Path) -> Result<Vec<Row>> {
    let methods = our_methods();
    let makes: Vec<Box<dyn Fn() -> Box<dyn Detector>>> = methods
        .iter()
        .map(|(_, m)| Box::new(*m) as Box<dyn Fn() -> Box<dyn Detector>>)
        .collect();
    let refs: Vec<&dyn Fn() -> Box<dyn Detector>> = makes.iter().map(|m| m.as_ref()).collect();
    let mut rows = Vec::new();
    for (video, per_method) in score_all(data, &refs)? {
        for ((name, _), (raw, med)) in methods.iter().zip(per_method) {
            for (post, c) in [("raw", raw), ("median5", med)] {
                rows.push(Row::new(
                    format!("detection/{name}/{post}"),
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
