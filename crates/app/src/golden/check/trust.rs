//! The trust boundary of a check: golden sets come from pull requests, so every path a
//! manifest names is resolved (`..` and links) against a root, the repository holding the
//! checked folder (the nearest folder above it with a `.git`) or `--root`, and refused without
//! being opened when it lies outside, is not a regular file (a FIFO, a device, `/proc`) or is
//! over its size bound. Only scenario files that passed are ever quoted in an error.

use std::path::{Component, Path, PathBuf};

use crate::Error;
use wmr_base::infile::{self, Escape};
use wmr_base::shown;
use wmr_model::scenario::{Scenario, builtin};
use wmr_output::compare::manifest::{Manifest, ManifestError};

/// The root every manifest's paths must stay inside (resolved, no links).
pub struct Boundary {
    root: PathBuf,
}

/// The repository that holds `dir`: the nearest folder at or above it (resolved) that holds
/// `.git` (a folder, or a file as in a worktree); `dir` itself when there is none.
pub fn repository_root(dir: &Path) -> Result<PathBuf, Error> {
    let real = std::fs::canonicalize(dir)
        .map_err(|e| Error::Usage(format!("{}: cannot resolve: {e}", shown::path(dir))))?;
    Ok(real
        .ancestors()
        .find(|a| std::fs::symlink_metadata(a.join(".git")).is_ok())
        .unwrap_or(&real)
        .to_path_buf())
}

fn refused(manifest: &Path, key: &str, why: String) -> Error {
    Error::Manifest(ManifestError::Refused {
        path: manifest.to_path_buf(),
        key: key.into(),
        why,
    })
}

impl Boundary {
    /// The boundary of a check of `dir`: `root` when given (which must hold `dir`), else the
    /// repository that holds `dir`.
    pub fn new(dir: &Path, root: Option<&Path>) -> Result<Self, Error> {
        let Some(root) = root else {
            return Ok(Boundary {
                root: repository_root(dir)?,
            });
        };
        if !root.is_dir() {
            return Err(Error::Usage(format!(
                "--root {}: no such folder",
                shown::path(root)
            )));
        }
        let real = infile::within(root, dir).map_err(|e| {
            Error::Usage(format!(
                "{}: the checked folder is not inside --root {}: {e}",
                shown::path(dir),
                shown::path(root)
            ))
        })?;
        let root = std::fs::canonicalize(root)
            .map_err(|e| Error::Usage(format!("--root {}: {e}", shown::path(root))))?;
        debug_assert!(real.starts_with(&root));
        Ok(Boundary { root })
    }

    /// The resolved root.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Why `path` (named by `what` in a manifest) is refused, in words.
    fn escape(&self, what: &str, e: Escape) -> String {
        let root = shown::path(&self.root);
        match e {
            Escape::Outside { resolved, .. } => format!(
                "`{}` resolves to {}, outside the root {root}; a golden set may name only \
                 files inside its repository (`wmr check --root DIR` names another root)",
                shown::text(what),
                shown::path(&resolved)
            ),
            Escape::Unresolved(why) => format!(
                "`{}` is not a file inside the root {root}: {why}",
                shown::text(what)
            ),
        }
    }

    /// Reads the manifest at `path` if it (after links) lies inside the root.
    pub fn manifest(&self, path: &Path) -> Result<Manifest, Error> {
        infile::within(&self.root, path).map_err(|e| match e {
            Escape::Unresolved(why) => Error::Manifest(ManifestError::Read {
                path: path.to_path_buf(),
                why: format!("cannot read: {why}"),
            }),
            outside => refused(
                path,
                "symbolic link",
                self.escape(&path.to_string_lossy(), outside),
            ),
        })?;
        Ok(Manifest::read(path)?)
    }

