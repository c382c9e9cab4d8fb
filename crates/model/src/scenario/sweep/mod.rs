//! Sweep files: a base scenario, the keys that vary and how their values combine, resolved
//! once into a [`Sweep`] whose variants are numbered in a fixed order.
//!
//! A variant is the base scenario's text with each swept key set to its value (edited in
//! place, see [`key`]), parsed and checked by [`Scenario::parse`] like any scenario file, so
//! a variant is refused exactly as the same file would be, at the base file's line. Knows
//! nothing of running, drawing or writing; `wmr_app::sweep` does that.

mod bounds;
pub mod key;

use std::path::Path;

use serde::Deserialize;
use sha2::{Digest, Sha256};

use super::error::Located;
use super::file::S;
use super::{Scenario, ScenarioError, builtin};
use key::KeyPath;

/// The most keys one sweep varies.
pub const MAX_KEYS: usize = 16;
/// The most values one key takes.
pub const MAX_VALUES: usize = 100_000;
/// The most variants one sweep has.
pub const MAX_VARIANTS: usize = 1_000_000;
/// The most variants a sweep that writes per-variant folders (`render = "plots"` or
/// `"frames"`) has.
pub const MAX_RENDERED_VARIANTS: usize = 10_000;
/// The largest sweep or base scenario file read, in bytes; a variant's scenario text (the
/// base with every key at its longest value) must fit it too.
pub const MAX_FILE_BYTES: u64 = 1 << 20;
/// The largest `sweep.csv` a sweep may write (and a merge reads): a sweep whose table, at its
/// values' longest cells, could be larger is refused before anything runs.
pub const MAX_TABLE_BYTES: u64 = 512 << 20;
/// The most scenario text a sweep checks and parses over all its variants (variants times the
/// variant's length): every shard checks every variant, and 256 MiB is some 350,000 variants
/// of the 700-byte lecture scenario, under a minute's checking on two cores.
pub const MAX_SWEEP_TEXT_BYTES: u64 = 256 << 20;
/// Bytes of a metric cell at most: the shortest round-trip text of an `f64`.
pub(super) const METRIC_CELL_BYTES: u64 = 24;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    scenario: S<String>,
    vary: Option<S<Vec<S<VaryFile>>>>,
    combine: Option<S<Combine>>,
    output: Option<S<OutputFile>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct VaryFile {
    key: S<String>,
    values: Option<S<Vec<toml::Value>>>,
    range: Option<S<RangeFile>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeFile {
    start: S<f64>,
    stop: S<f64>,
    count: S<i64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputFile {
    render: Option<SweepRender>,
    metrics: Option<S<Vec<S<String>>>>,
}

/// How the swept keys' value lists make variants.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Combine {
    /// Every combination; the first key changes slowest, the last fastest.
    Product,
    /// The i-th values of every key together; the lists have one length.
    Zip,
}

/// What each variant writes besides its row of `sweep.csv`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SweepRender {
    /// Nothing: the row only.
    None,
    /// `variants/vNNNN/`: trajectory.csv, summary.json, the summary plots and the page.
    Plots,
    /// `variants/vNNNN/`: as `plots`, with the animation frames.
    Frames,
}

/// The metric groups `[output] metrics` names, each a set of `sweep.csv` columns.
pub const METRIC_GROUPS: [(&str, &[&str]); 3] = [
    ("final_pose", &["final_x_m", "final_y_m", "final_psi_rad"]),
    ("path_length_m", &["path_length_m"]),
    (
        "control",
        &[
            "tracking_error_max_m",
            "tracking_error_rms_m",
            "time_to_goal_s",
            "saturation_time_s",
        ],
    ),
];

/// One swept key and its values.
#[derive(Clone, Debug)]
pub struct Vary {
    pub key: KeyPath,
    pub values: Vec<toml_edit::Value>,
}

/// A checked sweep: the base scenario's text and document, the keys and the variant order.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The sweep file, as shown in messages.
    pub source: String,
    /// The base scenario: a file path (relative to the sweep file) or `builtin:NAME`.
    pub base_source: String,
    base_name: String,
    base: toml_edit::DocumentMut,
    pub vary: Vec<Vary>,
    pub combine: Combine,
    pub render: SweepRender,
    /// The `sweep.csv` metric columns, in table order.
    pub metrics: Vec<&'static str>,
    /// The number of variants.
    pub count: usize,
    /// SHA-256 of the sweep file and the base scenario's text, in hex: shards of one sweep
    /// carry the same.
    pub sha256: String,
}

