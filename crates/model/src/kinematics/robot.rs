//! Robot presets, all built on the generalized wheel model, plus the two wheel-less kinds
//! (`unicycle`, `body`) whose inputs are velocities directly.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use super::Twist;
use super::wheel::{Wheel, WheelModel, WheelModelError, WheelType};

/// The robot kinds a scenario may name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RobotKind {
    Differential,
    Mecanum,
    Omni3,
    Omni4,
    Custom,
    Bicycle,
    Ackermann,
    Synchro,
    Swerve,
    Unicycle,
    Body,
}

impl RobotKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::Differential => "differential",
            Self::Mecanum => "mecanum",
            Self::Omni3 => "omni3",
            Self::Omni4 => "omni4",
            Self::Custom => "custom",
            Self::Bicycle => "bicycle",
            Self::Ackermann => "ackermann",
            Self::Synchro => "synchro",
            Self::Swerve => "swerve",
            Self::Unicycle => "unicycle",
            Self::Body => "body",
        }
    }

    pub fn has_wheels(self) -> bool {
        !matches!(self, Self::Unicycle | Self::Body)
    }
}

/// How the steerable wheels are turned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Steering {
    /// Each steerable wheel has its own steering motor (custom robots, swerve drive).
    Independent,
    /// One steering motor turns every wheel to the same angle (synchro drive).
    Synchro,
    /// One steering input, the front angle of the equivalent bicycle; each front wheel takes
    /// the angle Ackermann's geometry gives it (a bicycle is the case of no track).
    Ackermann { wheelbase: f64 },
}

/// A validated robot: its kind, its wheel model (none for `unicycle` and `body`), how its
/// steerable wheels are turned, and the gear ratio between motor and wheel (motor speed /
/// gear ratio = wheel speed).
#[derive(Clone, Debug)]
pub struct Robot {
    pub kind: RobotKind,
    pub wheels: Option<WheelModel>,
    pub steering: Steering,
    pub gear_ratio: f64,
}

impl Robot {
    fn with_wheels(kind: RobotKind, wheels: Vec<Wheel>) -> Result<Self, WheelModelError> {
        Ok(Self {
            kind,
            wheels: Some(WheelModel::new(wheels)?),
            steering: Steering::Independent,
            gear_ratio: 1.0,
        })
    }

    /// A bicycle: a fixed driven rear wheel at x = -wheelbase/2 and a steerable undriven front
    /// wheel at +wheelbase/2, both on the body's axis.
    pub fn bicycle(wheel_radius: f64, wheelbase: f64) -> Result<Self, WheelModelError> {
        let h = wheelbase / 2.0;
        let mut r = Self::with_wheels(
            RobotKind::Bicycle,
            vec![
                Wheel::new("rear", wheel_radius, -h, 0.0, 0.0, 0.0),
                Wheel::new("front", wheel_radius, h, 0.0, 0.0, 0.0)
                    .with_kind(WheelType::Steerable)
                    .undriven(),
            ],
        )?;
        r.steering = Steering::Ackermann { wheelbase };
        Ok(r)
    }

    /// A car: two fixed driven rear wheels at (-wheelbase/2, +-track/2) and two steerable
    /// undriven front wheels at (+wheelbase/2, +-track/2), in the order rear-left, rear-right,
    /// front-left, front-right.
    pub fn ackermann(
        wheel_radius: f64,
        wheelbase: f64,
        half_track: f64,
    ) -> Result<Self, WheelModelError> {
        let h = wheelbase / 2.0;
        let front = |name: &str, y: f64| {
            Wheel::new(name, wheel_radius, h, y, 0.0, 0.0)
                .with_kind(WheelType::Steerable)
                .undriven()
        };
        let mut r = Self::with_wheels(
            RobotKind::Ackermann,
            vec![
                Wheel::new("rear-left", wheel_radius, -h, half_track, 0.0, 0.0),
                Wheel::new("rear-right", wheel_radius, -h, -half_track, 0.0, 0.0),
                front("front-left", half_track),
                front("front-right", -half_track),
            ],
        )?;
        r.steering = Steering::Ackermann { wheelbase };
        Ok(r)
    }

