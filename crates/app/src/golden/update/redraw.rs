//! One golden set drawn again for an update, and what changes in it: the images to write
//! (failing, missing, or new frames after the run's frame count changed), the files to remove
//! (PNGs the new manifest does not list), and the new manifest, with every setting the old one
//! had kept (sizes, renderer, tolerances, hand edits) and only the hashes, frames, frame count,
//! stride, adapter and version changed where they did.
//!
//! Decides and draws; writes nothing outside its scratch folder ([`super::stage`] writes).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use super::found::FoundSet;
use super::{MAX_DEPTH, Painters};
use crate::Error;
use crate::golden::check::apply_manifest;
use crate::golden::check::set::{Set, unlisted_images};
use crate::golden::settings::frames_for;
use crate::golden::{Scratch, file_hash, frame_count, scratch_options};
use crate::run::{RunOutcome, simulate, write as write_run_outcome};
use wmr_output::compare::manifest::{self, ImageRecord, Manifest};
use wmr_output::output::frames::frame_name;

/// What of a set an update changes.
#[derive(Clone, Debug)]
pub enum Pick {
    /// Everything that fails: its failing and missing images, its frame count (frames
    /// selected again), its stride and version, the PNGs it no longer lists.
    Whole,
    /// Only these failing images (paths relative to the set); an unlisted one is removed.
    Images(BTreeSet<String>),
    /// Only these listed images, missing from the folder, drawn.
    Missing(BTreeSet<String>),
}

/// A set's change, drawn and decided, not yet written.
pub struct SetChange {
    pub label: String,
    /// The set's folder: as found, and resolved (the folder a transaction replaces).
    pub dir: PathBuf,
    pub real_dir: PathBuf,
    /// The manifest's text as it was, and the new text when it changes.
    pub old_text: String,
    pub new_text: Option<String>,
    /// Images to write: path relative to the set, and the drawn file.
    pub writes: Vec<(String, PathBuf)>,
    /// Files of the set to remove, relative.
    pub removes: Vec<String>,
    /// The failing images now in place (written or removed), and whether the set-level
    /// failures (frame count, version) are.
    pub fixed: BTreeSet<String>,
    pub fixed_set: bool,
    /// Holds the drawn files until they are written.
    _scratch: Scratch,
}

impl SetChange {
    /// Whether nothing of the set changes.
    pub fn is_empty(&self) -> bool {
        self.writes.is_empty() && self.removes.is_empty() && self.new_text.is_none()
    }
}

/// Whether `rel` exists in the set's folder `dir` (a link counts: the check refuses it).
fn present(dir: &Path, rel: &str) -> bool {
    std::fs::symlink_metadata(dir.join(rel)).is_ok()
}

/// The listed images of `set` missing from its folder.
pub fn missing_images(set: &Set) -> BTreeSet<String> {
    let dir = set.path.parent().unwrap_or(Path::new("."));
    set.manifest
        .images
        .iter()
        .filter(|i| !present(dir, &i.path))
        .map(|i| i.path.clone())
        .collect()
}

/// Draws `set` again with its manifest's settings (the frames selected again when `whole` and
/// the run now draws another number of them): the outcome, the frame count and the frames.
fn draw(
    set: &Set,
    whole: bool,
    painters: &mut Painters,
    scratch: &Path,
) -> Result<(RunOutcome, usize, Vec<usize>), Error> {
    let m = &set.manifest;
    let painter = painters.get(&m.render.renderer)?;
    let mut scenario = set.scenario.clone();
    apply_manifest(&mut scenario, m);
    let run = simulate(&mut scenario, &scratch_options(scratch, Vec::new()))?;
    let n = frame_count(run.trajectory.len(), scenario.render.stride);
    let frames = if whole {
        frames_for(&m.render, n)
    } else {
        m.render.frames.clone()
    };
    let opts = scratch_options(scratch, frames.clone());
    let outcome = write_run_outcome(scenario, run, &opts, Some(painter))?;
    Ok((outcome, n, frames))
}

/// Reads the manifest's text again for the edit; it must still read as the set read.
fn manifest_text(set: &Set) -> Result<String, Error> {
    let file = set.path.display().to_string();
    let text = wmr_base::infile::read_text(&set.path, manifest::MAX_BYTES).map_err(|why| {
        Error::Manifest(manifest::ManifestError::Read {
            path: set.path.clone(),
            why: format!("the manifest {why}"),
        })
    })?;
    if Manifest::parse(&text, &file).ok().as_ref() != Some(&set.manifest) {
        return Err(Error::Usage(format!(
            "{}: the manifest changed while the set was updated; run the update again",
            wmr_base::shown::path(&set.path)
        )));
    }
    Ok(text)
}

