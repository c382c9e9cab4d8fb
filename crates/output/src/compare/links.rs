//! Links from a report to the files it shows: a path relative to the report's own folder,
//! computed lexically between the absolute forms of both (so `--diff-dir diffs --report
//! sub/summary.md` links `../diffs/...`), written as a URL path. Knows nothing of what the
//! files hold.

use std::path::{Component, Path, PathBuf};

use super::report::url_path;

/// `path` made absolute (against the working folder) with `.` and `..` resolved lexically:
/// no file is looked at, so a link below a symbolic link is taken as written.
pub fn absolute(path: &Path) -> PathBuf {
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                // `..` of the root is the root.
                if out.parent().is_some() {
                    out.pop();
                }
            }
            c => out.push(c),
        }
    }
    out
}

/// `to` relative to the folder `from`: `..` for each of `from`'s folders below the two paths'
/// common part, then the rest of `to`; `.` when they are the same. Where the two have no common
/// root (another drive on Windows) `to`'s absolute form.
pub fn relative(from: &Path, to: &Path) -> PathBuf {
    let (from, to) = (absolute(from), absolute(to));
    let (f, t): (Vec<Component>, Vec<Component>) =
        (from.components().collect(), to.components().collect());
    if f.first() != t.first() {
        return to;
    }
    let common = f.iter().zip(&t).take_while(|(a, b)| a == b).count();
    let mut rel = PathBuf::new();
    for _ in common..f.len() {
        rel.push("..");
    }
    for c in &t[common..] {
        rel.push(c);
    }
    if rel.as_os_str().is_empty() {
        rel.push(".");
    }
    rel
}

/// A Markdown link target from the folder `from` to `to`: [`relative`] with `/` between its
/// parts, percent-encoded ([`url_path`]).
pub fn link(from: &Path, to: &Path) -> String {
    let rel = relative(from, to);
    let parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    url_path(&parts.join("/"))
}

/// The folder a report at `report` links from: its parent (the working folder for a bare
/// file name).
pub fn report_folder(report: &Path) -> PathBuf {
    match report.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn links_climb_out_of_the_report_folder_and_into_siblings() {
        let cwd = std::env::current_dir().unwrap();
        let rel = |a: &str, b: &str| link(Path::new(a), Path::new(b));
        assert_eq!(rel("sub", "diffs/a/x.png"), "../diffs/a/x.png");
        assert_eq!(rel(".", "diffs/a/x.png"), "diffs/a/x.png");
        assert_eq!(
            rel("reports/md", "out/diffs/x.png"),
            "../../out/diffs/x.png"
        );
        assert_eq!(rel("r", "r/diffs/x.png"), "diffs/x.png");
        assert_eq!(rel("r/./s/..", "r/d/../diffs/x.png"), "diffs/x.png");
        assert_eq!(rel("r", "r"), ".");
        let abs = cwd.join("diffs/a b.png");
        assert_eq!(rel("sub", abs.to_str().unwrap()), "../diffs/a%20b.png");
        assert_eq!(
            link(&cwd.join("x/y"), Path::new("x/z.png")),
            "../z.png",
            "absolute and relative forms meet"
        );
        assert_eq!(report_folder(Path::new("summary.md")), Path::new("."));
        assert_eq!(report_folder(Path::new("sub/summary.md")), Path::new("sub"));
    }

    #[test]
    fn parent_of_the_root_is_the_root() {
        assert_eq!(absolute(Path::new("/../../a/./b/..")), Path::new("/a"));
    }
}
