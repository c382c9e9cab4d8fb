//! Hostile sweeps and shards: `wmr sweep merge` of shards edited after they were written
//! (a shard number out of range, a hash that is not one, a duplicated, missing or
//! non-canonical row, a changed number, a metric name that is a path) is refused with exit 2
//! naming the shard and what is wrong, never a panic, and writes nothing; shard folders are
//! only read; sweep files that are devices, FIFOs or ask for huge sizes return within seconds
//! with exit 2.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::Duration;

const LIMIT: Duration = Duration::from_secs(60);

fn wmr(dir: &Path, args: &[&str]) -> Output {
    common::wmr_within(dir, args, LIMIT)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "wmr failed: {}", stderr(&o));
    o
}

/// Five variants, numbers only.
const SMALL: &str = r#"
scenario = "lecture10-spiral"
[[vary]]
key = "segment[0].wheel_speeds[0]"
values = [0.1, 0.2, 0.3, 0.4, 0.5]
[output]
render = "none"
metrics = ["final_pose"]
"#;

/// Every file and folder under `dir`, with each file's bytes.
fn listing(dir: &Path) -> Vec<(PathBuf, Option<Vec<u8>>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                out.push((p.clone(), None));
                stack.push(p);
            } else {
                out.push((p.clone(), Some(std::fs::read(&p).unwrap())));
            }
        }
    }
    out.sort();
    out
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let dst = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_tree(&e.path(), &dst);
        } else {
            std::fs::copy(e.path(), dst).unwrap();
        }
    }
}

/// Runs the two shards of `sweep` into `a0` and `a1`.
fn shards(d: &Path, sweep: &str) {
    std::fs::write(d.join("s.toml"), sweep).unwrap();
    for k in 0..2 {
        ok(wmr(
            d,
            &[
                "sweep",
                "s.toml",
                "--shard",
                &format!("{k}/2"),
                "--out",
                &format!("a{k}"),
                "--renderer",
                "cpu",
                "-q",
            ],
        ));
    }
}

fn merge(d: &Path, a: &str, b: &str, out: &str) -> Output {
    wmr(
        d,
        &[
            "sweep",
            "merge",
            a,
            b,
            "--out",
            out,
            "--renderer",
            "cpu",
            "-q",
        ],
    )
}

/// The shard `a0` copied to `name`, with `edit` applied to the text of its file `file`.
fn tampered(d: &Path, name: &str, file: &str, edit: impl Fn(&str) -> String) {
    copy_tree(&d.join("a0"), &d.join(name));
    let p = d.join(name).join(file);
    let text = std::fs::read_to_string(&p).unwrap();
    let edited = edit(&text);
    assert_ne!(edited, text, "{name}: the edit changed nothing");
    std::fs::write(&p, edited).unwrap();
}

fn set_json(text: &str, key: &str, value: serde_json::Value) -> String {
    let mut j: serde_json::Value = serde_json::from_str(text).unwrap();
    match value {
        serde_json::Value::Null => {
            j.as_object_mut().unwrap().remove(key);
        }
        v => j[key] = v,
    }
    serde_json::to_string_pretty(&j).unwrap()
}

