//! `wmr sweep SWEEP.toml`: run every variant of a sweep in one process on all cores, write
//! one row per variant to `sweep.csv`, plot each metric against each swept key, and, when the
//! sweep asks, each variant's own files under `variants/vNNNN/`; `--shard K/N` (or a
//! scheduler's array-job variables) runs one share, and `wmr sweep merge` joins the shares.
//! The whole sweep is one transaction, as a run is.
//!
//! The API: [`load`] a sweep file, pick the share with [`resolve_shard`], [`run`] it (or
//! [`merge`] the shares) into a [`SweepReport`]; printing it is the caller's.

use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use super::painter::Painter;
use super::run::{RunOptions as Options, check_frame_count, write::write_run};
use crate::Error;
use wmr_model::scenario::RendererChoice;
use wmr_model::scenario::sweep::{Sweep, SweepRender, cell};
use wmr_output::output::create_dir;
use wmr_output::output::transaction::Transaction;

pub mod merge;
pub mod metrics;
mod plots;
pub mod shard;
pub mod table;

pub use merge::{MergeOptions, merge};
pub use shard::{Shard, ShardError, ShardSource, resolve as resolve_shard};
pub use table::SweepInfo;
use table::Table;

/// What a sweep is asked to do.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// The sweep's folder (replaced as one transaction).
    pub out: PathBuf,
    /// The share of the variants to run; `None` runs them all.
    pub shard: Option<Shard>,
    pub renderer: RendererChoice,
}

/// What a sweep (or a merge of its shards) wrote.
#[derive(Clone, Debug)]
pub struct SweepReport {
    pub out_dir: PathBuf,
    /// What `sweep.json` says: the variants, the rows, how many failed, the plots.
    pub info: SweepInfo,
    pub seconds: f64,
    /// Why `auto` drew with the CPU renderer, when it did.
    pub renderer_fallback: Option<String>,
}

impl SweepReport {
    /// The sweep's files are written either way; a sweep with failed variants is an error
    /// ([`Error::VariantsFailed`], exit 1) naming the table whose rows say why.
    pub fn failures(&self) -> Result<(), Error> {
        if self.info.failed > 0 {
            return Err(Error::VariantsFailed {
                failed: self.info.failed,
                rows: self.info.rows,
                table: self.out_dir.join("sweep.csv"),
            });
        }
        Ok(())
    }
}

/// Reads and checks a sweep file (its base scenario included).
pub fn load(path: &Path) -> Result<Sweep, Error> {
    Ok(Sweep::from_path(path)?)
}

/// Where a sweep file's sweep goes by default: `out/<file stem>`.
pub fn default_out(path: &Path) -> PathBuf {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("sweep");
    Path::new("out").join(stem)
}

/// The most simulation steps one sweep (or one shard of it) runs over all its variants, under
/// a minute's work on two cores: a sweep that asks for more is refused before it runs.
pub const MAX_SWEEP_STEPS: u64 = 1_000_000_000;

/// The memory the variants running at one time may hold in their trajectories: fewer run at
/// once when each is long.
const MAX_CONCURRENT_TRAJECTORY_BYTES: u64 = 2 << 30;

/// Checks every variant (refusing the sweep at the first invalid one, in variant order, before
/// anything runs) and returns the steps of this shard's variants; refuses a shard that would
/// run more than [`MAX_SWEEP_STEPS`].
fn check_variants(sweep: &Sweep, shard: Option<Shard>) -> Result<(u64, u64), Error> {
    use std::sync::atomic::{AtomicU64, Ordering};
    let frames = sweep.render == SweepRender::Frames;
    let (total, longest) = (AtomicU64::new(0), AtomicU64::new(0));
    let first_bad = (0..sweep.count).into_par_iter().find_map_first(|i| {
        if let Err(e) = super::interrupt::check() {
            return Some(e);
        }
        let checked = sweep.scenario(i).map_err(Error::from).and_then(|s| {
            if frames {
                check_frame_count(&s)?;
            }
            Ok(s)
        });
        match checked {
            Ok(s) if shard.is_none_or(|k| k.has(i)) => {
                let steps: u64 = s.simulation.segments.iter().map(|p| p.steps as u64).sum();
                total.fetch_add(steps, Ordering::Relaxed);
                longest.fetch_max(steps, Ordering::Relaxed);
                None
            }
            Ok(_) => None,
            Err(e) => Some(e),
        }
    });
    if let Some(e) = first_bad {
        return Err(e);
    }
    let total = total.into_inner();
    if total > MAX_SWEEP_STEPS {
        return Err(Error::Usage(format!(
            "sweep {}: its {} variants{} run {total} simulation steps in all, over the limit of {MAX_SWEEP_STEPS} for one process: split it with --shard K/N, raise sim.dt or shorten the segments",
            wmr_base::shown::text(&sweep.source),
            shard.map_or(sweep.count, |s| s.len(sweep.count)),
            shard.map_or(String::new(), |s| format!(" of shard {s}"))
        )));
    }
    Ok((total, longest.into_inner()))
}

