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

use crate::kinematics::wrap_angle;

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

#[cfg(test)]
mod tests;
