//! What Cargo cannot check about wmr's layering, checked on the source tree and on Cargo's own
//! view of the workspace: the layer crates and the order of their dependencies (from
//! `cargo metadata`), what the model crate and the lean build leave out (from `cargo tree`),
//! the rules between modules inside a crate (no cycle, no upward import), where wgpu and
//! unbounded file reads may appear, and the size limits that keep files and functions
//! readable. ARCHITECTURE.md states each rule; this file is where it can fail.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.rs` file of the workspace's code (`src/` and `crates/*/src/`), with its path
/// relative to the workspace root ('/'-separated).
fn sources() -> Vec<(String, String)> {
    let mut roots = vec![root().join("src")];
    for e in std::fs::read_dir(root().join("crates")).unwrap().flatten() {
        roots.push(e.path().join("src"));
    }
    let mut out = Vec::new();
    let mut stack: Vec<PathBuf> = roots;
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p
                    .strip_prefix(root())
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                out.push((rel, std::fs::read_to_string(&p).unwrap()));
            }
        }
    }
    out.sort();
    assert!(out.len() > 100, "found the sources ({})", out.len());
    out
}

/// The code of a file without its comments (so a doc may name what the code must not use).
fn code(text: &str) -> String {
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The code of a file before its test module, if any.
fn code_before_tests(text: &str) -> String {
    let text = code(text);
    let end = ["#[cfg(test)]", "#[cfg(all(test"]
        .iter()
        .filter_map(|m| text.find(m))
        .min()
        .unwrap_or(text.len());
    text[..end].to_string()
}

/// The layer crates, lowest first, and the workspace crates each may depend on. A crate not
/// listed here fails the test, so a new crate is placed in the order on purpose.
const LAYERS: &[(&str, &[&str])] = &[
    ("wmr-base", &[]),
    ("wmr-model", &["wmr-base"]),
    ("wmr-draw", &["wmr-base", "wmr-model"]),
    ("wmr-gpu", &["wmr-base", "wmr-model", "wmr-draw"]),
    ("wmr-output", &["wmr-base", "wmr-model", "wmr-draw"]),
    (
        "wmr-app",
        &["wmr-base", "wmr-model", "wmr-draw", "wmr-gpu", "wmr-output"],
    ),
    ("wmr", &["wmr-app"]),
];

fn cargo(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn the_layer_crates_depend_only_downwards() {
    let meta: serde_json::Value = serde_json::from_str(&cargo(&[
        "metadata",
        "--format-version",
        "1",
        "--no-deps",
        "--locked",
        "--offline",
    ]))
    .unwrap();
    let allowed: BTreeMap<&str, &[&str]> = LAYERS.iter().copied().collect();
    let mut seen = BTreeSet::new();
    for pkg in meta["packages"].as_array().unwrap() {
        let name = pkg["name"].as_str().unwrap();
        let ok = allowed
            .get(name)
            .unwrap_or_else(|| panic!("workspace crate {name} is not in LAYERS"));
        seen.insert(name);
        for dep in pkg["dependencies"].as_array().unwrap() {
            let dep_name = dep["name"].as_str().unwrap();
            let is_normal = dep["kind"].is_null();
            if allowed.contains_key(dep_name) && is_normal {
                assert!(
                    ok.contains(&dep_name),
                    "{name} depends on {dep_name}, which is not below it"
                );
            }
        }
        // Nothing can depend on the CLI: the root package is a binary and nothing else.
        if name == "wmr" {
            let kinds: Vec<&str> = pkg["targets"]
                .as_array()
                .unwrap()
                .iter()
                .flat_map(|t| t["kind"].as_array().unwrap())
                .filter_map(|k| k.as_str())
                .collect();
            assert!(
                !kinds.contains(&"lib"),
                "the CLI crate has a library target"
            );
            assert!(kinds.contains(&"bin"));
        }
    }
    assert_eq!(seen.len(), LAYERS.len(), "every layer is a workspace crate");
}

/// The crates in `package`'s normal dependency tree, under the given extra flags.
fn tree(package: &str, flags: &[&str]) -> BTreeSet<String> {
    let mut args = vec![
        "tree",
        "--locked",
        "--offline",
        "-e",
        "normal",
        "--prefix",
        "none",
        "--format",
        "{p}",
        "-p",
        package,
    ];
    args.extend_from_slice(flags);
    cargo(&args)
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .map(str::to_string)
        .collect()
}

#[test]
fn the_model_has_no_image_gpu_or_video_code_and_the_lean_build_has_no_gpu_or_video() {
    let model = tree("wmr-model", &[]);
    assert!(model.contains("nalgebra"), "the tree was read: {model:?}");
    for banned in [
        "wgpu",
        "naga",
        "image",
        "openh264",
        "mp4",
        "tiny-skia",
        "png",
    ] {
        assert!(!model.contains(banned), "wmr-model depends on {banned}");
    }
    let lean = tree("wmr", &["--no-default-features"]);
    assert!(lean.contains("wmr-app") && lean.contains("tiny-skia"));
    for banned in ["wgpu", "naga", "openh264", "mp4", "wmr-gpu"] {
        assert!(!lean.contains(banned), "the lean build depends on {banned}");
    }
    let full = tree("wmr", &[]);
    for wanted in ["wgpu", "openh264", "mp4", "wmr-gpu"] {
        assert!(full.contains(wanted), "the default build lacks {wanted}");
    }
}

#[test]
fn only_the_gpu_crate_uses_wgpu() {
    let bad: Vec<String> = sources()
        .into_iter()
        .filter(|(path, text)| !path.starts_with("crates/gpu/") && code(text).contains("wgpu"))
        .map(|(path, _)| path)
        .collect();
    assert!(bad.is_empty(), "mention wgpu outside crates/gpu/: {bad:?}");
}

/// The crate (its `src` folder) and top-level module a source file belongs to:
/// `crates/model/src/scenario/file.rs` -> ("crates/model/src", "scenario").
fn module_of(path: &str) -> (String, String) {
    let (krate, rest) = path
        .rsplit_once("src/")
        .map(|(k, r)| (format!("{k}src"), r))
        .unwrap();
    let top = rest.split('/').next().unwrap().trim_end_matches(".rs");
    (krate, top.to_string())
}

/// Per crate, the top-level modules each top-level module names through `crate::`.
fn module_edges() -> BTreeMap<String, BTreeMap<String, BTreeSet<String>>> {
    let mut edges: BTreeMap<String, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for (path, text) in sources() {
        let (krate, from) = module_of(&path);
        let crate_edges = edges.entry(krate).or_default();
        let out = crate_edges.entry(from.clone()).or_default();
        let text = code(&text);
        for (i, _) in text.match_indices("crate::") {
            let before = text[..i].chars().last();
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$') {
                continue;
            }
            let name: String = text[i + 7..]
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            // Items of the crate root (`crate::Error`) are not modules of their own.
            if !name.is_empty() && name != from && name.chars().next().unwrap().is_lowercase() {
                out.insert(name);
            }
        }
    }
    edges
}

#[test]
fn no_module_imports_a_module_that_imports_it_back() {
    for (krate, edges) in module_edges() {
        // Depth-first search for a cycle among the crate's top-level modules.
        fn visit<'a>(
            m: &'a str,
            edges: &'a BTreeMap<String, BTreeSet<String>>,
            path: &mut Vec<&'a str>,
            done: &mut BTreeSet<&'a str>,
        ) -> Option<Vec<String>> {
            if let Some(at) = path.iter().position(|p| *p == m) {
                return Some(path[at..].iter().map(|s| s.to_string()).collect());
            }
            if !done.insert(m) {
                return None;
            }
            path.push(m);
            for next in edges.get(m).into_iter().flatten() {
                if let Some(cycle) = visit(next, edges, path, done) {
                    return Some(cycle);
                }
            }
            path.pop();
            None
        }
        let mut done = BTreeSet::new();
        for m in edges.keys() {
            let cycle = visit(m, &edges, &mut Vec::new(), &mut done);
            assert!(
                cycle.is_none(),
                "{krate}: modules import each other: {cycle:?}"
            );
        }
    }
}

