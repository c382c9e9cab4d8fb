//! `wmr sweep` end to end: metrics against closed forms and against independent readings of a
//! run's own files, shards run as separate processes (by flag, Slurm's and Kubernetes'
//! variables) merged into the unsharded sweep's exact bytes, and every refusal's message.

use std::path::Path;
use std::process::{Command, Output};

fn wmr(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_wmr"));
    c.args(args).current_dir(dir);
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_STEP",
        "JOB_COMPLETION_INDEX",
    ] {
        c.env_remove(v);
    }
    c.envs(env.iter().copied());
    c.output().expect("the wmr binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "wmr failed: {}", stderr(&o));
    o
}

/// The rows of a sweep.csv as maps of column to cell.
fn rows(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            header
                .iter()
                .cloned()
                .zip(rec.iter().map(str::to_string))
                .collect()
        })
        .collect()
}

fn num(row: &std::collections::HashMap<String, String>, col: &str) -> f64 {
    row[col]
        .parse()
        .unwrap_or_else(|_| panic!("{col} = `{}`", row[col]))
}

const EXACT_ARCS: &str = r#"
scenario = "lecture10-spiral"
[[vary]]
key = "sim.integrator"
values = ["exact"]
[[vary]]
key = "segment[0].wheel_speeds[0]"
values = [0.1, 0.2, 0.35, 0.5]
[[vary]]
key = "segment[0].wheel_speeds[1]"
values = [0.2, 0.6]
"#;

#[test]
fn metrics_of_exact_arcs_match_the_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("arcs.toml"), EXACT_ARCS).unwrap();
    ok(wmr(
        dir.path(),
        &[
            "sweep",
            "arcs.toml",
            "--out",
            "o",
            "--renderer",
            "cpu",
            "-q",
        ],
        &[],
    ));
    let rows = rows(&dir.path().join("o/sweep.csv"));
    assert_eq!(rows.len(), 8);
    // The lecture robot: a = 0.2 m, d = 0.5 m, from (0.5, 0.5, 45 deg) for 100 s at dt = 0.1.
    let (a, d, t, dt) = (0.2, 0.5, 100.0, 0.1);
    let (x0, y0, psi0) = (0.5, 0.5, std::f64::consts::FRAC_PI_4);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row["variant"], format!("v{i:04}"));
        // Product order: the last key changes fastest.
        let (wl, wr) = ([0.1, 0.2, 0.35, 0.5][i / 2], [0.2, 0.6][i % 2]);
        assert_eq!(num(row, "segment[0].wheel_speeds[0]"), wl);
        assert_eq!(num(row, "segment[0].wheel_speeds[1]"), wr);
        let u = a * (wl + wr) / 2.0;
        let r = a * (wr - wl) / (2.0 * d);
        let psi = psi0 + r * t;
        let (x, y, length) = if r == 0.0 {
            (x0 + u * t * psi0.cos(), y0 + u * t * psi0.sin(), u * t)
        } else {
            let radius = u / r;
            let steps = (t / dt).round();
            let chord = 2.0 * radius.abs() * (r * dt / 2.0).sin().abs();
            (
                x0 + radius * (psi.sin() - psi0.sin()),
                y0 - radius * (psi.cos() - psi0.cos()),
                steps * chord,
            )
        };
        // Exact arcs: only round-off over 1000 steps.
        for (col, want) in [
            ("final_x_m", x),
            ("final_y_m", y),
            ("final_psi_rad", psi),
            ("path_length_m", length),
        ] {
            let got = num(row, col);
            assert!(
                (got - want).abs() < 1e-9,
                "{} {col}: {got} against {want}",
                row["variant"]
            );
        }
        // Open-loop wheel speeds: nothing tracked, no goal, no limit.
        for col in [
            "tracking_error_max_m",
            "tracking_error_rms_m",
            "time_to_goal_s",
            "saturation_time_s",
            "error",
        ] {
            assert_eq!(row[col], "", "{col}");
        }
    }
}

