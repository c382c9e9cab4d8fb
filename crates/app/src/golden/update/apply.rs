//! `wmr check DIR --apply OUT`: a proposal folder (written by `--propose`, typically downloaded
//! from a CI artifact, so untrusted) put into the golden sets. Every manifest in it is read
//! with the manifest checks and bounds and must stay inside OUT; each set's target is its path
//! mirrored below DIR and must resolve inside DIR; every image its manifest lists comes from
//! OUT (a regular file inside its set's folder there, bounded) or, unchanged, from the set in
//! DIR, and must hash to what the manifest says; a proposal may change the images, frames and
//! hashes of an existing set, never its scenario, sizes, renderer or tolerances. Everything is
//! checked and staged before any set is put in place, each set as a transaction; PNGs the
//! applied manifest no longer lists are left out.
//!
//! Knows manifests, paths and hashes; nothing of drawing or of the check.

use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};

use super::stage::{keep_rest, link_or_copy};
use super::{MAX_DEPTH, MAX_MANIFESTS, UpdateSummary};
use crate::Error;
use crate::golden::check::trust::golden_image;
use wmr_base::infile;
use wmr_base::shown;
use wmr_output::compare::manifest::{self, Manifest, ManifestError};
use wmr_output::compare::{MAX_FILE_BYTES, load_png};
use wmr_output::output::transaction::Transaction;
use wmr_output::output::{WriteError, create_dir, write_in_staging};

/// What `wmr check DIR --apply OUT` is asked to do.
#[derive(Clone, Debug)]
pub struct ApplyOptions {
    /// The folder of the golden sets.
    pub dir: PathBuf,
    /// The proposal folder.
    pub from: PathBuf,
}

/// One set of the proposal, checked, not yet staged.
struct Proposed {
    /// The manifest in OUT (for messages), its text and what it reads as.
    path: PathBuf,
    text: String,
    manifest: Manifest,
    /// The set's target below DIR.
    target: PathBuf,
    /// Per listed image: the file in OUT that replaces it, when the proposal has one.
    sources: Vec<Option<PathBuf>>,
}

fn refused(path: &Path, key: &str, why: String) -> Error {
    Error::Manifest(ManifestError::Refused {
        path: path.to_path_buf(),
        key: key.into(),
        why,
    })
}

/// The manifest at `path` in the proposal `out` (resolved): inside it, bounded, checked.
fn read_manifest(out: &Path, path: &Path) -> Result<(String, Manifest), Error> {
    let real = infile::within(out, path).map_err(|e| {
        refused(
            path,
            "symbolic link",
            format!("leads out of the proposal folder: {e}"),
        )
    })?;
    let text = infile::read_text(&real, manifest::MAX_BYTES).map_err(|why| {
        Error::Manifest(ManifestError::Read {
            path: path.to_path_buf(),
            why: format!("the manifest {why}"),
        })
    })?;
    let m = Manifest::parse(&text, &path.display().to_string())?;
    Ok((text, m))
}

/// The target below `dir` of the set whose folder in the proposal `out` is `from`: the same
/// path below `dir`, resolving inside it (an existing folder), or a new folder whose parent
/// does.
fn target_of(dir: &Path, out: &Path, from: &Path, manifest: &Path) -> Result<PathBuf, Error> {
    let rel = from.strip_prefix(out).unwrap_or(from);
    if !rel.components().all(|c| matches!(c, Component::Normal(_))) {
        return Err(refused(
            manifest,
            "path",
            "is not below the proposal folder".into(),
        ));
    }
    let target = dir.join(rel);
    let inside = |p: &Path| {
        infile::within(dir, p).map_err(|e| {
            refused(
                manifest,
                "path",
                format!(
                    "its set's place {} is not inside {}: {e}",
                    shown::path(p),
                    shown::path(dir)
                ),
            )
        })
    };
    if std::fs::symlink_metadata(&target).is_ok() {
        return inside(&target);
    }
    let parent = target.parent().unwrap_or(dir);
    Ok(inside(parent)?.join(target.file_name().unwrap_or_default()))
}

/// A proposal changes what an update changes; the settings of an existing set stay.
fn refuse_new_settings(p: &Proposed) -> Result<(), Error> {
    let path = p.target.join(manifest::FILE);
    if std::fs::symlink_metadata(&path).is_err() {
        return Ok(());
    }
    let old = Manifest::read(&path)?;
    let (o, n) = (&old, &p.manifest);
    let changed = [
        ("scenario", o.scenario != n.scenario),
        ("render.renderer", o.render.renderer != n.render.renderer),
        ("render.size", o.render.size != n.render.size),
        ("render.plot_size", o.render.plot_size != n.render.plot_size),
        ("render.select", o.render.select != n.render.select),
        ("tolerances", o.tolerances != n.tolerances),
    ];
    match changed.iter().find(|(_, c)| *c) {
        Some((key, _)) => Err(refused(
            &p.path,
            key,
            format!(
                "differs from {}: a proposal changes a set's images, frames and hashes, not its \
                 settings (edit them in the set itself)",
                shown::path(&path)
            ),
        )),
        None => Ok(()),
    }
}

