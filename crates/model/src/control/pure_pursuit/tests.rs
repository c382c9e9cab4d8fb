//! Unit tests of the pure pursuit follower: hand calculations, constructor checks and
//! closed-loop runs on an L course and a self-crossing course.

use super::*;
use std::f64::consts::PI;

const EPS: f64 = 1e-12;

fn straight(lookahead: f64, max_omega: f64) -> PurePursuit {
    PurePursuit::new(
        vec![DVec2::new(0.0, 0.0), DVec2::new(10.0, 0.0)],
        lookahead,
        1.0,
        max_omega,
        0.1,
    )
    .unwrap()
}

/// Arc length of the current projection, measured from the first waypoint.
fn progress_arc_length(pp: &PurePursuit) -> f64 {
    let seg = pp.progress.segment;
    let before: f64 = pp.waypoints[..=seg]
        .windows(2)
        .map(|w| w[0].distance(w[1]))
        .sum();
    before + pp.waypoints[seg].distance(pp.progress.point)
}

/// Unicycle simulation: returns (reached goal, time, max cross-track,
/// per-step (segment, arc length) progress).
fn simulate(
    pp: &mut PurePursuit,
    start: (f64, f64, f64),
    dt: f64,
    t_max: f64,
) -> (bool, f64, f64, Vec<(usize, f64)>) {
    let (mut x, mut y, mut th) = start;
    let mut t = 0.0;
    let mut max_ct: f64 = 0.0;
    let mut progress = Vec::new();
    while t < t_max {
        let cmd = pp.step(x, y, th, None);
        assert!(cmd.v.is_finite() && cmd.omega.is_finite());
        assert!(cmd.omega.abs() <= pp.max_angular_speed + EPS);
        // The reported cross-track is the global one.
        assert!((cmd.cross_track - pp.distance_to_path(DVec2::new(x, y))).abs() < EPS);
        max_ct = max_ct.max(cmd.cross_track);
        progress.push((pp.progress.segment, progress_arc_length(pp)));
        if cmd.at_goal {
            return (true, t, max_ct, progress);
        }
        x += cmd.v * th.cos() * dt;
        y += cmd.v * th.sin() * dt;
        th += cmd.omega * dt;
        t += dt;
    }
    (false, t, max_ct, progress)
}

#[test]
fn on_straight_path_goes_straight_with_lookahead_exactly_ahead() {
    let mut pp = straight(1.5, 2.0);
    let cmd = pp.step(3.0, 0.0, 0.0, None);
    assert_eq!(cmd.omega, 0.0);
    assert_eq!(cmd.v, 1.0);
    assert!((cmd.lookahead_point - DVec2::new(4.5, 0.0)).length() < EPS);
    assert!(cmd.cross_track.abs() < EPS);
    assert!((cmd.distance_to_goal - 7.0).abs() < EPS);
    assert!(!cmd.at_goal);
}

#[test]
fn offset_left_of_path_steers_right_by_hand_calculation() {
    // Robot at (2, 1) heading +x, L = 2: the circle of radius 2 meets the
    // x axis sqrt(2^2 - 1^2) = sqrt(3) ahead, so alpha = atan2(-1, sqrt 3)
    // = -30 degrees and omega = 2 * 1 * sin(-30 deg) / 2 = -0.5 rad/s.
    let mut pp = straight(2.0, 10.0);
    let cmd = pp.step(2.0, 1.0, 0.0, None);
    assert!((cmd.lookahead_point - DVec2::new(2.0 + 3f64.sqrt(), 0.0)).length() < EPS);
    let alpha = -30f64.to_radians();
    assert!((cmd.omega - 2.0 * 1.0 * alpha.sin() / 2.0).abs() < EPS);
    assert!((cmd.omega - -0.5).abs() < EPS);
    assert!((cmd.cross_track - 1.0).abs() < EPS);

    // Mirror image: one to the right steers left by the same amount.
    let mut pp = straight(2.0, 10.0);
    let cmd = pp.step(2.0, -1.0, 0.0, None);
    assert!((cmd.omega - 0.5).abs() < EPS);
}

#[test]
fn speed_override_scales_omega() {
    let mut pp = straight(2.0, 10.0);
    let cmd = pp.step(2.0, 1.0, 0.0, Some(0.4));
    assert_eq!(cmd.v, 0.4);
    // 2 * 0.4 * sin(-30 deg) / 2 = -0.2
    assert!((cmd.omega - -0.2).abs() < EPS);
}