#[test]
fn control_metrics_agree_with_the_runs_own_files() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = r#"
scenario = "lecture10-tracking"
[[vary]]
key = "sim.dt"
values = [0.1, 0.05]
[output]
render = "plots"
metrics = ["control", "final_pose"]
"#;
    std::fs::write(dir.path().join("t.toml"), sweep).unwrap();
    ok(wmr(
        dir.path(),
        &["sweep", "t.toml", "--out", "o", "--renderer", "cpu", "-q"],
        &[],
    ));
    let table = rows(&dir.path().join("o/sweep.csv"));
    assert_eq!(table.len(), 2);
    for row in &table {
        let v = dir.path().join("o/variants").join(&row["variant"]);
        // The tracking error, read independently from the variant's trajectory.csv columns.
        let mut r = csv::Reader::from_path(v.join("trajectory.csv")).unwrap();
        let h: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
        let col = |n: &str| {
            h.iter()
                .position(|c| c == n)
                .unwrap_or_else(|| panic!("{n} in {h:?}"))
        };
        let (x, y, xr, yr) = (col("x"), col("y"), col("x_d"), col("y_d"));
        let mut errs = Vec::new();
        for rec in r.records() {
            let rec = rec.unwrap();
            let f = |i: usize| rec[i].parse::<f64>().unwrap_or(f64::NAN);
            if f(xr).is_finite() {
                errs.push((f(x) - f(xr)).hypot(f(y) - f(yr)));
            }
        }
        let max = errs.iter().copied().fold(0.0, f64::max);
        let rms = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
        // Both files hold round-trip numbers: only the sums' round-off differs.
        assert!(
            (num(row, "tracking_error_max_m") - max).abs() < 1e-12,
            "{max}"
        );
        assert!(
            (num(row, "tracking_error_rms_m") - rms).abs() < 1e-12,
            "{rms}"
        );
        assert!(max > 0.0);
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(v.join("summary.json")).unwrap()).unwrap();
        assert_eq!(
            summary["final_pose"]["x_m"].as_f64().unwrap(),
            num(row, "final_x_m")
        );
        assert_eq!(
            summary["scenario"],
            format!("lecture10-tracking-{}", row["variant"])
        );
        assert!(v.join("plots/path.png").is_file() && v.join("index.html").is_file());
        assert!(!v.join("frames").exists(), "render = plots draws no frames");
    }
    assert!(
        !table[0].contains_key("path_length_m"),
        "only the metrics asked for"
    );
}

const SHARDED: &str = r#"
scenario = "lecture10-spiral"
[[vary]]
key = "segment[0].wheel_speeds[0]"
range = { start = 0.1, stop = 0.9, count = 7 }
[[vary]]
key = "sim.dt"
values = [0.1, 0.05]
"#;

