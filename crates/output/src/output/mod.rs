//! Files written from a finished run: the trajectory CSV, the JSON summary, PNG frames, GIF
//! and MP4 (through one [`frames::FrameSink`]).
//!
//! Every file is written under a temporary name in its destination folder and renamed into
//! place, so a reader never sees half a file and a failed run leaves no partial output (the
//! temporary file is created exclusively, never through a link, and removed when the write or
//! the rename fails). This
//! module formats data and reports its own [`WriteError`]s; it does not simulate, parse
//! scenarios or draw, and knows nothing of the commands.

pub mod csv;
pub mod frames;
pub mod gif;
pub mod leftovers;
pub mod lock;
pub mod model;
pub mod overview;
pub mod png;
pub mod summary;
pub mod transaction;
pub mod video;

use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A file or folder that could not be written, with the reason.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}", wmr_base::shown::path(path))]
pub struct WriteError {
    pub path: PathBuf,
    #[source]
    pub source: std::io::Error,
}

impl WriteError {
    pub fn new(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self {
            path: path.into(),
            source,
        }
    }
}

/// Why writing a run's outputs failed.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error(transparent)]
    Write(#[from] WriteError),
    /// A writer thread panicked: a bug, not bad input.
    #[error("the {0} panicked")]
    Panicked(&'static str),
}

/// Creates a folder and its parents.
pub fn create_dir(dir: &Path) -> Result<(), WriteError> {
    fs::create_dir_all(dir).map_err(|e| WriteError::new(dir, e))
}

/// A file written under a temporary name beside its destination and renamed into place by
/// [`AtomicFile::commit`]; dropped without a commit, the temporary file is removed.
pub struct AtomicFile {
    path: std::path::PathBuf,
    tmp: std::path::PathBuf,
    writer: Option<BufWriter<fs::File>>,
    /// Sync the file before the rename (off inside a transaction's staging folder, which
    /// its commit syncs once for all its files).
    sync: bool,
}

impl AtomicFile {
    pub fn create(path: &Path) -> Result<Self, WriteError> {
        let dir = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("output");
        let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
        // A file of this name is this process's own, or a dead one's of the same number: its
        // name goes (a link is not followed) and the file is made anew.
        let _ = fs::remove_file(&tmp);
        let file = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(|e| WriteError::new(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            writer: Some(BufWriter::new(file)),
            sync: true,
        })
    }

    /// [`AtomicFile::create`] for a file inside a transaction's staging folder: not synced on
    /// its own, as [`transaction::Transaction::commit`] syncs the whole folder before it is
    /// put in place (one flush instead of one per frame).
    pub fn create_in_staging(path: &Path) -> Result<Self, WriteError> {
        let mut f = Self::create(path)?;
        f.sync = false;
        Ok(f)
    }

    pub fn writer(&mut self) -> &mut BufWriter<fs::File> {
        self.writer.as_mut().expect("not yet committed")
    }

    /// Flushes, syncs and renames the file into place; on failure the temporary file is
    /// removed.
    pub fn commit(mut self) -> Result<(), WriteError> {
        let w = self.writer.take().expect("committed once");
        let result = (|| {
            let file = w.into_inner().map_err(|e| e.into_error())?;
            if self.sync {
                file.sync_all()?;
            }
            fs::rename(&self.tmp, &self.path)
        })();
        result.map_err(|e| {
            let _ = fs::remove_file(&self.tmp);
            WriteError::new(&self.path, e)
        })
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writer().write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.writer().flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.is_some() {
            self.writer = None;
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `path` through `fill`, via a temporary file in the same folder and a rename.
pub fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let mut f = AtomicFile::create(path)?;
    fill(f.writer()).map_err(|e| WriteError::new(path, e))?;
    f.commit()
}

/// [`write_atomically`] for a file inside a transaction's staging folder: not synced on its
/// own, as the transaction's commit syncs the whole folder once.
pub fn write_in_staging(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let mut f = AtomicFile::create_in_staging(path)?;
    fill(f.writer()).map_err(|e| WriteError::new(path, e))?;
    f.commit()
}

/// Flushes everything written under `dir` to the disk: one `syncfs` of its filesystem on
/// Linux, each file's own sync elsewhere.
pub(crate) fn sync_contents(dir: &Path) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        let d = fs::File::open(dir)?;
        rustix::fs::syncfs(&d)?;
        Ok(())
    }
    #[cfg(not(target_os = "linux"))]
    {
        let mut stack = vec![dir.to_path_buf()];
        while let Some(d) = stack.pop() {
            for e in fs::read_dir(&d)? {
                let e = e?;
                if e.file_type()?.is_dir() {
                    stack.push(e.path());
                } else {
                    fs::File::open(e.path())?.sync_all()?;
                }
            }
        }
        Ok(())
    }
}

pub(crate) fn sync_dir(dir: &Path) {
    // Durability of the renames; not every platform can open a folder to sync it.
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
}