/// Reads and checks every set of the proposal `out` for `dir`.
fn plan(dir: &Path, out: &Path) -> Result<Vec<Proposed>, Error> {
    let out_real = std::fs::canonicalize(out)
        .map_err(|e| Error::Usage(format!("--apply {}: {e}", shown::path(out))))?;
    let paths = manifest::find(out, &out_real, MAX_DEPTH, MAX_MANIFESTS)?;
    let mut sets = Vec::with_capacity(paths.len());
    for path in paths {
        crate::interrupt::check()?;
        let (text, m) = read_manifest(&out_real, &path)?;
        let from = path.parent().unwrap_or(out).to_path_buf();
        let target = target_of(dir, out, &from, &path)?;
        let from_dir = infile::within(&out_real, &from).map_err(|e| {
            refused(
                &path,
                "path",
                format!("its folder leads out of the proposal: {e}"),
            )
        })?;
        // Each image: a regular file inside its set's folder in the proposal, or none there.
        let mut sources = Vec::with_capacity(m.images.len());
        for (k, i) in m.images.iter().enumerate() {
            let src = golden_image(&path, &from_dir, k, &i.path)?;
            if src.is_none() && std::fs::symlink_metadata(target.join(&i.path)).is_err() {
                return Err(refused(
                    &path,
                    &format!("image[{k}].path"),
                    format!(
                        "`{}` is neither in the proposal nor in {}",
                        shown::text(&i.path),
                        shown::path(&target)
                    ),
                ));
            }
            sources.push(src);
        }
        let p = Proposed {
            path,
            text,
            manifest: m,
            target,
            sources,
        };
        refuse_new_settings(&p)?;
        sets.push(p);
    }
    Ok(sets)
}

/// Stages set `p` in its transaction folder `staging`: what stays of the target linked, the
/// proposal's images copied (within bounds), every listed image's pixels checked against the
/// manifest, the manifest written. Returns (images copied, files left out).
fn stage(p: &Proposed, staging: &Path) -> Result<(usize, usize), Error> {
    let listed: BTreeSet<&str> = p.manifest.images.iter().map(|i| i.path.as_str()).collect();
    let mut skip: BTreeSet<String> = listed.iter().map(|s| s.to_string()).collect();
    skip.insert(manifest::FILE.into());
    let mut removed = 0;
    if p.target.is_dir() {
        let extra = crate::golden::check::set::unlisted_images(&p.target, &p.manifest, MAX_DEPTH);
        removed = extra.len();
        skip.extend(extra);
        keep_rest(&p.target, staging, &skip)?;
    }
    let mut copied = 0;
    for (k, (i, src)) in p.manifest.images.iter().zip(&p.sources).enumerate() {
        crate::interrupt::check()?;
        let to = staging.join(&i.path);
        create_dir(to.parent().unwrap_or(staging))?;
        let key = format!("image[{k}].path");
        if let Some(src) = src {
            // Read once, within bounds; the copy in the staging folder is what is checked.
            let bytes = infile::read_bytes(src, MAX_FILE_BYTES).map_err(|why| {
                refused(&p.path, &key, format!("`{}` {why}", shown::text(&i.path)))
            })?;
            std::fs::write(&to, bytes).map_err(|e| Error::Write(WriteError::new(&to, e)))?;
            copied += 1;
        } else {
            // Unchanged: from the set itself, through the check's own checks of an image.
            let tm = p.target.join(manifest::FILE);
            let real = golden_image(&tm, &p.target, k, &i.path)?.ok_or_else(|| {
                refused(&p.path, &key, format!("`{}` is gone", shown::text(&i.path)))
            })?;
            link_or_copy(&real, &to)?;
        }
        let (img, _) = load_png(&to)?;
        if manifest::pixel_hash(&img) != i.sha256 {
            let whose = if src.is_some() {
                "the proposal's"
            } else {
                "the set's unchanged"
            };
            return Err(refused(
                &p.path,
                &format!("image[{k}].sha256"),
                format!(
                    "{whose} `{}` does not have the pixels the proposal lists (a proposal made \
                     for other golden images, or altered)",
                    shown::text(&i.path)
                ),
            ));
        }
    }
    write_in_staging(&staging.join(manifest::FILE), |w| {
        w.write_all(p.text.as_bytes())
    })?;
    Ok((copied, removed))
}

/// Applies the proposal `opts.from` to the golden sets in `opts.dir`: every set checked and
/// staged before the first is put in place.
pub fn apply(opts: &ApplyOptions) -> Result<UpdateSummary, Error> {
    for (flag, p) in [("DIR", &opts.dir), ("--apply", &opts.from)] {
        if !p.is_dir() {
            return Err(Error::Usage(format!(
                "{flag} {}: no such folder",
                shown::path(p)
            )));
        }
    }
    crate::interrupt::install();
    let sets = plan(&opts.dir, &opts.from)?;
    let mut staged = Vec::with_capacity(sets.len());
    for p in &sets {
        staged.push(Transaction::folder(&p.target)?);
    }
    let mut summary = UpdateSummary::default();
    for (p, tx) in sets.iter().zip(&staged) {
        let (copied, removed) = stage(p, tx.path())?;
        summary.images += copied;
        summary.removed += removed;
        summary.sets += 1;
    }
    crate::interrupt::check()?;
    for tx in staged {
        tx.commit()?;
    }
    Ok(summary)
}