    /// Synchro drive: `count` steerable driven wheels evenly spaced on a circle of radius
    /// `center_distance` (wheel 1 on the body's x axis), all turned and driven together.
    pub fn synchro(
        count: usize,
        wheel_radius: f64,
        center_distance: f64,
    ) -> Result<Self, WheelModelError> {
        let wheels = (0..count)
            .map(|i| {
                let alpha = (i as f64) * 2.0 * PI / (count as f64);
                Wheel::new(
                    format!("w{}", i + 1),
                    wheel_radius,
                    center_distance * alpha.cos(),
                    center_distance * alpha.sin(),
                    0.0,
                    0.0,
                )
                .with_kind(WheelType::Steerable)
            })
            .collect();
        let mut r = Self::with_wheels(RobotKind::Synchro, wheels)?;
        r.steering = Steering::Synchro;
        Ok(r)
    }

    /// Swerve drive: four independently steered and driven wheels at (+-half_wheelbase,
    /// +-half_track), in the order front-left, front-right, rear-left, rear-right.
    pub fn swerve(
        wheel_radius: f64,
        half_wheelbase: f64,
        half_track: f64,
    ) -> Result<Self, WheelModelError> {
        let w = |name: &str, x: f64, y: f64| {
            Wheel::new(name, wheel_radius, x, y, 0.0, 0.0).with_kind(WheelType::Steerable)
        };
        let (lx, ly) = (half_wheelbase, half_track);
        Self::with_wheels(
            RobotKind::Swerve,
            vec![
                w("front-left", lx, ly),
                w("front-right", lx, -ly),
                w("rear-left", -lx, ly),
                w("rear-right", -lx, -ly),
            ],
        )
    }

    /// Two fixed wheels on the body's y axis: wheel 1 left at y = +half_track, wheel 2 right at
    /// y = -half_track (the lecture's numbering).
    pub fn differential(wheel_radius: f64, half_track: f64) -> Result<Self, WheelModelError> {
        let w = |name: &str, y: f64| Wheel::new(name, wheel_radius, 0.0, y, 0.0, 0.0);
        Self::with_wheels(
            RobotKind::Differential,
            vec![w("left", half_track), w("right", -half_track)],
        )
    }

    /// Four mecanum wheels at (+-half_wheelbase, +-half_track), in the order front-left,
    /// front-right, rear-left, rear-right, rollers at -45, +45, +45, -45 degrees (the "X"
    /// arrangement seen from above, which lets the robot strafe).
    pub fn mecanum(
        wheel_radius: f64,
        half_wheelbase: f64,
        half_track: f64,
    ) -> Result<Self, WheelModelError> {
        let w = |name: &str, x: f64, y: f64, roller: f64| {
            Wheel::new(name, wheel_radius, x, y, 0.0, roller)
        };
        let (lx, ly) = (half_wheelbase, half_track);
        Self::with_wheels(
            RobotKind::Mecanum,
            vec![
                w("front-left", lx, ly, -FRAC_PI_4),
                w("front-right", lx, -ly, FRAC_PI_4),
                w("rear-left", -lx, ly, FRAC_PI_4),
                w("rear-right", -lx, -ly, -FRAC_PI_4),
            ],
        )
    }

    /// `count` omni wheels evenly spaced on a circle of radius `center_distance`, wheel 1 at
    /// `first_angle` from the body's x axis and the rest counter-clockwise; each rolls
    /// tangentially (counter-clockwise positive) with its free rollers across it (phi = 0).
    pub fn omni(
        count: usize,
        wheel_radius: f64,
        center_distance: f64,
        first_angle: f64,
    ) -> Result<Self, WheelModelError> {
        let kind = if count == 3 {
            RobotKind::Omni3
        } else {
            RobotKind::Omni4
        };
        let wheels = (0..count)
            .map(|i| {
                let alpha = first_angle + (i as f64) * 2.0 * PI / (count as f64);
                Wheel::new(
                    format!("w{}", i + 1),
                    wheel_radius,
                    center_distance * alpha.cos(),
                    center_distance * alpha.sin(),
                    alpha + FRAC_PI_2,
                    0.0,
                )
                .with_kind(WheelType::Swedish)
            })
            .collect();
        Self::with_wheels(kind, wheels)
    }

