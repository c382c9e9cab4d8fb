//! `wmr run`'s flags, their field-by-field mapping onto [`RunOptions`] (whose `validate`
//! holds the command's rules), and what the command prints. Nothing here simulates, draws or
//! writes.

use std::path::PathBuf;

use super::compare::CheckArgs;
use super::values::RendererArg;
use wmr_app::kinematics::Integrator;
use wmr_app::run::{self, RunOptions, VectorFormats};
use wmr_app::{Error, Verdict, shown};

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
    pub renderer: Option<RendererArg>,
    /// Compare what was drawn with the references in GOLDEN_DIR (same relative paths, e.g.
    /// frames/frame_0000.png, plots/path.png); exit 1 when any differs.
    #[arg(long, value_name = "GOLDEN_DIR")]
    pub check: Option<PathBuf>,
    #[command(flatten)]
    pub compare: CheckArgs,
}

impl Args {
    /// The flags as the library's options, field by field.
    pub fn options(&self) -> RunOptions {
        RunOptions {
            scenarios: self.scenario.clone(),
            integrators: self.integrator.0.clone(),
            together: self.together,
            out: self.out.clone(),
            frames: !self.no_render && !self.plots_only,
            plots: !self.no_render,
            gif: self.gif,
            vector: VectorFormats {
                svg: self.svg,
                pdf: self.pdf,
            },
            video: self.video,
            progress: !self.quiet,
            renderer: self.renderer.map(Into::into),
            only_frames: None,
            check: self.check.clone(),
        }
    }
}

/// `--integrator`'s comma list (empty: the scenario's own integrator).
#[derive(Clone, Debug, Default)]
pub struct IntegratorList(pub Vec<Integrator>);

/// Parses `--integrator LIST`, naming an empty or unknown item by its place in the list.
pub fn parse_integrators(s: &str) -> Result<IntegratorList, String> {
    let give = "give euler, rk4 or exact, or a comma list of them";
    if s.is_empty() {
        return Err(format!("--integrator is empty; {give}"));
    }
    let shown = shown::text(s);
    s.split(',')
        .enumerate()
        .map(|(k, item)| match item.trim() {
            "euler" => Ok(Integrator::Euler),
            "rk4" => Ok(Integrator::Rk4),
            "exact" => Ok(Integrator::Exact),
            "" => Err(format!(
                "--integrator: item {} of `{shown}` is empty; {give}",
                k + 1
            )),
            other => Err(format!(
                "--integrator: item {} of `{shown}` is `{}`, not an integrator; {give}",
                k + 1,
                shown::text(other)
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

/// `wmr run`: one run (checked against golden images with `--check`), or runs drawn together.
pub fn execute(args: &Args) -> Result<Verdict, Error> {
    let opts = args.options();
    opts.validate()?;
    wmr_app::interrupt::install();
    if opts.is_together() {
        return execute_together(args, &opts);
    }
    let outcome = wmr_app::run_check::run(&opts)?;
    if !args.quiet
        && let Some(why) = &outcome.renderer_fallback
    {
        eprintln!("{}", wmr_app::painter::fallback_note(why));
    }
    if !args.quiet
        && let Some(note) = run::gif_note(&outcome)
    {
        eprintln!("{}", shown::lines(&note));
    }
    if args.verbose
        && let Some(r) = &outcome.renderer
    {
        eprintln!("renderer: {r}");
    }
    if !args.quiet
        && let Some(note) = outcome.monte_carlo.as_ref().and_then(|m| m.note.as_ref())
    {
        eprintln!("{}", shown::lines(note));
    }
    if !args.quiet {
        let s = &outcome.scenario;
        if let Some(w) = s.render.body_warning(&s.simulation.robot, &s.source) {
            eprintln!("{}", shown::lines(&w));
        }
        for w in run::slip_warnings(&outcome.run) {
            eprintln!("{}", shown::lines(&w));
        }
        wmr_app::out!("{}", shown::lines(&run::describe_run(&outcome)));
    }
    match &opts.check {
        Some(dir) => super::check::run_check(
            dir,
            outcome.golden.as_ref(),
            &outcome,
            &args.compare,
            args.quiet,
        ),
        None => Ok(Verdict::Pass),
    }
}

/// `wmr run A B ... --together` (or an integrator list): every run in one picture.
fn execute_together(args: &Args, opts: &RunOptions) -> Result<Verdict, Error> {
    let outcome = run::run_together(opts)?;
    if !args.quiet
        && let Some(why) = &outcome.renderer_fallback
    {
        eprintln!("{}", wmr_app::painter::fallback_note(why));
    }
    if args.verbose
        && let Some(r) = &outcome.renderer
    {
        eprintln!("renderer: {r}");
    }
    if !args.quiet {
        for s in outcome.runs.iter().map(|r| &r.scenario) {
            if let Some(w) = s.render.body_warning(&s.simulation.robot, &s.source) {
                eprintln!("{}", shown::lines(&w));
            }
        }
        wmr_app::out!(
            "{}",
            shown::lines(&run::together::describe_together(&outcome))
        );
    }
    Ok(Verdict::Pass)
}
