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
    /// Identify the grey-box PWM model from an encoder record (CSV columns
    /// t,enc_left,enc_right,pwm_left,pwm_right), or write a synthetic record with --synthesize.
    Identify {
        /// The record to fit (not with --synthesize).
        #[arg(required_unless_present = "synthesize")]
        data: Option<PathBuf>,
        /// Write a synthetic record from p1,p2,p3,p4,p5,p6 (or a TOML file with [dynamics.model]) to --out.
        #[arg(long, value_name = "PARAMS", requires = "out")]
        synthesize: Option<String>,
        /// Output folder (identify; default out/identify-<name>) or CSV file (--synthesize).
        #[arg(long, short)]
        out: Option<PathBuf>,
        #[arg(long, default_value_t = 540.0)]
        ticks_per_rev: f64,
        /// Wheel radius r, m.
        #[arg(long, default_value_t = 0.05)]
        wheel_radius: f64,
        /// Distance between the wheels L, m.
        #[arg(long, default_value_t = 0.13)]
        wheel_distance: f64,
        /// Median filter window (0: off).
        #[arg(long, default_value_t = 3)]
        median: usize,
        /// Moving-average window (0: off).
        #[arg(long, default_value_t = 12)]
        average: usize,
        /// Samples of a synthetic record.
        #[arg(long, default_value_t = 750)]
        samples: usize,
        /// Sample time of a synthetic record, s.
        #[arg(long, default_value_t = 0.03)]
        sample_time: f64,
        /// Encoder noise of a synthetic record, ticks (standard deviation).
        #[arg(long, default_value_t = 1.0)]
        noise: f64,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
        /// Do not draw plots/identification.png.
        #[arg(long)]
        no_render: bool,
    },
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
        Command::Identify {
            data,
            synthesize,
            out,
            ticks_per_rev,
            wheel_radius,
            wheel_distance,
            median,
            average,
            samples,
            sample_time,
            noise,
            seed,
            json,
            no_render,
        } => {
            for (name, v) in [
                ("--ticks-per-rev", ticks_per_rev),
                ("--wheel-radius", wheel_radius),
                ("--wheel-distance", wheel_distance),
                ("--sample-time", sample_time),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(
                        wmr::Error::Usage(format!("{name} must be positive (got {v})")).into(),
                    );
                }
            }
            let processing = wmr::identify_cmd::Processing {
                ticks_per_rev,
                wheel_radius_m: wheel_radius,
                wheel_distance_m: wheel_distance,
                median,
                average,
            };
            if let Some(params) = synthesize {
                let out = out.expect("clap requires --out");
                let p = wmr::identify_cmd::parse_params(&params)?;
                if !(noise.is_finite() && noise >= 0.0) {
                    return Err(wmr::Error::Usage(format!(
                        "--noise must be a standard deviation >= 0 (got {noise})"
                    ))
                    .into());
                }
                wmr::identify_cmd::synthesize_file(
                    &p,
                    &out,
                    samples,
                    noise,
                    seed,
                    &processing,
                    sample_time,
                )?;
                println!(
                    "wrote {} ({samples} samples every {sample_time} s)",
                    out.display()
                );
                return Ok(true);
            }
            let data = data.expect("clap requires DATA without --synthesize");
            let stem = data
                .file_stem()
                .map_or("data".into(), |s| s.to_string_lossy().into_owned());
            let dir = out.unwrap_or_else(|| PathBuf::from("out").join(format!("identify-{stem}")));
            let (report, files) = wmr::identify_cmd::run(&data, &dir, &processing, !no_render)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                print!("{}", wmr::identify_cmd::describe(&report));
                for f in files {
                    println!("wrote {}", f.display());
                }
            }
        }
    }
    Ok(true)
}
