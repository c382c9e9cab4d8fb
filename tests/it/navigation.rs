//! Tracking, motion profiles and pure pursuit: checked against closed forms and bounds.

use crate::common;
use crate::common::gpu_tests::GpuTest;

use std::path::Path;
use std::process::{Command, Output};

use wmr_app::kinematics::Run;
use wmr_app::kinematics::pose_error;
use wmr_app::scenario::Scenario;

fn parse(src: &str) -> Scenario {
    Scenario::parse(src, "nav.toml", "nav").unwrap_or_else(|e| panic!("{e}"))
}

fn run(src: &str) -> Run {
    parse(src).simulation.run().unwrap()
}

fn flag(run: &Run, seg: usize, key: &str) -> bool {
    let c = run.segments[seg]
        .control
        .as_ref()
        .expect("a controlled segment");
    c.flags
        .iter()
        .find(|(k, _)| *k == key)
        .unwrap_or_else(|| panic!("no {key} in {:?}", c.flags))
        .1
}

fn value(run: &Run, seg: usize, key: &str) -> f64 {
    let c = run.segments[seg]
        .control
        .as_ref()
        .expect("a controlled segment");
    c.values
        .iter()
        .find(|(k, _)| *k == key)
        .unwrap_or_else(|| panic!("no {key} in {:?}", c.values))
        .1
}

fn max_error(run: &Run, rows: std::ops::Range<usize>) -> f64 {
    let r = run.reference.as_ref().unwrap();
    // Position error only (the heading error has other units).
    rows.map(|k| pose_error(r[k], run.trajectory.pose[k]).truncate().length())
        .fold(0.0, f64::max)
}

fn lecture_tracking(dt: f64, pose: &str, gain: &str) -> String {
    format!(
        "[robot]\nkind = \"body\"\n[sim]\ndt = {dt}\nintegrator = \"rk4\"\ninitial_pose = {pose}\n[[segment]]\nduration = 60.0\n{gain}reference = {{ x = \"2 - 2*cos(0.1*t)\", y = \"2*sin(0.1*t)\", psi = \"0.1*t\" }}\n"
    )
}

#[test]
fn open_loop_tracking_from_the_exact_start_reproduces_eta_d() {
    // eta_d(0) = (0, 0, 0). The twist is held over each step, so the error is first order in dt.
    let e1 = max_error(
        &run(&lecture_tracking(
            0.02,
            "{ x = 0.0, y = 0.0, psi_deg = 0.0 }",
            "",
        )),
        0..3001,
    );
    let e2 = max_error(
        &run(&lecture_tracking(
            0.01,
            "{ x = 0.0, y = 0.0, psi_deg = 0.0 }",
            "",
        )),
        0..6001,
    );
    assert!(e1 < 0.01, "{e1}");
    assert!(
        (e1 / e2 - 2.0).abs() < 0.3,
        "halving dt should halve the error: {e1} {e2}"
    );
    // The lecture's own start (0.5, 0.5, 45 deg): open loop keeps the offset (|e| stays ~0.7).
    let r = run(&lecture_tracking(
        0.1,
        "{ x = 0.5, y = 0.5, psi_deg = 45.0 }",
        "",
    ));
    let e_end = max_error(&r, 600..601);
    assert!((e_end - 0.5f64.hypot(0.5)).abs() < 0.05, "{e_end}");
}

#[test]
fn with_feedback_the_error_decays() {
    // Holonomic (body twist), K = 1: e(t) = e0 exp(-t) per axis (to integration error).
    let r = run(&lecture_tracking(
        0.01,
        "{ x = 0.5, y = 0.5, psi_deg = 45.0 }",
        "gain = [1.0, 1.0, 1.0]\n",
    ));
    let e0 = max_error(&r, 0..1);
    let e5 = max_error(&r, 500..501);
    assert!((e5 / e0 - (-5f64).exp()).abs() < 0.01, "{e0} -> {e5}");
    // What remains is the step's hold: the reference moves 0.2 m/s x 0.01 s while the twist
    // is held, so a lag of a few millimetres at most.
    let late = max_error(&r, 5000..6001);
    eprintln!("feedback late error {late}");
    assert!(late < 3e-3, "{late}");
    // A differential robot with Kanayama's law from an offset start converges too.
    let diff = "[robot]\nkind = \"differential\"\nwheel_radius = 0.1\nhalf_track = 0.2\n[sim]\ndt = 0.01\nintegrator = \"rk4\"\ninitial_pose = { x = -0.3, y = 0.4, psi_deg = 30.0 }\n[[segment]]\nduration = 40.0\ngain = [1.0, 4.0, 2.0]\nreference = { shape = \"circle\", radius = 1.0, period = 20.0 }\n";
    let r = run(diff);
    let start = max_error(&r, 0..1);
    assert!(start > 0.5);
    assert!(
        max_error(&r, 3000..4001) < 0.01,
        "{}",
        max_error(&r, 3000..4001)
    );
    // Its wheels did what its twist said: no sideways motion ever.
    assert!(r.trajectory.twist.iter().all(|z| z.v == 0.0));
}

