//! `wmr run --check GOLDEN_DIR`: a run drawn as the golden folder's `golden.toml` manifest
//! says (its sizes and renderer) and compared with exactly the images it lists; in a folder
//! without a manifest, every image of the folder against the run's file of the same relative
//! path. It sits above [`crate::run`] and [`crate::golden`] (which uses runs), so that neither
//! imports the other's caller; it knows nothing of the command line.

use crate::compare_files::CheckArgs;
use crate::run::{RunOptions, RunOutcome, load, run_scenario};
use crate::{Error, Verdict};
use wmr_output::compare::Coverage;

/// [`crate::run::run`], drawn as `opts.check`'s manifest says when the folder has one (the
/// manifest is kept in [`RunOutcome::golden`] for [`compare`]). A run that is to be checked
/// but cannot be drawn here is [`Error::Unavailable`] (exit 3, not "differ").
pub fn run(opts: &RunOptions) -> Result<RunOutcome, Error> {
    opts.validate()?;
    let Some(dir) = &opts.check else {
        return run_scenario(load(opts.scenario())?, opts);
    };
    // A golden folder with a manifest says how its images were drawn: this run draws the same.
    let manifest = crate::golden::manifest_in(dir)?;
    let outcome = match &manifest {
        Some(m) => {
            let mut s = load(opts.scenario())?;
            crate::golden::apply_manifest(&mut s, m);
            let opts = RunOptions {
                renderer: Some(crate::golden::manifest_renderer(m)),
                ..opts.clone()
            };
            run_scenario(s, &opts)
        }
        None => run_scenario(load(opts.scenario())?, opts),
    };
    let mut outcome = outcome.map_err(|e| match e {
        Error::Render(r) => Error::Unavailable(r.to_string()),
        other => other,
    })?;
    outcome.golden = manifest;
    Ok(outcome)
}

/// Compares a finished run with the golden folder of `opts.check` with the tolerances and
/// outputs of `compare` (printing each failing image's line, and with `quiet` nothing else);
/// [`Verdict::Pass`] when nothing is to be checked.
pub fn compare(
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
