//! Pure pursuit path follower for a unicycle / differential-drive robot, with the
//! semantics of MATLAB's `controllerPurePursuit`.
//!
//! Given a polyline of waypoints and the robot's pose `(x, y, theta)` (theta in
//! radians, counter-clockwise from +x), each [`PurePursuit::step`] returns a
//! linear speed `v` and an angular speed `omega` that steer the robot towards a
//! lookahead point on the path:
//!
//! 1. The robot is projected onto the path (closest point), searching forward
//!    from the previous projection only: never behind it, and only over the
//!    segments that start within one lookahead distance of it. The progress
//!    along the path is therefore monotone, and a path that crosses itself is
//!    followed loop by loop instead of being short-cut at the crossing.
//! 2. The lookahead point is found by walking forward along the path from that
//!    projection until a point's straight-line distance from the robot reaches
//!    the lookahead distance `L`; if the end of the path comes first it is the
//!    last waypoint.
//! 3. `alpha` = bearing of (lookahead point - robot) minus `theta`, wrapped to
//!    (-pi, pi]; `omega = 2 v sin(alpha) / L`, clipped to
//!    `+-max_angular_speed`. A lookahead point behind the robot
//!    (`|alpha| > pi/2`) still uses the formula, which turns the robot around.
//! 4. Within `goal_radius` of the last waypoint the command is `v = omega = 0`.
//!
//! This module is pure math: no I/O, no drawing, no global state, no
//! allocation per step.

use glam::DVec2;
use std::f64::consts::{PI, TAU};

/// Why a [`PurePursuit`] could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PursuitError {
    /// Fewer than two waypoints were given.
    #[error("pure pursuit needs at least two waypoints, got {0}")]
    TooFewWaypoints(usize),
    /// A waypoint has a NaN or infinite coordinate.
    #[error("pure pursuit waypoint {index} is not finite (NaN or infinite coordinate)")]
    NonFiniteWaypoint {
        /// Index of the offending waypoint in the input vector.
        index: usize,
    },
    /// The lookahead distance is not a positive finite number.
    #[error("pure pursuit lookahead distance must be positive and finite, got {0}")]
    InvalidLookahead(f64),
    /// The desired linear speed is not a positive finite number.
    #[error("pure pursuit desired speed must be positive and finite, got {0}")]
    InvalidDesiredSpeed(f64),
    /// The maximum angular speed is not a positive finite number.
    #[error("pure pursuit max angular speed must be positive and finite, got {0}")]
    InvalidMaxAngularSpeed(f64),
    /// The goal radius is negative or not finite.
    #[error("pure pursuit goal radius must be non-negative and finite, got {0}")]
    InvalidGoalRadius(f64),
    /// Every waypoint is the same point, so there is no path to follow.
    #[error("pure pursuit waypoints are all identical: the path has zero length")]
    ZeroLengthPath,
}

/// Where the robot was last projected onto the path.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Progress {
    /// Index `i` of the segment `waypoints[i] -> waypoints[i + 1]`.
    segment: usize,
    /// The projected point, on that segment.
    point: DVec2,
}

/// A pure pursuit path follower (see the module docs for the algorithm).
///
/// The parameters are public so they can be inspected and tuned between steps;
/// keep them valid (the values [`PurePursuit::new`] accepts). After replacing
/// `waypoints`, call [`PurePursuit::reset`].
#[derive(Clone, Debug, PartialEq)]
pub struct PurePursuit {
    /// The path, as a polyline through these points.
    pub waypoints: Vec<DVec2>,
    /// Lookahead distance `L` (path units).
    pub lookahead: f64,
    /// Linear speed command (units/s) used when `step` gets no override.
    pub desired_speed: f64,
    /// `|omega|` is clipped to this (rad/s).
    pub max_angular_speed: f64,
    /// The run ends when the robot is within this distance of the last waypoint.
    pub goal_radius: f64,
    progress: Progress,
}

