//! The encoder-record CSV that `wmr identify` reads and `--synthesize` writes: a header naming
//! `t,enc_left,enc_right,pwm_left,pwm_right` (any order), then one evenly spaced sample a line.
//! Every refusal is a [`RecordError`] naming the file and line. The model and the fit are in
//! [`wmr_model::dynamics`], the command in [`crate::identify`]; this module only reads and
//! writes the format (and the `[dynamics.model]` parameter file), and knows nothing of the
//! crate's [`crate::Error`], which wraps its errors.

use std::path::{Path, PathBuf};

use wmr_model::dynamics::{Params, Synthetic};
use wmr_output::output::{self, WriteError};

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

/// Most samples a record may have (and `--synthesize` may write): two million, an hour at
/// 555 samples a second; the columns kept then take 80 MB, and the fit a few times that.
pub const MAX_RECORD_SAMPLES: usize = 2_000_000;

/// Largest record file read, in bytes (256 MiB: two million rows of up to 134 bytes).
pub const MAX_RECORD_BYTES: u64 = 256 << 20;

/// Longest row of a record, in bytes (give or take the reader's 8 KiB buffer): five numbers
/// need far less, and the CSV reader holds one row at a time, so this bounds what a row of a
/// million cells could make it allocate.
pub const MAX_ROW_BYTES: u64 = 16 << 10;

/// Largest parameter file `--synthesize` reads, in bytes.
pub const MAX_PARAMS_BYTES: u64 = 1 << 20;

/// A file's text as the CSV reader reads it, failing once the row being read (from `start`,
/// which the caller moves past each row it has read) runs past [`MAX_ROW_BYTES`], or the file
/// past `limit` bytes. The reader asks for more only when its buffer is used up, so what was
/// read past `start` is the row so far.
struct RowBound<R> {
    inner: R,
    read: u64,
    limit: u64,
    start: std::rc::Rc<std::cell::Cell<u64>>,
    tripped: std::rc::Rc<std::cell::Cell<Option<&'static str>>>,
}

impl<R: std::io::Read> std::io::Read for RowBound<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let trip = |why: &'static str, cell: &std::cell::Cell<Option<&'static str>>| {
            cell.set(Some(why));
            Err(std::io::Error::new(std::io::ErrorKind::InvalidData, why))
        };
        if self.read.saturating_sub(self.start.get()) > MAX_ROW_BYTES {
            return trip("row", &self.tripped);
        }
        if self.read > self.limit {
            return trip("file", &self.tripped);
        }
        let n = self.inner.read(buf)?;
        self.read += n as u64;
        Ok(n)
    }
}

/// Opens a regular file of at most `limit` bytes (through [`wmr_base::infile`]: never a FIFO, a
/// device or a `/proc` file), refusing it before anything is read.
pub(crate) fn open_bounded(
    path: &Path,
    what: &str,
    limit: u64,
) -> Result<std::fs::File, RecordError> {
    wmr_base::infile::open_regular(path, limit)
        .map(|(f, _)| f)
        .map_err(|e| bad(path, None, format!("{what}: {e}")))
}

/// At most `max` characters of a cell or header, escaped, for an error message on one line.
pub(crate) fn quoted(s: &str) -> String {
    const MAX: usize = 40;
    let mut out: String = s.chars().take(MAX).flat_map(char::escape_debug).collect();
    if s.chars().nth(MAX).is_some() {
        out.push_str("...");
    }
    out
}

/// Reads a record: a header naming the five columns (in any order), then one sample a line;
/// at most [`MAX_RECORD_BYTES`], [`MAX_RECORD_SAMPLES`] rows and [`MAX_ROW_BYTES`] a row. The
/// file is streamed: only the five typed columns are kept.
pub fn read_record(path: &Path) -> Result<Record, RecordError> {
    let file = open_bounded(path, "an encoder record (CSV)", MAX_RECORD_BYTES)?;
    read_from(file, path, MAX_RECORD_SAMPLES, MAX_RECORD_BYTES)
}

fn read_from<R: std::io::Read>(
    inner: R,
    path: &Path,
    max_rows: usize,
    max_bytes: u64,
) -> Result<Record, RecordError> {
    let start = std::rc::Rc::new(std::cell::Cell::new(0));
    let tripped = std::rc::Rc::new(std::cell::Cell::new(None));
    let bounded = RowBound {
        inner,
        read: 0,
        limit: max_bytes,
        start: start.clone(),
        tripped: tripped.clone(),
    };
    let rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .buffer_capacity(8 << 10)
        .from_reader(bounded);
    read_rows(rdr, path, max_rows, max_bytes, &Bounds { start, tripped })
}

/// The shared state of a [`RowBound`]: where the current row starts, and why it stopped.
struct Bounds {
    start: std::rc::Rc<std::cell::Cell<u64>>,
    tripped: std::rc::Rc<std::cell::Cell<Option<&'static str>>>,
}

fn column_indices<R: std::io::Read>(
    rdr: &mut csv::Reader<R>,
    path: &Path,
) -> Result<[usize; 5], RecordError> {
    let headers = rdr
        .headers()
        .map_err(|e| bad(path, Some(1), format!("bad header: {e}")))?
        .clone();
    let mut idx = [0usize; 5];
    for (i, name) in COLUMNS.iter().enumerate() {
        idx[i] = headers.iter().position(|h| h == *name).ok_or_else(|| {
            let found: Vec<String> = headers.iter().take(10).map(quoted).collect();
            bad(
                path,
                Some(1),
                format!(
                    "the header must name the columns {} (missing `{name}`; found: {}{})",
                    COLUMNS.join(","),
                    found.join(","),
                    if headers.len() > 10 { ",..." } else { "" }
                ),
            )
        })?;
    }
    Ok(idx)
}

