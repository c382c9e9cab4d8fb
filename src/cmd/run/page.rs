//! The overview page of one run, `DIR/index.html`: written last, from the files the run wrote
//! before it (so it shows exactly what the folder holds) and the numbers of `summary.json`.

use std::path::{Path, PathBuf};

use crate::Error;
use crate::output;
use crate::output::overview::{Animation, Overview, RunSection};
use crate::output::summary::{RenderReport, Summary};
use crate::scenario::Scenario;

/// Writes `dir/index.html` for the run whose summary, render report and plots are given.
pub(super) fn write_overview(
    dir: &Path,
    scenario: &Scenario,
    summary: &Summary,
    render: Option<&RenderReport>,
    plots: &[String],
) -> Result<PathBuf, Error> {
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
    let model = output::model::model_json(&scenario.simulation.robot);
    let page = Overview {
        name: &scenario.simulation.name,
        source: &scenario.source,
        description: scenario.description.as_deref(),
        animation: Animation {
            video: video.as_deref(),
            gif: gif.as_deref(),
            first_frame: first_frame.as_deref(),
            size_px: render.map(|r| r.size_px),
            frames: render.map(|r| (r.frames, r.frame_dir.as_str())),
        },
        plots,
        runs: vec![RunSection {
            summary,
            model: &model,
            motor_sizing: scenario.sizing.as_ref(),
        }],
    };
    let path = dir.join("index.html");
    output::write_atomically(&path, |w| {
        w.write_all(output::overview::render(&page).as_bytes())
    })?;
    Ok(path)
}
