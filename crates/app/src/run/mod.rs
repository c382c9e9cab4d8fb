//! `wmr run`: load and check a scenario, simulate it, draw its frames and summary plots, and
//! write `trajectory.csv` and `summary.json`; with `--check`, compare what was drawn with
//! golden images.

use std::path::{Path, PathBuf};

use super::Verdict;
use super::painter::Painter;
use crate::Error;
use crate::compare_files::CheckArgs;
use wmr_model::kinematics::{Integrator, Run};
use wmr_model::scenario::{RendererChoice, Scenario, builtin};
use wmr_output::compare::Coverage;
use wmr_output::output::summary::RenderReport;
use wmr_output::output::transaction::Transaction;

mod animation;
pub mod monte_carlo;
mod page;
mod plots;
mod report;
pub mod together;
pub(crate) mod write;

pub use animation::gif_timing;
pub use plots::VectorFormats;
pub use report::{SLIP_WARNING_M_S, describe_run, describe_simulation, gif_note, slip_warnings};
use write::write_run;

/// `wmr run [SCENARIO] [--out DIR] ...`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Scenario files or built-in names (default: lecture10-spiral); more than one needs
    /// --together.
    pub scenario: Vec<String>,
    /// Output folder (default: out/<scenario name>).
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Override the scenario's integrator; a comma list (euler,rk4,exact) makes one run per
    /// integrator, drawn together.
    #[arg(
        long,
        value_name = "euler|rk4|exact[,...]",
        value_parser = IntegratorListParser,
        default_value = "",
        hide_default_value = true
    )]
    pub integrator: IntegratorList,
    /// Draw every run (each scenario, and each integrator of a list) in the same frames and
    /// plots (default --out: out/<first scenario's name>-together).
    #[arg(long, conflicts_with = "check")]
    pub together: bool,
    /// Print nothing on success (and no progress bar).
    #[arg(long, short)]
    pub quiet: bool,
    /// Numbers only: write trajectory.csv and summary.json, draw nothing.
    #[arg(long, conflicts_with = "plots_only")]
    pub no_render: bool,
    /// Draw the summary plots but no animation frames.
    #[arg(long)]
    pub plots_only: bool,
    /// Also write animation.gif (real time: a frame lasts stride * dt, or 1 / [render] fps,
    /// divided by [render] speed).
    #[arg(long, conflicts_with_all = ["no_render", "plots_only"])]
    pub gif: bool,
    /// Also write each summary plot as plots/NAME.svg (text as text, DejaVu Sans).
    #[arg(long, conflicts_with = "no_render")]
    pub svg: bool,
    /// Also write each summary plot as plots/NAME.pdf (one page, 1 px = 0.75 pt, font embedded).
    #[arg(long, conflicts_with = "no_render")]
    pub pdf: bool,
    /// Also write animation.mp4 (H.264, every frame, timed as the GIF but exactly).
    #[arg(long, conflicts_with_all = ["no_render", "plots_only"])]
    pub video: bool,
    /// Print the renderer (and GPU adapter) used.
    #[arg(long, short)]
    pub verbose: bool,
    /// Which renderer draws: a hardware GPU when there is one and the embedded CPU renderer
    /// otherwise (auto), a GPU adapter including software drivers such as lavapipe (gpu), or
    /// the CPU renderer, the same bytes on every machine (cpu). Overrides `[render] renderer`.
    #[arg(long, value_enum)]
    pub renderer: Option<RendererChoice>,
    /// Compare what was drawn with the references in GOLDEN_DIR (same relative paths, e.g.
    /// frames/frame_0000.png, plots/path.png); exit 1 when any differs.
    #[arg(long, value_name = "GOLDEN_DIR")]
    pub check: Option<PathBuf>,
    #[command(flatten)]
    pub compare: CheckArgs,
}

/// The integrators, as `--integrator` names them.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum IntegratorArg {
    Euler,
    Rk4,
    Exact,
}

/// `--integrator`'s comma list (empty: the scenario's own integrator).
#[derive(Clone, Debug, Default)]
pub struct IntegratorList(pub Vec<IntegratorArg>);

