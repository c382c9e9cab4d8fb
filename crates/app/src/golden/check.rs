//! `wmr check DIR`, and `wmr run SCEN --check DIR` where DIR holds a manifest: draw each golden
//! set's scenario again with its manifest's settings and compare the images it lists
//! (identical pixel hashes pass at once; a missing or unlisted image fails). Every path a
//! manifest names stays inside the check's root ([`trust`]), and a set rewritten while it is
//! checked is checked again whole ([`set`]).
//!
//! A check always finishes: a set that cannot be read or drawn becomes an error entry of the
//! report ([`entries`]) and every other set is still checked; `--scenarios` adds the scenario
//! files no set draws ([`coverage`]).
//!
//! Nothing here prints: [`check`] tells its caller of each set through [`CheckEvent`]s and
//! returns the [`CheckReport`], which [`summary_line`] and [`failure_line`] put in words.

mod coverage;
mod entries;
mod masks;
pub(super) mod set;
pub(super) mod trust;
mod words;

use std::path::{Path, PathBuf};

use super::{Scratch, render_into};
use crate::Error;
use crate::painter::Painter;
use crate::run::RunOutcome;
use wmr_base::shown;
use wmr_model::scenario::{RendererChoice, Scenario};
use wmr_output::compare::check_report::{CheckReport, SetProblem, SetReport};
use wmr_output::compare::manifest::{self, ImageRecord, Manifest};
use wmr_output::compare::{ImageReport, Report, Tolerances, compare_images_masked, load_png};

pub use entries::RUNNING_VERSION;
pub use words::{failure_line, problem_line, summary_line};

/// What `wmr check` is asked to check and write.
#[derive(Clone, Debug, Default)]
pub struct CheckOptions {
    /// Folder searched for `golden.toml` manifests (itself and below).
    pub dir: PathBuf,
    /// The folder every scenario and image a manifest names must lie in (after `..` and
    /// links); `None`: the repository holding `dir` (the nearest folder above it with a
    /// `.git`), else `dir` itself.
    pub root: Option<PathBuf>,
    /// A difference image and an expected | actual | difference strip per failing image.
    pub diff_dir: Option<PathBuf>,
    /// A markdown summary (for a CI job summary).
    pub report: Option<PathBuf>,
    /// A self-contained HTML page of the check.
    pub html: Option<PathBuf>,
    /// Glob patterns of scenario files that must each have a golden set (`--scenarios`).
    pub scenarios: Vec<String>,
    /// A set made by another wmr version fails instead of carrying a note.
    pub strict_version: bool,
    /// A Markdown body for a sticky pull-request comment.
    pub pr_comment: Option<PathBuf>,
    /// How the Markdown report links (`summary`: no runner-local files).
    pub report_mode: wmr_output::compare::check_markdown::ReportMode,
    /// The page listing the CI artifact with the difference images and the page.
    pub artifact_url: Option<String>,
    /// `dir` as given on the command line, for the accept commands (empty: `dir` shown).
    pub dir_arg: String,
}

/// What a check tells its caller while it runs, for progress and for failures shown as soon
/// as they are found.
#[derive(Clone, Copy, Debug)]
pub enum CheckEvent<'a> {
    /// Every manifest and scenario was read: this many sets are about to be drawn again.
    Started(usize),
    /// The set of this label (its folder below the checked one) is about to be drawn.
    Drawing(&'a str),
    /// A set was checked (or could not be): its entry (set-level problems and notes) and its
    /// images' reports.
    Checked {
        set: &'a SetReport,
        images: &'a [ImageReport],
    },
}

/// Most manifests one check reads, and how deep it looks for them.
const MAX_MANIFESTS: usize = 10_000;
const MAX_DEPTH: usize = 16;

/// What one manifest's check found.
struct Checked {
    images: Vec<ImageReport>,
    problems: Vec<SetProblem>,
    /// Set when another adapter draws than the one that made the golden images.
    adapter_note: Option<String>,
}

/// The renderers a check opens, one of each kind at most.
/// A renderer opened, or why it could not be (kept, so a missing GPU is probed once).
type Opened = Result<Painter, Unopened>;

/// Why a renderer could not be opened, in words (each set that needs it reports them).
struct Unopened(String);

