//! A comparison report as one self-contained HTML page: no network, every picture embedded as a
//! `data:` URI, all content visible without JavaScript (failing images first, each with its
//! expected, actual and difference pictures), and with JavaScript a filter between the failing
//! images and all of them plus a check that every picture loaded. File names come from outside,
//! so every one is escaped. Only failing images embed pictures, and only the first
//! [`MAX_EMBEDDED`] of them, so the page stays bounded however many images there are.

use std::fmt::Write as _;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use base64::engine::general_purpose::STANDARD;
use base64::write::EncoderWriter;

use super::report::{counts_line, url_path};
use super::{CompareError, ImageReport, Report, input};

/// How many failing images embed their pictures at most.
pub const MAX_EMBEDDED: usize = 200;
/// How many bytes of PNG the page embeds at most (before base64).
pub const MAX_EMBEDDED_BYTES: u64 = 512 << 20;

/// Where the compared files, and the difference images if any, are.
#[derive(Clone, Copy, Debug)]
pub struct Sources<'a> {
    /// The expected file, or the folder the images' names are relative to.
    pub expected: &'a Path,
    pub actual: &'a Path,
    /// The folder `--diff-dir` wrote the difference images into; without it they are computed.
    pub diff_dir: Option<&'a Path>,
}

impl Sources<'_> {
    fn file(root: &Path, name: &str) -> PathBuf {
        if root.is_dir() {
            root.join(name)
        } else {
            root.to_path_buf()
        }
    }
}

pub use wmr_base::markup::escape;

