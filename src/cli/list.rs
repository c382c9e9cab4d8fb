//! `wmr list`: no flags; prints the library's list of built-in scenarios.

use wmr_app::{Error, Verdict};

/// `wmr list` takes no arguments.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct Args {}

pub fn execute(_args: &Args) -> Result<Verdict, Error> {
    wmr_app::out!("{}", wmr_app::list::list_text());
    Ok(Verdict::Pass)
}
