//! Robots whose wheels turn: the steering and castor angles as state carried with the pose,
//! the inputs that set them (held angles, steering rates, a car's speed and steering angle, a
//! synchro drive's, a swerve robot's body twist by inverse kinematics), and the body twist the
//! driven wheels and the angles allow, with the slip when they over-determine it.
//!
//! Math only, like the rest of `kinematics`.

use std::f64::consts::{FRAC_PI_2, PI};

use super::input::Command;
use super::integrator::Integrator;
use super::robot::{Robot, Steering};
use super::wheel::{WheelModel, WheelType};
use super::{Twist, wrap_angle};

/// What turns the steerable wheels over a segment.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum SteeringInput {
    /// Leave them where the last segment left them.
    #[default]
    Keep,
    /// Turn each steerable wheel (in wheel order) to this angle (rad) and hold it.
    Hold(Vec<f64>),
    /// Turn each steerable wheel at this rate (rad/s) from where it is.
    Rate(Vec<f64>),
}

/// The inputs of a steered robot that set speeds and angles together, by inverse kinematics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SteeredMotion {
    /// A car-like robot: speed v (m/s) at the rear axle's centre and the equivalent bicycle's
    /// front steering angle (rad).
    Car { v: f64, steer: f64 },
    /// A synchro drive: every wheel turned to `steer` (rad, in the body frame) and rolling at v.
    Synchro { v: f64, steer: f64 },
    /// Any body twist, each wheel turned and driven to produce it (swerve drive).
    Body(Twist),
}

/// The angles of every wheel (rad, rolling direction in the body frame; fixed and Swedish
/// wheels keep their mounting angle), carried from step to step.
#[derive(Clone, Debug, PartialEq)]
pub struct WheelAngles {
    pub angles: Vec<f64>,
    /// Indices of the steerable and castor wheels, whose angles the CSV writes as beta1...
    pub steered: Vec<usize>,
}

/// One step's command on a steered robot and how far its inputs disagree.
#[derive(Clone, Debug, PartialEq)]
pub struct SteeredStep {
    pub command: Command,
    /// The constraints' residual (m/s): the wheels slip this fast for the inputs to hold.
    pub slip: f64,
}

impl WheelAngles {
    pub fn new(model: &WheelModel) -> Self {
        Self {
            angles: model.mount_angles(),
            steered: (0..model.len())
                .filter(|&i| model.wheels[i].kind.is_steered())
                .collect(),
        }
    }

    /// The steering angles (steerable and castor wheels, in wheel order).
    pub fn steering(&self) -> Vec<f64> {
        self.steered.iter().map(|&i| self.angles[i]).collect()
    }

    fn steerable<'a>(&'a self, model: &'a WheelModel) -> impl Iterator<Item = usize> + 'a {
        self.steered
            .iter()
            .copied()
            .filter(move |&i| model.wheels[i].kind == WheelType::Steerable)
    }

    /// Applies a held steering input (a rate acts in [`WheelAngles::advance`]).
    pub fn steer(&mut self, model: &WheelModel, input: &SteeringInput) {
        if let SteeringInput::Hold(targets) = input {
            let idx: Vec<usize> = self.steerable(model).collect();
            for (i, t) in idx.into_iter().zip(targets) {
                self.angles[i] = *t;
            }
        }
    }

    /// The command for wheel speeds `omega` (one per wheel; undriven entries ignored) at the
    /// current angles: the twist they allow, every undriven wheel's and castor's speed as it
    /// rolls, and the slip.
    pub fn from_wheels(&self, model: &WheelModel, omega: &[f64]) -> SteeredStep {
        let solved = model.solve_at(&self.angles, omega);
        self.finish(model, solved.twist, omega, solved.slip)
    }

    /// A command whose twist is already known (a fixed-geometry robot's, or an inverse
    /// kinematics result): the undriven wheels' and castors' speeds follow.
    pub fn with_twist(&self, model: &WheelModel, twist: Twist, omega: &[f64]) -> SteeredStep {
        let solved = model.solve_at(&self.angles, omega);
        self.finish(model, twist, omega, solved.slip)
    }

    fn finish(&self, model: &WheelModel, twist: Twist, omega: &[f64], slip: f64) -> SteeredStep {
        let rolling = model.wheels_from_twist_at(&self.angles, twist);
        let wheel_speeds = model
            .wheels
            .iter()
            .zip(omega.iter().zip(rolling))
            .map(|(w, (&given, free))| if w.driven { given } else { free })
            .collect();
        SteeredStep {
            command: Command {
                twist,
                wheel_speeds,
                steering: self.steering(),
            },
            slip,
        }
    }

    /// Sets the angles and wheel speeds that produce `motion`, then the command.
    pub fn motion(
        &mut self,
        robot: &Robot,
        model: &WheelModel,
        motion: SteeredMotion,
    ) -> SteeredStep {
        let omega = match motion {
            SteeredMotion::Car { v, steer } => self.car(robot, model, v, steer),
            SteeredMotion::Synchro { v, steer } => {
                let idx: Vec<usize> = self.steerable(model).collect();
                for i in idx {
                    self.angles[i] = steer;
                }
                model.wheels.iter().map(|w| v / w.radius).collect()
            }
            SteeredMotion::Body(twist) => self.swerve(model, twist),
        };
        self.from_wheels(model, &omega)
    }

