//! A validated simulation and the run it produces.
//!
//! A run is data: times, poses, twists and wheel speeds, one sample per step. Drawing, plots and
//! files are functions of a `Run`; nothing here knows about them, nor about the controllers it
//! steps (only the [`super::input::Controller`] trait).

use super::input::{Command, ControlError, ControlReport, ControlStep, InputKind, SegmentInput};
use super::integrator::Integrator;
use super::robot::{Robot, Steering};
use super::steer::{SteeredMotion, SteeringInput, WheelAngles};
use super::{Pose, Twist};

/// One segment of a simulation: a whole number of steps driven by one input.
#[derive(Clone, Debug)]
pub struct SegmentPlan {
    pub label: Option<String>,
    pub steps: usize,
    pub input: SegmentInput,
    /// What turns the steerable wheels (robots with steerable wheels only).
    pub steering: SteeringInput,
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

/// Samples over time. Row k holds the state at `t[k]` and the command evaluated at `t[k]`
/// (applied from `t[k]` on); the last row is the final state with the command, desired pose
/// and marker evaluated at the final time and pose, as MATLAB's loop evaluates eta_d and zeta
/// at t(end) too (nothing is applied after it). Wheel speeds are stored flat, `wheel_count`
/// per row.
#[derive(Clone, Debug, Default)]
pub struct Trajectory {
    pub wheel_count: usize,
    pub t: Vec<f64>,
    pub pose: Vec<Pose>,
    pub twist: Vec<Twist>,
    pub wheel_speeds: Vec<f64>,
    /// Steering angles per row (rad), `steer_count` per row: the steerable and castor wheels.
    pub steer_count: usize,
    pub steering: Vec<f64>,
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

    /// The steering angles at row `k` (empty for robots whose wheels do not turn).
    pub fn steering_at(&self, k: usize) -> &[f64] {
        &self.steering[k * self.steer_count..(k + 1) * self.steer_count]
    }

    fn push(&mut self, t: f64, pose: Pose, command: &Command) {
        self.t.push(t);
        self.pose.push(pose);
        self.twist.push(command.twist);
        self.wheel_speeds.extend_from_slice(&command.wheel_speeds);
        if self.steer_count > 0 {
            self.steering.extend_from_slice(&command.steering);
        }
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
    /// What drove the segment.
    pub input: InputKind,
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
    /// The largest residual of the wheel constraints over the segment (m/s): how fast the
    /// wheels slip because the inputs over-determine the twist; zero when consistent.
    pub slip: f64,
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
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("the pose became non-finite at t = {t} s (step {step}); check the inputs' magnitudes")]
    NonFinitePose { t: f64, step: usize },
    /// A controller failed. Its message is part of this one (and deliberately not the `source`,
    /// which a caller printing the error chain would print a second time).
    #[error("segment[{segment}] at t = {t} s: {error}")]
    Control {
        /// From 0, as in sweep keys (`segment[0]`).
        segment: usize,
        t: f64,
        error: ControlError,
    },
}

/// A row without a desired pose.
const NO_POSE: Pose = Pose::new(f64::NAN, f64::NAN, f64::NAN);
/// A marked point and its circle's radius (see [`Run::markers`]).
type Marker = ([f64; 2], f64);
/// A row without a marked point.
const NO_MARKER: Marker = ([f64::NAN; 2], f64::NAN);

/// The desired pose and marked point of every row, kept for runs with a controller.
#[derive(Default)]
struct Overlays {
    /// The run has a controller: every row gets an entry (NaN where there is none).
    enabled: bool,
    reference: Vec<Pose>,
    markers: Vec<Marker>,
    any_reference: bool,
    any_marker: bool,
}

impl Overlays {
    /// One row's entries: a controller's, or `None` for a constant input's row.
    fn push(&mut self, reference: Option<Pose>, marker: Option<Marker>) {
        self.any_reference |= reference.is_some();
        self.any_marker |= marker.is_some();
        if self.enabled {
            self.reference.push(reference.unwrap_or(NO_POSE));
            self.markers.push(marker.unwrap_or(NO_MARKER));
        }
    }

    /// The columns for a trajectory of `rows` rows, `None` where no row has an entry.
    fn finish(self, rows: usize) -> (Option<Vec<Pose>>, Option<Vec<Marker>>) {
        debug_assert!(!self.enabled || self.reference.len() == rows);
        (
            self.any_reference.then_some(self.reference),
            self.any_marker.then_some(self.markers),
        )
    }
}

/// Where a segment's commands come from.
enum Source {
    Constant(Command),
    Controlled(Box<dyn super::input::Controller>),
    Steered(SteeredMotion),
}

/// A run in progress: what is carried from one step, and one segment, to the next.
struct Stepper<'a> {
    sim: &'a Simulation,
    traj: Trajectory,
    overlays: Overlays,
    pose: Pose,
    step: usize,
    /// The wheels' angles, for a robot whose wheels turn (None: every wheel is fixed).
    angles: Option<WheelAngles>,
    /// The segment's input is wheel speeds (solved for the twist at the current angles).
    wheel_input: bool,
    /// What the final row shows: the evaluation at the time and pose where the run stopped
    /// (a controller's finishing step, its [`super::input::Controller::final_row`], or a constant command).
    end: ControlStep,
}

