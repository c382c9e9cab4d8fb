//! The commands behind the `wmr` binary, as library functions that return data and errors, so
//! tests can call them and `main.rs` stays a thin front end.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::Error;
use crate::kinematics::{Integrator, Run};
use crate::output::{self, summary};
use crate::scenario::{Scenario, builtin};

/// What `wmr run` was asked to do.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// File path or built-in name; `None` runs the default scenario.
    pub scenario: Option<String>,
    /// Output folder; `None` means `out/<scenario name>`.
    pub out: Option<PathBuf>,
    /// Overrides the scenario's integrator.
    pub integrator: Option<Integrator>,
}

/// What `wmr run` produced.
pub struct RunOutcome {
    pub scenario: Scenario,
    pub run: Run,
    pub out_dir: PathBuf,
    pub files: Vec<PathBuf>,
}

pub fn load(arg: Option<&str>) -> Result<Scenario, Error> {
    Ok(Scenario::from_path_or_builtin(
        arg.unwrap_or(builtin::DEFAULT),
    )?)
}

/// Loads, checks and simulates a scenario, then writes `trajectory.csv` and `summary.json`.
/// Nothing is written unless the scenario is valid and the simulation succeeded.
pub fn run(opts: &RunOptions) -> Result<RunOutcome, Error> {
    let mut scenario = load(opts.scenario.as_deref())?;
    if let Some(i) = opts.integrator {
        scenario.simulation.integrator = i;
    }
    let sim = &scenario.simulation;
    let run = sim.run()?;
    let out_dir = opts
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&sim.name));
    std::fs::create_dir_all(&out_dir).map_err(|e| Error::write(&out_dir, e))?;

    let csv_path = out_dir.join("trajectory.csv");
    output::write_atomically(&csv_path, |w| output::csv::write(w, &run.trajectory))?;
    let json_path = out_dir.join("summary.json");
    let summary = summary::build(sim, &scenario.source, &run);
    output::write_atomically(&json_path, |w| {
        serde_json::to_writer_pretty(&mut *w, &summary)?;
        writeln!(w)
    })?;
    Ok(RunOutcome {
        scenario,
        run,
        out_dir,
        files: vec![csv_path, json_path],
    })
}

/// A few lines for the terminal about a finished run.
pub fn describe_run(o: &RunOutcome) -> String {
    let sim = &o.scenario.simulation;
    let end = o.run.trajectory.pose.last().copied().unwrap_or_default();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {} robot, {} steps of {} s ({}), {} segment(s)",
        sim.name,
        sim.robot.kind.name(),
        sim.total_steps(),
        sim.dt,
        sim.integrator.name(),
        sim.segments.len()
    );
    let _ = writeln!(
        s,
        "final pose: x = {:.4} m, y = {:.4} m, psi = {:.4} rad ({:.2} deg); path length {:.4} m",
        end.x,
        end.y,
        end.psi,
        end.psi.to_degrees(),
        o.run.trajectory.path_length()
    );
    for f in &o.files {
        let _ = writeln!(s, "wrote {}", f.display());
    }
    s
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
    pub rank: usize,
    pub omnidirectional: bool,
}

#[derive(Serialize)]
pub struct WheelJson {
    pub name: String,
    pub radius_m: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub mount_angle_deg: f64,
    pub roller_angle_deg: f64,
}

pub fn model_json(scenario: &Scenario) -> ModelJson {
    let robot = &scenario.simulation.robot;
    let (a, w) = summary::matrices(robot);
    ModelJson {
        kind: robot.kind.name(),
        wheels: robot.wheels.as_ref().map_or_else(Vec::new, |m| {
            m.wheels
                .iter()
                .map(|w| WheelJson {
                    name: w.name.clone(),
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
        rank: robot.rank(),
        omnidirectional: robot.omnidirectional(),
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
            let v = if *v == 0.0 { 0.0 } else { *v }; // no "-0"
            let _ = write!(s, "{}{v:>12.6}", if j > 0 { " " } else { "" });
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
            "  #  name          radius_m       x_m       y_m  mount_deg  roller_deg"
        );
        for (i, w) in m.wheels.iter().enumerate() {
            let _ = writeln!(
                s,
                "{:>3}  {:<12} {:>9.4} {:>9.4} {:>9.4} {:>10.2} {:>11.2}",
                i + 1,
                w.name,
                w.radius_m,
                w.x_m,
                w.y_m,
                w.mount_angle_deg,
                w.roller_angle_deg
            );
        }
        s.push_str("omega = A zeta, zeta = (u, v, r)\n");
        s.push_str(&matrix_text("A", &m.a));
        s.push_str("zeta = W omega, W = pinv(A)\n");
        s.push_str(&matrix_text("W", &m.w));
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
    s
}

/// `wmr list`: the built-in scenarios with their descriptions.
pub fn list_text() -> String {
    let mut s = String::new();
    for b in builtin::ALL {
        let desc = Scenario::parse(b.source, b.name, b.name)
            .ok()
            .and_then(|sc| sc.description)
            .unwrap_or_default();
        let mark = if b.name == builtin::DEFAULT {
            " (default)"
        } else {
            ""
        };
        let _ = writeln!(s, "{:<24} {desc}{mark}", b.name);
    }
    s
}
