//! The built binary, run in temporary folders: outputs, exit codes, and nothing written on error.

use crate::common::gpu_tests::GpuTest;

use std::path::Path;
use std::process::{Command, Output};

fn wmr(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the wmr binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn run_without_arguments_runs_the_lecture_example_into_out_name() {
    let tmp = tempfile::tempdir().unwrap();
    let o = wmr(tmp.path(), &["run"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let dir = tmp.path().join("out/lecture10-spiral");
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,x,y,psi,u,v,r,w1,w2"));
    // t = 0 .. 100 s in steps of 0.1 s: 1001 rows.
    assert_eq!(csv.lines().count(), 1 + 1001);
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(&first[..4], &[0.0, 0.5, 0.5, std::f64::consts::FRAC_PI_4]);
    // u = a/2 (w1 + w2) = 0.07 m/s, r = a/(2d) (w2 - w1) = -0.06 rad/s.
    assert!((first[4] - 0.07).abs() < 1e-15 && first[5] == 0.0 && (first[6] + 0.06).abs() < 1e-15);
    assert_eq!(&first[7..], &[0.5, 0.2]);
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!((last[0] - 100.0).abs() < 1e-9);
    // Euler keeps psi exact: psi0 + 1000 * dt * r.
    assert!((last[3] - (std::f64::consts::FRAC_PI_4 - 6.0)).abs() < 1e-12);

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["scenario"], "lecture10-spiral");
    assert_eq!(json["robot"]["kind"], "differential");
    assert_eq!(json["W"][1], serde_json::json!([0.0, 0.0]));
    assert!((json["W"][0][0].as_f64().unwrap() - 0.1).abs() < 1e-15);
    assert!((json["A"][0][2].as_f64().unwrap() + 2.5).abs() < 1e-12);
    let seg = &json["segments"][0];
    assert_eq!(seg["start_time_s"], 0.0);
    assert_eq!(seg["duration_s"], 100.0);
    // Turning clockwise on R = u / r = 0.07 / -0.06 m.
    assert!((seg["turn_radius_m"].as_f64().unwrap() + 7.0 / 6.0).abs() < 1e-12);
    assert!((json["path_length_m"].as_f64().unwrap() - 7.0).abs() < 1e-9);
    assert!((json["final_pose"]["x_m"].as_f64().unwrap() - last[1]).abs() < 1e-15);
    // No temporary files left behind: the two files, the frames and plots, the overview page,
    // and the list of what wmr wrote (which lets a later run replace the folder).
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            ".wmr-run",
            "frames",
            "index.html",
            "plots",
            "summary.json",
            "trajectory.csv"
        ]
    );
    let mut plots: Vec<_> = std::fs::read_dir(dir.join("plots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    plots.sort();
    assert_eq!(plots, ["path.png", "states.png", "twist.png", "wheels.png"]);
    assert_eq!(json["plots"][0], "plots/states.png");
    // The lecture's every-5th-step animation: 201 frames, named in order.
    let frames = std::fs::read_dir(dir.join("frames")).unwrap().count();
    assert_eq!(frames, 201);
    assert!(
        dir.join("frames/frame_0000.png").exists() && dir.join("frames/frame_0200.png").exists()
    );
    assert_eq!(json["render"]["frames"], 201);
    assert_eq!(json["render"]["size_px"], serde_json::json!([800, 800]));
    assert!(!json["adapter"].as_str().unwrap().is_empty());
    // Recorded once, and no timings: the same scenario gives the same bytes.
    assert!(json["render"].get("adapter").is_none() && json["render"].get("renderer").is_none());
    assert!(json["render"].get("render_seconds").is_none());
}

#[test]
fn gif_has_every_frame_at_real_time() {
    let tmp = tempfile::tempdir().unwrap();
    // The lecture's spin: 314 steps of 0.1 s, every 5th drawn: 63 frames, 0.5 s apart.
    let o = wmr(
        tmp.path(),
        &["run", "lecture10-spin", "--gif", "--out", "g", "-q"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts
        .read_info(std::fs::File::open(tmp.path().join("g/animation.gif")).unwrap())
        .unwrap();
    assert_eq!((dec.width(), dec.height()), (800, 800));
    let mut n = 0;
    while let Some(f) = dec.read_next_frame().unwrap() {
        assert_eq!(f.delay, 50, "frame {n}");
        n += 1;
    }
    assert_eq!(n, 63);
    assert_eq!(
        std::fs::read_dir(tmp.path().join("g/frames"))
            .unwrap()
            .count(),
        63
    );
    let size = std::fs::metadata(tmp.path().join("g/animation.gif"))
        .unwrap()
        .len();
    assert!(size < 1_000_000, "GIF of 63 frames is {size} bytes");
}

#[test]
fn an_unknown_adapter_exits_1_and_writes_nothing_and_verbose_names_the_adapter() {
    an_unknown_adapter_exits_1_and_writes_nothing_and_verbose_names_the_adapter_on(&["cpu"]);
}

/// With `renderers` for `--verbose` (the CPU renderer is always there).
fn an_unknown_adapter_exits_1_and_writes_nothing_and_verbose_names_the_adapter_on(
    renderers: &[&str],
) {
    let tmp = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(["run", "--out", "a"])
        .env("WGPU_ADAPTER_NAME", "no-such-gpu-anywhere")
        .current_dir(tmp.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no-such-gpu-anywhere"),
        "{}",
        stderr(&o)
    );
    assert!(!tmp.path().join("a").exists());
    // --verbose names the renderer summary.json records.
    for r in renderers {
        let out = format!("v-{r}");
        let o = wmr(
            tmp.path(),
            &[
                "run",
                "lecture10-body-twist",
                "--out",
                &out,
                "--verbose",
                "--renderer",
                r,
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let err = stderr(&o);
        let line = err
            .lines()
            .find(|l| l.starts_with("renderer: "))
            .unwrap_or_else(|| panic!("{err}"));
        let json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(tmp.path().join(&out).join("summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(
            line.trim_start_matches("renderer: "),
            json["adapter"].as_str().unwrap()
        );
        assert_eq!(json["renderer"], *r);
    }
}

#[test]
fn plots_only_draws_plots_but_no_frames() {
    let tmp = tempfile::tempdir().unwrap();
    let o = wmr(
        tmp.path(),
        &[
            "run",
            "lecture10-body-twist",
            "--plots-only",
            "--out",
            "p",
            "-q",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!tmp.path().join("p/frames").exists());
    // A body-twist robot has no wheels: three plots.
    let n = std::fs::read_dir(tmp.path().join("p/plots"))
        .unwrap()
        .count();
    assert_eq!(n, 3);
    let img = image::open(tmp.path().join("p/plots/states.png")).unwrap();
    assert_eq!((img.width(), img.height()), (800, 600));
    let o = wmr(tmp.path(), &["run", "--plots-only", "--no-render"]);
    assert_eq!(o.status.code(), Some(2), "the two flags conflict");
}

#[test]
fn no_render_writes_numbers_only() {
    let tmp = tempfile::tempdir().unwrap();
    let o = wmr(tmp.path(), &["run", "--no-render", "--out", "n", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!tmp.path().join("n/frames").exists() && !tmp.path().join("n/plots").exists());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("n/summary.json")).unwrap())
            .unwrap();
    assert!(json["render"].is_null());
}

#[test]
fn straight_run_reports_no_turn_radius() {
    let tmp = tempfile::tempdir().unwrap();
    let o = wmr(
        tmp.path(),
        &[
            "run",
            "lecture10-straight",
            "--out",
            "s",
            "--quiet",
            "--no-render",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("s/summary.json")).unwrap())
            .unwrap();
    assert!(json["segments"][0]["turn_radius_m"].is_null());
    assert_eq!(json["segments"][0]["body_twist"]["r_rad_s"], 0.0);
    // 0.005 m/s for 100 s along 45 degrees.
    let (x, y) = (
        json["final_pose"]["x_m"].as_f64().unwrap(),
        json["final_pose"]["y_m"].as_f64().unwrap(),
    );
    let d = 0.5 / 2f64.sqrt();
    assert!(
        (x - (0.5 + d)).abs() < 1e-12 && (y - (0.5 + d)).abs() < 1e-12,
        "{x} {y}"
    );
}

#[test]
fn model_json_prints_the_lecture_matrices() {
    let tmp = tempfile::tempdir().unwrap();
    let o = wmr(tmp.path(), &["model", "lecture10-straight", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let w = j["W"].as_array().unwrap();
    // a = 0.05, d = 0.1: W = [0.025 0.025; 0 0; -0.25 0.25].
    let expect = [[0.025, 0.025], [0.0, 0.0], [-0.25, 0.25]];
    for i in 0..3 {
        for k in 0..2 {
            assert!(
                (w[i][k].as_f64().unwrap() - expect[i][k]).abs() < 1e-15,
                "{w:?}"
            );
        }
    }
    assert_eq!(j["rank"], 2);
    assert_eq!(j["omnidirectional"], false);
    let o = wmr(tmp.path(), &["model", "mecanum-square"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("rank 3: omnidirectional"), "{text}");
    assert!(text.contains("front-left"), "{text}");
}

#[test]
fn list_names_every_builtin_and_version_prints() {
    let tmp = tempfile::tempdir().unwrap();
    let o = wmr(tmp.path(), &["list"]);
    let text = String::from_utf8_lossy(&o.stdout);
    for name in [
        "lecture10-spiral",
        "lecture10-straight",
        "lecture10-one-wheel",
        "lecture10-spin",
        "firda-two-trajectories",
        "mecanum-square",
        "omni3-drift",
    ] {
        assert!(text.contains(name), "{name} missing from:\n{text}");
    }
    let o = wmr(tmp.path(), &["--version"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains(env!("CARGO_PKG_VERSION")));
}

#[test]
fn a_scenario_file_runs_from_its_path() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("mine.toml"),
        "[robot]\nkind = \"unicycle\"\n[sim]\ndt = 0.5\n[[segment]]\nduration = 2.0\nunicycle = [1.0, 0.0]\n",
    )
    .unwrap();
    let o = wmr(tmp.path(), &["run", "mine.toml", "--no-render"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // No name key: the folder is named after the file.
    let csv = std::fs::read_to_string(tmp.path().join("out/mine/trajectory.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some("t,x,y,psi,u,v,r"));
    assert_eq!(csv.lines().last(), Some("2.0,2.0,0.0,0.0,1.0,0.0,0.0"));
}

#[test]
fn invalid_scenario_exits_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("bad.toml"),
        "[robot]\nkind = \"differential\"\nwheel_radius = 0.2\nhalf_track = 0.5\n[sim]\ndt = 0.1\n[[segment]]\nduration = 1.05\nwheel_speeds = [1.0, 1.0]\n",
    )
    .unwrap();
    let o = wmr(tmp.path(), &["run", "bad.toml", "--out", "o"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.starts_with("error: bad.toml:8:12: key `segment[0].duration`"),
        "{e}"
    );
    assert!(!e.contains("panicked") && !e.contains("backtrace"), "{e}");
    assert!(!tmp.path().join("o").exists());
    // An unknown scenario name exits 2 with a hint.
    let o = wmr(tmp.path(), &["run", "lecture10-spirl"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("did you mean `lecture10-spiral`"),
        "{}",
        stderr(&o)
    );
    assert!(!tmp.path().join("out").exists());
}

#[test]
fn usage_errors_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    assert_eq!(wmr(tmp.path(), &["fly"]).status.code(), Some(2));
    assert_eq!(
        wmr(tmp.path(), &["run", "--integrator", "verlet"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(wmr(tmp.path(), &["model"]).status.code(), Some(2));
}

#[test]
fn unwritable_output_folder_exits_1() {
    let tmp = tempfile::tempdir().unwrap();
    // A file where the output folder should be: cannot be created, whoever runs the test.
    std::fs::write(tmp.path().join("blocked"), "x").unwrap();
    let o = wmr(tmp.path(), &["run", "--out", "blocked/sub", "--no-render"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("cannot write blocked/sub"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn integrator_flag_overrides_the_scenario() {
    let tmp = tempfile::tempdir().unwrap();
    let read_end = |dir: &str| -> (f64, f64) {
        let j: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(tmp.path().join(dir).join("summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(
            j["sim"]["integrator"],
            if dir == "e" { "euler" } else { "exact" }
        );
        (
            j["final_pose"]["x_m"].as_f64().unwrap(),
            j["final_pose"]["y_m"].as_f64().unwrap(),
        )
    };
    assert!(
        wmr(tmp.path(), &["run", "--out", "e", "-q", "--no-render"])
            .status
            .success()
    );
    assert!(
        wmr(
            tmp.path(),
            &[
                "run",
                "--out",
                "x",
                "-q",
                "--integrator",
                "exact",
                "--no-render"
            ]
        )
        .status
        .success()
    );
    let (ex, ey) = read_end("e");
    let (xx, xy) = read_end("x");
    // Exact: a circle of radius 7/6 m, 6 rad of arc from psi0 = 45 deg.
    let (r, psi0, psi1) = (
        7.0 / 6.0,
        std::f64::consts::FRAC_PI_4,
        std::f64::consts::FRAC_PI_4 - 6.0,
    );
    let (cx, cy) = (0.5 + r * psi0.sin(), 0.5 - r * psi0.cos());
    assert!((xx - (cx - r * psi1.sin())).abs() < 1e-9 && (xy - (cy + r * psi1.cos())).abs() < 1e-9);
    // Euler drifts outward from the true circle by a visible amount at dt = 0.1.
    let drift = ((ex - cx).hypot(ey - cy) - r).abs();
    assert!(drift > 1e-4, "{drift}");
}

/// A long run round the same circle hundreds of times: its path, thinned before layout and
/// capped in pixels, stays within the adapter's buffer limits (it once asked for a vertex
/// buffer of over a gigabyte), and the frames' path likewise.
#[test]
fn a_long_many_lap_run_draws_within_the_buffer_limits() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("laps.toml"),
        "name = \"laps\"\n[robot]\nkind = \"unicycle\"\n[sim]\ndt = 0.001\n\
         [[segment]]\nduration = 1500.0\nunicycle = [1.0, 1.0]\n\
         [render]\nsize = [200, 200]\nplot_size = [400, 300]\nstride = 300000\n",
    )
    .unwrap();
    let o = wmr(tmp.path(), &["run", "laps.toml", "--out", "o", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(tmp.path().join("o/plots/path.png"))
        .unwrap()
        .to_rgba8();
    // The circle is drawn: blue path pixels (MATLAB 'b') exist.
    let blue = img
        .pixels()
        .filter(|p| p[2] > 200 && p[0] < 80 && p[1] < 80)
        .count();
    assert!(blue > 100, "{blue} path pixels");
    assert_eq!(
        std::fs::read_dir(tmp.path().join("o/frames"))
            .unwrap()
            .count(),
        6
    );
}

/// The tests of this module that need an adapter (the `gpu` target runs them).
pub(crate) const GPU: &[GpuTest] = &[GpuTest::new(
    "an_unknown_adapter_exits_1_and_writes_nothing_and_verbose_names_the_adapter",
    |_| an_unknown_adapter_exits_1_and_writes_nothing_and_verbose_names_the_adapter_on(&["gpu"]),
)];

/// What drivers print while wmr probes for an adapter stays off standard error: on a machine
/// without a desktop session (no `XDG_RUNTIME_DIR`), Mesa's Vulkan device-select layer prints
/// `error: XDG_RUNTIME_DIR is invalid or not set in the environment.` once per instance, which
/// a quiet run used to show twice before succeeding. Both the automatic choice (which falls
/// back to the CPU renderer here) and an explicit `--renderer gpu` are quiet with `-q`.
#[test]
fn adapter_probing_prints_nothing_on_a_machine_without_a_session() {
    let tmp = tempfile::tempdir().unwrap();
    let quiet = |renderer: &str, out: &str| {
        Command::new(env!("CARGO_BIN_EXE_wmr"))
            .args([
                "run",
                "lecture10-spin",
                "--renderer",
                renderer,
                "--out",
                out,
                "-q",
            ])
            .env_remove("XDG_RUNTIME_DIR")
            .env_remove("WAYLAND_DISPLAY")
            .env("WGPU_BACKEND", "vulkan,gl")
            .current_dir(tmp.path())
            .output()
            .expect("the wmr binary runs")
    };
    let auto = quiet("auto", "a");
    assert!(auto.status.success(), "{}", stderr(&auto));
    assert_eq!(stderr(&auto), "", "a quiet automatic run prints nothing");
    assert!(auto.stdout.is_empty());
    let gpu = quiet("gpu", "g");
    match gpu.status.code() {
        Some(0) => {
            assert_eq!(stderr(&gpu), "", "a quiet GPU run prints nothing");
            assert!(tmp.path().join("g/frames/frame_0000.png").is_file());
        }
        // No adapter at all: the error is wmr's own, one message, no driver lines before it.
        _ if std::env::var_os("CI").is_none() => {
            let err = stderr(&gpu);
            assert!(err.starts_with("error: no GPU adapter found"), "{err}");
        }
        _ => panic!("CI has no GPU adapter: {}", stderr(&gpu)),
    }
}
