//! Steerable wheels, castors, synchro and car-like robots on the one wheel model (the
//! lecture's part 2), against closed forms: a bicycle's circle of radius L / tan(steer),
//! Ackermann's cot(outer) - cot(inner) = track / wheelbase, a synchro drive's translation, a
//! swerve robot's any twist, a trailing castor's tan(beta / 2) decay, the slip of
//! inconsistent wheel speeds, and Campion's types.

use std::process::Command;

use wmr_app::kinematics::Run;
use wmr_app::scenario::Scenario;

fn run(src: &str) -> (Scenario, Run) {
    let s = Scenario::parse(src, "test.toml", "test").unwrap_or_else(|e| panic!("{e}"));
    let r = s.simulation.run().unwrap();
    (s, r)
}

fn car(kind: &str, extra: &str, input: &str) -> String {
    format!(
        "[robot]\nkind = \"{kind}\"\nwheel_radius = 0.3\nwheelbase = 1.2\n{extra}\n[sim]\ndt = 0.05\nintegrator = \"exact\"\n[[segment]]\nduration = 20.0\n{input}\n"
    )
}

/// The rear axle's centre at row `k` (it sits at x = -wheelbase / 2 in the body frame).
fn rear_axle(r: &Run, k: usize, half: f64) -> (f64, f64) {
    let p = r.trajectory.pose[k];
    (p.x - half * p.psi.cos(), p.y - half * p.psi.sin())
}

#[test]
fn a_bicycle_at_a_constant_steering_angle_drives_a_circle_of_radius_l_over_tan_steer() {
    let (_, r) = run(&car("bicycle", "", "car = [1.5, 20.0]"));
    let radius = 1.2 / 20f64.to_radians().tan();
    // Starting at the origin heading +x, the rear axle's centre circles (-0.6, R).
    let centre = (-0.6, radius);
    for k in 0..r.trajectory.len() {
        let (x, y) = rear_axle(&r, k, 0.6);
        let d = (x - centre.0).hypot(y - centre.1);
        assert!((d - radius).abs() < 1e-9, "row {k}: {d} vs {radius}");
    }
    // The front wheel's angle is the steering angle itself, and nothing slips.
    assert!((r.trajectory.steering_at(0)[0] - 20f64.to_radians()).abs() < 1e-12);
    assert!(r.segments[0].slip < 1e-9, "{}", r.segments[0].slip);
    // Yaw rate v tan(steer) / L.
    let expect_r = 1.5 * 20f64.to_radians().tan() / 1.2;
    assert!((r.trajectory.twist[0].r - expect_r).abs() < 1e-12);
}

#[test]
fn ackermann_front_angles_satisfy_cot_outer_minus_cot_inner_is_track_over_wheelbase() {
    for steer in [-25.0f64, 5.0, 15.0, 35.0] {
        let (_, r) = run(&car(
            "ackermann",
            "track_width = 0.8",
            &format!("car = [2.0, {steer}]"),
        ));
        // Steering columns: front-left, front-right.
        let b = r.trajectory.steering_at(0);
        let (left, right) = (b[0], b[1]);
        let (inner, outer) = if steer > 0.0 {
            (left, right)
        } else {
            (right, left)
        };
        let lhs = 1.0 / outer.tan() - 1.0 / inner.tan();
        let want = 0.8 / 1.2 * steer.signum();
        assert!((lhs - want).abs() < 1e-12, "steer {steer}: {lhs} vs {want}");
        // The rear axle's centre drives the equivalent bicycle's circle, without slip.
        let radius = 1.2 / steer.to_radians().tan();
        let (x0, y0) = rear_axle(&r, 0, 0.6);
        for k in (0..r.trajectory.len()).step_by(37) {
            let (x, y) = rear_axle(&r, k, 0.6);
            assert!(((x - x0).hypot(y - y0 - radius) - radius.abs()).abs() < 1e-9);
        }
        assert!(r.segments[0].slip < 1e-9, "{}", r.segments[0].slip);
    }
}

