//! Unit tests of [`identify`](super::identify) and its start: noise-free recovery, the
//! assignment's filtered pipeline on quantised noisy encoders, and the refused records.
//!
//! These tests must not reach into the optimiser's internals beyond the private start
//! (`initial_params`); records come from the shared fixtures.

use super::*;
use crate::dynamics::fixtures::{L, N, R, TICKS, TRUE, TS, synthetic};
use crate::dynamics::signal::{body_speeds, median_filter, moving_average, wheel_speeds};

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
    })
    .unwrap();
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
    let s = synthetic(TRUE, N, 1.0, seed);
    let filt = |x: &[f64]| moving_average(&median_filter(x, 3), 12);
    let wheel = |c: &[f64]| filt(&wheel_speeds(c, TS, TICKS));
    let (v, w) = body_speeds(&wheel(&s.counts_left), &wheel(&s.counts_right), R, L);
    let (ul, ur) = if filter_inputs {
        (filt(&s.pwm_left), filt(&s.pwm_right))
    } else {
        (s.pwm_left, s.pwm_right)
    };
    identify(&IdentifyInput {
        v: &v,
        w: &w,
        ul: &ul,
        ur: &ur,
        ts: TS,
    })
    .unwrap()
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
    };
    let e = identify(&IdentifyInput {
        v: &v[..19],
        w: &w[..19],
        ul: &ul[..19],
        ur: &ur[..19],
        ts: TS,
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
