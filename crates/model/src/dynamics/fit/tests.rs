//! Unit tests of [`identify`](super::identify) and its start: noise-free recovery, the
//! assignment's filtered pipeline on quantised noisy encoders, and the refused records.
//!
//! These tests must not reach into the optimiser's internals beyond the private start
//! (`initial_params`); records come from the shared fixtures.

use super::*;
use crate::dynamics::fixtures::{L, N, R, TICKS, TRUE, TS, synthesis_input, synthetic, varied_pwm};
use crate::dynamics::model::simulate;
use crate::dynamics::synthesis::{Synthetic, synthesize_with_pwm};

fn rel_err(p: &Params, q: &Params) -> [f64; 6] {
    std::array::from_fn(|i| (p.0[i] - q.0[i]).abs() / q.0[i].abs())
}

#[test]
fn identify_noise_free_recovers_all_parameters() {
    let s = synthetic(TRUE, N, 0.0, 0);
    let (v, w) = simulate(&TRUE, 0.0, 0.0, TS, &s.pwm_left, &s.pwm_right);
    let data = IdentifyInput {
        v: &v,
        w: &w,
        ul: &s.pwm_left,
        ur: &s.pwm_right,
        ts: TS,
        measurement: Measurement::DIRECT,
    };
    // The record excites the couplings: w varies and v w is not small.
    assert!(std_dev(&w) > 0.3);
    assert!(
        v.iter()
            .zip(&w)
            .map(|(a, b)| (a * b).abs())
            .fold(0.0, f64::max)
            > 0.05
    );
    let fit = identify(&data).unwrap();
    // Measured: all six relative errors below 5e-15, v0, w0 ~ 1e-19,
    // fits 100.0 %, 3 iterations.
    let err = rel_err(&fit.params, &TRUE);
    for (i, e) in err.iter().enumerate() {
        assert!(*e < 0.01, "p{} = {} ({e})", i + 1, fit.params.0[i]);
    }
    // LM did the work: the regression start is off by far more.
    let start = rel_err(&initial_params(&data), &TRUE);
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
    let s = synthetic(truth, N, 0.0, 0);
    let (v, w) = simulate(&truth, 0.0, 0.0, TS, &s.pwm_left, &s.pwm_right);
    let fit = identify(&IdentifyInput {
        v: &v,
        w: &w,
        ul: &s.pwm_left,
        ur: &s.pwm_right,
        ts: TS,
        measurement: Measurement::DIRECT,
    })
    .unwrap();
    let p = fit.params.0;
    assert!(p[0].abs() < 1e-4 && p[3].abs() < 1e-4, "{p:?}");
    for i in [1, 2, 4, 5] {
        assert!((p[i] - truth.0[i]).abs() < 0.01 * truth.0[i].abs(), "{p:?}");
    }
    assert!(fit.fit_v > 99.0 && fit.fit_w > 99.0);
}

/// The measurement chain of `wmr identify` with the assignment's windows: forward differences
/// of the counts, then median 3 and moving average 12 on v and w.
const ASSIGNMENT: Measurement = Measurement {
    differenced: true,
    median: 3,
    average: 12,
};

/// How a test fits an encoder record measured through [`ASSIGNMENT`].
#[derive(Clone, Copy, Debug)]
enum Method {
    /// The model's speeds go through the same chain ([`identify`] as `wmr identify` uses it).
    SameChain,
    /// The earlier way: the PWM inputs go through the filters instead, and the model's speeds
    /// at the sample times are compared (no interval means, no filters on the model side).
    FilteredInputs,
    /// The chain is ignored: raw PWM, the model's speeds at the sample times.
    Ignored,
}

/// Fits the record with encoder counts `(left, right)` and PWM `(ul, ur)` by `method`.
fn fit_counts(counts: (&[f64], &[f64]), ul: &[f64], ur: &[f64], method: Method) -> Fit {
    let (v, w) = ASSIGNMENT.of_counts(counts, TS, TICKS, (R, L));
    let (ul, ur, measurement) = match method {
        Method::SameChain => (ul.to_vec(), ur.to_vec(), ASSIGNMENT),
        Method::FilteredInputs => (
            ASSIGNMENT.filter(ul),
            ASSIGNMENT.filter(ur),
            Measurement::DIRECT,
        ),
        Method::Ignored => (ul.to_vec(), ur.to_vec(), Measurement::DIRECT),
    };
    identify(&IdentifyInput {
        v: &v,
        w: &w,
        ul: &ul,
        ur: &ur,
        ts: TS,
        measurement,
    })
    .unwrap()
}

/// Fits a synthetic record by `method`.
fn fit_synthetic(s: &Synthetic, method: Method) -> Fit {
    let counts = (&s.counts_left[..], &s.counts_right[..]);
    fit_counts(counts, &s.pwm_left, &s.pwm_right, method)
}