/// How many variants of `longest` steps may run at one time.
fn concurrent_variants(longest: u64) -> usize {
    // t, pose, twist and the per-row command, plus each wheel's speed and steering angle.
    let per_row = 8 + 24 + 24 + 48 + 16 * 16;
    let each = longest.saturating_mul(per_row).max(1);
    let fit = (MAX_CONCURRENT_TRAJECTORY_BYTES / each).max(1) as usize;
    fit.min(rayon::current_num_threads())
}

/// Checks every variant (refusing the sweep at the first invalid one, in variant order, before
/// anything runs), then runs this shard's variants on all cores and writes the sweep.
pub fn run(sweep: &Sweep, opts: &SweepOptions) -> Result<SweepReport, Error> {
    super::interrupt::install();
    let start = Instant::now();
    let (_, longest) = check_variants(sweep, opts.shard)?;
    let whole = opts.shard.is_none();
    let needs_painter = whole || sweep.render != SweepRender::None;
    let (painter, renderer_fallback) = if needs_painter {
        let opened = Painter::open(opts.renderer)?;
        (Some(opened.painter), opened.fallback)
    } else {
        (None, None)
    };
    let mine: Vec<usize> = (0..sweep.count)
        .filter(|&i| opts.shard.is_none_or(|s| s.has(i)))
        .collect();
    super::interrupt::check()?;
    let tx = Transaction::folder(&opts.out)?;
    let staging = tx.path().to_path_buf();
    if sweep.render != SweepRender::None {
        create_dir(&staging.join("variants"))?;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(concurrent_variants(longest))
        .build()
        .map_err(|e| Error::Internal(format!("cannot start the sweep's threads: {e}")))?;
    let rows: Vec<csv::StringRecord> = pool.install(|| {
        mine.par_iter()
            .map(|&i| variant_row(sweep, i, painter.as_ref(), &staging))
            .collect::<Result<_, Error>>()
    })?;
    let keys: Vec<String> = sweep.vary.iter().map(|v| v.key.to_string()).collect();
    let metrics: Vec<String> = sweep.metrics.iter().map(|m| m.to_string()).collect();
    let table = Table {
        header: table::header(&keys, &metrics),
        rows: mine.iter().copied().zip(rows).collect(),
    };
    let rows_sha256 = table.write(&staging.join("sweep.csv"))?;
    let plots = match (&painter, whole) {
        (Some(p), true) => plots::draw(p, &table, &keys, &metrics, &staging)?,
        _ => Vec::new(),
    };
    let info = SweepInfo {
        wmr_version: env!("CARGO_PKG_VERSION").to_string(),
        sweep: sweep.source.clone(),
        sweep_sha256: sweep.sha256.clone(),
        scenario: sweep.base_source.clone(),
        variants: sweep.count,
        combine: sweep.combine,
        render: sweep.render,
        keys,
        metrics,
        shard: opts.shard,
        rows: table.rows.len(),
        rows_sha256,
        failed: failed_rows(&table),
        plots,
        renderer: painter.as_ref().map(|p| p.kind().to_string()),
    };
    info.write(&staging.join("sweep.json"))?;
    super::interrupt::check()?;
    tx.commit()?;
    Ok(SweepReport {
        out_dir: opts.out.clone(),
        info,
        seconds: start.elapsed().as_secs_f64(),
        renderer_fallback,
    })
}

/// Rows whose `error` cell is not empty.
pub(super) fn failed_rows(table: &Table) -> usize {
    table
        .rows
        .iter()
        .filter(|(_, r)| r.iter().next_back().is_some_and(|e| !e.is_empty()))
        .count()
}

/// Runs variant `i` and gives its `sweep.csv` row; a run that fails is a row with its error,
/// while a file that cannot be written stops the sweep.
fn variant_row(
    sweep: &Sweep,
    i: usize,
    painter: Option<&Painter>,
    staging: &Path,
) -> Result<csv::StringRecord, Error> {
    super::interrupt::check()?;
    let mut scenario = sweep.scenario(i)?;
    let mut row = vec![Sweep::variant_name(i)];
    row.extend(sweep.values(i).into_iter().map(cell));
    let dt = scenario.simulation.dt;
    let run = match scenario.simulation.run() {
        Ok(run) => run,
        Err(e) => {
            row.extend(sweep.metrics.iter().map(|_| String::new()));
            row.push(e.to_string());
            return Ok(row.into());
        }
    };
    row.extend(
        metrics::metrics(&run, dt, &sweep.metrics)
            .into_iter()
            .map(metrics::number_cell),
    );
    row.push(String::new());
    if sweep.render != SweepRender::None {
        let dir = staging.join("variants").join(Sweep::variant_name(i));
        create_dir(&dir)?;
        let opts = Options {
            frames: sweep.render == SweepRender::Frames,
            plots: true,
            progress: false,
            ..Options::default()
        };
        // Names in the variant's own summary.json and page: the variant, not the base.
        scenario.source = format!("{} ({})", sweep.source, Sweep::variant_name(i));
        write_run(&scenario, &run, painter, &dir, &opts)?;
    }
    Ok(row.into())
}