fn same_files(a: &Path, b: &Path) {
    for name in ["sweep.csv", "sweep.json"] {
        assert_eq!(
            std::fs::read(a.join(name)).unwrap(),
            std::fs::read(b.join(name)).unwrap(),
            "{name} of {} and {}",
            a.display(),
            b.display()
        );
    }
    let mut plots: Vec<_> = std::fs::read_dir(a.join("plots"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    plots.sort();
    assert_eq!(plots.len(), 8);
    for p in plots {
        assert_eq!(
            std::fs::read(a.join("plots").join(&p)).unwrap(),
            std::fs::read(b.join("plots").join(&p)).unwrap()
        );
    }
}

#[test]
fn shards_run_as_processes_merge_into_the_unsharded_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), SHARDED).unwrap();
    let cpu = ["--renderer", "cpu", "-q"];
    let sweep = |out: &str, extra: &[&str], env: &[(&str, &str)]| {
        let mut args = vec!["sweep", "s.toml", "--out", out];
        args.extend(extra);
        args.extend(cpu);
        ok(wmr(d, &args, env))
    };
    sweep("whole", &[], &[]);
    assert_eq!(rows(&d.join("whole/sweep.csv")).len(), 14);
    // Slurm: an array of 3 numbered from 1, as `--array=1-3` numbers it; all at once.
    let slurm: Vec<_> = (1..=3)
        .map(|id| {
            let mut c = Command::new(env!("CARGO_BIN_EXE_wmr"));
            c.args([
                "sweep",
                "s.toml",
                "--out",
                &format!("slurm{id}"),
                "--renderer",
                "cpu",
                "-q",
            ])
            .current_dir(d)
            .env("SLURM_ARRAY_TASK_ID", id.to_string())
            .env("SLURM_ARRAY_TASK_COUNT", "3")
            .env("SLURM_ARRAY_TASK_MIN", "1")
            .env_remove("JOB_COMPLETION_INDEX");
            c.spawn().unwrap()
        })
        .collect();
    for mut child in slurm {
        assert!(child.wait().unwrap().success());
    }
    let info: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("slurm1/sweep.json")).unwrap()).unwrap();
    assert_eq!(info["shard"], serde_json::json!({"index": 0, "count": 3}));
    assert_eq!(info["rows"], 5);
    assert!(
        !d.join("slurm1/plots").exists(),
        "a shard draws no sweep plots"
    );
    // Shards given in any order.
    ok(wmr(
        d,
        &[
            "sweep",
            "merge",
            "slurm3",
            "slurm1",
            "slurm2",
            "--out",
            "merged-slurm",
            "--renderer",
            "cpu",
            "-q",
        ],
        &[],
    ));
    same_files(&d.join("whole"), &d.join("merged-slurm"));
    // Kubernetes Indexed Job: JOB_COMPLETION_INDEX with --shards.
    for k in 0..2 {
        sweep(
            &format!("k8s{k}"),
            &["--shards", "2"],
            &[("JOB_COMPLETION_INDEX", &k.to_string())],
        );
    }
    ok(wmr(
        d,
        &[
            "sweep",
            "merge",
            "k8s0",
            "k8s1",
            "--out",
            "merged-k8s",
            "--renderer",
            "cpu",
            "-q",
        ],
        &[],
    ));
    same_files(&d.join("whole"), &d.join("merged-k8s"));
    // A CI matrix: --shard K/N; more shards than some have variants for is fine.
    for k in 0..4 {
        sweep(&format!("flag{k}"), &["--shard", &format!("{k}/4")], &[]);
    }
    ok(wmr(
        d,
        &[
            "sweep",
            "merge",
            "flag0",
            "flag1",
            "flag2",
            "flag3",
            "--out",
            "merged-flag",
            "--renderer",
            "cpu",
            "-q",
        ],
        &[],
    ));
    same_files(&d.join("whole"), &d.join("merged-flag"));

    // Refusals, each naming what is wrong.
    let refuse = |args: &[&str], needle: &str| {
        let o = wmr(d, args, &[]);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
        assert!(!d.join("refused").exists());
    };
    refuse(
        &[
            "sweep", "merge", "flag0", "flag1", "flag3", "--out", "refused",
        ],
        "shard 2/4 of this sweep is missing",
    );
    refuse(
        &[
            "sweep", "merge", "flag0", "flag1", "flag2", "flag3", "flag1", "--out", "refused",
        ],
        "shard 1/4 is given twice: flag1 and flag1",
    );
    refuse(
        &["sweep", "merge", "k8s0", "flag1", "--out", "refused"],
        "flag1 is shard 1/4 but k8s0 is shard 0/2",
    );
    refuse(
        &["sweep", "merge", "whole", "--out", "refused"],
        "whole: a whole sweep, not a shard",
    );
    refuse(
        &["sweep", "merge", "nothing-here", "--out", "refused"],
        "nothing-here: not the output of `wmr sweep`",
    );
    std::fs::write(d.join("s.toml"), SHARDED.replace("0.05]", "0.025]")).unwrap();
    sweep("other1", &["--shard", "1/2"], &[]);
    refuse(
        &["sweep", "merge", "k8s0", "other1", "--out", "refused"],
        "other1 is a shard of another sweep than k8s0",
    );
    // A shard whose table was cut short.
    let csv = std::fs::read_to_string(d.join("k8s1/sweep.csv")).unwrap();
    let cut: Vec<&str> = csv.lines().take(3).collect();
    std::fs::write(d.join("k8s1/sweep.csv"), cut.join("\n") + "\n").unwrap();
    refuse(
        &["sweep", "merge", "k8s0", "k8s1", "--out", "refused"],
        "does not hold shard 1/2's 7 variants",
    );
}

