//! `wmr`: command-line front end. Parses arguments, calls the library, maps errors to exit
//! codes (2 for bad input, 1 for run-time failures).
#![forbid(unsafe_code)]

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use wmr::app;
use wmr::kinematics::Integrator;

#[derive(Parser)]
#[command(
    name = "wmr",
    version,
    about = "Headless simulator for wheeled mobile robots"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Comparison tolerances and outputs, shared by `compare` and `run --check`.
#[derive(clap::Args, Clone)]
struct CompareArgs {
    /// YIQ colour-difference threshold per pixel, 0 to 1.
    #[arg(long, default_value_t = 0.1, value_parser = unit_interval)]
    threshold: f64,
    /// Count anti-aliased edge pixels as differences too.
    #[arg(long)]
    include_aa: bool,
    /// Pixels over the threshold that still pass.
    #[arg(long, default_value_t = 0)]
    max_diff_pixels: u64,
    /// Fraction of pixels over the threshold that still pass (the larger allowance wins).
    #[arg(long, default_value_t = 0.0, value_parser = unit_interval)]
    max_diff_ratio: f64,
    /// Largest mean FLIP error, 0 to 1.
    #[arg(long, default_value_t = 0.01, value_parser = unit_interval)]
    flip_mean: f64,
    /// A FLIP percentile limit, P:LIMIT (P in 0..1 or 0..100), e.g. 0.99:0.3; repeatable.
    #[arg(long, value_parser = percentile_limit)]
    flip_percentile: Vec<(f64, f64)>,
    /// Require identical pixels (ignores the other limits).
    #[arg(long)]
    exact: bool,
    /// Write a difference image and an expected | actual | difference strip per failing image.
    #[arg(long)]
    diff_dir: Option<PathBuf>,
    /// Print the report as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Write a markdown summary (for a CI job summary).
    #[arg(long)]
    report: Option<PathBuf>,
}

fn unit_interval(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} is not between 0 and 1"))
    }
}

fn percentile_limit(s: &str) -> Result<(f64, f64), String> {
    let (p, l) = s
        .split_once(':')
        .ok_or_else(|| format!("`{s}` is not P:LIMIT"))?;
    let mut p: f64 = p
        .trim()
        .parse()
        .map_err(|_| format!("percentile `{p}` is not a number"))?;
    if p > 1.0 {
        p /= 100.0;
    }
    if !(0.0..=1.0).contains(&p) {
        return Err(format!("percentile {p} is outside 0..1 (or 0..100)"));
    }
    Ok((p, unit_interval(l.trim())?))
}

impl CompareArgs {
    fn tolerances(&self) -> wmr::compare::Tolerances {
        wmr::compare::Tolerances {
            threshold: self.threshold,
            include_aa: self.include_aa,
            max_diff_pixels: self.max_diff_pixels,
            max_diff_ratio: self.max_diff_ratio,
            flip_mean: self.flip_mean,
            flip_percentiles: self.flip_percentile.clone(),
            exact: self.exact,
        }
    }

    /// Runs the comparison, prints the report, and says whether it passed.
    fn run(
        &self,
        expected: &std::path::Path,
        actual: &std::path::Path,
        coverage: wmr::compare::Coverage,
    ) -> anyhow::Result<bool> {
        let outs = app::CompareOutputs {
            diff_dir: self.diff_dir.clone(),
            report_md: self.report.clone(),
        };
        let report = app::compare(expected, actual, &self.tolerances(), coverage, &outs)?;
        if self.json {
            println!("{}", serde_json::to_string_pretty(&report)?);
        } else {
            print!("{}", wmr::compare::report::text(&report));
        }
        Ok(report.passed)
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum IntegratorArg {
    Euler,
    Rk4,
    Exact,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a scenario and write trajectory.csv and summary.json.
    Run {
        /// Scenario file or built-in name (default: lecture10-spiral).
        scenario: Option<String>,
        /// Output folder (default: out/<scenario name>).
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Override the scenario's integrator.
        #[arg(long, value_enum)]
        integrator: Option<IntegratorArg>,
        /// Print nothing on success (and no progress bar).
        #[arg(long, short)]
        quiet: bool,
        /// Numbers only: write trajectory.csv and summary.json, draw nothing.
        #[arg(long, conflicts_with = "plots_only")]
        no_render: bool,
        /// Draw the summary plots but no animation frames.
        #[arg(long)]
        plots_only: bool,
        /// Also write animation.gif (frame delay = stride * dt, real time).
        #[arg(long)]
        gif: bool,
        /// Print the GPU adapter used.
        #[arg(long, short)]
        verbose: bool,
        /// Compare what was drawn with the references in GOLDEN_DIR (same relative paths, e.g.
        /// frames/frame_0000.png, plots/path.png); exit 1 when any differs.
        #[arg(long, value_name = "GOLDEN_DIR")]
        check: Option<PathBuf>,
        #[command(flatten)]
        compare: CompareArgs,
    },
    /// Compare two PNG files, or two folders of them file by file: exit 0 when all match,
    /// 1 when any differs beyond tolerance, 2 when they cannot be compared.
    Compare {
        expected: PathBuf,
        actual: PathBuf,
        #[command(flatten)]
        compare: CompareArgs,
    },
    /// Print a robot's wheel table, A, W, rank of A and whether it is omnidirectional.
    Model {
        /// Scenario file or built-in name.
        scenario: String,
        /// Print {"A", "W", "rank", "omnidirectional", ...} as JSON.
        #[arg(long)]
        json: bool,
    },
    /// List the built-in scenarios.
    List,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli.command) {
        Ok(true) => ExitCode::SUCCESS,
        // A comparison found differences: not an error, but not a pass.
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e:#}");
            let code = e
                .downcast_ref::<wmr::Error>()
                .map_or(1, wmr::Error::exit_code);
            ExitCode::from(code as u8)
        }
    }
}

/// Runs a command; `Ok(false)` when a comparison failed.
fn dispatch(command: Command) -> anyhow::Result<bool> {
    match command {
        Command::Run {
            scenario,
            out,
            integrator,
            quiet,
            no_render,
            plots_only,
            gif,
            verbose,
            check,
            compare,
        } => {
            let opts = app::RunOptions {
                scenario,
                out,
                integrator: integrator.map(|i| match i {
                    IntegratorArg::Euler => Integrator::Euler,
                    IntegratorArg::Rk4 => Integrator::Rk4,
                    IntegratorArg::Exact => Integrator::Exact,
                }),
                frames: !no_render && !plots_only,
                plots: !no_render,
                gif,
                progress: !quiet,
            };
            let outcome = app::run(&opts)?;
            if verbose && let Some(r) = &outcome.render {
                eprintln!("adapter: {}", r.adapter);
            }
            if !quiet {
                print!("{}", app::describe_run(&outcome));
            }
            if let Some(golden) = check {
                return compare.run(
                    &golden,
                    &outcome.out_dir,
                    wmr::compare::Coverage::ExpectedOnly,
                );
            }
        }
        Command::Model { scenario, json } => {
            let sc = app::load(Some(&scenario))?;
            if json {
                println!("{}", serde_json::to_string_pretty(&app::model_json(&sc))?);
            } else {
                print!("{}", app::model_text(&sc));
            }
        }
        Command::List => print!("{}", app::list_text()),
        Command::Compare {
            expected,
            actual,
            compare,
        } => {
            return compare.run(&expected, &actual, wmr::compare::Coverage::Same);
        }
    }
    Ok(true)
}