/// Reads a text file of at most [`MAX_FILE_BYTES`] (a regular file: never a FIFO or device).
fn read_bounded(path: &Path, label: &str, what: &str) -> Result<String, ScenarioError> {
    wmr_base::infile::read_text(path, MAX_FILE_BYTES).map_err(|why| ScenarioError {
        file: label.to_string(),
        line: None,
        column: None,
        key: None,
        message: format!("the {what} {why}"),
        source_line: None,
    })
}

impl Sweep {
    /// Reads and checks a sweep file; its base scenario file is found relative to it.
    pub fn from_path(path: &Path) -> Result<Self, ScenarioError> {
        let label = path.display().to_string();
        let src = read_bounded(path, &label, "sweep file")?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::parse(&src, &label, dir)
    }

    /// Parses and checks sweep text; `dir` is where a base scenario path is relative to.
    pub fn parse(src: &str, label: &str, dir: &Path) -> Result<Self, ScenarioError> {
        let loc = Located { file: label, src };
        let raw: SweepFile = toml::from_str(src).map_err(|e| loc.from_toml(&e))?;
        let (base_source, base_name, base_text) = base_scenario(&loc, &raw.scenario, dir)?;
        // The base must be a valid scenario on its own: its errors are its own, not a variant's.
        Scenario::parse(&base_text, &base_source, &base_name)?;
        let base: toml_edit::DocumentMut = base_text.parse().map_err(|e| ScenarioError {
            file: base_source.clone(),
            line: None,
            column: None,
            key: None,
            message: format!("cannot edit the scenario: {e}"),
            source_line: None,
        })?;
        let vary = resolve_vary(&loc, raw.vary.as_ref(), &base)?;
        let combine = raw
            .combine
            .as_ref()
            .map_or(Combine::Product, |c| *c.get_ref());
        let count = variant_count(&loc, &raw, &vary, combine)?;
        let output = raw.output.as_ref().map(|o| o.get_ref());
        let render = output.and_then(|o| o.render).unwrap_or(SweepRender::None);
        if render != SweepRender::None && count > MAX_RENDERED_VARIANTS {
            let span = raw.output.as_ref().map(|o| o.span());
            return Err(loc.error(span, Some("output.render".into()), format!(
                "{count} variants would each write a folder: at most {MAX_RENDERED_VARIANTS} may (use render = \"none\", or fewer values)"
            )));
        }
        let metrics = resolve_metrics(&loc, output.and_then(|o| o.metrics.as_ref()))?;
        let span = raw.vary.as_ref().map(|v| v.span());
        bounds::check_sizes(&loc, span, &vary, count, base_text.len(), metrics.len())?;
        let mut hash = Sha256::new();
        for part in [src, "\0", &base_text] {
            hash.update(part.as_bytes());
        }
        let sha256 = hash.finalize().iter().map(|b| format!("{b:02x}")).collect();
        Ok(Self {
            source: label.to_string(),
            base_source,
            base_name,
            base,
            vary,
            combine,
            render,
            metrics,
            count,
            sha256,
        })
    }

    /// Variant `i`'s name: `v0000`, `v0001`, ... (more digits past 9999).
    pub fn variant_name(i: usize) -> String {
        format!("v{i:04}")
    }

    /// The value each key takes in variant `i` (`i < self.count`). Product order: the last
    /// key changes fastest, as nested loops over the keys in file order would.
    pub fn values(&self, i: usize) -> Vec<&toml_edit::Value> {
        match self.combine {
            Combine::Zip => self.vary.iter().map(|v| &v.values[i]).collect(),
            Combine::Product => {
                let mut rest = i;
                let mut out: Vec<&toml_edit::Value> = self
                    .vary
                    .iter()
                    .rev()
                    .map(|v| {
                        let j = rest % v.values.len();
                        rest /= v.values.len();
                        &v.values[j]
                    })
                    .collect();
                out.reverse();
                out
            }
        }
    }

    /// `key = value, ...` of variant `i`, for messages.
    pub fn describe(&self, i: usize) -> String {
        let parts: Vec<String> = self
            .vary
            .iter()
            .zip(self.values(i))
            .map(|(v, x)| format!("{} = {}", v.key, cell(x)))
            .collect();
        parts.join(", ")
    }

    /// Variant `i` as a checked scenario, named `BASE-vNNNN`. An invalid variant's error is
    /// the scenario check's, at the base file's line, with the variant named first.
    pub fn scenario(&self, i: usize) -> Result<Scenario, ScenarioError> {
        let mut doc = self.base.clone();
        for (v, x) in self.vary.iter().zip(self.values(i)) {
            // Every key was found in the base when the sweep was read.
            v.key.set(&mut doc, x).map_err(|e| ScenarioError {
                file: self.source.clone(),
                line: None,
                column: None,
                key: Some(v.key.to_string()),
                message: e.to_string(),
                source_line: None,
            })?;
        }
        let text = doc.to_string();
        let mut scenario =
            Scenario::parse(&text, &self.base_source, &self.base_name).map_err(|mut e| {
                e.message = format!(
                    "variant {} ({}) of sweep {}: {}",
                    Self::variant_name(i),
                    self.describe(i),
                    self.source,
                    e.message
                );
                e
            })?;
        scenario.simulation.name =
            format!("{}-{}", scenario.simulation.name, Self::variant_name(i));
        Ok(scenario)
    }
}