#[test]
fn a_synchro_drive_translates_along_its_steering_angle_without_turning() {
    let (_, r) = run(
        "[robot]\nkind = \"synchro\"\nwheel_radius = 0.05\nwheels = 3\ncenter_distance = 0.2\n\
         [sim]\ndt = 0.1\n[[segment]]\nduration = 4.0\nsynchro = [0.5, 30.0]\n\
         [[segment]]\nduration = 2.0\nsynchro = [0.25, -90.0]\n",
    );
    let end = *r.trajectory.pose.last().unwrap();
    let a = 30f64.to_radians();
    let (x, y) = (2.0 * a.cos(), 2.0 * a.sin() - 0.5);
    assert!(
        (end.x - x).abs() < 1e-12 && (end.y - y).abs() < 1e-12,
        "{end:?}"
    );
    assert!(r.trajectory.pose.iter().all(|p| p.psi.abs() < 1e-12));
    assert!(r.trajectory.twist.iter().all(|z| z.r.abs() < 1e-15));
    // Every wheel turned to the steering angle and rolls at v / a.
    assert!(
        r.trajectory
            .steering_at(0)
            .iter()
            .all(|b| (b - a).abs() < 1e-15)
    );
    assert!(
        r.trajectory
            .wheel_speeds_at(0)
            .iter()
            .all(|w| (w - 10.0).abs() < 1e-12)
    );
}

#[test]
fn a_swerve_robot_reproduces_any_body_twist_turning_each_wheel_at_most_90_degrees() {
    let twists = [
        [0.3, 0.2, 0.5],
        [-0.4, 0.1, 0.0],
        [0.0, 0.0, -1.0],
        [0.0, -0.5, 0.2],
    ];
    let mut src = String::from(
        "[robot]\nkind = \"swerve\"\nwheel_radius = 0.05\nhalf_track = 0.25\nhalf_wheelbase = 0.3\n[sim]\ndt = 0.1\n",
    );
    for t in twists {
        src.push_str(&format!(
            "[[segment]]\nduration = 1.0\nbody_velocity = [{}, {}, {}]\n",
            t[0], t[1], t[2]
        ));
    }
    let (_, r) = run(&src);
    let mut prev: Option<Vec<f64>> = None;
    for (i, seg) in r.segments.iter().enumerate() {
        let z = seg.command.twist;
        let want = twists[i];
        assert!(
            (z.u - want[0]).abs() < 1e-12
                && (z.v - want[1]).abs() < 1e-12
                && (z.r - want[2]).abs() < 1e-12,
            "segment {i}: {z:?}"
        );
        assert!(seg.slip < 1e-9, "segment {i}: slip {}", seg.slip);
        let angles = seg.command.steering.clone();
        if let Some(p) = &prev {
            for (a, b) in p.iter().zip(&angles) {
                assert!(
                    (a - b).abs() <= std::f64::consts::FRAC_PI_2 + 1e-12,
                    "{p:?} -> {angles:?}"
                );
            }
        }
        prev = Some(angles);
    }
}

#[test]
fn a_trailing_castor_swings_behind_as_tan_half_beta_decays_exponentially() {
    // A differential robot driving straight at u with a castor (offset d) at x = -0.2 that
    // starts across the motion: beta_dot = -u sin(beta) / d, so
    // tan(beta / 2) = tan(beta0 / 2) exp(-u t / d).
    let (_, r) = run("[robot]\nkind = \"custom\"\n\
         [[robot.wheel]]\nname = \"left\"\nradius = 0.1\nx = 0.0\ny = 0.2\n\
         [[robot.wheel]]\nname = \"right\"\nradius = 0.1\nx = 0.0\ny = -0.2\n\
         [[robot.wheel]]\nname = \"castor\"\ntype = \"castor\"\ndriven = false\noffset = 0.05\nradius = 0.03\nx = -0.2\ny = 0.0\nmount_angle_deg = 100.0\n\
         [sim]\ndt = 0.001\nintegrator = \"rk4\"\n[[segment]]\nduration = 1.0\nwheel_speeds = [2.0, 2.0]\n");
    let (u, d, b0) = (0.2, 0.05, 100f64.to_radians());
    for k in (0..r.trajectory.len()).step_by(50) {
        let t = r.trajectory.t[k];
        let want = 2.0 * ((b0 / 2.0).tan() * (-u * t / d).exp()).atan();
        let got = r.trajectory.steering_at(k)[0];
        assert!((got - want).abs() < 1e-9, "t = {t}: {got} vs {want}");
    }
    // The castor rolls at its contact point's speed along its plane: u cos(beta) / a.
    let k = 300;
    let beta = r.trajectory.steering_at(k)[0];
    assert!((r.trajectory.wheel_speeds_at(k)[2] - u * beta.cos() / 0.03).abs() < 1e-12);
    assert!(r.segments[0].slip < 1e-12);
}

