//! `wmr sweep SWEEP.toml`: run every variant of a sweep in one process on all cores, write
//! one row per variant to `sweep.csv`, plot each metric against each swept key, and, when the
//! sweep asks, each variant's own files under `variants/vNNNN/`; `--shard K/N` (or a
//! scheduler's array-job variables) runs one share, and `wmr sweep merge` joins the shares.
//! The whole sweep is one transaction, as a run is.

use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use super::Verdict;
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

use shard::{Shard, ShardSource};
use table::{SweepInfo, Table};

/// `wmr sweep SWEEP.toml [--out DIR] [--shard K/N]`, or `wmr sweep merge SHARD_DIR... --out DIR`.
#[derive(clap::Args, Debug, Clone)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// The sweep file: a base scenario and the keys that vary.
    #[arg(required = true)]
    pub sweep: Option<PathBuf>,
    /// Output folder (default: out/<sweep file name>).
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Run only the variants i with i mod N = K. Default: from SLURM_ARRAY_TASK_ID and
    /// SLURM_ARRAY_TASK_COUNT, or JOB_COMPLETION_INDEX with --shards N.
    #[arg(long, value_parser = shard::parse_shard, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// How many shards a Kubernetes Indexed Job's JOB_COMPLETION_INDEX counts up to.
    #[arg(long, value_name = "N")]
    pub shards: Option<usize>,
    /// Which renderer draws the plots and pictures (as `wmr run --renderer`).
    #[arg(long, value_enum)]
    pub renderer: Option<RendererChoice>,
    /// Print nothing on success.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(clap::Subcommand, Debug, Clone)]
pub enum SweepCommand {
    /// Join the folders of a sweep's shards into one, as the unsharded sweep would have
    /// written it: exit 2 when shards are missing, repeated or of another sweep.
    Merge(merge::MergeArgs),
}

/// What a sweep is asked to do.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    pub out: PathBuf,
    pub shard: Option<Shard>,
    pub renderer: RendererChoice,
}

/// What a sweep wrote.
pub struct SweepOutcome {
    pub out_dir: PathBuf,
    pub info: SweepInfo,
    pub seconds: f64,
    /// Why `auto` drew with the CPU renderer, when it did.
    pub renderer_fallback: Option<String>,
}

pub fn execute(args: &Args) -> Result<Verdict, Error> {
    if let Some(SweepCommand::Merge(m)) = &args.command {
        return merge::execute(m);
    }
    let path = args.sweep.as_ref().expect("clap requires the sweep file");
    super::interrupt::install();
    let sweep = Sweep::from_path(path)?;
    let resolved = shard::resolve(args.shard, args.shards, |k| std::env::var(k).ok())?;
    let out = args.out.clone().unwrap_or_else(|| {
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("sweep");
        Path::new("out").join(stem)
    });
    let shard = resolved.as_ref().map(|(s, _)| *s).filter(|s| s.count > 1);
    if !args.quiet
        && let Some((s, from)) = &resolved
        && *from != ShardSource::Flag
    {
        let var = match from {
            ShardSource::Slurm => "SLURM_ARRAY_TASK_ID",
            _ => "JOB_COMPLETION_INDEX",
        };
        eprintln!("shard {s} (from {var})");
    }
    let opts = SweepOptions {
        out,
        shard,
        renderer: args.renderer.unwrap_or(RendererChoice::Auto),
    };
    let outcome = run_sweep(&sweep, &opts)?;
    finish(&outcome, args.quiet)
}

/// Prints what the sweep did; a sweep with failed variants exits 1 once its files are written.
pub(super) fn finish(outcome: &SweepOutcome, quiet: bool) -> Result<Verdict, Error> {
    let info = &outcome.info;
    if !quiet {
        if let Some(why) = &outcome.renderer_fallback {
            eprintln!("{}", super::painter::fallback_note(why));
        }
        let share = match info.shard {
            Some(s) => format!(" (shard {s} of {} variants)", info.variants),
            None => String::new(),
        };
        wmr_base::say!(
            "sweep {}: {} variants{share} in {:.2} s, {} failed",
            info.sweep,
            info.rows,
            outcome.seconds,
            info.failed
        );
        wmr_base::say!("  {}", outcome.out_dir.join("sweep.csv").display());
        if !info.plots.is_empty() {
            wmr_base::say!(
                "  {} plots in {}",
                info.plots.len(),
                outcome.out_dir.join("plots").display()
            );
        }
    }
    if info.failed > 0 {
        return Err(Error::VariantsFailed {
            failed: info.failed,
            rows: info.rows,
            table: outcome.out_dir.join("sweep.csv"),
        });
    }
    Ok(Verdict::Pass)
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
pub fn run_sweep(sweep: &Sweep, opts: &SweepOptions) -> Result<SweepOutcome, Error> {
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
    Ok(SweepOutcome {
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
