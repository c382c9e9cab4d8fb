//! A run is a transaction (the real binary, in temporary folders): interrupted by SIGINT,
//! SIGTERM or SIGKILL at random moments, two runs racing for one folder, stale outputs of
//! earlier runs, clashing and foreign entries, and a full disk. After every case the output
//! folder holds exactly one complete run and nothing else lies beside it.

use crate::common;

use std::collections::BTreeSet;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};

fn wmr(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(args)
        .current_dir(dir)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .expect("the wmr binary runs")
}

fn spawn(dir: &Path, args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(args)
        .current_dir(dir)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the wmr binary starts")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Checks that `dir` holds one complete run and returns its scenario name: its `.wmr-run`
/// lists exactly what is there, the summary parses, the CSV has a row per step and the frames
/// folder as many frames as the summary says.
fn complete_run(dir: &Path) -> String {
    common::whole(dir);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let steps = summary["sim"]["steps"].as_u64().unwrap() as usize;
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        steps + 2,
        "header and one row per step"
    );
    if let Some(frames) = summary["render"]["frames"].as_u64() {
        let n = std::fs::read_dir(dir.join("frames")).unwrap().count();
        assert_eq!(n as u64, frames, "every frame of the run");
    }
    summary["scenario"].as_str().unwrap().to_string()
}

/// The names in `parent`: after a clean end only the run folder itself.
fn beside(parent: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(parent)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn signal(child: &Child, name: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .is_ok_and(|s| s.success());
    assert!(ok, "kill -{name}");
}

#[test]
fn interrupted_runs_leave_the_previous_or_the_new_run_whole() {
    let tmp = tempfile::tempdir().unwrap();
    let parent = tmp.path().join("out");
    let out = parent.join("run");
    let out_s = out.to_str().unwrap();
    // The lecture's spiral, smaller, so a run lasts about a second here: 501 frames.
    let spiral = include_str!("../../scenarios/lecture10-spiral.toml")
        .replace("size = [800, 800]", "size = [160, 160]")
        .replace("stride = 5", "stride = 2");
    std::fs::write(tmp.path().join("spiral.toml"), spiral).unwrap();
    let first = wmr(
        tmp.path(),
        &["run", "lecture10-straight", "--out", out_s, "-q"],
    );
    assert!(first.status.success(), "{}", stderr(&first));
    // How long an uninterrupted run takes here, so the signals land all over it.
    let start = Instant::now();
    let full = wmr(
        tmp.path(),
        &["run", "spiral.toml", "--out", out_s, "--gif", "-q"],
    );
    assert!(full.status.success(), "{}", stderr(&full));
    let span_ms = (start.elapsed().as_millis() as u64 * 6 / 5).max(100);
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let mut seen = BTreeSet::new();
    let mut interrupted = 0;
    for (trial, sig) in ["INT", "TERM", "KILL"].iter().cycle().take(12).enumerate() {
        let child = spawn(tmp.path(), &["run", "spiral.toml", "--out", out_s, "--gif"]);
        std::thread::sleep(Duration::from_millis(rng.random_range(20..span_ms)));
        signal(&child, sig);
        let o = child.wait_with_output().unwrap();
        let code = o.status.code();
        match (*sig, code) {
            ("INT", Some(130)) | ("TERM", Some(143)) => {
                interrupted += 1;
                assert!(stderr(&o).contains("interrupted by SIG"), "{}", stderr(&o));
                assert_eq!(beside(&parent), ["run"], "trial {trial}: staging removed");
            }
            // The run had finished before the signal came.
            (_, Some(0)) => {}
            ("KILL", None) => {}
            _ => panic!("trial {trial}: SIG{sig} gave {code:?}: {}", stderr(&o)),
        }
        let name = complete_run(&out);
        seen.insert(name);
        // The next run removes whatever a killed one left, and replaces the folder whole.
        if *sig == "KILL" {
            let again = wmr(
                tmp.path(),
                &["run", "lecture10-straight", "--out", out_s, "-q"],
            );
            assert!(again.status.success(), "{}", stderr(&again));
            assert_eq!(beside(&parent), ["run"], "trial {trial}: leftovers removed");
            assert_eq!(complete_run(&out), "lecture10-straight");
        }
    }
    eprintln!("runs seen after interruptions: {seen:?}; {interrupted} stopped by a signal");
    assert!(
        interrupted > 0,
        "some signal arrived while the run was going"
    );
}

#[test]
fn a_second_run_into_the_same_folder_is_refused_naming_the_first() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let out_s = out.to_str().unwrap();
    let mut first = spawn(
        tmp.path(),
        &["run", "lecture10-spiral", "--out", out_s, "--gif"],
    );
    let lock = tmp.path().join(".run.wmr-lock");
    let start = Instant::now();
    while !lock.exists() && start.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(5));
    }
    let second = wmr(tmp.path(), &["run", "lecture10-straight", "--out", out_s]);
    let status = first.wait().unwrap();
    assert!(status.success());
    assert_eq!(second.status.code(), Some(1), "{}", stderr(&second));
    assert!(
        stderr(&second).contains(&format!("process {}", first.id())),
        "{}",
        stderr(&second)
    );
    assert_eq!(complete_run(&out), "lecture10-spiral");
    // Racing starts: whatever the order, one complete run, never a mix.
    for _ in 0..4 {
        let a = spawn(
            tmp.path(),
            &["run", "lecture10-spiral", "--out", out_s, "-q"],
        );
        let b = spawn(
            tmp.path(),
            &["run", "lecture10-straight", "--out", out_s, "-q"],
        );
        let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
        for o in [&a, &b] {
            assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(o));
        }
        assert!(a.status.success() || b.status.success());
        complete_run(&out);
        assert_eq!(beside(tmp.path()), ["run"]);
    }
}

