//! The run's last row: its command, desired pose and error are evaluated at t(end), as the
//! lecture's loop evaluates eta_d and zeta at every t(i) including the last, checked against
//! loops written out here independently of wmr's controllers, and for every built-in scenario
//! against the same run one step longer.

use std::path::Path;
use std::process::Command;

use wmr_app::kinematics::{Run, SegmentPlan};
use wmr_app::scenario::{Scenario, builtin};

/// Absolute tolerance for every CSV column: both sides do the same arithmetic in a different
/// order, so they agree to rounding, far inside it.
const TOL: f64 = 1e-9;

/// The rows of `DIR/trajectory.csv` after `wmr run SCENARIO --no-render --out DIR`, by column name.
fn run_csv(dir: &Path, scenario: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(["run", scenario, "--no-render", "-q", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

fn wrap(a: f64) -> f64 {
    a.sin().atan2(a.cos())
}

/// Compares every column of every row with the loop's values (named as the CSV's header).
fn assert_rows(header: &[String], rows: &[Vec<f64>], expected: &[Vec<(&str, f64)>]) {
    assert_eq!(rows.len(), expected.len(), "row count");
    for (k, (row, want)) in rows.iter().zip(expected).enumerate() {
        assert_eq!(row.len(), header.len(), "row {k}");
        for (name, value) in want {
            let col = header.iter().position(|h| h == name).unwrap();
            let got = row[col];
            let diff = if *name == "e_psi" {
                wrap(got - value).abs()
            } else {
                (got - value).abs()
            };
            assert!(
                diff <= TOL,
                "row {k} (t = {}), {name}: wmr {got}, loop {value}",
                row[0]
            );
        }
    }
}

#[test]
fn lecture_tracking_matches_the_lectures_loop_in_every_row_and_column_including_t_end() {
    let tmp = tempfile::tempdir().unwrap();
    let (header, rows) = run_csv(tmp.path(), "lecture10-tracking");
    // The lecture's loop: for i = 1:length(t), eta_d and its rate at t(i), zeta = inv(J(psi))
    // eta_d_dot (K = 0), the error, then eta(:, i+1) = eta(:, i) + dt J(psi) zeta.
    let dt = 0.1;
    let (mut x, mut y, mut psi) = (0.5f64, 0.5f64, 45f64.to_radians());
    let mut expected = Vec::new();
    for i in 0..=1000 {
        let t = i as f64 * dt;
        let (xd, yd, psid) = (2.0 - 2.0 * (0.1 * t).cos(), 2.0 * (0.1 * t).sin(), 0.1 * t);
        let (xd_dot, yd_dot, psid_dot) = (0.2 * (0.1 * t).sin(), 0.2 * (0.1 * t).cos(), 0.1);
        let (s, c) = psi.sin_cos();
        let (u, v, r) = (c * xd_dot + s * yd_dot, -s * xd_dot + c * yd_dot, psid_dot);
        expected.push(vec![
            ("t", t),
            ("x", x),
            ("y", y),
            ("psi", psi),
            ("u", u),
            ("v", v),
            ("r", r),
            ("x_d", xd),
            ("y_d", yd),
            ("psi_d", psid),
            ("e_x", xd - x),
            ("e_y", yd - y),
            ("e_psi", psid - psi),
        ]);
        x += dt * (c * u - s * v);
        y += dt * (s * u + c * v);
        psi += dt * r;
    }
    assert_rows(&header, &rows, &expected);
    // The final row's reference is eta_d(100 s), not eta_d(99.9 s).
    let last = rows.last().unwrap();
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    assert_eq!(last[col("t")], 100.0);
    assert!((last[col("x_d")] - (2.0 - 2.0 * 10f64.cos())).abs() < 1e-12);
}

#[test]
fn kanayama_tracking_with_wheels_matches_an_independent_loop_including_t_end() {
    // A differential robot (a = 0.1, d = 0.2) on a circle of radius 1.5 with Kanayama's law and
    // gains (1, 4, 2): written out here as the README states the law and the wheel model.
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("kanayama.toml");
    std::fs::write(
        &file,
        "[robot]\nkind = \"differential\"\nwheel_radius = 0.1\nhalf_track = 0.2\n[sim]\ndt = 0.05\n\
         integrator = \"euler\"\ninitial_pose = { x = 1.2, y = -0.2, psi_deg = 80.0 }\n[[segment]]\n\
         duration = 12.0\ngain = [1.0, 4.0, 2.0]\nreference = { x = \"1.5*cos(0.2*t)\", \
         y = \"1.5*sin(0.2*t)\", psi = \"0.2*t + pi/2\", x_dot = \"-0.3*sin(0.2*t)\", \
         y_dot = \"0.3*cos(0.2*t)\", psi_dot = \"0.2\" }\n",
    )
    .unwrap();
    let (header, rows) = run_csv(tmp.path(), file.to_str().unwrap());
    let (a, d, dt) = (0.1, 0.2, 0.05);
    let (kx, ky, kpsi) = (1.0, 4.0, 2.0);
    let (mut x, mut y, mut psi) = (1.2f64, -0.2f64, 80f64.to_radians());
    let mut expected = Vec::new();
    for i in 0..=240 {
        let t = i as f64 * dt;
        let (xd, yd, psid) = (
            1.5 * (0.2 * t).cos(),
            1.5 * (0.2 * t).sin(),
            0.2 * t + std::f64::consts::FRAC_PI_2,
        );
        let (xd_dot, yd_dot, wd) = (-0.3 * (0.2 * t).sin(), 0.3 * (0.2 * t).cos(), 0.2);
        let (ex, ey, epsi) = (xd - x, yd - y, wrap(psid - psi));
        let (s, c) = psi.sin_cos();
        let (ebx, eby) = (c * ex + s * ey, -s * ex + c * ey);
        let vd = psid.cos() * xd_dot + psid.sin() * yd_dot;
        let u = vd * epsi.cos() + kx * ebx;
        let r = wd + vd * (ky * eby + kpsi * epsi.sin());
        // u = a (w1 + w2) / 2, r = a (w2 - w1) / (2 d).
        let (w1, w2) = ((u - d * r) / a, (u + d * r) / a);
        expected.push(vec![
            ("t", t),
            ("x", x),
            ("y", y),
            ("psi", psi),
            ("u", u),
            ("v", 0.0),
            ("r", r),
            ("w1", w1),
            ("w2", w2),
            ("x_d", xd),
            ("y_d", yd),
            ("psi_d", psid),
            ("e_x", ex),
            ("e_y", ey),
            ("e_psi", epsi),
        ]);
        x += dt * c * u;
        y += dt * s * u;
        psi += dt * r;
    }
    assert_rows(&header, &rows, &expected);
}

/// The run with its last segment one step longer.
fn one_step_longer(s: &Scenario) -> Run {
    let mut sim = s.simulation.clone();
    let last: &mut SegmentPlan = sim.segments.last_mut().unwrap();
    last.steps += 1;
    sim.run().unwrap()
}

#[test]
fn every_builtins_last_row_is_what_one_more_step_would_evaluate() {
    // Row N of a run one step longer is an ordinary step: evaluated at t_N and the pose there.
    // The final row of the run itself must equal it in every column, bit for bit, whatever the
    // controller (tracking, profiles, pure pursuit, go-to-pose, the PWM model).
    let mut compared = 0;
    for b in builtin::ALL {
        let s = Scenario::from_path_or_builtin(b.name).unwrap();
        let run = s.simulation.run().unwrap();
        if run.segments.last().unwrap().ended_early {
            // The final row is the finishing step's own evaluation; nothing follows it.
            assert!(run.steps() < s.simulation.total_steps(), "{}", b.name);
            continue;
        }
        let longer = one_step_longer(&s);
        let (a, b2) = (&run.trajectory, &longer.trajectory);
        let n = a.len();
        assert_eq!(b2.len(), n + 1, "{}", b.name);
        for k in 0..n {
            assert_eq!(a.t[k], b2.t[k], "{} row {k}", b.name);
            assert_eq!(a.pose[k], b2.pose[k], "{} row {k}", b.name);
            assert_eq!(a.twist[k], b2.twist[k], "{} row {k}: twist", b.name);
            assert_eq!(
                a.wheel_speeds_at(k),
                b2.wheel_speeds_at(k),
                "{} row {k}",
                b.name
            );
        }
        let same = |p: &[wmr_app::kinematics::Pose], q: &[wmr_app::kinematics::Pose]| {
            p.iter()
                .zip(q)
                .all(|(p, q)| p == q || (p.x.is_nan() && q.x.is_nan()))
        };
        match (&run.reference, &longer.reference) {
            (Some(r), Some(l)) => assert!(same(r, &l[..n]), "{}: reference", b.name),
            (None, None) => {}
            _ => panic!("{}: reference column differs", b.name),
        }
        if let (Some(m), Some(l)) = (&run.markers, &longer.markers) {
            assert_eq!(m.len(), n);
            for k in 0..n {
                let (p, q) = (m[k], l[k]);
                assert!(
                    p == q || (p.1.is_nan() && q.1.is_nan()),
                    "{} row {k}: marker {p:?} vs {q:?}",
                    b.name
                );
            }
        }
        compared += 1;
    }
    assert!(compared >= 12, "{compared}");
}

#[test]
fn an_early_end_shows_in_the_steps_run_and_the_summary() {
    let s = Scenario::from_path_or_builtin("pucp-pursuit").unwrap();
    let run = s.simulation.run().unwrap();
    let seg = run.segments.last().unwrap();
    assert!(seg.ended_early, "pucp-pursuit reaches its goal early");
    let summary = wmr_app::output::summary::build(&s.simulation, "pucp-pursuit", &run);
    let json = serde_json::to_value(&summary).unwrap();
    let sim = &json["sim"];
    assert_eq!(sim["steps"].as_u64().unwrap() as usize, run.steps());
    assert_eq!(run.steps() + 1, run.trajectory.len());
    assert!(run.steps() < s.simulation.total_steps());
    assert_eq!(
        sim["planned_steps"].as_u64().unwrap() as usize,
        s.simulation.total_steps()
    );
    assert_eq!(sim["ended_early"], true);
    let duration = sim["duration_s"].as_f64().unwrap();
    assert!((duration - *run.trajectory.t.last().unwrap()).abs() < 1e-9);
    // The finishing step's evaluation is the final row: the lookahead marker is there.
    let markers = run.markers.as_ref().unwrap();
    assert!(markers.last().unwrap().1.is_finite());
}
