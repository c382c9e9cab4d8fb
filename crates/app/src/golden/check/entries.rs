//! A golden set's entry in the check's report ([`SetReport`]): its label, its manifest, its
//! scenario as written and as resolved, and what makes a set fail that is not one of its
//! images: a manifest or scenario that cannot be read (an error entry, so that the other sets
//! are still checked), a scenario file that is gone (an orphaned set), another wmr version.
//!
//! Resolution here is lexical and only describes: reading stays with the trust boundary
//! ([`super::trust`]), so nothing here opens a file a manifest names.

use std::path::{Component, Path, PathBuf};

use crate::Error;
use wmr_base::shown;
use wmr_output::compare::check_report::{SetProblem, SetReport};
use wmr_output::compare::manifest::{Manifest, ManifestError};

/// The version of this wmr, which a manifest's `wmr_version` is compared with.
pub const RUNNING_VERSION: &str = env!("CARGO_PKG_VERSION");

/// The label of the set whose manifest is `path`: its folder below the checked folder `dir`
/// (the folder itself when the manifest sits in `dir`).
pub fn label(dir: &Path, path: &Path) -> String {
    let set = path.parent().unwrap_or(Path::new("."));
    set.strip_prefix(dir)
        .ok()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(set)
        .to_string_lossy()
        .replace('\\', "/")
}

/// `p` made absolute and rid of `.` and `..` lexically, then shown relative to the working
/// folder when it lies below it.
pub fn resolved_for_display(p: &Path) -> PathBuf {
    let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    match std::env::current_dir() {
        Ok(cwd) => out
            .strip_prefix(&cwd)
            .map_or(out.clone(), Path::to_path_buf),
        Err(_) => out,
    }
}

/// The scenario file manifest `m` at `path` names, lexically (`None`: a built-in name). The
/// same rule as the trust boundary's: a plain name that is no file in the set's folder is a
/// built-in.
pub fn scenario_file(path: &Path, m: &Manifest) -> Option<PathBuf> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = m.scenario.as_str();
    let mut parts = Path::new(name).components();
    let plain = matches!(
        (parts.next(), parts.next()),
        (Some(Component::Normal(_)), None)
    ) && !name.contains(['/', '\\']);
    let file = dir.join(name);
    if plain && std::fs::symlink_metadata(&file).is_err() {
        return None;
    }
    Some(file)
}

/// The entry of the set whose manifest `m` at `path` reads, before it is checked: no
/// problems yet, no images.
pub fn describe(dir: &Path, path: &Path, m: Option<&Manifest>) -> SetReport {
    SetReport {
        label: label(dir, path),
        manifest: path.display().to_string(),
        scenario: m.map(|m| m.scenario.clone()),
        scenario_resolved: m
            .and_then(|m| scenario_file(path, m))
            .map(|f| resolved_for_display(&f).display().to_string()),
        made_by: m.map(|m| m.wmr_version.clone()),
        problems: Vec::new(),
        notes: Vec::new(),
        first_image: 0,
        image_count: 0,
    }
}

/// The entry of a set that could not be read (`e`): an orphaned set when its manifest reads
/// and names a scenario file that does not exist, else an error entry naming the manifest,
/// the scenario as written and as resolved, and the error (with its line and key).
pub fn unreadable(dir: &Path, path: &Path, m: Option<&Manifest>, e: &Error) -> SetReport {
    let mut entry = describe(dir, path, m);
    let shown_manifest = shown::path(path);
    let scenario = match (&entry.scenario, &entry.scenario_resolved) {
        (Some(w), Some(r)) => format!(
            "key `scenario`: `{}` (resolved: {})",
            shown::text(w),
            shown::text(r)
        ),
        (Some(w), None) => format!("key `scenario`: `{}`", shown::text(w)),
        _ => String::new(),
    };
    let gone = m
        .and_then(|m| scenario_file(path, m))
        .is_some_and(|f| std::fs::symlink_metadata(f).is_err());
    let problem = if gone {
        SetProblem::Orphaned {
            message: format!(
                "{shown_manifest}: {scenario} does not exist; restore it, or delete the set"
            ),
        }
    } else {
        let message = match e {
            // Already located in the manifest: named once.
            Error::Manifest(ManifestError::Refused { key, why, .. }) => {
                format!("{shown_manifest}: key `{key}`: {why}")
            }
            // The manifest reads; its scenario does not (its error has the scenario file's
            // line and key).
            other if m.is_some() => format!("{shown_manifest}: {scenario}: {}", words(other)),
            other => words(other),
        };
        problem_of_code(e.exit_code(), message)
    };
    entry.problems.push(problem);
    entry
}

/// An error and its causes in words, as the command line prints them.
pub fn words(e: &Error) -> String {
    let mut s = e.to_string();
    let mut cause = std::error::Error::source(e);
    while let Some(c) = cause {
        let next = c.to_string();
        if !s.ends_with(&next) {
            s.push_str(": ");
            s.push_str(&next);
        }
        cause = c.source();
    }
    s
}

/// The problem a set's error makes: invalid input (exit 2) or a check that could not be
/// made here (any other failure: the set is not compared, the others still are).
pub fn problem_of_code(code: i32, message: String) -> SetProblem {
    if code == 2 {
        SetProblem::Invalid { message }
    } else {
        SetProblem::Unavailable { message }
    }
}

/// The problem of an error met while a readable set was drawn or compared (the set's label
/// is the entry's, not repeated in the words).
pub fn problem_of(e: &Error) -> SetProblem {
    problem_of_code(e.exit_code(), words(e))
}

/// Another wmr version made the set: a problem with `strict`, else a note.
pub fn version(entry: &mut SetReport, strict: bool) {
    let Some(made) = entry.made_by.clone().filter(|v| v != RUNNING_VERSION) else {
        return;
    };
    if strict {
        entry.problems.push(SetProblem::Version {
            made,
            running: RUNNING_VERSION.into(),
        });
    } else {
        entry.notes.push(format!(
            "{}: made by wmr {}, checked by wmr {RUNNING_VERSION} (`--strict-version` fails it)",
            shown::text(&entry.label),
            shown::text(&made)
        ));
    }
}

/// Reads the manifest alone, to describe a set whose whole reading failed (`None` when the
/// manifest itself is what failed).
pub fn manifest_alone(b: &super::trust::Boundary, path: &Path) -> Option<Manifest> {
    if std::fs::symlink_metadata(path).is_err() {
        return None;
    }
    b.manifest(path).ok()
}
