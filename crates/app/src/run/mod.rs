//! `wmr run`'s pipeline, for the CLI, the tests and the Python package alike: load and check
//! a scenario ([`load`]), simulate it ([`simulate`]), draw its frames and summary plots and
//! write `trajectory.csv`, `summary.json` and `index.html` into a folder as one transaction
//! ([`write`]), or draw frame by frame into memory ([`Frames`]) and summarise ([`summary`]);
//! runs drawn together are [`together`]; a run checked against golden images is
//! [`crate::run_check`] (above this module: it needs the golden manifests, which need runs).
//! [`run`] is the whole of `wmr run` for one scenario. What is asked is a [`RunOptions`], whose
//! [`RunOptions::validate`] holds every rule of the command. Nothing here parses flags or
//! prints: the report's lines are returned as text ([`describe_run`]).

use std::path::{Path, PathBuf};

use super::painter::Painter;
use crate::Error;
use wmr_model::kinematics::Run;
use wmr_model::scenario::{Scenario, builtin};
use wmr_output::compare::manifest::Manifest;
use wmr_output::output::summary::{self, RenderReport, Summary};
use wmr_output::output::transaction::Transaction;

mod animation;
mod memory;
pub mod monte_carlo;
mod options;
mod page;
mod plots;
mod report;
pub mod together;
pub(crate) mod write;

pub use animation::gif_timing;
pub use memory::Frames;
pub use options::RunOptions;
pub use plots::VectorFormats;
pub use report::{SLIP_WARNING_M_S, describe_run, describe_simulation, gif_note, slip_warnings};
pub use together::{TogetherOutcome, run_together};
use write::write_run;

/// What a run produced and where.
pub struct RunOutcome {
    /// The scenario as it ran (with the options' integrator, a manifest's settings).
    pub scenario: Scenario,
    pub run: Run,
    pub out_dir: PathBuf,
    /// Every file written, under `out_dir`, in the order the report lists them.
    pub files: Vec<PathBuf>,
    pub render: Option<RenderReport>,
    /// The renderer that drew the pictures, in words (none when nothing was drawn).
    pub renderer: Option<String>,
    /// Why `auto` drew with the CPU renderer, when it did.
    pub renderer_fallback: Option<String>,
    /// The Monte Carlo samples' statistics, for a scenario with `[noise]`.
    pub monte_carlo: Option<monte_carlo::MonteCarloOutcome>,
    /// The manifest of the `check` folder whose settings the run was drawn with, if it has one
    /// ([`crate::golden::check_outcome`] compares exactly the images it lists).
    pub golden: Option<Manifest>,
}

impl RunOutcome {
    /// The numbers of `summary.json`'s summary.
    pub fn summary(&self) -> Summary {
        summary(&self.scenario, &self.run)
    }
}

/// A scenario by file path or built-in name (`None`: the default one).
pub fn load(arg: Option<&str>) -> Result<Scenario, Error> {
    Ok(Scenario::from_path_or_builtin(
        arg.unwrap_or(builtin::DEFAULT),
    )?)
}

/// `wmr run` for one scenario: checks the options, loads the scenario, simulates, draws and
/// writes (see [`run_scenario`]). The options' `check` folder is not read here: a run to be
/// checked is [`crate::run_check::run`], which draws as the folder's manifest says.
pub fn run(opts: &RunOptions) -> Result<RunOutcome, Error> {
    opts.validate()?;
    run_scenario(load(opts.scenario())?, opts)
}