impl std::ops::Deref for IntegratorList {
    type Target = [IntegratorArg];
    fn deref(&self) -> &[IntegratorArg] {
        &self.0
    }
}

/// Parses `--integrator LIST`, naming an empty or unknown item by its place in the list.
pub fn parse_integrators(list: &str) -> Result<IntegratorList, String> {
    let give = "give euler, rk4 or exact, or a comma list of them";
    if list.is_empty() {
        return Err(format!("--integrator is empty; {give}"));
    }
    let shown = wmr_base::shown::text(list);
    list.split(',')
        .enumerate()
        .map(|(k, item)| match item.trim() {
            "euler" => Ok(IntegratorArg::Euler),
            "rk4" => Ok(IntegratorArg::Rk4),
            "exact" => Ok(IntegratorArg::Exact),
            "" => Err(format!(
                "--integrator: item {} of `{shown}` is empty; {give}",
                k + 1
            )),
            other => Err(format!(
                "--integrator: item {} of `{shown}` is `{}`, not an integrator; {give}",
                k + 1,
                wmr_base::shown::text(other)
            )),
        })
        .collect::<Result<Vec<_>, _>>()
        .map(IntegratorList)
}

/// Clap's parser for `--integrator`: the hidden default (no list) is the scenario's own.
#[derive(Clone)]
struct IntegratorListParser;

impl clap::builder::TypedValueParser for IntegratorListParser {
    type Value = IntegratorList;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<IntegratorList, clap::Error> {
        self.parse_ref_(cmd, arg, value, clap::parser::ValueSource::CommandLine)
    }

    fn parse_ref_(
        &self,
        cmd: &clap::Command,
        _arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
        source: clap::parser::ValueSource,
    ) -> Result<IntegratorList, clap::Error> {
        if source == clap::parser::ValueSource::DefaultValue && value.is_empty() {
            return Ok(IntegratorList::default());
        }
        let text = value.to_string_lossy();
        parse_integrators(&text).map_err(|m| {
            clap::Error::raw(clap::error::ErrorKind::InvalidValue, format!("{m}\n")).with_cmd(cmd)
        })
    }
}

impl From<IntegratorArg> for Integrator {
    fn from(i: IntegratorArg) -> Self {
        match i {
            IntegratorArg::Euler => Integrator::Euler,
            IntegratorArg::Rk4 => Integrator::Rk4,
            IntegratorArg::Exact => Integrator::Exact,
        }
    }
}

