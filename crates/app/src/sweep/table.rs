//! A sweep's files of record: `sweep.csv` (one row per variant: its name, the swept values,
//! the metrics, an error for a variant that failed) and `sweep.json` (what the sweep was: its
//! hash, wmr's version, the keys and metrics, the shard, the SHA-256 of its `sweep.csv`), read
//! back within bounds by `wmr sweep merge`, which trusts neither: every field of a
//! `sweep.json` is checked, and a `sweep.csv` must have the columns its `sweep.json` names and
//! canonical variant names.

use std::path::Path;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::shard::Shard;
use crate::Error;
use wmr_base::shown;
use wmr_model::scenario::sweep::key::KeyPath;
use wmr_model::scenario::sweep::{
    Combine, MAX_KEYS, MAX_VARIANTS, METRIC_GROUPS, Sweep, SweepRender,
};
use wmr_output::output;

/// The largest `sweep.json` read back.
pub const MAX_INFO_BYTES: u64 = 1 << 20;
/// The largest `sweep.csv` a sweep writes and a merge reads (all its shards' together): a
/// sweep whose table could be larger is refused before it runs.
pub const MAX_TABLE_BYTES: u64 = 512 << 20;

/// `sweep.json`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SweepInfo {
    pub wmr_version: String,
    /// The sweep file, as given.
    pub sweep: String,
    /// SHA-256 of the sweep file and its base scenario: shards of one sweep share it.
    pub sweep_sha256: String,
    pub scenario: String,
    /// Variants in the whole sweep.
    pub variants: usize,
    pub combine: Combine,
    pub render: SweepRender,
    pub keys: Vec<String>,
    pub metrics: Vec<String>,
    /// This folder's share of the variants; null for a whole (or merged) sweep.
    pub shard: Option<Shard>,
    /// Rows of this folder's `sweep.csv`, and how many of them failed.
    pub rows: usize,
    /// SHA-256 of this folder's `sweep.csv` bytes, in lower-case hex: a merge refuses a shard
    /// whose table was edited after it was written.
    pub rows_sha256: String,
    pub failed: usize,
    /// The sweep plots, relative to the folder (none in a shard: merge draws them).
    pub plots: Vec<String>,
    /// "gpu" or "cpu": what drew the plots and the variants' pictures.
    pub renderer: Option<String>,
}

/// The rows of `sweep.csv`, each with its variant's number.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<(usize, csv::StringRecord)>,
}

/// `variant`, the keys, the metrics, `error`.
pub fn header(keys: &[String], metrics: &[String]) -> Vec<String> {
    let mut h = vec!["variant".to_string()];
    h.extend(keys.iter().cloned());
    h.extend(metrics.iter().cloned());
    h.push("error".into());
    h
}

/// SHA-256 of `bytes` in lower-case hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Whether `s` is a SHA-256 as wmr writes it: 64 lower-case hex digits.
fn is_sha256(s: &str) -> bool {
    s.len() == 64 && s.bytes().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f'))
}

/// The variant number of a canonical variant name (`v0007`, `v12345`), as
/// [`Sweep::variant_name`] writes it; `None` for anything else (`v07`, `v+7`, `v0007 `).
pub fn variant_index(name: &str) -> Option<usize> {
    let digits = name.strip_prefix('v')?;
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let i: usize = digits.parse().ok()?;
    (Sweep::variant_name(i) == name).then_some(i)
}

impl Table {
    /// The table as `sweep.csv` bytes.
    pub fn to_csv(&self) -> Result<Vec<u8>, Error> {
        let mut csv = csv::Writer::from_writer(Vec::new());
        let fail = |e: csv::Error| Error::Internal(format!("cannot format sweep.csv: {e}"));
        csv.write_record(&self.header).map_err(fail)?;
        for (_, row) in &self.rows {
            csv.write_record(row).map_err(fail)?;
        }
        csv.into_inner()
            .map_err(|e| Error::Internal(format!("cannot format sweep.csv: {e}")))
    }

    /// Writes into a staging folder (the transaction syncs it); returns the SHA-256 of the
    /// bytes written.
    pub fn write(&self, path: &Path) -> Result<String, Error> {
        let bytes = self.to_csv()?;
        output::write_in_staging(path, |w| w.write_all(&bytes))?;
        Ok(sha256_hex(&bytes))
    }

    /// Parses `sweep.csv` bytes (`label` names the file in messages): the header must be
    /// `expected`, every row as long, its first cell a canonical variant name.
    pub fn parse(bytes: &[u8], label: &str, expected: &[String]) -> Result<Self, Error> {
        let bad = |m: String| Error::Usage(format!("{label}: {m}"));
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(bytes);
        let mut records = reader.records();
        let header: Vec<String> = match records.next() {
            Some(r) => r
                .map_err(|e| bad(csv_message(&e)))?
                .iter()
                .map(str::to_string)
                .collect(),
            None => return Err(bad("empty: no header".into())),
        };
        if header != expected {
            return Err(bad(format!(
                "the columns are not the ones its sweep.json names (expected {} columns: {})",
                expected.len(),
                shown::text(&expected.join(","))
            )));
        }
        let mut rows = Vec::new();
        for r in records {
            let r = r.map_err(|e| bad(csv_message(&e)))?;
            let line = r.position().map_or(rows.len() as u64 + 2, |p| p.line());
            if rows.len() >= MAX_VARIANTS {
                return Err(bad(format!("line {line}: over {MAX_VARIANTS} rows")));
            }
            let name = r.get(0).unwrap_or("");
            let index = variant_index(name).ok_or_else(|| {
                bad(format!(
                    "line {line}: `{}` is not a variant name as wmr writes it (v0000, v0001, ...)",
                    shown::text(&name.chars().take(40).collect::<String>())
                ))
            })?;
            rows.push((index, r));
        }
        Ok(Self { header, rows })
    }

