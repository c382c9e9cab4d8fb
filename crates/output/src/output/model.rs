//! The robot's model report as data: its wheel table, A, W, the no-slip rows C1, the rank and
//! Campion's type. Computed once here for `wmr model` (text and `--json`) and for the overview
//! page, so the two never disagree.

use serde::Serialize;

use super::summary;
use wmr_model::kinematics::campion::classify;
use wmr_model::kinematics::wheel::WheelType;
use wmr_model::kinematics::{Robot, WheelModel};

/// The `wmr model --json` document.
#[derive(Serialize)]
pub struct ModelJson {
    pub kind: &'static str,
    pub wheels: Vec<WheelJson>,
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    #[serde(rename = "W")]
    pub w: Vec<Vec<f64>>,
    /// The no-slip rows of the fixed and steerable wheels (m/s per unit twist).
    #[serde(rename = "C1")]
    pub c1: Vec<Vec<f64>>,
    pub rank: usize,
    pub omnidirectional: bool,
    /// Campion's degree of mobility, 3 - rank C1.
    pub mobility: usize,
    /// Campion's degree of steerability.
    pub steerability: usize,
    /// Their sum.
    pub maneuverability: usize,
    /// (mobility, steerability).
    pub campion_type: [usize; 2],
    /// The type in words ("differential drive", "car-like", ...).
    pub campion_description: &'static str,
}

#[derive(Serialize)]
pub struct WheelJson {
    pub name: String,
    /// fixed, steerable, castor or swedish.
    #[serde(rename = "type")]
    pub kind: &'static str,
    pub driven: bool,
    /// A castor's offset from its steering axis to its contact point.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub offset_m: Option<f64>,
    pub radius_m: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub mount_angle_deg: f64,
    pub roller_angle_deg: f64,
}

/// A robot's model report: what `wmr model` prints and the overview page shows.
pub fn model_json(robot: &Robot) -> ModelJson {
    let (a, w) = summary::matrices(robot);
    let campion = classify(robot);
    ModelJson {
        kind: robot.kind.name(),
        wheels: robot.wheels.as_ref().map_or_else(Vec::new, |m| {
            m.wheels
                .iter()
                .map(|w| WheelJson {
                    name: w.name.clone(),
                    kind: w.kind.name(),
                    driven: w.driven,
                    offset_m: match w.kind {
                        WheelType::Castor { offset } => Some(offset),
                        _ => None,
                    },
                    radius_m: w.radius,
                    x_m: w.x,
                    y_m: w.y,
                    mount_angle_deg: w.mount_angle.to_degrees(),
                    roller_angle_deg: w.roller_angle.to_degrees(),
                })
                .collect()
        }),
        a,
        w,
        c1: robot
            .wheels
            .as_ref()
            .map_or_else(Vec::new, |m| WheelModel::rows(&m.c1)),
        rank: robot.rank(),
        omnidirectional: robot.omnidirectional(),
        mobility: campion.mobility,
        steerability: campion.steerability,
        maneuverability: campion.maneuverability(),
        campion_type: [campion.mobility, campion.steerability],
        campion_description: campion.description(),
    }
}
