//! The files of one run, written into its staging folder: the Monte Carlo samples first (with
//! `[noise]`), the frames and the plots drawn side by side, then `trajectory.csv`,
//! `summary.json` and the overview page `index.html`.

use std::path::{Path, PathBuf};

use super::RunOptions;
use super::animation::render_animation;
use super::plots::render_plots;
use crate::Error;
use crate::painter::Painter;
use wmr_draw::view::summary_plots;
use wmr_model::kinematics::Run;
use wmr_model::scenario::Scenario;
use wmr_output::output;
use wmr_output::output::summary::{self, RenderReport};

/// What a run wrote: the render report, the files, and the Monte Carlo samples' outcome.
pub(super) type Written = (
    Option<RenderReport>,
    Vec<PathBuf>,
    Option<super::monte_carlo::MonteCarloOutcome>,
);

/// Writes everything of a run into `dir`: frames, plots, `trajectory.csv`, `summary.json`,
/// `index.html`.
pub(crate) fn write_run(
    scenario: &Scenario,
    run: &Run,
    painter: Option<&Painter>,
    dir: &Path,
    opts: &RunOptions,
) -> Result<Written, Error> {
    let mut files = Vec::new();
    let frame_rows = (painter.is_some() && opts.frames)
        .then(|| wmr_draw::view::frame_rows(run.trajectory.len(), scenario.render.stride));
    let mc = super::monte_carlo::run_monte_carlo(scenario, run, frame_rows.as_deref(), painter)?;
    let mc_run = mc.as_ref().map(|m| &m.run);
    // The plots are drawn on a thread of their own while the frames are drawn and encoded: the
    // GPU (on a software rasterizer, the CPU) takes their passes between the frames'.
    let (render, plots) = std::thread::scope(|s| {
        let cfg = &scenario.render;
        let mut figures = match painter {
            Some(_) if opts.plots => summary_plots(
                &scenario.simulation,
                run,
                cfg,
                cfg.plot_width,
                cfg.plot_height,
            ),
            _ => Vec::new(),
        };
        if let (Some(_), true, Some(m)) = (painter, opts.plots, mc_run) {
            wmr_draw::view::monte_carlo::add_final_cloud(&mut figures, m);
            figures.push(wmr_draw::view::monte_carlo::spread_plot(
                &scenario.simulation,
                m,
                cfg,
            ));
        }
        let plots = s.spawn(move || {
            let mut plot_files = Vec::new();
            let names = match painter {
                Some(p) if opts.plots => {
                    render_plots(p, figures, cfg, opts.vector, dir, &mut plot_files)
                }
                _ => Ok(Vec::new()),
            };
            names.map(|n| (n, plot_files))
        });
        let render = match painter {
            Some(p) if opts.frames => {
                render_animation(p, scenario, run, mc_run, dir, opts, &mut files).map(Some)
            }
            _ => Ok(None),
        };
        let plots = plots
            .join()
            .unwrap_or_else(|_| Err(Error::Internal("the plot thread panicked".into())));
        (render, plots)
    });
    let render = render?;
    let (plots, plot_files) = plots?;
    files.extend(plot_files);
    let csv_path = dir.join("trajectory.csv");
    output::write_in_staging(&csv_path, |w| {
        output::csv::write(w, &run.trajectory, run.reference.as_deref())
    })?;
    let json_path = dir.join("summary.json");
    let summary = summary::build(&scenario.simulation, &scenario.source, run);
    let doc = summary::Document {
        summary: &summary,
        render: render.as_ref(),
        renderer: painter.map(Painter::kind),
        adapter: painter.map(Painter::description),
        plots: &plots,
        motor_sizing: scenario.sizing.as_ref(),
        monte_carlo: mc
            .as_ref()
            .zip(scenario.noise.as_ref())
            .map(|(m, noise)| m.json(noise)),
    };
    output::write_in_staging(&json_path, |w| {
        serde_json::to_writer_pretty(&mut *w, &doc)?;
        writeln!(w)
    })?;
    files.splice(0..0, [csv_path, json_path]);
    // Last, so that the page shows exactly what the run wrote.
    let page_run = super::page::PageRun {
        name: &scenario.simulation.name,
        trajectory: "trajectory.csv",
        scenario,
        summary: &summary,
    };
    files.push(super::page::write_overview(
        dir,
        &scenario.simulation.name,
        &[page_run],
        render.as_ref(),
        &plots,
    )?);
    Ok((render, files, mc))
}
