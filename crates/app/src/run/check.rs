//! `wmr run --check GOLDEN_DIR`'s comparison, after the run: the images a golden manifest
//! lists (the run was drawn with its settings, see [`super::run`]), or, in a folder without
//! one, every image of the folder against the run's file of the same relative path. It draws
//! nothing and knows nothing of the command line.

use super::{RunOptions, RunOutcome};
use crate::compare_files::CheckArgs;
use crate::{Error, Verdict};
use wmr_output::compare::Coverage;

/// Compares a finished run with the golden folder of `opts.check` with the tolerances and
/// outputs of `compare` (printing each failing image's line, and with `quiet` nothing else);
/// [`Verdict::Pass`] when nothing is to be checked.
pub fn check_outcome(
    opts: &RunOptions,
    outcome: &RunOutcome,
    compare: &CheckArgs,
    quiet: bool,
) -> Result<Verdict, Error> {
    let Some(golden) = &opts.check else {
        return Ok(Verdict::Pass);
    };
    match &outcome.golden {
        Some(m) => {
            // The difference images as a transaction of their own, as `wmr check` writes them.
            let outputs =
                crate::outputs::ReportOutputs::begin(compare.diff_dir.as_deref(), None, None)?;
            let verdict = crate::golden::check_run(golden, m, outcome, outputs.diff_path(), quiet)?;
            outputs.commit()?;
            Ok(verdict)
        }
        None => compare.run(golden, &outcome.out_dir, Coverage::ExpectedOnly, quiet),
    }
}
