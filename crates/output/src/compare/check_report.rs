//! The report of `wmr check`: every compared image of every golden set (one [`Report`], image
//! names `SET/frames/...`), and one entry per set for what is not an image: a set that could
//! not be checked, a frame count that differs, an orphaned set, another wmr version, the notes.
//! Scenarios that have no set (`--scenarios`) are listed apart. Counts are kept apart too, so
//! that "2 of 72 images differ" counts images only.
//!
//! Plain data, serialized as the JSON report; the words are in [`counts_line`]. Knows nothing
//! of scenarios or renderers beyond their names.

use std::fmt::Write as _;

use serde::Serialize;

use super::Report;

/// `wmr check`'s whole report.
#[derive(Clone, Debug, Serialize)]
pub struct CheckReport {
    /// Every image compared, of every set, in set order; `report.passed` is [`Self::passed`].
    pub report: Report,
    /// One entry per manifest found, in the order checked.
    pub sets: Vec<SetReport>,
    /// Scenario files matched by `--scenarios` that no golden set draws (as matched).
    pub uncovered: Vec<String>,
    /// The wmr version that checked.
    pub wmr_version: String,
}

/// One golden set as checked.
#[derive(Clone, Debug, Serialize)]
pub struct SetReport {
    /// The set's folder below the checked one (`.` style labels never: the folder's path).
    pub label: String,
    /// The manifest's path, as found.
    pub manifest: String,
    /// The scenario as the manifest writes it, and as resolved (a file's path; `None` for a
    /// built-in name or when the manifest could not be read).
    pub scenario: Option<String>,
    pub scenario_resolved: Option<String>,
    /// The wmr version the manifest says made the set.
    pub made_by: Option<String>,
    /// What is wrong with the set beyond its images (empty: only its images decide).
    pub problems: Vec<SetProblem>,
    /// Notes that do not fail the set (another adapter drew; another wmr version made it).
    pub notes: Vec<String>,
    /// This set's images are `report.images[first_image..first_image + image_count]`.
    pub first_image: usize,
    pub image_count: usize,
}

/// A set-level finding.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SetProblem {
    /// The manifest or its scenario is missing or invalid (bad input: exit 2). The message
    /// names the manifest, the scenario as written and as resolved, and the located error.
    Invalid { message: String },
    /// The check could not be made for this set (no GPU for a GPU set: exit 3).
    Unavailable { message: String },
    /// The run draws another number of frames than the set was made from (exit 1).
    FrameCount { drawn: usize, golden: usize },
    /// The set's scenario file is gone (exit 2, as a set that cannot be read): delete the set
    /// or restore the scenario.
    Orphaned { message: String },
    /// Made by another wmr version, a failure with `--strict-version` (exit 1); without it,
    /// the same fact is a note.
    Version { made: String, running: String },
}

impl SetProblem {
    /// The exit code this finding asks for: 2 invalid or orphaned, 3 unavailable, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Invalid { .. } | Self::Orphaned { .. } => 2,
            Self::Unavailable { .. } => 3,
            _ => 1,
        }
    }

    /// The finding in words, without the set's label.
    pub fn words(&self) -> String {
        match self {
            Self::Invalid { message } | Self::Unavailable { message } => message.clone(),
            Self::Orphaned { message } => format!("orphaned: {message}"),
            Self::FrameCount { drawn, golden } => {
                format!("the run draws {drawn} frames, the golden set was made from {golden}")
            }
            Self::Version { made, running } => {
                format!("made by wmr {made}, checked by wmr {running} (--strict-version)")
            }
        }
    }
}

impl SetReport {
    /// Whether the set passed: no problem and every image of it passed.
    pub fn passed(&self, r: &Report) -> bool {
        self.problems.is_empty() && self.images(r).iter().all(|i| i.passed)
    }

