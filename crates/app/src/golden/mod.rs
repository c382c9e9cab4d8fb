//! `wmr golden` writes self-describing golden folders (the chosen frames, the summary plots and
//! a `golden.toml` manifest per scenario); [`check`] is `wmr check`, which finds every manifest
//! under a folder, draws each scenario again with the manifest's settings in one process (one
//! renderer of each kind, opened once) and compares exactly the images the manifest lists.
//!
//! `wmr golden` is a transaction: every scenario is loaded, checked and simulated, and its
//! `--frames` selection checked against the run's frame count, and every destination checked,
//! before anything is written or any folder made; each set is then drawn in a [`Scratch`]
//! folder, copied into its set's staging folder, and the sets are put in place one after the
//! other once all of them are complete.
//!
//! A set that exists already (its `golden.toml` reads) keeps its settings: `wmr golden` draws
//! it again with the manifest's frames selection, sizes, renderer and tolerances unless a flag
//! overrides them ([`settings`]).
//!
//! The API: [`write`] over [`GoldenOptions`] gives a [`GoldenReport`]; [`check`] over
//! [`CheckOptions`] gives the comparison's [`Report`](wmr_output::compare::Report); [`update`]
//! and [`apply`] accept changes into the sets ([`update`](mod@update)). None prints: the
//! caller shows the sets, the failures and the summary ([`summary_line`]).

pub mod check;
mod settings;
pub mod update;

pub use check::{
    CheckEvent, CheckOptions, RUNNING_VERSION, apply_manifest, check, check_outcome, failure_line,
    manifest_in, manifest_renderer, problem_line, summary_line,
};
pub use settings::reselect;
pub use update::{ApplyOptions, UpdateMode, UpdateOptions, UpdateSummary, apply, update};

use std::path::{Path, PathBuf};

use super::painter::Painter;
use super::run::{
    RunOptions as Options, RunOutcome, run_scenario_on, simulate, write as write_run_outcome,
};
use crate::Error;
use wmr_model::kinematics::simulate::Run;
use wmr_model::scenario::{RendererChoice, Scenario};
use wmr_output::compare::manifest::{self, ImageRecord, Manifest, MaskRecord, RenderRecord};
use wmr_output::compare::{Tolerances, load_png};
use wmr_output::output::WriteError;
use wmr_output::output::leftovers::ScratchRoot;
use wmr_output::output::transaction::{self, Transaction};

/// The frames a golden set keeps unless told otherwise.
pub const DEFAULT_FRAMES: &str = "first,middle,last";

/// What `wmr golden` is asked to write.
#[derive(Clone, Debug)]
pub struct GoldenOptions {
    /// Scenario files or built-in names.
    pub scenarios: Vec<String>,
    /// Folder of the golden sets: one subfolder per scenario, named after it.
    pub out: PathBuf,
    /// Frames to keep: `first,middle,last`, `all`, or frame numbers ([`frame_selection`]);
    /// `None`: an existing set's selection, else [`DEFAULT_FRAMES`].
    pub frames: Option<String>,
    /// Frame size and summary plot size, WxH (default: an existing set's, else the
    /// scenario's).
    pub size: Option<(u32, u32)>,
    pub plot_size: Option<(u32, u32)>,
    /// `cpu` gives the same bytes on every machine, so the manifest asks for exact equality;
    /// `gpu` records the default tolerances. `None`: an existing set's renderer (and its
    /// tolerances), else `cpu`.
    pub renderer: Option<RendererChoice>,
    /// Where the sets will live when `out` is not their place (a proposal of `wmr check
    /// --update --propose`): each manifest names its scenario relative to `home/<name>`.
    pub home: Option<PathBuf>,
}

impl GoldenOptions {
    /// The sets of `scenarios` in `out`, with the default frames and the CPU renderer.
    pub fn new(scenarios: Vec<String>, out: PathBuf) -> Self {
        Self {
            scenarios,
            out,
            frames: None,
            size: None,
            plot_size: None,
            renderer: None,
            home: None,
        }
    }
}

/// One golden set `wmr golden` put in place.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WrittenSet {
    pub folder: PathBuf,
    /// How many images its manifest lists.
    pub images: usize,
    /// "cpu" or "gpu".
    pub renderer: &'static str,
}