#[test]
fn omega_is_clipped_to_max_angular_speed() {
    // Unclipped this would be -0.5 (see the hand calculation above).
    let mut pp = straight(2.0, 0.3);
    let cmd = pp.step(2.0, 1.0, 0.0, None);
    assert_eq!(cmd.omega, -0.3);
    let mut pp = straight(2.0, 0.3);
    let cmd = pp.step(2.0, -1.0, 0.0, None);
    assert_eq!(cmd.omega, 0.3);
    // Strong turn: robot heading +y on the path, alpha = -90 degrees,
    // omega = 2 * 1 * (-1) / 0.5 = -4, clipped to -0.3.
    let mut pp = straight(0.5, 0.3);
    let cmd = pp.step(2.0, 0.0, PI / 2.0, None);
    assert_eq!(cmd.omega, -0.3);
}

#[test]
fn lookahead_point_behind_still_uses_formula() {
    // Robot at (2, 1) heading -x: the lookahead point (2 + sqrt 3, 0) lies
    // at bearing -30 deg, so alpha = -30 - 180 = -210 deg, wrapped to +150
    // deg; omega = 2 * 1 * sin(150 deg) / 2 = +0.5 (turns it around).
    let mut pp = straight(2.0, 10.0);
    let cmd = pp.step(2.0, 1.0, PI, None);
    assert!((cmd.lookahead_point - DVec2::new(2.0 + 3f64.sqrt(), 0.0)).length() < EPS);
    assert!((cmd.omega - 0.5).abs() < EPS);
    assert_eq!(cmd.v, 1.0);
}

#[test]
fn near_the_end_the_lookahead_point_is_the_last_waypoint() {
    let mut pp = straight(2.0, 10.0);
    let cmd = pp.step(9.0, 0.0, 0.0, None);
    assert_eq!(cmd.lookahead_point, DVec2::new(10.0, 0.0));
    assert_eq!(cmd.omega, 0.0);
    assert!(!cmd.at_goal);
    // Off to the side near the end: aim straight at the goal.
    // From (9, 1) the goal is at bearing -45 deg: omega = 2 sin(-45 deg) / 2.
    let mut pp = straight(2.0, 10.0);
    let cmd = pp.step(9.0, 1.0, 0.0, None);
    assert_eq!(cmd.lookahead_point, DVec2::new(10.0, 0.0));
    assert!((cmd.omega - (-PI / 4.0).sin()).abs() < EPS);
}

#[test]
fn at_goal_gives_zero_commands() {
    let mut pp = straight(1.0, 2.0);
    let cmd = pp.step(9.95, 0.05, 1.0, Some(3.0));
    assert!(cmd.at_goal);
    assert_eq!(cmd.v, 0.0);
    assert_eq!(cmd.omega, 0.0);
    assert!((cmd.distance_to_goal - 0.05 * 2f64.sqrt()).abs() < EPS);
    // Just outside the goal radius (0.1) it still drives.
    let mut pp = straight(1.0, 2.0);
    let cmd = pp.step(9.85, 0.0, 0.0, None);
    assert!(!cmd.at_goal);
    assert_eq!(cmd.v, 1.0);
    // A goal radius of 0 is allowed: only the exact point counts.
    let mut pp =
        PurePursuit::new(vec![DVec2::ZERO, DVec2::new(1.0, 0.0)], 0.5, 1.0, 1.0, 0.0).unwrap();
    assert!(pp.step(1.0, 0.0, 0.0, None).at_goal);
}

