//! One golden set as a check reads it: its manifest and scenario read together, and a
//! fingerprint of the set (its folder's and its manifest's identity on disk) taken around the
//! reading, so that a set `wmr golden` replaces while it is read is read again from scratch
//! instead of mixing the old set with the new one; and the PNG files in the set that its
//! manifest does not list.

use std::path::{Path, PathBuf};

use super::trust::Boundary;
use crate::Error;
use wmr_base::shown;
use wmr_model::scenario::Scenario;
use wmr_output::compare::manifest::{self, Manifest};

/// How often a set that keeps changing while it is read is read again before giving up.
pub const TRIES: usize = 8;

/// A set as read: where its manifest is, the manifest, its scenario, and the fingerprint
/// the set had while both were read.
pub struct Set {
    pub path: PathBuf,
    pub manifest: Manifest,
    pub scenario: Scenario,
    pub stamp: Fingerprint,
}

/// The set folder's (device, inode) and its manifest's (device, inode, modification time,
/// size): `wmr golden` replaces a set by swapping in a new folder with a new manifest, so
/// any rewrite changes it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fingerprint(Option<[(u64, u64, i64, u64); 2]>);

/// What identifies `p` on disk (links followed).
fn stamp(p: &Path, with_time: bool) -> Option<(u64, u64, i64, u64)> {
    let m = std::fs::metadata(p).ok()?;
    let time = |m: &std::fs::Metadata| {
        m.modified()
            .ok()
            .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
            .map_or(0, |d| d.as_nanos() as i64)
    };
    let t = if with_time { time(&m) } else { 0 };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        Some((m.dev(), m.ino(), t, m.len()))
    }
    #[cfg(not(unix))]
    Some((0, 0, t, if with_time { m.len() } else { 0 }))
}

/// The fingerprint of the set whose manifest is `manifest`, now.
pub fn fingerprint(manifest: &Path) -> Fingerprint {
    let dir = manifest.parent().unwrap_or(Path::new("."));
    // The folder's own size and time change when a check writes beside it; not its identity.
    let folder = stamp(dir, false).map(|(d, i, _, _)| (d, i, 0, 0));
    Fingerprint(folder.zip(stamp(manifest, true)).map(|(a, b)| [a, b]))
}

/// Reads the set of `path` (manifest and scenario, within `b`) so that both come from one
/// version of it: read again while its fingerprint changes under the reading.
pub fn read(b: &Boundary, path: &Path) -> Result<Set, Error> {
    for _ in 0..TRIES {
        let before = fingerprint(path);
        let read = b
            .manifest(path)
            .and_then(|m| b.scenario(path, &m).map(|s| (m, s)));
        let after = fingerprint(path);
        match read {
            Ok((manifest, scenario)) if before == after && after.0.is_some() => {
                return Ok(Set {
                    path: path.to_path_buf(),
                    manifest,
                    scenario,
                    stamp: after,
                });
            }
            // Changed under the reading (or gone, and back): the reading may mix two versions.
            Err(e) if before == after => return Err(e),
            _ => std::thread::sleep(std::time::Duration::from_millis(20)),
        }
    }
    Err(changing(path))
}

/// The error of a set that never held still long enough to be read whole.
pub fn changing(path: &Path) -> Error {
    Error::Usage(format!(
        "{}: the golden set kept changing while it was read ({TRIES} tries); is `wmr golden` \
         rewriting it over and over?",
        shown::path(path)
    ))
}

/// PNG files in a golden folder that its manifest does not list (wmr's own staging and scratch
/// folders and nested sets aside), at most `MAX_IMAGES` + 1.
pub fn unlisted_images(dir: &Path, m: &Manifest, depth: usize) -> Vec<String> {
    let listed: std::collections::BTreeSet<&str> =
        m.images.iter().map(|i| i.path.as_str()).collect();
    let mut extra = Vec::new();
    let mut stack = vec![(dir.to_path_buf(), 0usize)];
    while let Some((d, level)) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if manifest::is_wmr_scratch(&e.file_name().to_string_lossy()) {
                continue;
            }
            let Ok(kind) = e.file_type() else { continue };
            // A nested golden folder has its own manifest and is checked on its own.
            if kind.is_dir() && level < depth && !p.join(manifest::FILE).exists() {
                stack.push((p, level + 1));
            } else if !kind.is_dir() && p.extension().is_some_and(|x| x == "png") {
                let rel = p
                    .strip_prefix(dir)
                    .map_or_else(|_| p.clone(), Path::to_path_buf)
                    .to_string_lossy()
                    .replace('\\', "/");
                if !listed.contains(rel.as_str()) {
                    extra.push(rel);
                }
            }
            if extra.len() > manifest::MAX_IMAGES {
                break;
            }
        }
    }
    extra.sort();
    extra
}
