//! `wmr model`: a robot's wheel table, A, W, the no-slip rows C1, the rank and whether it is
//! omnidirectional, and Campion's mobility type: the lecture's hand derivation, done by the
//! program. Steered robots show their matrices at the initial steering angles. The CLI loads
//! the scenario ([`crate::run::load`]) and prints one of these; nothing here prints.

use std::fmt::Write as _;

use wmr_base::numfmt::Fixed;
use wmr_model::scenario::Scenario;
pub use wmr_output::output::model::{ModelJson, WheelJson};

/// The `wmr model --json` document of a scenario's robot.
pub fn model_json(scenario: &Scenario) -> ModelJson {
    wmr_output::output::model::model_json(&scenario.simulation.robot)
}

/// [`model_json`] as the text `wmr model --json` prints (without the final newline).
pub fn model_json_text(scenario: &Scenario) -> Result<String, crate::Error> {
    crate::to_json(&model_json(scenario))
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