#[derive(Default)]
struct Painters {
    cpu: Option<Opened>,
    gpu: Option<Opened>,
}

impl Painters {
    /// The painter of `kind`; a GPU that cannot be opened means the set cannot be checked.
    fn get(&mut self, kind: &str) -> Result<&Painter, Error> {
        let (slot, choice) = match kind {
            "gpu" => (&mut self.gpu, RendererChoice::Gpu),
            _ => (&mut self.cpu, RendererChoice::Cpu),
        };
        if slot.is_none() {
            *slot = Some(match Painter::open(choice) {
                Ok(opened) => Ok(opened.painter),
                Err(Error::Render(r)) => Err(Unopened(format!(
                    "the golden images were drawn on a GPU and none can be opened here: {r}"
                ))),
                Err(other) => Err(Unopened(other.to_string())),
            });
        }
        match slot.as_ref().expect("opened above") {
            Ok(p) => Ok(p),
            Err(why) => Err(Error::Unavailable(why.0.clone())),
        }
    }
}

/// Draws a set's scenario again with its manifest's settings.
fn draw(set: &set::Set, painters: &mut Painters, scratch: &Path) -> Result<RunOutcome, Error> {
    let m = &set.manifest;
    let painter = painters.get(&m.render.renderer)?;
    let mut scenario = set.scenario.clone();
    apply_manifest(&mut scenario, m);
    render_into(scenario, painter, scratch, &m.render.frames)
}

/// Copies the drawn images of failures out of the scratch folder (which goes with the set's
/// check) into `keep`, when a page will show them.
fn keep_failing_images(
    checked: &Checked,
    label: &str,
    outcome: &RunOutcome,
    keep: &Path,
) -> Result<(), Error> {
    for i in checked.images.iter().filter(|i| !i.passed) {
        let Some(rel) = i.name.strip_prefix(&format!("{label}/")) else {
            continue;
        };
        let (from, to) = (outcome.out_dir.join(rel), keep.join(&i.name));
        if from.is_file() {
            wmr_output::output::create_dir(to.parent().unwrap_or(keep))?;
            std::fs::copy(&from, &to)
                .map_err(|e| Error::Write(wmr_output::output::WriteError::new(&to, e)))?;
        }
    }
    Ok(())
}

/// Compares a finished render (`outcome`, drawn with `m`'s settings) with the golden set that
/// `m`, at `path`, describes.
fn compare_outcome(
    path: &Path,
    m: &Manifest,
    label: &str,
    outcome: &RunOutcome,
    n: usize,
    diff_dir: Option<&Path>,
) -> Result<Checked, Error> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut checked = Checked {
        images: Vec::with_capacity(m.images.len()),
        problems: Vec::new(),
        adapter_note: None,
    };
    if n != m.render.frame_count {
        checked.problems.push(SetProblem::FrameCount {
            drawn: n,
            golden: m.render.frame_count,
        });
    }
    let adapter = outcome.renderer.clone().unwrap_or_default();
    if m.render.renderer == "gpu" && adapter != m.render.adapter {
        checked.adapter_note = Some(format!(
            "{}: golden images drawn on {}, checked on {}",
            shown::text(label),
            shown::text(&m.render.adapter),
            shown::text(&adapter)
        ));
    }
    let masks = masks::Masks::new(path, m, outcome)?;
    for (k, rec) in m.images.iter().enumerate() {
        crate::interrupt::check()?;
        let golden = trust::golden_image(path, dir, k, &rec.path)?;
        checked.images.push(check_image(
            golden.as_deref(),
            rec,
            m,
            label,
            &outcome.out_dir,
            (diff_dir, &masks.rects(&rec.path)),
        )?);
    }
    for extra in set::unlisted_images(dir, m, MAX_DEPTH) {
        checked.images.push(failed(
            format!("{label}/{extra}"),
            "in the golden folder but not in its manifest".into(),
        ));
    }
    Ok(checked)
}

/// `wmr run SCEN --check DIR` where DIR holds a manifest: the run is drawn with the manifest's
/// sizes and renderer, then compared as `wmr check` compares. Returns the manifest to apply
/// before the run, when there is one.
pub fn manifest_in(dir: &Path) -> Result<Option<Manifest>, Error> {
    let path = dir.join(manifest::FILE);
    if std::fs::symlink_metadata(&path).is_err() {
        return Ok(None);
    }
    // The run's scenario comes from the command line; the manifest and its images must stay
    // inside the repository of the golden folder, as for `wmr check`.
    let boundary = trust::Boundary::new(dir, None)?;
    Ok(Some(boundary.manifest(&path)?))
}