/// Inside a crate, the modules each module must not import (Cargo orders the crates; this
/// orders the modules a crate holds).
const FORBIDDEN: &[(&str, &str, &[&str])] = &[
    (
        "crates/model/src",
        "kinematics",
        &["control", "dynamics", "scenario"],
    ),
    ("crates/model/src", "control", &["dynamics", "scenario"]),
    ("crates/model/src", "dynamics", &["control", "scenario"]),
    (
        "crates/draw/src",
        "draw",
        &["plot", "view", "raster", "vector"],
    ),
    ("crates/draw/src", "plot", &["view", "raster", "vector"]),
    ("crates/draw/src", "view", &["raster", "vector"]),
    ("crates/draw/src", "vector", &["view", "plot"]),
    ("crates/output/src", "output", &["compare"]),
];

#[test]
fn modules_inside_a_crate_point_down() {
    let edges = module_edges();
    for (krate, module, banned) in FORBIDDEN {
        let Some(uses) = edges.get(*krate).and_then(|e| e.get(*module)) else {
            panic!("{krate}/{module} not found");
        };
        for b in *banned {
            assert!(!uses.contains(*b), "{krate}/{module} imports crate::{b}");
        }
    }
    // The finder sees real edges: the drawing crate's view uses its plot module.
    assert!(edges["crates/draw/src"]["view"].contains("plot"));
}

