//! `wmr check` over a course repository of several student sets, as its CI maintainer runs it:
//! one missing or invalid scenario becomes that set's error entry while every other set is
//! still checked and every report written; set-level findings (frame count, another wmr
//! version, orphaned sets, scenarios without a set) are counted apart from images; the exit
//! code is the worst finding's.

use crate::common;

use std::path::Path;
use std::process::Output;
use std::time::Duration;

fn wmr(dir: &Path, args: &[&str]) -> Output {
    common::wmr_within(dir, args, Duration::from_secs(120))
}

fn out(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn both(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// A student's scenario: a differential drive of wheel radius `r`.
fn student(name: &str, r: f64) -> String {
    format!(
        "name = \"{name}\"\n[robot]\nkind = \"differential\"\nwheel_radius = {r}\nhalf_track = 0.3\n\
         [sim]\ndt = 0.1\n[[segment]]\nduration = 4.0\nwheel_speeds = [0.5, 0.3]\n[render]\nstride = 10\n"
    )
}

const STUDENTS: [&str; 3] = ["alice", "bob", "carol"];

/// A repository with three student scenarios in `scenarios/` and their golden sets in `g/`
/// (small images, the first and last frames).
fn course() -> tempfile::TempDir {
    let t = tempfile::tempdir().unwrap();
    std::fs::create_dir(t.path().join(".git")).unwrap();
    std::fs::create_dir(t.path().join("scenarios")).unwrap();
    let mut args = vec!["golden".to_string()];
    for s in STUDENTS {
        std::fs::write(
            t.path().join(format!("scenarios/{s}.toml")),
            student(s, 0.1),
        )
        .unwrap();
        args.push(format!("scenarios/{s}.toml"));
    }
    args.extend(
        [
            "--out",
            "g",
            "--size",
            "64x64",
            "--plot-size",
            "96x64",
            "--frames",
            "first,last",
            "-q",
        ]
        .map(String::from),
    );
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = wmr(t.path(), &args);
    assert!(o.status.success(), "{}", both(&o));
    t
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", both(o)))
}

fn images_listed(t: &Path, set: &str) -> usize {
    let m = std::fs::read_to_string(t.join(format!("g/{set}/golden.toml"))).unwrap();
    m.matches("[[image]]").count()
}

#[test]
fn a_missing_and_an_invalid_scenario_are_entries_and_the_other_sets_are_checked() {
    let t = course();
    let p = t.path();
    std::fs::remove_file(p.join("scenarios/alice.toml")).unwrap();
    let bob = std::fs::read_to_string(p.join("scenarios/bob.toml")).unwrap();
    std::fs::write(
        p.join("scenarios/bob.toml"),
        bob.replace("half_track", "half_trak"),
    )
    .unwrap();
    let o = wmr(
        p,
        &[
            "check",
            "g",
            "--report",
            "sub/r.md",
            "--html",
            "r.html",
            "--diff-dir",
            "d",
        ],
    );
    let text = both(&o);
    assert_eq!(o.status.code(), Some(2), "{text}");
    // Alice's set is orphaned: the manifest, the scenario as written and as resolved.
    assert!(
        text.contains("FAIL alice: orphaned: g/alice/golden.toml: key `scenario`: `../../scenarios/alice.toml` (resolved: scenarios/alice.toml) does not exist"),
        "{text}"
    );
    // Bob's scenario has a typo: the manifest, the scenario, the line and the key.
    let bob_line = text
        .lines()
        .find(|l| l.starts_with("FAIL bob:"))
        .unwrap_or_else(|| panic!("{text}"));
    assert!(bob_line.contains("g/bob/golden.toml"), "{bob_line}");
    assert!(
        bob_line.contains("(resolved: scenarios/bob.toml)"),
        "{bob_line}"
    );
    assert!(bob_line.contains("half_trak"), "{bob_line}");
    assert!(bob_line.contains(":5:"), "the line of the typo: {bob_line}");
    // Carol's set was still checked, and every report was written.
    let carol = images_listed(p, "carol");
    assert!(
        text.contains(&format!("all {carol} images match in 3 sets; 1 set is orphaned (its scenario is gone); 1 set could not be checked")),
        "{text}"
    );
    assert!(
        p.join("sub/r.md").is_file() && p.join("r.html").is_file(),
        "{text}"
    );
    // The JSON report: sets apart from images.
    let o = wmr(p, &["check", "g", "--json"]);
    assert_eq!(o.status.code(), Some(2), "{}", both(&o));
    let v = json(&o);
    assert_eq!(v["report"]["images"].as_array().unwrap().len(), carol);
    let sets = v["sets"].as_array().unwrap();
    assert_eq!(sets.len(), 3);
    assert_eq!(sets[0]["problems"][0]["kind"], "orphaned");
    assert_eq!(sets[1]["problems"][0]["kind"], "invalid");
    assert_eq!(sets[1]["scenario"], "../../scenarios/bob.toml");
    assert!(sets[2]["problems"].as_array().unwrap().is_empty());
    assert_eq!(sets[2]["image_count"].as_u64(), Some(carol as u64));
}

#[test]
fn a_frame_count_change_is_a_set_finding_not_an_image_and_the_worst_code_wins() {
    let t = course();
    let p = t.path();
    // Bob's run now lasts longer: more frames; carol's wheel radius changed: images differ.
    let bob = std::fs::read_to_string(p.join("scenarios/bob.toml")).unwrap();
    std::fs::write(
        p.join("scenarios/bob.toml"),
        bob.replace("duration = 4.0", "duration = 6.0"),
    )
    .unwrap();
    std::fs::write(p.join("scenarios/carol.toml"), student("carol", 0.101)).unwrap();
    let o = wmr(p, &["check", "g", "--json"]);
    assert_eq!(o.status.code(), Some(1), "{}", both(&o));
    let v = json(&o);
    let total: usize = STUDENTS.iter().map(|s| images_listed(p, s)).sum();
    let images = v["report"]["images"].as_array().unwrap();
    // No image row for the frame count: every row is a listed image, with a size.
    assert_eq!(images.len(), total);
    assert!(
        images.iter().all(|i| i["width"].as_u64() > Some(0)),
        "{images:?}"
    );
    assert_eq!(v["sets"][1]["problems"][0]["kind"], "frame_count");
    assert_eq!(v["sets"][1]["problems"][0]["golden"], 5);
    assert_eq!(v["sets"][1]["problems"][0]["drawn"], 7);
    let o = wmr(p, &["check", "g"]);
    let text = out(&o);
    assert!(
        text.contains("FAIL bob: the run draws 7 frames, the golden set was made from 5"),
        "{text}"
    );
    let line = text.lines().last().unwrap();
    assert!(
        line.contains(&format!(" of {total} images differ in "))
            && line.ends_with("; 1 set draws a different number of frames"),
        "{text}"
    );
    // With alice's set broken too, the invalid set decides the exit code: 2 over 1.
    let m = p.join("g/alice/golden.toml");
    let good = std::fs::read_to_string(&m).unwrap();
    std::fs::write(&m, good.replace("stride = 10", "stride = 0")).unwrap();
    let o = wmr(p, &["check", "g"]);
    assert_eq!(o.status.code(), Some(2), "{}", both(&o));
    assert!(out(&o).contains("render.stride"), "{}", both(&o));
    assert!(
        out(&o).contains("FAIL bob:"),
        "bob still checked: {}",
        both(&o)
    );
}

#[test]
fn another_wmr_version_is_a_note_and_a_failure_with_strict_version() {
    let t = course();
    let p = t.path();
    let m = p.join("g/bob/golden.toml");
    let text = std::fs::read_to_string(&m).unwrap();
    let line = text.lines().find(|l| l.starts_with("wmr_version")).unwrap();
    std::fs::write(&m, text.replacen(line, "wmr_version = \"0.0.9\"", 1)).unwrap();
    let o = wmr(p, &["check", "g", "--report", "r.md"]);
    assert_eq!(o.status.code(), Some(0), "{}", both(&o));
    assert!(
        both(&o).contains("note: bob: made by wmr 0.0.9, checked by wmr "),
        "{}",
        both(&o)
    );
    let o = wmr(p, &["check", "g", "--json"]);
    assert_eq!(json(&o)["sets"][1]["made_by"], "0.0.9");
    let o = wmr(p, &["check", "g", "--strict-version"]);
    assert_eq!(o.status.code(), Some(1), "{}", both(&o));
    assert!(
        out(&o).contains("FAIL bob: made by wmr 0.0.9, checked by wmr "),
        "{}",
        both(&o)
    );
    assert!(
        out(&o).contains("; 1 set was made by another wmr version"),
        "{}",
        both(&o)
    );
}

#[test]
fn scenarios_without_a_set_fail_the_coverage_and_a_pattern_matching_nothing_is_refused() {
    let t = course();
    let p = t.path();
    std::fs::write(p.join("scenarios/dave.toml"), student("dave", 0.1)).unwrap();
    let o = wmr(p, &["check", "g", "--scenarios", "scenarios/*.toml"]);
    assert_eq!(o.status.code(), Some(1), "{}", both(&o));
    let text = out(&o);
    assert!(
        text.contains("FAIL scenarios/dave.toml: no golden set draws this scenario"),
        "{text}"
    );
    assert!(text.contains("; 1 scenario has no golden set"), "{text}");
    for s in STUDENTS {
        assert!(
            !text.contains(&format!("FAIL scenarios/{s}.toml")),
            "{text}"
        );
    }
    let o = wmr(
        p,
        &["check", "g", "--scenarios", "scenarios/*.toml", "--json"],
    );
    assert_eq!(json(&o)["uncovered"][0], "scenarios/dave.toml");
    // Without the new scenario the coverage passes.
    std::fs::remove_file(p.join("scenarios/dave.toml")).unwrap();
    let o = wmr(p, &["check", "g", "--scenarios", "scenarios/*.toml", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", both(&o));
    assert!(both(&o).is_empty(), "-q: {}", both(&o));
    // A typo in the pattern cannot make coverage pass.
    let o = wmr(p, &["check", "g", "--scenarios", "scenario/*.toml"]);
    assert_eq!(o.status.code(), Some(2), "{}", both(&o));
    assert!(both(&o).contains("matches no file"), "{}", both(&o));
}

#[test]
fn a_reader_that_goes_away_does_not_make_wmr_panic() {
    let t = course();
    std::fs::write(
        t.path().join("scenarios/carol.toml"),
        student("carol", 0.101),
    )
    .unwrap();
    // stdout is a pipe closed before wmr writes its failures (`wmr check g | head -0`).
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(["check", "g"])
        .current_dir(t.path())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(!e.contains("panicked"), "{e}");
}
