//! A run is a transaction: everything a run writes goes into a staging folder (or file) beside
//! its destination, and only a complete run replaces the previous one, in one step.
//!
//! - **Atomic replace.** On Linux the staging folder and the old run swap names with
//!   `renameat2(RENAME_EXCHANGE)`; the old run, now under the staging name, is then deleted.
//!   Where the exchange is not available, the old run is first renamed to `.NAME.wmr-old-PID`
//!   and the new one renamed into place; a later run that finds the destination missing and an
//!   `-old-` folder puts the old run back (the recovery rule). Interrupted at any moment, the
//!   destination holds the previous complete run or the new complete run, never a mix.
//! - **One writer.** An advisory lock on `.NAME.wmr-lock` beside the destination is taken
//!   before any work; a second run into the same destination exits at once, naming the process
//!   that holds it. The lock file is removed when the run ends; it is never written through a
//!   link ([`super::lock`]).
//! - **Leftovers.** Holding the lock, a run removes what killed runs left beside its
//!   destination (`.NAME.wmr-staging-*`, `.NAME.wmr-old-*`), and what dead processes left beside
//!   the other destinations in the same folder ([`super::leftovers`]).
//! - **Only wmr's own folders.** Every run folder holds `.wmr-run`, the list of what wmr wrote
//!   there. A destination folder that holds anything else (or has no `.wmr-run` and is not
//!   empty) is never modified or deleted: the run is refused before it starts. The list is read
//!   within bounds (a regular file of at most [`MAX_MARKER_BYTES`]); one that is a link, a FIFO
//!   or too large is refused.
//! - **Signals.** [`interrupt`] makes writers stop and the command return instead of
//!   committing, so the staging folder goes with the dropped transaction; a commit asked for
//!   after the signal is refused. [`abandon_all`] removes every staging folder, lock and
//!   scratch folder of this process for a handler that must exit at once. A commit in progress
//!   finishes first.
//!
//! This module moves and deletes files; it does not know what a run contains.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicI32, Ordering};

use super::leftovers::{self, remove_any};
use super::lock::Lock;
use super::{WriteError, sync_contents, sync_dir};
use wmr_base::shown;

/// The file in every run folder that lists what wmr wrote there.
pub const MARKER: &str = ".wmr-run";

/// Most entries a run folder may hold for wmr to check it before replacing it.
const MAX_ENTRIES: usize = 1_000_000;

/// The largest `.wmr-run` read: room for [`MAX_ENTRIES`] names of a usual length.
pub const MAX_MARKER_BYTES: u64 = 64 << 20;

/// Why a run could not start or end.
#[derive(Debug, thiserror::Error)]
pub enum TransactionError {
    #[error(
        "{} is being written by another wmr run (process {pid}); wait for it to finish or choose another --out",
        shown::path(path)
    )]
    Busy { path: PathBuf, pid: String },
    #[error(
        "{} holds `{}`, which wmr did not write; wmr only replaces its own run folders: choose another --out, or remove the folder",
        shown::path(path),
        shown::text(foreign)
    )]
    Foreign { path: PathBuf, foreign: String },
    #[error(
        "{}: its list of what wmr wrote there, {MARKER}, {why}; wmr only replaces its own run folders: choose another --out, or remove the folder",
        shown::path(path)
    )]
    BadMarker { path: PathBuf, why: String },
    #[error("{} exists and is not a {want}", shown::path(path))]
    WrongKind { path: PathBuf, want: &'static str },
    #[error("{} is a symbolic link; give the path it points to", shown::path(path))]
    Symlink { path: PathBuf },
    #[error(
        "`{}` does not end in a name: give the output a folder of its own, e.g. `{}`",
        shown::path(path),
        shown::path(&path.join("run"))
    )]
    NoName { path: PathBuf },
    #[error(
        "{}, the lock of the output beside it, {why}: remove it",
        shown::path(path)
    )]
    LockRefused { path: PathBuf, why: String },
    /// SIGINT or SIGTERM came before the commit: nothing was put in place.
    #[error("interrupted by signal {0}")]
    Interrupted(i32),
    #[error(transparent)]
    Write(#[from] WriteError),
}

