//! Finding the manifests below a folder without leaving a root: a symbolically linked set,
//! folder or manifest is followed only when it resolves inside the root (each folder once, so
//! a link loop ends) and refused otherwise; a folder deeper than the limit is an error, not a
//! skip; wmr's own staging and scratch folders (a writer's set in the making) are not sets.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use super::{FILE, ManifestError};
use wmr_base::shown;

/// The manifests found, sorted, as paths below the folder searched (links not resolved, so
/// labels read as the folder does).
pub type Found = Vec<PathBuf>;

/// Whether `name` is a folder or file wmr writes while a command runs and removes after it
/// (`.NAME.wmr-staging-PID`, `.NAME.wmr-old-PID`, `...-abandoned`, `wmr-scratch-...`, and
/// the lock `.NAME.wmr-lock`; see `output::transaction`): never part of a golden set.
pub fn is_wmr_scratch(name: &str) -> bool {
    name.starts_with("wmr-scratch-")
        || name.ends_with("-abandoned")
        || (name.starts_with('.')
            && (name.contains(".wmr-staging-")
                || name.contains(".wmr-old-")
                || name.ends_with(".wmr-lock")))
}

/// Every manifest under `dir` (itself included), sorted; at most `limit`. `dir` must lie inside
/// `root`; links are followed only inside it. A folder more than `depth` levels below `dir` is
/// an error naming it.
pub fn find(dir: &Path, root: &Path, depth: usize, limit: usize) -> Result<Found, ManifestError> {
    let read = |p: &Path, why: String| ManifestError::Read {
        path: p.to_path_buf(),
        why,
    };
    let root = std::fs::canonicalize(root).map_err(|e| read(root, e.to_string()))?;
    let mut seen = BTreeSet::new();
    let mut found = Vec::new();
    let mut stack = vec![(dir.to_path_buf(), 0usize)];
    while let Some((d, level)) = stack.pop() {
        let real = std::fs::canonicalize(&d).map_err(|e| read(&d, e.to_string()))?;
        if !seen.insert(real) {
            continue; // reached again through a link: already searched
        }
        if level > depth {
            return Err(read(
                &d,
                format!(
                    "more than {depth} folders below {}; wmr check searches that deep \
                     (check a folder nearer the sets)",
                    shown::path(dir)
                ),
            ));
        }
        let entries = std::fs::read_dir(&d).map_err(|e| read(&d, e.to_string()))?;
        for e in entries {
            let e = e.map_err(|e| read(&d, e.to_string()))?;
            let name = e.file_name();
            if is_wmr_scratch(&name.to_string_lossy()) {
                continue;
            }
            let p = e.path();
            let kind = e.file_type().map_err(|e| read(&p, e.to_string()))?;
            // A link to a folder or a link named golden.toml must stay inside the root; other
            // links are files a manifest may name, checked where it names them.
            let is_dir = if kind.is_symlink() {
                let to_dir = p.is_dir();
                if to_dir || name == FILE {
                    linked(&root, &p)?;
                }
                to_dir
            } else {
                kind.is_dir()
            };
            if is_dir {
                stack.push((p, level + 1));
            } else if name == FILE {
                // Whatever it is (a FIFO, a device), reading it says why it cannot be used.
                found.push(p);
                if found.len() > limit {
                    return Err(read(dir, format!("more than {limit} manifests")));
                }
            }
        }
    }
    found.sort();
    Ok(found)
}

/// Where link `p` leads, if that is inside `root`; otherwise a refusal naming it.
fn linked(root: &Path, p: &Path) -> Result<PathBuf, ManifestError> {
    wmr_base::infile::within(root, p).map_err(|e| ManifestError::Refused {
        path: p.to_path_buf(),
        key: "symbolic link".into(),
        why: format!(
            "{e}; wmr check follows links only inside the root {} (`--root` names another)",
            shown::path(root)
        ),
    })
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    fn set(dir: &Path) {
        std::fs::create_dir_all(dir).unwrap();
        std::fs::write(dir.join(FILE), "").unwrap();
    }

    #[test]
    fn links_inside_the_root_are_followed_once_and_outside_refused() {
        let t = tempfile::tempdir().unwrap();
        let (root, out) = (t.path().join("root"), t.path().join("out"));
        set(&root.join("g/a"));
        set(&root.join("elsewhere/b"));
        set(&out.join("c"));
        std::os::unix::fs::symlink(root.join("elsewhere/b"), root.join("g/b")).unwrap();
        // A loop: g/a/up -> g.
        std::os::unix::fs::symlink(root.join("g"), root.join("g/a/up")).unwrap();
        let found = find(&root.join("g"), &root, 8, 100).unwrap();
        assert_eq!(
            found,
            [root.join("g/a").join(FILE), root.join("g/b").join(FILE)]
        );
        std::os::unix::fs::symlink(out.join("c"), root.join("g/c")).unwrap();
        let e = find(&root.join("g"), &root, 8, 100)
            .unwrap_err()
            .to_string();
        assert!(e.contains("g/c: key `symbolic link`: resolves to"), "{e}");
        assert!(e.contains("outside"), "{e}");
    }

    #[test]
    fn too_deep_is_an_error_and_staging_folders_are_skipped() {
        let t = tempfile::tempdir().unwrap();
        let deep = t.path().join("a/b/c/d");
        set(&deep);
        let e = find(t.path(), t.path(), 3, 100).unwrap_err().to_string();
        assert!(e.contains("a/b/c/d: more than 3 folders below"), "{e}");
        assert_eq!(find(t.path(), t.path(), 4, 100).unwrap().len(), 1);
        set(&t.path().join(".s.wmr-staging-12"));
        set(&t.path().join(".s.wmr-old-12"));
        set(&t.path().join(".s.wmr-staging-12-abandoned"));
        set(&t.path().join("wmr-scratch-1-0"));
        assert_eq!(find(t.path(), t.path(), 4, 100).unwrap().len(), 1);
        assert!(is_wmr_scratch(".s.wmr-lock") && !is_wmr_scratch("s.wmr-staging"));
    }
}
