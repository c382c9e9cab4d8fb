//! `wmr model`'s flags and what it prints: the library's report of a scenario's robot, as
//! text or JSON.

use wmr_app::{Error, Verdict};

/// `wmr model SCENARIO [--json]`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Scenario file or built-in name.
    pub scenario: String,
    /// Print {"A", "W", "rank", "omnidirectional", ...} as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn execute(args: &Args) -> Result<Verdict, Error> {
    let sc = wmr_app::run::load(Some(&args.scenario))?;
    if args.json {
        wmr_app::outln!("{}", wmr_app::model::model_json_text(&sc)?);
    } else {
        wmr_app::out!(
            "{}",
            wmr_app::shown::lines(&wmr_app::model::model_text(&sc))
        );
    }
    Ok(Verdict::Pass)
}
