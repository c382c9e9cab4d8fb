//! `wmr run --check GOLDEN_DIR`: a run drawn as the golden folder's `golden.toml` manifest
//! says (its sizes and renderer), to be compared with exactly the images it lists
//! ([`crate::golden::check_outcome`]); in a folder without a manifest, every image of the
//! folder against the run's file of the same relative path ([`crate::compare_files::compare`]
//! with [`Coverage::ExpectedOnly`](wmr_output::compare::Coverage)). It sits above [`crate::run`] and [`crate::golden`] (which uses runs), so that neither
//! imports the other's caller; it knows nothing of the command line.

use crate::Error;
use crate::run::{RunOptions, RunOutcome, load, run_scenario};

/// [`crate::run::run`], drawn as `opts.check`'s manifest says when the folder has one (the
/// manifest is kept in [`RunOutcome::golden`] for the comparison). A run that is to be checked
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
