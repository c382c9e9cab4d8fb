//! One step of eta_dot = J(psi) zeta with the twist held constant over the step.

use super::{Pose, Twist, pose_rate};

/// How a step is integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// eta(k+1) = eta(k) + dt J(psi_k) zeta_k: the lecture's MATLAB loop, step for step.
    #[default]
    Euler,
    /// Classical fourth-order Runge-Kutta on the pose with the twist held over the step.
    Rk4,
    /// The closed-form arc of a constant twist: exact for piecewise-constant inputs.
    Exact,
}

impl Integrator {
    pub fn name(self) -> &'static str {
        match self {
            Self::Euler => "euler",
            Self::Rk4 => "rk4",
            Self::Exact => "exact",
        }
    }

    pub fn step(self, pose: Pose, twist: Twist, dt: f64) -> Pose {
        match self {
            Self::Euler => Pose::from_vec(pose.to_vec() + dt * pose_rate(pose, twist)),
            Self::Rk4 => {
                let at = |p: glam::DVec3| pose_rate(Pose::from_vec(p), twist);
                let p0 = pose.to_vec();
                let k1 = at(p0);
                let k2 = at(p0 + 0.5 * dt * k1);
                let k3 = at(p0 + 0.5 * dt * k2);
                let k4 = at(p0 + dt * k3);
                Pose::from_vec(p0 + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4))
            }
            Self::Exact => exact_arc(pose, twist, dt),
        }
    }
}

/// The pose after moving with constant body twist for `dt`.
///
/// With psi(t) = psi0 + r t, the world velocity integrates to
/// dx = dt [u (c S - s C) - v (s S + c C)], dy = dt [u (s S + c C) + v (c S - s C)], where
/// c, s = cos, sin psi0, S = sin(h)/h and C = (1 - cos h)/h for h = r dt. S and C are taken
/// from their series near h = 0, so a straight line and a slight curve are both exact to
/// round-off.
pub fn exact_arc(pose: Pose, twist: Twist, dt: f64) -> Pose {
    let h = twist.r * dt;
    let (s_h, c_h) = if h.abs() < 1e-4 {
        let h2 = h * h;
        (1.0 - h2 / 6.0 + h2 * h2 / 120.0, h / 2.0 - h * h2 / 24.0)
    } else {
        (h.sin() / h, (1.0 - h.cos()) / h)
    };
    let (s, c) = pose.psi.sin_cos();
    // Rotation of the body-frame displacement dt (u S - v C, u C + v S) into the world.
    let bx = dt * (twist.u * s_h - twist.v * c_h);
    let by = dt * (twist.u * c_h + twist.v * s_h);
    Pose::new(
        pose.x + c * bx - s * by,
        pose.y + s * bx + c * by,
        pose.psi + h,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(integrator: Integrator, twist: Twist, dt: f64, total: f64) -> Pose {
        let n = (total / dt).round() as usize;
        let mut p = Pose::new(0.5, 0.5, std::f64::consts::FRAC_PI_4);
        for _ in 0..n {
            p = integrator.step(p, twist, dt);
        }
        p
    }

    fn err(a: Pose, b: Pose) -> f64 {
        (a.to_vec() - b.to_vec()).length()
    }

    #[test]
    fn exact_arc_is_the_circle() {
        // u = 0.3, r = 0.2 from the origin heading +x: a circle of radius 1.5 about (0, 1.5).
        // After a quarter turn (t = pi/2 / 0.2) the robot is at (1.5, 1.5) heading +y.
        let t = std::f64::consts::FRAC_PI_2 / 0.2;
        let p = exact_arc(Pose::default(), Twist::new(0.3, 0.0, 0.2), t);
        assert!(
            (p.x - 1.5).abs() < 1e-12 && (p.y - 1.5).abs() < 1e-12,
            "{p:?}"
        );
        assert!((p.psi - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        // The same arc in many small steps lands on the same point.
        let q = run(Integrator::Exact, Twist::new(0.3, 0.0, 0.2), t / 1000.0, t);
        let p0 = exact_arc(
            Pose::new(0.5, 0.5, std::f64::consts::FRAC_PI_4),
            Twist::new(0.3, 0.0, 0.2),
            t,
        );
        assert!(err(p0, q) < 1e-12);
        // Lateral velocity: v = 0.3 with no turn moves the robot to its left.
        let s = exact_arc(Pose::default(), Twist::new(0.0, 0.3, 0.0), 2.0);
        assert!((s.y - 0.6).abs() < 1e-15 && s.x.abs() < 1e-15);
        // Series branch and trig branch agree where they meet.
        let a = exact_arc(Pose::new(0.0, 0.0, 0.3), Twist::new(1.0, 0.4, 0.99e-4), 1.0);
        let b = exact_arc(Pose::new(0.0, 0.0, 0.3), Twist::new(1.0, 0.4, 1.01e-4), 1.0);
        assert!(err(a, b) < 1e-5);
    }

    #[test]
    fn euler_is_first_order_and_rk4_fourth_order() {
        let twist = Twist::new(0.3, 0.1, 0.2);
        let total = 12.8; // a whole number of every step below
        let reference = exact_arc(
            Pose::new(0.5, 0.5, std::f64::consts::FRAC_PI_4),
            twist,
            total,
        );
        // Halving dt halves Euler's error and divides RK4's by 16. RK4 gets larger steps so its
        // error (about 1e-9 at dt = 0.1) stays far above round-off.
        let order = |integ: Integrator, dts: [f64; 4]| -> Vec<f64> {
            let e: Vec<f64> = dts
                .iter()
                .map(|&dt| err(run(integ, twist, dt, total), reference))
                .collect();
            e.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
        };
        for p in order(Integrator::Euler, [0.1, 0.05, 0.025, 0.0125]) {
            assert!((p - 1.0).abs() < 0.1, "Euler order {p}");
        }
        for p in order(Integrator::Rk4, [0.8, 0.4, 0.2, 0.1]) {
            assert!((p - 4.0).abs() < 0.2, "RK4 order {p}");
        }
        // Exact stays at round-off whatever the step.
        assert!(err(run(Integrator::Exact, twist, 0.1, total), reference) < 1e-12);
    }
}
