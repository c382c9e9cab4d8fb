//! The `[sim]` table: the time step, the integrator and the initial pose.
//!
//! It must not know the robot or the segments (they are checked against `dt` elsewhere).

use super::check::{finite, positive};
use super::error::{Located, ScenarioError};
use super::file::{S, SimFile};
use crate::kinematics::{Integrator, Pose};

/// A checked `[sim]` table.
pub(super) struct SimSettings {
    /// Time step in seconds, positive and finite.
    pub dt: f64,
    pub integrator: Integrator,
    /// The pose at t = 0 (psi in radians); the origin when the file gives none.
    pub initial_pose: Pose,
}

/// Checks `[sim]`.
pub(super) fn resolve(loc: &Located, spanned: &S<SimFile>) -> Result<SimSettings, ScenarioError> {
    let sim = spanned.get_ref();
    let dt = positive(loc, &sim.dt, "sim.dt", "s")?;
    let initial_pose = match &sim.initial_pose {
        None => Pose::default(),
        Some(p) => {
            let p = p.get_ref();
            let value = |v: &Option<S<f64>>, k: &str| {
                v.as_ref().map_or(Ok(0.0), |v| {
                    finite(loc, v, &format!("sim.initial_pose.{k}"))
                })
            };
            Pose::new(
                value(&p.x, "x")?,
                value(&p.y, "y")?,
                value(&p.psi_deg, "psi_deg")?.to_radians(),
            )
        }
    };
    Ok(SimSettings {
        dt,
        integrator: sim.integrator,
        initial_pose,
    })
}