#[test]
fn constructor_rejects_each_bad_input() {
    let ok = vec![DVec2::ZERO, DVec2::new(1.0, 0.0)];
    let new = |w: Vec<DVec2>, l, v, w_max, r| PurePursuit::new(w, l, v, w_max, r);
    assert_eq!(
        new(vec![], 1.0, 1.0, 1.0, 0.1),
        Err(PursuitError::TooFewWaypoints(0))
    );
    let err = new(vec![DVec2::ZERO], 1.0, 1.0, 1.0, 0.1).unwrap_err();
    assert_eq!(err, PursuitError::TooFewWaypoints(1));
    assert_eq!(
        err.to_string(),
        "pure pursuit needs at least two waypoints, got 1"
    );
    let bad = vec![DVec2::ZERO, DVec2::ONE, DVec2::new(f64::NAN, 0.0)];
    let err = new(bad, 1.0, 1.0, 1.0, 0.1).unwrap_err();
    assert_eq!(err, PursuitError::NonFiniteWaypoint { index: 2 });
    assert!(err.to_string().contains("waypoint 2"));
    let bad = vec![DVec2::new(0.0, f64::INFINITY), DVec2::ONE];
    assert_eq!(
        new(bad, 1.0, 1.0, 1.0, 0.1),
        Err(PursuitError::NonFiniteWaypoint { index: 0 })
    );
    for l in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = new(ok.clone(), l, 1.0, 1.0, 0.1).unwrap_err();
        assert!(matches!(err, PursuitError::InvalidLookahead(_)), "{err}");
    }
    for v in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = new(ok.clone(), 1.0, v, 1.0, 0.1).unwrap_err();
        assert!(matches!(err, PursuitError::InvalidDesiredSpeed(_)), "{err}");
    }
    for w in [0.0, -1.0, f64::NAN, f64::NEG_INFINITY] {
        let err = new(ok.clone(), 1.0, 1.0, w, 0.1).unwrap_err();
        assert!(
            matches!(err, PursuitError::InvalidMaxAngularSpeed(_)),
            "{err}"
        );
    }
    for r in [-0.1, f64::NAN, f64::INFINITY] {
        let err = new(ok.clone(), 1.0, 1.0, 1.0, r).unwrap_err();
        assert!(matches!(err, PursuitError::InvalidGoalRadius(_)), "{err}");
    }
    let same = vec![DVec2::ONE; 3];
    let err = new(same, 1.0, 1.0, 1.0, 0.1).unwrap_err();
    assert_eq!(err, PursuitError::ZeroLengthPath);
    assert!(err.to_string().contains("zero length"));
    // Duplicates inside an otherwise real path are fine.
    assert!(
        new(
            vec![DVec2::ZERO, DVec2::ZERO, DVec2::ONE],
            1.0,
            1.0,
            1.0,
            0.0
        )
        .is_ok()
    );
}

#[test]
fn path_length_and_distance_to_path_by_hand() {
    let pp = PurePursuit::new(
        vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(3.0, 4.0),
            DVec2::new(3.0, 4.0),
            DVec2::new(3.0, 0.0),
        ],
        1.0,
        1.0,
        1.0,
        0.1,
    )
    .unwrap();
    assert!((pp.path_length() - 9.0).abs() < EPS);
    // (4, 2): 1 from the vertical segment x = 3.
    assert!((pp.distance_to_path(DVec2::new(4.0, 2.0)) - 1.0).abs() < EPS);
    // (-3, -4): 5 from the first waypoint (beyond the segment's start).
    assert!((pp.distance_to_path(DVec2::new(-3.0, -4.0)) - 5.0).abs() < EPS);
    // (0, 5): the line 4x - 3y = 0 is |0 - 15| / 5 = 3 away, foot inside the segment.
    assert!((pp.distance_to_path(DVec2::new(0.0, 5.0)) - 3.0).abs() < EPS);
}

#[test]
fn duplicate_waypoints_do_not_break_the_walk() {
    let mut pp = PurePursuit::new(
        vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(5.0, 0.0),
        ],
        1.5,
        1.0,
        1.0,
        0.1,
    )
    .unwrap();
    let cmd = pp.step(0.5, 0.0, 0.0, None);
    assert!((cmd.lookahead_point - DVec2::new(2.0, 0.0)).length() < EPS);
    assert_eq!(cmd.omega, 0.0);
}

#[test]
fn closed_loop_l_course_reaches_goal_with_small_cross_track() {
    let mut pp = PurePursuit::new(
        vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(10.0, 0.0),
            DVec2::new(10.0, 10.0),
        ],
        1.0,
        1.0,
        2.0,
        0.2,
    )
    .unwrap();
    let (reached, t, max_ct, progress) = simulate(&mut pp, (0.0, 0.0, 0.0), 0.01, 40.0);
    assert!(reached, "did not reach the goal within 40 s");
    assert!(t < 40.0);
    // Measured: max cross-track 0.2668 (where the robot cuts the corner at
    // (10, 0)), goal reached at t = 19.44 s. Required: < 0.6 and < 40 s;
    // asserted a little above the measurement.
    assert!(max_ct < 0.6, "max cross-track {max_ct}");
    assert!(max_ct < 0.3, "max cross-track {max_ct}");
    // Path length 20 at speed 1, less the goal radius 0.2 and the corner cut.
    assert!(t > 19.0, "finished implausibly early at {t} s");
    assert!(progress.windows(2).all(|w| w[1].1 >= w[0].1));
    eprintln!("L course: reached at t = {t:.2} s, max cross-track = {max_ct:.4}");
}

