//! What a killed wmr process leaves behind, and its removal by the next wmr process that
//! looks: staging and moved-aside folders and lock files beside a destination
//! (`.NAME.wmr-staging-PID`, `.NAME.wmr-old-PID`, `.NAME.wmr-lock`), temporary files of atomic
//! writes (`.NAME.tmp-PID`), and scratch folders in the temporary folder
//! (`wmr-scratch-PID-N`).
//!
//! Whether the process that made a leftover is dead is told by a lock it held for as long as
//! the leftover was in use (the destination's lock; a scratch folder's `.lock`), which the
//! kernel releases whatever killed it, so a reused process id does not keep a leftover alive.
//! Temporary files, which have no lock of their own, are removed when no process of their
//! number runs. Only wmr's own names are ever touched; a link among them loses its name,
//! never what it points to.
//!
//! [`ScratchRoot`]s are known to [`abandon_scratch`], which a signal handler that must exit at
//! once calls to remove them.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::WriteError;
use super::lock::Lock;

/// Most entries of one folder looked at for leftovers.
const MAX_SCAN: usize = 100_000;

/// The prefix of scratch folders in the temporary folder.
pub const SCRATCH_PREFIX: &str = "wmr-scratch-";

/// The lock file inside a scratch folder, held by the process using it.
const SCRATCH_LOCK: &str = ".lock";

/// Whether process `pid` may still be running: true unless `/proc` says it does not exist
/// (and true where there is no `/proc` to ask).
pub fn pid_alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return true;
    }
    proc.join(pid.to_string()).exists()
}

/// Removes a file, a link or a folder tree (a link only loses its name).
pub(crate) fn remove_any(path: &Path) -> std::io::Result<()> {
    match fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => fs::remove_dir_all(path),
        Ok(_) => fs::remove_file(path),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(e),
    }
}

/// The process number at the start of `s` (`123-4` gives 123).
fn leading_pid(s: &str) -> Option<u32> {
    let digits: String = s.chars().take_while(char::is_ascii_digit).collect();
    digits.parse().ok()
}

/// Removes what killed processes left beside other destinations in `parent` than `own` (whose
/// leftovers its transaction recovers itself): each destination's leftovers under its lock,
/// taken only if no live process holds it, and temporary files of dead processes.
pub(crate) fn sweep_siblings(parent: &Path, own: &str) {
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    let mut names = std::collections::BTreeSet::new();
    for e in entries.flatten().take(MAX_SCAN) {
        let n = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = n.strip_prefix('.') else {
            continue;
        };
        if let Some((dest, kind)) = rest.rsplit_once(".wmr-") {
            let ours = kind == "lock" || kind.starts_with("staging-") || kind.starts_with("old-");
            if ours && dest != own && !dest.is_empty() {
                names.insert(dest.to_string());
            }
        } else if let Some((_, pid)) = rest.rsplit_once(".tmp-")
            && leading_pid(pid).is_some_and(|p| !pid_alive(p))
            && e.file_type().is_ok_and(|t| !t.is_dir())
        {
            let _ = fs::remove_file(e.path());
        }
    }
    for dest in names {
        if let Ok(lock) = Lock::take(parent.join(format!(".{dest}.wmr-lock"))) {
            let _ = super::transaction::recover(parent, &dest, &parent.join(&dest));
            drop(lock);
        }
    }
}

/// The scratch folders of this process, for [`abandon_scratch`].
static SCRATCH: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn scratch_list() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    SCRATCH.lock().unwrap_or_else(|e| e.into_inner())
}