pub fn execute(args: &Args) -> Result<Verdict, Error> {
    if args.scenario.len() > 1 && !args.together {
        return Err(Error::Usage(format!(
            "{} scenarios given: add --together to draw them in one picture, or run them one by one",
            args.scenario.len()
        )));
    }
    if args.together || args.integrator.len() > 1 {
        return execute_together(args);
    }
    if let Some(golden) = &args.check
        && !golden.is_dir()
    {
        return Err(Error::Usage(format!(
            "--check {}: no such folder of golden images",
            golden.display()
        )));
    }
    if args.check.is_some() && args.no_render {
        return Err(Error::Usage(
            "--check compares what was drawn, and --no-render draws nothing".into(),
        ));
    }
    super::interrupt::install();
    // A golden folder with a manifest says how its images were drawn: this run draws the same.
    let manifest = match &args.check {
        Some(dir) => super::golden::manifest_in(dir)?,
        None => None,
    };
    let opts = Options::from_args(args);
    let outcome = match &manifest {
        Some(m) => {
            let mut s = load(opts.scenario.as_deref())?;
            super::golden::apply_manifest(&mut s, m);
            let opts = Options {
                renderer: Some(super::golden::manifest_renderer(m)),
                ..opts.clone()
            };
            run_scenario(s, &opts)
        }
        None => run(&opts),
    }
    // A check whose images cannot be drawn here could not be made: exit 3, not "differ".
    .map_err(|e| match e {
        Error::Render(r) if args.check.is_some() => Error::Unavailable(r.to_string()),
        other => other,
    })?;
    if !args.quiet
        && let Some(why) = &outcome.renderer_fallback
    {
        eprintln!("{}", super::painter::fallback_note(why));
    }
    if !args.quiet
        && let Some(note) = gif_note(&outcome)
    {
        eprintln!("{}", wmr_base::shown::lines(&note));
    }
    if args.verbose
        && let Some(r) = &outcome.renderer
    {
        eprintln!("renderer: {r}");
    }
    if !args.quiet
        && let Some(note) = outcome.monte_carlo.as_ref().and_then(|m| m.note.as_ref())
    {
        eprintln!("{}", wmr_base::shown::lines(note));
    }
    if !args.quiet {
        for w in slip_warnings(&outcome.run) {
            eprintln!("{}", wmr_base::shown::lines(&w.to_string()));
        }
        print!("{}", wmr_base::shown::lines(&describe_run(&outcome)));
    }
    match (&args.check, &manifest) {
        (Some(golden), Some(m)) => {
            // The difference images as a transaction of their own, as `wmr check` writes them.
            let outputs =
                super::outputs::ReportOutputs::begin(args.compare.diff_dir.as_deref(), None, None)?;
            let verdict =
                super::golden::check_run(golden, m, &outcome, outputs.diff_path(), args.quiet)?;
            outputs.commit()?;
            Ok(verdict)
        }
        (Some(golden), None) => {
            args.compare
                .run(golden, &outcome.out_dir, Coverage::ExpectedOnly, args.quiet)
        }
        (None, _) => Ok(Verdict::Pass),
    }
}

/// `wmr run A B ... --together` (or an integrator list): every run in one picture.
fn execute_together(args: &Args) -> Result<Verdict, Error> {
    super::interrupt::install();
    // Every run of the picture comes from the scenario list and the integrator list.
    let opts = Options {
        scenario: None,
        integrator: None,
        ..Options::from_args(args)
    };
    let integrators: Vec<Integrator> = args.integrator.iter().map(|&i| i.into()).collect();
    let outcome = together::run_together(&args.scenario, &integrators, &opts)?;
    if !args.quiet
        && let Some(why) = &outcome.renderer_fallback
    {
        eprintln!("{}", super::painter::fallback_note(why));
    }
    if args.verbose
        && let Some(r) = &outcome.renderer
    {
        eprintln!("renderer: {r}");
    }
    if !args.quiet {
        print!(
            "{}",
            wmr_base::shown::lines(&together::describe_together(&outcome))
        );
    }
    Ok(Verdict::Pass)
}

/// What `wmr run` was asked to do.
#[derive(Clone, Debug)]
pub struct Options {
    /// File path or built-in name; `None` runs the default scenario.
    pub scenario: Option<String>,
    /// Output folder; `None` means `out/<scenario name>`.
    pub out: Option<PathBuf>,
    /// Overrides the scenario's integrator.
    pub integrator: Option<Integrator>,
    /// Draw the animation frames (off for `--no-render` and `--plots-only`).
    pub frames: bool,
    /// Draw the summary plots (off for `--no-render`).
    pub plots: bool,
    /// Also write `animation.gif`.
    pub gif: bool,
    /// Also write the summary plots as SVG and/or PDF.
    pub vector: VectorFormats,
    /// Also write `animation.mp4`.
    pub video: bool,
    /// Show a progress bar on stderr (only when it is a terminal).
    pub progress: bool,
    /// Overrides the scenario's `[render] renderer`.
    pub renderer: Option<RendererChoice>,
    /// Write only these frames (by index; all when `None`), as a golden set needs.
    pub only_frames: Option<Vec<usize>>,
}

impl Options {
    /// What the command line asks for (a single run: the first scenario and integrator).
    pub fn from_args(args: &Args) -> Self {
        Self {
            scenario: args.scenario.first().cloned(),
            out: args.out.clone(),
            integrator: args.integrator.first().copied().map(Integrator::from),
            frames: !args.no_render && !args.plots_only,
            plots: !args.no_render,
            gif: args.gif,
            vector: VectorFormats {
                svg: args.svg,
                pdf: args.pdf,
            },
            video: args.video,
            progress: !args.quiet,
            renderer: args.renderer,
            only_frames: None,
        }
    }
}

