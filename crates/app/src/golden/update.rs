//! `wmr check DIR --update`: accepting changes into the golden sets. The check runs first
//! ([`check`](super::check())) and says what fails; each set to update is then read again
//! through the check's trust boundary, drawn again with its own manifest's settings, and
//! changed as little as it takes ([`redraw`]): the failing (or, with `--update=missing`, the
//! missing) images written, the PNGs its new manifest does not list removed, the manifest
//! edited in place ([`edit`]) only where a value changed. `--update=missing` also writes a new
//! set, as `wmr golden` does, for each `--scenarios` file that has none. `--only` narrows the update to sets
//! and images by name ([`found::Only`]). The changes go into each set's folder as a
//! transaction whose unchanged files are links of the old ones ([`stage`]), or, with
//! `--propose OUT`, into OUT (a transaction) with the golden sets left untouched; `--apply
//! OUT` puts such a proposal in place ([`apply`](mod@apply)).
//!
//! Nothing here prints: the caller gets an [`UpdateSummary`] (and the check's events).

mod apply;
mod edit;
mod found;
mod redraw;
mod stage;

pub use apply::{ApplyOptions, apply};

use std::path::{Path, PathBuf};

use super::check::set;
use super::check::trust::Boundary;
use super::check::{CheckEvent, CheckOptions, check};
use super::{GoldenOptions, write as write_sets};
use crate::Error;
use crate::painter::Painter;
use found::{FoundSet, Only};
use redraw::{Pick, SetChange};
use wmr_base::shown;
use wmr_model::scenario::RendererChoice;
use wmr_output::compare::ImageReport;
use wmr_output::compare::check_report::{CheckReport, SetProblem, SetReport};
use wmr_output::output::transaction::Transaction;

/// Most manifests a proposal holds, and how deep it looks for them (the check's bounds).
const MAX_MANIFESTS: usize = 10_000;
const MAX_DEPTH: usize = 16;

/// What an update changes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum UpdateMode {
    /// Everything that fails (`--update`, `--update=failing`).
    #[default]
    Failing,
    /// Only listed images missing from their folders (`--update=missing`).
    Missing,
}

/// What `wmr check DIR --update` is asked to do.
#[derive(Clone, Debug, Default)]
pub struct UpdateOptions {
    /// The check that says what fails (its reports are written as the check writes them).
    pub check: CheckOptions,
    pub mode: UpdateMode,
    /// Set labels or image names (`SET/frames/frame_0000.png`), globs allowed: only what they
    /// name is updated. Empty: everything the mode picks.
    pub only: Vec<String>,
    /// Write the changes into this folder (mirrored paths below `check.dir`) instead of the
    /// golden sets.
    pub propose: Option<PathBuf>,
}

/// What an update or an apply changed, and what still fails.
#[derive(Clone, Debug, Default)]
pub struct UpdateSummary {
    /// Images written (new or rewritten), sets changed or added, files removed.
    pub images: usize,
    pub sets: usize,
    pub removed: usize,
    /// The new sets' folders (`--update=missing` for scenarios without one).
    pub added: Vec<PathBuf>,
    /// The check's failures the update left: failing images, set-level findings (with their
    /// set's entry), scenarios without a set.
    pub remaining: Vec<ImageReport>,
    pub remaining_problems: Vec<(SetReport, SetProblem)>,
    pub uncovered: Vec<String>,
    /// 0 when everything is now in place; else the exit code of what is left (2 an invalid
    /// set, 3 one that cannot be drawn here, 1 a difference). A proposal leaves the sets as
    /// they are: its exit code is the check's.
    pub exit_code: u8,
    /// Where the changes were proposed, when they were.
    pub proposal: Option<PathBuf>,
    /// The check's own report, as it was before the update.
    pub checked: Option<CheckReport>,
}

impl UpdateSummary {
    /// `updated 3 images in 2 sets; removed 1 file`, `proposed 3 images in 2 sets in OUT; 1
    /// file to remove` or `applied ...`: `verb` says which.
    pub fn line(&self, verb: &str) -> String {
        let plural = |n: usize, one: &str| {
            if n == 1 {
                format!("{n} {one}")
            } else {
                format!("{n} {one}s")
            }
        };
        if self.sets == 0 {
            return format!("nothing {verb}");
        }
        let mut s = format!(
            "{verb} {} in {}",
            plural(self.images, "image"),
            plural(self.sets, "set")
        );
        if let Some(out) = &self.proposal {
            s.push_str(&format!(" in {}", shown::path(out)));
        }
        match (self.removed, &self.proposal) {
            (0, _) => {}
            (n, Some(_)) => s.push_str(&format!("; {} to remove", plural(n, "file"))),
            (n, None) => s.push_str(&format!("; removed {}", plural(n, "file"))),
        }
        if !self.added.is_empty() {
            s.push_str(&format!("; {}", plural(self.added.len(), "new set")));
        }
        s
    }
}