#[test]
fn bad_sweeps_exit_2_naming_the_variant_and_key_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases = [
        (
            SHARDED.replace("[0.1, 0.05]", "[0.1, -0.05]"),
            vec![
                "variant v0001 (segment[0].wheel_speeds[0] = 0.1, sim.dt = -0.05)",
                "key `sim.dt`",
            ],
        ),
        (
            SHARDED.replace("sim.dt", "sim.dtt"),
            vec!["s.toml:7:7: key `vary[1].key`", "did you mean `dt`?"],
        ),
        (
            SHARDED.replace("lecture10-spiral", "no-such"),
            vec!["key `scenario`", "neither a file"],
        ),
    ];
    for (text, needles) in cases {
        std::fs::write(d.join("s.toml"), text).unwrap();
        let o = wmr(
            d,
            &["sweep", "s.toml", "--out", "o", "--renderer", "cpu"],
            &[],
        );
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        for n in needles {
            assert!(stderr(&o).contains(n), "{n}: {}", stderr(&o));
        }
        assert!(!d.join("o").exists());
    }
    std::fs::write(d.join("s.toml"), SHARDED).unwrap();
    let o = wmr(
        d,
        &["sweep", "s.toml", "--shards", "3"],
        &[("JOB_COMPLETION_INDEX", "5")],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("JOB_COMPLETION_INDEX"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_variant_that_fails_to_run_is_a_row_with_its_error_and_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let text = SHARDED.replace(
        "range = { start = 0.1, stop = 0.9, count = 7 }",
        "values = [0.5, 1e308]",
    );
    std::fs::write(d.join("s.toml"), text).unwrap();
    let o = wmr(
        d,
        &["sweep", "s.toml", "--out", "o", "--renderer", "cpu"],
        &[],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("2 of 4 variants failed"),
        "{}",
        stderr(&o)
    );
    let rows = rows(&d.join("o/sweep.csv"));
    assert_eq!(rows.len(), 4);
    assert_eq!(rows[0]["error"], "");
    assert!(
        rows[2]["error"].contains("non-finite"),
        "{}",
        rows[2]["error"]
    );
    assert_eq!(rows[2]["final_x_m"], "");
}

#[test]
fn frames_per_variant_and_the_examples_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/sweep/lecture-wheels.toml");
    let o = ok(wmr(
        d,
        &[
            "sweep",
            example.to_str().unwrap(),
            "--out",
            "ex",
            "--renderer",
            "cpu",
            "--shard",
            "0/40",
        ],
        &[],
    ));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("variants (shard 0/40 of"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let text = SHARDED
        .replace("count = 7", "count = 2")
        .replace("[0.1, 0.05]", "[0.1]")
        + "[output]\nrender = \"frames\"\n";
    std::fs::write(d.join("s.toml"), text).unwrap();
    ok(wmr(
        d,
        &["sweep", "s.toml", "--out", "o", "--renderer", "cpu", "-q"],
        &[],
    ));
    for v in ["v0000", "v0001"] {
        let frames = std::fs::read_dir(d.join("o/variants").join(v).join("frames"))
            .unwrap()
            .count();
        assert_eq!(frames, 201, "{v}: the lecture's 1001 rows at stride 5");
    }
    // The two variants drive different circles: their last frames differ.
    let last =
        |v: &str| std::fs::read(d.join(format!("o/variants/{v}/frames/frame_0200.png"))).unwrap();
    assert_ne!(last("v0000"), last("v0001"));
    // No staging folder or stray file is left beside the output.
    let names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains("staging")), "{names:?}");
}