/// What `wmr golden` wrote: its sets, in the order of the scenarios.
#[derive(Clone, Debug, Default)]
pub struct GoldenReport {
    pub sets: Vec<WrittenSet>,
}

/// The frames `spec` keeps out of `n` (sorted, unique); a bad word or a number out of range is
/// a usage error.
pub fn frame_selection(spec: &str, n: usize) -> Result<Vec<usize>, Error> {
    if n == 0 {
        return Ok(Vec::new());
    }
    let mut out = Vec::new();
    for word in spec.split(',').map(str::trim).filter(|w| !w.is_empty()) {
        match word {
            "all" => out.extend(0..n),
            "first" => out.push(0),
            "middle" => out.push(n / 2),
            "last" => out.push(n - 1),
            number => {
                let i: usize = number.parse().map_err(|_| {
                    Error::Usage(format!(
                        "--frames: `{number}` is not first, middle, last, all or a frame number"
                    ))
                })?;
                if i >= n {
                    return Err(Error::Usage(format!(
                        "--frames: frame {i} does not exist; the run draws {n} frames (0 to {})",
                        n - 1
                    )));
                }
                out.push(i);
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

/// Where one scenario's full render goes (`.0`, not yet made): a folder inside a scratch
/// folder of this process in the temporary folder ([`ScratchRoot`]: locked while it lives,
/// removed when dropped, by the signal handler, or after a kill by the next wmr command).
struct Scratch(PathBuf, #[allow(dead_code)] Option<ScratchRoot>);

impl Scratch {
    fn new(tag: usize) -> Self {
        match ScratchRoot::new() {
            Ok(root) => Scratch(root.path().join("run"), Some(root)),
            // The render into it then fails, naming it.
            Err(e) => Scratch(e.path.join(format!("run-{tag}")), None),
        }
    }
}

/// Draws `scenario` (frames and plots) into `out` with `painter`.
/// Draws `scenario` into `out` with `painter`: the plots and the frames `frames` (by index).
fn render_into(
    scenario: Scenario,
    painter: &Painter,
    out: &Path,
    frames: &[usize],
) -> Result<RunOutcome, Error> {
    run_scenario_on(
        scenario,
        &scratch_options(out, frames.to_vec()),
        Some(painter),
    )
}

/// A full render (frames and plots) into `out`, writing only the frames `frames`.
fn scratch_options(out: &Path, frames: Vec<usize>) -> Options {
    Options {
        out: Some(out.to_path_buf()),
        only_frames: Some(frames),
        ..Options::default()
    }
}

/// How many frames a run with `rows` trajectory rows draws at `stride` (rows 0, stride, ...;
/// a run that ends early has fewer rows than its segments' durations).
fn frame_count(rows: usize, stride: usize) -> usize {
    wmr_draw::view::frame_plan::frame_rows(rows, stride).len()
}

/// The images of a finished render a golden set may keep: the chosen frames, then the plots.
fn kept_images(outcome: &RunOutcome, frames: &[usize], n: usize) -> Vec<String> {
    let mut kept: Vec<String> = frames
        .iter()
        .map(|&i| format!("frames/{}", wmr_output::output::frames::frame_name(i, n)))
        .collect();
    let mut plots: Vec<String> = std::fs::read_dir(outcome.out_dir.join("plots"))
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| e.file_name().to_str().map(|n| format!("plots/{n}")))
        .filter(|n| n.ends_with(".png"))
        .collect();
    plots.sort();
    kept.extend(plots);
    kept
}

/// The SHA-256 of the PNG at `path`'s pixels (bounded decode).
fn file_hash(path: &Path) -> Result<String, Error> {
    let (img, _) = load_png(path)?;
    Ok(manifest::pixel_hash(&img))
}

/// A relative path from folder `from` to file `to` (both made absolute first).
fn relative(from: &Path, to: &Path) -> PathBuf {
    // Lexical (the folder may not exist yet): the path is joined back onto the same folder.
    let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let (from, to) = (abs(from), abs(to));
    let common = from
        .components()
        .zip(to.components())
        .take_while(|(a, b)| a == b)
        .count();
    let mut rel = PathBuf::new();
    for _ in from.components().skip(common) {
        rel.push("..");
    }
    for c in to.components().skip(common) {
        rel.push(c);
    }
    rel
}

/// One scenario of `wmr golden`, loaded, checked and simulated before anything is written.
struct Planned {
    scenario: Scenario,
    run: Run,
    /// The set's folder, and the scenario as its manifest names it.
    folder: PathBuf,
    source: String,
    /// The frames the run draws, and those the set keeps (and the selection, recorded).
    frame_count: usize,
    frames: Vec<usize>,
    select: Option<String>,
    /// The renderer it is drawn with, and the tolerances its manifest records (an existing
    /// set's, or those of the renderer).
    renderer: RendererChoice,
    tolerances: Option<Tolerances>,
    /// An existing set's `[[mask]]` entries, kept.
    masks: Vec<MaskRecord>,
}

/// Loads, checks and simulates every scenario, checks its `--frames` selection against its
/// run and its set's destination: everything that can refuse the command, before anything is
/// written.
fn plan(args: &GoldenOptions) -> Result<Vec<Planned>, Error> {
    if std::fs::metadata(&args.out).is_ok_and(|m| !m.is_dir()) {
        return Err(Error::Usage(format!(
            "--out {}: exists and is not a folder",
            wmr_base::shown::path(&args.out)
        )));
    }
    let mut names = std::collections::BTreeSet::new();
    let mut plans = Vec::with_capacity(args.scenarios.len());
    for arg in &args.scenarios {
        super::interrupt::check()?;
        let mut scenario = super::run::load(Some(arg))?;
        let name = scenario.simulation.name.clone();
        if !names.insert(name.clone()) {
            return Err(Error::Usage(format!(
                "{} is named `{name}` as an earlier scenario is: their golden sets would be one folder; give one another `name`",
                wmr_base::shown::text(arg)
            )));
        }
        let folder = args.out.join(&name);
        transaction::refuse_foreign_folder(&folder)?;
        let kept = settings::Kept::of(&folder, args);
        if let Some((w, h)) = kept.size {
            (scenario.render.width, scenario.render.height) = (w, h);
        }
        if let Some((w, h)) = kept.plot_size {
            (scenario.render.plot_width, scenario.render.plot_height) = (w, h);
        }
        let home = args.home.as_ref().map_or(folder.clone(), |h| h.join(&name));
        let source = if Path::new(arg).is_file() {
            relative(&home, Path::new(arg))
                .to_string_lossy()
                .replace('\\', "/")
        } else {
            arg.clone()
        };
        // Simulated first: which frames to keep depends on how many the run has.
        let run = simulate(&mut scenario, &scratch_options(&folder, Vec::new()))?;
        let frame_count = frame_count(run.trajectory.len(), scenario.render.stride);
        let frames = kept.frames(frame_count).map_err(|e| match e {
            Error::Usage(m) => Error::Usage(format!("{}: {m}", wmr_base::shown::text(&name))),
            other => other,
        })?;
        plans.push(Planned {
            scenario,
            run,
            folder,
            source,
            frame_count,
            frames,
            select: kept.select,
            renderer: kept.renderer,
            tolerances: kept.tolerances,
            masks: kept.masks,
        });
    }
    Ok(plans)
}

/// Draws a planned set in a scratch folder and copies what it keeps, with its manifest, into
/// the set's staging folder `tx`; returns how many images it holds.
fn stage_set(p: Planned, painter: &Painter, tx: &Transaction) -> Result<usize, Error> {
    let record_base = RenderRecord {
        renderer: painter.kind().into(),
        adapter: painter.description(),
        size: [p.scenario.render.width, p.scenario.render.height],
        plot_size: [p.scenario.render.plot_width, p.scenario.render.plot_height],
        stride: p.scenario.render.stride,
        frame_count: p.frame_count,
        frames: p.frames.clone(),
        select: p.select.clone(),
    };
    let scratch = Scratch::new(0);
    let opts = scratch_options(&scratch.0, p.frames.clone());
    let outcome = write_run_outcome(p.scenario, p.run, &opts, Some(painter))?;
    let kept = kept_images(&outcome, &p.frames, p.frame_count);
    let mut images = Vec::with_capacity(kept.len());
    for rel in &kept {
        super::interrupt::check()?;
        let (from, to) = (outcome.out_dir.join(rel), tx.path().join(rel));
        wmr_output::output::create_dir(to.parent().unwrap_or(tx.path()))?;
        std::fs::copy(&from, &to).map_err(|e| Error::Write(WriteError::new(&to, e)))?;
        images.push(ImageRecord {
            path: rel.clone(),
            sha256: file_hash(&to)?,
        });
    }
    let tolerances = p
        .tolerances
        .unwrap_or_else(|| golden_tolerances(painter.kind()));
    let m = Manifest {
        wmr_version: env!("CARGO_PKG_VERSION").into(),
        scenario: p.source,
        render: record_base,
        tolerances,
        images,
        masks: p.masks,
    };
    wmr_output::output::write_in_staging(&tx.path().join(manifest::FILE), |w| {
        w.write_all(m.to_toml().as_bytes())
    })?;
    Ok(m.images.len())
}

/// Writes a golden set per scenario, as one transaction per set put in place after all of
/// them are drawn; `on_written` hears of each set as it is put in place.
pub fn write(
    args: &GoldenOptions,
    on_written: &mut dyn FnMut(&WrittenSet),
) -> Result<GoldenReport, Error> {
    super::interrupt::install();
    let plans = plan(args)?;
    // Every renderer the sets need, opened before any drawing.
    let mut painters = settings::Painters::default();
    for p in &plans {
        painters.open(p.renderer)?;
    }
    // Every set's destination claimed before any drawing: a busy one stops the command early.
    let mut staged = Vec::with_capacity(plans.len());
    for p in &plans {
        staged.push((
            Transaction::folder(&p.folder)?,
            p.folder.clone(),
            0usize,
            "cpu",
        ));
    }
    for (p, (tx, _, count, kind)) in plans.into_iter().zip(staged.iter_mut()) {
        super::interrupt::check()?;
        let painter = painters.open(p.renderer)?;
        *kind = painter.kind();
        *count = stage_set(p, painter, tx)?;
    }
    super::interrupt::check()?;
    let mut report = GoldenReport::default();
    for (tx, folder, images, renderer) in staged {
        tx.commit()?;
        let set = WrittenSet {
            folder,
            images,
            renderer,
        };
        on_written(&set);
        report.sets.push(set);
    }
    Ok(report)
}

/// The tolerances a new golden set records: exact for the CPU renderer (the same bytes on
/// every machine), the defaults for a GPU (another adapter anti-aliases edges differently).
fn golden_tolerances(renderer: &str) -> Tolerances {
    Tolerances {
        exact: renderer == "cpu",
        ..Tolerances::default()
    }
}

#[cfg(test)]
mod tests {
    use super::{CheckOptions, Error, GoldenOptions, check, frame_selection, write};

    #[test]
    fn frame_words_and_numbers_pick_sorted_unique_frames() {
        assert_eq!(
            frame_selection("first,middle,last", 201).unwrap(),
            [0, 100, 200]
        );
        assert_eq!(frame_selection("last, 3, first, 3", 10).unwrap(), [0, 3, 9]);
        assert_eq!(frame_selection("all", 3).unwrap(), [0, 1, 2]);
        assert!(frame_selection("10", 10).is_err());
        assert!(frame_selection("fist", 10).is_err());
        assert!(frame_selection("first", 0).unwrap().is_empty());
    }

    #[test]
    fn the_api_refuses_what_the_commands_refuse_before_writing() {
        let missing = std::env::temp_dir().join(format!("wmr-no-such-{}", std::process::id()));
        let opts = CheckOptions {
            dir: missing.clone(),
            ..CheckOptions::default()
        };
        let e = check(&opts, &mut |_| panic!("nothing is checked")).unwrap_err();
        assert!(matches!(e, Error::Usage(ref m) if m.ends_with("no such folder of golden sets")));
        let file = std::env::temp_dir().join(format!("wmr-golden-file-{}", std::process::id()));
        std::fs::write(&file, b"").unwrap();
        let opts = GoldenOptions::new(vec!["lecture10-spiral".into()], file.clone());
        let e = write(&opts, &mut |_| panic!("nothing is written")).unwrap_err();
        std::fs::remove_file(&file).unwrap();
        assert!(matches!(e, Error::Usage(ref m) if m.ends_with("exists and is not a folder")));
        assert!(!missing.exists());
    }
}
