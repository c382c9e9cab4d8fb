//! The invariants ARCHITECTURE.md states, checked on the source tree: which modules may import
//! which, where wgpu lives, and the size limits that keep files and functions readable.

use std::path::{Path, PathBuf};

/// Every `.rs` file under `src/`, with its path relative to `src/` ('/'-separated).
fn sources() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = Vec::new();
    let mut stack: Vec<PathBuf> = vec![root.clone()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p
                    .strip_prefix(&root)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                out.push((rel, std::fs::read_to_string(&p).unwrap()));
            }
        }
    }
    out.sort();
    assert!(out.len() > 40, "found the sources");
    out
}

/// The code of a file without its comments (so a doc may name what the code must not use).
fn code(text: &str) -> String {
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn only_render_uses_wgpu() {
    let bad: Vec<String> = sources()
        .into_iter()
        .filter(|(path, text)| !path.starts_with("render/") && text.contains("wgpu"))
        .map(|(path, _)| path)
        .collect();
    assert!(bad.is_empty(), "mention wgpu outside src/render/: {bad:?}");
}

/// Modules (by folder or file under src/) and the crate modules they must not import.
const FORBIDDEN: &[(&str, &[&str])] = &[
    (
        "kinematics/",
        &[
            "control", "dynamics", "draw", "plot", "view", "render", "output", "scenario",
            "compare", "cmd", "error",
        ],
    ),
    (
        "control/",
        &[
            "draw", "plot", "view", "render", "output", "scenario", "compare", "cmd",
        ],
    ),
    (
        "dynamics/",
        &[
            "draw", "plot", "view", "render", "output", "scenario", "compare", "cmd",
        ],
    ),
    (
        "draw/",
        &[
            "kinematics",
            "control",
            "dynamics",
            "plot",
            "view",
            "render",
            "output",
            "scenario",
            "cmd",
        ],
    ),
    (
        "plot/",
        &[
            "kinematics",
            "control",
            "dynamics",
            "view",
            "render",
            "output",
            "scenario",
            "cmd",
        ],
    ),
    (
        "scenario/",
        &["view", "render", "raster", "output", "compare", "cmd"],
    ),
    ("view/", &["render", "raster", "output", "compare", "cmd"]),
    (
        "output/",
        &[
            "view", "render", "raster", "control", "cmd", "compare", "error",
        ],
    ),
    (
        "render/",
        &["output", "compare", "cmd", "scenario", "raster"],
    ),
    // The CPU renderer draws primitives and a frame plan: no GPU, files, commands or scenarios.
    (
        "raster/",
        &[
            "render", "output", "compare", "cmd", "scenario", "control", "dynamics",
        ],
    ),
    // Vector output turns primitives into SVG and PDF: no robots, plots, GPUs, files or commands.
    (
        "vector/",
        &[
            "kinematics",
            "control",
            "dynamics",
            "plot",
            "view",
            "render",
            "output",
            "scenario",
            "compare",
            "cmd",
            "error",
        ],
    ),
    (
        "compare/",
        &["view", "render", "cmd", "scenario", "kinematics"],
    ),
];

#[test]
fn dependencies_point_down() {
    for (path, text) in sources() {
        let text = code(&text);
        for (prefix, banned) in FORBIDDEN {
            if !path.starts_with(prefix) {
                continue;
            }
            for m in *banned {
                for pattern in [
                    format!("crate::{m}::"),
                    format!("crate::{m};"),
                    format!("crate::{m}}}"),
                    format!("crate::{{{m}"),
                ] {
                    assert!(!text.contains(&pattern), "{path} imports crate::{m}");
                }
                if *m == "error" {
                    assert!(
                        !text.contains("crate::Error"),
                        "{path} uses the top-level crate::Error"
                    );
                }
            }
        }
    }
}

#[test]
fn no_file_over_600_lines() {
    for (path, text) in sources() {
        let n = text.lines().count();
        assert!(n <= 600, "src/{path} has {n} lines");
    }
}

/// (name, first line, length in lines) of every function with a body, found by rustfmt's layout:
/// a `fn` line, then the first line at its indentation that closes the body.
fn functions(text: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim_start();
        let Some(pos) = t.find("fn ") else { continue };
        let head = &t[..pos];
        let is_fn = head.split_whitespace().all(|w| {
            [
                "pub",
                "pub(crate)",
                "pub(super)",
                "const",
                "async",
                "unsafe",
                "extern",
            ]
            .contains(&w)
        });
        if !is_fn || t.starts_with("//") {
            continue;
        }
        let indent = l.len() - t.len();
        // A declaration without a body ends with `;` before any `{`.
        let mut j = i;
        while j < lines.len()
            && !lines[j].trim_end().ends_with('{')
            && !lines[j].trim_end().ends_with(';')
        {
            j += 1;
        }
        if j >= lines.len() || lines[j].trim_end().ends_with(';') {
            continue;
        }
        if lines[j].trim_end().ends_with('}') {
            continue; // a one-line body
        }
        let close = format!("{}}}", " ".repeat(indent));
        if let Some(end) = (j + 1..lines.len()).find(|&k| lines[k].trim_end() == close) {
            let name = t[pos + 3..]
                .split(['(', '<'])
                .next()
                .unwrap_or("")
                .to_string();
            out.push((name, i + 1, end - i + 1));
        }
    }
    out
}

