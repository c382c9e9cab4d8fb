//! The assignment's grey-box PWM-to-velocity model and its integration.
//!
//! The model has the body speeds as states, `v` (m/s) and `w` (rad/s), and the left and right
//! motor PWM duty cycles `u_l`, `u_r` (in percent) as inputs:
//!
//! ```text
//! v_dot = p1 w^2 + p2 v   + p3 (u_l + u_r)
//! w_dot = p4 v w + p5 w   + p6 (u_r - u_l)
//! ```
//!
//! with the units of [`Params::UNITS`]. [`Params::rk4_step`] is the one integrator of the model:
//! the scenario's PWM segments take one step per simulation step, [`simulate`] takes
//! [`SUBSTEPS`] per sample interval.
//!
//! This module must not know where inputs come from or where states go: no encoders, filters,
//! fitting, scenarios, files or printing.

/// Model parameters `p1..p6` (index 0..5) of
/// `v_dot = p1 w^2 + p2 v + p3 (u_l + u_r)`,
/// `w_dot = p4 v w + p5 w + p6 (u_r - u_l)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params(pub [f64; 6]);

impl Params {
    /// Units of `p1..p6`; PWM is in percent.
    pub const UNITS: [&'static str; 6] =
        ["m/rad", "1/s", "m/(PWM s^2)", "1/m", "1/s", "rad/(PWM s^2)"];

    /// State derivatives `(v_dot, w_dot)` at speed `v` (m/s), yaw rate `w`
    /// (rad/s) and PWM inputs `ul`, `ur` (percent).
    pub fn rates(&self, v: f64, w: f64, ul: f64, ur: f64) -> (f64, f64) {
        let p = &self.0;
        (
            p[0] * w * w + p[1] * v + p[2] * (ul + ur),
            p[3] * v * w + p[4] * w + p[5] * (ur - ul),
        )
    }

    /// One classical RK4 step of length `h` (s) from `(v, w)` with the PWM inputs `ul`, `ur`
    /// held over the step; returns the state at the step's end. A non-finite result is
    /// returned as it is.
    pub fn rk4_step(&self, (v, w): (f64, f64), ul: f64, ur: f64, h: f64) -> (f64, f64) {
        let (k1v, k1w) = self.rates(v, w, ul, ur);
        let (k2v, k2w) = self.rates(v + 0.5 * h * k1v, w + 0.5 * h * k1w, ul, ur);
        let (k3v, k3w) = self.rates(v + 0.5 * h * k2v, w + 0.5 * h * k2w, ul, ur);
        let (k4v, k4w) = self.rates(v + h * k3v, w + h * k3w, ul, ur);
        (
            v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
            w + h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w),
        )
    }
}

/// Number of [`Params::rk4_step`]s per sample interval in [`simulate`].
pub const SUBSTEPS: usize = 4;

/// Simulate with inputs held over each sample (zero-order hold), classical
/// RK4 with [`SUBSTEPS`] substeps per sample; returns (v, w) at every sample
/// time (the first is the initial state).
///
/// The record length is `min(ul.len(), ur.len())`; input `k` drives the
/// interval from sample `k` to sample `k + 1`, so the last input only
/// matters for a longer record. An unstable parameter set may produce
/// non-finite values; they are returned as they are.
pub fn simulate(
    p: &Params,
    v0: f64,
    w0: f64,
    ts: f64,
    ul: &[f64],
    ur: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let n = ul.len().min(ur.len());
    let mut vs = Vec::with_capacity(n);
    let mut ws = Vec::with_capacity(n);
    if n == 0 {
        return (vs, ws);
    }
    let h = ts / SUBSTEPS as f64;
    let mut state = (v0, w0);
    vs.push(state.0);
    ws.push(state.1);
    for k in 0..n - 1 {
        for _ in 0..SUBSTEPS {
            state = p.rk4_step(state, ul[k], ur[k], h);
        }
        vs.push(state.0);
        ws.push(state.1);
    }
    (vs, ws)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::fixtures::TS;

    #[test]
    fn rates_hand_numbers() {
        let p = Params([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        // v_dot = 1*4 + 2*0.5 + 3*(10+30) = 125; w_dot = 4*1 + 5*2 + 6*20 = 134
        assert_eq!(p.rates(0.5, 2.0, 10.0, 30.0), (125.0, 134.0));
    }

    #[test]
    fn rk4_step_hand_numbers() {
        // Only the input gains: constant rates 0.5 * 40 = 20 and 0.25 * 20 = 5, integrated
        // exactly: v = 1 + 20 h, w = -1 + 5 h with h = 3 (h / 6 = 0.5, no rounding).
        let p = Params([0.0, 0.0, 0.5, 0.0, 0.0, 0.25]);
        assert_eq!(p.rk4_step((1.0, -1.0), 10.0, 30.0, 3.0), (61.0, 14.0));
        // A pure decay v_dot = -v over h: RK4's 1 - h + h^2/2 - h^3/6 + h^4/24.
        let p = Params([0.0, -1.0, 0.0, 0.0, -1.0, 0.0]);
        let h: f64 = 0.1;
        let g = 1.0 - h + h * h / 2.0 - h.powi(3) / 6.0 + h.powi(4) / 24.0;
        let (v, w) = p.rk4_step((2.0, 3.0), 0.0, 0.0, h);
        assert!((v - 2.0 * g).abs() < 1e-14 && (w - 3.0 * g).abs() < 1e-14);
    }

    #[test]
    fn simulate_matches_first_order_closed_form() {
        // p1 = p4 = 0: two decoupled first-order lags from rest.
        let p = Params([0.0, -3.0, 0.004, 0.0, -4.0, 0.06]);
        let (ul, ur) = (vec![30.0; 101], vec![50.0; 101]);
        let (v, w) = simulate(&p, 0.0, 0.0, TS, &ul, &ur);
        assert_eq!(v.len(), 101);
        assert_eq!((v[0], w[0]), (0.0, 0.0));
        for k in 0..101 {
            let t = k as f64 * TS;
            let v_exact = -p.0[2] * 80.0 / p.0[1] * (1.0 - (p.0[1] * t).exp());
            let w_exact = -p.0[5] * 20.0 / p.0[4] * (1.0 - (p.0[4] * t).exp());
            assert!((v[k] - v_exact).abs() < 1e-8, "v at {k}");
            assert!((w[k] - w_exact).abs() < 1e-8, "w at {k}");
        }
        // Zero-order hold: the input of the last sample is never used, and
        // a step at sample k first shows at sample k + 1.
        let mut ul2 = ul.clone();
        ul2[100] = -1e6;
        ul2[50] = 90.0;
        let (v2, _) = simulate(&p, 0.0, 0.0, TS, &ul2, &ur);
        assert_eq!(v2[..=50], v[..=50]);
        assert!(v2[51] > v[51]);
        assert_eq!(simulate(&p, 0.0, 0.0, TS, &[], &[]), (vec![], vec![]));
    }
}