fn read_rows<R: std::io::Read>(
    mut rdr: csv::Reader<R>,
    path: &Path,
    max_rows: usize,
    max_bytes: u64,
    bounds: &Bounds,
) -> Result<Record, RecordError> {
    let idx = column_indices(&mut rdr, path).map_err(|e| stopped(bounds, path, 1, max_bytes, e))?;
    let width = rdr.headers().map_or(0, |h| h.len());
    let mut rec = Record::default();
    let mut row = csv::StringRecord::new();
    loop {
        bounds.start.set(rdr.position().byte());
        let next_line = rdr.position().line();
        let more = rdr.read_record(&mut row).map_err(|e| {
            let line = e.position().map_or(next_line, |p| p.line());
            let msg = match e.kind() {
                csv::ErrorKind::UnequalLengths { len, .. } => format!(
                    "a ragged row: {len} cells where the header has {width} (every row needs one cell per column)"
                ),
                _ => format!("malformed CSV: {e}"),
            };
            stopped(bounds, path, line, max_bytes, bad(path, Some(line), msg))
        })?;
        if !more {
            break;
        }
        let line = row.position().map(|p| p.line());
        if rec.t.len() == max_rows {
            return Err(bad(
                path,
                line,
                format!("more than {max_rows} samples, the limit for a record"),
            ));
        }
        let mut vals = [0.0; 5];
        for (i, &j) in idx.iter().enumerate() {
            let cell = row.get(j).unwrap_or("");
            vals[i] = cell.parse::<f64>().map_err(|_| {
                bad(
                    path,
                    line,
                    format!(
                        "`{}` in column `{}` is not a number",
                        quoted(cell),
                        COLUMNS[i]
                    ),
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
    if rdr.position().byte() > max_bytes {
        return Err(grew(path, max_bytes));
    }
    Ok(rec)
}

fn grew(path: &Path, max_bytes: u64) -> RecordError {
    bad(
        path,
        None,
        format!(
            "grew past the {} MiB limit while being read",
            max_bytes >> 20
        ),
    )
}

/// The error to report when reading stopped at `line`: the bound that tripped, if one did.
fn stopped(
    bounds: &Bounds,
    path: &Path,
    line: u64,
    max_bytes: u64,
    other: RecordError,
) -> RecordError {
    match bounds.tripped.get() {
        Some("row") => bad(
            path,
            Some(line),
            format!("a row longer than {MAX_ROW_BYTES} bytes (a record's rows are five numbers)"),
        ),
        Some(_) => grew(path, max_bytes),
        None => other,
    }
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

/// Parameters from a TOML file with `[dynamics.model]` (p1 to p6).
pub fn read_params(path: &Path) -> Result<Params, RecordError> {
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
    let text = wmr_base::infile::read_text(path, MAX_PARAMS_BYTES)
        .map_err(|e| bad(path, None, format!("a parameter file (TOML): {e}")))?;
    let f: F = toml::from_str(&text).map_err(|e| {
        bad(
            path,
            None,
            format!("needs [dynamics.model] with p1..p6: {}", e.message()),
        )
    })?;
    let m = f.dynamics.model;
    Ok(Params([m.p1, m.p2, m.p3, m.p4, m.p5, m.p6]))
}

/// Writes the record `syn` to `path` (in a run's staging: the caller commits it).
pub fn write_record(syn: &Synthetic, path: &Path) -> Result<(), WriteError> {
    output::write_atomically(path, |w| {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(text: &str, max_rows: usize, max_bytes: u64) -> Result<Record, RecordError> {
        read_from(text.as_bytes(), Path::new("r.csv"), max_rows, max_bytes)
    }

    #[test]
    fn the_sample_and_byte_limits_hold_while_reading() {
        let mut text = format!("{}\n", COLUMNS.join(","));
        for k in 0..5 {
            text.push_str(&format!("{k},0,0,1,2\n"));
        }
        assert_eq!(rows(&text, 5, 1 << 20).unwrap().t.len(), 5);
        let e = rows(&text, 4, 1 << 20).unwrap_err();
        assert_eq!(e.line, Some(6));
        assert!(e.message.contains("more than 4 samples"), "{e}");
        let e = rows(&text, 5, 20).unwrap_err();
        assert!(e.message.contains("grew past"), "{e}");
    }

    #[test]
    fn messages_quote_cells_on_one_short_line() {
        let long = "x".repeat(1000);
        let text = format!("{}\n0,\"a\nb\",0,1,2\n1,{long},0,1,2\n", COLUMNS.join(","));
        let e = rows(&text, 10, 1 << 20).unwrap_err().to_string();
        assert!(e.contains("`a\\nb`") && !e.contains('\n'), "{e}");
        let text = format!("{}\n0,0,0,1,2\n1,{long},0,1,2\n", COLUMNS.join(","));
        let e = rows(&text, 10, 1 << 20).unwrap_err().to_string();
        assert!(e.len() < 200 && e.contains("..."), "{e}");
        assert!(quoted("\u{0}\r").contains("\\0"));
    }
}
