//! Grey-box system identification of a differential-drive mobile robot's
//! longitudinal and yaw dynamics from wheel-encoder records.
//!
//! The model (from the navigation assignment) has the body speeds as states,
//! `v` (m/s) and `w` (rad/s), and the left and right motor PWM duty cycles
//! `u_l`, `u_r` (in percent) as inputs:
//!
//! ```text
//! v_dot = p1 w^2 + p2 v   + p3 (u_l + u_r)
//! w_dot = p4 v w + p5 w   + p6 (u_r - u_l)
//! ```
//!
//! with the units of [`Params::UNITS`]. This module provides the pieces of
//! the identification pipeline:
//!
//! * encoder processing as the assignment does it ([`wheel_speeds`],
//!   [`body_speeds`]) and its filters ([`median_filter`] = MATLAB `medfilt1`,
//!   [`moving_average`] = zero-padded trailing `tsmovavg 's'`);
//! * the model and its zero-order-hold RK4 simulation ([`Params::rates`],
//!   [`simulate`]);
//! * output-error fitting of `p1..p6` and the initial state with
//!   Levenberg-Marquardt ([`identify`]) and MATLAB `compare`'s fit measure
//!   ([`fit_percent`]);
//! * a synthetic encoder record for tests and demos ([`synthesize`]).
//!
//! # Filters and lag
//!
//! The assignment's trailing moving average of `n` samples delays `v` and
//! `w` by `(n - 1) / 2` samples (5.5 samples, 0.165 s, for `n = 12`), which
//! the model cannot represent: fitted against the raw PWM it shows up as
//! slower lags and lower gains (about +35 % on `p2`, -33 % on `p3`, +43 % on
//! `p5`, -40 % on `p6` on the synthetic record of the tests). Passing the
//! PWM inputs through the same filters before [`identify`] keeps input and
//! output aligned (exactly so for the linear part of the model) and brings
//! these four within about 6 %. What remains is that the forward-difference
//! encoder speed of [`wheel_speeds`] leads its sample by `ts / 2`, which
//! makes the fitted lags a few percent too fast.
//!
//! It is pure math: no file I/O, no printing, no global state. The
//! defaults used in the tests and examples are 540 ticks per wheel
//! revolution, wheel radius `r = 0.05` m, track width `L = 0.13` m, sample
//! time `ts = 0.03` s and 750 samples.

use std::cell::Cell;

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, storage::Owned};
use rand::{Rng, SeedableRng, rngs::StdRng};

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
}

/// Number of classical RK4 steps per sample interval in [`simulate`].
const RK4_SUBSTEPS: usize = 4;

/// Simulate with inputs held over each sample (zero-order hold), classical
/// RK4 with 4 substeps per sample; returns (v, w) at every sample time (the
/// first is the initial state).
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
    let h = ts / RK4_SUBSTEPS as f64;
    let (mut v, mut w) = (v0, w0);
    vs.push(v);
    ws.push(w);
    for k in 0..n - 1 {
        let (a, b) = (ul[k], ur[k]);
        for _ in 0..RK4_SUBSTEPS {
            let (k1v, k1w) = p.rates(v, w, a, b);
            let (k2v, k2w) = p.rates(v + 0.5 * h * k1v, w + 0.5 * h * k1w, a, b);
            let (k3v, k3w) = p.rates(v + 0.5 * h * k2v, w + 0.5 * h * k2w, a, b);
            let (k4v, k4w) = p.rates(v + h * k3v, w + h * k3w, a, b);
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            w += h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
        }
        vs.push(v);
        ws.push(w);
    }
    (vs, ws)
}

/// Encoder processing as the assignment: wheel `speed_i = (count[i+1]-count[i])
/// / ts / ticks_per_rev * 2 pi`, the last sample repeats the previous; then
/// `v = r (wR + wL)/2`, `w = r (wR - wL)/L` ([`body_speeds`]).
///
/// Returns wheel speeds in rad/s, one per count. A single count gives a
/// speed of 0; no counts give an empty vector.
pub fn wheel_speeds(counts: &[f64], ts: f64, ticks_per_rev: f64) -> Vec<f64> {
    let n = counts.len();
    if n < 2 {
        return vec![0.0; n];
    }
    let scale = std::f64::consts::TAU / (ts * ticks_per_rev);
    let mut out: Vec<f64> = counts.windows(2).map(|c| (c[1] - c[0]) * scale).collect();
    out.push(out[n - 2]);
    out
}

/// Body speeds from wheel speeds (rad/s): `v = r (wR + wL) / 2` (m/s) and
/// `w = r (wR - wL) / L` (rad/s) with wheel radius `r` and track width `l`
/// (m). The output length is the shorter of the two inputs.
pub fn body_speeds(wl: &[f64], wr: &[f64], r: f64, l: f64) -> (Vec<f64>, Vec<f64>) {
    wl.iter()
        .zip(wr)
        .map(|(&a, &b)| (r * (b + a) / 2.0, r * (b - a) / l))
        .unzip()
}

/// Median of a non-empty scratch buffer (reordered in place); the mean of
/// the two middle values for an even count.
fn median_in_place(buf: &mut [f64]) -> f64 {
    buf.sort_by(f64::total_cmp);
    let m = buf.len();
    if m % 2 == 1 {
        buf[m / 2]
    } else {
        0.5 * (buf[m / 2 - 1] + buf[m / 2])
    }
}

