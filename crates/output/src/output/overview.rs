//! `index.html`: the overview page of a run folder, a lecture handout in one file. It shows the
//! scenario's name and description, the animation (the MP4 with the GIF or the first frame as
//! its fallback), every summary plot, and per run the robot's model report and the summary
//! tables.
//!
//! The page is plain HTML5 with inline CSS: no script, no network, links relative to the run
//! folder (so the folder can be moved, zipped or put on a web server as it is), every text that
//! came from a user escaped, and the same bytes for the same run (no timestamps). This module
//! formats data it is handed; it knows nothing of commands, drawing or GPUs. The page holds a
//! list of runs so that several runs drawn in one picture get one section each.

use std::fmt::Write as _;

use super::model::ModelJson;
use super::summary::Summary;
use wmr_model::dynamics::sizing::Sizing;

mod tables;
#[cfg(test)]
mod tests;

/// Everything the overview page shows.
pub struct Overview<'a> {
    /// The page's title: the scenario's name (or the picture's, for several runs).
    pub name: &'a str,
    /// Where the scenario came from (a file path or `builtin:NAME`).
    pub source: &'a str,
    /// The scenario's own words about itself.
    pub description: Option<&'a str>,
    pub animation: Animation<'a>,
    /// The summary plots, relative to the run folder.
    pub plots: &'a [String],
    /// One section per run drawn in the pictures.
    pub runs: Vec<RunSection<'a>>,
}

/// The run folder's animation files, relative to it; all `None` when no frames were drawn.
#[derive(Clone, Copy, Debug, Default)]
pub struct Animation<'a> {
    pub video: Option<&'a str>,
    pub gif: Option<&'a str>,
    pub first_frame: Option<&'a str>,
    /// The frames' size in pixels, so the page reserves their place before they load.
    pub size_px: Option<[u32; 2]>,
    /// How many frames were drawn, and where.
    pub frames: Option<(usize, &'a str)>,
}

/// One run's model report and summary tables.
pub struct RunSection<'a> {
    /// The run's name in the pictures' legends (the scenario's name for a single run).
    pub name: &'a str,
    /// Its `trajectory.csv`, relative to the run folder.
    pub trajectory: &'a str,
    pub summary: &'a Summary,
    pub model: &'a ModelJson,
    pub motor_sizing: Option<&'a Sizing>,
}

/// The page as text.
pub fn render(page: &Overview) -> String {
    let mut s = String::with_capacity(16 * 1024);
    let title = escape(page.name);
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{title} · wmr</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<header>\n\
         <h1>{title}</h1>\n"
    );
    if let Some(d) = page.description.filter(|d| !d.trim().is_empty()) {
        let _ = writeln!(s, "<p class=\"description\">{}</p>", escape(d.trim()));
    }
    let trajectories: Vec<String> = page
        .runs
        .iter()
        .map(|r| {
            let label = if page.runs.len() > 1 {
                escape(r.name)
            } else {
                "trajectory.csv".into()
            };
            format!("<a href=\"{}\">{label}</a>", href(r.trajectory))
        })
        .collect();
    let _ = writeln!(
        s,
        "<p class=\"source\">Scenario <code>{}</code> · numbers in <a href=\"summary.json\">summary.json</a> \
         and {}</p>\n</header>\n<main>",
        escape(page.source),
        trajectories.join(", ")
    );
    s.push_str("<section class=\"top\">\n");
    animation(&mut s, &page.animation, page.name);
    if let Some(first) = page.runs.first() {
        tables::at_a_glance(&mut s, &page.runs, first.summary);
    }
    s.push_str("</section>\n");
    plots(&mut s, page.plots);
    for run in &page.runs {
        tables::run_section(&mut s, run, page.runs.len() > 1);
    }
    let _ = write!(
        s,
        "</main>\n<footer>Written by wmr {}: <code>wmr run</code> writes this page with every run.</footer>\n\
         </body>\n</html>\n",
        escape(env!("CARGO_PKG_VERSION"))
    );
    s
}

/// The animation: a `<video>` of the MP4 with the GIF (or the first frame) inside as the
/// fallback of browsers that play no MP4, else the GIF, else the first frame.
fn animation(s: &mut String, a: &Animation, name: &str) {
    s.push_str("<figure class=\"animation\">\n");
    let size = a.size_px.map_or_else(String::new, |[w, h]| {
        format!(" width=\"{w}\" height=\"{h}\"")
    });
    let still = a.gif.or(a.first_frame);
    let alt = escape(&format!("animation of {name}"));
    let img = |src: &str| format!("<img src=\"{}\"{size} alt=\"{alt}\">", href(src));
    match (a.video, still) {
        (Some(video), _) => {
            let poster = a
                .first_frame
                .map_or_else(String::new, |f| format!(" poster=\"{}\"", href(f)));
            let _ = writeln!(
                s,
                "<video controls loop muted playsinline preload=\"auto\"{size}{poster}>\n\
                 <source src=\"{}\" type=\"video/mp4\">\n{}\n</video>",
                href(video),
                still.map_or_else(
                    || format!("<a href=\"{}\">{}</a>", href(video), escape(video)),
                    img
                )
            );
        }
        (None, Some(still)) => {
            let _ = writeln!(s, "{}", img(still));
        }
        (None, None) => {
            s.push_str("<p class=\"none\">This run drew no animation frames.</p>\n");
        }
    }
    let mut links = Vec::new();
    for f in [a.video, a.gif].into_iter().flatten() {
        links.push(format!("<a href=\"{}\">{}</a>", href(f), escape(f)));
    }
    if let Some((n, dir)) = a.frames {
        links.push(format!(
            "<a href=\"{}/\">{}/</a> ({n} frames)",
            href(dir),
            escape(dir)
        ));
    }
    if !links.is_empty() {
        let _ = writeln!(s, "<figcaption>{}</figcaption>", links.join(" · "));
    }
    s.push_str("</figure>\n");
}

