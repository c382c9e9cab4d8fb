//! The `[sim]` table: the time step, the integrator and the initial pose.
//!
//! It must not know the robot or the segments (they are checked against `dt` elsewhere).

use super::check::positive;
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
    let initial_pose = sim.initial_pose.as_ref().map_or(Pose::default(), |p| {
        let p = p.get_ref();
        Pose::new(p.x, p.y, p.psi_deg.to_radians())
    });
    if !initial_pose.is_finite() {
        let span = sim.initial_pose.as_ref().map(|p| p.span());
        return Err(loc.error(
            span,
            Some("sim.initial_pose".into()),
            "the initial pose must be finite",
        ));
    }
    Ok(SimSettings {
        dt,
        integrator: sim.integrator,
        initial_pose,
    })
}
