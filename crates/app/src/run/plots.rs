//! The summary plots of one run, drawn into `DIR/plots/`: each figure's scene as a PNG and,
//! when asked, the same scene as SVG and PDF (`--svg`, `--pdf`).

use std::path::{Path, PathBuf};

use crate::Error;
use crate::painter::Painter;
use wmr_draw::view::SummaryPlot;
use wmr_output::output::{self, create_dir};

/// Which vector files each summary plot gets beside its PNG.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct VectorFormats {
    /// `plots/NAME.svg`.
    pub svg: bool,
    /// `plots/NAME.pdf`.
    pub pdf: bool,
}

/// Draws the summary plots into `DIR/plots/`; returns their paths relative to `DIR`, each
/// plot's PNG, then its SVG and PDF when asked for.
pub(super) fn render_plots(
    painter: &Painter,
    figures: Vec<SummaryPlot>,
    cfg: &wmr_model::scenario::RenderSettings,
    vector: VectorFormats,
    out_dir: &Path,
    files: &mut Vec<PathBuf>,
) -> Result<Vec<String>, Error> {
    let dir = out_dir.join("plots");
    create_dir(&dir)?;
    let style = wmr_draw::plot::Style::for_size(cfg.plot_width, cfg.plot_height)
        .scaled_text(cfg.font_scale);
    let mut drawer = painter.scenes(cfg.plot_width, cfg.plot_height, style.title_px)?;
    let mut names = Vec::new();
    for p in figures {
        crate::interrupt::check()?;
        let scene = p.figure.scene();
        let img = drawer.draw(&scene)?;
        let path = dir.join(format!("{}.png", p.name));
        output::png::write_in_staging(&path, &img)?;
        names.push(format!("plots/{}.png", p.name));
        files.push(path);
        write_vector(&scene, p.name, vector, &dir, &mut names, files)?;
    }
    Ok(names)
}

/// Writes `plots/NAME.svg` and `plots/NAME.pdf` of one scene, as `vector` asks.
fn write_vector(
    scene: &wmr_draw::draw::Scene,
    name: &str,
    vector: VectorFormats,
    dir: &Path,
    names: &mut Vec<String>,
    files: &mut Vec<PathBuf>,
) -> Result<(), Error> {
    if !(vector.svg || vector.pdf) {
        return Ok(());
    }
    let svg = wmr_draw::vector::to_svg(scene);
    let mut write = |ext: &str, bytes: &[u8]| -> Result<(), Error> {
        let path = dir.join(format!("{name}.{ext}"));
        output::write_in_staging(&path, |w| w.write_all(bytes))?;
        names.push(format!("plots/{name}.{ext}"));
        files.push(path);
        Ok(())
    };
    if vector.svg {
        write("svg", svg.as_bytes())?;
    }
    if vector.pdf {
        // wmr's own SVG that usvg or svg2pdf cannot take is a bug in wmr, not bad input.
        let pdf = wmr_draw::vector::svg_to_pdf(&svg)
            .map_err(|e| Error::Internal(format!("plots/{name}.pdf: {e}")))?;
        write("pdf", &pdf)?;
    }
    Ok(())
}