    pub fn custom(wheels: Vec<Wheel>) -> Result<Self, WheelModelError> {
        Self::with_wheels(RobotKind::Custom, wheels)
    }

    pub fn unicycle() -> Self {
        Self {
            kind: RobotKind::Unicycle,
            wheels: None,
            steering: Steering::Independent,
            gear_ratio: 1.0,
        }
    }

    pub fn body() -> Self {
        Self {
            kind: RobotKind::Body,
            wheels: None,
            steering: Steering::Independent,
            gear_ratio: 1.0,
        }
    }

    pub fn with_gear_ratio(mut self, gear_ratio: f64) -> Self {
        self.gear_ratio = gear_ratio;
        self
    }

    pub fn wheel_count(&self) -> usize {
        self.wheels.as_ref().map_or(0, WheelModel::len)
    }

    /// The wheels that take a steering input (not castors, which follow).
    pub fn steerable_count(&self) -> usize {
        self.wheels.as_ref().map_or(0, |m| {
            m.wheels
                .iter()
                .filter(|w| w.kind == WheelType::Steerable)
                .count()
        })
    }

    /// The wheels a motor turns (their speeds are the inputs).
    pub fn driven_count(&self) -> usize {
        self.wheels
            .as_ref()
            .map_or(0, |m| m.wheels.iter().filter(|w| w.driven).count())
    }

    /// Names of the wheels `keep` selects, in column order.
    fn names_where(&self, keep: impl Fn(&Wheel) -> bool) -> Vec<String> {
        self.wheels.as_ref().map_or_else(Vec::new, |m| {
            m.wheels
                .iter()
                .filter(|w| keep(w))
                .map(|w| w.name.clone())
                .collect()
        })
    }

    /// Names of the driven wheels, in column order.
    pub fn driven_names(&self) -> Vec<String> {
        self.names_where(|w| w.driven)
    }

    /// Names of the steerable and castor wheels, in the order of the steering columns.
    pub fn steered_names(&self) -> Vec<String> {
        self.names_where(|w| w.kind.is_steered())
    }

    /// Names of the wheels that take a steering input, in the order of `steering_deg`.
    pub fn steerable_names(&self) -> Vec<String> {
        self.names_where(|w| w.kind == WheelType::Steerable)
    }

    /// Names of the wheels in column order (empty for wheel-less kinds).
    pub fn wheel_names(&self) -> Vec<String> {
        self.wheels.as_ref().map_or_else(Vec::new, |m| {
            m.wheels.iter().map(|w| w.name.clone()).collect()
        })
    }

    /// The part of `twist` this robot cannot produce; zero when it can.
    pub fn infeasible_part(&self, twist: Twist) -> Twist {
        match (&self.wheels, self.kind) {
            (Some(m), _) => m.infeasible_part(twist),
            (None, RobotKind::Unicycle) => Twist::new(0.0, twist.v, 0.0),
            (None, _) => Twist::default(),
        }
    }

    /// Dimensions of body twist the inputs reach: rank W for wheeled robots whose wheels do
    /// not steer, 2 for a unicycle (no sideways motion), 3 for a body driven by its twist
    /// directly. Steering widens the reach: independently steered wheels reach whatever the
    /// fixed wheels' no-slip rows allow (3 - their rank), a synchro drive only translates (2),
    /// and a car turns about points on its rear axle's line (2).
    pub fn rank(&self) -> usize {
        match (&self.wheels, self.kind) {
            (Some(m), _) if self.steerable_count() > 0 => match self.steering {
                Steering::Synchro => 2,
                Steering::Independent | Steering::Ackermann { .. } => {
                    3 - super::wheel::rank_of(&m.no_slip_rows_of(WheelType::Fixed))
                }
            },
            (Some(m), _) => m.rank,
            (None, RobotKind::Unicycle) => 2,
            (None, _) => 3,
        }
    }

    pub fn omnidirectional(&self) -> bool {
        self.rank() == 3
    }
}

/// Motor speed in rpm to wheel speed in rad/s through a gear ratio (motor / ratio = wheel).
pub fn rpm_to_wheel_rad_s(motor_rpm: f64, gear_ratio: f64) -> f64 {
    motor_rpm * 2.0 * PI / 60.0 / gear_ratio
}

