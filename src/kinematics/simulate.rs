//! A validated simulation and the run it produces.
//!
//! A run is data: times, poses, twists and wheel speeds, one sample per step. Drawing, plots and
//! files are functions of a `Run`; nothing here knows about them.

use super::input::{Command, ControlReport, SegmentInput};
use super::integrator::Integrator;
use super::robot::Robot;
use super::{Pose, Twist};

/// One segment of a simulation: a whole number of steps driven by one input.
#[derive(Clone, Debug)]
pub struct SegmentPlan {
    pub label: Option<String>,
    pub steps: usize,
    pub input: SegmentInput,
}

/// Everything needed to simulate, already checked: built from a scenario file, or by hand.
#[derive(Clone, Debug)]
pub struct Simulation {
    pub name: String,
    pub robot: Robot,
    pub dt: f64,
    pub integrator: Integrator,
    pub initial_pose: Pose,
    pub segments: Vec<SegmentPlan>,
}

/// Samples over time. Row k holds the state at `t[k]` and the command applied from `t[k]` on;
/// the last row is the final state and repeats the last command (as MATLAB's loop evaluates
/// zeta at t(end) too). Wheel speeds are stored flat, `wheel_count` per row.
#[derive(Clone, Debug, Default)]
pub struct Trajectory {
    pub wheel_count: usize,
    pub t: Vec<f64>,
    pub pose: Vec<Pose>,
    pub twist: Vec<Twist>,
    pub wheel_speeds: Vec<f64>,
}

impl Trajectory {
    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    pub fn wheel_speeds_at(&self, k: usize) -> &[f64] {
        &self.wheel_speeds[k * self.wheel_count..(k + 1) * self.wheel_count]
    }

    fn push(&mut self, t: f64, pose: Pose, command: &Command) {
        self.t.push(t);
        self.pose.push(pose);
        self.twist.push(command.twist);
        self.wheel_speeds.extend_from_slice(&command.wheel_speeds);
    }

    /// Length of the path of the body centre, summed over steps.
    pub fn path_length(&self) -> f64 {
        self.pose
            .windows(2)
            .map(|p| (p[1].x - p[0].x).hypot(p[1].y - p[0].y))
            .sum()
    }
}

/// What one segment did, for the summary.
#[derive(Clone, Debug)]
pub struct SegmentReport {
    pub label: Option<String>,
    pub input_key: &'static str,
    pub start_time: f64,
    pub duration: f64,
    pub steps: usize,
    /// First row of this segment in the trajectory.
    pub first_row: usize,
    pub start_pose: Pose,
    pub end_pose: Pose,
    /// Command at the segment's first step (constant for constant inputs).
    pub command: Command,
    /// What a controller reported (tracking, profiles, pure pursuit).
    pub control: Option<ControlReport>,
    /// The segment ended before its duration because its controller finished.
    pub ended_early: bool,
}

/// The result of simulating: the trajectory and a report per segment.
#[derive(Clone, Debug)]
pub struct Run {
    pub trajectory: Trajectory,
    pub segments: Vec<SegmentReport>,
    /// The desired pose at each row, for runs that track a reference (drawn dashed); rows
    /// without one are NaN.
    pub reference: Option<Vec<Pose>>,
    /// A point marked at each row and its circle's radius (pure pursuit's lookahead); NaN
    /// where there is none.
    pub markers: Option<Vec<([f64; 2], f64)>>,
}

/// A run that went wrong while stepping.
#[derive(Debug, Clone, thiserror::Error)]
pub enum RunError {
    #[error("the pose became non-finite at t = {t} s (step {step}); check the inputs' magnitudes")]
    NonFinitePose { t: f64, step: usize },
    #[error("segment {segment} at t = {t} s: {message}")]
    Control {
        segment: usize,
        t: f64,
        message: String,
    },
}

impl Simulation {
    pub fn total_steps(&self) -> usize {
        self.segments.iter().map(|s| s.steps).sum()
    }

    pub fn duration(&self) -> f64 {
        self.total_steps() as f64 * self.dt
    }

