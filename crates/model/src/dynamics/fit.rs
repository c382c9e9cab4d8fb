//! Output-error identification of the grey-box model's `p1..p6` and initial state from sampled
//! body speeds and PWM inputs, with Levenberg-Marquardt ([`identify`]).
//!
//! # Comparing like for like
//!
//! The measured speeds are not the model's states: they are forward differences of encoder
//! counts (the mean speed over the interval after each sample, so they lead the sample by
//! `ts / 2`), then a median and a trailing moving average (which delays them by
//! `(n - 1) / 2` samples, 5.5 for `n = 12`). The record says so in its
//! [`Measurement`], and the model's simulated speeds go through the same chain before they
//! are compared: interval means from the integrator, the same median and average with the same
//! windows and zero-padded edges, the last sample repeated as the differences repeat it. The
//! PWM inputs stay as the motors got them. On exact (unquantised) counts the fit then has no
//! bias at all (relative errors below 1e-6 in the tests). Measured before, on noise-free
//! counts floored to whole ticks: fitting the model's instantaneous speeds against PWM passed
//! through the filters left p2, p3, p5, p6 up to 7, 5, 9 and 8 % off, almost all of it the
//! difference's half-sample lead (the filters commute with the model's linear part); ignoring
//! the filters altogether, 30 to 40 %. What remains on floored counts (up to 2 % on p5, p6
//! over 33 records) is the quantisation through the median, which rounds a slowly varying
//! speed to the majority tick value: an error of no fixed sign that an unquantised model
//! cannot reproduce (with the median off, 0.25 %).
//!
//! This module must not know where the series come from (files, which encoders) or where the
//! fit goes; it knows the measurement chain only as a [`Measurement`] and sees the model only
//! through [`Params`] and [`simulate_with_means`]. No file I/O, no printing, no global state.

use std::cell::Cell;

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, storage::Owned};

use super::model::{Params, simulate_with_means};
use super::signal::{Measurement, fit_percent, is_constant, is_zero, std_dev};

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
    /// An output's spread overflows (absurd values, e.g. from a far too large wheel radius).
    #[error("output {series} is too large to fit: its standard deviation is {std}")]
    OutputOverflow { series: &'static str, std: f64 },
    /// The optimiser ended on non-finite parameters, or ones whose simulation is not finite.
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
    /// Simulated `v` of the fitted model from the fitted initial state, as measured (through
    /// the record's [`Measurement`]): what was compared with the data.
    pub v_hat: Vec<f64>,
    /// Simulated `w` of the fitted model, as measured.
    pub w_hat: Vec<f64>,
}

/// The record [`identify`] fits: `v` (m/s), `w` (rad/s) as measured by `measurement`, and the
/// PWM inputs `ul`, `ur` (percent) as applied to the motors (not filtered), sampled every `ts`
/// seconds, the inputs held between samples as in [`simulate`](super::model::simulate).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdentifyInput<'a> {
    /// Speed (m/s).
    pub v: &'a [f64],
    /// Yaw rate (rad/s).
    pub w: &'a [f64],
    /// Left PWM (percent).
    pub ul: &'a [f64],
    /// Right PWM (percent).
    pub ur: &'a [f64],
    /// Sample time (s).
    pub ts: f64,
    /// How `v` and `w` were measured; the model's simulated speeds go through the same chain
    /// before they are compared with them.
    pub measurement: Measurement,
}

/// Residual substituted for a non-finite simulated sample, so that a step
/// into an unstable region is rejected instead of aborting the fit.
const DIVERGED_RESIDUAL: f64 = 1e10;

/// Output-error problem for Levenberg-Marquardt; the parameter vector is
/// `(p1, .., p6, v0, w0)`.
struct OutputError<'a> {
    data: IdentifyInput<'a>,
    inv_std_v: f64,
    inv_std_w: f64,
    x: DVector<f64>,
    r: DVector<f64>,
    jacobians: Cell<usize>,
}

