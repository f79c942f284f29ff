//! Argument parsing shared by several subcommands.

use anyhow::{Result, anyhow};
use synth::{Preset, presets};

/// Parses `WxH` (also `W,H` or `WXH`) into a positive size.
pub fn parse_size(s: &str) -> Result<(usize, usize)> {
    let bad =
        || anyhow!("bad --size `{s}`: expected WIDTHxHEIGHT with positive integers, e.g. 320x240");
    let (w, h) = s.split_once(['x', 'X', ',']).ok_or_else(bad)?;
    let w: usize = w.trim().parse().map_err(|_| bad())?;
    let h: usize = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 {
        return Err(bad());
    }
    Ok((w, h))
}

/// The preset names, comma-separated, for error messages.
pub fn preset_names() -> String {
    presets()
        .iter()
        .map(|p| p.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Looks a preset up by name, listing the valid names when it is unknown.
pub fn preset_by_name(name: &str) -> Result<Preset> {
    Preset::from_name(name)
        .ok_or_else(|| anyhow!("unknown preset `{name}`; valid presets: {}", preset_names()))
}