    /// Steps through every segment in order, each starting where the last ended. A controller
    /// that finishes ends its segment early; the next starts from there.
    pub fn run(&self) -> Result<Run, RunError> {
        let total = self.total_steps();
        let n = self.robot.wheel_count();
        let mut traj = Trajectory {
            wheel_count: n,
            t: Vec::with_capacity(total + 1),
            pose: Vec::with_capacity(total + 1),
            twist: Vec::with_capacity(total + 1),
            wheel_speeds: Vec::with_capacity((total + 1) * n),
        };
        let controlled = self
            .segments
            .iter()
            .any(|s| matches!(s.input, SegmentInput::Controlled(_)));
        let nan = Pose::new(f64::NAN, f64::NAN, f64::NAN);
        let mut reference: Vec<Pose> = Vec::new();
        let mut markers: Vec<([f64; 2], f64)> = Vec::new();
        let (mut any_reference, mut any_marker) = (false, false);
        let mut reports = Vec::with_capacity(self.segments.len());
        let mut pose = self.initial_pose;
        let mut step = 0usize;
        let mut last = Command::default();
        for (index, seg) in self.segments.iter().enumerate() {
            let first_row = step;
            let start_pose = pose;
            let constant = seg.input.constant(&self.robot);
            let mut controller = match &seg.input {
                SegmentInput::Controlled(c) => Some(c.clone()),
                _ => None,
            };
            let mut first_command = None;
            let mut ended_early = false;
            for k in 0..seg.steps {
                let t = step as f64 * self.dt;
                let command = match (&constant, controller.as_mut()) {
                    (Some(c), _) => c.clone(),
                    (None, Some(ctl)) => {
                        let s = ctl
                            .step(k as f64 * self.dt, self.dt, pose, &self.robot)
                            .map_err(|message| RunError::Control {
                                segment: index + 1,
                                t,
                                message,
                            })?;
                        any_reference |= s.reference.is_some();
                        any_marker |= s.marker.is_some();
                        if controlled {
                            reference.push(s.reference.unwrap_or(nan));
                            markers.push(s.marker.unwrap_or(([f64::NAN; 2], f64::NAN)));
                        }
                        if s.done {
                            ended_early = true;
                            last = s.command;
                            break;
                        }
                        s.command
                    }
                    (None, None) => unreachable!("an input is constant or controlled"),
                };
                if controlled && constant.is_some() {
                    reference.push(nan);
                    markers.push(([f64::NAN; 2], f64::NAN));
                }
                first_command.get_or_insert_with(|| command.clone());
                traj.push(t, pose, &command);
                pose = self.integrator.step(pose, command.twist, self.dt);
                step += 1;
                if !pose.is_finite() {
                    return Err(RunError::NonFinitePose { t, step });
                }
                last = command;
            }
            // A controller that finished at once still reports its (zero) command.
            let command = first_command.unwrap_or_else(|| last.clone());
            reports.push(SegmentReport {
                label: seg.label.clone(),
                input_key: seg.input.key(),
                start_time: first_row as f64 * self.dt,
                duration: (step - first_row) as f64 * self.dt,
                steps: step - first_row,
                first_row,
                start_pose,
                end_pose: pose,
                command,
                control: controller.as_ref().map(|c| c.report()),
                ended_early,
            });
        }
        traj.push(step as f64 * self.dt, pose, &last);
        if controlled {
            // The final row repeats the last reference and marker.
            reference.push(reference.last().copied().unwrap_or(nan));
            markers.push(markers.last().copied().unwrap_or(([f64::NAN; 2], f64::NAN)));
            // A controller that finished early pushed one row more than it drew: keep them aligned.
            reference.truncate(traj.len());
            markers.truncate(traj.len());
            while reference.len() < traj.len() {
                reference.push(nan);
                markers.push(([f64::NAN; 2], f64::NAN));
            }
        }
        Ok(Run {
            trajectory: traj,
            segments: reports,
            reference: any_reference.then_some(reference),
            markers: any_marker.then_some(markers),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_4;

    fn lecture_sim(omega: [f64; 2], a: f64, d: f64, steps: usize) -> Simulation {
        Simulation {
            name: "t".into(),
            robot: Robot::differential(a, d).unwrap(),
            dt: 0.1,
            integrator: Integrator::Euler,
            initial_pose: Pose::new(0.5, 0.5, FRAC_PI_4),
            segments: vec![SegmentPlan {
                label: None,
                steps,
                input: SegmentInput::WheelSpeeds(omega.to_vec()),
            }],
        }
    }

    #[test]
    fn euler_matches_the_matlab_loop_step_for_step() {
        // The lecture's loop written out with its literal W (a = 0.2, d = 0.5, omega = [0.5; 0.2]).
        let (a, d, dt) = (0.2, 0.5, 0.1);
        let run = lecture_sim([0.5, 0.2], a, d, 1000).run().unwrap();
        let (mut x, mut y, mut psi) = (0.5f64, 0.5f64, FRAC_PI_4);
        let (w1, w2) = (0.5, 0.2);
        for k in 0..=1000 {
            let p = run.trajectory.pose[k];
            assert!(
                (p.x - x).abs() < 1e-12 && (p.y - y).abs() < 1e-12 && (p.psi - psi).abs() < 1e-12,
                "step {k}: {p:?} vs ({x}, {y}, {psi})"
            );
            let u = a / 2.0 * w1 + a / 2.0 * w2;
            let r = -a / (2.0 * d) * w1 + a / (2.0 * d) * w2;
            let (xd, yd) = (psi.cos() * u, psi.sin() * u);
            x += dt * xd;
            y += dt * yd;
            psi += dt * r;
        }
        assert_eq!(run.trajectory.len(), 1001);
        assert!((run.trajectory.t[1000] - 100.0).abs() < 1e-12);
    }

    #[test]
    fn segments_chain_from_the_last_pose() {
        let robot = Robot::body();
        let sim = Simulation {
            name: "chain".into(),
            robot,
            dt: 0.5,
            integrator: Integrator::Exact,
            initial_pose: Pose::default(),
            segments: vec![
                SegmentPlan {
                    label: None,
                    steps: 4,
                    input: SegmentInput::BodyTwist(Twist::new(1.0, 0.0, 0.0)),
                },
                SegmentPlan {
                    label: None,
                    steps: 2,
                    input: SegmentInput::BodyTwist(Twist::new(
                        0.0,
                        0.0,
                        std::f64::consts::FRAC_PI_2,
                    )),
                },
                SegmentPlan {
                    label: None,
                    steps: 2,
                    input: SegmentInput::BodyTwist(Twist::new(1.0, 0.0, 0.0)),
                },
            ],
        };
        let run = sim.run().unwrap();
        // 2 m along +x, a quarter turn in place, then 1 m along +y.
        let end = *run.trajectory.pose.last().unwrap();
        assert!(
            (end.x - 2.0).abs() < 1e-12 && (end.y - 1.0).abs() < 1e-12,
            "{end:?}"
        );
        assert_eq!(run.segments[1].start_pose, run.segments[0].end_pose);
        assert_eq!(run.segments[2].first_row, 6);
        assert!((run.segments[2].start_time - 3.0).abs() < 1e-15);
        assert_eq!(run.trajectory.len(), 9);
        assert!((run.trajectory.path_length() - 3.0).abs() < 1e-12);
        // Row k carries the command applied from t[k]: row 4 is the first turning row.
        assert_eq!(run.trajectory.twist[3].r, 0.0);
        assert!(run.trajectory.twist[4].r > 0.0);
    }

    #[test]
    fn spin_in_place_stays_put() {
        let run = lecture_sim([-0.5, 0.5], 0.2, 0.5, 100).run().unwrap();
        let p = run.trajectory.pose.last().unwrap();
        assert!((p.x - 0.5).abs() < 1e-15 && (p.y - 0.5).abs() < 1e-15);
        // r = a/(2d) (w2 - w1) = 0.2 rad/s for 10 s.
        assert!((p.psi - (FRAC_PI_4 + 2.0)).abs() < 1e-12);
        assert_eq!(run.segments[0].command.twist.turn_radius(), Some(0.0));
    }
}
