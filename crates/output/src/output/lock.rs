//! The advisory lock beside a destination (`.NAME.wmr-lock`), which makes one process the only
//! writer of that destination, and says who holds it when it is taken.
//!
//! The lock file is wmr's own and is never written through: it is created exclusively
//! (`O_CREAT | O_EXCL`) where it does not exist, and an existing one is opened with
//! `O_NOFOLLOW` and used only if it is a plain regular file with one link. Anything else at the
//! lock's name (a symbolic link, a hard link to another file, a FIFO, a device) has its name
//! removed, never what it points to, and the lock is created afresh; a folder there is refused.
//! The lock is released when its holder dies, whatever killed it, so a lock that can be taken
//! belongs to no live process.

use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use super::WriteError;
use super::transaction::TransactionError;

/// A lock held on a destination; released and its file removed on drop.
#[derive(Debug)]
pub struct Lock {
    path: PathBuf,
    file: Option<fs::File>,
}

impl Lock {
    /// Takes the lock at `path` or says who holds it. The file is removed by its holder on
    /// release, so after locking, the path must still name the locked file (else another
    /// process removed and recreated it in between: try again).
    pub fn take(path: PathBuf) -> Result<Self, TransactionError> {
        let w = |e| WriteError::new(&path, e);
        for _ in 0..100 {
            let mut file = open_lock_file(&path)?;
            match file.try_lock() {
                Ok(()) => {}
                Err(fs::TryLockError::WouldBlock) => {
                    return Err(TransactionError::Busy {
                        path: path.with_file_name(super::transaction::dest_name(&path)),
                        pid: holder(&mut file),
                    });
                }
                Err(fs::TryLockError::Error(e)) => return Err(w(e).into()),
            }
            if same_file(&file, &path) {
                file.set_len(0).map_err(w)?;
                write!(file, "{}", std::process::id()).map_err(w)?;
                return Ok(Self {
                    path,
                    file: Some(file),
                });
            }
        }
        Err(WriteError::new(&path, std::io::Error::other("the lock file keeps changing")).into())
    }

    /// Takes the lock at `path` if it exists and no live process holds it (for removing what a
    /// killed process left); None otherwise.
    pub fn take_if_abandoned(path: PathBuf) -> Option<Self> {
        if fs::symlink_metadata(&path).is_err() {
            return None;
        }
        Self::take(path).ok()
    }

    /// The lock file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        // Remove while still holding the lock, so a waiting process re-checks the path.
        let _ = fs::remove_file(&self.path);
        self.file = None;
    }
}

/// The process id a held lock file names (digits only, at most 20 of them), or "unknown".
fn holder(file: &mut fs::File) -> String {
    let mut bytes = Vec::new();
    let _ = file.take(32).read_to_end(&mut bytes);
    let pid: String = String::from_utf8_lossy(&bytes)
        .trim()
        .chars()
        .take_while(char::is_ascii_digit)
        .take(20)
        .collect();
    if pid.is_empty() {
        "unknown".into()
    } else {
        pid
    }
}

/// Opens (creating it exclusively where there is none) the lock file at `path`, never through
/// a link: whatever else holds the name loses the name.
fn open_lock_file(path: &Path) -> Result<fs::File, TransactionError> {
    let w = |e| TransactionError::from(WriteError::new(path, e));
    for _ in 0..100 {
        let mut create = fs::OpenOptions::new();
        create.read(true).write(true).create_new(true);
        no_follow(&mut create);
        match create.open(path) {
            Ok(f) => return Ok(f),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => return Err(w(e)),
        }
        match fs::symlink_metadata(path) {
            Ok(m) if m.is_dir() => {
                return Err(TransactionError::LockRefused {
                    path: path.to_path_buf(),
                    why: "is a folder".into(),
                });
            }
            Ok(m) if !plain(&m) => {
                remove_name(path)?;
                continue;
            }
            Ok(_) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
            Err(e) => return Err(w(e)),
        }
        let mut existing = fs::OpenOptions::new();
        existing.read(true).write(true);
        no_follow(&mut existing);
        match existing.open(path) {
            // Checked again on the open file: the name may have been swapped since.
            Ok(f) if f.metadata().is_ok_and(|m| plain(&m)) => return Ok(f),
            Ok(_) => remove_name(path)?,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) if is_link_error(&e) => remove_name(path)?,
            Err(e) => return Err(w(e)),
        }
    }
    Err(WriteError::new(path, std::io::Error::other("the lock file keeps changing")).into())
}

