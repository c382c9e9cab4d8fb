//! The summary plots of one run, drawn into `DIR/plots/`.

use std::path::{Path, PathBuf};

use crate::Error;
use crate::cmd::painter::Painter;
use crate::output::{self, create_dir};
use crate::view::SummaryPlot;

/// Draws the summary plots into `DIR/plots/`; returns their paths relative to `DIR`.
pub(super) fn render_plots(
    painter: &Painter,
    figures: Vec<SummaryPlot>,
    cfg: &crate::scenario::RenderSettings,
    out_dir: &Path,
    files: &mut Vec<PathBuf>,
) -> Result<Vec<String>, Error> {
    let dir = out_dir.join("plots");
    create_dir(&dir)?;
    let style =
        crate::plot::Style::for_size(cfg.plot_width, cfg.plot_height).scaled_text(cfg.font_scale);
    let mut drawer = painter.scenes(cfg.plot_width, cfg.plot_height, style.title_px)?;
    let mut names = Vec::new();
    for p in figures {
        crate::cmd::interrupt::check()?;
        let img = drawer.draw(&p.figure.scene())?;
        let path = dir.join(format!("{}.png", p.name));
        output::png::write(&path, &img)?;
        names.push(format!("plots/{}.png", p.name));
        files.push(path);
    }
    Ok(names)
}