pub(super) const STYLE: &str = r#"
body { font: 15px/1.45 system-ui, -apple-system, "Segoe UI", sans-serif; margin: 1.5em 2em;
  color: #1d1d1f; background: #fff; }
h1 { font-size: 1.5em; margin: 0 0 .3em; }
h2 { font-size: 1.15em; margin: 1.4em 0 .5em; }
code { font-size: .92em; background: #f2f2f4; padding: 0 .25em; border-radius: 3px; }
.pass-badge, .fail-badge { display: inline-block; padding: 0 .5em; border-radius: 4px;
  font-weight: 600; font-size: .85em; vertical-align: middle; }
.pass-badge { background: #dff3e3; color: #17652a; }
.fail-badge { background: #fbe0e0; color: #a11313; }
.summary { font-size: 1.1em; }
.muted, .note { color: #5b5b66; }
#filters { margin: .8em 0; }
#filters button { font: inherit; padding: .25em .9em; margin-right: .4em; border: 1px solid #999;
  border-radius: 4px; background: #f6f6f8; cursor: pointer; }
#filters button[aria-pressed="true"] { background: #1d1d1f; color: #fff; border-color: #1d1d1f; }
#load-status { font-size: .9em; }
#load-status.ok { color: #17652a; }
#load-status.bad { color: #a11313; font-weight: 600; }
article { border: 1px solid #ddd; border-left: 5px solid #c62828; border-radius: 6px;
  padding: .6em 1em 1em; margin: 0 0 1.2em; }
article h3 { margin: .2em 0 .4em; font-size: 1.05em; word-break: break-all; }
ul.failures { margin: .2em 0 .6em; padding-left: 1.3em; color: #a11313; }
table { border-collapse: collapse; }
th, td { text-align: left; padding: .2em .8em .2em 0; vertical-align: top; }
th.n, td.n { text-align: right; font-variant-numeric: tabular-nums; }
table.list { width: 100%; }
table.list th { border-bottom: 1px solid #ccc; }
table.list td { border-bottom: 1px solid #eee; word-break: break-all; }
.pictures { display: flex; gap: 12px; flex-wrap: wrap; margin-top: .6em; }
figure { margin: 0; flex: 1 1 0; min-width: 160px; max-width: 420px; }
figcaption { font-weight: 600; font-size: .9em; margin-bottom: .2em; }
figure img { display: block; width: 100%; height: auto; image-rendering: pixelated;
  border: 1px solid #bbb; background-color: #fff;
  background-image: conic-gradient(#e4e4e4 25%, #fff 0 50%, #e4e4e4 0 75%, #fff 0);
  background-size: 16px 16px; }
[hidden] { display: none !important; }
"#;

pub(super) const SCRIPT: &str = r#"
(function () {
  var filters = document.getElementById('filters');
  var buttons = filters.querySelectorAll('button');
  function show(mode) {
    document.querySelectorAll('.passing').forEach(function (e) { e.hidden = mode === 'failing'; });
    buttons.forEach(function (b) { b.setAttribute('aria-pressed', String(b.dataset.filter === mode)); });
  }
  buttons.forEach(function (b) { b.addEventListener('click', function () { show(b.dataset.filter); }); });
  filters.hidden = false;
  show('all');
  window.addEventListener('load', function () {
    var imgs = document.images, loaded = 0, visible = 0, broken = [];
    for (var i = 0; i < imgs.length; i++) {
      var im = imgs[i];
      if (im.complete && im.naturalWidth > 0) { loaded++; } else { broken.push(im.alt); }
      if (im.offsetWidth > 0 && im.offsetHeight > 0 && im.getClientRects().length > 0) { visible++; }
    }
    var st = document.getElementById('load-status');
    st.dataset.images = imgs.length;
    st.dataset.loaded = loaded;
    st.dataset.visible = visible;
    st.className = loaded === imgs.length ? 'ok' : 'bad';
    st.textContent = loaded === imgs.length
      ? 'All ' + imgs.length + ' pictures loaded.'
      : (imgs.length - loaded) + ' of ' + imgs.length + ' pictures did not load: ' + broken.join(', ');
  });
})();
"#;

/// Writes the whole page for `r` to `out`. Only errors writing `out` fail it: an image whose
/// files cannot be read again says so in place of its pictures.
pub fn write(r: &Report, src: &Sources, out: &mut dyn Write) -> io::Result<()> {
    let failing: Vec<&ImageReport> = r.images.iter().filter(|i| !i.passed).collect();
    let verdict = if r.passed { "pass" } else { "FAIL" };
    let embedded = failing.len().min(MAX_EMBEDDED);
    write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>Image comparison: {verdict}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n\
         <h1>Image comparison: {}</h1>\n<p class=\"summary\"><strong>{}</strong></p>\n\
         <p class=\"muted\">Expected <code>{}</code>, actual <code>{}</code>. {}</p>\n\
         <div id=\"filters\" hidden>Show: <button type=\"button\" data-filter=\"failing\">\
         Failing only</button><button type=\"button\" data-filter=\"all\">All images</button></div>\n\
         <p id=\"load-status\">{} pictures embedded.</p>\n",
        badge(r.passed),
        escape(&counts_line(r)),
        escape(&r.expected),
        escape(&r.actual),
        escape(&tolerances(r)),
        3 * embedded,
    )?;
    if !failing.is_empty() {
        writeln!(out, "<h2>Failing images ({})</h2>", failing.len())?;
    }
    let mut budget = MAX_EMBEDDED_BYTES;
    for (k, i) in failing.iter().enumerate() {
        write_failing(out, (r, src), i, k < embedded, &mut budget, "")?;
    }
    if failing.len() > embedded {
        writeln!(
            out,
            "<p class=\"note\">Pictures are embedded for the first {embedded} failing images \
             only; the other {} are described without them.</p>",
            failing.len() - embedded
        )?;
    }
    write_missing(out, r)?;
    write_passing(out, r)?;
    writeln!(out, "<script>{SCRIPT}</script>\n</body>\n</html>")
}

pub(super) fn badge(passed: bool) -> &'static str {
    if passed {
        "<span class=\"pass-badge\">pass</span>"
    } else {
        "<span class=\"fail-badge\">FAIL</span>"
    }
}

/// The tolerances applied, in one sentence.
pub(super) fn tolerances(r: &Report) -> String {
    let t = &r.tolerances;
    if t.exact {
        return "Tolerance: identical pixels (--exact).".into();
    }
    let mut s = format!(
        "Tolerances: YIQ threshold {}; up to {} pixels (or {} % of them) over it; FLIP mean up to {}",
        t.threshold,
        t.max_diff_pixels,
        100.0 * t.max_diff_ratio,
        t.flip_mean
    );
    for (p, l) in &t.flip_percentiles {
        let _ = write!(s, "; FLIP {:.0}th percentile up to {l}", 100.0 * p);
    }
    s.push('.');
    s
}

/// The numbers of one image, as table cells.
fn numbers(i: &ImageReport) -> String {
    format!(
        "<td class=\"n\">{}</td><td class=\"n\">{} ({:.4} %)</td><td class=\"n\">{}</td>\
         <td class=\"n\">{}</td><td class=\"n\">{}</td>",
        i.max_channel_diff,
        i.diff_pixels,
        100.0 * i.diff_ratio,
        i.aa_pixels,
        i.flip_mean
            .map_or_else(|| "not needed".to_string(), |m| format!("{m:.5}")),
        escape(&format!("{} x {}", i.width, i.height)),
    )
}

const NUMBER_HEADS: &str = "<th class=\"n\">max channel diff</th>\
    <th class=\"n\">pixels over threshold</th><th class=\"n\">anti-aliased</th>\
    <th class=\"n\">FLIP mean</th><th class=\"n\">size</th>";

/// One failing image: its name, why it failed, its numbers and (when `pictures`) its expected,
/// actual and difference pictures, with `extra` (markup made by the caller) under its name. An
/// image that was not measured (missing, unreadable) has neither numbers nor pictures.
pub(super) fn write_failing(
    out: &mut dyn Write,
    (r, src): (&Report, &Sources),
    i: &ImageReport,
    pictures: bool,
    budget: &mut u64,
    extra: &str,
) -> io::Result<()> {
    let name = escape(&i.name);
    writeln!(
        out,
        "<article class=\"failing\" id=\"img-{}\">\n<h3>{name} {}</h3>\n{extra}<ul class=\"failures\">",
        url_path(&i.name),
        badge(false)
    )?;
    for f in &i.failures {
        writeln!(out, "<li>{}</li>", escape(f))?;
    }
    writeln!(out, "</ul>")?;
    let measured = i.width > 0;
    if measured {
        writeln!(
            out,
            "<table><tr>{NUMBER_HEADS}</tr><tr>{}</tr></table>",
            numbers(i)
        )?;
    }
    for n in &i.notes {
        writeln!(out, "<p class=\"note\">{}</p>", escape(n))?;
    }
    if pictures && measured {
        match load_pictures(r, src, i) {
            Ok(p) if p.iter().map(|b| b.len() as u64).sum::<u64>() <= *budget => {
                *budget -= p.iter().map(|b| b.len() as u64).sum::<u64>();
                write_pictures(out, &name, &p)?;
            }
            Ok(_) => writeln!(
                out,
                "<p class=\"note\">Pictures left out: the page holds enough already.</p>"
            )?,
            Err(e) => writeln!(
                out,
                "<p class=\"note\">Pictures unavailable: {}</p>",
                escape(&e.to_string())
            )?,
        }
    }
    writeln!(out, "</article>")
}

/// The expected, actual and difference PNGs of a failing image: the files compared, and the
/// difference image `--diff-dir` wrote or one drawn now.
fn load_pictures(r: &Report, src: &Sources, i: &ImageReport) -> Result<[Vec<u8>; 3], CompareError> {
    let (ep, ap) = (
        Sources::file(src.expected, &i.name),
        Sources::file(src.actual, &i.name),
    );
    let (eb, ab) = (input::read_png_bytes(&ep)?, input::read_png_bytes(&ap)?);
    let written = src
        .diff_dir
        .zip(i.diff_image.as_deref())
        .map(|(d, rel)| d.join(rel));
    let diff = match written {
        Some(p) => input::read_png_bytes(&p)?,
        None => {
            let (e, _) = input::decode_png(&ep, &eb)?;
            let (a, _) = input::decode_png(&ap, &ab)?;
            if e.dimensions() != a.dimensions() {
                return Err(CompareError::BadInput {
                    path: ap,
                    why: "changed size since it was compared".into(),
                });
            }
            let (_, marks) = super::pixel_diff(&e, &a, &r.tolerances, true);
            let d = super::diff_image_masked(&e, &marks.unwrap_or_default(), &i.masked);
            let mut png = Vec::new();
            crate::output::png::encode(&d, &mut png).map_err(|source| CompareError::Write {
                path: PathBuf::from("difference image"),
                source,
            })?;
            png
        }
    };
    Ok([eb, ab, diff])
}

/// The three pictures side by side, each labelled, as `data:` URIs.
fn write_pictures(out: &mut dyn Write, name: &str, pngs: &[Vec<u8>; 3]) -> io::Result<()> {
    writeln!(out, "<div class=\"pictures\">")?;
    for (label, png) in ["expected", "actual", "difference"].iter().zip(pngs) {
        write!(
            out,
            "<figure><figcaption>{label}</figcaption><img alt=\"{label}: {name}\" src=\"data:image/png;base64,"
        )?;
        {
            let mut enc = EncoderWriter::new(&mut *out, &STANDARD);
            enc.write_all(png)?;
            enc.finish()?;
        }
        writeln!(out, "\"></figure>")?;
    }
    writeln!(out, "</div>")
}

/// The files on one side only.
pub(super) fn write_missing(out: &mut dyn Write, r: &Report) -> io::Result<()> {
    for (names, what) in [
        (&r.missing_in_actual, "Missing from actual"),
        (&r.missing_in_expected, "New files (not in expected)"),
    ] {
        if names.is_empty() {
            continue;
        }
        writeln!(
            out,
            "<h2>{what} ({})</h2>\n<ul class=\"failures\">",
            names.len()
        )?;
        for n in names {
            writeln!(out, "<li>{}</li>", escape(n))?;
        }
        writeln!(out, "</ul>")?;
    }
    Ok(())
}

/// The passing images, one table row each.
pub(super) fn write_passing(out: &mut dyn Write, r: &Report) -> io::Result<()> {
    let passing: Vec<&ImageReport> = r.images.iter().filter(|i| i.passed).collect();
    if passing.is_empty() {
        return Ok(());
    }
    writeln!(
        out,
        "<section class=\"passing\">\n<h2>Passing images ({})</h2>\n<table class=\"list\">\
         <tr><th>image</th><th>result</th>{NUMBER_HEADS}</tr>",
        passing.len()
    )?;
    for i in passing {
        writeln!(
            out,
            "<tr><td>{}</td><td>{}</td>{}</tr>",
            escape(&i.name),
            badge(true),
            numbers(i)
        )?;
    }
    writeln!(out, "</table>\n</section>")
}
