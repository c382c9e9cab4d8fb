//! Writing a set's change: in place, as a transaction of the set's folder whose staging folder
//! holds hard links to every file that stays (so unchanged images keep their bytes, inode and
//! modification time; a copy with the time kept where links cannot be made), the new images
//! and the new manifest; or into a proposal folder, the changed images and the manifest at
//! their paths mirrored below the checked folder.
//!
//! Moves and links files; decides nothing about what changes.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use super::MAX_DEPTH;
use super::redraw::SetChange;
use crate::Error;
use wmr_output::compare::manifest::{self, is_wmr_scratch};
use wmr_output::output::transaction::MARKER;
use wmr_output::output::{WriteError, create_dir, write_in_staging};

fn write_err(p: &Path, e: std::io::Error) -> Error {
    Error::Write(WriteError::new(p, e))
}

/// Links `from` at `to` (a new name of the same file), else copies it keeping its time.
pub fn link_or_copy(from: &Path, to: &Path) -> Result<(), Error> {
    if std::fs::hard_link(from, to).is_ok() {
        return Ok(());
    }
    std::fs::copy(from, to).map_err(|e| write_err(to, e))?;
    if let Ok(t) = std::fs::metadata(from).and_then(|m| m.modified()) {
        let f = std::fs::File::options().write(true).open(to);
        let _ = f.and_then(|f| f.set_modified(t));
    }
    Ok(())
}

/// Fills `staging` with what stays of the set folder `dir`: every entry (wmr's marker,
/// staging and lock files aside) except those in `skip` (paths relative to `dir`), files as
/// links.
pub fn keep_rest(dir: &Path, staging: &Path, skip: &BTreeSet<String>) -> Result<(), Error> {
    let mut stack = vec![(PathBuf::new(), 0usize)];
    while let Some((rel, level)) = stack.pop() {
        let from_dir = dir.join(&rel);
        let entries = std::fs::read_dir(&from_dir).map_err(|e| write_err(&from_dir, e))?;
        for e in entries {
            let e = e.map_err(|e| write_err(&from_dir, e))?;
            let name = e.file_name();
            let r = rel.join(&name);
            let key = r.to_string_lossy().replace('\\', "/");
            if is_wmr_scratch(&name.to_string_lossy()) || key == MARKER {
                continue;
            }
            if skip.contains(&key) {
                continue;
            }
            let (from, to) = (e.path(), staging.join(&r));
            let kind = e.file_type().map_err(|err| write_err(&from, err))?;
            if kind.is_dir() && level < MAX_DEPTH {
                create_dir(&to)?;
                stack.push((r, level + 1));
            } else if kind.is_symlink() {
                let target = std::fs::read_link(&from).map_err(|err| write_err(&from, err))?;
                symlink(&target, &to)?;
            } else if !kind.is_dir() {
                link_or_copy(&from, &to)?;
            }
        }
    }
    Ok(())
}

#[cfg(unix)]
fn symlink(target: &Path, at: &Path) -> Result<(), Error> {
    std::os::unix::fs::symlink(target, at).map_err(|e| write_err(at, e))
}

#[cfg(not(unix))]
fn symlink(target: &Path, at: &Path) -> Result<(), Error> {
    std::fs::copy(target, at)
        .map(|_| ())
        .map_err(|e| write_err(at, e))
}

/// Copies the drawn images of `c` into `into` (the set's staging folder, or its folder in a
/// proposal).
fn copy_writes(c: &SetChange, into: &Path) -> Result<(), Error> {
    for (rel, from) in &c.writes {
        crate::interrupt::check()?;
        let to = into.join(rel);
        create_dir(to.parent().unwrap_or(into))?;
        std::fs::copy(from, &to).map_err(|e| write_err(&to, e))?;
    }
    Ok(())
}

/// Stages `c` in its set's transaction folder `staging`: the rest of the set linked, the new
/// images copied, the manifest written when it changes; returns the files removed.
pub fn in_place(c: &SetChange, staging: &Path) -> Result<usize, Error> {
    let mut skip: BTreeSet<String> = c.writes.iter().map(|(r, _)| r.clone()).collect();
    let removed: BTreeSet<String> = c.removes.iter().cloned().collect();
    skip.extend(removed.iter().cloned());
    if c.new_text.is_some() {
        skip.insert(manifest::FILE.into());
    }
    keep_rest(&c.real_dir, staging, &skip)?;
    copy_writes(c, staging)?;
    if let Some(text) = &c.new_text {
        write_in_staging(&staging.join(manifest::FILE), |w| {
            w.write_all(text.as_bytes())
        })?;
    }
    Ok(removed
        .iter()
        .filter(|r| std::fs::symlink_metadata(c.real_dir.join(r)).is_ok())
        .count())
}

/// Writes `c` into the proposal folder `out` (staging) at `rel_dir`, its set's folder below
/// the checked one: the manifest (new or, when only files go, as it is: it says what the set
/// holds) and the images to write.
pub fn propose(c: &SetChange, out: &Path, rel_dir: &Path) -> Result<(), Error> {
    let into = out.join(rel_dir);
    create_dir(&into)?;
    copy_writes(c, &into)?;
    let text = c.new_text.as_deref().unwrap_or(&c.old_text);
    write_in_staging(&into.join(manifest::FILE), |w| w.write_all(text.as_bytes()))?;
    Ok(())
}