/// The model's speeds from the parameter vector `x = (p1, .., p6, v0, w0)`, as `data` was
/// measured.
fn measured_model(x: &DVector<f64>, data: &IdentifyInput) -> (Vec<f64>, Vec<f64>) {
    let p = Params([x[0], x[1], x[2], x[3], x[4], x[5]]);
    let s = simulate_with_means(&p, (x[6], x[7]), data.ts, data.ul, data.ur);
    let m = &data.measurement;
    (m.of_motion(&s.v, &s.v_mean), m.of_motion(&s.w, &s.w_mean))
}

impl OutputError<'_> {
    fn residuals_at(&self, x: &DVector<f64>) -> DVector<f64> {
        let d = &self.data;
        let (vh, wh) = measured_model(x, d);
        let n = d.v.len();
        let mut r = DVector::zeros(2 * n);
        for k in 0..n {
            r[k] = (vh[k] - d.v[k]) * self.inv_std_v;
            r[n + k] = (wh[k] - d.w[k]) * self.inv_std_w;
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
///
/// The inputs go through the measurement's filters first, so that they lag as the measured
/// outputs do (exactly so for the linear part of the model); what remains (the nonlinear
/// terms, the median filter, a difference's half-sample lead) is for the output-error fit.
fn initial_params(data: &IdentifyInput) -> Params {
    let (v, w, ts) = (data.v, data.w, data.ts);
    let (ul, ur) = (
        &data.measurement.filter(data.ul),
        &data.measurement.filter(data.ur),
    );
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

/// Refuses a record [`identify`] cannot fit (see its errors); returns the standard deviations
/// of `v` and `w`.
fn check_record(data: &IdentifyInput) -> Result<(f64, f64), IdentifyError> {
    let IdentifyInput {
        v, w, ul, ur, ts, ..
    } = *data;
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
        if !s.is_finite() {
            return Err(IdentifyError::OutputOverflow { series, std: s });
        }
        if s <= 0.0 {
            return Err(IdentifyError::ConstantOutput { series });
        }
    }
    Ok((std_v, std_w))
}

/// Fit p1..p6 and (v0, w0) minimising the simulation (output) error: the
/// model's speeds, simulated from the raw PWM and passed through the record's
/// [`Measurement`], against the measured ones, residuals of v and w each
/// divided by that output's standard deviation (so both count equally), with
/// Levenberg-Marquardt and a forward-difference Jacobian.
///
/// Documented start: p = (0, -1, 0, 0, -1, 0) plus p3 and p6 from a
/// least-squares fit of the one-step derivative equations (a linear
/// regression of finite-difference v_dot, w_dot on the regressors, so LM
/// starts near the answer); where that regression of an equation gives a
/// stable decay rate, its other two coefficients are taken as well (see
/// the private `initial_params`). The initial state starts from the mean of
/// the first three samples.
///
/// The record is an [`IdentifyInput`]. The Jacobian step for each parameter
/// `x` is `sqrt(eps) * max(|x|, 1e-3)`.
///
/// # Errors
///
/// Refuses records of different lengths, shorter than [`MIN_SAMPLES`], with
/// non-finite values or a bad `ts`, inputs that cannot excite the model
/// (see [`IdentifyError`]) and constant outputs; reports
/// [`IdentifyError::Diverged`] if the optimiser ends on an unstable model.
pub fn identify(data: &IdentifyInput) -> Result<Fit, IdentifyError> {
    let (std_v, std_w) = check_record(data)?;
    let (v, w) = (data.v, data.w);
    let n = v.len();

    let p0 = initial_params(data);
    let head = n.min(3);
    let v0 = v[..head].iter().sum::<f64>() / head as f64;
    let w0 = w[..head].iter().sum::<f64>() / head as f64;
    let mut x0 = DVector::zeros(8);
    x0.as_mut_slice()[..6].copy_from_slice(&p0.0);
    x0[6] = v0;
    x0[7] = w0;

    let mut problem = OutputError {
        data: *data,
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
    let (v_hat, w_hat) = measured_model(x, data);
    if x.iter().chain(&v_hat).chain(&w_hat).any(|e| !e.is_finite()) {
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

#[cfg(test)]
mod tests;