#[test]
fn stale_outputs_of_earlier_runs_are_gone() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let out_s = out.to_str().unwrap();
    let run = |args: &[&str]| {
        let mut all = vec!["run"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--out", out_s, "-q"]);
        let o = wmr(tmp.path(), &all);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        complete_run(&out);
    };
    run(&["lecture10-tracking", "--gif"]);
    assert!(out.join("animation.gif").exists() && out.join("plots/error.png").exists());
    run(&["lecture10-straight"]);
    assert!(!out.join("animation.gif").exists(), "no GIF without --gif");
    assert!(!out.join("plots/error.png").exists(), "no tracking plot");
    run(&["lecture10-straight", "--plots-only"]);
    assert!(!out.join("frames").exists() && out.join("plots").exists());
    run(&["lecture10-straight", "--no-render"]);
    assert!(!out.join("plots").exists());

    // identify: a plot, then none.
    let data = tmp.path().join("data.csv");
    let data_s = data.to_str().unwrap();
    let synth = wmr(
        tmp.path(),
        &[
            "identify",
            "--synthesize",
            "1e-3,-3,4e-3,1e-3,-4,0.06",
            "--out",
            data_s,
        ],
    );
    assert!(synth.status.success(), "{}", stderr(&synth));
    let id = tmp.path().join("id");
    let id_s = id.to_str().unwrap();
    let o = wmr(tmp.path(), &["identify", data_s, "--out", id_s]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(id.join("plots/identification.png").exists());
    let o = wmr(
        tmp.path(),
        &["identify", data_s, "--out", id_s, "--no-render"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!id.join("plots").exists() && id.join("model.toml").exists());
    assert_eq!(beside(tmp.path()), ["data.csv", "id", "run"]);
}

#[test]
fn clashing_and_foreign_entries_are_refused_and_left_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let out_s = out.to_str().unwrap();
    let o = wmr(
        tmp.path(),
        &["run", "lecture10-straight", "--no-render", "--out", out_s],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // trajectory.csv replaced by a folder with a file of the user's in it.
    std::fs::remove_file(out.join("trajectory.csv")).unwrap();
    std::fs::create_dir(out.join("trajectory.csv")).unwrap();
    std::fs::write(out.join("trajectory.csv/mine.txt"), "keep").unwrap();
    let o = wmr(
        tmp.path(),
        &["run", "lecture10-straight", "--no-render", "--out", out_s],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("trajectory.csv/mine.txt"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(out.join("trajectory.csv/mine.txt")).unwrap(),
        "keep"
    );
    assert_eq!(beside(tmp.path()), ["run"], "no temporary files");
    // A folder that is not a wmr run, and a file where the folder should be.
    let thesis = tmp.path().join("thesis");
    std::fs::create_dir(&thesis).unwrap();
    std::fs::write(thesis.join("main.tex"), "x").unwrap();
    std::fs::write(tmp.path().join("file"), "x").unwrap();
    for target in ["thesis", "file"] {
        let o = wmr(
            tmp.path(),
            &["run", "lecture10-straight", "--no-render", "--out", target],
        );
        assert_eq!(o.status.code(), Some(2), "{target}: {}", stderr(&o));
    }
    assert_eq!(
        common::tree(&thesis),
        BTreeSet::from(["main.tex".to_string()])
    );
    assert_eq!(beside(tmp.path()), ["file", "run", "thesis"]);
}

#[test]
fn flags_that_contradict_or_point_nowhere_are_refused_before_any_work() {
    let tmp = tempfile::tempdir().unwrap();
    for args in [
        &["run", "--no-render", "--gif"][..],
        &["run", "--plots-only", "--gif"],
        &["run", "--check", "no-such-golden-dir"],
        &["run", "--no-render", "--check", "."],
    ] {
        let o = wmr(tmp.path(), args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).starts_with("error:"), "{}", stderr(&o));
    }
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
    // Frames that would fill a disk are refused before the run, naming the key.
    std::fs::write(
        tmp.path().join("long.toml"),
        "[robot]\nkind = \"unicycle\"\n[sim]\ndt = 0.001\n[[segment]]\nduration = 200.0\nunicycle = [0.1, 0.0]\n",
    )
    .unwrap();
    let o = wmr(tmp.path(), &["run", "long.toml", "--out", "o"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("render.stride") && stderr(&o).contains("stride = 3"));
    assert!(!tmp.path().join("o").exists());
}

/// A re-run that fills the disk fails with exit 1 and leaves the previous run whole. Needs a
/// small tmpfs, which only root can mount: skipped otherwise.
#[test]
fn a_full_disk_keeps_the_previous_run() {
    let tmp = tempfile::tempdir().unwrap();
    let mnt = tmp.path().join("small");
    std::fs::create_dir(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args([
            "-t",
            "tmpfs",
            "-o",
            "size=3m",
            "tmpfs",
            mnt.to_str().unwrap(),
        ])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("skipping: cannot mount a tmpfs here (not root?)");
        return;
    }
    let out = mnt.join("run");
    let out_s = out.to_str().unwrap();
    let result = std::panic::catch_unwind(|| {
        let o = wmr(
            tmp.path(),
            &["run", "lecture10-straight", "--plots-only", "--out", out_s],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let o = wmr(
            tmp.path(),
            &["run", "lecture10-spiral", "--gif", "--out", out_s],
        );
        assert_eq!(o.status.code(), Some(1), "the disk fills: {}", stderr(&o));
        assert!(stderr(&o).contains("No space left"), "{}", stderr(&o));
        assert_eq!(complete_run(&out), "lecture10-straight");
        assert_eq!(beside(&mnt), ["run"], "the staging folder is gone");
    });
    let _ = Command::new("umount").arg(&mnt).status();
    if let Err(e) = result {
        std::panic::resume_unwind(e);
    }
}
