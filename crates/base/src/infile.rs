//! Files from outside, opened and read within bounds: scenarios, sweep files, golden
//! manifests, encoder records, run markers, shard tables. Every command reads them through
//! here, so the same rules hold everywhere:
//!
//! - **Only regular files.** A FIFO, a socket or a device is refused without blocking (the
//!   file is opened non-blocking and checked with `fstat` on the open descriptor, so a path
//!   swapped between a check and the open cannot slip through), and so are files of the
//!   kernel's pseudo file systems (`/proc`, `/sys`), whose sizes lie.
//! - **Bounded before allocating.** The caller names the largest size it accepts; a larger
//!   file is refused from its size, and never more than that many bytes are read, however the
//!   file grows while it is read.
//! - **Confinement.** [`within`] resolves `..` and symbolic links and says whether a path stays
//!   inside a root folder, for files named by an untrusted manifest.
//!
//! A refusal is a [`Refusal`] that says why in words; it never holds any of the file's bytes,
//! so the caller can name the file without echoing what it holds. This module knows nothing
//! of what the files contain or which command reads them.

use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

/// Why a file was not read. The text never quotes the file's contents.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Refusal {
    #[error("cannot read: {0}")]
    Io(String),
    #[error("is {0}, not a regular file")]
    NotRegular(&'static str),
    #[error("is a file of the kernel's {0} file system, not a regular file")]
    Pseudo(&'static str),
    #[error("is {size} bytes, over the limit of {limit} bytes")]
    TooLarge { size: String, limit: u64 },
    #[error("is not UTF-8 text")]
    NotText,
}

/// What a file system entry that is not a regular file is, in words.
pub fn kind_of(ft: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if ft.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if ft.is_char_device() {
            return "a character device";
        }
        if ft.is_block_device() {
            return "a block device";
        }
        if ft.is_socket() {
            return "a socket";
        }
    }
    if ft.is_dir() {
        "a folder"
    } else if ft.is_symlink() {
        "a symbolic link"
    } else {
        "not a regular file"
    }
}

/// Opens `path` for reading if it is a regular file of at most `limit` bytes; returns the file
/// and its size. Never blocks on a FIFO.
pub fn open_regular(path: &Path, limit: u64) -> Result<(File, u64), Refusal> {
    let io = |e: std::io::Error| Refusal::Io(e.to_string());
    let mut opts = std::fs::OpenOptions::new();
    opts.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // Non-blocking, so that opening a FIFO returns at once instead of waiting for a writer.
        opts.custom_flags(rustix::fs::OFlags::NONBLOCK.bits() as i32);
    }
    let file = opts.open(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    if !meta.is_file() {
        return Err(Refusal::NotRegular(kind_of(&meta.file_type())));
    }
    if let Some(fs) = pseudo_file_system(&file) {
        return Err(Refusal::Pseudo(fs));
    }
    if meta.len() > limit {
        return Err(Refusal::TooLarge {
            size: meta.len().to_string(),
            limit,
        });
    }
    Ok((file, meta.len()))
}

/// The kernel file systems whose files report sizes that are not their contents.
#[cfg(target_os = "linux")]
fn pseudo_file_system(file: &File) -> Option<&'static str> {
    const PROC: i64 = 0x9fa0;
    const SYSFS: i64 = 0x6265_6572;
    const DEBUGFS: i64 = 0x6462_6720;
    const TRACEFS: i64 = 0x7472_6163;
    const CGROUP2: i64 = 0x6367_7270;
    const SECURITYFS: i64 = 0x7363_6673;
    let st = rustix::fs::fstatfs(file).ok()?;
    #[allow(clippy::unnecessary_cast)] // the field's type differs between targets
    match st.f_type as i64 {
        PROC => Some("proc"),
        SYSFS => Some("sysfs"),
        DEBUGFS => Some("debugfs"),
        TRACEFS => Some("tracefs"),
        CGROUP2 => Some("cgroup"),
        SECURITYFS => Some("securityfs"),
        _ => None,
    }
}