/// MATLAB medfilt1 with window n (odd or even as medfilt1 does), zero-padded
/// at both ends; n <= 1 returns the input.
///
/// For odd `n`, `y[k] = median(x[k-(n-1)/2 ..= k+(n-1)/2])`; for even `n`,
/// `y[k] = median(x[k-n/2 ..= k+n/2-1])`, samples outside the record being 0.
pub fn median_filter(x: &[f64], n: usize) -> Vec<f64> {
    if n <= 1 {
        return x.to_vec();
    }
    let before = if n % 2 == 1 { (n - 1) / 2 } else { n / 2 };
    let len = x.len() as isize;
    let mut buf = vec![0.0; n];
    (0..len)
        .map(|k| {
            for (j, slot) in buf.iter_mut().enumerate() {
                let i = k - before as isize + j as isize;
                *slot = if (0..len).contains(&i) {
                    x[i as usize]
                } else {
                    0.0
                };
            }
            median_in_place(&mut buf)
        })
        .collect()
}

/// Trailing simple moving average over n samples with the record start padded
/// with zeros (the assignment prepends n-1 zeros before tsmovavg 's'); n <= 1
/// returns the input.
///
/// `y[k] = (x[k-n+1] + ... + x[k]) / n` with `x[i] = 0` for `i < 0`; the
/// output has the input's length.
pub fn moving_average(x: &[f64], n: usize) -> Vec<f64> {
    if n <= 1 {
        return x.to_vec();
    }
    // Direct window sums: no running-sum drift, and n is small in practice.
    (0..x.len())
        .map(|k| x[(k + 1).saturating_sub(n)..=k].iter().sum::<f64>() / n as f64)
        .collect()
}

/// MATLAB compare's fit: 100 (1 - |y - y_hat| / |y - mean(y)|) with 2-norms.
///
/// Uses the common length of the two series. A constant `y` gives 100 when
/// `y_hat` matches it exactly and negative infinity otherwise; an empty
/// record gives NaN.
pub fn fit_percent(y: &[f64], y_hat: &[f64]) -> f64 {
    let n = y.len().min(y_hat.len());
    if n == 0 {
        return f64::NAN;
    }
    let y = &y[..n];
    let mean = y.iter().sum::<f64>() / n as f64;
    let err = y
        .iter()
        .zip(y_hat)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    let spread = y
        .iter()
        .map(|a| (a - mean) * (a - mean))
        .sum::<f64>()
        .sqrt();
    if spread == 0.0 {
        return if err == 0.0 { 100.0 } else { f64::NEG_INFINITY };
    }
    100.0 * (1.0 - err / spread)
}

/// Minimum record length accepted by [`identify`].
pub const MIN_SAMPLES: usize = 20;

/// Why [`identify`] refused a record or could not fit it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentifyError {
    /// Fewer samples than [`MIN_SAMPLES`].
    #[error("too few samples: {got}, need at least {needed}")]
    TooFewSamples { got: usize, needed: usize },
    /// The four series do not have the same length.
    #[error("length mismatch: {series} has {got} samples but v has {expected}")]
    LengthMismatch {
        series: &'static str,
        got: usize,
        expected: usize,
    },
    /// A NaN or infinity in one of the series.
    #[error("non-finite value in {series} at sample {index}")]
    NonFinite { series: &'static str, index: usize },
    /// The sample time is not a finite positive number.
    #[error("sample time must be finite and positive, got {0}")]
    BadSampleTime(f64),
    /// Both PWM inputs keep one value over the whole record.
    #[error("the PWM inputs are constant: p1..p6 cannot be told apart (step the inputs)")]
    ConstantInputs,
    /// `u_l + u_r` is zero over the whole record.
    #[error(
        "u_l + u_r is zero over the whole record: p3 is not identifiable \
         (drive forwards or backwards in part of the record)"
    )]
    NoCommonInput,
    /// `u_r - u_l` is zero over the whole record.
    #[error(
        "u_r - u_l is zero over the whole record: p6 is not identifiable, \
         nor are p4 and p1, which need w != 0 (turn in part of the record)"
    )]
    NoDifferentialInput,
    /// An output does not vary, so it cannot be normalised or fitted.
    #[error("output {series} is constant over the whole record: nothing to fit")]
    ConstantOutput { series: &'static str },
    /// The optimiser ended on parameters whose simulation is not finite.
    #[error("identification failed: the fitted model diverges ({termination})")]
    Diverged { termination: String },
}

/// Result of [`identify`].
#[derive(Clone, Debug)]
pub struct Fit {
    /// Fitted `p1..p6`.
    pub params: Params,
    /// Fitted initial speed (m/s).
    pub v0: f64,
    /// Fitted initial yaw rate (rad/s).
    pub w0: f64,
    /// [`fit_percent`] of the simulated `v` against the data.
    pub fit_v: f64,
    /// [`fit_percent`] of the simulated `w` against the data.
    pub fit_w: f64,
    /// Levenberg-Marquardt iterations (Jacobian evaluations).
    pub iterations: usize,
    /// Residual evaluations counted by the optimiser (the initial one and
    /// one per trial step; the 8 extra simulations of each forward-difference
    /// Jacobian are not included).
    pub evaluations: usize,
    /// The optimiser's termination reason, `Debug`-formatted (for example
    /// `Converged { ftol: true, xtol: false }`).
    pub termination: String,
    /// Simulated `v` of the fitted model from the fitted initial state.
    pub v_hat: Vec<f64>,
    /// Simulated `w` of the fitted model from the fitted initial state.
    pub w_hat: Vec<f64>,
}