/// Exact (not quantised) encoder counts of [`TRUE`] under the PWM `(ul, ur)`, independently of
/// the interval means the fit uses: the model simulated 100 times finer (inputs held), the
/// wheel speeds integrated by the trapezoidal rule (error about 1e-9 ticks per sample).
fn exact_counts(ul: &[f64], ur: &[f64]) -> (Vec<f64>, Vec<f64>) {
    const FINE: usize = 100;
    let hold = |u: &[f64]| -> Vec<f64> { u.iter().flat_map(|&x| [x; FINE]).collect() };
    let (v, w) = simulate(&TRUE, 0.0, 0.0, TS / FINE as f64, &hold(ul), &hold(ur));
    let ticks_per_rad = TICKS / std::f64::consts::TAU;
    let wheel = |sign: f64| -> Vec<f64> {
        let speed = |k: usize| (v[k] + sign * w[k] * L / 2.0) / R;
        let mut angle = 0.0;
        let mut counts = vec![0.0];
        for k in 1..ul.len() {
            for j in (k - 1) * FINE..k * FINE {
                angle += 0.5 * (speed(j) + speed(j + 1)) * TS / FINE as f64;
            }
            counts.push(angle * ticks_per_rad);
        }
        counts
    };
    (wheel(-1.0), wheel(1.0))
}

#[test]
fn exact_counts_through_the_filters_recover_the_parameters_exactly() {
    // Without quantisation nothing but the chain stands between the model and the data, so
    // comparing like for like leaves no bias at all. Measured: all six relative errors below
    // 7e-7 (the fine trapezoid's own error, about 1e-7 of the angle), where the earlier
    // filtered-inputs fit is off by up to 6 % on p2, 5 % on p3, 8 % on p5, 7 % on p6 on these
    // exact counts: the forward difference leads its sample by ts / 2, which the model's
    // instantaneous speeds do not. (With the interval means but still the filtered inputs, p2
    // to p6 came within 0.07 %, p1 and p4 within 3 %: the filters commute with the model's
    // linear part only.)
    for (name, ul, ur) in varied_pwm(1..=2) {
        let (cl, cr) = exact_counts(&ul, &ur);
        let fit = fit_counts((&cl, &cr), &ul, &ur, Method::SameChain);
        let err = rel_err(&fit.params, &TRUE);
        for (i, e) in err.iter().enumerate() {
            assert!(*e < 1e-5, "{name}: p{} = {} ({e})", i + 1, fit.params.0[i]);
        }
        let before = rel_err(
            &fit_counts((&cl, &cr), &ul, &ur, Method::FilteredInputs).params,
            &TRUE,
        );
        assert!(before[4] > 0.04 && before[5] > 0.04, "{name}: {before:?}");
    }
}

#[test]
fn noise_free_quantised_records_recover_the_parameters_within_3_percent() {
    // Counts floored to whole ticks, no noise, 9 records (the schedule in three orders and six
    // random schedules). Measured worst relative error over them, p2 p3 p5 p6:
    //   now (the model's speeds through the same chain):   0.51 0.61 1.80 1.78 %
    //   before (PWM filtered, instantaneous model speeds): 6.12 4.84 9.13 8.47 %
    // (over 33 records, 30 random: now 1.24 0.76 2.11 1.85 %, before 7.19 5.16 9.14 8.47 %).
    // What remains is the quantisation itself, through the median: medfilt1 of three
    // one-tick-quantised differences rounds a slowly varying speed to the majority tick value
    // (a sub-tick alternation such as 6 6 7 6 6 7 comes out 6 6 6 6), an error of up to half a
    // tick per sample that the unquantised model cannot reproduce. It has no fixed sign (it
    // depends on where each level's speed falls between ticks), and with the median off the
    // 33 records come back within 0.25 %. 3 % is the bound asked for, above the worst measured
    // with a margin for other records; p1 and p4 (measured up to 11 % and 106 %) drown in the
    // same error, as their terms move the outputs by a few percent only.
    let worst = |method: Method| -> [f64; 6] {
        let mut worst = [0.0_f64; 6];
        for (name, ul, ur) in varied_pwm(1..=6) {
            let s = synthesize_with_pwm(&synthesis_input(TRUE, N, 0.0, 0), ul, ur);
            let fit = fit_synthetic(&s, method);
            let err = rel_err(&fit.params, &TRUE);
            for (m, e) in worst.iter_mut().zip(err) {
                *m = m.max(e);
            }
            assert!(
                fit.fit_v > 95.0 && fit.fit_w > 95.0,
                "{name}: {} {}",
                fit.fit_v,
                fit.fit_w
            );
        }
        worst
    };
    let now = worst(Method::SameChain);
    for i in [1, 2, 4, 5] {
        assert!(now[i] < 0.03, "p{}: {now:?}", i + 1);
    }
    let before = worst(Method::FilteredInputs);
    assert!(before[4] > 0.04 && before[5] > 0.04, "{before:?}");
}