/// [`run`] for a scenario already loaded (and perhaps adjusted, as the golden tests do; the
/// options' `scenarios` are not read): simulates it, opens the renderer the options or the
/// scenario choose, draws and writes with [`write`]. Nothing is written unless the scenario is
/// valid, the simulation succeeded and (when drawing) the renderer opened.
pub fn run_scenario(mut scenario: Scenario, opts: &RunOptions) -> Result<RunOutcome, Error> {
    opts.validate()?;
    let run = simulate(&mut scenario, opts)?;
    let opened = match opts.frames || opts.plots {
        true => Some(Painter::open(
            opts.renderer.unwrap_or(scenario.render.renderer),
        )?),
        false => None,
    };
    let painter = opened.as_ref().map(|o| &o.painter);
    let mut outcome = write(scenario, run, opts, painter)?;
    outcome.renderer_fallback = opened.and_then(|o| o.fallback);
    Ok(outcome)
}

/// [`run_scenario`] drawing with an open `painter` (shared by many runs, as `wmr check` does),
/// or drawing nothing when it is `None`.
pub fn run_scenario_on(
    mut scenario: Scenario,
    opts: &RunOptions,
    painter: Option<&Painter>,
) -> Result<RunOutcome, Error> {
    let run = simulate(&mut scenario, opts)?;
    write(scenario, run, opts, painter)
}

/// Simulates `scenario` as `opts` ask: applies their integrator (to `scenario`, so that it
/// says how it ran), refuses before running a run whose frames would be too many or too large
/// for the files asked for, and runs it. Writes nothing.
pub fn simulate(scenario: &mut Scenario, opts: &RunOptions) -> Result<Run, Error> {
    if let Some(i) = opts.integrator() {
        scenario.simulation.integrator = i;
    }
    if opts.frames {
        check_frame_count(scenario)?;
        animation::check_output_size(scenario, opts)?;
    }
    Ok(scenario.simulation.run()?)
}

/// Writes a run [`simulate`] made into its output folder (`opts.out`, default
/// `out/<scenario name>`) as a transaction, drawing with `painter` (nothing when `None`): the
/// files go into a staging folder that replaces the output folder only once the run is
/// complete (see [`wmr_output::output::transaction`]).
pub fn write(
    scenario: Scenario,
    run: Run,
    opts: &RunOptions,
    painter: Option<&Painter>,
) -> Result<RunOutcome, Error> {
    let painter = painter.filter(|_| opts.frames || opts.plots);
    let target = opts
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&scenario.simulation.name));
    super::interrupt::check()?;
    let tx = Transaction::folder(&target)?;
    let staging = tx.path().to_path_buf();
    let (render, mut files, monte_carlo) = write_run(&scenario, &run, painter, &staging, opts)?;
    super::interrupt::check()?;
    tx.commit()?;
    // Name the files where they are now.
    for f in &mut files {
        if let Ok(rel) = f.strip_prefix(&staging) {
            *f = target.join(rel);
        }
    }
    Ok(RunOutcome {
        scenario,
        run,
        out_dir: target,
        files,
        render,
        renderer: painter.map(Painter::description),
        renderer_fallback: None,
        monte_carlo,
        golden: None,
    })
}

/// The numbers of a run's `summary.json` (final pose, errors, wheel speeds, energy, ...).
pub fn summary(scenario: &Scenario, run: &Run) -> Summary {
    summary::build(&scenario.simulation, &scenario.source, run)
}

/// Most frames one run may draw: 100,000 frames of 800 x 800 are about 4 GB of PNG.
pub const MAX_FRAMES: usize = 100_000;

/// Refuses, before anything runs, a run whose frames would fill a disk (a typo in `dt` with
/// the default stride of 1, say); `--plots-only` and `--no-render` are not limited.
pub(crate) fn check_frame_count(scenario: &Scenario) -> Result<(), Error> {
    let rows = scenario.simulation.total_steps() + 1;
    let stride = scenario.render.stride.max(1);
    let frames = rows.div_ceil(stride);
    if frames > MAX_FRAMES {
        return Err(Error::Usage(format!(
            "{}: key `render.stride`: {} steps at stride {stride} make {frames} frames, over the limit of {MAX_FRAMES}; use stride = {} or more, or --plots-only",
            scenario.source,
            rows - 1,
            rows.div_ceil(MAX_FRAMES)
        )));
    }
    Ok(())
}
