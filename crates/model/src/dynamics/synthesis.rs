//! Synthetic encoder records for tests and demos: the grey-box model driven through a fixed PWM
//! schedule from rest, its wheel motion integrated to quantised encoder counts with optional
//! seeded Gaussian noise ([`synthesize`]).
//!
//! This module must not know how records are processed or fitted; it only uses the model's
//! [`simulate`]. No file I/O, no printing, no global state.

use rand::{Rng, SeedableRng, rngs::StdRng};

use super::model::{Params, simulate_with_means};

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
    /// Simulated speed (m/s) at each sample.
    pub v: Vec<f64>,
    /// Simulated yaw rate (rad/s) at each sample.
    pub w: Vec<f64>,
}

/// Largest |v| (m/s) and |w| (rad/s) a usable synthetic record reaches: beyond them the model
/// diverges (no wheeled robot moves at a thousand km/s).
pub const MAX_SYNTHETIC_SPEED: f64 = 1e6;

/// Largest |count| (ticks) a usable synthetic record reaches: 2^53, beyond which counts are no
/// longer whole numbers in a CSV of doubles.
pub const MAX_SYNTHETIC_COUNT: f64 = 9_007_199_254_740_992.0;

/// Why a synthetic record is unusable ([`check_synthetic`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SynthesisError {
    /// The sample times overflow (`k * ts` is not finite).
    #[error("the sample times overflow: t = {t} at sample {sample} (--sample-time is too large)")]
    TimeOverflow { sample: usize, t: f64 },
    /// The model's speed or yaw rate becomes non-finite or absurd.
    #[error(
        "the model diverges: {series} reaches {value:.3e} {unit} at t = {t} s \
         (the limit is {MAX_SYNTHETIC_SPEED:e} {unit})"
    )]
    Diverges {
        series: &'static str,
        unit: &'static str,
        value: f64,
        t: f64,
    },
    /// The encoder counts become non-finite or too large to be whole numbers.
    #[error(
        "the encoder counts overflow: {series} reaches {value:.3e} ticks at t = {t} s \
         (the limit is 2^53; check --wheel-radius, --ticks-per-rev and --noise)"
    )]
    CountsOverflow {
        series: &'static str,
        value: f64,
        t: f64,
    },
}

/// Refuses a synthetic record with non-finite or absurd values: times that overflow, a
/// diverging model ([`MAX_SYNTHETIC_SPEED`]) or counts beyond [`MAX_SYNTHETIC_COUNT`]. The first
/// offending sample in time is reported.
pub fn check_synthetic(s: &Synthetic) -> Result<(), SynthesisError> {
    if let Some(sample) = s.t.iter().position(|t| !t.is_finite()) {
        return Err(SynthesisError::TimeOverflow {
            sample,
            t: s.t[sample],
        });
    }
    let beyond = |x: &[f64], limit: f64| x.iter().position(|e| e.is_nan() || e.abs() > limit);
    let speeds = [("v", "m/s", &s.v), ("w", "rad/s", &s.w)];
    let counts = [("enc_left", &s.counts_left), ("enc_right", &s.counts_right)];
    let first_speed = speeds
        .iter()
        .filter_map(|(series, unit, x)| Some((beyond(x, MAX_SYNTHETIC_SPEED)?, *series, *unit, x)))
        .min_by_key(|(k, ..)| *k);
    let first_count = counts
        .iter()
        .filter_map(|(series, x)| Some((beyond(x, MAX_SYNTHETIC_COUNT)?, *series, x)))
        .min_by_key(|(k, ..)| *k);
    match (first_speed, first_count) {
        (Some((k, series, unit, x)), c) if c.is_none_or(|c| k <= c.0) => {
            Err(SynthesisError::Diverges {
                series,
                unit,
                value: x[k],
                t: s.t[k],
            })
        }
        (_, Some((k, series, x))) => Err(SynthesisError::CountsOverflow {
            series,
            value: x[k],
            t: s.t[k],
        }),
        _ => Ok(()),
    }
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

/// What [`synthesize`] makes: the model, the sampling, the robot's geometry and encoders, and
/// the noise. The defaults of the tests and examples are the assignment's: 540 ticks per wheel
/// revolution, wheel radius 0.05 m, track width 0.13 m, `ts = 0.03` s and 750 samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SynthesisInput {
    /// The model that drives the wheels.
    pub params: Params,
    /// Sample time (s).
    pub ts: f64,
    /// Record length (samples).
    pub samples: usize,
    /// Wheel radius `r` (m).
    pub wheel_radius_m: f64,
    /// Track width `L` (m).
    pub track_width_m: f64,
    /// Encoder ticks per wheel revolution.
    pub ticks_per_rev: f64,
    /// Standard deviation of the Gaussian noise added to the counts (ticks); `<= 0` adds none.
    pub noise_ticks: f64,
    /// Seed of the noise's `StdRng`.
    pub seed: u64,
}