/// Residual substituted for a non-finite simulated sample, so that a step
/// into an unstable region is rejected instead of aborting the fit.
const DIVERGED_RESIDUAL: f64 = 1e10;

/// Output-error problem for Levenberg-Marquardt; the parameter vector is
/// `(p1, .., p6, v0, w0)`.
struct OutputError<'a> {
    v: &'a [f64],
    w: &'a [f64],
    ul: &'a [f64],
    ur: &'a [f64],
    ts: f64,
    inv_std_v: f64,
    inv_std_w: f64,
    x: DVector<f64>,
    r: DVector<f64>,
    jacobians: Cell<usize>,
}

impl OutputError<'_> {
    fn residuals_at(&self, x: &DVector<f64>) -> DVector<f64> {
        let p = Params([x[0], x[1], x[2], x[3], x[4], x[5]]);
        let (vh, wh) = simulate(&p, x[6], x[7], self.ts, self.ul, self.ur);
        let n = self.v.len();
        let mut r = DVector::zeros(2 * n);
        for k in 0..n {
            r[k] = (vh[k] - self.v[k]) * self.inv_std_v;
            r[n + k] = (wh[k] - self.w[k]) * self.inv_std_w;
        }
        r.apply(|e| {
            if !e.is_finite() {
                *e = DIVERGED_RESIDUAL;
            }
        });
        r
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for OutputError<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x.copy_from(x);
        self.r = self.residuals_at(x);
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        Some(self.r.clone())
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        self.jacobians.set(self.jacobians.get() + 1);
        let np = self.x.len();
        let mut jac = DMatrix::zeros(self.r.len(), np);
        let sqrt_eps = f64::EPSILON.sqrt();
        for j in 0..np {
            let h = sqrt_eps * self.x[j].abs().max(1e-3);
            let mut xp = self.x.clone();
            xp[j] += h;
            let step = xp[j] - self.x[j]; // the step actually representable
            let rp = self.residuals_at(&xp);
            jac.set_column(j, &((rp - &self.r) / step));
        }
        Some(jac)
    }
}

fn check_finite(series: &'static str, x: &[f64]) -> Result<(), IdentifyError> {
    match x.iter().position(|e| !e.is_finite()) {
        Some(index) => Err(IdentifyError::NonFinite { series, index }),
        None => Ok(()),
    }
}

/// Population standard deviation.
fn std_dev(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    (x.iter().map(|e| (e - mean) * (e - mean)).sum::<f64>() / n).sqrt()
}

/// Whether all values equal the first one up to rounding.
fn is_constant(x: &[f64]) -> bool {
    let scale = x.iter().fold(1.0_f64, |m, e| m.max(e.abs()));
    x.iter().all(|e| (e - x[0]).abs() <= 1e-12 * scale)
}

/// Whether all values are zero up to rounding of PWM percentages.
fn is_zero(x: &[f64]) -> bool {
    x.iter().all(|e| e.abs() <= 1e-12)
}

/// Least squares `a x = b` for a tall matrix; `None` if not finite.
fn lstsq(a: DMatrix<f64>, b: DVector<f64>) -> Option<DVector<f64>> {
    let x = a.svd(true, true).solve(&b, 1e-12).ok()?;
    x.iter().all(|e| e.is_finite()).then_some(x)
}

/// Starting parameters from the one-step derivative equations.
///
/// The finite difference `(y[k+1] - y[k]) / ts` over each sample interval is
/// regressed on the regressors at the interval's midpoint
/// (`(y[k] + y[k+1]) / 2`) with that interval's (held) input:
/// `[w^2, v, u_l + u_r]` for `v_dot` and `[v w, w, u_r - u_l]` for `w_dot`.
/// Where an equation's regression gives a finite, stable decay rate
/// (`p2 < 0`, resp. `p5 < 0`) its three values are the start; otherwise that
/// equation starts from the documented `p1 = 0, p2 = -1` (`p4 = 0, p5 = -1`)
/// with only the input gain `p3` (`p6`) fitted by least squares.
fn initial_params(v: &[f64], w: &[f64], ul: &[f64], ur: &[f64], ts: f64) -> Params {
    let m = v.len() - 1;
    let mid = |y: &[f64], k: usize| 0.5 * (y[k] + y[k + 1]);
    let mut p = [0.0, -1.0, 0.0, 0.0, -1.0, 0.0];
    // (derivative, regressors) per equation.
    let mut equation = |y: &[f64], offset: usize, regressors: &dyn Fn(usize) -> [f64; 3]| {
        let dy = DVector::from_fn(m, |k, _| (y[k + 1] - y[k]) / ts);
        let a = DMatrix::from_fn(m, 3, |k, j| regressors(k)[j]);
        let full = lstsq(a.clone(), dy.clone()).filter(|x| x[1] < 0.0);
        if let Some(x) = full {
            p[offset..offset + 3].copy_from_slice(x.as_slice());
        } else {
            // dy - (p_a reg0 + p_b reg1) = gain * reg2 with the defaults.
            let (pa, pb) = (p[offset], p[offset + 1]);
            let rhs = DVector::from_fn(m, |k, _| dy[k] - pa * a[(k, 0)] - pb * a[(k, 1)]);
            let col = DMatrix::from_fn(m, 1, |k, _| a[(k, 2)]);
            if let Some(g) = lstsq(col, rhs) {
                p[offset + 2] = g[0];
            }
        }
    };
    equation(v, 0, &|k| {
        let (vm, wm) = (mid(v, k), mid(w, k));
        [wm * wm, vm, ul[k] + ur[k]]
    });
    equation(w, 3, &|k| {
        let (vm, wm) = (mid(v, k), mid(w, k));
        [vm * wm, wm, ur[k] - ul[k]]
    });
    Params(p)
}