/// Applies a manifest's render settings to a scenario about to run.
pub fn apply_manifest(s: &mut Scenario, m: &Manifest) {
    (s.render.width, s.render.height) = (m.render.size[0], m.render.size[1]);
    (s.render.plot_width, s.render.plot_height) = (m.render.plot_size[0], m.render.plot_size[1]);
}

/// The renderer a manifest asks for.
pub fn manifest_renderer(m: &Manifest) -> RendererChoice {
    match m.render.renderer.as_str() {
        "gpu" => RendererChoice::Gpu,
        _ => RendererChoice::Cpu,
    }
}

/// Compares a run drawn with a manifest's settings with its golden folder `dir`, writing the
/// difference images of failures into `diff_dir` (a folder transaction, put in place once the
/// comparison is complete): a report of one set.
pub fn check_outcome(
    dir: &Path,
    m: &Manifest,
    outcome: &RunOutcome,
    diff_dir: Option<&Path>,
) -> Result<CheckReport, Error> {
    let outputs = crate::outputs::ReportOutputs::begin(diff_dir, None, None)?;
    let checked = compare_run(dir, m, outcome, outputs.diff_path())?;
    outputs.commit()?;
    Ok(checked)
}

/// [`check_outcome`] with the difference images written into `diff_dir` as it is.
fn compare_run(
    dir: &Path,
    m: &Manifest,
    outcome: &RunOutcome,
    diff_dir: Option<&Path>,
) -> Result<CheckReport, Error> {
    let label = dir
        .file_name()
        .map_or_else(|| "golden".into(), |n| n.to_string_lossy().into_owned());
    let path = dir.join(manifest::FILE);
    let n = planned_frames(outcome);
    let checked = compare_outcome(&path, m, &label, outcome, n, diff_dir)?;
    let mut set = entries::describe(dir.parent().unwrap_or(dir), &path, Some(m));
    set.label = label;
    set.problems = checked.problems;
    set.notes.extend(checked.adapter_note);
    entries::version(&mut set, false);
    set.image_count = checked.images.len();
    let mut c = CheckReport {
        report: Report {
            expected: dir.display().to_string(),
            actual: outcome.out_dir.display().to_string(),
            tolerances: m.tolerances.clone(),
            passed: true,
            images: checked.images,
            missing_in_actual: Vec::new(),
            missing_in_expected: Vec::new(),
        },
        sets: vec![set],
        uncovered: Vec::new(),
        wmr_version: RUNNING_VERSION.into(),
    };
    c.report.passed = c.passed();
    Ok(c)
}

/// How many frames the run drew or would have drawn (a check draws only the listed ones).
fn planned_frames(outcome: &RunOutcome) -> usize {
    super::frame_count(outcome.run.trajectory.len(), outcome.scenario.render.stride)
}

fn failed(name: String, why: String) -> ImageReport {
    ImageReport {
        passed: false,
        failures: vec![why],
        ..ImageReport::unmeasured(name)
    }
}

