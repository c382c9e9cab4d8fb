//! What a check found, in the terms an update needs: per set, its manifest, the images the
//! check named and which of them failed, and what fails the set as a whole (a frame count, a
//! version) or keeps it from being updated (an invalid or unavailable set, an orphaned one);
//! and the `--only` patterns, which pick sets by label and images by name.
//!
//! Reads only the check's report; knows nothing of drawing.

use std::collections::BTreeSet;
use std::path::PathBuf;

use globset::{GlobBuilder, GlobMatcher};

use crate::Error;
use wmr_base::shown;
use wmr_output::compare::ImageReport;
use wmr_output::compare::check_report::{CheckReport, SetProblem, SetReport};

/// One golden set as the check found it.
#[derive(Clone, Debug)]
pub struct FoundSet {
    /// The check's entry of the set.
    pub entry: SetReport,
    /// Its label and manifest, as found.
    pub label: String,
    pub manifest: PathBuf,
    /// Every image the check named, relative to the set's folder, and those that failed.
    pub images: BTreeSet<String>,
    pub failing: BTreeSet<String>,
    /// The run draws another number of frames than the set was made from.
    pub frame_count: bool,
    /// Made by another wmr version, and a failure (`--strict-version`).
    pub version: bool,
    /// Whether the set cannot be updated (invalid, unavailable, orphaned).
    pub blocked: bool,
    /// The check's reports of this set's failing images (what is still failing when the
    /// update leaves them).
    pub reports: Vec<ImageReport>,
}

impl FoundSet {
    /// Whether the check failed the set: an image, or the set as a whole.
    pub fn failed(&self) -> bool {
        !self.failing.is_empty() || !self.entry.problems.is_empty()
    }
}

/// The sets of a check's report, in its order.
pub fn sets(r: &CheckReport) -> Vec<FoundSet> {
    r.sets
        .iter()
        .map(|s| {
            let prefix = format!("{}/", s.label);
            let mut f = FoundSet {
                entry: s.clone(),
                label: s.label.clone(),
                manifest: PathBuf::from(&s.manifest),
                images: BTreeSet::new(),
                failing: BTreeSet::new(),
                frame_count: false,
                version: false,
                blocked: false,
                reports: Vec::new(),
            };
            for p in &s.problems {
                match p {
                    SetProblem::FrameCount { .. } => f.frame_count = true,
                    SetProblem::Version { .. } => f.version = true,
                    SetProblem::Invalid { .. }
                    | SetProblem::Unavailable { .. }
                    | SetProblem::Orphaned { .. } => f.blocked = true,
                }
            }
            for i in s.images(&r.report) {
                let rel = i.name.strip_prefix(&prefix).unwrap_or(&i.name).to_string();
                if !i.passed {
                    f.failing.insert(rel.clone());
                    f.reports.push(i.clone());
                }
                f.images.insert(rel);
            }
            f
        })
        .collect()
}

/// The `--only` patterns: set labels or image names (`SET/frames/frame_0000.png`), globs
/// allowed (`*` stays within a folder, `**` crosses folders).
pub struct Only {
    globs: Vec<(String, GlobMatcher)>,
}

impl Only {
    /// The patterns, each a glob; a bad glob is a usage error naming it. `None` for none.
    pub fn new(patterns: &[String]) -> Result<Option<Only>, Error> {
        if patterns.is_empty() {
            return Ok(None);
        }
        let mut globs = Vec::with_capacity(patterns.len());
        for p in patterns {
            let p = p.trim().trim_end_matches('/');
            let g = GlobBuilder::new(p)
                .literal_separator(true)
                .build()
                .map_err(|e| {
                    Error::Usage(format!("--only `{}`: not a pattern: {e}", shown::text(p)))
                })?;
            globs.push((p.to_string(), g.compile_matcher()));
        }
        Ok(Some(Only { globs }))
    }

    /// Whether a pattern names the set `label` as a whole.
    pub fn set(&self, label: &str) -> bool {
        self.globs.iter().any(|(_, g)| g.is_match(label))
    }

    /// Whether a pattern names image `rel` of set `label` (or the whole set).
    pub fn image(&self, label: &str, rel: &str) -> bool {
        let name = format!("{label}/{rel}");
        self.set(label) || self.globs.iter().any(|(_, g)| g.is_match(&name))
    }

    /// Refuses the patterns that name nothing the check found (a usage error naming them).
    pub fn refuse_unmatched(&self, sets: &[FoundSet]) -> Result<(), Error> {
        let unmatched: Vec<String> = self
            .globs
            .iter()
            .filter(|(_, g)| {
                !sets.iter().any(|s| {
                    g.is_match(&s.label)
                        || s.images
                            .iter()
                            .any(|r| g.is_match(format!("{}/{r}", s.label)))
                })
            })
            .map(|(p, _)| format!("`{}`", shown::text(p)))
            .collect();
        if unmatched.is_empty() {
            return Ok(());
        }
        Err(Error::Usage(format!(
            "--only {}: no golden set or image of this name (a set is named by its folder \
             below the checked one, an image as SET/frames/frame_0000.png)",
            unmatched.join(", ")
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wmr_output::compare::{Report, Tolerances};

    fn image(name: &str, passed: bool) -> ImageReport {
        ImageReport {
            passed,
            ..ImageReport::unmeasured(name.into())
        }
    }

    fn entry(label: &str, first_image: usize, problems: Vec<SetProblem>) -> SetReport {
        SetReport {
            label: label.into(),
            manifest: format!("g/{label}/golden.toml"),
            scenario: None,
            scenario_resolved: None,
            made_by: None,
            problems,
            notes: Vec::new(),
            first_image,
            image_count: 1,
        }
    }

    #[test]
    fn sets_and_patterns_of_a_report() {
        let images = vec![
            image("a/frames/frame_0000.png", true),
            image("a/b/frames/frame_0000.png", false),
        ];
        let r = CheckReport {
            report: Report {
                expected: "g".into(),
                actual: "drawn again".into(),
                tolerances: Tolerances::default(),
                passed: false,
                images,
                missing_in_actual: Vec::new(),
                missing_in_expected: Vec::new(),
            },
            sets: vec![
                entry("a", 0, Vec::new()),
                entry(
                    "a/b",
                    1,
                    vec![SetProblem::FrameCount {
                        drawn: 3,
                        golden: 2,
                    }],
                ),
            ],
            uncovered: Vec::new(),
            wmr_version: "0".into(),
        };
        let sets = sets(&r);
        assert!(!sets[0].failed() && sets[0].images.len() == 1);
        assert!(sets[1].frame_count && sets[1].failing.contains("frames/frame_0000.png"));
        assert_eq!(sets[1].manifest, PathBuf::from("g/a/b/golden.toml"));
        let only = Only::new(&["a/b/frames/*".into()]).unwrap().unwrap();
        assert!(only.image("a/b", "frames/frame_0000.png") && !only.set("a/b"));
        assert!(only.refuse_unmatched(&sets).is_ok());
        let only = Only::new(&["a".into(), "c*".into()]).unwrap().unwrap();
        let e = only.refuse_unmatched(&sets).unwrap_err().to_string();
        assert!(e.contains("`c*`") && !e.contains("`a`"), "{e}");
        // `*` does not cross folders: `a*` names set `a`, not the images of `a/b`.
        let only = Only::new(&["a*".into()]).unwrap().unwrap();
        assert!(only.set("a") && !only.set("a/b"));
    }
}