#[test]
fn profile_phase_times_match_the_hand_calculation() {
    let s = Scenario::from_path_or_builtin("pucp-profile").unwrap();
    let r = s.simulation.run().unwrap();
    // a = d = 0.5, w = 1, theta = 5: T1 = 2, T2 = 3, T3 = 2.
    assert_eq!(value(&r, 0, "accelerate_s"), 2.0);
    assert!((value(&r, 0, "cruise_s") - 3.0).abs() < 1e-12);
    assert_eq!(value(&r, 0, "decelerate_s"), 2.0);
    assert!(!flag(&r, 0, "triangular"));
    assert_eq!(r.segments[0].steps, 700);
    let end = r.trajectory.pose.last().unwrap();
    assert!(
        (end.psi - 5.0).abs() < 1e-9 && end.x == 0.0 && end.y == 0.0,
        "{end:?}"
    );
    // At t = 1 s the speed is a t = 0.5 rad/s, mid-cruise 1 rad/s.
    assert!((r.trajectory.twist[100].r - 0.5).abs() < 0.006);
    assert!((r.trajectory.twist[350].r - 1.0).abs() < 1e-12);
    // The triangular case: 1 m at 1 m/s^2 never reaches 10 m/s; peak sqrt(2 * 1 * 1 * 1 / 2) = 1.
    let tri = run(
        "[robot]\nkind = \"unicycle\"\n[sim]\ndt = 0.01\n[[segment]]\nprofile = { distance = 1.0, accel = 1.0, decel = 1.0, max_speed = 10.0 }\n",
    );
    assert!(flag(&tri, 0, "triangular"));
    assert!(
        (value(&tri, 0, "accelerate_s") - 1.0).abs() < 1e-12 && value(&tri, 0, "cruise_s") == 0.0
    );
    assert!((value(&tri, 0, "peak_speed") - 1.0).abs() < 1e-12);
    assert!(tri.segments[0].control.as_ref().unwrap().notes[0].starts_with("triangular"));
    assert!((tri.trajectory.pose.last().unwrap().x - 1.0).abs() < 1e-12);
}

#[test]
fn pure_pursuit_reaches_the_goal_of_a_known_course() {
    let s = Scenario::from_path_or_builtin("diff-waypoints").unwrap();
    let r = s.simulation.run().unwrap();
    let course = &r.segments[0];
    assert!(
        course.ended_early,
        "stopped at the goal, not the time limit"
    );
    assert!(value(&r, 0, "final_distance_to_goal") <= 0.1);
    assert!(
        value(&r, 0, "max_cross_track") < 0.2,
        "{}",
        value(&r, 0, "max_cross_track")
    );
    assert!(value(&r, 0, "rms_cross_track") < 0.06);
    // Path length of the course: 3 + sqrt(5) + 2.5 + 2.5.
    assert!((value(&r, 0, "path_length") - (3.0 + 5f64.sqrt() + 2.5 + 2.5)).abs() < 1e-12);
    // The go-to-pose segment starts where the course ended and reaches its goal.
    let back = &r.segments[1];
    assert_eq!(back.start_pose, course.end_pose);
    assert!(back.ended_early);
    let end = back.end_pose;
    assert!(end.x.hypot(end.y + 0.5) <= 0.1 + 1e-9, "{end:?}");
    // The assignment's run, in its units: reaches (300, 500).
    let a = Scenario::from_path_or_builtin("pucp-pursuit")
        .unwrap()
        .simulation
        .run()
        .unwrap();
    assert!(a.segments[0].ended_early && value(&a, 0, "final_distance_to_goal") <= 5.0);
    // A time limit too short: stops at the limit and says so.
    let short = run(
        "[robot]\nkind = \"unicycle\"\n[sim]\ndt = 0.1\n[[segment]]\nduration = 2.0\npursuit = { waypoints = [[0.0, 0.0], [10.0, 0.0]], lookahead = 1.0, speed = 1.0, max_angular_speed = 1.0, goal_radius = 0.1 }\n",
    );
    assert!(!short.segments[0].ended_early);
    assert!(short.segments[0].control.as_ref().unwrap().notes[0].contains("time limit"));
    assert!((short.trajectory.pose.last().unwrap().x - 2.0).abs() < 1e-9);
}

