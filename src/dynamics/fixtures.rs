//! Test fixtures shared by the dynamics modules' unit tests: the assignment's encoder and
//! robot defaults and the "true" robot the synthetic records come from.
//!
//! Test-only: it must not hold test logic or assertions, only the numbers and records the
//! tests agree on.

use super::model::Params;
use super::synthesis::{SynthesisInput, Synthetic, synthesize};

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
    synthesize(&SynthesisInput {
        params,
        ts: TS,
        samples,
        wheel_radius_m: R,
        track_width_m: L,
        ticks_per_rev: TICKS,
        noise_ticks,
        seed,
    })
}
