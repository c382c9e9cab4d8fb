//! `wmr`: command-line front end. Parses arguments, calls the library, maps errors to exit
//! codes (2 for bad input, 1 for run-time failures and for comparisons that found differences,
//! 3 for a check that could not be made) and prints them with their causes.
#![forbid(unsafe_code)]

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

#[derive(Parser)]
#[command(
    name = "wmr",
    version,
    about = "Headless simulator for wheeled mobile robots"
)]
struct Cli {
    #[command(subcommand)]
    command: WmrCommand,
}

/// The subcommands (named apart from `kinematics::Command`, what a robot is told each step).
#[derive(Subcommand)]
enum WmrCommand {
    /// Simulate a scenario and write trajectory.csv and summary.json.
    Run(cli::run::Args),
    /// Compare two PNG files, or two folders of them file by file: exit 0 when all match,
    /// 1 when any differs beyond tolerance, 2 when they cannot be compared.
    Compare(cli::compare::Args),
    /// Write golden sets: per scenario the chosen frames, the summary plots and a golden.toml
    /// manifest of the settings, renderer, tolerances and pixel hashes.
    Golden(cli::golden::Args),
    /// Draw every golden set under a folder again and compare: exit 0 when all match, 1 when
    /// any image differs, 2 for bad usage or an invalid scenario or manifest, 3 when the check
    /// cannot be made (no renderer of the goldens' kind, unreadable images).
    Check(cli::check::Args),
    /// Print a robot's wheel table, A, W, rank of A and whether it is omnidirectional.
    Model(cli::model::Args),
    /// Run every variant of a sweep file (a base scenario and the keys that vary) on all
    /// cores: sweep.csv, plots of each metric against each key; `--shard K/N` runs a share and
    /// `wmr sweep merge` joins the shares.
    Sweep(cli::sweep::Args),
    /// List the built-in scenarios.
    List(cli::list::Args),
    /// Identify the grey-box PWM model from an encoder record (CSV columns
    /// t,enc_left,enc_right,pwm_left,pwm_right), or write a synthetic record with --synthesize.
    Identify(cli::identify::Args),
}

fn main() -> ExitCode {
    let result = match Cli::parse().command {
        WmrCommand::Run(a) => cli::run::execute(&a),
        WmrCommand::Compare(a) => cli::compare::execute(&a),
        WmrCommand::Golden(a) => cli::golden::execute(&a),
        WmrCommand::Check(a) => cli::check::execute(&a),
        WmrCommand::Model(a) => cli::model::execute(&a),
        WmrCommand::Sweep(a) => cli::sweep::execute(&a),
        WmrCommand::List(a) => cli::list::execute(&a),
        WmrCommand::Identify(a) => cli::identify::execute(&a),
    };
    match result {
        Ok(verdict) => ExitCode::from(verdict.exit_code()),
        Err(e) => {
            let code = e.exit_code();
            let msg = format!("error: {:#}", anyhow::Error::from(e));
            eprintln!("{}", wmr_app::shown::lines(&msg));
            ExitCode::from(code as u8)
        }
    }
}