#[test]
fn inconsistent_wheel_speeds_report_the_slip_they_need() {
    // Mecanum (a = 0.05): A's left null space is (1, 1, -1, -1) / 2, so wheel speeds (1, 0, 0, 0)
    // leave a residual of 0.5 rad/s, a * 0.5 = 0.025 m/s of slip.
    let (_, r) = run(
        "[robot]\nkind = \"mecanum\"\nwheel_radius = 0.05\nhalf_track = 0.15\nhalf_wheelbase = 0.2\n\
         [sim]\ndt = 0.1\n[[segment]]\nduration = 1.0\nwheel_speeds = [1.0, 0.0, 0.0, 0.0]\n\
         [[segment]]\nduration = 1.0\nwheel_speeds = [1.0, 1.0, 1.0, 1.0]\n",
    );
    assert!(
        (r.segments[0].slip - 0.025).abs() < 1e-12,
        "{}",
        r.segments[0].slip
    );
    assert!(r.segments[1].slip < 1e-15);
    // A car's wheel layout with both front wheels held parallel instead of by Ackermann's
    // geometry: the two front no-slip rows cannot both hold while the body turns. (An
    // `ackermann` robot refuses angles wheel by wheel; a custom robot steers each on its own.)
    let wheel = |name: &str, x: f64, y: f64, steered: bool| {
        format!(
            "[[robot.wheel]]\nname = \"{name}\"\nradius = 0.3\nx = {x}\ny = {y}\n{}",
            if steered {
                "type = \"steerable\"\ndriven = false\n"
            } else {
                ""
            }
        )
    };
    let (_, r) = run(&format!(
        "[robot]\nkind = \"custom\"\n{}{}{}{}[sim]\ndt = 0.05\n[[segment]]\nduration = 20.0\n\
         steering_deg = [20.0, 20.0]\nwheel_speeds = [5.0, 5.0]\n",
        wheel("rear-left", -0.6, 0.4, false),
        wheel("rear-right", -0.6, -0.4, false),
        wheel("front-left", 0.6, 0.4, true),
        wheel("front-right", 0.6, -0.4, true),
    ));
    assert!(r.segments[0].slip > 1e-3, "{}", r.segments[0].slip);
}