/// Wheel speed in rad/s back to motor rpm.
pub fn wheel_rad_s_to_rpm(wheel_rad_s: f64, gear_ratio: f64) -> f64 {
    wheel_rad_s * gear_ratio * 60.0 / (2.0 * PI)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpm_and_gear_ratio() {
        // 500 rpm = 52.36 rad/s at the motor; through 15:1 the wheel turns 3.4907 rad/s.
        assert!((rpm_to_wheel_rad_s(500.0, 1.0) - 52.35987755982988).abs() < 1e-12);
        assert!((rpm_to_wheel_rad_s(500.0, 15.0) - 3.490658503988659).abs() < 1e-12);
        assert!((wheel_rad_s_to_rpm(rpm_to_wheel_rad_s(123.0, 7.0), 7.0) - 123.0).abs() < 1e-12);
    }

    #[test]
    fn paper_robot_speeds_from_motor_rpm() {
        // Firda: R_w = 0.05 m, l = 0.269 m, eta = 15, right 500 rpm, left 200 rpm:
        // omega = R_w / (l eta) (w_r - w_l) and v = R_w / (2 eta) (w_l + w_r). The paper prints
        // 0.377 rad/s and 0.147 m/s, but its own numbers give 0.05 / 4.035 * 31.397 = 0.389 rad/s
        // and 0.05 / 30 * 73.263 = 0.1221 m/s: we check against the formulas, by hand below.
        let robot = Robot::differential(0.05, 0.269 / 2.0)
            .unwrap()
            .with_gear_ratio(15.0);
        let m = robot.wheels.as_ref().unwrap();
        let wl = rpm_to_wheel_rad_s(200.0, 15.0);
        let wr = rpm_to_wheel_rad_s(500.0, 15.0);
        let tw = m.twist_from_wheels(&[wl, wr]);
        let motor = |rpm: f64| rpm * 2.0 * PI / 60.0;
        let omega = 0.05 / (0.269 * 15.0) * (motor(500.0) - motor(200.0));
        let v = 0.05 / (2.0 * 15.0) * (motor(200.0) + motor(500.0));
        assert!((tw.r - omega).abs() < 1e-12);
        assert!((tw.u - v).abs() < 1e-12);
        assert!((tw.r - 0.3892).abs() < 1e-4, "{}", tw.r);
        assert!((tw.u - 0.1222).abs() < 1e-4, "{}", tw.u);
        assert_eq!(tw.v, 0.0);
    }

    #[test]
    fn omni4_is_square_and_omnidirectional() {
        let r = Robot::omni(4, 0.05, 0.2, 0.0).unwrap();
        let m = r.wheels.as_ref().unwrap();
        assert_eq!(m.len(), 4);
        assert!(r.omnidirectional());
        // Wheel 1 on +x rolls along +y: pure forward motion leaves it still, strafing left spins it.
        let w = m.wheels_from_twist(Twist::new(1.0, 0.0, 0.0));
        assert!(w[0].abs() < 1e-12 && (w[1] + 20.0).abs() < 1e-12, "{w:?}");
        // Closed form for the "+" layout: W = (a/2) [[0,-1,0,1],[1,0,-1,0],[1,1,1,1]/(2L)].
        let a = 0.05;
        let expect = [
            [0.0, -a / 2.0, 0.0, a / 2.0],
            [a / 2.0, 0.0, -a / 2.0, 0.0],
            [a / 0.8, a / 0.8, a / 0.8, a / 0.8],
        ];
        for (i, row) in expect.iter().enumerate() {
            for (j, e) in row.iter().enumerate() {
                assert!((m.w[(i, j)] - e).abs() < 1e-14, "{}", m.w);
            }
        }
    }

    #[test]
    fn unicycle_cannot_strafe() {
        let u = Robot::unicycle();
        assert_eq!(
            u.infeasible_part(Twist::new(1.0, 0.5, 0.1)),
            Twist::new(0.0, 0.5, 0.0)
        );
        assert_eq!(u.rank(), 2);
        assert!(Robot::body().omnidirectional());
    }
}