/// Removes the name `path` (a link, a FIFO, a device node, a second name of a file): what it
/// points to is untouched.
fn remove_name(path: &Path) -> Result<(), TransactionError> {
    match fs::remove_file(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(TransactionError::LockRefused {
            path: path.to_path_buf(),
            why: format!("is not a lock file of wmr and cannot be removed ({e})"),
        }),
    }
}

/// A regular file with one name: the only kind of lock file wmr writes into.
fn plain(m: &fs::Metadata) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        m.file_type().is_file() && m.nlink() == 1
    }
    #[cfg(not(unix))]
    {
        m.file_type().is_file()
    }
}

/// Opens never follow a symbolic link at the last component, never block (a FIFO put in the
/// lock's place) and are not inherited by child processes.
fn no_follow(o: &mut fs::OpenOptions) {
    #[cfg(unix)]
    {
        use rustix::fs::OFlags;
        use std::os::unix::fs::OpenOptionsExt;
        o.custom_flags((OFlags::NOFOLLOW | OFlags::NONBLOCK | OFlags::CLOEXEC).bits() as i32);
        o.mode(0o644);
    }
    #[cfg(not(unix))]
    let _ = o;
}

fn is_link_error(e: &std::io::Error) -> bool {
    #[cfg(unix)]
    {
        e.raw_os_error() == Some(rustix::io::Errno::LOOP.raw_os_error())
    }
    #[cfg(not(unix))]
    {
        let _ = e;
        false
    }
}

#[cfg(unix)]
fn same_file(file: &fs::File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), fs::symlink_metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_file: &fs::File, path: &Path) -> bool {
    path.exists()
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    #[test]
    fn a_planted_link_loses_its_name_and_its_target_is_untouched() {
        let tmp = tempfile::tempdir().unwrap();
        let victim = tmp.path().join("thesis.tex");
        fs::write(&victim, "precious").unwrap();
        let lock = tmp.path().join(".o.wmr-lock");
        std::os::unix::fs::symlink(&victim, &lock).unwrap();
        let held = Lock::take(lock.clone()).unwrap();
        assert_eq!(fs::read_to_string(&victim).unwrap(), "precious");
        assert!(
            !fs::symlink_metadata(&lock)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        drop(held);
        // A second name of the user's file is only unlinked, too.
        fs::hard_link(&victim, &lock).unwrap();
        drop(Lock::take(lock.clone()).unwrap());
        assert_eq!(fs::read_to_string(&victim).unwrap(), "precious");
        assert!(fs::symlink_metadata(&lock).is_err(), "removed on release");
        // A folder at the lock's name is refused, not removed.
        fs::create_dir(&lock).unwrap();
        let e = Lock::take(lock.clone()).unwrap_err();
        assert!(e.is_usage() && e.to_string().contains("is a folder"), "{e}");
    }

    #[test]
    fn a_held_lock_names_its_holder_and_an_abandoned_one_is_taken() {
        let tmp = tempfile::tempdir().unwrap();
        let lock = tmp.path().join(".o.wmr-lock");
        assert!(
            Lock::take_if_abandoned(lock.clone()).is_none(),
            "none there"
        );
        let held = Lock::take(lock.clone()).unwrap();
        match Lock::take(lock.clone()) {
            Err(TransactionError::Busy { pid, .. }) => {
                assert_eq!(pid, std::process::id().to_string())
            }
            other => panic!("expected Busy, got {other:?}"),
        }
        assert!(Lock::take_if_abandoned(lock.clone()).is_none(), "held");
        drop(held);
        fs::write(&lock, "999999").unwrap();
        assert!(Lock::take_if_abandoned(lock.clone()).is_some());
        assert!(fs::symlink_metadata(&lock).is_err());
    }
}