/// A value as a `sweep.csv` cell: strings bare, numbers and the rest as TOML writes them.
pub fn cell(v: &toml_edit::Value) -> String {
    match v {
        toml_edit::Value::String(s) => s.value().clone(),
        toml_edit::Value::Float(f) => format!("{}", f.value()),
        other => other.to_string().trim().to_string(),
    }
}

/// The base scenario: a file relative to the sweep file, else a built-in name.
fn base_scenario(
    loc: &Located,
    name: &S<String>,
    dir: &Path,
) -> Result<(String, String, String), ScenarioError> {
    let given = name.get_ref();
    let path = dir.join(given);
    // Anything at that path but a folder is meant as the file: a FIFO or a device is refused
    // by the bounded read, not taken for a built-in's name.
    let there = std::fs::metadata(&path).map_or_else(
        |_| std::fs::symlink_metadata(&path).is_ok(),
        |m| !m.is_dir(),
    );
    if there {
        let label = path.display().to_string();
        let text = read_bounded(&path, &label, "scenario file")?;
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scenario");
        return Ok((label, stem.to_string(), text));
    }
    if let Some(b) = builtin::find(given) {
        return Ok((
            format!("builtin:{}", b.name),
            b.name.to_string(),
            b.source.to_string(),
        ));
    }
    let names: Vec<String> = builtin::ALL.iter().map(|b| b.name.to_string()).collect();
    let hint = super::error::closest(given, &names)
        .map(|b| format!("; did you mean `{b}`?"))
        .unwrap_or_default();
    Err(loc.at(name.span(), "scenario", format!(
        "`{given}` is neither a file (looked for {}) nor a built-in scenario{hint} (`wmr list` names them)",
        path.display()
    )))
}

fn resolve_vary(
    loc: &Located,
    raw: Option<&S<Vec<S<VaryFile>>>>,
    base: &toml_edit::DocumentMut,
) -> Result<Vec<Vary>, ScenarioError> {
    let Some(list) = raw.filter(|l| !l.get_ref().is_empty()) else {
        return Err(loc.error(
            None,
            Some("vary".into()),
            "a sweep needs at least one [[vary]] table naming a key and its values",
        ));
    };
    if list.get_ref().len() > MAX_KEYS {
        return Err(loc.at(
            list.span(),
            "vary",
            format!("{} keys vary: at most {MAX_KEYS} may", list.get_ref().len()),
        ));
    }
    let mut out: Vec<Vary> = Vec::new();
    for (j, entry) in list.get_ref().iter().enumerate() {
        let v = entry.get_ref();
        let at = format!("vary[{j}]");
        let key = KeyPath::parse(v.key.get_ref())
            .and_then(|k| k.check(base).map(|()| k))
            .map_err(|e| loc.at(v.key.span(), format!("{at}.key"), e.to_string()))?;
        if out.iter().any(|o| o.key == key) {
            return Err(loc.at(
                v.key.span(),
                format!("{at}.key"),
                format!("`{key}` is swept twice"),
            ));
        }
        let values = match (&v.values, &v.range) {
            (Some(values), None) => list_values(loc, values, &at)?,
            (None, Some(range)) => range_values(loc, range, &at)?,
            _ => {
                return Err(loc.at(
                    entry.span(),
                    at,
                    "give either `values = [...]` or `range = { start, stop, count }`",
                ));
            }
        };
        out.push(Vary { key, values });
    }
    Ok(out)
}

fn list_values(
    loc: &Located,
    values: &S<Vec<toml::Value>>,
    at: &str,
) -> Result<Vec<toml_edit::Value>, ScenarioError> {
    let list = values.get_ref();
    let key = format!("{at}.values");
    if list.is_empty() || list.len() > MAX_VALUES {
        return Err(loc.at(
            values.span(),
            key,
            format!("{} values: give 1 to {MAX_VALUES}", list.len()),
        ));
    }
    list.iter()
        .map(|v| {
            edit_value(v).ok_or_else(|| {
                loc.at(
                    values.span(),
                    key.clone(),
                    "dates and times cannot be swept",
                )
            })
        })
        .collect()
}

