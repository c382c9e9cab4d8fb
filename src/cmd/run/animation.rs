//! The animation of one run: every frame into `DIR/frames/`, and `animation.gif` when asked.

use std::path::{Path, PathBuf};

use super::Options;
use crate::Error;
use crate::cmd::painter::Painter;
use crate::kinematics::Run;
use crate::output::frames::{FrameSink, FrameSinkConfig, GifConfig};
use crate::output::gif::GifTiming;
use crate::output::summary::RenderReport;
use crate::scenario::Scenario;
use crate::view::FramePlan;

/// Draws every frame into `DIR/frames/` (and `DIR/animation.gif`).
pub(super) fn render_animation(
    painter: &Painter,
    scenario: &Scenario,
    run: &Run,
    out_dir: &Path,
    opts: &Options,
    files: &mut Vec<PathBuf>,
) -> Result<RenderReport, Error> {
    let plan = FramePlan::new(&scenario.simulation, run, &scenario.render);
    render_plan_animation(painter, scenario, run, &plan, out_dir, opts, files)
}

/// [`render_animation`] of a plan made already (runs drawn together: `run` is the first run as
/// the plan shows it, `scenario` the first run's).
pub(super) fn render_plan_animation(
    painter: &Painter,
    scenario: &Scenario,
    run: &Run,
    plan: &FramePlan,
    out_dir: &Path,
    opts: &Options,
    files: &mut Vec<PathBuf>,
) -> Result<RenderReport, Error> {
    let start = std::time::Instant::now();
    let sim = &scenario.simulation;
    let cfg = &scenario.render;
    let frame_dir = out_dir.join("frames");
    let gif_timing = gif_timing(scenario, plan.rows.len());
    let gif_path = out_dir.join("animation.gif");
    let sink = FrameSink::new(&FrameSinkConfig {
        dir: frame_dir.clone(),
        count: plan.rows.len(),
        gif: opts.gif.then(|| GifConfig {
            path: gif_path.clone(),
            timing: gif_timing.clone(),
            reserved_colors: crate::view::palette::solid_colors(plan, &run.trajectory),
        }),
        progress: opts.progress.then(|| sim.name.clone()),
    })?;
    let wanted = opts.only_frames.as_ref().map(|only| {
        let mut w = vec![false; plan.rows.len()];
        for &i in only {
            if let Some(slot) = w.get_mut(i) {
                *slot = true;
            }
        }
        w
    });
    let result = painter.frames(plan, &run.trajectory, &sink, wanted.as_deref());
    // The writers' own error, when they stopped, explains a refused frame.
    let written = sink.finish()?;
    crate::cmd::interrupt::check()?;
    if !result? {
        return Err(Error::Internal(
            "the frame writers stopped without an error".into(),
        ));
    }
    if opts.gif {
        files.push(gif_path);
    }
    files.push(frame_dir);
    Ok(RenderReport {
        renderer: painter.kind().into(),
        adapter: painter.description(),
        frames: written,
        size_px: [plan.width, plan.height],
        stride: cfg.stride,
        frame_dir: "frames".into(),
        gif: opts.gif.then(|| "animation.gif".into()),
        gif_frames: opts.gif.then_some(gif_timing.kept.len()),
        gif_frame_delay_s: opts.gif.then(|| gif_timing.mean_delay_s()),
        render_seconds: start.elapsed().as_secs_f64(),
    })
}

/// Which of `drawn` frames of `scenario` its GIF keeps, and their delays.
pub fn gif_timing(scenario: &Scenario, drawn: usize) -> GifTiming {
    GifTiming::new(
        drawn,
        scenario.render.gif_frame_seconds(scenario.simulation.dt),
    )
}