/// The output of one [`PurePursuit::step`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PursuitCommand {
    /// Linear speed command (units/s).
    pub v: f64,
    /// Angular speed command (rad/s, counter-clockwise positive).
    pub omega: f64,
    /// The point on the path the robot is steering towards.
    pub lookahead_point: DVec2,
    /// Distance from the robot to the closest point of the whole path polyline (>= 0).
    pub cross_track: f64,
    /// Distance from the robot to the last waypoint.
    pub distance_to_goal: f64,
    /// `distance_to_goal <= goal_radius`; then `v = omega = 0`.
    pub at_goal: bool,
}

impl PurePursuit {
    /// Builds a follower for `waypoints`, checking every parameter.
    ///
    /// Consecutive duplicate waypoints are allowed (they form zero-length
    /// segments that are skipped), but not a path whose points are all equal.
    pub fn new(
        waypoints: Vec<DVec2>,
        lookahead: f64,
        desired_speed: f64,
        max_angular_speed: f64,
        goal_radius: f64,
    ) -> Result<Self, PursuitError> {
        if waypoints.len() < 2 {
            return Err(PursuitError::TooFewWaypoints(waypoints.len()));
        }
        if let Some(index) = waypoints.iter().position(|p| !p.is_finite()) {
            return Err(PursuitError::NonFiniteWaypoint { index });
        }
        if !(lookahead.is_finite() && lookahead > 0.0) {
            return Err(PursuitError::InvalidLookahead(lookahead));
        }
        if !(desired_speed.is_finite() && desired_speed > 0.0) {
            return Err(PursuitError::InvalidDesiredSpeed(desired_speed));
        }
        if !(max_angular_speed.is_finite() && max_angular_speed > 0.0) {
            return Err(PursuitError::InvalidMaxAngularSpeed(max_angular_speed));
        }
        if !(goal_radius.is_finite() && goal_radius >= 0.0) {
            return Err(PursuitError::InvalidGoalRadius(goal_radius));
        }
        if waypoints.iter().all(|&p| p == waypoints[0]) {
            return Err(PursuitError::ZeroLengthPath);
        }
        let start = waypoints[0];
        Ok(Self {
            waypoints,
            lookahead,
            desired_speed,
            max_angular_speed,
            goal_radius,
            progress: Progress {
                segment: 0,
                point: start,
            },
        })
    }

    /// Forgets the progress along the path: the next step starts searching
    /// from the first waypoint again.
    pub fn reset(&mut self) {
        self.progress = Progress {
            segment: 0,
            point: self.waypoints.first().copied().unwrap_or(DVec2::ZERO),
        };
    }

    /// One control step from the robot's pose, with a speed that may be
    /// overridden (e.g. by a motion profile): `speed = None` uses
    /// `desired_speed`.
    ///
    /// The speed is used as given (a negative one drives backwards with the
    /// same steering law); `omega` is always clipped to
    /// `+-max_angular_speed`.
    pub fn step(&mut self, x: f64, y: f64, theta: f64, speed: Option<f64>) -> PursuitCommand {
        let robot = DVec2::new(x, y);
        let Some(&goal) = self.waypoints.last() else {
            // Only reachable if the public `waypoints` field was emptied.
            return PursuitCommand {
                v: 0.0,
                omega: 0.0,
                lookahead_point: robot,
                cross_track: 0.0,
                distance_to_goal: 0.0,
                at_goal: true,
            };
        };
        self.update_projection(robot);
        let lookahead_point = self.lookahead_point(robot);
        let cross_track = self.distance_to_path(robot);
        let distance_to_goal = robot.distance(goal);

        if distance_to_goal <= self.goal_radius {
            return PursuitCommand {
                v: 0.0,
                omega: 0.0,
                lookahead_point,
                cross_track,
                distance_to_goal,
                at_goal: true,
            };
        }

        let v = speed.unwrap_or(self.desired_speed);
        let to_target = lookahead_point - robot;
        let alpha = wrap_angle(to_target.y.atan2(to_target.x) - theta);
        let omega = (2.0 * v * alpha.sin() / self.lookahead)
            .clamp(-self.max_angular_speed, self.max_angular_speed);
        PursuitCommand {
            v,
            omega,
            lookahead_point,
            cross_track,
            distance_to_goal,
            at_goal: false,
        }
    }

