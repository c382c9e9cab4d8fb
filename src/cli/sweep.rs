//! `wmr sweep SWEEP.toml [--out DIR] [--shard K/N]` and `wmr sweep merge SHARD_DIR... --out
//! DIR`: their flags, turned into [`wmr_app::sweep::SweepOptions`] and
//! [`wmr_app::sweep::MergeOptions`], and what they print (the shard a scheduler gave, the
//! summary of what was written). The scheduler's variables are read here, from the process
//! environment.

use std::path::PathBuf;

use super::values::RendererArg;
use wmr_app::scenario::RendererChoice;
use wmr_app::sweep::{self, MergeOptions, Shard, SweepOptions, SweepReport};
use wmr_app::{Error, Verdict};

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
    #[arg(long, value_parser = parse_shard, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// How many shards a Kubernetes Indexed Job's JOB_COMPLETION_INDEX counts up to.
    #[arg(long, value_name = "N")]
    pub shards: Option<usize>,
    /// Which renderer draws the plots and pictures (as `wmr run --renderer`).
    #[arg(long, value_enum)]
    pub renderer: Option<RendererArg>,
    /// Print nothing on success.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(clap::Subcommand, Debug, Clone)]
pub enum SweepCommand {
    /// Join the folders of a sweep's shards into one, as the unsharded sweep would have
    /// written it: exit 2 when shards are missing, repeated or of another sweep.
    Merge(MergeArgs),
}

/// `wmr sweep merge SHARD_DIR... --out DIR`.
#[derive(clap::Args, Debug, Clone)]
pub struct MergeArgs {
    /// The shards' output folders, in any order.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// The merged sweep's folder.
    #[arg(long, short)]
    pub out: PathBuf,
    /// Which renderer draws the sweep plots.
    #[arg(long, value_enum)]
    pub renderer: Option<RendererArg>,
    /// Print nothing on success.
    #[arg(long, short)]
    pub quiet: bool,
}

impl MergeArgs {
    pub fn options(&self) -> MergeOptions {
        MergeOptions {
            shards: self.shards.clone(),
            out: self.out.clone(),
            renderer: self.renderer.map_or(RendererChoice::Auto, Into::into),
        }
    }
}

/// Clap value parser for `--shard K/N`.
fn parse_shard(s: &str) -> Result<Shard, String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("`{s}` is not K/N (shard K of N, from 0), as in 0/4"))?;
    let num = |t: &str| {
        t.trim()
            .parse::<usize>()
            .map_err(|_| format!("`{s}`: `{t}` is not a whole number"))
    };
    Shard::new(num(k)?, num(n)?).map_err(|e| e.to_string())
}

pub fn execute(args: &Args) -> Result<Verdict, Error> {
    if let Some(SweepCommand::Merge(m)) = &args.command {
        let report = sweep::merge(&m.options())?;
        return finish(&report, m.quiet);
    }
    let path = args.sweep.as_ref().expect("clap requires the sweep file");
    wmr_app::interrupt::install();
    let loaded = sweep::load(path)?;
    let resolved = sweep::resolve_shard(args.shard, args.shards, |k| std::env::var(k).ok())?;
    let shard = resolved.as_ref().map(|(s, _)| *s).filter(|s| s.count > 1);
    if !args.quiet
        && let Some((s, from)) = &resolved
        && let Some(var) = from.variable()
    {
        eprintln!("shard {s} (from {var})");
    }
    let opts = SweepOptions {
        out: args.out.clone().unwrap_or_else(|| sweep::default_out(path)),
        shard,
        renderer: args.renderer.map_or(RendererChoice::Auto, Into::into),
    };
    let report = sweep::run(&loaded, &opts)?;
    finish(&report, args.quiet)
}

/// Prints what the sweep did; a sweep with failed variants exits 1 once its files are written.
fn finish(report: &SweepReport, quiet: bool) -> Result<Verdict, Error> {
    let info = &report.info;
    if !quiet {
        if let Some(why) = &report.renderer_fallback {
            eprintln!("{}", wmr_app::painter::fallback_note(why));
        }
        let share = match info.shard {
            Some(s) => format!(" (shard {s} of {} variants)", info.variants),
            None => String::new(),
        };
        wmr_app::say!(
            "sweep {}: {} variants{share} in {:.2} s, {} failed",
            info.sweep,
            info.rows,
            report.seconds,
            info.failed
        );
        wmr_app::say!("  {}", report.out_dir.join("sweep.csv").display());
        if !info.plots.is_empty() {
            wmr_app::say!(
                "  {} plots in {}",
                info.plots.len(),
                report.out_dir.join("plots").display()
            );
        }
    }
    report.failures()?;
    Ok(Verdict::Pass)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shard_flag_parses_and_is_checked() {
        assert_eq!(parse_shard("2/4"), Ok(Shard { index: 2, count: 4 }));
        for bad in ["4/4", "1", "a/2", "0/0", "-1/3"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }
}