/// A course whose fourth segment crosses the first at (5, 0).
fn crossing_course() -> PurePursuit {
    PurePursuit::new(
        vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(10.0, 0.0),
            DVec2::new(10.0, 4.0),
            DVec2::new(5.0, 4.0),
            DVec2::new(5.0, -4.0),
            DVec2::new(12.0, -4.0),
        ],
        1.0,
        1.0,
        2.0,
        0.2,
    )
    .unwrap()
}

#[test]
fn projection_neither_jumps_ahead_nor_back_at_a_crossing() {
    let mut pp = crossing_course();
    // First pass, just before the crossing: segment 3 (distance 0.1) is
    // closer than segment 0 (0.5), but it is a loop ahead; stay on 0.
    let cmd = pp.step(4.9, 0.5, 0.0, None);
    assert_eq!(pp.progress.segment, 0);
    assert!((cmd.lookahead_point.y).abs() < EPS);
    assert!(cmd.lookahead_point.x > 4.9);
    // The global cross-track still sees the nearer segment.
    assert!((cmd.cross_track - 0.1).abs() < EPS);

    // Drive round the loop.
    for &(x, y) in &[(7.0, 0.0), (9.5, 0.0), (10.0, 1.0), (10.0, 3.5), (8.0, 4.0)] {
        pp.step(x, y, 0.0, None);
    }
    for &(x, y) in &[(6.0, 4.0), (5.0, 3.0), (5.0, 1.5), (5.0, 0.5)] {
        pp.step(x, y, -PI / 2.0, None);
    }
    assert_eq!(pp.progress.segment, 3);

    // Second pass, at the crossing itself (a tie between segments 0 and 3):
    // keep going down segment 3.
    let cmd = pp.step(5.0, 0.0, -PI / 2.0, None);
    assert_eq!(pp.progress.segment, 3);
    assert!((cmd.lookahead_point - DVec2::new(5.0, -1.0)).length() < EPS);
    assert!(cmd.omega.abs() < EPS);

    // Just past the crossing, nearer to segment 0 (0.1) than to segment 3
    // (0.5): must not fall back onto the first pass.
    let cmd = pp.step(5.5, -0.1, -PI / 2.0, None);
    assert_eq!(pp.progress.segment, 3);
    assert!((cmd.lookahead_point.x - 5.0).abs() < EPS);
    assert!(cmd.lookahead_point.y < -0.1);
}

#[test]
fn closed_loop_crossing_course_progress_is_monotone() {
    let mut pp = crossing_course();
    let length = pp.path_length();
    let (reached, t, max_ct, progress) = simulate(&mut pp, (0.0, 0.0, 0.0), 0.01, 60.0);
    assert!(reached, "did not reach the goal");
    // A shortcut at the crossing would skip the 14-unit loop.
    assert!(t > length - 2.0, "finished at {t} s: the loop was skipped");
    for w in progress.windows(2) {
        let ((seg0, s0), (seg1, s1)) = (w[0], w[1]);
        assert!(seg1 >= seg0 && seg1 <= seg0 + 1, "segment {seg0} -> {seg1}");
        assert!(s1 >= s0, "arc length went back {s0} -> {s1}");
        // At speed 1 and dt 0.01 the projection moves about 0.01 a step;
        // where the robot cuts a 90-degree corner the closest point flips
        // across the corner (measured up to about 0.55). Skipping the loop at
        // the crossing would jump 14.
        assert!(s1 - s0 < pp.lookahead, "arc length jumped {s0} -> {s1}");
    }
    assert_eq!(progress.last().unwrap().0, 4);
    // Measured: max cross-track 0.2707 (at a corner), goal reached at
    // t = 32.34 s of a 34-unit course.
    assert!(max_ct < 0.3, "max cross-track {max_ct}");
    eprintln!("crossing course: reached at t = {t:.2} s, max cross-track = {max_ct:.4}");
}
