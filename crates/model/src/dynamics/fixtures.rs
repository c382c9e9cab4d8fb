//! Test fixtures shared by the dynamics modules' unit tests: the assignment's encoder and
//! robot defaults and the "true" robot the synthetic records come from.
//!
//! Test-only: it must not hold test logic or assertions, only the numbers and records the
//! tests agree on.

use rand::{Rng, SeedableRng, rngs::StdRng};

use super::model::Params;
use super::synthesis::{
    PWM_SCHEDULE, PWM_STEP_SECONDS, SynthesisInput, Synthetic, scheduled_pwm, synthesize,
};

/// Encoder ticks per wheel revolution.
pub const TICKS: f64 = 540.0;
/// Wheel radius (m).
pub const R: f64 = 0.05;
/// Track width (m).
pub const L: f64 = 0.13;
/// Sample time (s).
pub const TS: f64 = 0.03;
/// Record length (samples): the 22.5 s PWM schedule.
pub const N: usize = 750;
/// "True" robot: 0.33 s speed lag, 0.25 s yaw lag, small couplings.
pub const TRUE: Params = Params([0.01, -3.0, 0.004, -0.5, -4.0, 0.06]);

/// A synthetic record of the assignment's robot and encoders driven by `params`.
pub fn synthetic(params: Params, samples: usize, noise_ticks: f64, seed: u64) -> Synthetic {
    synthesize(&synthesis_input(params, samples, noise_ticks, seed))
}

/// The assignment's robot and encoders driven by `params`, as a [`SynthesisInput`].
pub fn synthesis_input(
    params: Params,
    samples: usize,
    noise_ticks: f64,
    seed: u64,
) -> SynthesisInput {
    SynthesisInput {
        params,
        ts: TS,
        samples,
        wheel_radius_m: R,
        track_width_m: L,
        ticks_per_rev: TICKS,
        noise_ticks,
        seed,
    }
}

/// PWM inputs of varied records, as `(name, left, right)` (percent, [`N`] samples): the
/// synthesis schedule, the same levels in two other orders, and `seeds` schedules of 20 random
/// levels in -80..80 % held for a random 0.9 to 1.9 s each (seeded `StdRng`, so the records
/// are the same on every run).
pub fn varied_pwm(seeds: std::ops::RangeInclusive<u64>) -> Vec<(String, Vec<f64>, Vec<f64>)> {
    let mut out = vec![];
    for shift in [0, 5, 10] {
        let mut levels = PWM_SCHEDULE.to_vec();
        levels.rotate_left(shift);
        let (l, r) = scheduled_pwm(&levels, PWM_STEP_SECONDS, TS, N);
        out.push((format!("schedule from level {shift}"), l, r));
    }
    for seed in seeds {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut level = || (rng.random::<f64>() * 160.0 - 80.0).round();
        let levels: Vec<(f64, f64)> = (0..20).map(|_| (level(), level())).collect();
        let step = 0.9 + rng.random::<f64>();
        let (l, r) = scheduled_pwm(&levels, step, TS, N);
        out.push((format!("random schedule, seed {seed}"), l, r));
    }
    out
}
