//! The layering rules of ARCHITECTURE.md, checked on the manifests as Cargo
//! resolves them (`cargo metadata`), so a dependency that breaks a rule fails
//! `cargo test` rather than waiting for a reviewer.

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

/// `package name -> its dependencies (name, kind, optional, default features, features)`.
struct Dep {
    name: String,
    /// `None` for normal, `Some("dev")`, `Some("build")`.
    kind: Option<String>,
    optional: bool,
    default_features: bool,
    features: Vec<String>,
}

fn workspace() -> BTreeMap<String, Vec<Dep>> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "cargo metadata failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: Value = serde_json::from_slice(&out.stdout).expect("cargo metadata prints JSON");
    let mut map = BTreeMap::new();
    for p in meta["packages"].as_array().expect("packages") {
        let deps = p["dependencies"]
            .as_array()
            .expect("dependencies")
            .iter()
            .map(|d| Dep {
                name: d["name"].as_str().unwrap().to_string(),
                kind: d["kind"].as_str().map(str::to_string),
                optional: d["optional"].as_bool().unwrap_or(false),
                default_features: d["uses_default_features"].as_bool().unwrap_or(true),
                features: d["features"]
                    .as_array()
                    .map(|f| f.iter().map(|v| v.as_str().unwrap().to_string()).collect())
                    .unwrap_or_default(),
            })
            .collect();
        map.insert(p["name"].as_str().unwrap().to_string(), deps);
    }
    map
}

fn normal(deps: &[Dep]) -> impl Iterator<Item = &Dep> {
    deps.iter().filter(|d| d.kind.is_none())
}

const WORKSPACE_LIBS: [&str; 8] = [
    "imaging",
    "formats",
    "synth",
    "detection",
    "flow",
    "appearance",
    "estimation",
    "recognize-track",
];

/// Which workspace crates each library crate may depend on (normal
/// dependencies): only crates below it. `formats` and `synth` serve the
/// command, xtask and tests: layers 1 and 2 take them as dev-dependencies only.
fn allowed(krate: &str) -> &'static [&'static str] {
    match krate {
        "imaging" | "estimation" => &[],
        "formats" => &["imaging"],
        "synth" => &["imaging", "formats"],
        "detection" | "flow" | "appearance" => &["imaging", "estimation"],
        "recognize-track" => &["imaging", "estimation", "detection", "flow", "appearance"],
        other => panic!("no layer recorded for {other}: add it here and to ARCHITECTURE.md"),
    }
}

#[test]
fn every_library_crate_depends_only_on_crates_below_it() {
    let ws = workspace();
    let members: BTreeSet<&str> = ws.keys().map(String::as_str).collect();
    for lib in WORKSPACE_LIBS {
        assert!(members.contains(lib), "{lib} is not a workspace member");
        for d in normal(&ws[lib]) {
            if members.contains(d.name.as_str()) {
                assert!(
                    allowed(lib).contains(&d.name.as_str()),
                    "{lib} depends on {} (allowed: {:?})",
                    d.name,
                    allowed(lib)
                );
            }
        }
    }
    // Every library member has a layer (a new crate must be placed).
    for m in &members {
        if !["pursuit", "xtask"].contains(m) {
            allowed(m);
        }
    }
}

#[test]
fn only_the_command_and_xtask_use_cli_crates() {
    let ws = workspace();
    for lib in WORKSPACE_LIBS {
        for d in normal(&ws[lib]) {
            assert!(
                !["anyhow", "clap", "indicatif"].contains(&d.name.as_str()),
                "{lib} depends on {}: libraries return their typed error",
                d.name
            );
        }
    }
}

#[test]
fn estimation_knows_no_images() {
    let ws = workspace();
    for d in normal(&ws["estimation"]) {
        assert!(
            !["imaging", "image", "png", "formats", "synth"].contains(&d.name.as_str()),
            "estimation depends on {}",
            d.name
        );
    }
}

#[test]
fn imaging_without_default_features_pulls_in_no_codec() {
    let ws = workspace();
    for d in normal(&ws["imaging"]) {
        assert_ne!(
            d.name, "png",
            "imaging must not depend on png (frame I/O is in formats)"
        );
        if d.name == "image" {
            assert!(d.optional, "the image crate must be optional in imaging");
            assert!(
                !d.default_features && d.features.is_empty(),
                "imaging must take the image crate without codecs (features {:?})",
                d.features
            );
        }
    }
}

#[test]
fn layers_one_and_two_take_formats_and_synth_as_dev_dependencies_only() {
    let ws = workspace();
    for lib in [
        "detection",
        "flow",
        "appearance",
        "estimation",
        "recognize-track",
    ] {
        for d in normal(&ws[lib]) {
            assert!(
                !["formats", "synth", "image", "png"].contains(&d.name.as_str()),
                "{lib} depends on {} outside its dev-dependencies",
                d.name
            );
        }
    }
}
