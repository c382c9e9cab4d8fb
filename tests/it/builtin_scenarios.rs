//! Every built-in scenario parses, runs, and does what its comment says.

use wmr_app::kinematics::Pose;
use wmr_app::scenario::{Scenario, builtin};

fn run(name: &str) -> wmr_app::kinematics::Run {
    let s = Scenario::from_path_or_builtin(name).unwrap();
    assert_eq!(
        s.simulation.name, name,
        "a built-in's name key matches its file name"
    );
    s.simulation.run().unwrap()
}

fn end(name: &str) -> Pose {
    *run(name).trajectory.pose.last().unwrap()
}

#[test]
fn all_builtins_run() {
    assert!(builtin::find(builtin::DEFAULT).is_some());
    for b in builtin::ALL {
        let r = run(b.name);
        assert!(r.trajectory.len() > 1);
        assert!(r.trajectory.pose.iter().all(|p| p.is_finite()));
    }
}

#[test]
fn paper_two_trajectories_from_motor_rpm() {
    let r = run("firda-two-trajectories");
    let (a, l, g) = (0.05, 0.269, 15.0);
    let rad = |rpm: f64| rpm * std::f64::consts::PI / 30.0 / g;
    // Straight: v = a * w for 5 s.
    let s1 = &r.segments[0];
    let v1 = a * rad(500.0);
    assert!((s1.end_pose.x - v1 * 5.0).abs() < 1e-12 && s1.end_pose.y.abs() < 1e-12);
    assert!(s1.command.twist.turn_radius().is_none());
    // Turning: R = (l/2) (wl + wr) / (wr - wl) = 0.1345 * 700 / 300 = 0.31383 m, to the left.
    let s2 = &r.segments[1];
    let rc = s2.command.twist.turn_radius().unwrap();
    assert!((rc - 0.1345 * 700.0 / 300.0).abs() < 1e-12, "{rc}");
    assert_eq!(s2.start_pose, s1.end_pose);
    // Exact integration: the end lies on that circle, centred left of the start pose.
    let (cx, cy) = (s2.start_pose.x, s2.start_pose.y + rc);
    let e = s2.end_pose;
    assert!(((e.x - cx).hypot(e.y - cy) - rc).abs() < 1e-12);
    let omega = a / (l * 1.0) * (rad(500.0) - rad(200.0));
    assert!((e.psi - 5.0 * omega).abs() < 1e-12);
}

#[test]
fn mecanum_square_returns_to_start_without_turning_then_spins() {
    let r = run("mecanum-square");
    let corner = r.segments[3].end_pose;
    assert!(
        corner.x.abs() < 1e-12 && corner.y.abs() < 1e-12 && corner.psi == 0.0,
        "{corner:?}"
    );
    assert!((r.segments[0].end_pose.x - 1.2).abs() < 1e-12);
    assert!((r.segments[1].end_pose.y - 1.2).abs() < 1e-12);
    // The strafe really is sideways in the body: wheel speeds alternate (-, +, +, -) / a.
    let w = &r.segments[1].command.wheel_speeds;
    assert!(
        (w[0] + 6.0).abs() < 1e-12
            && (w[1] - 6.0).abs() < 1e-12
            && (w[2] - 6.0).abs() < 1e-12
            && (w[3] + 6.0).abs() < 1e-12,
        "{w:?}"
    );
    let spin = r.segments[4].command.twist;
    assert!((spin.r - 0.5).abs() < 1e-12 && spin.u.abs() < 1e-12 && spin.v.abs() < 1e-12);
    assert!((end("mecanum-square").psi - 2.0).abs() < 1e-12);
}

#[test]
fn omni3_drives_forward_from_wheel_speeds() {
    let r = run("omni3-drift");
    let t = r.segments[0].command.twist;
    assert!(
        (t.u - 0.03 * 10.0 / 3f64.sqrt()).abs() < 1e-12 && t.v.abs() < 1e-12 && t.r.abs() < 1e-12,
        "{t:?}"
    );
    // Heading 90 deg: forward is +y.
    let p = r.segments[0].end_pose;
    assert!(p.x.abs() < 1e-12 && (p.y - 5.0 * t.u).abs() < 1e-9);
}

#[test]
fn lecture_one_wheel_circles_its_stopped_wheel() {
    // a = 0.2, d = 0.2, left at 0.5 rad/s: u = 0.05 m/s, r = -0.25 rad/s, R = -0.2 m = -d:
    // the centre of rotation is the stopped right wheel.
    let r = run("lecture10-one-wheel");
    let t = r.segments[0].command.twist;
    assert!((t.turn_radius().unwrap() + 0.2).abs() < 1e-12);
    let (ix, iy) = t.icr_body().unwrap();
    assert!(ix.abs() < 1e-15 && (iy + 0.2).abs() < 1e-12);
}

#[test]
fn body_twist_example_is_the_lectures_first() {
    let r = run("lecture10-body-twist");
    let t = r.segments[0].command.twist;
    assert_eq!((t.u, t.v, t.r), (0.3, 0.0, 0.2));
    assert!(r.trajectory.wheel_count == 0 && r.trajectory.wheel_speeds.is_empty());
}
