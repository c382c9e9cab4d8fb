//! Motor sizing, the grey-box PWM model in a run, and `wmr identify`.

use std::path::Path;
use std::process::{Command, Output};

use wmr_app::scenario::Scenario;

fn wmr(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
// 6.28 rad/s^2 is the paper's printed acceleration (62.8 rad/s in 10 s), not 2 pi.
#[allow(clippy::approx_constant)]
fn the_papers_motor_sizing_is_reported() {
    let t = tempfile::tempdir().unwrap();
    let o = wmr(
        t.path(),
        &["run", "firda-two-trajectories", "--no-render", "--out", "f"],
    );
    assert!(o.status.success(), "{}", err(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("torque 0.655 N m as the paper computes it"),
        "{out}"
    );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(t.path().join("f/summary.json")).unwrap())
            .unwrap();
    let m = &j["motor_sizing"];
    // The paper: T = 0.655 N m (masses entered as weights), F = 2.943 N, v = 0.209 m/s, P = 0.616 W.
    assert!((m["torque_paper_nm"].as_f64().unwrap() - 0.655).abs() < 5e-4);
    assert!((m["rolling_resistance_n"].as_f64().unwrap() - 2.943).abs() < 1e-9);
    assert!((m["top_speed_m_s"].as_f64().unwrap() - 0.2093).abs() < 1e-4);
    assert!((m["power_w"].as_f64().unwrap() - 0.616).abs() < 5e-4);
    assert!((m["alpha_left_rad_s2"].as_f64().unwrap() - 6.28).abs() < 1e-12);
}

#[test]
fn pwm_segments_run_through_the_grey_box_model() {
    let s = Scenario::from_path_or_builtin("pucp-greybox").unwrap();
    let run = s.simulation.run().unwrap();
    let traj = &run.trajectory;
    // Straight at 50/50 %: v -> -p3 (ul + ur) / p2 = 0.004 * 100 / 3 (w = 0 exactly).
    let k = run.segments[1].first_row - 1;
    assert!(
        (traj.twist[k].u - 0.4 / 3.0).abs() < 1e-4,
        "{}",
        traj.twist[k].u
    );
    assert_eq!(traj.twist[k].r, 0.0);
    // Turning at 40/60 %: the fixed point of v = (0.4 + 0.01 w^2) / 3, w = 1.2 / (4 + 0.5 v).
    let (mut v, mut w) = (0.1, 0.3);
    for _ in 0..50 {
        v = (0.4 + 0.01 * w * w) / 3.0;
        w = 1.2 / (4.0 + 0.5 * v);
    }
    let k = run.segments[2].first_row - 1;
    assert!(
        (traj.twist[k].u - v).abs() < 1e-4 && (traj.twist[k].r - w).abs() < 1e-4,
        "{:?} vs ({v}, {w})",
        traj.twist[k]
    );
    // The state carries over: coasting starts from the turn's speeds and decays.
    let c = run.segments[2].first_row;
    assert!(traj.twist[c].u > 0.9 * v);
    assert!(traj.twist.last().unwrap().u < 0.01 * v);
    // Running twice gives the same run (the shared model state is reset).
    let again = s.simulation.run().unwrap();
    assert_eq!(again.trajectory.pose.last(), traj.pose.last());
    // Bad input: PWM without a model.
    let e = Scenario::parse("[robot]\nkind = \"unicycle\"\n[sim]\ndt = 0.1\n[[segment]]\nduration = 1.0\npwm = [1.0, 2.0]\n", "p.toml", "p").unwrap_err();
    assert!(e.message.contains("[dynamics.model]"), "{e}");
    assert_eq!(e.line, Some(7));
}

#[test]
fn the_assignments_kinematic_model_drives_straight_and_in_circles() {
    let s = Scenario::from_path_or_builtin("pucp-kinematic-straight")
        .unwrap()
        .simulation
        .run()
        .unwrap();
    let end = *s.trajectory.pose.last().unwrap();
    assert!(
        (end.x - 40.0).abs() < 1e-12 && end.y == 0.0 && end.psi == 0.0,
        "{end:?}"
    );
    // v = 1, w = 3: a circle of radius 1/3 about (0, 1/3); wheels (v -+ w L/2) / r.
    let c = Scenario::from_path_or_builtin("pucp-kinematic-circles")
        .unwrap()
        .simulation
        .run()
        .unwrap();
    for p in &c.trajectory.pose {
        assert!((p.x.hypot(p.y - 1.0 / 3.0) - 1.0 / 3.0).abs() < 1e-12);
    }
    let w = c.trajectory.wheel_speeds_at(0);
    assert!(
        (w[0] - (1.0 - 3.0 * 6.5) / 5.0).abs() < 1e-12
            && (w[1] - (1.0 + 3.0 * 6.5) / 5.0).abs() < 1e-12
    );
}

#[test]
fn identify_recovers_synthetic_parameters_and_writes_a_usable_model() {
    let t = tempfile::tempdir().unwrap();
    let o = wmr(
        t.path(),
        &[
            "identify",
            "--synthesize",
            "0.01,-3.0,0.004,-0.5,-4.0,0.06",
            "--out",
            "data.csv",
        ],
    );
    assert!(o.status.success(), "{}", err(&o));
    let csv = std::fs::read_to_string(t.path().join("data.csv")).unwrap();
    assert_eq!(
        csv.lines().next(),
        Some("t,enc_left,enc_right,pwm_left,pwm_right")
    );
    assert_eq!(csv.lines().count(), 751);
    let o = wmr(t.path(), &["identify", "data.csv", "--out", "id", "--json"]);
    assert!(o.status.success(), "{}", err(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let p: Vec<f64> = j["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["value"].as_f64().unwrap())
        .collect();
    // Quantised, noisy encoders (one tick) and the assignment's filters: the well-excited
    // parameters come back within 10 % (measured 0.2, 0.5, 1.3, 0.3 %; the noise sets the
    // bound), and the model fits both outputs above 90 %.
    for (i, truth) in [(1, -3.0), (2, 0.004), (4, -4.0), (5, 0.06)] {
        assert!(
            ((p[i] - truth) / truth).abs() < 0.10,
            "p{} = {} vs {truth}",
            i + 1,
            p[i]
        );
    }
    assert!(
        j["fit_percent_v"].as_f64().unwrap() > 90.0 && j["fit_percent_w"].as_f64().unwrap() > 90.0,
        "{j}"
    );
    assert_eq!(j["parameters"][2]["unit"], "m/(PWM s^2)");
    assert!(!j["termination"].as_str().unwrap().is_empty());
    // The CPU renderer draws the plot wherever there is no GPU.
    assert!(t.path().join("id/plots/identification.png").exists());
    // The model snippet drives a scenario.
    let model = std::fs::read_to_string(t.path().join("id/model.toml")).unwrap();
    let scenario = format!(
        "[robot]\nkind = \"differential\"\nwheel_radius = 0.05\ntrack_width = 0.13\n[sim]\ndt = 0.01\n[[segment]]\nduration = 3.0\npwm = [50.0, 50.0]\n{model}"
    );
    let s = Scenario::parse(&scenario, "m.toml", "m").unwrap_or_else(|e| panic!("{e}\n{scenario}"));
    let r = s.simulation.run().unwrap();
    assert!((r.trajectory.twist.last().unwrap().u - 0.4 / 3.0).abs() < 0.02);
}

#[test]
fn identify_on_a_noise_free_record_is_not_biased_by_its_filters() {
    // Counts floored to whole ticks, no noise: the model's speeds go through the same
    // differences, median and moving average as the measured ones, so the filters add no
    // bias. Measured, (fitted - true) / |true|: p2 +0.47 %, p3 -0.61 %, p5 -1.80 %, p6 +1.78 %
    // (p1 -10 %, p4 +64 %: their terms move the outputs by a few percent only); before, with
    // the PWM filtered instead and the model's instantaneous speeds compared, p2 -4.8 %,
    // p3 +4.1 %, p5 -9.1 %, p6 +8.5 % (faster lags, larger gains). What remains is the quantisation through the median (see the unit test
    // `noise_free_quantised_records_recover_the_parameters_within_3_percent`); 3 % bounds it.
    let t = tempfile::tempdir().unwrap();
    let truth = [0.01, -3.0, 0.004, -0.5, -4.0, 0.06];
    let o = wmr(
        t.path(),
        &[
            "identify",
            "--synthesize",
            "0.01,-3.0,0.004,-0.5,-4.0,0.06",
            "--noise",
            "0",
            "--out",
            "data.csv",
        ],
    );
    assert!(o.status.success(), "{}", err(&o));
    let o = wmr(
        t.path(),
        &[
            "identify",
            "data.csv",
            "--out",
            "id",
            "--json",
            "--no-render",
        ],
    );
    assert!(o.status.success(), "{}", err(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for i in [1, 2, 4, 5] {
        let p = j["parameters"][i]["value"].as_f64().unwrap();
        assert!(
            ((p - truth[i]) / truth[i]).abs() < 0.03,
            "p{} = {p} vs {}",
            i + 1,
            truth[i]
        );
    }
    assert!(
        j["fit_percent_v"].as_f64().unwrap() > 97.0 && j["fit_percent_w"].as_f64().unwrap() > 97.0,
        "{j}"
    );
}

#[test]
fn bad_records_are_refused_with_exit_2() {
    let t = tempfile::tempdir().unwrap();
    let head = "t,enc_left,enc_right,pwm_left,pwm_right\n";
    let rows = |n: usize, f: &dyn Fn(usize) -> String| -> String { (0..n).map(f).collect() };
    let good_row = |k: usize| {
        format!(
            "{},{},{},{},{}\n",
            k as f64 * 0.03,
            k * 3,
            k * 4,
            if k % 50 < 25 { 30 } else { 60 },
            if k % 70 < 35 { 40 } else { 70 }
        )
    };
    let cases: Vec<(String, &str)> = vec![
        (
            format!("{head}{}0.9,1,2,oops,4\n", rows(30, &good_row)),
            ":32: `oops` in column `pwm_left` is not a number",
        ),
        (
            format!("{head}{}", rows(10, &good_row)),
            "too few samples: 10",
        ),
        (
            format!(
                "{head}{}",
                rows(100, &|k| format!(
                    "{},{},{},50,50\n",
                    k as f64 * 0.03,
                    k * 3,
                    k * 3
                ))
            ),
            "constant",
        ),
        (
            format!("{head}{}0.93,NaN,2,3,4\n", rows(31, &good_row)),
            "not finite",
        ),
        (
            format!("{head}{}0.1,1,2,3,4\n", rows(40, &good_row)),
            "time must increase",
        ),
        ("t,left,right\n0,1,2\n".to_string(), "missing `enc_left`"),
        (format!("{head}0,1,2,3\n"), "bad.csv:2: a ragged row"),
    ];
    for (text, fragment) in cases {
        std::fs::write(t.path().join("bad.csv"), text).unwrap();
        let o = wmr(
            t.path(),
            &["identify", "bad.csv", "--no-render", "--out", "x"],
        );
        assert_eq!(o.status.code(), Some(2), "{fragment}: {}", err(&o));
        assert!(
            err(&o).contains(fragment),
            "`{fragment}` not in {}",
            err(&o)
        );
        assert!(!t.path().join("x").exists(), "nothing written for bad data");
    }
    let o = wmr(
        t.path(),
        &["identify", "--synthesize", "1,2,3", "--out", "s.csv"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("six numbers"), "{}", err(&o));
}