impl Default for Options {
    fn default() -> Self {
        Self {
            scenario: None,
            out: None,
            integrator: None,
            frames: true,
            plots: true,
            gif: false,
            vector: VectorFormats::default(),
            video: false,
            progress: false,
            renderer: None,
            only_frames: None,
        }
    }
}

/// What `wmr run` produced.
pub struct RunOutcome {
    pub scenario: Scenario,
    pub run: Run,
    pub out_dir: PathBuf,
    pub files: Vec<PathBuf>,
    pub render: Option<RenderReport>,
    /// The renderer that drew the pictures, in words (none when nothing was drawn).
    pub renderer: Option<String>,
    /// Why `auto` drew with the CPU renderer, when it did.
    pub renderer_fallback: Option<String>,
    /// The Monte Carlo samples' statistics, for a scenario with `[noise]`.
    pub monte_carlo: Option<monte_carlo::MonteCarloOutcome>,
}

/// A scenario by file path or built-in name (`None`: the default one).
pub fn load(arg: Option<&str>) -> Result<Scenario, Error> {
    Ok(Scenario::from_path_or_builtin(
        arg.unwrap_or(builtin::DEFAULT),
    )?)
}

/// Loads, checks and simulates a scenario, renders its frames, then writes `trajectory.csv`
/// and `summary.json`. Nothing is written unless the scenario is valid, the simulation
/// succeeded and (when rendering) a GPU adapter was found.
pub fn run(opts: &Options) -> Result<RunOutcome, Error> {
    run_scenario(load(opts.scenario.as_deref())?, opts)
}

/// [`run`] for a scenario already loaded (and perhaps adjusted, as the golden tests do). The
/// run is a transaction: everything is written into a staging folder that replaces the output
/// folder only when the run is complete (see [`wmr_output::output::transaction`]).
pub fn run_scenario(mut scenario: Scenario, opts: &Options) -> Result<RunOutcome, Error> {
    if let Some(i) = opts.integrator {
        scenario.simulation.integrator = i;
    }
    if opts.frames {
        check_frame_count(&scenario)?;
        animation::check_output_size(&scenario, opts)?;
    }
    let run = scenario.simulation.run()?;
    let (painter, renderer_fallback) = if opts.frames || opts.plots {
        let choice = opts.renderer.unwrap_or(scenario.render.renderer);
        let opened = Painter::open(choice)?;
        (Some(opened.painter), opened.fallback)
    } else {
        (None, None)
    };
    let mut outcome = write_run_outcome(scenario, run, opts, painter.as_ref())?;
    outcome.renderer_fallback = renderer_fallback;
    Ok(outcome)
}

/// [`run_scenario`] drawing with an open `painter` (shared by many runs, as `wmr check` does),
/// or drawing nothing when it is `None`.
pub fn run_scenario_on(
    mut scenario: Scenario,
    opts: &Options,
    painter: Option<&Painter>,
) -> Result<RunOutcome, Error> {
    let run = simulate(&mut scenario, opts)?;
    write_run_outcome(scenario, run, opts, painter)
}

/// The simulation part of [`run_scenario_on`]: applies `opts`' integrator, refuses a run with
/// too many frames, and simulates.
pub fn simulate(scenario: &mut Scenario, opts: &Options) -> Result<Run, Error> {
    if let Some(i) = opts.integrator {
        scenario.simulation.integrator = i;
    }
    if opts.frames {
        check_frame_count(scenario)?;
        animation::check_output_size(scenario, opts)?;
    }
    Ok(scenario.simulation.run()?)
}

/// Writes a run [`simulate`] made as a transaction into its output folder, drawing with
/// `painter` (nothing when `None`).
pub fn write_run_outcome(
    scenario: Scenario,
    run: Run,
    opts: &Options,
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
    })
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