fn range_values(
    loc: &Located,
    range: &S<RangeFile>,
    at: &str,
) -> Result<Vec<toml_edit::Value>, ScenarioError> {
    let r = range.get_ref();
    let start = super::check::finite(loc, &r.start, &format!("{at}.range.start"))?;
    let stop = super::check::finite(loc, &r.stop, &format!("{at}.range.stop"))?;
    let count = *r.count.get_ref();
    if !(1..=MAX_VALUES as i64).contains(&count) {
        return Err(loc.at(
            r.count.span(),
            format!("{at}.range.count"),
            format!("must be a whole number from 1 to {MAX_VALUES} (got {count})"),
        ));
    }
    let n = count as usize;
    // Evenly spaced as MATLAB's linspace: the ends are exactly start and stop.
    Ok((0..n)
        .map(|k| {
            let x = if n == 1 {
                start
            } else if k == n - 1 {
                stop
            } else {
                start + (stop - start) * k as f64 / (n - 1) as f64
            };
            toml_edit::Value::from(x)
        })
        .collect())
}

fn variant_count(
    loc: &Located,
    raw: &SweepFile,
    vary: &[Vary],
    combine: Combine,
) -> Result<usize, ScenarioError> {
    let lens: Vec<usize> = vary.iter().map(|v| v.values.len()).collect();
    let span = raw.combine.as_ref().map(|c| c.span());
    match combine {
        Combine::Zip => {
            if lens.iter().any(|&l| l != lens[0]) {
                let each: Vec<String> = vary
                    .iter()
                    .map(|v| format!("{} has {}", v.key, v.values.len()))
                    .collect();
                return Err(loc.error(
                    span,
                    Some("combine".into()),
                    format!("zip needs value lists of one length: {}", each.join(", ")),
                ));
            }
            Ok(lens[0])
        }
        Combine::Product => lens
            .iter()
            .try_fold(1usize, |acc, &l| {
                acc.checked_mul(l).filter(|&n| n <= MAX_VARIANTS)
            })
            .ok_or_else(|| {
                let each: Vec<String> = lens.iter().map(usize::to_string).collect();
                loc.error(
                    span.or(raw.vary.as_ref().map(|v| v.span())),
                    Some("vary".into()),
                    format!(
                        "{} values make over {MAX_VARIANTS} variants",
                        each.join(" x ")
                    ),
                )
            }),
    }
}

fn resolve_metrics(
    loc: &Located,
    raw: Option<&S<Vec<S<String>>>>,
) -> Result<Vec<&'static str>, ScenarioError> {
    let every = || {
        METRIC_GROUPS
            .iter()
            .flat_map(|(_, cols)| cols.iter().copied())
    };
    let Some(list) = raw else {
        return Ok(every().collect());
    };
    let mut wanted: Vec<&'static str> = Vec::new();
    for name in list.get_ref() {
        let n = name.get_ref().as_str();
        let cols: Vec<&'static str> = match METRIC_GROUPS.iter().find(|(g, _)| *g == n) {
            Some((_, cols)) => cols.to_vec(),
            None => match every().find(|c| *c == n) {
                Some(c) => vec![c],
                None => {
                    let valid: Vec<String> = METRIC_GROUPS
                        .iter()
                        .map(|(g, _)| g.to_string())
                        .chain(every().map(str::to_string))
                        .collect();
                    let hint = super::error::closest(n, &valid)
                        .map(|b| format!("did you mean `{b}`? "))
                        .unwrap_or_default();
                    return Err(loc.at(
                        name.span(),
                        "output.metrics",
                        format!("unknown metric `{n}`; {hint}(valid: {})", valid.join(", ")),
                    ));
                }
            },
        };
        wanted.extend(cols);
    }
    // Table order, each column once, whatever order the file lists them in.
    Ok(every().filter(|c| wanted.contains(c)).collect())
}

/// A TOML value as `toml_edit` writes it; `None` for dates, which no scenario key takes.
fn edit_value(v: &toml::Value) -> Option<toml_edit::Value> {
    Some(match v {
        toml::Value::String(s) => s.as_str().into(),
        toml::Value::Integer(i) => (*i).into(),
        toml::Value::Float(f) => (*f).into(),
        toml::Value::Boolean(b) => (*b).into(),
        toml::Value::Array(a) => {
            let mut out = toml_edit::Array::new();
            for x in a {
                out.push(edit_value(x)?);
            }
            toml_edit::Value::Array(out)
        }
        toml::Value::Table(t) => {
            let mut out = toml_edit::InlineTable::new();
            for (k, x) in t {
                out.insert(k, edit_value(x)?);
            }
            toml_edit::Value::InlineTable(out)
        }
        toml::Value::Datetime(_) => return None,
    })
}

#[cfg(test)]
mod tests;