#[test]
fn identify_quantised_noisy_filtered() {
    // Measured (seeds 42, 1, 2, 3, 4), relative errors:
    //   p2 0.10 0.17 0.12 0.83 0.02 %   p3 0.01 0.51 0.49 0.60 0.28 %
    //   p5 1.60 1.27 1.59 5.27 1.92 %   p6 0.65 0.31 0.97 4.03 0.67 %
    //   fit_v 96.6 96.8 96.0 96.4 95.8  fit_w 93.2 94.5 93.0 93.2 93.4
    // (the earlier filtered-inputs fit, with the median on the wheel speeds: p2 -3.7..-6.0 %,
    // p3 +3.8..+5.2 %, p5 -3.9..-5.9 %, p6 +1.9..+6.2 %). One tick of noise on the counts is
    // 0.39 rad/s on a wheel in one sample, still a few percent of the speeds after the
    // filters: the noise, not the method, sets the 10 % bound.
    // p1 and p4 are not asserted: their effect is a few percent of the outputs and drowns in
    // the quantisation noise.
    for seed in [42, 1, 2, 3, 4] {
        let fit = fit_synthetic(&synthetic(TRUE, N, 1.0, seed), Method::SameChain);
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
fn ignoring_the_filters_biases_the_lags() {
    // The trailing 12-sample average delays v and w by 5.5 samples (0.165 s, half the 0.33 s
    // speed lag); fitted against the raw PWM with the model's unfiltered speeds, the model
    // absorbs that as slower lags and lower gains. Measured (seeds 42, 1, 2): p2 +35.5 +35.6
    // +35.6 %, p3 -32.7 -32.4 -33.0 %, p5 +43.0 +42.6 +42.2 %, p6 -39.3 -38.9 -39.4 %, fit_v
    // 87.8 87.5 87.8, fit_w 86.6 88.2 86.2. This pins down why the chain must be declared.
    for seed in [42, 1, 2] {
        let fit = fit_synthetic(&synthetic(TRUE, N, 1.0, seed), Method::Ignored);
        let err = rel_err(&fit.params, &TRUE);
        for i in [1, 2, 4, 5] {
            assert!((0.25..0.55).contains(&err[i]), "seed {seed}: p{}", i + 1);
        }
        assert!(fit.fit_v < 90.0 && fit.fit_w < 90.0, "seed {seed}: {fit:?}");
    }
}

/// A noise-free record of 120 samples, as (v, w, u_l, u_r).
fn record() -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let s = synthetic(TRUE, 120, 0.0, 0);
    let (v, w) = simulate(&TRUE, 0.0, 0.0, TS, &s.pwm_left, &s.pwm_right);
    (v, w, s.pwm_left, s.pwm_right)
}

#[test]
fn malformed_records_are_refused() {
    let (v, w, ul, ur) = record();
    let (ul, ur) = (&ul, &ur);
    let base = IdentifyInput {
        v: &v,
        w: &w,
        ul,
        ur,
        ts: TS,
        measurement: Measurement::DIRECT,
    };
    let e = identify(&IdentifyInput {
        v: &v[..19],
        w: &w[..19],
        ul: &ul[..19],
        ur: &ur[..19],
        ts: TS,
        measurement: Measurement::DIRECT,
    })
    .unwrap_err();
    assert_eq!(
        e,
        IdentifyError::TooFewSamples {
            got: 19,
            needed: 20
        }
    );
    assert!(e.to_string().contains("19"), "{e}");
    let e = identify(&IdentifyInput {
        w: &w[..119],
        ..base
    })
    .unwrap_err();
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
    let e = identify(&IdentifyInput { w: &bad, ..base }).unwrap_err();
    assert_eq!(
        e,
        IdentifyError::NonFinite {
            series: "w",
            index: 7
        }
    );
    assert_eq!(e.to_string(), "non-finite value in w at sample 7");
    let e = identify(&IdentifyInput { ts: 0.0, ..base }).unwrap_err();
    assert_eq!(e, IdentifyError::BadSampleTime(0.0));
}

#[test]
fn records_that_cannot_tell_the_parameters_apart_are_refused() {
    let (v, w, ul, ur) = record();
    let (ul, ur) = (&ul, &ur);
    let base = IdentifyInput {
        v: &v,
        w: &w,
        ul,
        ur,
        ts: TS,
        measurement: Measurement::DIRECT,
    };
    let c = vec![40.0; 120];
    let e = identify(&IdentifyInput {
        ul: &c,
        ur: &c,
        ..base
    })
    .unwrap_err();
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
    let e = identify(&IdentifyInput {
        ul: &spin_l,
        ur: &spin_r,
        ..base
    })
    .unwrap_err();
    assert_eq!(e, IdentifyError::NoCommonInput);
    assert!(e.to_string().contains("p3 is not identifiable"));
    // Straight driving only: u_r - u_l == 0 throughout.
    let straight: Vec<f64> = (0..120).map(|k| if k < 60 { 30.0 } else { 60.0 }).collect();
    let e = identify(&IdentifyInput {
        ul: &straight,
        ur: &straight,
        ..base
    })
    .unwrap_err();
    assert_eq!(e, IdentifyError::NoDifferentialInput);
    let msg = e.to_string();
    assert!(
        msg.contains("p6") && msg.contains("p4") && msg.contains("p1"),
        "{msg}"
    );
    let e = identify(&IdentifyInput {
        w: &[0.0; 120],
        ..base
    })
    .unwrap_err();
    assert_eq!(e, IdentifyError::ConstantOutput { series: "w" });
}