/// Fit p1..p6 and (v0, w0) minimising the simulation (output) error,
/// residuals of v and w each divided by that output's standard deviation (so
/// both count equally), with Levenberg-Marquardt and a forward-difference
/// Jacobian.
///
/// Documented start: p = (0, -1, 0, 0, -1, 0) plus p3 and p6 from a
/// least-squares fit of the one-step derivative equations (a linear
/// regression of finite-difference v_dot, w_dot on the regressors, so LM
/// starts near the answer); where that regression of an equation gives a
/// stable decay rate, its other two coefficients are taken as well (see
/// the private `initial_params`). The initial state starts from the mean of
/// the first three samples.
///
/// `v` (m/s), `w` (rad/s), `ul`, `ur` (PWM percent) are sampled every `ts`
/// seconds, the inputs held between samples as in [`simulate`]. The Jacobian
/// step for each parameter `x` is `sqrt(eps) * max(|x|, 1e-3)`.
///
/// # Errors
///
/// Refuses records of different lengths, shorter than [`MIN_SAMPLES`], with
/// non-finite values or a bad `ts`, inputs that cannot excite the model
/// (see [`IdentifyError`]) and constant outputs; reports
/// [`IdentifyError::Diverged`] if the optimiser ends on an unstable model.
/// Whether the PWM inputs can tell the parameters apart: not both constant, and neither their
/// sum (p3) nor their difference (p6, and with it p1, p4) zero throughout. Check the raw record:
/// filters with a zero-padded start would make a constant input look stepped.
pub fn check_inputs(ul: &[f64], ur: &[f64]) -> Result<(), IdentifyError> {
    if is_constant(ul) && is_constant(ur) {
        return Err(IdentifyError::ConstantInputs);
    }
    let sum: Vec<f64> = ul.iter().zip(ur).map(|(a, b)| a + b).collect();
    let diff: Vec<f64> = ul.iter().zip(ur).map(|(a, b)| b - a).collect();
    if is_zero(&sum) {
        return Err(IdentifyError::NoCommonInput);
    }
    if is_zero(&diff) {
        return Err(IdentifyError::NoDifferentialInput);
    }
    Ok(())
}

pub fn identify(
    v: &[f64],
    w: &[f64],
    ul: &[f64],
    ur: &[f64],
    ts: f64,
) -> Result<Fit, IdentifyError> {
    let n = v.len();
    for (series, x) in [("w", w), ("u_l", ul), ("u_r", ur)] {
        if x.len() != n {
            return Err(IdentifyError::LengthMismatch {
                series,
                got: x.len(),
                expected: n,
            });
        }
    }
    if n < MIN_SAMPLES {
        return Err(IdentifyError::TooFewSamples {
            got: n,
            needed: MIN_SAMPLES,
        });
    }
    if !(ts.is_finite() && ts > 0.0) {
        return Err(IdentifyError::BadSampleTime(ts));
    }
    for (series, x) in [("v", v), ("w", w), ("u_l", ul), ("u_r", ur)] {
        check_finite(series, x)?;
    }
    check_inputs(ul, ur)?;
    let (std_v, std_w) = (std_dev(v), std_dev(w));
    for (series, s) in [("v", std_v), ("w", std_w)] {
        if !(s > 0.0 && s.is_finite()) {
            return Err(IdentifyError::ConstantOutput { series });
        }
    }

    let p0 = initial_params(v, w, ul, ur, ts);
    let head = n.min(3);
    let v0 = v[..head].iter().sum::<f64>() / head as f64;
    let w0 = w[..head].iter().sum::<f64>() / head as f64;
    let mut x0 = DVector::zeros(8);
    x0.as_mut_slice()[..6].copy_from_slice(&p0.0);
    x0[6] = v0;
    x0[7] = w0;

    let mut problem = OutputError {
        v,
        w,
        ul,
        ur,
        ts,
        inv_std_v: 1.0 / std_v,
        inv_std_w: 1.0 / std_w,
        x: x0.clone(),
        r: DVector::zeros(0),
        jacobians: Cell::new(0),
    };
    problem.set_params(&x0);
    let (problem, report) = LevenbergMarquardt::new()
        .with_ftol(1e-12)
        .with_xtol(1e-10)
        .with_gtol(1e-10)
        .with_patience(200)
        .minimize(problem);

    let x = &problem.x;
    let params = Params([x[0], x[1], x[2], x[3], x[4], x[5]]);
    let termination = format!("{:?}", report.termination);
    let (v_hat, w_hat) = simulate(&params, x[6], x[7], ts, ul, ur);
    if v_hat.iter().chain(&w_hat).any(|e| !e.is_finite()) {
        return Err(IdentifyError::Diverged { termination });
    }
    Ok(Fit {
        params,
        v0: x[6],
        w0: x[7],
        fit_v: fit_percent(v, &v_hat),
        fit_w: fit_percent(w, &w_hat),
        iterations: problem.jacobians.get(),
        evaluations: report.number_of_evaluations,
        termination,
        v_hat,
        w_hat,
    })
}

