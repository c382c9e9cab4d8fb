//! The animation of one run: every frame into `DIR/frames/`, and `animation.gif` and
//! `animation.mp4` when asked.

use std::path::{Path, PathBuf};

use super::RunOptions;
use crate::Error;
use crate::painter::Painter;
use wmr_base::color::WHITE;
use wmr_draw::view::FramePlan;
use wmr_draw::view::palette::opaque_rgb8;
use wmr_model::kinematics::Run;
use wmr_model::scenario::Scenario;
use wmr_output::output::frames::{FrameSink, FrameSinkConfig, GifConfig, VideoConfig};
use wmr_output::output::gif::GifTiming;
use wmr_output::output::summary::RenderReport;
use wmr_output::output::video::VideoTiming;

/// Draws every frame into `DIR/frames/` (and `DIR/animation.gif`, `DIR/animation.mp4`), with
/// the Monte Carlo samples' cloud and ellipse when there are samples.
pub(super) fn render_animation(
    painter: &Painter,
    scenario: &Scenario,
    run: &Run,
    monte_carlo: Option<&wmr_model::kinematics::monte_carlo::MonteCarloRun>,
    out_dir: &Path,
    opts: &RunOptions,
    files: &mut Vec<PathBuf>,
) -> Result<RenderReport, Error> {
    let (sim, cfg) = (&scenario.simulation, &scenario.render);
    let plan = match monte_carlo {
        Some(mc) => FramePlan::with_monte_carlo(sim, run, cfg, mc),
        None => FramePlan::new(sim, run, cfg),
    };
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
    opts: &RunOptions,
    files: &mut Vec<PathBuf>,
) -> Result<RenderReport, Error> {
    let start = std::time::Instant::now();
    let sim = &scenario.simulation;
    let cfg = &scenario.render;
    check_output_size(scenario, opts)?;
    let frame_dir = out_dir.join("frames");
    let gif_timing = gif_timing(scenario, plan.rows.len());
    let gif_path = out_dir.join("animation.gif");
    let video_timing = video_timing(scenario);
    let video_path = out_dir.join("animation.mp4");
    let sink = FrameSink::for_frames(
        &FrameSinkConfig {
            dir: frame_dir.clone(),
            count: plan.rows.len(),
            gif: opts.gif.then(|| GifConfig {
                path: gif_path.clone(),
                timing: gif_timing.clone(),
                reserved_colors: wmr_draw::view::palette::solid_colors(plan, &run.trajectory),
            }),
            video: opts.video.then(|| VideoConfig {
                path: video_path.clone(),
                timing: video_timing,
                // The frame's background: what the renderer clears to.
                pad: opaque_rgb8(WHITE).unwrap_or([255; 3]),
            }),
            progress: opts.progress.then(|| sim.name.clone()),
        },
        plan.width,
        plan.height,
    )?;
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
    crate::interrupt::check()?;
    if !result? {
        return Err(Error::Internal(
            "the frame writers stopped without an error".into(),
        ));
    }
    if opts.gif {
        files.push(gif_path);
    }
    if opts.video {
        files.push(video_path);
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
        video: opts.video.then(|| "animation.mp4".into()),
        video_frames: opts.video.then_some(written),
        video_fps: opts.video.then(|| video_timing.fps()),
        video_timescale: opts.video.then_some(video_timing.timescale),
        video_frame_ticks: opts.video.then_some(video_timing.frame_ticks),
        render_seconds: start.elapsed().as_secs_f64(),
    })
}

/// Refuses, before anything is simulated or drawn, frames too large for the files asked for:
/// a GIF over [`wmr_output::output::gif::MAX_PIXELS`], a video over H.264's limits. The error
/// points at the scenario's `size` key (exit 2).
pub(super) fn check_output_size(scenario: &Scenario, opts: &RunOptions) -> Result<(), Error> {
    let cfg = &scenario.render;
    let (w, h) = (cfg.width, cfg.height);
    let gif = opts
        .gif
        .then(|| wmr_output::output::gif::check_size(w, h).err())
        .flatten()
        .map(|e| format!("--gif: {e}"));
    let video = opts
        .video
        .then(|| wmr_output::output::video::check_size(w, h).err())
        .flatten()
        .map(|e| format!("--video: {e}"));
    match gif.or(video) {
        Some(why) if opts.frames => Err(cfg.size_error(&scenario.source, why).into()),
        _ => Ok(()),
    }
}

/// Which of `drawn` frames of `scenario` its GIF keeps, and their delays.
pub fn gif_timing(scenario: &Scenario, drawn: usize) -> GifTiming {
    GifTiming::new(drawn, scenario.render.frame_seconds(scenario.simulation.dt))
}

/// How long each frame of `scenario`'s MP4 lasts, in exact ticks.
pub fn video_timing(scenario: &Scenario) -> VideoTiming {
    VideoTiming::new(scenario.render.frame_seconds(scenario.simulation.dt))
}
