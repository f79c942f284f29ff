//! A golden case file: `key = value` lines.

use anyhow::{Context, Result, anyhow, bail};
use std::collections::BTreeMap;
use std::path::Path;

/// One parsed case.
#[derive(Debug, Clone)]
pub struct Case {
    /// File stem.
    pub name: String,
    /// All keys.
    pub fields: BTreeMap<String, String>,
}

impl Case {
    /// Parses a case file.
    pub fn load(path: &Path) -> Result<Case> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let name = path
            .file_stem()
            .ok_or_else(|| anyhow!("{}: no file name", path.display()))?
            .to_string_lossy()
            .to_string();
        Self::parse(name, &text).with_context(|| format!("in {}", path.display()))
    }

    /// Parses case text.
    pub fn parse(name: String, text: &str) -> Result<Case> {
        let mut fields = BTreeMap::new();
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let (k, v) = line
                .split_once('=')
                .ok_or_else(|| anyhow!("line {}: expected `key = value`", i + 1))?;
            if fields
                .insert(k.trim().to_string(), v.trim().to_string())
                .is_some()
            {
                bail!("line {}: key `{}` given twice", i + 1, k.trim());
            }
        }
        Ok(Case { name, fields })
    }

    /// A required string field.
    pub fn str(&self, key: &str) -> Result<&str> {
        self.fields
            .get(key)
            .map(String::as_str)
            .ok_or_else(|| anyhow!("missing `{key}`"))
    }

    /// An optional field parsed as `T`, or `default`.
    pub fn get<T: std::str::FromStr>(&self, key: &str, default: T) -> Result<T>
    where
        T::Err: std::fmt::Display,
    {
        match self.fields.get(key) {
            None => Ok(default),
            Some(v) => v.parse().map_err(|e| anyhow!("`{key}` = `{v}`: {e}")),
        }
    }

    /// A required field parsed as `T`.
    pub fn req<T: std::str::FromStr>(&self, key: &str) -> Result<T>
    where
        T::Err: std::fmt::Display,
    {
        let v = self.str(key)?;
        v.parse().map_err(|e| anyhow!("`{key}` = `{v}`: {e}"))
    }

    /// The largest allowed per-channel difference for image outputs (default 0).
    pub fn tolerance(&self) -> Result<u8> {
        self.get("tolerance", 0u8)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_keys_and_rejects_duplicates() {
        let c = Case::parse("a".into(), "# c\nop = blur\n sigma = 1.5 \n").unwrap();
        assert_eq!(c.str("op").unwrap(), "blur");
        assert_eq!(c.req::<f32>("sigma").unwrap(), 1.5);
        assert_eq!(c.get("missing", 3u32).unwrap(), 3);
        // anyhow errors: the message names the line and what is wrong.
        let err = |text: &str| Case::parse("b".into(), text).unwrap_err().to_string();
        assert!(err("op = a\nop = b\n").contains("line 2: key `op` given twice"));
        assert!(err("op\n").contains("line 1: expected `key = value`"));
    }
}
