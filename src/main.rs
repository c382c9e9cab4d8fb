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
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            let code = e
                .downcast_ref::<wmr::Error>()
                .map_or(1, wmr::Error::exit_code);
            ExitCode::from(code as u8)
        }
    }
}

fn dispatch(command: Command) -> anyhow::Result<()> {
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
    }
    Ok(())
}
