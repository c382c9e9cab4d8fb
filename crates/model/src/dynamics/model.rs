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
    pub fn rk4_step(&self, state: (f64, f64), ul: f64, ur: f64, h: f64) -> (f64, f64) {
        self.rk4_step_with_integral(state, ul, ur, h).0
    }

    /// [`Params::rk4_step`] that also returns the integrals of `v` and `w` over the step
    /// (m and rad), by the same RK4 stages: the integral is a third state whose rate is the
    /// state itself, so it costs no extra rate evaluations and has RK4's accuracy (exact for a
    /// state that is a cubic in time). Encoders count this integral; the state at the step's
    /// end is the same as [`Params::rk4_step`]'s.
    pub fn rk4_step_with_integral(
        &self,
        (v, w): (f64, f64),
        ul: f64,
        ur: f64,
        h: f64,
    ) -> ((f64, f64), (f64, f64)) {
        let (k1v, k1w) = self.rates(v, w, ul, ur);
        let (v2, w2) = (v + 0.5 * h * k1v, w + 0.5 * h * k1w);
        let (k2v, k2w) = self.rates(v2, w2, ul, ur);
        let (v3, w3) = (v + 0.5 * h * k2v, w + 0.5 * h * k2w);
        let (k3v, k3w) = self.rates(v3, w3, ul, ur);
        let (v4, w4) = (v + h * k3v, w + h * k3w);
        let (k4v, k4w) = self.rates(v4, w4, ul, ur);
        (
            (
                v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
                w + h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w),
            ),
            (
                h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4),
                h / 6.0 * (w + 2.0 * w2 + 2.0 * w3 + w4),
            ),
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
    let s = simulate_with_means(p, (v0, w0), ts, ul, ur);
    (s.v, s.w)
}

/// What [`simulate_with_means`] returns: the states at the sample times and their means over
/// each sample interval.
#[derive(Clone, Debug, PartialEq)]
pub struct Sampled {
    /// Speed (m/s) at each sample time; the first is the initial state.
    pub v: Vec<f64>,
    /// Yaw rate (rad/s) at each sample time.
    pub w: Vec<f64>,
    /// Mean speed (m/s) over the interval from sample `k` to `k + 1`: one fewer than `v`.
    pub v_mean: Vec<f64>,
    /// Mean yaw rate (rad/s) over the interval from sample `k` to `k + 1`.
    pub w_mean: Vec<f64>,
}

/// [`simulate`] that also returns the mean of `v` and `w` over every sample interval (from
/// [`Params::rk4_step_with_integral`]): what an encoder sampled every `ts` sees, as the count
/// difference over an interval is the integral of the wheel speed over it.
pub fn simulate_with_means(
    p: &Params,
    (v0, w0): (f64, f64),
    ts: f64,
    ul: &[f64],
    ur: &[f64],
) -> Sampled {
    let n = ul.len().min(ur.len());
    let mut out = Sampled {
        v: Vec::with_capacity(n),
        w: Vec::with_capacity(n),
        v_mean: Vec::with_capacity(n.saturating_sub(1)),
        w_mean: Vec::with_capacity(n.saturating_sub(1)),
    };
    if n == 0 {
        return out;
    }
    let h = ts / SUBSTEPS as f64;
    let mut state = (v0, w0);
    out.v.push(state.0);
    out.w.push(state.1);
    for k in 0..n - 1 {
        let (mut iv, mut iw) = (0.0, 0.0);
        for _ in 0..SUBSTEPS {
            let (next, (dv, dw)) = p.rk4_step_with_integral(state, ul[k], ur[k], h);
            state = next;
            iv += dv;
            iw += dw;
        }
        out.v.push(state.0);
        out.w.push(state.1);
        out.v_mean.push(iv / ts);
        out.w_mean.push(iw / ts);
    }
    out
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

    #[test]
    fn interval_means_match_first_order_closed_form() {
        // v = a (1 - e^(p2 t)) has the mean a (1 - (e^(p2 t1) - e^(p2 t0)) / (p2 ts)) over
        // [t0, t1]; likewise w. RK4 error: measured 1.8e-9 at most (w over the first interval).
        let p = Params([0.0, -3.0, 0.004, 0.0, -4.0, 0.06]);
        let (ul, ur) = (vec![30.0; 101], vec![50.0; 101]);
        let s = simulate_with_means(&p, (0.0, 0.0), TS, &ul, &ur);
        assert_eq!((s.v_mean.len(), s.w_mean.len()), (100, 100));
        assert_eq!(
            (s.v.clone(), s.w.clone()),
            simulate(&p, 0.0, 0.0, TS, &ul, &ur)
        );
        let mean = |gain: f64, rate: f64, k: usize| {
            let (t0, t1) = (k as f64 * TS, (k + 1) as f64 * TS);
            gain * (1.0 - ((rate * t1).exp() - (rate * t0).exp()) / (rate * TS))
        };
        for k in 0..100 {
            let v = mean(-p.0[2] * 80.0 / p.0[1], p.0[1], k);
            let w = mean(-p.0[5] * 20.0 / p.0[4], p.0[4], k);
            assert!((s.v_mean[k] - v).abs() < 1e-8, "v at {k}");
            assert!((s.w_mean[k] - w).abs() < 1e-8, "w at {k}");
        }
        // A constant rate integrates exactly: v = 1 + 20 t over h = 3 has the integral 93.
        let p = Params([0.0, 0.0, 0.5, 0.0, 0.0, 0.25]);
        let (_, (iv, iw)) = p.rk4_step_with_integral((1.0, -1.0), 10.0, 30.0, 3.0);
        assert_eq!((iv, iw), (93.0, 19.5));
        assert!(
            simulate_with_means(&p, (0.0, 0.0), TS, &[1.0], &[1.0])
                .v_mean
                .is_empty()
        );
    }
}