    /// This set's image reports.
    pub fn images<'a>(&self, r: &'a Report) -> &'a [super::ImageReport] {
        let end = (self.first_image + self.image_count).min(r.images.len());
        &r.images[self.first_image.min(end)..end]
    }
}

impl CheckReport {
    /// Whether everything passed: every image, every set, every scenario covered.
    pub fn passed(&self) -> bool {
        self.report.images.iter().all(|i| i.passed)
            && self.sets.iter().all(|s| s.problems.is_empty())
            && self.uncovered.is_empty()
    }

    /// The exit code of the check: the worst finding (2 invalid, 3 unavailable, 1 a
    /// difference), 0 when everything passed.
    pub fn exit_code(&self) -> u8 {
        let worst = |a: u8, b: u8| match (a, b) {
            (2, _) | (_, 2) => 2,
            (3, _) | (_, 3) => 3,
            (1, _) | (_, 1) => 1,
            _ => 0,
        };
        let mut code = if self.passed() { 0 } else { 1 };
        for p in self.sets.iter().flat_map(|s| &s.problems) {
            code = worst(code, p.exit_code());
        }
        code
    }

    /// How many sets have a problem of each kind, in the order [`counts_line`] says them.
    fn problem_count(&self, pred: fn(&SetProblem) -> bool) -> usize {
        self.sets
            .iter()
            .filter(|s| s.problems.iter().any(pred))
            .count()
    }
}

/// A kind of set-level finding: which problems are of it, and its words for one set and many.
type ProblemKind = (fn(&SetProblem) -> bool, &'static str, &'static str);

/// `2 of 72 images differ in 1 of 10 sets; 1 set draws a different number of frames; 1 set
/// could not be checked`, or `all 72 images match in 10 sets`: images and sets counted apart.
pub fn counts_line(c: &CheckReport) -> String {
    let images = &c.report.images;
    let failing = images.iter().filter(|i| !i.passed).count();
    let sets = c.sets.len();
    let failing_sets = c
        .sets
        .iter()
        .filter(|s| s.images(&c.report).iter().any(|i| !i.passed))
        .count();
    let plural = |n: usize, one: &str, many: &str| {
        if n == 1 {
            format!("{n} {one}")
        } else {
            format!("{n} {many}")
        }
    };
    let mut s = if images.is_empty() {
        format!("no image compared in {}", plural(sets, "set", "sets"))
    } else if failing == 0 {
        format!(
            "all {} match in {}",
            plural(images.len(), "image", "images"),
            plural(sets, "set", "sets")
        )
    } else {
        format!(
            "{failing} of {} differ in {failing_sets} of {}",
            plural(images.len(), "image", "images"),
            plural(sets, "set", "sets")
        )
    };
    let kinds: [ProblemKind; 5] = [
        (
            |p| matches!(p, SetProblem::FrameCount { .. }),
            "set draws a different number of frames",
            "sets draw a different number of frames",
        ),
        (
            |p| matches!(p, SetProblem::Version { .. }),
            "set was made by another wmr version",
            "sets were made by another wmr version",
        ),
        (
            |p| matches!(p, SetProblem::Orphaned { .. }),
            "set is orphaned (its scenario is gone)",
            "sets are orphaned (their scenarios are gone)",
        ),
        (
            |p| matches!(p, SetProblem::Invalid { .. }),
            "set could not be checked",
            "sets could not be checked",
        ),
        (
            |p| matches!(p, SetProblem::Unavailable { .. }),
            "set could not be drawn here",
            "sets could not be drawn here",
        ),
    ];
    for (pred, one, many) in kinds {
        let n = c.problem_count(pred);
        if n > 0 {
            let _ = write!(s, "; {}", plural(n, one, many));
        }
    }
    if !c.uncovered.is_empty() {
        let _ = write!(
            s,
            "; {}",
            plural(
                c.uncovered.len(),
                "scenario has no golden set",
                "scenarios have no golden set"
            )
        );
    }
    s
}