/// The PWM series of a schedule: `(left, right)` percent levels, each held for `step_seconds`
/// and repeated cyclically, sampled at `k * ts` for `samples` samples.
pub fn scheduled_pwm(
    schedule: &[(f64, f64)],
    step_seconds: f64,
    ts: f64,
    samples: usize,
) -> (Vec<f64>, Vec<f64>) {
    (0..samples)
        .map(|k| {
            // Small offset so a boundary landing on a sample by rounding
            // still switches there.
            let level = ((k as f64 * ts + 1e-9) / step_seconds).floor() as usize;
            schedule[level % schedule.len()]
        })
        .unzip()
}

/// A synthetic record: simulate v, w from rest under the PWM schedule
/// [`PWM_SCHEDULE`] (levels of [`PWM_STEP_SECONDS`] each), as
/// [`synthesize_with_pwm`] does for any PWM series.
pub fn synthesize(input: &SynthesisInput) -> Synthetic {
    let (pwm_left, pwm_right) =
        scheduled_pwm(&PWM_SCHEDULE, PWM_STEP_SECONDS, input.ts, input.samples);
    synthesize_with_pwm(input, pwm_left, pwm_right)
}

/// A synthetic record driven by the given PWM series (percent, held from each sample to the
/// next; the record has their common length, `input.samples` is not consulted): simulate v, w
/// from rest, turn them into wheel speeds (wR = (v + w L/2)/r, wL = (v - w L/2)/r), integrate
/// to encoder counts, quantise to whole ticks (floor), and add optional Gaussian noise of
/// `noise_ticks` std to the counts (seeded StdRng from `seed`).
///
/// The counts are the integrals of the simulated wheel speeds starting from 0, with the RK4
/// accuracy of the simulation itself ([`simulate_with_means`]'s interval means), as a real
/// encoder counts the continuous motion. `noise_ticks <= 0` adds no noise (the counts stay
/// whole ticks).
pub fn synthesize_with_pwm(
    input: &SynthesisInput,
    pwm_left: Vec<f64>,
    pwm_right: Vec<f64>,
) -> Synthetic {
    let SynthesisInput {
        params: p,
        ts,
        wheel_radius_m: r,
        track_width_m: l,
        ticks_per_rev,
        noise_ticks,
        seed,
        ..
    } = *input;
    let n = pwm_left.len().min(pwm_right.len());
    let t: Vec<f64> = (0..n).map(|k| k as f64 * ts).collect();
    let motion = simulate_with_means(&p, (0.0, 0.0), ts, &pwm_left[..n], &pwm_right[..n]);
    let ticks_per_rad = ticks_per_rev / std::f64::consts::TAU;
    let wheel = |sign: f64| -> Vec<f64> {
        let mut angle = 0.0;
        let mut counts = Vec::with_capacity(n);
        for k in 0..n {
            if k > 0 {
                let mean_speed = (motion.v_mean[k - 1] + sign * motion.w_mean[k - 1] * l / 2.0) / r;
                angle += mean_speed * ts;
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
        pwm_left: pwm_left[..n].to_vec(),
        pwm_right: pwm_right[..n].to_vec(),
        v: motion.v,
        w: motion.w,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::fixtures::{L, N, R, TICKS, TRUE, TS, synthetic};
    use crate::dynamics::model::simulate;
    use crate::dynamics::signal::std_dev;

    #[test]
    fn diverging_models_and_overflowing_counts_are_caught() {
        assert_eq!(check_synthetic(&synthetic(TRUE, N, 1.0, 1)), Ok(()));
        let mut p = TRUE;
        p.0[1] = 50.0;
        match check_synthetic(&synthetic(p, N, 0.0, 1)) {
            Err(SynthesisError::Diverges {
                series, t, value, ..
            }) => {
                assert_eq!(series, "v");
                assert!(
                    t > 0.0 && t < 1.0 && value.abs() > MAX_SYNTHETIC_SPEED,
                    "{t} {value}"
                );
            }
            other => panic!("{other:?}"),
        }
        let e = check_synthetic(&synthetic(TRUE, N, 1e300, 1)).unwrap_err();
        assert!(
            matches!(e, SynthesisError::CountsOverflow { t: 0.0, .. }),
            "{e}"
        );
    }

    #[test]
    fn synthesize_noise_free_counts_match_wheel_motion() {
        let s = synthetic(TRUE, N, 0.0, 1);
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
        let a = synthetic(TRUE, N, 1.0, 7);
        assert_eq!(a, synthetic(TRUE, N, 1.0, 7));
        assert_ne!(a, synthetic(TRUE, N, 1.0, 8));
        let noise: Vec<f64> = a
            .counts_left
            .iter()
            .zip(&s.counts_left)
            .map(|(x, y)| x - y)
            .collect();
        let sd = std_dev(&noise);
        assert!((sd - 1.0).abs() < 0.1, "noise std {sd}");
    }
}