    /// Ackermann's geometry: the rear axle's centre turns about a point at R = L / tan(steer)
    /// on its left; each steerable wheel points square to the line from that point, each
    /// driven wheel rolls at its own distance from it.
    fn car(&mut self, robot: &Robot, model: &WheelModel, v: f64, steer: f64) -> Vec<f64> {
        let wheelbase = match robot.steering {
            Steering::Ackermann { wheelbase } => wheelbase,
            _ => 0.0,
        };
        let rear_x = rear_axle_x(model);
        let t = steer.tan();
        let idx: Vec<usize> = self.steerable(model).collect();
        for i in idx {
            let w = &model.wheels[i];
            // tan(angle) = L_w / (R - y) with L_w the wheel's distance ahead of the rear axle.
            let ahead = w.x - rear_x;
            let den = wheelbase - w.y * t;
            self.angles[i] = if den.abs() < 1e-15 {
                FRAC_PI_2.copysign(ahead * t)
            } else {
                (ahead * t / den).atan()
            };
        }
        let r = if wheelbase > 0.0 {
            v * t / wheelbase
        } else {
            0.0
        };
        model
            .wheels
            .iter()
            .map(|w| {
                // The wheel centre's speed along its plane, for a body turning at r about the ICR.
                let u_w = v - r * w.y;
                let v_w = r * (w.x - rear_x);
                let (s, c) = w.mount_angle.sin_cos();
                (c * u_w + s * v_w) / w.radius
            })
            .collect()
    }

    /// Inverse kinematics of independently steered wheels: each wheel centre's velocity for
    /// `twist`, its direction reached by the smaller rotation (a wheel turns at most 90
    /// degrees and rolls backwards instead), its speed from its radius.
    fn swerve(&mut self, model: &WheelModel, twist: Twist) -> Vec<f64> {
        let idx: Vec<usize> = self.steerable(model).collect();
        let mut omega: Vec<f64> = model.wheels_from_twist_at(&self.angles, twist);
        for i in idx {
            let w = &model.wheels[i];
            let (vx, vy) = (twist.u - twist.r * w.y, twist.v + twist.r * w.x);
            let speed = vx.hypot(vy);
            if speed < 1e-12 {
                omega[i] = 0.0;
                continue;
            }
            let want = vy.atan2(vx);
            let turn = wrap_angle(want - self.angles[i]);
            let (turn, sign) = if turn.abs() > FRAC_PI_2 {
                (wrap_angle(turn - PI), -1.0)
            } else {
                (turn, 1.0)
            };
            self.angles[i] += turn;
            omega[i] = sign * speed / w.radius;
        }
        omega
    }

    /// Moves the angles over one step of `dt`: steering rates, and each castor turning as
    /// its contact point demands under `twist` (Euler for the Euler integrator, RK4
    /// otherwise).
    pub fn advance(
        &mut self,
        model: &WheelModel,
        input: &SteeringInput,
        twist: Twist,
        dt: f64,
        integrator: Integrator,
    ) {
        if let SteeringInput::Rate(rates) = input {
            let idx: Vec<usize> = self.steerable(model).collect();
            for (i, rate) in idx.into_iter().zip(rates) {
                self.angles[i] += rate * dt;
            }
        }
        for &i in &self.steered {
            let w = &model.wheels[i];
            if !matches!(w.kind, WheelType::Castor { .. }) {
                continue;
            }
            let f = |b: f64| w.castor_rate(b, twist);
            let b = self.angles[i];
            self.angles[i] = match integrator {
                Integrator::Euler => b + dt * f(b),
                Integrator::Rk4 | Integrator::Exact => {
                    let k1 = f(b);
                    let k2 = f(b + 0.5 * dt * k1);
                    let k3 = f(b + 0.5 * dt * k2);
                    let k4 = f(b + dt * k3);
                    b + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
                }
            };
        }
    }
}

/// Where a car-like robot's rear axle sits along the body's x axis: its rearmost fixed wheels
/// (0 without fixed wheels).
fn rear_axle_x(model: &WheelModel) -> f64 {
    let x = model
        .wheels
        .iter()
        .filter(|w| w.kind == WheelType::Fixed)
        .map(|w| w.x)
        .fold(f64::INFINITY, f64::min);
    if x.is_finite() { x } else { 0.0 }
}

/// For a car-like robot, the signed radius of the circle its rear axle's centre drives under
/// `twist` (+ to the left; None when it does not turn or the robot is not car-like).
pub fn rear_axle_turning_radius(robot: &Robot, twist: Twist) -> Option<f64> {
    if !matches!(robot.steering, Steering::Ackermann { .. }) || twist.r.abs() < 1e-12 {
        return None;
    }
    let model = robot.wheels.as_ref()?;
    let rear_x = rear_axle_x(model);
    // The rear axle's centre moves at (u, v + r x_rear); along the axle it cannot.
    let (vx, vy) = (twist.u, twist.v + twist.r * rear_x);
    Some(vx.hypot(vy).copysign(vx) / twist.r)
}