/// The renderers an update opens, one of each kind; a GPU that cannot be opened means the
/// update cannot be made (as for the check).
#[derive(Default)]
struct Painters(super::settings::Painters);

impl Painters {
    fn get(&mut self, kind: &str) -> Result<&Painter, Error> {
        let choice = match kind {
            "gpu" => RendererChoice::Gpu,
            _ => RendererChoice::Cpu,
        };
        self.0.open(choice).map_err(|e| match e {
            Error::Render(r) => Error::Unavailable(format!(
                "the golden images were drawn on a GPU and none can be opened here: {r}"
            )),
            other => other,
        })
    }
}

/// What `mode` and `only` pick of a set the check found, before it is read again (`Missing`
/// is narrowed to its missing images once it is).
fn pick(f: &FoundSet, mode: UpdateMode, only: Option<&Only>) -> Option<Pick> {
    if f.blocked {
        return None;
    }
    match (mode, only) {
        (UpdateMode::Missing, _) => Some(Pick::Missing(Default::default())),
        (UpdateMode::Failing, _) if !f.failed() => None,
        (UpdateMode::Failing, None) => Some(Pick::Whole),
        (UpdateMode::Failing, Some(o)) if o.set(&f.label) => Some(Pick::Whole),
        (UpdateMode::Failing, Some(o)) => {
            let sel: std::collections::BTreeSet<String> = f
                .failing
                .iter()
                .filter(|r| o.image(&f.label, r))
                .cloned()
                .collect();
            (!sel.is_empty()).then_some(Pick::Images(sel))
        }
    }
}

/// Refuses a proposal folder inside the checked one (its manifests would be checked as sets).
fn refuse_proposal_inside(out: &Path, dir: &Path) -> Result<(), Error> {
    let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let real_dir = std::fs::canonicalize(dir).unwrap_or_else(|_| abs(dir));
    let parent = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let real_out = std::fs::canonicalize(parent)
        .map(|p| p.join(out.file_name().unwrap_or_default()))
        .unwrap_or_else(|_| abs(out));
    if real_out.starts_with(&real_dir) || real_dir.starts_with(&real_out) {
        return Err(Error::Usage(format!(
            "--propose {}: inside the checked folder {} (or holding it); propose into a folder \
             beside it",
            shown::path(out),
            shown::path(dir)
        )));
    }
    Ok(())
}