/// Removes every scratch folder of this process; for a signal handler that exits next.
pub fn abandon_scratch() {
    let list = scratch_list();
    for root in list.iter() {
        for _ in 0..20 {
            if remove_any(root).is_ok() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
    }
}

/// A folder of this process in the temporary folder (`wmr-scratch-PID-N`), holding a lock for
/// as long as it lives; removed on drop, by [`abandon_scratch`], or after a kill by the next
/// wmr process's [`sweep_temp`].
#[derive(Debug)]
pub struct ScratchRoot {
    root: PathBuf,
    _lock: fs::File,
}

impl ScratchRoot {
    /// Makes a new scratch folder. It is set up under a hidden name and renamed into place
    /// with its lock held, so no other process ever sees it unlocked.
    pub fn new() -> Result<Self, WriteError> {
        static NEXT: AtomicUsize = AtomicUsize::new(0);
        let seq = NEXT.fetch_add(1, Ordering::Relaxed);
        let tmp = std::env::temp_dir();
        let name = format!("{SCRATCH_PREFIX}{}-{seq}", std::process::id());
        let root = tmp.join(&name);
        let init = tmp.join(format!(".{name}-new"));
        let w = |p: &Path| {
            let p = p.to_path_buf();
            move |e| WriteError::new(p, e)
        };
        // Names of this process's number are this process's (or of a dead one's).
        remove_any(&root).map_err(w(&root))?;
        remove_any(&init).map_err(w(&init))?;
        fs::create_dir(&init).map_err(w(&init))?;
        let lock_path = init.join(SCRATCH_LOCK);
        let made = fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .open(&lock_path)
            .and_then(|f| {
                f.try_lock().map_err(std::io::Error::from)?;
                Ok(f)
            });
        let lock = match made {
            Ok(f) => f,
            Err(e) => {
                let _ = remove_any(&init);
                return Err(WriteError::new(lock_path, e));
            }
        };
        scratch_list().push(root.clone());
        if let Err(e) = fs::rename(&init, &root) {
            scratch_list().retain(|r| r != &root);
            let _ = remove_any(&init);
            return Err(WriteError::new(&root, e));
        }
        Ok(Self { root, _lock: lock })
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.root
    }
}

impl Drop for ScratchRoot {
    fn drop(&mut self) {
        let mut list = scratch_list();
        let _ = remove_any(&self.root);
        list.retain(|r| r != &self.root);
    }
}

/// Opens `path` for reading without following a link or blocking on a FIFO.
fn open_no_follow(path: &Path) -> std::io::Result<fs::File> {
    let mut o = fs::OpenOptions::new();
    o.read(true);
    #[cfg(unix)]
    {
        use rustix::fs::OFlags;
        use std::os::unix::fs::OpenOptionsExt;
        o.custom_flags((OFlags::NOFOLLOW | OFlags::NONBLOCK | OFlags::CLOEXEC).bits() as i32);
    }
    o.open(path)
}

/// Removes the scratch folders that killed wmr processes left in the temporary folder: a
/// scratch folder whose lock no process holds, and the hidden names of one being set up (or
/// of older wmr versions' scratch runs) whose process is dead.
pub fn sweep_temp() {
    let tmp = std::env::temp_dir();
    let Ok(entries) = fs::read_dir(&tmp) else {
        return;
    };
    for e in entries.flatten().take(MAX_SCAN) {
        let n = e.file_name().to_string_lossy().into_owned();
        let (hidden, rest) = match n.strip_prefix('.') {
            Some(r) => (true, r),
            None => (false, n.as_str()),
        };
        let Some(pid) = rest.strip_prefix(SCRATCH_PREFIX).and_then(leading_pid) else {
            continue;
        };
        if pid == std::process::id() {
            continue;
        }
        let path = e.path();
        let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
        let dead = if !hidden && is_dir {
            match open_no_follow(&path.join(SCRATCH_LOCK)) {
                Ok(f) => match f.try_lock() {
                    Ok(()) => {
                        let _ = remove_any(&path);
                        continue;
                    }
                    Err(_) => false,
                },
                Err(_) => !pid_alive(pid),
            }
        } else {
            !pid_alive(pid)
        };
        if dead {
            let _ = remove_any(&path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leftovers_of_dead_processes_beside_other_destinations_go() {
        let tmp = tempfile::tempdir().unwrap();
        let p = tmp.path();
        fs::create_dir(p.join(".a.wmr-staging-999999")).unwrap();
        fs::write(p.join(".a.wmr-lock"), "999999").unwrap();
        fs::write(p.join(".r.md.tmp-999999"), "half").unwrap();
        fs::write(p.join(".b.wmr-lock"), "1").unwrap();
        fs::write(p.join("keep.txt"), "mine").unwrap();
        fs::write(p.join(".keep.tmp-notapid"), "mine").unwrap();
        // A live writer's lock and staging stay.
        let held = Lock::take(p.join(".c.wmr-lock")).unwrap();
        fs::create_dir(p.join(".c.wmr-staging-1")).unwrap();
        sweep_siblings(p, "own");
        let mut names: Vec<String> = fs::read_dir(p)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(
            names,
            [
                ".c.wmr-lock",
                ".c.wmr-staging-1",
                ".keep.tmp-notapid",
                "keep.txt"
            ]
        );
        drop(held);
    }

    #[test]
    fn a_scratch_root_is_locked_while_it_lives_and_removed_after() {
        let root = ScratchRoot::new().unwrap();
        let path = root.path().to_path_buf();
        assert!(path.join(SCRATCH_LOCK).is_file());
        let other = fs::File::open(path.join(SCRATCH_LOCK)).unwrap();
        assert!(other.try_lock().is_err(), "held while it lives");
        sweep_temp();
        assert!(path.is_dir(), "a live scratch folder is kept");
        drop(other);
        drop(root);
        assert!(!path.exists());
    }
}