/// A synthetic encoder record from [`synthesize`].
#[derive(Clone, Debug, PartialEq)]
pub struct Synthetic {
    /// Sample times (s), `k * ts`.
    pub t: Vec<f64>,
    /// Left encoder counts (ticks).
    pub counts_left: Vec<f64>,
    /// Right encoder counts (ticks).
    pub counts_right: Vec<f64>,
    /// Left PWM (percent), held from each sample to the next.
    pub pwm_left: Vec<f64>,
    /// Right PWM (percent), held from each sample to the next.
    pub pwm_right: Vec<f64>,
}

/// Duration of each level of [`PWM_SCHEDULE`] (s).
pub const PWM_STEP_SECONDS: f64 = 1.5;

/// The PWM schedule of [`synthesize`]: `(left, right)` percent, each held
/// for [`PWM_STEP_SECONDS`] and repeated cyclically. It mixes common steps
/// (straight forward/backward at several speeds, a stop) with differential
/// steps (gentle and sharp turns both ways, spins on the spot), so that
/// `v`, `w` and `v w` all vary. 15 levels: 22.5 s, exactly 750 samples of
/// 0.03 s.
pub const PWM_SCHEDULE: [(f64, f64); 15] = [
    (40.0, 40.0),
    (60.0, 20.0),
    (20.0, 60.0),
    (80.0, 80.0),
    (-30.0, 50.0),
    (70.0, -20.0),
    (-40.0, -40.0),
    (-60.0, 30.0),
    (30.0, 75.0),
    (0.0, 0.0),
    (55.0, 55.0),
    (80.0, 10.0),
    (-20.0, -60.0),
    (50.0, 50.0),
    (10.0, 70.0),
];

