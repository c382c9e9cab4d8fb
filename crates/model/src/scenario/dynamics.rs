//! The `[dynamics]` table: motor sizing from masses and a target speed, and the grey-box PWM
//! model ([`PwmModel`]) that `pwm` segments run through.
//!
//! Checks and builds; it must not know segments (they only borrow the model) or run anything.

use std::cell::Cell;
use std::sync::{Arc, Mutex};

use super::check::{finite, not_negative, positive};
use super::error::{Located, ScenarioError};
use super::file::{DynamicsFile, ModelFile, S};
use crate::dynamics::Params;
use crate::dynamics::drive::SharedState;
use crate::dynamics::sizing::{Sizing, SizingInput};
use crate::kinematics::Robot;

/// The grey-box model a scenario's PWM segments run through.
pub(crate) struct PwmModel {
    pub(super) params: Params,
    pub(super) initial: (f64, f64),
    /// (v, w) carried from one PWM segment to the next.
    pub(super) state: SharedState,
    /// Set once the first PWM segment has taken the model.
    pub(super) first_seen: Cell<bool>,
}

/// A checked `[dynamics]` table: each part only when the file gives it.
pub(super) struct Dynamics {
    pub sizing: Option<Sizing>,
    pub model: Option<PwmModel>,
}

/// Checks `[dynamics]` for `robot` (whose wheels give the default wheel radius).
pub(super) fn resolve(
    loc: &Located,
    d: &S<DynamicsFile>,
    robot: &Robot,
) -> Result<Dynamics, ScenarioError> {
    let f = d.get_ref();
    let sizing_keys = [
        &f.body_mass,
        &f.wheel_mass,
        &f.rolling_coefficient,
        &f.speed_to_reach,
        &f.time_to_reach,
    ];
    let sizing = if sizing_keys.iter().any(|k| k.is_some()) || f.wheel_radius.is_some() {
        Some(sizing(loc, d, robot)?)
    } else {
        None
    };
    let model = match &f.model {
        Some(m) => Some(model(loc, m)?),
        None => None,
    };
    Ok(Dynamics { sizing, model })
}

/// Motor sizing: every sizing key is then required (the wheel radius may come from the robot).
fn sizing(loc: &Located, d: &S<DynamicsFile>, robot: &Robot) -> Result<Sizing, ScenarioError> {
    let f = d.get_ref();
    let need = |v: &Option<S<f64>>, key: &str, unit: &str| -> Result<f64, ScenarioError> {
        match v {
            Some(v) => positive(loc, v, &format!("dynamics.{key}"), unit),
            None => Err(loc.at(
                d.span(),
                format!("dynamics.{key}"),
                format!("motor sizing needs `{key}` ({unit})"),
            )),
        }
    };
    let radius = match (
        &f.wheel_radius,
        robot.wheels.as_ref().map(|m| m.wheels[0].radius),
    ) {
        (Some(r), _) => positive(loc, r, "dynamics.wheel_radius", "m")?,
        (None, Some(r)) => r,
        (None, None) => {
            return Err(loc.at(
                d.span(),
                "dynamics.wheel_radius",
                "this robot has no wheels: give `wheel_radius` (m)",
            ));
        }
    };
    let rolling = match &f.rolling_coefficient {
        Some(c) => not_negative(loc, c, "dynamics.rolling_coefficient")?,
        None => {
            return Err(loc.at(
                d.span(),
                "dynamics.rolling_coefficient",
                "motor sizing needs `rolling_coefficient` (C_r)",
            ));
        }
    };
    Ok(SizingInput {
        body_mass_kg: need(&f.body_mass, "body_mass", "kg")?,
        wheel_mass_kg: need(&f.wheel_mass, "wheel_mass", "kg")?,
        wheel_radius_m: radius,
        rolling_coefficient: rolling,
        speed_to_reach_rad_s: need(&f.speed_to_reach, "speed_to_reach", "rad/s at the motor")?,
        time_to_reach_s: need(&f.time_to_reach, "time_to_reach", "s")?,
        gear_ratio: robot.gear_ratio,
    }
    .size())
}

/// `[dynamics.model]`: p1..p6 and the initial (v0, w0), all finite.
fn model(loc: &Located, m: &S<ModelFile>) -> Result<PwmModel, ScenarioError> {
    let v = m.get_ref();
    let mut p = [0.0; 6];
    for (i, (x, name)) in [&v.p1, &v.p2, &v.p3, &v.p4, &v.p5, &v.p6]
        .into_iter()
        .zip(["p1", "p2", "p3", "p4", "p5", "p6"])
        .enumerate()
    {
        p[i] = finite(loc, x, &format!("dynamics.model.{name}"))?;
    }
    let initial = |x: &Option<S<f64>>, name: &str| {
        x.as_ref().map_or(Ok(0.0), |x| {
            finite(loc, x, &format!("dynamics.model.{name}"))
        })
    };
    let (v0, w0) = (initial(&v.v0, "v0")?, initial(&v.w0, "w0")?);
    Ok(PwmModel {
        params: Params(p),
        initial: (v0, w0),
        state: Arc::new(Mutex::new((v0, w0))),
        first_seen: Cell::new(false),
    })
}