#[test]
fn the_function_finder_measures_what_it_should() {
    let src = "fn a() {\n    1;\n}\n\npub fn b(\n    x: u8,\n) -> u8 {\n    x\n}\ntrait T {\n    fn c(&self);\n}\n";
    assert_eq!(
        functions(src),
        vec![("a".to_string(), 1, 3), ("b".to_string(), 5, 5)]
    );
}

#[test]
fn no_function_over_120_lines() {
    for (path, text) in sources() {
        for (name, line, len) in functions(&text) {
            assert!(len <= 120, "src/{path}:{line}: fn {name} has {len} lines");
        }
    }
}

#[test]
fn every_module_says_what_it_is_for() {
    for (path, text) in sources() {
        assert!(
            text.trim_start().starts_with("//!"),
            "src/{path} does not start with a //! module doc"
        );
    }
}

#[test]
fn errors_are_typed() {
    for (path, text) in sources() {
        let text = code(&text);
        // Clap's value parsers return String errors by clap's own contract.
        if path.starts_with("cmd/") {
            continue;
        }
        for l in text.lines() {
            assert!(
                !(l.contains("Result<") && l.contains(", String>")),
                "src/{path}: `{}` returns a String error",
                l.trim()
            );
        }
    }
}

/// Files from outside are read only through `infile` (or `compare::input`, for PNGs, by the
/// same rules): no other code calls the unbounded readers. Test modules and the files that
/// only open folders wmr itself wrote (to sync them) are left out.
#[test]
fn files_from_outside_are_read_through_infile() {
    const READERS: &[&str] = &["infile.rs", "compare/input.rs"];
    // Opens only folders and files of its own staging folders, to sync them.
    const OWN_FILES: &[&str] = &["output/mod.rs"];
    let calls = [
        "fs::read_to_string(",
        "fs::read(",
        "File::open(",
        "read_to_string(&mut",
    ];
    for (path, text) in sources() {
        if READERS.contains(&path.as_str())
            || OWN_FILES.contains(&path.as_str())
            || path.ends_with("/tests.rs")
            || path.contains("/tests/")
        {
            continue;
        }
        let text = code(&text);
        let end = ["#[cfg(test)]", "#[cfg(all(test"]
            .iter()
            .filter_map(|m| text.find(m))
            .min()
            .unwrap_or(text.len());
        let text = &text[..end];
        for (i, l) in text.lines().enumerate() {
            for c in calls {
                assert!(
                    !l.contains(c),
                    "src/{path}:{}: `{}` reads a file without infile's bounds",
                    i + 1,
                    l.trim()
                );
            }
        }
    }
}