    /// Total length of the path polyline.
    pub fn path_length(&self) -> f64 {
        self.waypoints.windows(2).map(|w| w[0].distance(w[1])).sum()
    }

    /// Cross-track error of an arbitrary point against the whole path (no
    /// progress state), for tests and reports.
    pub fn distance_to_path(&self, p: DVec2) -> f64 {
        match self.waypoints.as_slice() {
            [] => f64::INFINITY,
            [only] => p.distance(*only),
            wps => wps
                .windows(2)
                .map(|w| p.distance(closest_on_segment(w[0], w[1], p)))
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// Moves the projection forward to the point of the path closest to
    /// `robot`, among: the rest of the current segment (from the previous
    /// projection on), and the following segments that start within one
    /// lookahead distance (along the path) of the previous projection. Ties
    /// keep the earlier point, so progress never moves backwards.
    fn update_projection(&mut self, robot: DVec2) {
        let wps = &self.waypoints;
        if wps.len() < 2 {
            self.progress = Progress {
                segment: 0,
                point: wps[0],
            };
            return;
        }
        let last_segment = wps.len() - 2;
        let seg = self.progress.segment.min(last_segment);
        let from = if self.progress.segment > last_segment {
            wps[seg]
        } else {
            self.progress.point
        };

        let mut best_point = closest_on_segment(from, wps[seg + 1], robot);
        let mut best_segment = seg;
        let mut best_dist = robot.distance(best_point);
        // Path distance from the previous projection to the start of segment i.
        let mut along = from.distance(wps[seg + 1]);
        for i in seg + 1..=last_segment {
            if along > self.lookahead {
                break;
            }
            let candidate = closest_on_segment(wps[i], wps[i + 1], robot);
            let dist = robot.distance(candidate);
            if dist < best_dist {
                best_dist = dist;
                best_point = candidate;
                best_segment = i;
            }
            along += wps[i].distance(wps[i + 1]);
        }
        self.progress = Progress {
            segment: best_segment,
            point: best_point,
        };
    }

    /// Walks forward from the projection to the first point whose distance
    /// from `robot` reaches the lookahead distance; the last waypoint if the
    /// path ends first.
    fn lookahead_point(&self, robot: DVec2) -> DVec2 {
        let wps = &self.waypoints;
        let radius_sq = self.lookahead * self.lookahead;
        let mut start = self.progress.point;
        if start.distance_squared(robot) >= radius_sq {
            return start;
        }
        for &end in &wps[(self.progress.segment + 1).min(wps.len())..] {
            // `start` is inside the circle of radius L around the robot: solve
            // |start + t (end - start) - robot| = L for the positive root t.
            let d = end - start;
            let a = d.length_squared();
            if a > 0.0 {
                let f = start - robot;
                let b = f.dot(d);
                let c = f.length_squared() - radius_sq; // < 0
                let t = (-b + (b * b - a * c).max(0.0).sqrt()) / a;
                if t <= 1.0 {
                    return start + d * t;
                }
            }
            start = end;
        }
        *wps.last().unwrap_or(&robot)
    }
}

/// Closest point to `p` on the segment `a -> b` (`a` if the segment is degenerate).
fn closest_on_segment(a: DVec2, b: DVec2, p: DVec2) -> DVec2 {
    let d = b - a;
    let len_sq = d.length_squared();
    if len_sq == 0.0 {
        return a;
    }
    let t = ((p - a).dot(d) / len_sq).clamp(0.0, 1.0);
    a + d * t
}

/// Wraps an angle to (-pi, pi].
fn wrap_angle(angle: f64) -> f64 {
    let wrapped = (angle + PI).rem_euclid(TAU) - PI;
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn wrap_angle_range() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert_eq!(wrap_angle(-PI), PI);
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-3.0 * PI / 2.0) - PI / 2.0).abs() < 1e-12);
        assert!((wrap_angle(7.0 * PI / 4.0) - -PI / 4.0).abs() < 1e-12);
        assert_eq!(wrap_angle(0.0), 0.0);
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
}