#[test]
fn shards_edited_after_they_were_written_are_refused_naming_the_shard() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    shards(d, SMALL);
    // The untouched shards merge, and the merged sweep.json records its table's SHA-256.
    ok(merge(d, "a0", "a1", "good"));
    let info: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("good/sweep.json")).unwrap()).unwrap();
    let csv = std::fs::read(d.join("good/sweep.csv")).unwrap();
    use sha2::Digest;
    let sha: String = sha2::Sha256::digest(&csv)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(info["rows_sha256"], serde_json::json!(sha));
    let shard0: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("a0/sweep.json")).unwrap()).unwrap();
    assert_eq!(shard0["rows"], 3);
    assert_eq!(shard0["rows_sha256"].as_str().unwrap().len(), 64);

    let j = |key: &'static str, v: serde_json::Value| move |t: &str| set_json(t, key, v.clone());
    // (name, file, edit, what the message says besides the shard's name)
    type Edit = Box<dyn Fn(&str) -> String>;
    let cases: Vec<(&str, &str, Edit, &str)> = vec![
        // merge.rs:181 indexed the shard list by this.
        (
            "index5",
            "sweep.json",
            Box::new(j("shard", serde_json::json!({"index": 5, "count": 2}))),
            "shard 5 of 2 does not exist",
        ),
        (
            "count0",
            "sweep.json",
            Box::new(j("shard", serde_json::json!({"index": 0, "count": 0}))),
            "the shard count must be 1 to",
        ),
        // merge.rs:157 sliced this at byte 12, inside a character.
        (
            "sha-utf8",
            "sweep.json",
            Box::new(j("sweep_sha256", serde_json::json!("ééééééééééééééé"))),
            "`sweep_sha256` is not a SHA-256",
        ),
        (
            "sha-short",
            "sweep.json",
            Box::new(j("sweep_sha256", serde_json::json!("ab"))),
            "`sweep_sha256` is not a SHA-256",
        ),
        (
            "variants-huge",
            "sweep.json",
            Box::new(j("variants", serde_json::json!(u64::MAX))),
            "`variants` is",
        ),
        (
            "metric-path",
            "sweep.json",
            Box::new(j("metrics", serde_json::json!(["../../../escaped"]))),
            "`metrics` must be metric columns",
        ),
        (
            "no-row-hash",
            "sweep.json",
            Box::new(j("rows_sha256", serde_json::Value::Null)),
            "not a sweep.json this wmr reads",
        ),
        (
            "not-json",
            "sweep.json",
            Box::new(|_: &str| "\u{1b}[2J{{{".to_string()),
            "not a sweep.json this wmr reads",
        ),
        // Shard 0 of 2 holds v0000, v0002, v0004.
        (
            "duplicate",
            "sweep.csv",
            Box::new(|t: &str| {
                let lines: Vec<&str> = t.lines().collect();
                let dup = lines[1].to_string();
                format!("{}\n{}\n{}\n{}\n", lines[0], lines[1], dup, lines[3])
            }),
            "v0000 is there twice (rows 2 and 3)",
        ),
        (
            "missing",
            "sweep.csv",
            Box::new(|t: &str| {
                let lines: Vec<&str> = t.lines().collect();
                format!("{}\n{}\n{}\n", lines[0], lines[1], lines[2])
            }),
            "v0004 is missing",
        ),
        (
            "short-name",
            "sweep.csv",
            Box::new(|t: &str| t.replace("v0002,", "v02,")),
            "`v02` is not a variant name as wmr writes it",
        ),
        (
            "foreign-row",
            "sweep.csv",
            Box::new(|t: &str| t.replace("v0002,", "v0001,")),
            "row 3 is v0001, not a variant of this shard",
        ),
        (
            "number",
            "sweep.csv",
            Box::new(|t: &str| {
                let lines: Vec<&str> = t.lines().collect();
                let mut row: Vec<String> = lines[2].split(',').map(str::to_string).collect();
                row[2] = format!("{}1", row[2]);
                format!(
                    "{}\n{}\n{}\n{}\n",
                    lines[0],
                    lines[1],
                    row.join(","),
                    lines[3]
                )
            }),
            "does not match the SHA-256 of the rows its sweep.json recorded",
        ),
        (
            "ragged",
            "sweep.csv",
            Box::new(|t: &str| t.replacen("\nv0002,", "\nv0002,extra,", 1)),
            "cells where the header has",
        ),
        (
            "columns",
            "sweep.csv",
            Box::new(|t: &str| t.replacen("final_x_m", "final_q_m", 1)),
            "the columns are not the ones its sweep.json names",
        ),
    ];
    for (name, file, edit, needle) in &cases {
        tampered(d, name, file, edit);
        let before = listing(&d.join(name));
        let o = merge(d, name, "a1", "refused");
        common::assert_refused(&o, &[name, needle]);
        assert!(
            !d.join("refused").exists(),
            "{name}: the output was written"
        );
        assert_eq!(listing(&d.join(name)), before, "{name}: the shard changed");
    }
    // Nothing of the metric-path case landed anywhere.
    assert!(!d.join("escaped-vs-segment_0_wheel_speeds_0.png").exists());
    // The merged folder cannot be one of the shards it reads.
    let before = listing(&d.join("a0"));
    common::assert_refused(
        &merge(d, "a0", "a1", "a0"),
        &["--out a0 is shard folder a0"],
    );
    assert_eq!(listing(&d.join("a0")), before);
}

#[test]
fn shard_folders_are_only_read_and_missing_variant_folders_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A sweep that renders nothing has no variants/: the merge reads the shards and works.
    shards(d, SMALL);
    let (b0, b1) = (listing(&d.join("a0")), listing(&d.join("a1")));
    assert!(!d.join("a1/variants").exists());
    ok(merge(d, "a0", "a1", "m"));
    assert_eq!(listing(&d.join("a0")), b0);
    assert_eq!(listing(&d.join("a1")), b1);
    // One that renders plots: a shard without its variants/ is named, and stays as it was.
    let plots = SMALL
        .replace("[0.1, 0.2, 0.3, 0.4, 0.5]", "[0.1, 0.2, 0.3]")
        .replace("render = \"none\"", "render = \"plots\"");
    let dir2 = tempfile::tempdir().unwrap();
    let d = dir2.path();
    shards(d, &plots);
    ok(merge(d, "a0", "a1", "whole"));
    assert!(d.join("whole/variants/v0001/summary.json").is_file());
    std::fs::remove_dir_all(d.join("a1/variants")).unwrap();
    let before = listing(&d.join("a1"));
    let o = merge(d, "a0", "a1", "refused");
    common::assert_refused(
        &o,
        &["a1: no variants/ folder, though the sweep renders `plots`"],
    );
    assert!(!stderr(&o).contains("cannot write"), "{}", stderr(&o));
    assert_eq!(listing(&d.join("a1")), before);
    assert!(!d.join("refused").exists());
    // A variants/ holding something that is not one of the shard's variants.
    std::fs::create_dir_all(d.join("a0/variants/v0001")).unwrap();
    common::assert_refused(
        &merge(d, "a0", "a1", "refused"),
        &["holds `v0001`, which is not a folder of one of shard 0/2's variants"],
    );
}

