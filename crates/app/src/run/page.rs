//! The overview page of a run folder, `DIR/index.html`: written last, from the files the run
//! wrote before it (so it shows exactly what the folder holds) and the numbers of
//! `summary.json`, one section per run (several for runs drawn together).

use std::path::{Path, PathBuf};

use crate::Error;
use wmr_model::scenario::Scenario;
use wmr_output::output;
use wmr_output::output::overview::{Animation, Overview, RunSection};
use wmr_output::output::summary::{RenderReport, Summary};

/// One run of the folder, as the page shows it.
pub(super) struct PageRun<'a> {
    /// Its name in the legends.
    pub name: &'a str,
    /// Its `trajectory.csv`, relative to the folder.
    pub trajectory: &'a str,
    pub scenario: &'a Scenario,
    pub summary: &'a Summary,
}

/// Writes `dir/index.html` for the runs (the first gives the page its title) whose render
/// report and plots are given.
pub(super) fn write_overview(
    dir: &Path,
    title: &str,
    runs: &[PageRun],
    render: Option<&RenderReport>,
    plots: &[String],
) -> Result<PathBuf, Error> {
    let Some(first) = runs.first() else {
        return Err(Error::Internal("an overview page of no run".into()));
    };
    // Each animation file only when this run wrote it into its (fresh) staging folder.
    let written = |rel: String| dir.join(&rel).is_file().then_some(rel);
    let first_frame = render.and_then(|r| {
        written(format!(
            "{}/{}",
            r.frame_dir,
            output::frames::frame_name(0, r.frames)
        ))
    });
    let gif = written("animation.gif".into());
    let video = written("animation.mp4".into());
    let models: Vec<_> = runs
        .iter()
        .map(|r| output::model::model_json(&r.scenario.simulation.robot))
        .collect();
    let mut sources: Vec<&str> = Vec::new();
    for r in runs {
        if !sources.contains(&r.scenario.source.as_str()) {
            sources.push(&r.scenario.source);
        }
    }
    let sources = sources.join(", ");
    let page = Overview {
        name: title,
        source: &sources,
        description: first.scenario.description.as_deref(),
        animation: Animation {
            video: video.as_deref(),
            gif: gif.as_deref(),
            first_frame: first_frame.as_deref(),
            size_px: render.map(|r| r.size_px),
            frames: render.map(|r| (r.frames, r.frame_dir.as_str())),
        },
        plots,
        runs: runs
            .iter()
            .zip(&models)
            .map(|(r, model)| RunSection {
                name: r.name,
                trajectory: r.trajectory,
                summary: r.summary,
                model,
                motor_sizing: r.scenario.sizing.as_ref(),
            })
            .collect(),
    };
    let path = dir.join("index.html");
    output::write_in_staging(&path, |w| {
        w.write_all(output::overview::render(&page).as_bytes())
    })?;
    Ok(path)
}
