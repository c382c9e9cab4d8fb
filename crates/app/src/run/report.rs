//! What `wmr run` prints about a finished run: the summary lines, slip warnings and the GIF's
//! note.

use std::fmt::Write as _;

use super::{RunOutcome, gif_timing};
use wmr_base::numfmt::Fixed;
use wmr_model::kinematics::Run;
use wmr_model::scenario::Scenario;

/// The note for the terminal when a run's GIF leaves frames out.
pub fn gif_note(o: &RunOutcome) -> Option<String> {
    let drawn = o.render.as_ref().filter(|r| r.gif.is_some())?.frames;
    let cfg = &o.scenario.render;
    let mut cause = match cfg.fps {
        Some(fps) => format!("[render] fps = {fps}"),
        None => "stride * dt".into(),
    };
    if cfg.speed != 1.0 {
        cause += &format!(" at [render] speed = {}", cfg.speed);
    }
    gif_timing(&o.scenario, drawn).note("animation.gif", &cause)
}

/// Slip above which the terminal warns (m/s): the inputs over-determine the motion.
pub const SLIP_WARNING_M_S: f64 = 1e-3;

/// One warning per segment whose wheels must slip faster than [`SLIP_WARNING_M_S`].
pub fn slip_warnings(run: &Run) -> Vec<String> {
    run.segments
        .iter()
        .enumerate()
        .filter(|(_, s)| s.slip > SLIP_WARNING_M_S)
        .map(|(i, s)| {
            format!(
                "warning: segment[{i}]: the inputs over-determine the motion: the wheels slip up to {} m/s (the twist is their least-squares fit)",
                Fixed(s.slip, 4)
            )
        })
        .collect()
}

/// A few lines for the terminal about a finished run.
pub fn describe_run(o: &RunOutcome) -> String {
    let mut s = describe_simulation(&o.scenario, &o.run);
    if let Some(m) = &o.monte_carlo {
        let _ = writeln!(s, "{}", m.describe());
    }
    if let Some(r) = &o.render {
        let _ = writeln!(
            s,
            "rendered {} frames of {} x {} px in {:.2} s",
            r.frames, r.size_px[0], r.size_px[1], r.render_seconds
        );
    }
    for f in &o.files {
        let _ = writeln!(s, "wrote {}", f.display());
    }
    s
}

/// The lines of [`describe_run`] about what was simulated (robot, steps, final pose, motor
/// sizing, controller notes), for a single run and for each run drawn together.
pub fn describe_simulation(scenario: &Scenario, run: &Run) -> String {
    let sim = &scenario.simulation;
    let end = run.trajectory.pose.last().copied().unwrap_or_default();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {} robot, {} steps of {} s ({}), {} segment(s){}",
        sim.name,
        sim.robot.kind.name(),
        run.steps(),
        sim.dt,
        sim.integrator.name(),
        sim.segments.len(),
        if run.steps() < sim.total_steps() {
            format!(" (ended early: {} steps planned)", sim.total_steps())
        } else {
            String::new()
        }
    );
    let _ = writeln!(
        s,
        "final pose: x = {} m, y = {} m, psi = {} rad ({} deg); path length {:.4} m",
        Fixed(end.x, 4),
        Fixed(end.y, 4),
        Fixed(end.psi, 4),
        Fixed(end.psi.to_degrees(), 2),
        run.trajectory.path_length()
    );
    if let Some(z) = &scenario.sizing {
        let _ = writeln!(s, "{}", z.describe());
    }
    for (i, seg) in run.segments.iter().enumerate() {
        if let Some(c) = &seg.control {
            for n in &c.notes {
                let _ = writeln!(s, "segment[{i}]: {n}");
            }
        }
    }
    s
}
