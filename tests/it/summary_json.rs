//! `summary.json` is the same bytes for the same scenario and renderer, and the terminal's
//! rounded numbers never read `-0.0000`.

use std::path::Path;
use std::process::{Command, Output};

fn wmr(dir: &Path, args: &[&str]) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the wmr binary runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

#[test]
fn two_runs_of_one_scenario_write_the_same_summary_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    for out in ["a", "b"] {
        wmr(
            tmp.path(),
            &[
                "run",
                "pucp-pursuit",
                "--plots-only",
                "--renderer",
                "cpu",
                "-q",
                "--out",
                out,
            ],
        );
    }
    let a = std::fs::read(tmp.path().join("a/summary.json")).unwrap();
    let b = std::fs::read(tmp.path().join("b/summary.json")).unwrap();
    assert!(a == b, "summary.json differs between two identical runs");
    let json: serde_json::Value = serde_json::from_slice(&a).unwrap();
    assert_eq!(json["renderer"], "cpu");
    // The adapter is recorded once; no wall-clock time anywhere.
    let text = String::from_utf8(a).unwrap();
    assert_eq!(text.matches("\"adapter\"").count(), 1, "{text}");
    assert!(!text.contains("seconds"), "{text}");
}

#[test]
fn a_pose_back_at_zero_prints_without_a_minus_sign() {
    // Out 1 m, half a turn clockwise, back 1 m: y ends a rounding error below zero.
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("back.toml"),
        "[robot]\nkind = \"unicycle\"\n[sim]\ndt = 0.1\nintegrator = \"euler\"\n\
         initial_pose = { x = 0.0, y = 0.0, psi_deg = 0.0 }\n\
         [[segment]]\nduration = 1.0\nunicycle = [1.0, 0.0]\n\
         [[segment]]\nduration = 1.0\nunicycle = [0.0, -3.141592653589793]\n\
         [[segment]]\nduration = 1.0\nunicycle = [1.0, 0.0]\n",
    )
    .unwrap();
    let o = wmr(
        tmp.path(),
        &["run", "back.toml", "--no-render", "--out", "o"],
    );
    let csv = std::fs::read_to_string(tmp.path().join("o/trajectory.csv")).unwrap();
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    // The run really ends a hair below zero (or the test proves nothing) ...
    assert!(last[2] < 0.0 && last[2] > -1e-9, "{last:?}");
    // ... and the terminal shows it as zero.
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains(", y = 0.0000 m,"), "{stdout}");
    assert!(!stdout.contains("-0.0000"), "{stdout}");
}