fn sweep_file_refused(d: &Path, file: &str, needles: &[&str]) {
    let start = std::time::Instant::now();
    let o = wmr(d, &["sweep", file, "--out", "o", "--renderer", "cpu", "-q"]);
    common::assert_refused(&o, needles);
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "{file}: {:?}",
        start.elapsed()
    );
    assert!(!d.join("o").exists(), "{file}: the output was written");
}

#[cfg(unix)]
#[test]
fn sweep_files_that_are_devices_or_fifos_return_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    sweep_file_refused(d, "/dev/zero", &["/dev/zero", "character device"]);
    let fifo = d.join("pipe.toml");
    rustix::fs::mkfifoat(
        rustix::fs::CWD,
        &fifo,
        rustix::fs::Mode::from_raw_mode(0o600),
    )
    .unwrap();
    sweep_file_refused(d, "pipe.toml", &["pipe.toml", "FIFO"]);
    // A base scenario that is a FIFO or a device.
    for (name, base) in [
        ("fifo-base.toml", "pipe.toml"),
        ("zero-base.toml", "/dev/zero"),
    ] {
        std::fs::write(
            d.join(name),
            SMALL.replace("\"lecture10-spiral\"", &format!("\"{base}\"")),
        )
        .unwrap();
        sweep_file_refused(d, name, &[base, "not a regular file"]);
    }
}

#[test]
fn sweeps_that_ask_for_huge_sizes_are_refused_before_they_allocate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let write = |name: &str, text: String| std::fs::write(d.join(name), text).unwrap();
    // Long strings times many variants: every row of sweep.csv (and every check) holds them.
    let long = "x".repeat(400_000);
    write(
        "long.toml",
        format!(
            "scenario = \"lecture10-spiral\"\n[[vary]]\nkey = \"render.title\"\nvalues = [\"{long}\", \"{long}\"]\n\
             [[vary]]\nkey = \"segment[0].wheel_speeds[0]\"\nrange = {{ start = 0.1, stop = 0.9, count = 100000 }}\n\
             [output]\nrender = \"none\"\n"
        ),
    );
    sweep_file_refused(
        d,
        "long.toml",
        &["long.toml", "key `vary`", "over the limit"],
    );
    // The largest product of ranges: a million variants of six keys, each value 300 digits.
    let mut many = String::from("scenario = \"lecture10-spiral\"\n");
    for key in [
        "segment[0].wheel_speeds[0]",
        "segment[0].wheel_speeds[1]",
        "segment[0].duration",
        "sim.dt",
        "sim.initial_pose.x",
        "sim.initial_pose.y",
    ] {
        many.push_str(&format!(
            "[[vary]]\nkey = \"{key}\"\nrange = {{ start = 1e300, stop = 1.7e308, count = 10 }}\n"
        ));
    }
    many.push_str("[output]\nrender = \"none\"\n");
    write("many.toml", many);
    sweep_file_refused(
        d,
        "many.toml",
        &[
            "many.toml",
            "1000000 variants",
            "bytes of scenario text",
            "over the limit",
        ],
    );
    // A variant count the limit refuses before any value list is combined.
    write(
        "count.toml",
        "scenario = \"lecture10-spiral\"\n[[vary]]\nkey = \"sim.dt\"\nrange = { start = 0.01, stop = 0.1, count = 100000 }\n\
         [[vary]]\nkey = \"segment[0].duration\"\nrange = { start = 1, stop = 2, count = 100000 }\n"
            .into(),
    );
    sweep_file_refused(d, "count.toml", &["count.toml", "over 1000000 variants"]);
    // Keys far out of range, and far too long.
    write(
        "deep.toml",
        SMALL.replace("segment[0].wheel_speeds[0]", "segment[4294967295].duration"),
    );
    sweep_file_refused(
        d,
        "deep.toml",
        &["deep.toml", "index 4294967295 is out of range"],
    );
    write(
        "longkey.toml",
        SMALL.replace("segment[0].wheel_speeds[0]", &"a".repeat(100_000)),
    );
    sweep_file_refused(
        d,
        "longkey.toml",
        &["longkey.toml", "a key of 100000 bytes"],
    );
    // Variants that each run the longest run a scenario may ask for: too many steps in all.
    write(
        "steps.toml",
        "scenario = \"lecture10-spiral\"\n[[vary]]\nkey = \"segment[0].duration\"\nvalues = [450000.0]\n\
         [[vary]]\nkey = \"segment[0].wheel_speeds[0]\"\nrange = { start = 0.1, stop = 0.9, count = 1000 }\n\
         [output]\nrender = \"none\"\n"
            .into(),
    );
    sweep_file_refused(d, "steps.toml", &["steps.toml", "simulation steps in all"]);
}
