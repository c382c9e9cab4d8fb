//! `wmr check DIR --scenarios GLOB`: the scenario files the patterns match, and which of them
//! no golden set draws. The patterns come from the command line (a CI job's configuration),
//! not from a manifest; the search is bounded all the same (depth and entries), and a pattern
//! that matches no file is a usage error, so that a typo cannot make coverage pass.

use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};

use crate::Error;
use wmr_base::shown;

/// Deepest folder a pattern's search goes below its literal prefix, and most entries seen.
const MAX_DEPTH: usize = 16;
const MAX_ENTRIES: usize = 100_000;

/// The folder a pattern's search starts in: its components before the first one with a glob
/// character (`.` when the first one has).
fn literal_prefix(pattern: &str) -> PathBuf {
    let mut base = PathBuf::new();
    for c in Path::new(pattern).components() {
        let glob =
            matches!(c, Component::Normal(s) if s.to_string_lossy().contains(['*', '?', '[', '{']));
        if glob {
            break;
        }
        base.push(c);
    }
    if base.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        base
    }
}

/// The files `patterns` match (globs over paths as written, `*` within one folder, `**` across
/// folders), sorted and unique.
pub fn expand(patterns: &[String]) -> Result<Vec<PathBuf>, Error> {
    let mut found = BTreeSet::new();
    for pattern in patterns {
        let glob = globset::GlobBuilder::new(pattern)
            .literal_separator(true)
            .build()
            .map_err(|e| Error::Usage(format!("--scenarios `{}`: {e}", shown::text(pattern))))?
            .compile_matcher();
        let base = literal_prefix(pattern);
        let mut hits = 0usize;
        let mut seen = 0usize;
        let mut stack = vec![(base.clone(), 0usize)];
        if base.is_file() && glob.is_match(&base) {
            hits += 1;
            found.insert(base.clone());
        }
        while let Some((dir, depth)) = stack.pop() {
            for e in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
                seen += 1;
                if seen > MAX_ENTRIES {
                    return Err(Error::Usage(format!(
                        "--scenarios `{}`: more than {MAX_ENTRIES} entries below {}; name a narrower folder",
                        shown::text(pattern),
                        shown::path(&base)
                    )));
                }
                let p = if dir == Path::new(".") {
                    PathBuf::from(e.file_name())
                } else {
                    e.path()
                };
                let Ok(kind) = e.file_type() else { continue };
                if kind.is_dir() {
                    if depth < MAX_DEPTH {
                        stack.push((p, depth + 1));
                    }
                } else if glob.is_match(&p) && p.is_file() {
                    hits += 1;
                    found.insert(p);
                }
            }
        }
        if hits == 0 {
            return Err(Error::Usage(format!(
                "--scenarios `{}` matches no file",
                shown::text(pattern)
            )));
        }
    }
    Ok(found.into_iter().collect())
}

/// The files of `matched` that no set's scenario file (`drawn`, as the sets resolve them) is,
/// compared as real paths; as matched.
pub fn uncovered(matched: &[PathBuf], drawn: &[PathBuf]) -> Vec<String> {
    let real = |p: &Path| std::fs::canonicalize(p).ok();
    let drawn: BTreeSet<PathBuf> = drawn.iter().filter_map(|p| real(p)).collect();
    matched
        .iter()
        .filter(|m| real(m).is_none_or(|r| !drawn.contains(&r)))
        .map(|m| m.to_string_lossy().replace('\\', "/"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pattern_searches_from_its_literal_folders() {
        assert_eq!(literal_prefix("scenarios/*.toml"), Path::new("scenarios"));
        assert_eq!(literal_prefix("a/b/**/c.toml"), Path::new("a/b"));
        assert_eq!(literal_prefix("*.toml"), Path::new("."));
        assert_eq!(literal_prefix("x/y.toml"), Path::new("x/y.toml"));
    }

    #[test]
    fn matched_files_without_a_set_are_uncovered_and_a_typo_is_refused() {
        let t = tempfile::tempdir().unwrap();
        let d = t.path().join("sc");
        std::fs::create_dir_all(d.join("deep")).unwrap();
        for f in ["a.toml", "b.toml", "deep/c.toml", "notes.md"] {
            std::fs::write(d.join(f), "").unwrap();
        }
        let pat = |p: &str| vec![format!("{}/{p}", d.display())];
        let flat = expand(&pat("*.toml")).unwrap();
        assert_eq!(flat, [d.join("a.toml"), d.join("b.toml")]);
        let all = expand(&pat("**/*.toml")).unwrap();
        assert_eq!(all.len(), 3, "{all:?}");
        let drawn = [d.join("deep/../a.toml")];
        let left = uncovered(&all, &drawn);
        assert_eq!(left.len(), 2, "{left:?}");
        assert!(left.iter().all(|l| !l.ends_with("/a.toml")), "{left:?}");
        let e = expand(&pat("*.tmol")).unwrap_err();
        assert!(e.to_string().contains("matches no file"), "{e}");
    }
}