/// One listed image: identical pixel hashes pass at once; otherwise the golden file is
/// compared pixel by pixel with the manifest's tolerances. The pixels in `masked` count
/// nowhere (hashes compared with them blanked) and are drawn hatched in the pictures.
fn check_image(
    golden: Option<&Path>,
    rec: &ImageRecord,
    m: &Manifest,
    label: &str,
    rendered_dir: &Path,
    (diff_dir, masked): (Option<&Path>, &[[u32; 4]]),
) -> Result<ImageReport, Error> {
    let name = format!("{label}/{}", rec.path);
    let Some(golden) = golden else {
        return Ok(failed(name, "listed in the manifest but missing".into()));
    };
    let rendered = rendered_dir.join(&rec.path);
    if !rendered.is_file() {
        return Ok(failed(name, "not drawn by this run".into()));
    }
    let unavailable = |e: wmr_output::compare::CompareError| Error::Unavailable(e.to_string());
    let (expected, _) = load_png(golden).map_err(unavailable)?;
    if manifest::pixel_hash(&expected) != rec.sha256 {
        return Ok(failed(
            name,
            "the golden file's pixels are not the ones its manifest lists (run `wmr golden` again)"
                .into(),
        ));
    }
    let (actual, _) = load_png(&rendered).map_err(unavailable)?;
    if masks::identical(&expected, &actual, &rec.sha256, masked) {
        let (width, height) = actual.dimensions();
        let (masked, masked_pixels) = masks::covered(masked, width, height);
        return Ok(ImageReport {
            width,
            height,
            flip_mean: Some(0.0),
            notes: vec!["identical pixels (SHA-256)".into()],
            masked,
            masked_pixels,
            ..ImageReport::unmeasured(name)
        });
    }
    if expected.dimensions() != actual.dimensions() {
        let (e, a) = (expected.dimensions(), actual.dimensions());
        return Ok(failed(
            name,
            format!("golden is {}x{}, drawn {}x{}", e.0, e.1, a.0, a.1),
        ));
    }
    let (mut report, marks) =
        compare_images_masked(&name, &expected, &actual, &m.tolerances, masked);
    if !report.passed
        && let Some(d) = diff_dir
    {
        wmr_output::compare::write_diff_images(d, &mut report, &expected, &actual, &marks)?;
    }
    Ok(report)
}