    /// The column named `name`, one cell per row.
    pub fn column(&self, name: &str) -> Vec<&str> {
        match self.header.iter().position(|h| h == name) {
            Some(c) => self
                .rows
                .iter()
                .map(|(_, r)| r.get(c).unwrap_or(""))
                .collect(),
            None => Vec::new(),
        }
    }
}

/// A CSV error in words, with its line (never the cells' text).
fn csv_message(e: &csv::Error) -> String {
    let line = e.position().map(|p| format!("line {}: ", p.line()));
    let what = match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => {
            format!("{len} cells where the header has {expected_len}")
        }
        csv::ErrorKind::Utf8 { .. } => "not UTF-8 text".to_string(),
        _ => "malformed CSV".to_string(),
    };
    format!("{}{what}", line.unwrap_or_default())
}

impl SweepInfo {
    /// Writes into a staging folder (the transaction syncs it).
    pub fn write(&self, path: &Path) -> Result<(), Error> {
        let text = crate::to_json(self)?;
        output::write_in_staging(path, |w| writeln!(w, "{text}"))?;
        Ok(())
    }

    /// Reads a folder's `sweep.json` (a folder without one is not a sweep's) and checks every
    /// field, so nothing a merge does with it can go out of range.
    pub fn read(dir: &Path) -> Result<Self, Error> {
        let path = dir.join("sweep.json");
        let shown_path = shown::path(&path);
        let bad = |m: String| Error::Usage(format!("{shown_path}: {m}"));
        if std::fs::symlink_metadata(&path).is_err() {
            return Err(Error::Usage(format!(
                "{}: not the output of `wmr sweep` (no sweep.json)",
                shown::path(dir)
            )));
        }
        let text =
            wmr_base::infile::read_text(&path, MAX_INFO_BYTES).map_err(|e| bad(e.to_string()))?;
        let info: Self = serde_json::from_str(&text).map_err(|e| {
            bad(format!(
                "not a sweep.json this wmr reads (line {}, column {}: {})",
                e.line(),
                e.column(),
                match e.classify() {
                    serde_json::error::Category::Data =>
                        "a field is missing, unknown or of the wrong type",
                    _ => "not JSON",
                }
            ))
        })?;
        info.check(bad)?;
        Ok(info)
    }

    /// Every field within what a sweep writes.
    fn check(&self, bad: impl Fn(String) -> Error) -> Result<(), Error> {
        let short = |s: &str| s.chars().count() <= 4096;
        if !short(&self.wmr_version) || !short(&self.sweep) || !short(&self.scenario) {
            return Err(bad("a name is over 4096 characters".into()));
        }
        for (name, h) in [
            ("sweep_sha256", &self.sweep_sha256),
            ("rows_sha256", &self.rows_sha256),
        ] {
            if !is_sha256(h) {
                return Err(bad(format!(
                    "`{name}` is not a SHA-256 as wmr writes it (64 lower-case hex digits)"
                )));
            }
        }
        if !(1..=MAX_VARIANTS).contains(&self.variants) {
            return Err(bad(format!(
                "`variants` is {}: a sweep has 1 to {MAX_VARIANTS}",
                self.variants
            )));
        }
        if self.keys.is_empty() || self.keys.len() > MAX_KEYS {
            return Err(bad(format!(
                "{} keys: a sweep has 1 to {MAX_KEYS}",
                self.keys.len()
            )));
        }
        for (j, k) in self.keys.iter().enumerate() {
            if KeyPath::parse(k).is_err() || self.keys[..j].contains(k) {
                return Err(bad(format!(
                    "key {} (`{}`) is not a key path, or is there twice",
                    j + 1,
                    shown::text(&k.chars().take(80).collect::<String>())
                )));
            }
        }
        let known: Vec<&str> = METRIC_GROUPS
            .iter()
            .flat_map(|(_, c)| c.iter().copied())
            .collect();
        let in_order: Vec<&str> = known
            .iter()
            .copied()
            .filter(|c| self.metrics.iter().any(|m| m == c))
            .collect();
        if in_order != self.metrics.iter().map(String::as_str).collect::<Vec<_>>() {
            return Err(bad(format!(
                "`metrics` must be metric columns wmr writes, each once, in table order ({})",
                known.join(", ")
            )));
        }
        if let Some(s) = self.shard {
            Shard::new(s.index, s.count).map_err(|e| bad(format!("`shard`: {e}")))?;
            if self.rows != s.len(self.variants) {
                return Err(bad(format!(
                    "`rows` is {} but shard {s} of {} variants has {}",
                    self.rows,
                    self.variants,
                    s.len(self.variants)
                )));
            }
            if !self.plots.is_empty() {
                return Err(bad("a shard draws no plots, but `plots` lists some".into()));
            }
        } else if self.rows != self.variants {
            return Err(bad(format!(
                "`rows` is {} but the sweep has {} variants",
                self.rows, self.variants
            )));
        }
        if self.failed > self.rows {
            return Err(bad(format!(
                "`failed` is {}, more than its {} rows",
                self.failed, self.rows
            )));
        }
        if !matches!(self.renderer.as_deref(), None | Some("gpu" | "cpu")) {
            return Err(bad("`renderer` is neither \"gpu\" nor \"cpu\"".into()));
        }
        Ok(())
    }
}