/// One standard normal draw (Box-Muller; `rand` 0.9 itself has no normal
/// distribution).
fn standard_normal(rng: &mut StdRng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1], keeps ln finite
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A synthetic record: given params, ts, n samples, the PWM schedule
/// [`PWM_SCHEDULE`] (levels of [`PWM_STEP_SECONDS`] each, from rest),
/// simulate v, w, turn them into wheel speeds (wR = (v + w L/2)/r,
/// wL = (v - w L/2)/r), integrate to encoder counts, quantise to whole ticks
/// (floor), and add optional Gaussian noise of `noise_ticks` std to the
/// counts (seeded StdRng from `seed`).
///
/// The counts are the exact integrals of the simulated wheel speeds (each
/// RK4 sample interval integrated with the trapezoidal rule on the sampled
/// speeds, whose error is far below one tick for the defaults) starting from
/// 0. `noise_ticks <= 0` adds no noise (the counts stay whole ticks).
#[allow(clippy::too_many_arguments)]
pub fn synthesize(
    p: &Params,
    ts: f64,
    n: usize,
    r: f64,
    l: f64,
    ticks_per_rev: f64,
    noise_ticks: f64,
    seed: u64,
) -> Synthetic {
    let t: Vec<f64> = (0..n).map(|k| k as f64 * ts).collect();
    let (pwm_left, pwm_right): (Vec<f64>, Vec<f64>) = t
        .iter()
        .map(|&tk| {
            // Small offset so a boundary landing on a sample by rounding
            // still switches there.
            let level = ((tk + 1e-9) / PWM_STEP_SECONDS).floor() as usize;
            PWM_SCHEDULE[level % PWM_SCHEDULE.len()]
        })
        .unzip();
    let (v, w) = simulate(p, 0.0, 0.0, ts, &pwm_left, &pwm_right);
    let ticks_per_rad = ticks_per_rev / std::f64::consts::TAU;
    let wheel = |sign: f64| -> Vec<f64> {
        let speed: Vec<f64> = v
            .iter()
            .zip(&w)
            .map(|(vk, wk)| (vk + sign * wk * l / 2.0) / r)
            .collect();
        let mut angle = 0.0;
        let mut counts = Vec::with_capacity(n);
        for k in 0..n {
            if k > 0 {
                angle += 0.5 * (speed[k - 1] + speed[k]) * ts;
            }
            counts.push((angle * ticks_per_rad).floor());
        }
        counts
    };
    let mut counts_left = wheel(-1.0);
    let mut counts_right = wheel(1.0);
    if noise_ticks > 0.0 {
        let mut rng = StdRng::seed_from_u64(seed);
        for c in counts_left.iter_mut().chain(counts_right.iter_mut()) {
            *c += noise_ticks * standard_normal(&mut rng);
        }
    }
    Synthetic {
        t,
        counts_left,
        counts_right,
        pwm_left,
        pwm_right,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TICKS: f64 = 540.0;
    const R: f64 = 0.05;
    const L: f64 = 0.13;
    const TS: f64 = 0.03;
    const N: usize = 750;
    /// "True" robot: 0.33 s speed lag, 0.25 s yaw lag, small couplings.
    const TRUE: Params = Params([0.01, -3.0, 0.004, -0.5, -4.0, 0.06]);

    fn assert_close(a: &[f64], b: &[f64], tol: f64) {
        assert_eq!(a.len(), b.len());
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!((x - y).abs() <= tol, "index {i}: {x} vs {y}");
        }
    }

    fn rel_err(p: &Params, q: &Params) -> [f64; 6] {
        std::array::from_fn(|i| (p.0[i] - q.0[i]).abs() / q.0[i].abs())
    }

    #[test]
    fn rates_hand_numbers() {
        let p = Params([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        // v_dot = 1*4 + 2*0.5 + 3*(10+30) = 125; w_dot = 4*1 + 5*2 + 6*20 = 134
        assert_eq!(p.rates(0.5, 2.0, 10.0, 30.0), (125.0, 134.0));
    }

    #[test]
    fn median_filter_matches_medfilt1() {
        let x = [1.0, 5.0, 2.0, 8.0, 3.0];
        // n = 3, padded 0 1 5 2 8 3 0: medians of [0 1 5] [1 5 2] [5 2 8] [2 8 3] [8 3 0]
        assert_eq!(median_filter(&x, 3), vec![1.0, 2.0, 5.0, 3.0, 3.0]);
        // n = 2 (even): window x[k-1..=k]: [0 1] [1 5] [5 2] [2 8] [8 3]
        assert_eq!(median_filter(&x, 2), vec![0.5, 3.0, 3.5, 5.0, 5.5]);
        // n = 4: window x[k-2..=k+1]: [0 0 1 5] [0 1 5 2] [1 5 2 8] [5 2 8 3] [2 8 3 0]
        assert_eq!(median_filter(&x, 4), vec![0.5, 1.5, 3.5, 4.0, 2.5]);
        assert_eq!(median_filter(&x, 1), x.to_vec());
        assert_eq!(median_filter(&x, 0), x.to_vec());
        assert!(median_filter(&[], 3).is_empty());
    }

    #[test]
    fn moving_average_is_zero_padded_trailing() {
        let x = [1.0, 5.0, 2.0, 8.0, 3.0];
        // n = 2: [0+1, 1+5, 5+2, 2+8, 8+3] / 2
        assert_close(&moving_average(&x, 2), &[0.5, 3.0, 3.5, 5.0, 5.5], 1e-15);
        // n = 3: [0+0+1, 0+1+5, 1+5+2, 5+2+8, 2+8+3] / 3
        assert_close(
            &moving_average(&x, 3),
            &[1.0 / 3.0, 2.0, 8.0 / 3.0, 5.0, 13.0 / 3.0],
            1e-15,
        );
        assert_eq!(moving_average(&x, 1), x.to_vec());
    }

    #[test]
    fn fit_percent_perfect_and_mean() {
        let y = [1.0, 3.0, 2.0, 6.0];
        assert_eq!(fit_percent(&y, &y), 100.0);
        assert!(fit_percent(&y, &[3.0; 4]).abs() < 1e-12);
        // |y - y_hat| = |(1,1,1,1)| = 2; |y - 3| = |(-2,0,-1,3)| = sqrt(14)
        let expected = 100.0 * (1.0 - 2.0 / 14f64.sqrt());
        assert!((fit_percent(&y, &[2.0, 4.0, 3.0, 7.0]) - expected).abs() < 1e-12);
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
    fn encoder_processing_hand_numbers() {
        // 540 ticks/rev, ts = 0.03: 27 ticks in a sample = 0.05 rev / 0.03 s
        // = 10.471975... rad/s.
        let counts = [0.0, 27.0, 81.0, 81.0];
        let ws = wheel_speeds(&counts, TS, TICKS);
        let one = 27.0 / TS / TICKS * std::f64::consts::TAU;
        assert_close(&ws, &[one, 2.0 * one, 0.0, 0.0], 1e-12);
        assert!((one - 10.471_975_511_965_976).abs() < 1e-12);
        assert_eq!(wheel_speeds(&[5.0], TS, TICKS), vec![0.0]);
        // wL = 2, wR = 4 rad/s: v = 0.05 * 6 / 2 = 0.15, w = 0.05 * 2 / 0.13
        let (v, w) = body_speeds(&[2.0, -1.0], &[4.0, 1.0], R, L);
        assert_close(&v, &[0.15, 0.0], 1e-15);
        assert_close(&w, &[0.1 / 0.13, 0.1 / 0.13], 1e-15);
    }

    #[test]
    fn synthesize_noise_free_counts_match_wheel_motion() {
        let s = synthesize(&TRUE, TS, N, R, L, TICKS, 0.0, 1);
        assert_eq!(s.t.len(), N);
        assert!((s.t[N - 1] - 749.0 * TS).abs() < 1e-12);
        // The schedule: level 0 for samples 0..50, level 1 from 50.
        assert_eq!((s.pwm_left[49], s.pwm_right[49]), PWM_SCHEDULE[0]);
        assert_eq!((s.pwm_left[50], s.pwm_right[50]), PWM_SCHEDULE[1]);
        assert_eq!((s.pwm_left[N - 1], s.pwm_right[N - 1]), PWM_SCHEDULE[14]);
        assert!(s.counts_left.iter().all(|c| c.fract() == 0.0));
        // Total wheel angle from the simulated speeds agrees within a tick.
        let (v, w) = simulate(&TRUE, 0.0, 0.0, TS, &s.pwm_left, &s.pwm_right);
        let speed_r: Vec<f64> = v
            .iter()
            .zip(&w)
            .map(|(a, b)| (a + b * L / 2.0) / R)
            .collect();
        let angle: f64 = speed_r.windows(2).map(|s| 0.5 * (s[0] + s[1]) * TS).sum();
        let ticks = angle * TICKS / std::f64::consts::TAU;
        assert!((s.counts_right[N - 1] - ticks).abs() <= 1.0);
        // Noise is seeded: same seed, same record; different seed differs.
        let a = synthesize(&TRUE, TS, N, R, L, TICKS, 1.0, 7);
        assert_eq!(a, synthesize(&TRUE, TS, N, R, L, TICKS, 1.0, 7));
        assert_ne!(a, synthesize(&TRUE, TS, N, R, L, TICKS, 1.0, 8));
        let noise: Vec<f64> = a
            .counts_left
            .iter()
            .zip(&s.counts_left)
            .map(|(x, y)| x - y)
            .collect();
        let sd = std_dev(&noise);
        assert!((sd - 1.0).abs() < 0.1, "noise std {sd}");
    }

    #[test]
    fn identify_noise_free_recovers_all_parameters() {
        let s = synthesize(&TRUE, TS, N, R, L, TICKS, 0.0, 0);
        let (v, w) = simulate(&TRUE, 0.0, 0.0, TS, &s.pwm_left, &s.pwm_right);
        // The record excites the couplings: w varies and v w is not small.
        assert!(std_dev(&w) > 0.3);
        assert!(
            v.iter()
                .zip(&w)
                .map(|(a, b)| (a * b).abs())
                .fold(0.0, f64::max)
                > 0.05
        );
        let fit = identify(&v, &w, &s.pwm_left, &s.pwm_right, TS).unwrap();
        // Measured: all six relative errors below 5e-15, v0, w0 ~ 1e-19,
        // fits 100.0 %, 3 iterations.
        let err = rel_err(&fit.params, &TRUE);
        for (i, e) in err.iter().enumerate() {
            assert!(*e < 0.01, "p{} = {} ({e})", i + 1, fit.params.0[i]);
        }
        // LM did the work: the regression start is off by far more.
        let start = rel_err(
            &initial_params(&v, &w, &s.pwm_left, &s.pwm_right, TS),
            &TRUE,
        );
        let worst = |e: [f64; 6]| e.iter().copied().fold(0.0, f64::max);
        assert!(
            worst(start) > 1e-4 && worst(err) < 1e-8,
            "{start:?} {err:?}"
        );
        assert!(fit.fit_v > 99.0 && fit.fit_w > 99.0, "{fit:?}");
        assert!(fit.v0.abs() < 1e-4 && fit.w0.abs() < 1e-4);
        assert_eq!(fit.v_hat.len(), N);
        assert!(fit.iterations > 0 && fit.evaluations > 0);
    }

    #[test]
    fn identify_noise_free_zero_couplings() {
        // True p1 = p4 = 0 must come out zero within 1e-4 absolute.
        let truth = Params([0.0, -3.0, 0.004, 0.0, -4.0, 0.06]);
        let s = synthesize(&truth, TS, N, R, L, TICKS, 0.0, 0);
        let (v, w) = simulate(&truth, 0.0, 0.0, TS, &s.pwm_left, &s.pwm_right);
        let fit = identify(&v, &w, &s.pwm_left, &s.pwm_right, TS).unwrap();
        let p = fit.params.0;
        assert!(p[0].abs() < 1e-4 && p[3].abs() < 1e-4, "{p:?}");
        for i in [1, 2, 4, 5] {
            assert!((p[i] - truth.0[i]).abs() < 0.01 * truth.0[i].abs(), "{p:?}");
        }
        assert!(fit.fit_v > 99.0 && fit.fit_w > 99.0);
    }

    /// The assignment's pipeline on a quantised, noisy encoder record:
    /// wheel speeds, median 3, moving average 12, body speeds. With
    /// `filter_inputs` the PWM goes through the same two filters.
    fn pipeline(seed: u64, filter_inputs: bool) -> Fit {
        let s = synthesize(&TRUE, TS, N, R, L, TICKS, 1.0, seed);
        let filt = |x: &[f64]| moving_average(&median_filter(x, 3), 12);
        let wheel = |c: &[f64]| filt(&wheel_speeds(c, TS, TICKS));
        let (v, w) = body_speeds(&wheel(&s.counts_left), &wheel(&s.counts_right), R, L);
        let (ul, ur) = if filter_inputs {
            (filt(&s.pwm_left), filt(&s.pwm_right))
        } else {
            (s.pwm_left, s.pwm_right)
        };
        identify(&v, &w, &ul, &ur, TS).unwrap()
    }

    #[test]
    fn identify_quantised_noisy_filtered() {
        // Measured (release, seeds 42, 1, 2, 3, 4), relative errors:
        //   p2 -6.0 -3.7 -4.9 -5.7 -4.7 %   p3 +5.2 +3.8 +4.6 +4.4 +4.7 %
        //   p5 -5.9 -5.4 -5.9 -4.9 -3.9 %   p6 +5.2 +6.2 +5.8 +3.1 +1.9 %
        //   fit_v 95.6 96.0 95.9 95.9 95.9  fit_w 92.3 93.4 92.7 93.4 92.6
        // The remaining ~5 % bias (faster lags) is the forward-difference
        // speed, which leads its sample by ts/2. p1 and p4 are not asserted:
        // their effect is a few percent of the outputs and drowns in the
        // quantisation noise (measured -13..+55 % and -101..+206 %).
        for seed in [42, 1, 2, 3, 4] {
            let fit = pipeline(seed, true);
            let err = rel_err(&fit.params, &TRUE);
            for i in [1, 2, 4, 5] {
                assert!(
                    err[i] < 0.10,
                    "seed {seed}: p{} = {}",
                    i + 1,
                    fit.params.0[i]
                );
            }
            assert!(fit.fit_v > 90.0 && fit.fit_w > 90.0, "seed {seed}: {fit:?}");
        }
    }

    #[test]
    fn assignment_filters_on_outputs_only_bias_the_lags() {
        // The trailing 12-sample average delays v and w by 5.5 samples
        // (0.165 s, half the 0.33 s speed lag); fitted against the raw PWM
        // the model absorbs that as slower lags and lower gains. Measured
        // (seeds 42, 1, 2): p2 +35.2 +36.2 +35.6 %, p3 -32.5 -33.0 -32.7 %,
        // p5 +42.9 +42.4 +43.0 %, p6 -39.8 -38.6 -39.6 %, fit_v 87.5 88.0
        // 87.6, fit_w 86.1 86.9 86.0. This pins that behaviour down so the
        // advice in the module doc stays true.
        for seed in [42, 1, 2] {
            let fit = pipeline(seed, false);
            let err = rel_err(&fit.params, &TRUE);
            for i in [1, 2, 4, 5] {
                assert!((0.25..0.55).contains(&err[i]), "seed {seed}: p{}", i + 1);
            }
            assert!(fit.fit_v < 90.0 && fit.fit_w < 90.0, "seed {seed}: {fit:?}");
        }
    }

    #[test]
    fn errors() {
        let s = synthesize(&TRUE, TS, 120, R, L, TICKS, 0.0, 0);
        let (v, w) = simulate(&TRUE, 0.0, 0.0, TS, &s.pwm_left, &s.pwm_right);
        let (ul, ur) = (&s.pwm_left, &s.pwm_right);
        let e = identify(&v[..19], &w[..19], &ul[..19], &ur[..19], TS).unwrap_err();
        assert_eq!(
            e,
            IdentifyError::TooFewSamples {
                got: 19,
                needed: 20
            }
        );
        assert!(e.to_string().contains("19"), "{e}");
        let e = identify(&v, &w[..119], ul, ur, TS).unwrap_err();
        assert_eq!(
            e,
            IdentifyError::LengthMismatch {
                series: "w",
                got: 119,
                expected: 120
            }
        );
        let mut bad = w.clone();
        bad[7] = f64::NAN;
        let e = identify(&v, &bad, ul, ur, TS).unwrap_err();
        assert_eq!(
            e,
            IdentifyError::NonFinite {
                series: "w",
                index: 7
            }
        );
        assert_eq!(e.to_string(), "non-finite value in w at sample 7");
        let e = identify(&v, &w, ul, ur, 0.0).unwrap_err();
        assert_eq!(e, IdentifyError::BadSampleTime(0.0));

        let c = vec![40.0; 120];
        let e = identify(&v, &w, &c, &c, TS).unwrap_err();
        assert_eq!(e, IdentifyError::ConstantInputs);
        assert_eq!(
            e.to_string(),
            "the PWM inputs are constant: p1..p6 cannot be told apart (step the inputs)"
        );
        // Spinning on the spot only: u_l + u_r == 0 throughout.
        let spin_r: Vec<f64> = (0..120)
            .map(|k| if k < 60 { 30.0 } else { -50.0 })
            .collect();
        let spin_l: Vec<f64> = spin_r.iter().map(|u| -u).collect();
        let e = identify(&v, &w, &spin_l, &spin_r, TS).unwrap_err();
        assert_eq!(e, IdentifyError::NoCommonInput);
        assert!(e.to_string().contains("p3 is not identifiable"));
        // Straight driving only: u_r - u_l == 0 throughout.
        let straight: Vec<f64> = (0..120).map(|k| if k < 60 { 30.0 } else { 60.0 }).collect();
        let e = identify(&v, &w, &straight, &straight, TS).unwrap_err();
        assert_eq!(e, IdentifyError::NoDifferentialInput);
        let msg = e.to_string();
        assert!(
            msg.contains("p6") && msg.contains("p4") && msg.contains("p1"),
            "{msg}"
        );
        let e = identify(&v, &[0.0; 120], ul, ur, TS).unwrap_err();
        assert_eq!(e, IdentifyError::ConstantOutput { series: "w" });
    }
}
