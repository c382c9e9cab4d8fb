//! Motor sizing as the paper does it: the wheels' angular acceleration to reach a speed in a
//! given time, the torque to do it, the rolling resistance and the power at top speed.
//!
//! The paper's torque formula T = M r^2 (alpha_l + alpha_r) / 8 + m r^2 alpha / 2 is printed with
//! the masses entered as weights in newtons (M = 15 kg written as 147.15 N), which gives its
//! 0.655 N m. Dimensionally the formula wants kilograms; both values are reported:
//! `torque_paper_nm` (weights, reproduces the paper) and `torque_nm` (masses, SI).

use serde::Serialize;

pub const G: f64 = 9.81;

/// What to size for. Speeds at the motor (the paper's 62.8 rad/s); the wheel turns at
/// speed / gear ratio.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SizingInput {
    pub body_mass_kg: f64,
    pub wheel_mass_kg: f64,
    pub wheel_radius_m: f64,
    pub rolling_coefficient: f64,
    pub speed_to_reach_rad_s: f64,
    pub time_to_reach_s: f64,
    pub gear_ratio: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Sizing {
    pub alpha_left_rad_s2: f64,
    pub alpha_right_rad_s2: f64,
    /// The paper's number: masses entered as weights (N).
    pub torque_paper_nm: f64,
    /// The same formula with masses in kg.
    pub torque_nm: f64,
    pub rolling_resistance_n: f64,
    pub top_speed_m_s: f64,
    pub power_w: f64,
}

impl SizingInput {
    pub fn size(&self) -> Sizing {
        let alpha = self.speed_to_reach_rad_s / self.time_to_reach_s;
        let r2 = self.wheel_radius_m * self.wheel_radius_m;
        let torque =
            |body: f64, wheel: f64| body * r2 * (alpha + alpha) / 8.0 + wheel * r2 * alpha / 2.0;
        let f = self.rolling_coefficient * self.body_mass_kg * G;
        // v = r / (2 eta) (w_l + w_r), the paper's eq. 16.
        let v = self.wheel_radius_m / (2.0 * self.gear_ratio) * (2.0 * self.speed_to_reach_rad_s);
        Sizing {
            alpha_left_rad_s2: alpha,
            alpha_right_rad_s2: alpha,
            torque_paper_nm: torque(self.body_mass_kg * G, self.wheel_mass_kg * G),
            torque_nm: torque(self.body_mass_kg, self.wheel_mass_kg),
            rolling_resistance_n: f,
            top_speed_m_s: v,
            power_w: f * v,
        }
    }
}

impl Sizing {
    pub fn describe(&self) -> String {
        format!(
            "motor sizing: wheel acceleration {:.3} rad/s^2 each; torque {:.3} N m as the paper computes it (masses as weights in N), {:.4} N m with masses in kg; rolling resistance {:.3} N; top speed {:.4} m/s; power {:.3} W",
            self.alpha_left_rad_s2,
            self.torque_paper_nm,
            self.torque_nm,
            self.rolling_resistance_n,
            self.top_speed_m_s,
            self.power_w
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    // 6.28 rad/s^2 is the paper's printed acceleration (62.8 rad/s in 10 s), not 2 pi.
    #[allow(clippy::approx_constant)]
    fn the_papers_numbers() {
        // M = 15 kg, m = 1 kg, r = 0.05 m, C_r = 0.02, 62.8 rad/s in 10 s, gear 15.
        let s = SizingInput {
            body_mass_kg: 15.0,
            wheel_mass_kg: 1.0,
            wheel_radius_m: 0.05,
            rolling_coefficient: 0.02,
            speed_to_reach_rad_s: 62.8,
            time_to_reach_s: 10.0,
            gear_ratio: 15.0,
        }
        .size();
        assert!((s.alpha_left_rad_s2 - 6.28).abs() < 1e-12);
        // 1/8 147.15 0.05^2 (6.28 + 6.28) + 1/2 9.81 0.05^2 6.28 = 0.57756 + 0.07701 = 0.655 N m.
        assert!(
            (s.torque_paper_nm - 0.65457).abs() < 1e-4,
            "{}",
            s.torque_paper_nm
        );
        assert!((s.torque_paper_nm - 0.655).abs() < 5e-4);
        assert!((s.torque_nm - s.torque_paper_nm / G).abs() < 1e-12);
        // F = 0.02 x 15 x 9.81 = 2.943 N; v = 0.05 / 30 x 125.6 = 0.2093 m/s; P = 0.616 W.
        assert!((s.rolling_resistance_n - 2.943).abs() < 1e-12);
        assert!((s.top_speed_m_s - 0.209333).abs() < 1e-5);
        assert!((s.power_w - 0.616).abs() < 5e-4, "{}", s.power_w);
    }
}