/// Every summary plot's PNG, in a grid, captioned by its name with links to its vector copies
/// (`--svg`, `--pdf`) when the run wrote them.
fn plots(s: &mut String, plots: &[String]) {
    s.push_str("<section class=\"plots\">\n<h2>Plots</h2>\n");
    let stem = |p: &str| p.rsplit_once('.').map_or(p, |(stem, _)| stem).to_owned();
    let pictures: Vec<&String> = plots.iter().filter(|p| p.ends_with(".png")).collect();
    if pictures.is_empty() {
        s.push_str("<p class=\"none\">This run drew no plots.</p>\n");
    } else {
        s.push_str("<div class=\"grid\">\n");
        for p in pictures {
            let base = stem(p);
            let name = base.rsplit('/').next().unwrap_or(&base);
            let mut caption = escape(name);
            for (ext, label) in [("svg", "SVG"), ("pdf", "PDF")] {
                let copy = format!("{base}.{ext}");
                if plots.contains(&copy) {
                    let _ = write!(caption, " · <a href=\"{}\">{label}</a>", href(&copy));
                }
            }
            let _ = writeln!(
                s,
                "<figure><a href=\"{0}\"><img src=\"{0}\" alt=\"plot: {1}\"></a>\
                 <figcaption>{2}</figcaption></figure>",
                href(p),
                escape(name),
                caption
            );
        }
        s.push_str("</div>\n");
    }
    s.push_str("</section>\n");
}

pub use wmr_base::markup::escape;

/// A path relative to the run folder as a URL: every byte but letters, digits, `-._~` and the
/// `/` between folders percent-encoded, so a name can neither leave the attribute nor be read
/// as a scheme (`http:`) or an absolute path.
pub fn href(path: &str) -> String {
    let mut s = String::with_capacity(path.len());
    for (i, b) in path.bytes().enumerate() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' => {
                s.push(b as char)
            }
            b'/' if i > 0 => s.push('/'),
            _ => {
                let _ = write!(s, "%{b:02X}");
            }
        }
    }
    s
}

/// The handout's look: readable on a projector and on paper, plots two to a row.
const STYLE: &str = r#"
:root { color-scheme: light; }
body { font: 16px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0;
  color: #1b1f24; background: #fff; }
header, main, footer { max-width: 1280px; margin: 0 auto; padding: 0 1.5rem; }
header { padding-top: 1.2rem; border-bottom: 2px solid #0072bd; }
h1 { font-size: 1.9rem; margin: 0 0 .3rem; }
h2 { font-size: 1.35rem; margin: 1.6rem 0 .6rem; border-bottom: 1px solid #d0d7de; }
h3 { font-size: 1.08rem; margin: 1.1rem 0 .4rem; }
.description { font-size: 1.15rem; margin: .2rem 0 .4rem; white-space: pre-line; }
.source, footer, figcaption, .note { color: #57606a; font-size: .9rem; }
a { color: #0b5cad; }
code { font: .9em ui-monospace, "DejaVu Sans Mono", monospace; }
.top { display: flex; flex-wrap: wrap; gap: 1.5rem; align-items: flex-start; margin-top: 1rem; }
.animation { margin: 0; flex: 0 1 560px; }
.animation img, .animation video { display: block; width: 100%; height: auto;
  border: 1px solid #d0d7de; background: #fff; }
.glance { flex: 1 1 320px; }
.grid { display: grid; grid-template-columns: repeat(2, minmax(0, 1fr)); gap: 1rem; }
@media (max-width: 800px) { .grid { grid-template-columns: 1fr; } }
.grid figure { margin: 0; border: 1px solid #d0d7de; padding: .4rem; }
.grid img { display: block; width: 100%; height: auto; }
figcaption { text-align: center; margin-top: .3rem; }
table { border-collapse: collapse; margin: .3rem 0 .8rem; font-size: .92rem; }
th, td { border: 1px solid #d0d7de; padding: .22rem .55rem; vertical-align: top; }
thead th { background: #f0f4f8; }
tbody tr:nth-child(even) { background: #f8fafc; }
td.n { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
th[scope=row] { text-align: left; font-weight: 600; background: #f8fafc; }
.wide { overflow-x: auto; }
.matrices { display: flex; flex-wrap: wrap; gap: 2rem; align-items: flex-start; }
.matrix caption, .matrices caption { caption-side: top; text-align: left; font-weight: 600;
  white-space: nowrap; padding-bottom: .2rem; }
.matrix td { border: none; padding: .1rem .5rem; }
.matrix { border-left: 2px solid #57606a; border-right: 2px solid #57606a; }
.none { color: #57606a; font-style: italic; }
ul.notes { margin: .2rem 0 .8rem; }
footer { margin-top: 2rem; padding-top: .6rem; padding-bottom: 1.5rem; border-top: 1px solid #d0d7de; }
@media print { .animation video { display: none; } h2 { break-after: avoid; } }
"#;