impl TransactionError {
    /// Busy and write failures happen while running (1); a destination wmr must not touch is
    /// bad usage (2).
    pub fn is_usage(&self) -> bool {
        matches!(
            self,
            Self::Foreign { .. }
                | Self::BadMarker { .. }
                | Self::WrongKind { .. }
                | Self::Symlink { .. }
                | Self::NoName { .. }
                | Self::LockRefused { .. }
        )
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Folder,
    File,
}

/// The signal that asked this process to stop (0: none), set by the command's signal handler.
static INTERRUPTED: AtomicI32 = AtomicI32::new(0);

/// Asks every run of this process to stop: writers refuse further work, and the command
/// returns an error instead of committing.
pub fn interrupt(signal: i32) {
    INTERRUPTED.store(signal, Ordering::SeqCst);
}

/// The signal that interrupted this process, if one did.
pub fn interrupted() -> Option<i32> {
    match INTERRUPTED.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

/// What this process is writing, for [`abandon_all`]: (staging path, lock path).
static ACTIVE: Mutex<Vec<(PathBuf, PathBuf)>> = Mutex::new(Vec::new());

fn active() -> std::sync::MutexGuard<'static, Vec<(PathBuf, PathBuf)>> {
    // A panic while holding the list leaves it usable: it only holds paths.
    ACTIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Removes every staging path, lock and scratch folder of this process (after a commit in
/// progress finishes) and returns how many transactions were abandoned. For a signal handler
/// that exits next.
pub fn abandon_all() -> usize {
    let list = active();
    for (staging, lock) in list.iter() {
        // Renamed first: writer threads still going fail on the old path instead of adding
        // files while the tree is removed.
        let mut dead = staging.clone().into_os_string();
        dead.push("-abandoned");
        let dead = PathBuf::from(dead);
        let doomed = if fs::rename(staging, &dead).is_ok() {
            dead
        } else {
            staging.clone()
        };
        for _ in 0..20 {
            if remove_any(&doomed).is_ok() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        let _ = fs::remove_file(lock);
    }
    leftovers::abandon_scratch();
    list.len()
}

/// The destination's name, from a hidden sibling `.NAME.wmr-...`.
pub(crate) fn dest_name(sibling: &Path) -> String {
    let n = sibling
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let n = n.strip_prefix('.').unwrap_or(&n);
    n.split(".wmr-").next().unwrap_or(n).to_string()
}

/// A run in progress: a staging folder (or file) that becomes the destination on
/// [`Transaction::commit`], and is removed if the transaction is dropped.
pub struct Transaction {
    target: PathBuf,
    staging: PathBuf,
    write_path: PathBuf,
    kind: Kind,
    lock: Option<Lock>,
}

impl Transaction {
    /// Starts a run into folder `target` (created with its parents when missing).
    pub fn folder(target: &Path) -> Result<Self, TransactionError> {
        Self::begin(target, Kind::Folder)
    }

    /// Starts writing file `target`.
    pub fn file(target: &Path) -> Result<Self, TransactionError> {
        Self::begin(target, Kind::File)
    }

    fn begin(target: &Path, kind: Kind) -> Result<Self, TransactionError> {
        let (parent, name) = split(target)?;
        let lock = Lock::take(parent.join(format!(".{name}.wmr-lock")))?;
        let target = parent.join(&name);
        recover(&parent, &name, &target)?;
        leftovers::sweep_siblings(&parent, &name);
        check_destination(&target, kind)?;
        // A file is staged inside a staging folder too, so its own temporary files (and
        // anything else of the run) go with the folder.
        let staging = parent.join(format!(".{name}.wmr-staging-{}", std::process::id()));
        // Listed before it exists, so a signal at any moment after this finds it.
        active().push((staging.clone(), lock.path().to_path_buf()));
        fs::create_dir(&staging).map_err(|e| WriteError::new(&staging, e))?;
        let write_path = match kind {
            Kind::Folder => staging.clone(),
            Kind::File => staging.join(&name),
        };
        Ok(Self {
            target,
            staging,
            write_path,
            kind,
            lock: Some(lock),
        })
    }

    /// Where to write: the staging folder (or the staging file, inside a staging folder).
    pub fn path(&self) -> &Path {
        &self.write_path
    }

    /// The destination.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Replaces the destination with what was written, in one step; refused (and nothing
    /// put in place) once a signal asked the process to stop.
    pub fn commit(mut self) -> Result<(), TransactionError> {
        if self.kind == Kind::Folder {
            write_marker(&self.staging)?;
            // Files written inside the staging folder are not synced one by one: their data
            // reaches the disk here, before the folder is put in place.
            sync_contents(&self.staging).map_err(|e| WriteError::new(&self.staging, e))?;
        }
        let old = {
            // A signal handler waits for the renames (it takes the same list), and one that
            // came before them stops the commit.
            let _guard = active();
            if let Some(sig) = interrupted() {
                return Err(TransactionError::Interrupted(sig));
            }
            let old = swap_into_place(&self.write_path, &self.target, self.kind)?;
            sync_dir(self.target.parent().unwrap_or(Path::new(".")));
            old
        };
        if let Some(old) = old {
            let _ = remove_any(&old);
        }
        if self.kind == Kind::File {
            let _ = remove_any(&self.staging);
        }
        self.finish();
        Ok(())
    }

    fn finish(&mut self) {
        let mut list = active();
        list.retain(|(s, _)| s != &self.staging);
        drop(list);
        self.lock = None;
    }
}

impl Drop for Transaction {
    fn drop(&mut self) {
        if self.lock.is_some() {
            let _ = remove_any(&self.staging);
            self.finish();
        }
    }
}

/// The canonical parent (created) and the final name of `target`.
fn split(target: &Path) -> Result<(PathBuf, String), TransactionError> {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .filter(|n| !n.is_empty() && n != "." && n != "..")
        .ok_or_else(|| TransactionError::NoName {
            path: target.to_path_buf(),
        })?;
    let parent = target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    fs::create_dir_all(parent).map_err(|e| WriteError::new(target, e))?;
    let parent = fs::canonicalize(parent).map_err(|e| WriteError::new(target, e))?;
    Ok((parent, name))
}

/// Removes what killed runs left beside `target`, putting back an old run that a two-rename
/// replace had moved aside when the new one did not land. The caller holds `target`'s lock.
pub(crate) fn recover(parent: &Path, name: &str, target: &Path) -> Result<(), TransactionError> {
    let Ok(entries) = fs::read_dir(parent) else {
        return Ok(());
    };
    let staging = format!(".{name}.wmr-staging-");
    let old = format!(".{name}.wmr-old-");
    for e in entries.flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        if n.starts_with(&old) && fs::symlink_metadata(target).is_err() {
            fs::rename(e.path(), target).map_err(|err| WriteError::new(target, err))?;
        } else if n.starts_with(&staging) || n.starts_with(&old) {
            remove_any(&e.path()).map_err(|err| WriteError::new(e.path(), err))?;
        }
    }
    Ok(())
}

/// Refuses a destination that is not wmr's to replace.
fn check_destination(target: &Path, kind: Kind) -> Result<(), TransactionError> {
    let meta = match fs::symlink_metadata(target) {
        Ok(m) => m,
        Err(_) => return Ok(()),
    };
    let path = target.to_path_buf();
    if meta.file_type().is_symlink() {
        return Err(TransactionError::Symlink { path });
    }
    match kind {
        Kind::File if meta.is_file() => Ok(()),
        Kind::File => Err(TransactionError::WrongKind { path, want: "file" }),
        Kind::Folder if !meta.is_dir() => Err(TransactionError::WrongKind {
            path,
            want: "folder",
        }),
        Kind::Folder => match first_foreign(target)? {
            Some(foreign) => Err(TransactionError::Foreign { path, foreign }),
            None => Ok(()),
        },
    }
}

/// Refuses, without a lock and without writing anything, a folder destination that a
/// [`Transaction::folder`] into it would refuse (to check many destinations before any work).
pub fn refuse_foreign_folder(target: &Path) -> Result<(), TransactionError> {
    check_destination(target, Kind::Folder)
}

/// What run folder `dir`'s `.wmr-run` lists (nothing when it has none or it does not parse),
/// read within bounds: a marker that is not a regular file of at most [`MAX_MARKER_BYTES`]
/// is refused unread.
fn listed(dir: &Path) -> Result<BTreeSet<String>, TransactionError> {
    let path = dir.join(MARKER);
    let bad = |why: String| TransactionError::BadMarker {
        path: dir.to_path_buf(),
        why,
    };
    match fs::symlink_metadata(&path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(BTreeSet::new()),
        Err(e) => return Err(bad(format!("cannot be read ({e})"))),
        Ok(m) if m.file_type().is_symlink() => return Err(bad("is a symbolic link".into())),
        Ok(_) => {}
    }
    let text =
        wmr_base::infile::read_text(&path, MAX_MARKER_BYTES).map_err(|r| bad(r.to_string()))?;
    Ok(serde_json::from_str::<Marker>(&text)
        .map(|m| m.entries.into_iter().collect())
        .unwrap_or_default())
}

/// The first entry of run folder `dir` that its `.wmr-run` does not list (everything, when it
/// has none); None when the folder is empty or all wmr's.
fn first_foreign(dir: &Path) -> Result<Option<String>, TransactionError> {
    let listed = listed(dir)?;
    let mut seen = 0usize;
    let mut stack = vec![PathBuf::new()];
    while let Some(rel) = stack.pop() {
        let Ok(entries) = fs::read_dir(dir.join(&rel)) else {
            return Ok(Some(rel.display().to_string()));
        };
        for e in entries.flatten() {
            seen += 1;
            let r = rel.join(e.file_name());
            let key = r.to_string_lossy().replace('\\', "/");
            if seen > MAX_ENTRIES || (key != MARKER && !listed.contains(&key)) {
                return Ok(Some(key));
            }
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                stack.push(r);
            }
        }
    }
    Ok(None)
}

#[derive(serde::Serialize, serde::Deserialize)]
struct Marker {
    wmr_version: String,
    /// Every file and folder wmr wrote, relative, '/'-separated.
    entries: Vec<String>,
}

fn write_marker(dir: &Path) -> Result<(), WriteError> {
    let mut entries = Vec::new();
    let mut stack = vec![PathBuf::new()];
    while let Some(rel) = stack.pop() {
        let rd = fs::read_dir(dir.join(&rel)).map_err(|e| WriteError::new(dir.join(&rel), e))?;
        for e in rd.flatten() {
            let r = rel.join(e.file_name());
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                stack.push(r.clone());
            }
            entries.push(r.to_string_lossy().replace('\\', "/"));
        }
    }
    entries.sort();
    let marker = Marker {
        wmr_version: env!("CARGO_PKG_VERSION").into(),
        entries,
    };
    let text = serde_json::to_string_pretty(&marker)
        .map_err(|e| WriteError::new(dir.join(MARKER), std::io::Error::other(e)))?;
    super::write_atomically(&dir.join(MARKER), |w| w.write_all(text.as_bytes()))
}

/// Puts `staging` at `target`; returns where the previous run now is, to delete.
fn swap_into_place(
    staging: &Path,
    target: &Path,
    kind: Kind,
) -> Result<Option<PathBuf>, WriteError> {
    let w = |e| WriteError::new(target, e);
    let exists = fs::symlink_metadata(target).is_ok();
    if !exists || kind == Kind::File {
        fs::rename(staging, target).map_err(w)?;
        return Ok(None);
    }
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{CWD, RenameFlags, renameat_with};
        if renameat_with(CWD, staging, CWD, target, RenameFlags::EXCHANGE).is_ok() {
            return Ok(Some(staging.to_path_buf()));
        }
    }
    let name = dest_name(staging);
    let old = target.with_file_name(format!(".{name}.wmr-old-{}", std::process::id()));
    fs::rename(target, &old).map_err(w)?;
    if let Err(e) = fs::rename(staging, target) {
        let _ = fs::rename(&old, target);
        return Err(w(e));
    }
    Ok(Some(old))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_committed_run_replaces_the_previous_one_whole() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("run");
        let t = Transaction::folder(&out).unwrap();
        fs::write(t.path().join("a.txt"), "1").unwrap();
        fs::create_dir(t.path().join("frames")).unwrap();
        fs::write(t.path().join("frames/f.png"), "x").unwrap();
        t.commit().unwrap();
        assert_eq!(fs::read_to_string(out.join("a.txt")).unwrap(), "1");
        let t = Transaction::folder(&out).unwrap();
        fs::write(t.path().join("b.txt"), "2").unwrap();
        // Until the commit the old run is intact.
        assert!(out.join("frames/f.png").exists());
        t.commit().unwrap();
        assert!(!out.join("a.txt").exists() && !out.join("frames").exists());
        assert_eq!(fs::read_to_string(out.join("b.txt")).unwrap(), "2");
        let names: Vec<String> = fs::read_dir(tmp.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["run"], "nothing left beside the run");
    }

    #[test]
    fn a_dropped_run_leaves_the_previous_one_and_no_staging() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("run");
        let t = Transaction::folder(&out).unwrap();
        fs::write(t.path().join("a.txt"), "1").unwrap();
        t.commit().unwrap();
        {
            let t = Transaction::folder(&out).unwrap();
            fs::write(t.path().join("half.txt"), "x").unwrap();
        }
        assert!(out.join("a.txt").exists() && !out.join("half.txt").exists());
        assert_eq!(fs::read_dir(tmp.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_second_writer_is_refused_naming_the_first() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("run");
        let _first = Transaction::folder(&out).unwrap();
        match Transaction::folder(&out) {
            Err(TransactionError::Busy { pid, .. }) => {
                assert_eq!(pid, std::process::id().to_string())
            }
            other => panic!("expected Busy, got {:?}", other.err()),
        }
    }

    #[test]
    fn foreign_folders_are_never_replaced() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("mine");
        fs::create_dir(&out).unwrap();
        fs::write(out.join("thesis.tex"), "precious").unwrap();
        let e = Transaction::folder(&out).err().unwrap();
        assert!(e.is_usage() && e.to_string().contains("thesis.tex"), "{e}");
        // A wmr run folder with a file added by hand is not wmr's alone either.
        let run = tmp.path().join("run");
        Transaction::folder(&run).unwrap().commit().unwrap();
        fs::write(run.join("notes.txt"), "mine").unwrap();
        let e = Transaction::folder(&run).err().unwrap();
        assert!(e.to_string().contains("notes.txt"), "{e}");
        assert!(out.join("thesis.tex").exists() && run.join("notes.txt").exists());
        // An empty folder is fine.
        let empty = tmp.path().join("empty");
        fs::create_dir(&empty).unwrap();
        Transaction::folder(&empty).unwrap().commit().unwrap();
        assert!(empty.join(MARKER).exists());
    }

    #[test]
    fn leftovers_of_killed_runs_are_removed_and_a_moved_aside_run_restored() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("run");
        let t = Transaction::folder(&out).unwrap();
        fs::write(t.path().join("a.txt"), "1").unwrap();
        t.commit().unwrap();
        // A kill between the two renames of the fallback replace.
        fs::rename(&out, tmp.path().join(".run.wmr-old-999999")).unwrap();
        fs::create_dir(tmp.path().join(".run.wmr-staging-999998")).unwrap();
        fs::write(tmp.path().join(".run.wmr-lock"), "999999").unwrap();
        let t = Transaction::folder(&out).unwrap();
        assert_eq!(fs::read_to_string(out.join("a.txt")).unwrap(), "1");
        drop(t);
        let mut names: Vec<String> = fs::read_dir(tmp.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(names, ["run"]);
    }

    #[test]
    fn files_are_replaced_whole_and_folders_refused_for_them() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("data.csv");
        let t = Transaction::file(&out).unwrap();
        fs::write(t.path(), "a,b\n").unwrap();
        t.commit().unwrap();
        assert_eq!(fs::read_to_string(&out).unwrap(), "a,b\n");
        let dir = tmp.path().join("d");
        fs::create_dir(&dir).unwrap();
        assert!(Transaction::file(&dir).err().unwrap().is_usage());
        assert_eq!(fs::read_dir(tmp.path()).unwrap().count(), 2);
    }
}