#[cfg(not(target_os = "linux"))]
fn pseudo_file_system(_file: &File) -> Option<&'static str> {
    None
}

/// The bytes of regular file `path`, at most `limit` of them.
pub fn read_bytes(path: &Path, limit: u64) -> Result<Vec<u8>, Refusal> {
    let (file, len) = open_regular(path, limit)?;
    let mut bytes = Vec::with_capacity(len.min(limit) as usize);
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| Refusal::Io(e.to_string()))?;
    if bytes.len() as u64 > limit {
        return Err(Refusal::TooLarge {
            size: format!("more than {limit}"),
            limit,
        });
    }
    Ok(bytes)
}

/// The text of regular file `path`, at most `limit` bytes of UTF-8.
pub fn read_text(path: &Path, limit: u64) -> Result<String, Refusal> {
    String::from_utf8(read_bytes(path, limit)?).map_err(|_| Refusal::NotText)
}

/// Why a path is not inside its root.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Escape {
    #[error("cannot resolve: {0}")]
    Unresolved(String),
    #[error("resolves to {}, outside {}", resolved.display(), root.display())]
    Outside { resolved: PathBuf, root: PathBuf },
}

/// `path` with `..` and every symbolic link resolved, if it exists and lies inside `root`
/// (itself resolved). Paths that do not exist cannot be resolved and are refused.
pub fn within(root: &Path, path: &Path) -> Result<PathBuf, Escape> {
    let root = std::fs::canonicalize(root).map_err(|e| Escape::Unresolved(e.to_string()))?;
    let resolved = std::fs::canonicalize(path).map_err(|e| Escape::Unresolved(e.to_string()))?;
    if resolved.starts_with(&root) {
        Ok(resolved)
    } else {
        Err(Escape::Outside { resolved, root })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_small_regular_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.toml");
        std::fs::write(&p, "x = 1\n").unwrap();
        assert_eq!(read_text(&p, 6).unwrap(), "x = 1\n");
        assert!(matches!(read_text(&p, 5), Err(Refusal::TooLarge { .. })));
    }

    #[test]
    fn refuses_folders_devices_and_proc() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(
            read_text(dir.path(), 100),
            Err(Refusal::NotRegular("a folder"))
        );
        #[cfg(unix)]
        assert_eq!(
            read_text(Path::new("/dev/zero"), 100),
            Err(Refusal::NotRegular("a character device"))
        );
        #[cfg(target_os = "linux")]
        assert_eq!(
            read_text(Path::new("/proc/self/environ"), 1 << 20),
            Err(Refusal::Pseudo("proc"))
        );
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_refused_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("pipe");
        rustix::fs::mkfifoat(rustix::fs::CWD, &p, rustix::fs::Mode::from_raw_mode(0o600)).unwrap();
        assert_eq!(
            read_text(&p, 100),
            Err(Refusal::NotRegular("a FIFO (named pipe)"))
        );
    }

    #[cfg(unix)]
    #[test]
    fn within_resolves_dot_dot_and_links() {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path().join("root");
        std::fs::create_dir_all(root.join("sub")).unwrap();
        std::fs::write(root.join("sub/a.toml"), "").unwrap();
        std::fs::write(dir.path().join("secret"), "").unwrap();
        std::os::unix::fs::symlink(dir.path().join("secret"), root.join("link")).unwrap();
        assert!(within(&root, &root.join("sub/../sub/a.toml")).is_ok());
        assert!(matches!(
            within(&root, &root.join("sub/../../secret")),
            Err(Escape::Outside { .. })
        ));
        assert!(matches!(
            within(&root, &root.join("link")),
            Err(Escape::Outside { .. })
        ));
        assert!(matches!(
            within(&root, &root.join("missing")),
            Err(Escape::Unresolved(_))
        ));
    }
}
