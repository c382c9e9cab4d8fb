//! The encoder-record CSV that `wmr identify` reads and `--synthesize` writes: a header naming
//! `t,enc_left,enc_right,pwm_left,pwm_right` (any order), then one evenly spaced sample a line.
//! Every refusal is a [`RecordError`] naming the file and line. The model and the fit are in
//! [`crate::dynamics`]; this module only reads and writes the format.

use std::path::{Path, PathBuf};

use crate::dynamics::{self, Params, SynthesisInput};
use crate::output::{self, WriteError};

/// The CSV columns `wmr identify` reads and `--synthesize` writes.
pub const COLUMNS: [&str; 5] = ["t", "enc_left", "enc_right", "pwm_left", "pwm_right"];

/// Fewest samples a record may have.
pub const MIN_RECORD_SAMPLES: usize = 20;

/// A record or parameter file that cannot be used, with where and why (exit 2).
#[derive(Debug, thiserror::Error)]
#[error("{}{}: {message}", path.display(), line.map_or(String::new(), |l| format!(":{l}")))]
pub struct RecordError {
    pub path: PathBuf,
    pub line: Option<u64>,
    pub message: String,
}

pub(crate) fn bad(path: &Path, line: Option<u64>, msg: impl Into<String>) -> RecordError {
    RecordError {
        path: path.to_path_buf(),
        line,
        message: msg.into(),
    }
}

/// A record read from CSV.
#[derive(Clone, Debug, Default)]
pub struct Record {
    pub t: Vec<f64>,
    pub enc_left: Vec<f64>,
    pub enc_right: Vec<f64>,
    pub pwm_left: Vec<f64>,
    pub pwm_right: Vec<f64>,
}

/// Reads a record: a header naming the five columns (in any order), then one sample a line.
pub fn read_record(path: &Path) -> Result<Record, RecordError> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| bad(path, None, format!("cannot read: {e}")))?;
    let headers = rdr
        .headers()
        .map_err(|e| bad(path, Some(1), format!("bad header: {e}")))?
        .clone();
    let mut idx = [0usize; 5];
    for (i, name) in COLUMNS.iter().enumerate() {
        idx[i] = headers.iter().position(|h| h == *name).ok_or_else(|| {
            bad(
                path,
                Some(1),
                format!(
                    "the header must name the columns {} (missing `{name}`; found: {})",
                    COLUMNS.join(","),
                    headers.iter().collect::<Vec<_>>().join(",")
                ),
            )
        })?;
    }
    let mut rec = Record::default();
    for row in rdr.records() {
        let row = row.map_err(|e| {
            bad(
                path,
                e.position().map(|p| p.line()),
                format!("malformed CSV: {e}"),
            )
        })?;
        let line = row.position().map(|p| p.line());
        let mut vals = [0.0; 5];
        for (i, &j) in idx.iter().enumerate() {
            let cell = row.get(j).unwrap_or("");
            vals[i] = cell.parse::<f64>().map_err(|_| {
                bad(
                    path,
                    line,
                    format!("`{cell}` in column `{}` is not a number", COLUMNS[i]),
                )
            })?;
            if !vals[i].is_finite() {
                return Err(bad(
                    path,
                    line,
                    format!("{} in column `{}` is not finite", vals[i], COLUMNS[i]),
                ));
            }
        }
        if let Some(&prev) = rec.t.last()
            && vals[0] <= prev
        {
            return Err(bad(
                path,
                line,
                format!("time must increase: {} after {prev}", vals[0]),
            ));
        }
        rec.t.push(vals[0]);
        rec.enc_left.push(vals[1]);
        rec.enc_right.push(vals[2]);
        rec.pwm_left.push(vals[3]);
        rec.pwm_right.push(vals[4]);
    }
    Ok(rec)
}

/// The sample time of a record (its mean step), refusing irregular sampling.
pub fn sample_time(path: &Path, t: &[f64]) -> Result<f64, RecordError> {
    if t.len() < 2 {
        return Err(bad(
            path,
            None,
            format!(
                "too few samples: {} (need at least {MIN_RECORD_SAMPLES})",
                t.len()
            ),
        ));
    }
    let ts = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    if let Some(k) = t
        .windows(2)
        .position(|w| ((w[1] - w[0]) - ts).abs() > 0.05 * ts)
    {
        return Err(bad(
            path,
            Some(k as u64 + 3),
            format!(
                "samples must be evenly spaced ({} s apart on average, {} s here)",
                ts,
                t[k + 1] - t[k]
            ),
        ));
    }
    Ok(ts)
}

/// Parameters from `p1,p2,p3,p4,p5,p6` or a TOML file with `[dynamics.model]`.
pub fn parse_params(arg: &str) -> Result<Params, crate::Error> {
    let path = Path::new(arg);
    if path.exists() {
        #[derive(serde::Deserialize)]
        struct F {
            dynamics: D,
        }
        #[derive(serde::Deserialize)]
        struct D {
            model: M,
        }
        #[derive(serde::Deserialize)]
        struct M {
            p1: f64,
            p2: f64,
            p3: f64,
            p4: f64,
            p5: f64,
            p6: f64,
        }
        let text = std::fs::read_to_string(path)
            .map_err(|e| bad(path, None, format!("cannot read: {e}")))?;
        let f: F = toml::from_str(&text).map_err(|e| {
            bad(
                path,
                None,
                format!("needs [dynamics.model] with p1..p6: {}", e.message()),
            )
        })?;
        let m = f.dynamics.model;
        return Ok(Params([m.p1, m.p2, m.p3, m.p4, m.p5, m.p6]));
    }
    let vals: Result<Vec<f64>, _> = arg.split(',').map(|v| v.trim().parse::<f64>()).collect();
    match vals {
        Ok(v) if v.len() == 6 && v.iter().all(|x| x.is_finite()) => {
            Ok(Params([v[0], v[1], v[2], v[3], v[4], v[5]]))
        }
        _ => Err(crate::Error::Usage(format!(
            "--synthesize takes p1,p2,p3,p4,p5,p6 (six numbers) or a TOML file with [dynamics.model]; got `{arg}`"
        ))),
    }
}

/// Writes a synthetic record (`input.samples` samples) to `out`.
pub fn synthesize_file(input: &SynthesisInput, out: &Path) -> Result<(), WriteError> {
    let syn = dynamics::synthesize(input);
    output::write_atomically(out, |w| {
        writeln!(w, "{}", COLUMNS.join(","))?;
        for k in 0..syn.t.len() {
            writeln!(
                w,
                "{:?},{:?},{:?},{:?},{:?}",
                syn.t[k],
                syn.counts_left[k],
                syn.counts_right[k],
                syn.pwm_left[k],
                syn.pwm_right[k]
            )?;
        }
        Ok(())
    })
}
