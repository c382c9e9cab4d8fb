//! The `[noise]` table: Monte Carlo samples of the run with noisy wheel speeds.
//!
//! `wheel_speed_std` (rad/s, finite, >= 0), `samples` (1 to
//! [`crate::kinematics::monte_carlo::MAX_SAMPLES`]), `seed` (0 to 2^32 - 1, default 0) and
//! `encoder_ticks_per_rev` (optional, 1 to 2^24). The samples x steps of the whole run are
//! bounded here, before anything is allocated, and a robot or input the noise model does not
//! cover is refused, naming `noise` and why. Scenario data only: the sampling is
//! `kinematics::monte_carlo`'s.

use super::check::not_negative;
use super::error::{Located, ScenarioError};
use super::file::{NoiseFile, S};
use crate::kinematics::Simulation;
use crate::kinematics::monte_carlo::{MAX_SAMPLE_STEPS, MAX_SAMPLES, NoiseModel, unsupported};

/// Finest encoder accepted, ticks per revolution (a tick's angle stays well above f64 round-off
/// of the wheel angle).
pub const MAX_TICKS_PER_REV: i64 = 1 << 24;

/// Checks `[noise]` against the simulation it perturbs.
pub(super) fn resolve(
    loc: &Located,
    table: &S<NoiseFile>,
    sim: &Simulation,
) -> Result<NoiseModel, ScenarioError> {
    let n = table.get_ref();
    let wheel_speed_std = not_negative(loc, &n.wheel_speed_std, "noise.wheel_speed_std")?;
    let whole = |v: &S<i64>, key: &str, lo: i64, hi: i64| {
        let x = *v.get_ref();
        if (lo..=hi).contains(&x) {
            Ok(x)
        } else {
            Err(loc.at(
                v.span(),
                key,
                format!("must be a whole number from {lo} to {hi} (got {x})"),
            ))
        }
    };
    let samples = whole(&n.samples, "noise.samples", 1, MAX_SAMPLES as i64)? as usize;
    let seed = match &n.seed {
        Some(s) => whole(s, "noise.seed", 0, i64::from(u32::MAX))? as u32,
        None => 0,
    };
    let encoder_ticks_per_rev = match &n.encoder_ticks_per_rev {
        Some(t) => Some(whole(t, "noise.encoder_ticks_per_rev", 1, MAX_TICKS_PER_REV)? as u32),
        None => None,
    };
    if let Some(why) = unsupported(sim) {
        return Err(loc.at(
            table.span(),
            "noise",
            format!("wheel-speed noise cannot apply to this scenario: {why}"),
        ));
    }
    let work = samples as u64 * sim.total_steps().max(1) as u64;
    if work > MAX_SAMPLE_STEPS {
        return Err(loc.at(
            n.samples.span(),
            "noise.samples",
            format!(
                "{samples} samples of {} steps are {work} sample-steps, over the limit of {MAX_SAMPLE_STEPS}; use fewer samples or a larger dt",
                sim.total_steps()
            ),
        ));
    }
    Ok(NoiseModel {
        wheel_speed_std,
        encoder_ticks_per_rev,
        samples,
        seed,
    })
}
