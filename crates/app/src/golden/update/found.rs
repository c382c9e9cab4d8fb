//! What a check found, in the terms an update needs: per set, its manifest, the images the
//! check named and which of them failed, and what fails the set as a whole (a frame count, a
//! version) or keeps it from being updated (an invalid or unavailable set, an orphaned one);
//! and the `--only` patterns, which pick sets by label and images by name.
//!
//! Reads only the check's report and the manifests' places; knows nothing of drawing.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use globset::{GlobBuilder, GlobMatcher};

use crate::Error;
use wmr_base::shown;
use wmr_output::compare::ImageReport;

/// One golden set as the check found it.
#[derive(Clone, Debug, Default)]
pub struct FoundSet {
    /// The set's folder below the checked one (as the check names it).
    pub label: String,
    /// Its manifest, as found.
    pub manifest: PathBuf,
    /// Every image the check named, relative to the set's folder, and those that failed.
    pub images: BTreeSet<String>,
    pub failing: BTreeSet<String>,
    /// The run draws another number of frames than the set was made from.
    pub frame_count: bool,
    /// Made by another wmr version, and a failure (`--strict-version`).
    pub version: bool,
    /// Why the set cannot be updated (invalid, unavailable, orphaned), and the exit code it
    /// keeps asking for.
    pub blocked: Option<(u8, String)>,
    /// The check's reports of this set's failing images (what is still failing when the
    /// update leaves them).
    pub reports: Vec<ImageReport>,
}

impl FoundSet {
    /// Whether the check failed the set: an image, or the set as a whole.
    pub fn failed(&self) -> bool {
        !self.failing.is_empty() || self.frame_count || self.version || self.blocked.is_some()
    }
}

/// The label the check gives the set whose manifest is `manifest` under `dir`: the set's
/// folder below `dir`, or the folder's own path when the set is `dir` itself.
pub fn label(dir: &Path, manifest: &Path) -> String {
    let folder = manifest.parent().unwrap_or(Path::new("."));
    folder
        .strip_prefix(dir)
        .ok()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(folder)
        .to_string_lossy()
        .replace('\\', "/")
}

/// The sets of a check's image reports (names `LABEL/REL`, a set-level failure named
/// `LABEL`), given the manifests the check found under `dir`.
pub fn from_images(dir: &Path, manifests: &[PathBuf], images: &[ImageReport]) -> Vec<FoundSet> {
    let mut sets: Vec<FoundSet> = manifests
        .iter()
        .map(|m| FoundSet {
            label: label(dir, m),
            manifest: m.clone(),
            ..FoundSet::default()
        })
        .collect();
    for i in images {
        // The longest label the name starts with: sets may nest.
        let best = sets
            .iter()
            .enumerate()
            .filter(|(_, s)| {
                i.name == s.label
                    || i.name
                        .strip_prefix(s.label.as_str())
                        .is_some_and(|r| r.starts_with('/'))
            })
            .max_by_key(|(_, s)| s.label.len())
            .map(|(k, _)| k);
        let Some(k) = best else { continue };
        let s = &mut sets[k];
        if i.name == s.label {
            // The one set-level failure a check reports as an image: the frame count.
            s.frame_count |= !i.passed;
        } else {
            let rel = i.name[s.label.len() + 1..].to_string();
            if !i.passed {
                s.failing.insert(rel.clone());
            }
            s.images.insert(rel);
        }
        if !i.passed {
            s.reports.push(i.clone());
        }
    }
    sets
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

    fn report(name: &str, passed: bool) -> ImageReport {
        ImageReport {
            name: name.into(),
            passed,
            failures: Vec::new(),
            width: 0,
            height: 0,
            max_channel_diff: 0,
            diff_pixels: 0,
            diff_ratio: 0.0,
            aa_pixels: 0,
            flip_mean: None,
            flip_percentiles: Vec::new(),
            notes: Vec::new(),
            diff_image: None,
            strip_image: None,
            masked: Vec::new(),
            masked_pixels: 0,
        }
    }

    #[test]
    fn images_go_to_the_longest_label_and_patterns_must_match() {
        let dir = Path::new("g");
        let m = [
            PathBuf::from("g/a/golden.toml"),
            PathBuf::from("g/a/b/golden.toml"),
        ];
        let images = [
            report("a/frames/frame_0000.png", true),
            report("a/b/frames/frame_0000.png", false),
            report("a/b", false),
        ];
        let sets = from_images(dir, &m, &images);
        assert_eq!(sets[0].label, "a");
        assert!(!sets[0].failed() && sets[0].images.len() == 1);
        assert!(sets[1].frame_count && sets[1].failing.contains("frames/frame_0000.png"));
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