#[test]
fn no_file_over_600_lines() {
    for (path, text) in sources() {
        let n = text.lines().count();
        assert!(n <= 600, "{path} has {n} lines");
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
            assert!(len <= 120, "{path}:{line}: fn {name} has {len} lines");
        }
    }
}

#[test]
fn every_module_says_what_it_is_for() {
    for (path, text) in sources() {
        assert!(
            text.trim_start().starts_with("//!"),
            "{path} does not start with a //! module doc"
        );
    }
}

/// A clap value parser's signature: one `&str` in, `Result<_, String>` out (clap's contract).
fn is_value_parser(line: &str) -> bool {
    let l = line.trim_start();
    (l.starts_with("fn ") || l.starts_with("pub fn ") || l.starts_with("pub(crate) fn "))
        && l.contains("(s: &str) -> Result<")
}

#[test]
fn errors_are_typed() {
    for (path, text) in sources() {
        // Test code may use strings for its own helpers' failures.
        if path.ends_with("/tests.rs") || path.contains("/tests/") {
            continue;
        }
        for l in code_before_tests(&text).lines() {
            let stringly = l.contains("Result<") && l.contains(", String>");
            // Clap's value parsers return String errors by clap's own contract, in the CLI.
            let allowed = path.starts_with("src/cli/") && is_value_parser(l);
            assert!(
                !stringly || allowed,
                "{path}: `{}` returns a String error",
                l.trim()
            );
        }
    }
    assert!(is_value_parser(
        "pub fn positive(s: &str) -> Result<f64, String> {"
    ));
    assert!(!is_value_parser(
        "pub fn new(k: usize) -> Result<Shard, String> {"
    ));
}

/// Files from outside are read only through `infile` (or `compare::input`, for PNGs, by the
/// same rules): no other code calls the unbounded readers. Test modules and the files that
/// only open folders wmr itself wrote (to sync them) are left out.
#[test]
fn files_from_outside_are_read_through_infile() {
    const READERS: &[&str] = &[
        "crates/base/src/infile.rs",
        "crates/output/src/compare/input.rs",
    ];
    // Opens only folders and files of its own staging folders, to sync them.
    const OWN_FILES: &[&str] = &["crates/output/src/output/mod.rs"];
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
        for (i, l) in code_before_tests(&text).lines().enumerate() {
            for c in calls {
                assert!(
                    !l.contains(c),
                    "{path}:{}: `{}` reads a file without infile's bounds",
                    i + 1,
                    l.trim()
                );
            }
        }
    }
}
