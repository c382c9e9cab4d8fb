//! The sweep plots, drawn from the table (so a merge draws what the whole sweep drew) into
//! `DIR/plots/`, one PNG per metric and numeric key.

use std::path::Path;

use rayon::prelude::*;

use super::table::Table;
use crate::Error;
use crate::painter::Painter;
use wmr_draw::view::sweep_plots::{Column, SWEEP_PLOT_SIZE, sweep_plots};
use wmr_output::output::{self, create_dir};

fn columns<'a>(table: &'a Table, names: &'a [String]) -> Vec<Column<'a>> {
    names
        .iter()
        .map(|n| Column {
            name: n,
            cells: table.column(n),
        })
        .collect()
}

/// Draws the plots of `table`; returns their paths relative to `dir`.
pub(super) fn draw(
    painter: &Painter,
    table: &Table,
    keys: &[String],
    metrics: &[String],
    dir: &Path,
) -> Result<Vec<String>, Error> {
    let plots = sweep_plots(&columns(table, keys), &columns(table, metrics));
    if plots.is_empty() {
        return Ok(Vec::new());
    }
    let plot_dir = dir.join("plots");
    create_dir(&plot_dir)?;
    let (w, h) = SWEEP_PLOT_SIZE;
    let style = wmr_draw::plot::Style::for_size(w, h);
    let write = |name: &str, img: &image::RgbaImage| -> Result<String, Error> {
        output::png::write_in_staging(&plot_dir.join(format!("{name}.png")), img)?;
        Ok(format!("plots/{name}.png"))
    };
    if painter.renderer().parallel_scenes() {
        plots
            .par_iter()
            .map(|p| {
                let mut drawer = painter.scenes(w, h, style.title_px)?;
                write(&p.name, &drawer.draw(&p.figure.scene())?)
            })
            .collect()
    } else {
        // One drawer (the GPU's): its pipelines serve every plot.
        let mut drawer = painter.scenes(w, h, style.title_px)?;
        plots
            .iter()
            .map(|p| write(&p.name, &drawer.draw(&p.figure.scene())?))
            .collect()
    }
}