#[test]
fn wmr_model_reports_campions_types() {
    let cases = [
        ("lecture10-spiral", [2, 0], "differential drive"),
        ("omni3-drift", [3, 0], "omnidirectional"),
        ("mecanum-square", [3, 0], "omnidirectional"),
    ];
    let tmp = tempfile::tempdir().unwrap();
    let mut files: Vec<(String, [u64; 2], &str)> = cases
        .iter()
        .map(|(n, t, d)| (n.to_string(), [t[0], t[1]], *d))
        .collect();
    for (kind, keys, t, d, driven) in [
        (
            "bicycle",
            "wheel_radius = 0.3\nwheelbase = 1.2",
            [1, 1],
            "car-like",
            1,
        ),
        (
            "ackermann",
            "wheel_radius = 0.3\nwheelbase = 1.2\ntrack_width = 0.8",
            [1, 1],
            "car-like",
            2,
        ),
        (
            "synchro",
            "wheel_radius = 0.05\nwheels = 3\ncenter_distance = 0.2",
            [1, 1],
            "car-like",
            3,
        ),
        (
            "swerve",
            "wheel_radius = 0.05\nhalf_track = 0.2\nhalf_wheelbase = 0.3",
            [1, 2],
            "two or more independently steerable wheels",
            4,
        ),
    ] {
        let speeds = vec!["1.0"; driven].join(", ");
        let path = tmp.path().join(format!("{kind}.toml"));
        std::fs::write(
            &path,
            format!("[robot]\nkind = \"{kind}\"\n{keys}\n[sim]\ndt = 0.1\n[[segment]]\nduration = 1.0\nwheel_speeds = [{speeds}]\n"),
        )
        .unwrap();
        files.push((path.to_string_lossy().into_owned(), t, d));
    }
    for (arg, t, d) in files {
        let o = Command::new(env!("CARGO_BIN_EXE_wmr"))
            .args(["model", &arg, "--json"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{arg}: {err}");
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(j["campion_type"], serde_json::json!(t), "{arg}");
        assert_eq!(j["campion_description"], d, "{arg}");
        assert_eq!(
            j["mobility"].as_u64().unwrap() + j["steerability"].as_u64().unwrap(),
            j["maneuverability"].as_u64().unwrap()
        );
    }
}

#[test]
fn the_cli_warns_of_slip_and_writes_steering_columns_and_summary_keys() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("slip.toml"),
        "[robot]\nkind = \"mecanum\"\nwheel_radius = 0.05\nhalf_track = 0.15\nhalf_wheelbase = 0.2\n\
         [sim]\ndt = 0.1\n[[segment]]\nduration = 1.0\nwheel_speeds = [1.0, 0.0, 0.0, 0.0]\n",
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(["run", "slip.toml", "--no-render", "--out", "s"])
        .current_dir(tmp.path())
        .output()
        .unwrap();
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning: segment[0]:") && err.contains("slip up to 0.0250 m/s"),
        "{err}"
    );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("s/summary.json")).unwrap())
            .unwrap();
    assert!((j["segments"][0]["slip_m_s"].as_f64().unwrap() - 0.025).abs() < 1e-12);
    // A car: beta columns after the wheel speeds, steering and turning radius in the summary.
    let o = Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(["run", "car-circle", "--no-render", "--out", "c"])
        .current_dir(tmp.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!String::from_utf8_lossy(&o.stderr).contains("warning"));
    let csv = std::fs::read_to_string(tmp.path().join("c/trajectory.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "t,x,y,psi,u,v,r,w1,w2,w3,w4,beta1,beta2"
    );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("c/summary.json")).unwrap())
            .unwrap();
    let seg = &j["segments"][0];
    let radius = 2.5 / 20f64.to_radians().tan();
    assert!((seg["rear_axle_turning_radius_m"].as_f64().unwrap() - radius).abs() < 1e-9);
    assert_eq!(seg["steering_deg"].as_array().unwrap().len(), 2);
    assert_eq!(
        j["robot"]["steered_wheels"],
        serde_json::json!(["front-left", "front-right"])
    );
}

#[test]
fn steering_inputs_are_checked_against_the_robot() {
    let bad = [
        (
            "[robot]\nkind = \"differential\"\nwheel_radius = 0.1\nhalf_track = 0.2\n[sim]\ndt = 0.1\n[[segment]]\nduration = 1.0\nwheel_speeds = [1.0, 1.0]\nsteering_deg = [10.0]\n",
            "segment[0].steering_deg",
            "no steerable wheels",
        ),
        (
            "[robot]\nkind = \"bicycle\"\nwheel_radius = 0.3\nwheelbase = 1.2\n[sim]\ndt = 0.1\n[[segment]]\nduration = 1.0\ncar = [1.0, 95.0]\n",
            "segment[0].car",
            "between -90 and 90",
        ),
        (
            "[robot]\nkind = \"synchro\"\nwheel_radius = 0.05\nwheels = 3\ncenter_distance = 0.2\n[sim]\ndt = 0.1\n[[segment]]\nduration = 1.0\ncar = [1.0, 10.0]\n",
            "segment[0].car",
            "car-like",
        ),
        (
            "[robot]\nkind = \"bicycle\"\nwheel_radius = 0.3\nwheelbase = 1.2\n[sim]\ndt = 0.1\n[[segment]]\nduration = 1.0\nwheel_speeds = [1.0, 2.0]\n",
            "segment[0].wheel_speeds",
            "1 driven wheels (rear)",
        ),
        (
            "[robot]\nkind = \"ackermann\"\nwheel_radius = 0.3\nwheelbase = 1.2\ntrack_width = 0.8\n[sim]\ndt = 0.1\n[[segment]]\nduration = 1.0\nreference = { shape = \"circle\", radius = 1.0, period = 10.0 }\n",
            "segment[0].reference",
            "steers its wheels",
        ),
        (
            "[robot]\nkind = \"custom\"\n[[robot.wheel]]\nradius = 0.1\nx = 0.0\ny = 0.0\ntype = \"castor\"\n[sim]\ndt = 0.1\n[[segment]]\nduration = 1.0\nwheel_speeds = [1.0]\n",
            "robot.wheel[0].offset",
            "needs `offset`",
        ),
        (
            "[robot]\nkind = \"custom\"\n[[robot.wheel]]\nradius = 0.1\nx = 0.0\ny = 0.0\ntype = \"fixed\"\nroller_angle_deg = 45.0\n[sim]\ndt = 0.1\n[[segment]]\nduration = 1.0\nwheel_speeds = [1.0]\n",
            "robot.wheel[0].roller_angle_deg",
            "only a swedish wheel",
        ),
        (
            "[robot]\nkind = \"synchro\"\nwheel_radius = 0.05\nwheels = 1\ncenter_distance = 0.2\n[sim]\ndt = 0.1\n[[segment]]\nduration = 1.0\nsynchro = [1.0, 0.0]\n",
            "robot.wheels",
            "whole number from 2 to 16",
        ),
    ];
    for (src, key, msg) in bad {
        let e = Scenario::parse(src, "s.toml", "s").unwrap_err().to_string();
        assert!(e.contains(&format!("key `{key}`")), "{e}");
        assert!(e.contains(msg), "{e}");
        assert!(e.starts_with("s.toml:"), "{e}");
    }
}