#[test]
fn wheel_speed_limit_saturates_and_is_reported() {
    let s = Scenario::from_path_or_builtin("mecanum-figure8").unwrap();
    let r = s.simulation.run().unwrap();
    assert!(value(&r, 0, "saturated_time_s") > 0.0);
    assert!(value(&r, 0, "saturation_peak_ratio") > 1.0);
    let peak = r
        .trajectory
        .wheel_speeds
        .iter()
        .fold(0.0f64, |m, w| m.max(w.abs()));
    assert!(peak <= 20.0 + 1e-9, "{peak}");
    // Feedback still brings the offset start onto the figure eight.
    let late = max_error(&r, 1000..2001);
    eprintln!("figure eight late error {late}");
    assert!(late < 0.02, "{late}");
}

fn wmr(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

#[test]
fn tracking_runs_write_reference_and_error_columns_and_the_error_plot() {
    let t = tempfile::tempdir().unwrap();
    // The CPU renderer draws the plots wherever there is no GPU.
    let o = wmr(
        t.path(),
        &[
            "run",
            "lecture10-tracking",
            "--out",
            "o",
            "-q",
            "--plots-only",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(t.path().join("o/trajectory.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "t,x,y,psi,u,v,r,x_d,y_d,psi_d,e_x,e_y,e_psi"
    );
    let row: Vec<f64> = csv
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    // At t = 0: eta_d = (0, 0, 0), so e = -eta0 = (-0.5, -0.5, -pi/4).
    assert_eq!(&row[7..10], &[0.0, 0.0, 0.0]);
    assert!((row[10] + 0.5).abs() < 1e-15 && (row[12] + std::f64::consts::FRAC_PI_4).abs() < 1e-15);
    assert!(t.path().join("o/plots/error.png").exists());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(t.path().join("o/summary.json")).unwrap())
            .unwrap();
    assert!(
        json["segments"][0]["control"]["max_position_error_m"]
            .as_f64()
            .unwrap()
            > 0.6
    );
}

#[test]
fn bad_navigation_input_is_refused_with_location() {
    let t = tempfile::tempdir().unwrap();
    let head = "[robot]\nkind = \"differential\"\nwheel_radius = 0.1\nhalf_track = 0.2\n[sim]\ndt = 0.1\n[[segment]]\nduration = 10.0\n";
    for (body, line, fragment) in [
        (
            "pursuit = { waypoints = [], lookahead = 1.0, speed = 1.0, max_angular_speed = 1.0 }",
            9,
            "at least two waypoints, got 0",
        ),
        (
            "pursuit = { waypoints = [[1.0, 2.0]], lookahead = 1.0, speed = 1.0, max_angular_speed = 1.0 }",
            9,
            "at least two waypoints, got 1",
        ),
        (
            "pursuit = { waypoints = [[0.0, 0.0], [1.0, 0.0]], lookahead = 0.0, speed = 1.0, max_angular_speed = 1.0 }",
            9,
            "lookahead",
        ),
        (
            "reference = { x = \"2 - (cos(0.1*t)\", y = \"0\" }",
            9,
            "does not parse",
        ),
        (
            "reference = { x = \"2 - 2*coz(0.1*t)\", y = \"0\" }",
            9,
            "unknown function `coz`",
        ),
        (
            "reference = { x = \"ln(t - 5)\", y = \"0\" }",
            9,
            "gives NaN at t = 0 s",
        ),
        (
            "profile = { distance = 1.0, accel = 0.0, decel = 1.0, max_speed = 1.0 }",
            9,
            "must be positive",
        ),
        (
            "profile = { distance = 0.0, accel = 1.0, decel = 1.0, max_speed = 1.0 }",
            9,
            "unreachable profile",
        ),
        (
            "profile = { distance = 100.0, accel = 1.0, decel = 1.0, max_speed = 1.0 }",
            8,
            "longer than the segment's 10 s",
        ),
        (
            "reference = { shape = \"circel\", radius = 1.0, period = 10.0 }",
            9,
            "did you mean `circle`",
        ),
        (
            "wheel_speeds = [1.0, 1.0]\ngain = [1.0, 1.0, 1.0]",
            10,
            "does not apply to a `wheel_speeds` segment",
        ),
    ] {
        std::fs::write(t.path().join("bad.toml"), format!("{head}{body}\n")).unwrap();
        let o = wmr(t.path(), &["run", "bad.toml", "--no-render"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{body}: {err}");
        assert!(err.contains(fragment), "`{fragment}` not in: {err}");
        assert!(
            err.starts_with(&format!("error: bad.toml:{line}:")),
            "{body}: {err}"
        );
        assert!(!t.path().join("out").exists());
    }
}

#[test]
fn frames_show_waypoints_and_the_lookahead_point() {
    waypoints_and_lookahead_point_drawn_by(&common::TestRenderer::cpu());
}

fn waypoints_and_lookahead_point_drawn_by(renderer: &common::TestRenderer) {
    let s = Scenario::from_path_or_builtin("diff-waypoints").unwrap();
    let r = s.simulation.run().unwrap();
    let cfg = wmr_app::scenario::RenderSettings {
        stride: 100,
        ..s.render.clone()
    };
    let plan = wmr_app::view::FramePlan::new(&s.simulation, &r, &cfg);
    let frames = renderer.frames(&plan, &r.trajectory);
    let img = &frames[2];
    let ([lx, ly], radius) = plan.markers.as_ref().unwrap()[2];
    let c = plan.axes.to_px(lx, ly);
    assert_eq!(
        img.get_pixel(c[0] as u32, c[1] as u32).0,
        [0, 204, 0, 255],
        "the lookahead point, green"
    );
    // The lookahead circle in red, `radius` from the robot (pure pursuit's circle is centred
    // on the robot; the point is where it meets the path).
    let [x, y, _] = plan.frame_poses[2];
    let robot = plan.map.apply([x, y]);
    let edge = [
        robot[0] + (radius * plan.axes.px_per_unit().0) as f32,
        robot[1],
    ];
    let near: Vec<[u8; 4]> = (-2i32..=2)
        .map(|d| img.get_pixel((edge[0] as i32 + d) as u32, edge[1] as u32).0)
        .collect();
    let red = near.iter().any(|p| p[0] > 200 && p[1] < 160 && p[2] < 160);
    assert!(red, "no lookahead circle: {near:?}");
    // A waypoint: a black square outline around (3, 0).
    let w = plan.axes.to_px(3.0, 0.0);
    let dark = (-6i32..=6).any(|d| img.get_pixel((w[0] as i32 + d) as u32, w[1] as u32).0[0] < 60);
    assert!(dark, "no waypoint marker");
}

#[test]
fn pure_pursuit_drives_omni_and_mecanum_robots_too() {
    for robot in [
        "kind = \"omni3\"\nwheel_radius = 0.03\ncenter_distance = 0.15",
        "kind = \"mecanum\"\nwheel_radius = 0.05\nhalf_wheelbase = 0.2\nhalf_track = 0.15",
    ] {
        let r = run(&format!(
            "[robot]\n{robot}\n[sim]\ndt = 0.05\n[[segment]]\nduration = 30.0\npursuit = {{ waypoints = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]], lookahead = 0.4, speed = 0.4, max_angular_speed = 2.0, goal_radius = 0.05 }}\n"
        ));
        assert!(r.segments[0].ended_early, "{robot}");
        assert!(
            value(&r, 0, "max_cross_track") < 0.2,
            "{robot}: {}",
            value(&r, 0, "max_cross_track")
        );
        // The wheels turn: the twist went through A.
        assert!(r.trajectory.wheel_speeds.iter().any(|w| w.abs() > 1.0));
    }
}

/// The tests of this module that need an adapter (the `gpu` target runs them).
pub(crate) const GPU: &[GpuTest] = &[GpuTest::new(
    "frames_show_waypoints_and_the_lookahead_point",
    |ctx| waypoints_and_lookahead_point_drawn_by(&common::TestRenderer::gpu(ctx)),
)];