/// Draws every golden set under `opts.dir` again and compares exactly the images each
/// manifest lists, then writes the requested difference images, markdown report and HTML
/// page (each a transaction claimed before the check). A set that cannot be read or drawn is
/// an entry of the report, not an error: the error is only for a check that cannot start (no
/// such folder, no manifest, an output wmr must not write) or is interrupted. `progress`
/// hears of each set.
pub fn check(
    opts: &CheckOptions,
    progress: &mut dyn FnMut(CheckEvent<'_>),
) -> Result<CheckReport, Error> {
    if !opts.dir.is_dir() {
        return Err(Error::Usage(format!(
            "{}: no such folder of golden sets",
            wmr_base::shown::path(&opts.dir)
        )));
    }
    // The patterns are the command line's: a typo is refused before anything is drawn.
    let matched = coverage::expand(&opts.scenarios)?;
    crate::interrupt::install();
    // Every output claimed before the check, so one wmr must not write is refused first.
    let outputs = crate::outputs::ReportOutputs::begin_with_comment(
        opts.diff_dir.as_deref(),
        opts.report.as_deref(),
        opts.html.as_deref(),
        opts.pr_comment.as_deref(),
    )?;
    let kept = opts.html.as_ref().map(|_| Scratch::new(usize::MAX));
    // The difference images go into the diff folder's staging folder.
    let diff_staging = outputs.diff_path();
    let keep = kept.as_ref().map(|k| k.0.as_path());
    let mut report = check_dir(opts, diff_staging, keep, progress)?;
    let drawn: Vec<PathBuf> = report
        .sets
        .iter()
        .filter_map(|s| s.scenario_resolved.as_ref().map(PathBuf::from))
        .collect();
    report.uncovered = coverage::uncovered(&matched, &drawn);
    report.report.passed = report.passed();
    crate::interrupt::check()?;
    let reports = crate::outputs::CheckReportsIn {
        dir: &opts.dir,
        dir_arg: &opts.dir_arg,
        kept: keep,
        mode: opts.report_mode,
        artifact_url: opts.artifact_url.as_deref(),
    };
    outputs.write_check(&report, &reports)?;
    outputs.commit()?;
    Ok(report)
}

/// Checks every manifest under `opts.dir`, telling `progress` of each set as it is checked.
fn check_dir(
    opts: &CheckOptions,
    diff_dir: Option<&Path>,
    keep_failing: Option<&Path>,
    progress: &mut dyn FnMut(CheckEvent<'_>),
) -> Result<CheckReport, Error> {
    let boundary = trust::Boundary::new(&opts.dir, opts.root.as_deref())?;
    let paths = manifest::find(&opts.dir, boundary.root(), MAX_DEPTH, MAX_MANIFESTS)?;
    if paths.is_empty() {
        return Err(Error::Usage(format!(
            "{}: no {} under it (write golden sets with `wmr golden`)",
            shown::path(&opts.dir),
            manifest::FILE
        )));
    }
    // Every manifest and scenario is read before anything is drawn; one that cannot be read
    // is the set's error entry.
    let mut sets = Vec::with_capacity(paths.len());
    for p in &paths {
        crate::interrupt::check()?;
        sets.push(match set::read(&boundary, p) {
            Ok(s) => Ok(s),
            Err(e @ Error::Interrupted(_)) => return Err(e),
            Err(e) => {
                let m = entries::manifest_alone(&boundary, p);
                Err(entries::unreadable(&opts.dir, p, m.as_ref(), &e))
            }
        });
    }
    progress(CheckEvent::Started(sets.len()));
    let mut painters = Painters::default();
    let mut report = CheckReport {
        report: Report {
            expected: opts.dir.display().to_string(),
            actual: "drawn again".into(),
            tolerances: shared_tolerances(&sets),
            passed: true,
            images: Vec::new(),
            missing_in_actual: Vec::new(),
            missing_in_expected: Vec::new(),
        },
        sets: Vec::with_capacity(sets.len()),
        uncovered: Vec::new(),
        wmr_version: RUNNING_VERSION.into(),
    };
    for (k, set) in sets.into_iter().enumerate() {
        crate::interrupt::check()?;
        let start = report.report.images.len();
        let entry = match set {
            Err(entry) => entry,
            Ok(set) => {
                let mut entry = entries::describe(&opts.dir, &set.path, Some(&set.manifest));
                progress(CheckEvent::Drawing(&entry.label));
                let scratch = Scratch::new(k);
                let ctx = (diff_dir, keep_failing);
                match check_stable(&boundary, set, &entry.label, &mut painters, &scratch.0, ctx) {
                    Ok(mut checked) => {
                        entry.problems.append(&mut checked.problems);
                        if let Some(note) = checked.adapter_note {
                            for i in &mut checked.images {
                                i.notes.push(note.clone());
                            }
                            entry.notes.push(note);
                        }
                        report.report.images.append(&mut checked.images);
                    }
                    Err(e @ Error::Interrupted(_)) => return Err(e),
                    Err(e) => entry.problems.push(entries::problem_of(&e)),
                }
                entries::version(&mut entry, opts.strict_version);
                entry
            }
        };
        report.sets.push(SetReport {
            first_image: start,
            image_count: report.report.images.len() - start,
            ..entry
        });
        progress(CheckEvent::Checked {
            set: report.sets.last().expect("pushed above"),
            images: &report.report.images[start..],
        });
    }
    report.report.passed = report.passed();
    Ok(report)
}

/// The tolerances the report states: the readable manifests', when they all agree.
fn shared_tolerances(sets: &[Result<set::Set, SetReport>]) -> Tolerances {
    let mut readable = sets.iter().filter_map(|s| s.as_ref().ok());
    let Some(first) = readable.next().map(|s| s.manifest.tolerances.clone()) else {
        return Tolerances::default();
    };
    if readable.all(|s| s.manifest.tolerances == first) {
        first
    } else {
        Tolerances::default()
    }
}

/// Draws a set again and compares what it lists; `label` prefixes image names. When `wmr
/// golden` replaced the set meanwhile (its fingerprint changed), the set is read again from
/// scratch and compared again (drawn again only when its manifest changed), so the check
/// compares the old set or the new one, never a mix.
fn check_stable(
    boundary: &trust::Boundary,
    mut set: set::Set,
    label: &str,
    painters: &mut Painters,
    scratch: &Path,
    (diff_dir, keep_failing): (Option<&Path>, Option<&Path>),
) -> Result<Checked, Error> {
    let mut outcome = draw(&set, painters, scratch)?;
    for _ in 0..set::TRIES {
        let n = planned_frames(&outcome);
        let checked = compare_outcome(&set.path, &set.manifest, label, &outcome, n, diff_dir);
        if set::fingerprint(&set.path) == set.stamp {
            let checked = checked?;
            if let Some(keep) = keep_failing {
                keep_failing_images(&checked, label, &outcome, keep)?;
            }
            return Ok(checked);
        }
        let again = set::read(boundary, &set.path)?;
        if again.manifest != set.manifest {
            outcome = draw(&again, painters, scratch)?;
        }
        set = again;
    }
    Err(set::changing(&set.path))
}
