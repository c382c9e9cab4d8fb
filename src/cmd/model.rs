//! `wmr model`: a robot's wheel table, A, W, the no-slip rows C1, the rank and whether it is
//! omnidirectional, and Campion's mobility type: the lecture's hand derivation, done by the
//! program. Steered robots show their matrices at the initial steering angles.

use std::fmt::Write as _;

use serde::Serialize;

use super::Verdict;
use crate::Error;
use crate::kinematics::WheelModel;
use crate::kinematics::campion::classify;
use crate::kinematics::wheel::WheelType;
use crate::numfmt::Fixed;
use crate::output::summary;
use crate::scenario::Scenario;

/// `wmr model SCENARIO [--json]`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Scenario file or built-in name.
    pub scenario: String,
    /// Print {"A", "W", "rank", "omnidirectional", ...} as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn execute(args: &Args) -> Result<Verdict, Error> {
    let sc = super::run::load(Some(&args.scenario))?;
    if args.json {
        println!("{}", super::to_json(&model_json(&sc))?);
    } else {
        print!("{}", model_text(&sc));
    }
    Ok(Verdict::Pass)
}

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

pub fn model_json(scenario: &Scenario) -> ModelJson {
    let robot = &scenario.simulation.robot;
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

fn matrix_text(name: &str, rows: &[Vec<f64>]) -> String {
    let mut s = format!(
        "{name} ({} x {}):\n",
        rows.len(),
        rows.first().map_or(0, Vec::len)
    );
    for r in rows {
        s.push_str("  [");
        for (j, v) in r.iter().enumerate() {
            let _ = write!(s, "{}{:>12}", if j > 0 { " " } else { "" }, Fixed(*v, 6));
        }
        s.push_str(" ]\n");
    }
    s
}

/// The human-readable `wmr model` report: the lecture's hand derivation, done by the program.
pub fn model_text(scenario: &Scenario) -> String {
    let m = model_json(scenario);
    let mut s = format!("{} robot `{}`\n", m.kind, scenario.simulation.name);
    if m.wheels.is_empty() {
        let _ = writeln!(
            s,
            "no wheels: the inputs are {} directly",
            if m.kind == "unicycle" {
                "v and omega"
            } else {
                "the body twist (u, v, r)"
            }
        );
    } else {
        let _ = writeln!(
            s,
            "  #  name          type       driven  radius_m       x_m       y_m  mount_deg  roller_deg"
        );
        for (i, w) in m.wheels.iter().enumerate() {
            let _ = writeln!(
                s,
                "{:>3}  {:<12}  {:<9}  {:<6} {:>9} {:>9} {:>9} {:>10} {:>11}{}",
                i + 1,
                w.name,
                w.kind,
                if w.driven { "yes" } else { "no" },
                Fixed(w.radius_m, 4),
                Fixed(w.x_m, 4),
                Fixed(w.y_m, 4),
                Fixed(w.mount_angle_deg, 2),
                Fixed(w.roller_angle_deg, 2),
                w.offset_m
                    .map_or_else(String::new, |o| format!("  offset {} m", Fixed(o, 4)))
            );
        }
        s.push_str("omega = A zeta, zeta = (u, v, r)\n");
        s.push_str(&matrix_text("A", &m.a));
        s.push_str("zeta = W omega: least squares over the driven wheels' rolling and the no-slip rows C1\n");
        s.push_str(&matrix_text("W", &m.w));
        if !m.c1.is_empty() {
            s.push_str("no sideways slip of fixed and steerable wheels: C1 zeta = 0\n");
            s.push_str(&matrix_text("C1", &m.c1));
        }
    }
    let _ = writeln!(
        s,
        "rank {}: {}",
        m.rank,
        if m.omnidirectional {
            "omnidirectional (any body twist can be produced)"
        } else {
            "not omnidirectional (some twists, e.g. sideways motion, cannot be produced)"
        }
    );
    let _ = writeln!(
        s,
        "Campion type ({}, {}): {}; mobility {}, steerability {}, maneuverability {}",
        m.mobility,
        m.steerability,
        m.campion_description,
        m.mobility,
        m.steerability,
        m.maneuverability
    );
    s
}