impl<'a> Stepper<'a> {
    fn new(sim: &'a Simulation) -> Self {
        let total = sim.total_steps();
        let n = sim.robot.wheel_count();
        let angles = sim
            .robot
            .wheels
            .as_ref()
            .filter(|m| m.is_steered())
            .map(WheelAngles::new);
        let steer_count = angles.as_ref().map_or(0, |a| a.steered.len());
        Self {
            sim,
            traj: Trajectory {
                wheel_count: n,
                t: Vec::with_capacity(total + 1),
                pose: Vec::with_capacity(total + 1),
                twist: Vec::with_capacity(total + 1),
                wheel_speeds: Vec::with_capacity((total + 1) * n),
                steer_count,
                steering: Vec::with_capacity((total + 1) * steer_count),
            },
            overlays: Overlays {
                enabled: sim
                    .segments
                    .iter()
                    .any(|s| matches!(s.input, SegmentInput::Controlled(_))),
                ..Overlays::default()
            },
            pose: sim.initial_pose,
            step: 0,
            angles,
            wheel_input: false,
            end: ControlStep::default(),
        }
    }

    /// The row's evaluation at local step `k` of a segment (`last`: the run's final row).
    fn evaluate(
        &mut self,
        source: &mut Source,
        k: usize,
        last: bool,
    ) -> Result<ControlStep, ControlError> {
        let (sim, pose) = (self.sim, self.pose);
        let t = k as f64 * sim.dt;
        match source {
            Source::Constant(c) => Ok(ControlStep {
                command: c.clone(),
                ..ControlStep::default()
            }),
            Source::Controlled(ctl) if last => ctl.final_row(t, sim.dt, pose, &sim.robot),
            Source::Controlled(ctl) => ctl.step(t, sim.dt, pose, &sim.robot),
            Source::Steered(_) => Ok(ControlStep::default()),
        }
    }

    /// On a robot whose wheels turn, completes `step` at the current wheel angles (the twist
    /// the driven wheels allow, free wheels' speeds, the steering angles) and returns the slip.
    fn turn_wheels(&mut self, source: &Source, step: &mut ControlStep) -> f64 {
        let (Some(angles), Some(model)) = (self.angles.as_mut(), self.sim.robot.wheels.as_ref())
        else {
            return 0.0;
        };
        let done = match source {
            Source::Steered(motion) => angles.motion(&self.sim.robot, model, *motion),
            Source::Constant(_) if self.wheel_input => {
                angles.from_wheels(model, &step.command.wheel_speeds)
            }
            // Independently steered wheels turn to the twist a controller asks for.
            Source::Controlled(_)
                if self.sim.robot.steering == Steering::Independent
                    && self.sim.robot.steerable_count() > 0 =>
            {
                angles.motion(
                    &self.sim.robot,
                    model,
                    SteeredMotion::Body(step.command.twist),
                )
            }
            _ => {
                let omega = model.wheels_from_twist_at(&angles.angles, step.command.twist);
                angles.with_twist(model, step.command.twist, &omega)
            }
        };
        step.command = done.command;
        done.slip
    }