/// The paths the new manifest lists, in order: for a whole set whose frames changed, the new
/// frames then the other listed images; otherwise the listed images, less those the run no
/// longer draws when they are picked.
fn new_paths(
    m: &Manifest,
    pick: &Pick,
    (n, frames): (usize, &[usize]),
    drawn: &dyn Fn(&str) -> bool,
) -> Vec<String> {
    let listed = m.images.iter().map(|i| i.path.clone());
    match pick {
        Pick::Whole if n != m.render.frame_count || frames != m.render.frames.as_slice() => frames
            .iter()
            .map(|&i| format!("frames/{}", frame_name(i, n)))
            .chain(listed.filter(|p| !p.starts_with("frames/") && drawn(p)))
            .collect(),
        Pick::Whole => listed.filter(|p| drawn(p)).collect(),
        Pick::Images(sel) => listed.filter(|p| !sel.contains(p) || drawn(p)).collect(),
        Pick::Missing(_) => listed.collect(),
    }
}

/// Draws `set` again and decides what `pick` changes in it; `found` is what the check said
/// of it, `k` numbers its scratch folder.
pub fn redraw(
    set: &Set,
    found: &FoundSet,
    pick: &Pick,
    painters: &mut Painters,
    k: usize,
) -> Result<SetChange, Error> {
    let old = &set.manifest;
    let dir = set.path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let old_text = manifest_text(set)?;
    let whole = matches!(pick, Pick::Whole);
    let scratch = Scratch::new(k);
    let (outcome, n, frames) = draw(set, whole, painters, &scratch.0)?;
    let out = outcome.out_dir.clone();
    let drawn = |rel: &str| out.join(rel).is_file();
    let paths = new_paths(old, pick, (n, &frames), &drawn);
    let mut new = old.clone();
    let mut writes = Vec::new();
    let mut fixed = BTreeSet::new();
    new.images = Vec::with_capacity(paths.len());
    for rel in paths {
        let listed = old.images.iter().find(|i| i.path == rel);
        let rewrite = match pick {
            Pick::Whole => listed.is_none() || !present(&dir, &rel) || found.failing.contains(&rel),
            Pick::Images(sel) => sel.contains(&rel),
            Pick::Missing(sel) => sel.contains(&rel),
        } && drawn(&rel);
        let sha256 = match (rewrite, listed) {
            (false, Some(i)) => i.sha256.clone(),
            (false, None) => continue,
            (true, _) => {
                let from = out.join(&rel);
                let h = file_hash(&from)?;
                writes.push((rel.clone(), from));
                fixed.insert(rel.clone());
                h
            }
        };
        new.images.push(ImageRecord { path: rel, sha256 });
    }
    if whole {
        new.render.frame_count = n;
        new.render.frames = frames;
        new.render.stride = outcome.scenario.render.stride;
        if found.version {
            new.wmr_version = env!("CARGO_PKG_VERSION").into();
        }
    }
    if new.render.renderer == "gpu"
        && !writes.is_empty()
        && let Some(adapter) = outcome.renderer.clone()
    {
        new.render.adapter = adapter;
    }
    let listed: BTreeSet<&str> = new.images.iter().map(|i| i.path.as_str()).collect();
    let removes: Vec<String> = match pick {
        Pick::Whole => unlisted_images(&dir, &new, MAX_DEPTH),
        Pick::Images(sel) => sel
            .iter()
            .filter(|r| !listed.contains(r.as_str()) && present(&dir, r))
            .cloned()
            .collect(),
        Pick::Missing(_) => Vec::new(),
    };
    fixed.extend(removes.iter().cloned());
    // A picked image the new manifest no longer lists is in place once its file is gone.
    if let Pick::Images(sel) = pick {
        fixed.extend(sel.iter().filter(|r| !listed.contains(r.as_str())).cloned());
    }
    let new_text = if &new == old {
        None
    } else {
        let file = set.path.display().to_string();
        Some(super::edit::rewrite(&old_text, old, &new, &file)?)
    };
    let real_dir = std::fs::canonicalize(&dir)
        .map_err(|e| Error::Write(wmr_output::output::WriteError::new(&dir, e)))?;
    Ok(SetChange {
        label: found.label.clone(),
        dir,
        real_dir,
        old_text,
        new_text,
        writes,
        removes,
        fixed,
        fixed_set: whole,
        _scratch: scratch,
    })
}
