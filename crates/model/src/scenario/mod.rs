//! Scenario files: TOML in, a validated [`Simulation`] out.
//!
//! Parsing happens once, here; everything downstream works on the checked model and never sees
//! TOML. Every refusal is a [`ScenarioError`] naming the file, line, column and key. This module
//! holds [`Scenario`] and the top-level check, which hands each table to its own file
//! (`robot`, `sim`, `segment`, `render`, `dynamics`). It does no simulation, draws nothing and
//! writes no files, and it must not depend on the layers that do (animation, plots, output).

pub mod builtin;
mod check;
mod color_spec;
mod control;
mod dynamics;
pub mod error;
pub mod file;
mod input;
mod noise;
mod reference;
mod render;
mod robot;
mod segment;
mod sim;
mod steering;
pub mod sweep;
pub mod title;

use std::path::Path;

pub use error::ScenarioError;
pub use render::{MAX_SIDE, RenderSettings, RendererChoice, default_body};
pub use segment::MAX_STEPS;

/// Largest scenario file read, in bytes (the built-in scenarios are under 4 KiB).
pub const MAX_FILE_BYTES: u64 = 1 << 20;

use crate::kinematics::Simulation;
use error::Located;
use file::{S, ScenarioFile};
use segment::SegmentContext;

/// A scenario ready to run: the simulation and where it came from.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// The file path or `builtin:NAME`, as shown in messages.
    pub source: String,
    pub description: Option<String>,
    pub simulation: Simulation,
    /// How frames are drawn (`[render]`; defaults when absent).
    pub render: RenderSettings,
    /// Motor sizing from `[dynamics]`, when it gives the sizing keys.
    pub sizing: Option<crate::dynamics::sizing::Sizing>,
    /// Monte Carlo samples with noisy wheels (`[noise]`), when the file has the table.
    pub noise: Option<crate::kinematics::monte_carlo::NoiseModel>,
}

impl Scenario {
    /// Reads a scenario from a file.
    pub fn from_path(path: &Path) -> Result<Self, ScenarioError> {
        let label = path.display().to_string();
        let src =
            wmr_base::infile::read_text(path, MAX_FILE_BYTES).map_err(|why| ScenarioError {
                file: label.clone(),
                line: None,
                column: None,
                key: None,
                message: format!("the scenario file {why}"),
                source_line: None,
            })?;
        // The file's stem names the output when the file has no `name`: only the characters a
        // `name` may hold survive, so a file name cannot put a newline or `..` into paths and
        // messages.
        let stem: String = path
            .file_stem()
            .map(|s| s.to_string_lossy())
            .unwrap_or_default()
            .chars()
            .take(MAX_NAME)
            .map(|c| match c {
                c if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') => c,
                _ => '_',
            })
            .collect();
        let stem = match stem.trim_start_matches('.') {
            "" => "scenario",
            s => s,
        };
        Self::parse(&src, &label, stem)
    }

    /// A scenario given by file path, or else by the name of a built-in one.
    pub fn from_path_or_builtin(arg: &str) -> Result<Self, ScenarioError> {
        let path = Path::new(arg);
        if path.exists() {
            return Self::from_path(path);
        }
        if let Some(b) = builtin::find(arg) {
            return Self::parse(b.source, &format!("builtin:{}", b.name), b.name);
        }
        let mut message = "no such file, and no built-in scenario of that name".to_string();
        let names: Vec<String> = builtin::ALL.iter().map(|b| b.name.to_string()).collect();
        if let Some(best) = error::closest(arg, &names) {
            message.push_str(&format!("; did you mean `{best}`?"));
        }
        message.push_str(" (`wmr list` names the built-in scenarios)");
        Err(ScenarioError {
            file: arg.to_string(),
            line: None,
            column: None,
            key: None,
            message,
            source_line: None,
        })
    }

    /// Parses and checks scenario text. `file` names it in errors; `default_name` is used when
    /// the file has no `name` key.
    pub fn parse(src: &str, file: &str, default_name: &str) -> Result<Self, ScenarioError> {
        let loc = Located { file, src };
        let raw: ScenarioFile = toml::from_str(src).map_err(|e| loc.from_toml(&e))?;
        resolve(&loc, raw, default_name)
    }
}

/// Checks the tables in a fixed order (name, robot, sim, segment list, dynamics, each segment,
/// render, noise), so the first error reported does not depend on how the file is laid out.
fn resolve(
    loc: &Located,
    raw: ScenarioFile,
    default_name: &str,
) -> Result<Scenario, ScenarioError> {
    let name = output_name(loc, raw.name.as_ref(), default_name)?;
    let robot = robot::resolve(loc, &raw.robot)?;
    let sim = sim::resolve(loc, &raw.sim)?;
    let segs = segment::require(loc, &raw.segment)?;
    let dynamics = match &raw.dynamics {
        Some(d) => dynamics::resolve(loc, d, &robot)?,
        None => dynamics::Dynamics {
            sizing: None,
            model: None,
        },
    };
    let cx = SegmentContext {
        loc,
        robot: &robot,
        dt: sim.dt,
        model: dynamics.model.as_ref(),
    };
    let segments = segment::resolve_all(&cx, segs)?;
    let render = match &raw.render {
        Some(r) => render::resolve(loc, r.get_ref(), &robot)?,
        None => RenderSettings::for_robot(&robot),
    };
    let simulation = Simulation {
        name,
        robot,
        dt: sim.dt,
        integrator: sim.integrator,
        initial_pose: sim.initial_pose,
        segments,
    };
    let noise = match &raw.noise {
        Some(n) => Some(noise::resolve(loc, n, &simulation)?),
        None => None,
    };
    Ok(Scenario {
        source: loc.file.to_string(),
        description: raw.description,
        render,
        sizing: dynamics.sizing,
        simulation,
        noise,
    })
}

/// The longest `name` accepted, in characters.
pub const MAX_NAME: usize = 100;

/// The `name` key, which names the output folder (`out/<name>`); `default_name` when absent.
/// It must be 1 to [`MAX_NAME`] ASCII letters, digits, '-', '_' and '.', not starting with '.',
/// so it is one plain folder name on every system.
fn output_name(
    loc: &Located,
    name: Option<&S<String>>,
    default_name: &str,
) -> Result<String, ScenarioError> {
    let Some(n) = name else {
        return Ok(default_name.to_string());
    };
    let v = n.get_ref();
    let plain = |c: char| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.');
    let len = v.chars().count();
    if (1..=MAX_NAME).contains(&len) && v.chars().all(plain) && !v.starts_with('.') {
        return Ok(v.clone());
    }
    // Quote what was given with its control characters escaped, and not all of a long one.
    let shown: String = v
        .chars()
        .take(40)
        .collect::<String>()
        .escape_debug()
        .to_string();
    let shown = if len > 40 {
        format!("{shown}...")
    } else {
        shown
    };
    Err(loc.at(n.span(), "name", format!(
        "`{shown}` ({len} characters) cannot name the output folder: use 1 to {MAX_NAME} ASCII letters, digits, '-', '_' and '.', not starting with '.' (no '/', '\\', spaces or control characters)"
    )))
}