    /// Steps through segment `index` (0-based) from where the last one ended.
    fn segment(&mut self, index: usize, seg: &SegmentPlan) -> Result<SegmentReport, RunError> {
        let (sim, first_row, start_pose) = (self.sim, self.step, self.pose);
        let mut source = match (&seg.input, seg.input.constant(&sim.robot)) {
            (_, Some(c)) => Source::Constant(c),
            (SegmentInput::Controlled(c), None) => Source::Controlled(c.clone()),
            (SegmentInput::Steered(m), None) => Source::Steered(*m),
            _ => unreachable!("an input is constant, controlled or steered"),
        };
        self.wheel_input = matches!(
            seg.input,
            SegmentInput::WheelSpeeds(_) | SegmentInput::MotorRpm(_)
        );
        if let (Some(angles), Some(model)) = (self.angles.as_mut(), sim.robot.wheels.as_ref()) {
            angles.steer(model, &seg.steering);
        }
        let control_error = |t: f64| {
            move |error| RunError::Control {
                segment: index,
                t,
                error,
            }
        };
        let mut first_command = None;
        let mut ended_early = false;
        let mut slip = 0.0f64;
        for k in 0..seg.steps {
            let t = self.step as f64 * sim.dt;
            let mut step = self
                .evaluate(&mut source, k, false)
                .map_err(control_error(t))?;
            slip = slip.max(self.turn_wheels(&source, &mut step));
            first_command.get_or_insert_with(|| step.command.clone());
            if step.done {
                // Its evaluation stands for this time and pose: the next segment's first row
                // or, if none follows, the final row.
                ended_early = true;
                self.end = step;
                break;
            }
            let twist = step.command.twist;
            self.apply(t, step)?;
            if let (Some(angles), Some(model)) = (self.angles.as_mut(), sim.robot.wheels.as_ref()) {
                angles.advance(model, &seg.steering, twist, sim.dt, sim.integrator);
            }
        }
        let steps = self.step - first_row;
        if !ended_early && index + 1 == sim.segments.len() {
            let t = self.step as f64 * sim.dt;
            let mut step = self
                .evaluate(&mut source, steps, true)
                .map_err(control_error(t))?;
            self.turn_wheels(&source, &mut step);
            self.end = step;
        }
        if self.angles.is_none()
            && self.wheel_input
            && let (Some(model), Some(c)) = (sim.robot.wheels.as_ref(), &first_command)
        {
            // A fixed-geometry robot's wheel speeds are constant over the segment.
            slip = model.solve_at(&model.mount_angles(), &c.wheel_speeds).slip;
        }
        Ok(SegmentReport {
            label: seg.label.clone(),
            input: seg.input.kind(),
            start_time: first_row as f64 * sim.dt,
            duration: steps as f64 * sim.dt,
            steps,
            first_row,
            start_pose,
            end_pose: self.pose,
            // A controller that finished at once still reports its (zero) command.
            command: first_command.unwrap_or_else(|| self.end.command.clone()),
            control: match &source {
                Source::Controlled(c) => Some(c.report()),
                _ => None,
            },
            ended_early,
            slip,
        })
    }

    /// Records the row at `t` and moves the pose over one step under its command.
    fn apply(&mut self, t: f64, step: ControlStep) -> Result<(), RunError> {
        let sim = self.sim;
        self.push_row(t, &step);
        self.pose = sim.integrator.step(self.pose, step.command.twist, sim.dt);
        self.step += 1;
        if !self.pose.is_finite() {
            return Err(RunError::NonFinitePose { t, step: self.step });
        }
        Ok(())
    }

    fn push_row(&mut self, t: f64, step: &ControlStep) {
        self.traj.push(t, self.pose, &step.command);
        self.overlays.push(step.reference, step.marker);
    }

    /// The final row (the last state, with what was evaluated there) and the run.
    fn finish(mut self, segments: Vec<SegmentReport>) -> Run {
        let end = std::mem::take(&mut self.end);
        self.push_row(self.step as f64 * self.sim.dt, &end);
        let (reference, markers) = self.overlays.finish(self.traj.len());
        Run {
            trajectory: self.traj,
            segments,
            reference,
            markers,
        }
    }
}

impl Run {
    /// Steps actually run (a controller that reached its goal ends its segment early).
    pub fn steps(&self) -> usize {
        self.trajectory.len().saturating_sub(1)
    }
}

impl Simulation {
    /// Each path follower's waypoints, one list per segment that has them.
    pub fn waypoint_lists(&self) -> Vec<Vec<[f64; 2]>> {
        self.segments
            .iter()
            .filter_map(|s| match &s.input {
                SegmentInput::Controlled(c) => Some(c.waypoints()),
                _ => None,
            })
            .filter(|w| !w.is_empty())
            .collect()
    }

    pub fn total_steps(&self) -> usize {
        self.segments.iter().map(|s| s.steps).sum()
    }

    pub fn duration(&self) -> f64 {
        self.total_steps() as f64 * self.dt
    }

    /// Steps through every segment in order, each starting where the last ended. A controller
    /// that finishes ends its segment early; the next starts from there.
    pub fn run(&self) -> Result<Run, RunError> {
        let mut stepper = Stepper::new(self);
        let segments = self
            .segments
            .iter()
            .enumerate()
            .map(|(index, seg)| stepper.segment(index, seg))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(stepper.finish(segments))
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
                steering: Default::default(),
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
                    steering: Default::default(),
                },
                SegmentPlan {
                    label: None,
                    steps: 2,
                    input: SegmentInput::BodyTwist(Twist::new(
                        0.0,
                        0.0,
                        std::f64::consts::FRAC_PI_2,
                    )),
                    steering: Default::default(),
                },
                SegmentPlan {
                    label: None,
                    steps: 2,
                    input: SegmentInput::BodyTwist(Twist::new(1.0, 0.0, 0.0)),
                    steering: Default::default(),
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