/// Checks `opts.check.dir`, then updates what fails (or what `opts.mode` and `opts.only`
/// pick) in place, or proposes it into `opts.propose`. `progress` hears the check's events.
pub fn update(
    opts: &UpdateOptions,
    progress: &mut dyn FnMut(CheckEvent<'_>),
) -> Result<UpdateSummary, Error> {
    let only = Only::new(&opts.only)?;
    let dir = &opts.check.dir;
    // The proposal's folder claimed before the check: one wmr must not write stops it first.
    let proposal = match &opts.propose {
        Some(out) => {
            refuse_proposal_inside(out, dir)?;
            Some(Transaction::folder(out)?)
        }
        None => None,
    };
    let report = check(&opts.check, progress)?;
    let boundary = Boundary::new(dir, opts.check.root.as_deref())?;
    let found = found::sets(&report);
    if let Some(o) = &only {
        o.refuse_unmatched(&found)?;
    }
    let mut painters = Painters::default();
    let mut changes: Vec<SetChange> = Vec::new();
    for (k, f) in found.iter().enumerate() {
        crate::interrupt::check()?;
        let Some(mut pick) = pick(f, opts.mode, only.as_ref()) else {
            continue;
        };
        let set = set::read(&boundary, &f.manifest)?;
        if let Pick::Missing(sel) = &mut pick {
            // Another frame count: the listed frames are not the run's; that is no addition.
            *sel = redraw::missing_images(&set);
            sel.retain(|r| only.as_ref().is_none_or(|o| o.image(&f.label, r)));
            if sel.is_empty() || f.frame_count {
                continue;
            }
        }
        changes.push(redraw::redraw(&set, f, &pick, &mut painters, k)?);
    }
    let new_sets = match opts.mode {
        UpdateMode::Missing if only.is_none() => new_sets(dir, &report.uncovered)?,
        _ => Vec::new(),
    };
    let mut summary = write(dir, &changes, &new_sets, proposal)?;
    summary.proposal = opts.propose.clone();
    remaining(&mut summary, &found, &changes);
    summary.uncovered = report
        .uncovered
        .iter()
        .filter(|u| !new_sets.contains(u))
        .cloned()
        .collect();
    if !summary.uncovered.is_empty() {
        summary.exit_code = worst(summary.exit_code, 1);
    }
    if opts.propose.is_some() {
        summary.exit_code = report.exit_code();
    }
    summary.checked = Some(report);
    Ok(summary)
}

/// The scenarios of `uncovered` to write new sets of into `dir`: each set's folder must not
/// exist yet (a folder of that name belongs to another set, or to no set).
fn new_sets(dir: &Path, uncovered: &[String]) -> Result<Vec<String>, Error> {
    for u in uncovered {
        let name = crate::run::load(Some(u))?.simulation.name;
        let folder = dir.join(&name);
        if std::fs::symlink_metadata(&folder).is_ok() {
            return Err(Error::Usage(format!(
                "{}: its golden set would be {}, which exists and does not draw it; give the \
                 scenario another `name` or move that folder",
                shown::text(u),
                shown::path(&folder)
            )));
        }
    }
    Ok(uncovered.to_vec())
}

/// Writes the non-empty changes: into the proposal when there is one, else each set as a
/// transaction (all claimed and staged before the first is put in place).
fn write(
    dir: &Path,
    changes: &[SetChange],
    new_sets: &[String],
    proposal: Option<Transaction>,
) -> Result<UpdateSummary, Error> {
    let mut summary = UpdateSummary::default();
    let mut golden = GoldenOptions::new(new_sets.to_vec(), dir.to_path_buf());
    let changes: Vec<&SetChange> = changes.iter().filter(|c| !c.is_empty()).collect();
    for c in &changes {
        summary.images += c.writes.len();
        summary.sets += 1;
    }
    if let Some(tx) = proposal {
        for c in &changes {
            let rel = c.dir.strip_prefix(dir).unwrap_or(Path::new(""));
            stage::propose(c, tx.path(), rel)?;
            summary.removed += c.removes.len();
        }
        if !new_sets.is_empty() {
            // Drawn into the proposal, naming their scenarios as from their place in `dir`.
            (golden.out, golden.home) = (tx.path().to_path_buf(), Some(dir.to_path_buf()));
            add_sets(&golden, dir, &mut summary)?;
        }
        crate::interrupt::check()?;
        tx.commit()?;
        return Ok(summary);
    }
    let mut staged = Vec::with_capacity(changes.len());
    for c in &changes {
        staged.push(Transaction::folder(&c.real_dir)?);
    }
    for (c, tx) in changes.iter().zip(&staged) {
        crate::interrupt::check()?;
        summary.removed += stage::in_place(c, tx.path())?;
    }
    crate::interrupt::check()?;
    for tx in staged {
        tx.commit()?;
    }
    if !new_sets.is_empty() {
        add_sets(&golden, dir, &mut summary)?;
    }
    Ok(summary)
}

/// Writes the new sets `golden` asks for (as `wmr golden` does) and counts them; their
/// folders are named as they will be in `dir`.
fn add_sets(golden: &GoldenOptions, dir: &Path, s: &mut UpdateSummary) -> Result<(), Error> {
    let written = write_sets(golden, &mut |_| {})?;
    for w in written.sets {
        s.images += w.images;
        s.sets += 1;
        let name = w.folder.file_name().unwrap_or_default();
        s.added.push(dir.join(name));
    }
    Ok(())
}

/// The check's failures that the changes leave, and the exit code they ask for (0: none).
fn remaining(s: &mut UpdateSummary, found: &[FoundSet], changes: &[SetChange]) {
    let mut code = 0u8;
    for f in found {
        let change = changes.iter().find(|c| c.label == f.label);
        for p in &f.entry.problems {
            let fixed = change.is_some_and(|c| c.fixed_set)
                && matches!(
                    p,
                    SetProblem::FrameCount { .. } | SetProblem::Version { .. }
                );
            if !fixed {
                s.remaining_problems.push((f.entry.clone(), p.clone()));
                code = worst(code, p.exit_code());
            }
        }
        for r in &f.reports {
            let rel = r
                .name
                .strip_prefix(&format!("{}/", f.label))
                .unwrap_or(&r.name);
            if !change.is_some_and(|c| c.fixed.contains(rel)) {
                s.remaining.push(r.clone());
                code = worst(code, 1);
            }
        }
    }
    s.exit_code = code;
}

/// The worse of two exit codes: 2 invalid, 3 unavailable, 1 a difference, 0.
fn worst(a: u8, b: u8) -> u8 {
    match (a, b) {
        (2, _) | (_, 2) => 2,
        (3, _) | (_, 3) => 3,
        (1, _) | (_, 1) => 1,
        _ => 0,
    }
}
