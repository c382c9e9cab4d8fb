//! Pure planar kinematics of wheeled mobile robots.
//!
//! The lecture's model: the pose eta = (x, y, psi) moves as eta_dot = J(psi) zeta, where the
//! body twist zeta = (u, v, r) comes from the wheel speeds through zeta = W omega.
//! This module is math only: it knows nothing of control laws, dynamics, files, scenarios,
//! drawing or the command line (nothing here imports another module of the crate), so the same
//! code steps one robot here and, later, many robots in a sweep. Controllers plug in from above
//! through [`input::Controller`].

pub mod angle;
pub mod campion;
pub mod input;
pub mod integrator;
pub mod monte_carlo;
pub mod noise;
pub mod robot;
pub mod simulate;
pub mod steer;
pub mod wheel;

pub use angle::wrap_angle;
pub use input::{Command, ControlError, InputKind, SegmentInput};
pub use integrator::Integrator;
pub use robot::{Robot, RobotKind};
pub use simulate::{Run, SegmentPlan, SegmentReport, Simulation, Trajectory};
pub use wheel::{Wheel, WheelModel};

use glam::{DMat3, DVec3};

/// Pose in the world frame: position in metres, heading `psi` in radians (not wrapped, as in
/// the lecture's MATLAB loop, so a heading that keeps turning keeps growing).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub psi: f64,
}

/// Body-frame twist: forward speed `u` and lateral speed `v` in m/s, yaw rate `r` in rad/s.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Twist {
    pub u: f64,
    pub v: f64,
    pub r: f64,
}

impl Pose {
    pub const fn new(x: f64, y: f64, psi: f64) -> Self {
        Self { x, y, psi }
    }
    pub fn to_vec(self) -> DVec3 {
        DVec3::new(self.x, self.y, self.psi)
    }
    pub fn from_vec(v: DVec3) -> Self {
        Self::new(v.x, v.y, v.z)
    }
    pub fn is_finite(self) -> bool {
        self.to_vec().is_finite()
    }
}

impl Twist {
    pub const fn new(u: f64, v: f64, r: f64) -> Self {
        Self { u, v, r }
    }
    pub fn to_vec(self) -> DVec3 {
        DVec3::new(self.u, self.v, self.r)
    }
    pub fn from_vec(v: DVec3) -> Self {
        Self::new(v.x, v.y, v.z)
    }

    /// Signed radius of the circle the body centre follows under this twist: positive when
    /// turning counter-clockwise (r > 0), `None` when the robot does not turn (r = 0), zero when
    /// it spins in place.
    pub fn turn_radius(self) -> Option<f64> {
        if self.r == 0.0 {
            None
        } else {
            Some(self.u.hypot(self.v) / self.r)
        }
    }

    /// The instantaneous centre of rotation in the body frame, `None` for pure translation.
    pub fn icr_body(self) -> Option<(f64, f64)> {
        if self.r == 0.0 {
            None
        } else {
            Some((-self.v / self.r, self.u / self.r))
        }
    }
}

/// The lecture's J(psi): rotation about z by psi, mapping body twist to world-frame rates.
pub fn jacobian(psi: f64) -> DMat3 {
    DMat3::from_rotation_z(psi)
}

/// eta_dot = J(psi) zeta.
pub fn pose_rate(pose: Pose, twist: Twist) -> DVec3 {
    jacobian(pose.psi) * twist.to_vec()
}

/// The pose error e = eta_d - eta in the world frame, with the heading error wrapped to
/// (-pi, pi].
pub fn pose_error(desired: Pose, pose: Pose) -> DVec3 {
    DVec3::new(
        desired.x - pose.x,
        desired.y - pose.y,
        wrap_angle(desired.psi - pose.psi),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobian_is_the_lectures_rotation() {
        let psi = 0.7_f64;
        let j = jacobian(psi);
        // Lecture: J = [cos -sin 0; sin cos 0; 0 0 1] (column-major in glam).
        assert!((j.x_axis - DVec3::new(psi.cos(), psi.sin(), 0.0)).length() < 1e-15);
        assert!((j.y_axis - DVec3::new(-psi.sin(), psi.cos(), 0.0)).length() < 1e-15);
        assert_eq!(j.z_axis, DVec3::Z);
    }

    #[test]
    fn turn_radius_sign_and_degenerate_cases() {
        assert_eq!(Twist::new(1.0, 0.0, 0.0).turn_radius(), None);
        assert_eq!(Twist::new(0.0, 0.0, 1.0).turn_radius(), Some(0.0));
        assert!((Twist::new(0.3, 0.0, 0.2).turn_radius().unwrap() - 1.5).abs() < 1e-15);
        assert!((Twist::new(0.3, 0.0, -0.2).turn_radius().unwrap() + 1.5).abs() < 1e-15);
        let (ix, iy) = Twist::new(0.3, 0.0, 0.2).icr_body().unwrap();
        assert!(ix.abs() < 1e-15 && (iy - 1.5).abs() < 1e-12);
    }

    #[test]
    fn pose_error_wraps_the_heading() {
        let e = pose_error(
            Pose::new(1.0, 2.0, 0.1),
            Pose::new(0.5, 0.5, std::f64::consts::TAU),
        );
        assert_eq!((e.x, e.y), (0.5, 1.5));
        assert!((e.z - 0.1).abs() < 1e-12);
    }
}
