//! A sweep's files of record: `sweep.csv` (one row per variant: its name, the swept values,
//! the metrics, an error for a variant that failed) and `sweep.json` (what the sweep was: its
//! hash, wmr's version, the keys and metrics, the shard), read back within bounds by
//! `wmr sweep merge`.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::shard::Shard;
use crate::Error;
use crate::output;
use crate::scenario::sweep::{Combine, MAX_VARIANTS, SweepRender};

/// The largest `sweep.json` read back.
const MAX_INFO_BYTES: u64 = 1 << 20;
/// The largest `sweep.csv` read back: a million rows of a few hundred bytes.
const MAX_TABLE_BYTES: u64 = 1 << 30;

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
    pub rows: Vec<(usize, Vec<String>)>,
}

/// `variant`, the keys, the metrics, `error`.
pub fn header(keys: &[String], metrics: &[String]) -> Vec<String> {
    let mut h = vec!["variant".to_string()];
    h.extend(keys.iter().cloned());
    h.extend(metrics.iter().cloned());
    h.push("error".into());
    h
}

impl Table {
    /// Writes into a staging folder (the transaction syncs it).
    pub fn write(&self, path: &Path) -> Result<(), Error> {
        output::write_in_staging(path, |w| {
            let mut csv = csv::Writer::from_writer(w);
            csv.write_record(&self.header)?;
            for (_, row) in &self.rows {
                csv.write_record(row)?;
            }
            csv.flush()
        })?;
        Ok(())
    }

    /// Reads a `sweep.csv`, refusing one too large or malformed, naming the file.
    pub fn read(path: &Path) -> Result<Self, Error> {
        let bad = |m: String| Error::Usage(format!("{}: {m}", path.display()));
        let len = std::fs::metadata(path)
            .map_err(|e| bad(format!("cannot read: {e}")))?
            .len();
        if len > MAX_TABLE_BYTES {
            return Err(bad(format!(
                "{len} bytes, over the limit of {MAX_TABLE_BYTES}"
            )));
        }
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_path(path)
            .map_err(|e| bad(e.to_string()))?;
        let mut records = reader.records();
        let header: Vec<String> = match records.next() {
            Some(r) => r
                .map_err(|e| bad(e.to_string()))?
                .iter()
                .map(str::to_string)
                .collect(),
            None => return Err(bad("empty: no header".into())),
        };
        let mut rows = Vec::new();
        for r in records {
            let r = r.map_err(|e| bad(e.to_string()))?;
            if rows.len() >= MAX_VARIANTS {
                return Err(bad(format!("over {MAX_VARIANTS} rows")));
            }
            let cells: Vec<String> = r.iter().map(str::to_string).collect();
            let index = cells
                .first()
                .and_then(|c| c.strip_prefix('v'))
                .and_then(|d| d.parse::<usize>().ok())
                .ok_or_else(|| {
                    bad(format!(
                        "row {}: the first cell is not a variant name like v0000",
                        rows.len() + 2
                    ))
                })?;
            rows.push((index, cells));
        }
        Ok(Self { header, rows })
    }

    /// The column named `name`, one cell per row.
    pub fn column(&self, name: &str) -> Vec<&str> {
        match self.header.iter().position(|h| h == name) {
            Some(c) => self.rows.iter().map(|(_, r)| r[c].as_str()).collect(),
            None => Vec::new(),
        }
    }
}

impl SweepInfo {
    /// Writes into a staging folder (the transaction syncs it).
    pub fn write(&self, path: &Path) -> Result<(), Error> {
        let text = crate::cmd::to_json(self)?;
        output::write_in_staging(path, |w| writeln!(w, "{text}"))?;
        Ok(())
    }

    /// Reads a folder's `sweep.json`; a folder without one is not a sweep's.
    pub fn read(dir: &Path) -> Result<Self, Error> {
        let path = dir.join("sweep.json");
        let bad = |m: String| Error::Usage(format!("{}: {m}", path.display()));
        let len = std::fs::metadata(&path)
            .map_err(|_| {
                Error::Usage(format!(
                    "{}: not the output of `wmr sweep` (no sweep.json)",
                    dir.display()
                ))
            })?
            .len();
        if len > MAX_INFO_BYTES {
            return Err(bad(format!(
                "{len} bytes, over the limit of {MAX_INFO_BYTES}"
            )));
        }
        let text = std::fs::read_to_string(&path).map_err(|e| bad(format!("cannot read: {e}")))?;
        serde_json::from_str(&text)
            .map_err(|e| bad(format!("not a sweep.json this wmr reads: {e}")))
    }
}