#[test]
fn a_steering_rate_turns_the_wheel_linearly_and_the_bicycle_follows_the_changing_curvature() {
    // Front wheel from 0 at 10 deg/s for 2 s, then a car segment straight ahead.
    let (_, r) = run(&format!(
        "{}[[segment]]\nduration = 1.0\ncar = [1.0, 0.0]\n",
        car(
            "bicycle",
            "",
            "wheel_speeds = [3.0]\nsteering_rate_deg_s = [10.0]"
        )
        .replace("duration = 20.0", "duration = 2.0")
    ));
    let dt = 0.05;
    // Rows 0..40 are the turning segment's (its 40 steps of 0.05 s).
    for k in 0..40 {
        let want = (10.0 * k as f64 * dt).to_radians();
        let got = r.trajectory.steering_at(k)[0];
        assert!((got - want).abs() < 1e-12, "row {k}: {got} vs {want}");
        // Yaw rate u tan(beta) / L at every row, with u = a omega = 0.9 m/s.
        let z = r.trajectory.twist[k];
        assert!(
            (z.r - 0.9 * want.tan() / 1.2).abs() < 1e-12,
            "row {k}: {z:?}"
        );
    }
    // The car input then sets the angle back to straight ahead.
    assert_eq!(r.trajectory.steering_at(40)[0], 0.0);
}

#[test]
fn frames_draw_a_steered_wheel_at_the_body_heading_plus_its_steering_angle() {
    use wmr_app::draw::Primitive;
    use wmr_app::view::FramePlan;
    let s = Scenario::from_path_or_builtin("car-circle").unwrap();
    let r = s.simulation.run().unwrap();
    let plan = FramePlan::new(&s.simulation, &r, &s.render);
    let frame = plan.rows.len() / 2;
    let row = plan.rows[frame];
    let want = r.trajectory.pose[row].psi + r.trajectory.steering_at(row)[0];
    // The first steered part is the front-left wheel's bar: its long side, in pixels (y down),
    // points along psi + beta.
    let marks = plan.marks(frame);
    let Some(Primitive::FillPolygon { points, .. }) = marks.first() else {
        panic!("no steered wheel among the marks")
    };
    let (dx, dy) = (points[1][0] - points[0][0], -(points[1][1] - points[0][1]));
    let got = f64::from(dy).atan2(f64::from(dx));
    let diff = (got - want).sin().abs();
    assert!(
        diff < 1e-3,
        "wheel drawn at {got}, expected {want} (mod pi)"
    );
    // The two front wheels turn; the rigid robot shape holds only the rear ones.
    assert_eq!(plan.robot.steered.len(), 2);
}