    /// The scenario manifest `m` at `manifest` names: a file relative to the manifest's folder
    /// when there is one, inside the root and within bounds; else a built-in name. A name
    /// that is a path (absolute, or with a separator or `..`) is never taken for a built-in.
    pub fn scenario(&self, manifest: &Path, m: &Manifest) -> Result<Scenario, Error> {
        let dir = manifest.parent().unwrap_or(Path::new("."));
        let name = m.scenario.as_str();
        let mut parts = Path::new(name).components();
        let plain = matches!(
            (parts.next(), parts.next()),
            (Some(Component::Normal(_)), None)
        ) && !name.contains(['/', '\\']);
        let file = dir.join(name);
        if plain && std::fs::symlink_metadata(&file).is_err() {
            return match builtin::find(name) {
                Some(b) => Ok(Scenario::parse(
                    b.source,
                    &format!("builtin:{}", b.name),
                    b.name,
                )?),
                None => Err(refused(
                    manifest,
                    "scenario",
                    format!(
                        "`{}` is neither a file in the set's folder nor a built-in scenario \
                         (`wmr list` names them)",
                        shown::text(name)
                    ),
                )),
            };
        }
        let real = infile::within(&self.root, &file)
            .map_err(|e| refused(manifest, "scenario", self.escape(name, e)))?;
        let src = infile::read_text(&real, wmr_model::scenario::MAX_FILE_BYTES).map_err(|why| {
            refused(
                manifest,
                "scenario",
                format!("`{}` {why}", shown::text(name)),
            )
        })?;
        let stem = file
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scenario");
        // Inside the root and a bounded regular file: its errors may quote it.
        let shown_as = super::entries::resolved_for_display(&file);
        Ok(Scenario::parse(
            &src,
            &shown_as.display().to_string(),
            stem,
        )?)
    }
}

/// The golden file of image `k` (`rel`) of the set in `dir` (manifest `manifest`), resolved:
/// `None` when there is none; refused when it leads out of the set's folder, is not a regular
/// file, or is over the PNG size bound.
pub fn golden_image(
    manifest: &Path,
    dir: &Path,
    k: usize,
    rel: &str,
) -> Result<Option<PathBuf>, Error> {
    let p = dir.join(rel);
    let key = format!("image[{k}].path");
    match std::fs::symlink_metadata(&p) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => {
            return Err(refused(
                manifest,
                &key,
                format!("`{}`: {e}", shown::text(rel)),
            ));
        }
        Ok(_) => {}
    }
    let real = infile::within(dir, &p).map_err(|e| {
        let why = match e {
            Escape::Outside { resolved, .. } => format!(
                "resolves to {}, outside the set's folder",
                shown::path(&resolved)
            ),
            Escape::Unresolved(why) => format!("cannot be resolved: {why}"),
        };
        refused(manifest, &key, format!("`{}` {why}", shown::text(rel)))
    })?;
    infile::open_regular(&real, wmr_output::compare::MAX_FILE_BYTES)
        .map_err(|why| refused(manifest, &key, format!("`{}` {why}", shown::text(rel))))?;
    Ok(Some(real))
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    #[test]
    fn the_root_is_the_nearest_repository() {
        let t = std::env::temp_dir().join(format!("wmr-trust-test-{}", std::process::id()));
        std::fs::create_dir_all(&t).unwrap();
        let real = std::fs::canonicalize(&t).unwrap();
        std::fs::create_dir_all(real.join("repo/tests/golden")).unwrap();
        std::fs::create_dir(real.join("repo/.git")).unwrap();
        let g = real.join("repo/tests/golden");
        assert_eq!(repository_root(&g).unwrap(), real.join("repo"));
        std::fs::remove_dir(real.join("repo/.git")).unwrap();
        assert_eq!(repository_root(&g).unwrap(), g);
        assert!(Boundary::new(&g, Some(&real.join("repo"))).is_ok());
        assert!(Boundary::new(&real, Some(&g)).is_err());
        std::fs::remove_dir_all(&t).unwrap();
    }

    #[test]
    fn manifest_limits_are_the_scenario_limits() {
        use wmr_output::compare::manifest;
        assert_eq!(manifest::MAX_RENDER_SIDE, wmr_model::scenario::MAX_SIDE);
        assert_eq!(
            manifest::MAX_FRAME_COUNT,
            wmr_model::scenario::MAX_STEPS + 1
        );
    }
}
