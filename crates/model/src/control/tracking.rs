//! The twist that follows a desired trajectory.
//!
//! Holonomic robots (rank 3: body twist input, mecanum, omni) use the lecture's inverse
//! kinematics with proportional feedback, zeta = J(psi)^-1 (eta_d_dot + K e), e = eta_d - eta
//! (heading error wrapped to (-pi, pi]); K = 0 is the lecture's open loop exactly. A robot that
//! cannot move sideways (differential, unicycle) cannot follow that lateral part, so it uses
//! Kanayama's tracking law instead: with the error in the body frame (e_x, e_y, e_psi) and the
//! reference's forward speed v_d and yaw rate w_d,
//! u = v_d cos(e_psi) + k_x e_x, r = w_d + v_d (k_y e_y + k_psi sin(e_psi)).
//!
//! The error itself is [`crate::kinematics::pose_error`], so the CSV and the plots (which must
//! not know control) compute the same one.

use glam::{DVec2, DVec3};

use crate::kinematics::{Pose, Twist, jacobian, pose_error};

/// Feedback gains (k_x, k_y, k_psi). Holonomic: 1/s each. Kanayama: 1/s, 1/m^2, 1/m.
pub type Gains = DVec3;

/// The lecture's law for a holonomic robot.
pub fn holonomic(pose: Pose, desired: Pose, rate: DVec3, k: Gains) -> Twist {
    let e = pose_error(desired, pose);
    Twist::from_vec(jacobian(pose.psi).transpose() * (rate + k * e))
}

/// Kanayama's law for a robot without sideways motion.
pub fn nonholonomic(pose: Pose, desired: Pose, rate: DVec3, k: Gains) -> Twist {
    let e = pose_error(desired, pose);
    let (s, c) = pose.psi.sin_cos();
    let eb = DVec2::new(c * e.x + s * e.y, -s * e.x + c * e.y);
    // Forward speed of the reference along its own heading (negative when it backs up).
    let (sd, cd) = desired.psi.sin_cos();
    let vd = cd * rate.x + sd * rate.y;
    Twist::new(
        vd * e.z.cos() + k.x * eb.x,
        0.0,
        rate.z + vd * (k.y * eb.y + k.z * e.z.sin()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_loop_is_the_lectures_inverse_kinematics() {
        // zeta = inv(J(psi)) eta_d_dot, K = 0.
        let pose = Pose::new(0.5, 0.5, std::f64::consts::FRAC_PI_4);
        let rate = DVec3::new(0.2, 0.1, 0.1);
        let z = holonomic(pose, Pose::new(9.0, 9.0, 3.0), rate, Gains::ZERO);
        let back = jacobian(pose.psi) * z.to_vec();
        assert!((back - rate).length() < 1e-15);
    }

    #[test]
    fn feedback_pulls_towards_the_reference() {
        // Robot at the origin heading +x, reference 1 m ahead and 1 m to the left, standing.
        let z = holonomic(
            Pose::default(),
            Pose::new(1.0, 1.0, 0.0),
            DVec3::ZERO,
            Gains::new(0.5, 0.5, 0.5),
        );
        assert_eq!((z.u, z.v, z.r), (0.5, 0.5, 0.0));
        let z = nonholonomic(
            Pose::default(),
            Pose::new(0.0, 1.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            Gains::new(1.0, 2.0, 3.0),
        );
        // v_d = 1, e_body = (0, 1), e_psi = 0: u = 1, r = 1 * (2 * 1) = 2 (turn left towards it).
        assert!((z.u - 1.0).abs() < 1e-15 && (z.r - 2.0).abs() < 1e-15 && z.v == 0.0);
    }
}
