//! `wmr check`'s HTML page: [`super::html`]'s page over a [`CheckReport`], with the sets that
//! failed as sets as entries of their own (label, what is wrong, manifest and scenario; never an
//! image of 0 x 0), the notes, the scenarios without a set, and approval: each failing image
//! and each set `--update` can accept has a box, and with JavaScript the page shows the exact
//! command that accepts the ticked ones (`wmr check DIR --update --only NAME,NAME`) with a copy
//! button; without JavaScript each lists its own command instead (static text the script
//! hides). Self-contained and escaped as [`super::html`] is. Knows nothing of how the check was
//! made.

use std::io::{self, Write};

use super::check_report::{CheckReport, SetReport, counts_line};
use super::html::{
    MAX_EMBEDDED, MAX_EMBEDDED_BYTES, SCRIPT, STYLE, Sources, badge, escape, tolerances,
    write_failing, write_missing, write_passing,
};
use super::report::url_path;
use super::{ImageReport, accept};

const CHECK_STYLE: &str = r#"
article.set-problem { border-left-color: #b26a00; }
article.set-problem li { white-space: pre-wrap; font-family: ui-monospace, monospace; font-size: .9em; }
.accept { margin: .5em 0 0; }
.accept-box { font-weight: 600; cursor: pointer; }
.accept-box input { transform: scale(1.25); margin-right: .4em; }
#accept-panel { position: sticky; bottom: 0; background: #fff; border: 2px solid #1d1d1f;
  border-radius: 6px; padding: .4em 1em .6em; margin: 1em 0; box-shadow: 0 -2px 8px #0002; }
#accept-panel h2 { margin: .2em 0; }
#accept-panel pre { white-space: pre-wrap; word-break: break-all; background: #f2f2f4;
  padding: .5em; border-radius: 4px; margin: .3em 0; }
#accept-copy { font: inherit; padding: .2em .9em; cursor: pointer; }
"#;

const ACCEPT_SCRIPT: &str = r#"
(function () {
  var panel = document.getElementById('accept-panel');
  if (!panel) { return; }
  var code = document.getElementById('accept-command');
  var what = document.getElementById('accept-what');
  var copied = document.getElementById('accept-copied');
  var ticks = document.querySelectorAll('input.accept-tick');
  function update() {
    var words = [];
    ticks.forEach(function (t) { if (t.checked) { words.push(t.dataset.only); } });
    code.textContent = code.dataset.base + (words.length ? ' --only ' + words.join(',') : '');
    panel.dataset.ticked = String(words.length);
    what.textContent = words.length
      ? 'This command accepts the ' + words.length + ' ticked (each set\u2019s settings kept):'
      : 'Tick the images and sets to accept. With none ticked, this command accepts every failing image (each set\u2019s settings kept):';
    copied.textContent = '';
  }
  document.querySelectorAll('.accept-static').forEach(function (e) { e.hidden = true; });
  document.querySelectorAll('.accept-box').forEach(function (e) { e.hidden = false; });
  ticks.forEach(function (t) { t.addEventListener('change', update); });
  document.getElementById('accept-copy').addEventListener('click', function () {
    var text = code.textContent;
    function done(ok) { copied.textContent = ok ? 'Copied.' : 'Select the command and copy it.'; }
    if (navigator.clipboard && navigator.clipboard.writeText) {
      navigator.clipboard.writeText(text).then(function () { done(true); }, function () { done(false); });
    } else {
      var range = document.createRange();
      range.selectNodeContents(code);
      var sel = window.getSelection();
      sel.removeAllRanges();
      sel.addRange(range);
      done(document.execCommand && document.execCommand('copy'));
    }
  });
  panel.hidden = false;
  update();
})();
"#;

/// The box and the static command of one thing to accept (an image's or a set's name).
fn accept_markup(dir_arg: &str, name: &str) -> String {
    format!(
        "<p class=\"accept\"><label class=\"accept-box\" hidden><input type=\"checkbox\" \
         class=\"accept-tick\" data-only=\"{}\">accept</label><span class=\"accept-static\">\
         Accept: <code>{}</code></span></p>\n",
        escape(&accept::only_word(name)),
        escape(&accept::command(dir_arg, &[name]))
    )
}

/// Writes the whole page for `c` to `out`; `dir_arg` is the checked folder as given. Only
/// errors writing `out` fail it.
pub fn write(c: &CheckReport, src: &Sources, dir_arg: &str, out: &mut dyn Write) -> io::Result<()> {
    let r = &c.report;
    let failing: Vec<&ImageReport> = r.images.iter().filter(|i| !i.passed).collect();
    let verdict = if c.passed() { "pass" } else { "FAIL" };
    let embedded = failing
        .iter()
        .filter(|i| i.width > 0)
        .count()
        .min(MAX_EMBEDDED);
    write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>Image comparison: {verdict}</title>\n<style>{STYLE}{CHECK_STYLE}</style>\n</head>\n\
         <body>\n<h1>Image comparison: {}</h1>\n<p class=\"summary\"><strong>{}</strong></p>\n\
         <p class=\"muted\">Checked <code>{}</code> with wmr {}. {}</p>\n\
         <div id=\"filters\" hidden>Show: <button type=\"button\" data-filter=\"failing\">\
         Failing only</button><button type=\"button\" data-filter=\"all\">All images</button></div>\n\
         <p id=\"load-status\">{} pictures embedded.</p>\n",
        badge(c.passed()),
        escape(&counts_line(c)),
        escape(dir_arg),
        escape(&c.wmr_version),
        escape(&tolerances(r)),
        3 * embedded,
    )?;
    let to_accept = accept::anything_to_accept(c);
    if to_accept {
        let all = accept::command(dir_arg, &[]);
        writeln!(
            out,
            "<p class=\"accept-static\">Accept every failing image (each set's settings \
             kept): <code>{}</code></p>\n<section id=\"accept-panel\" hidden>\
             <h2>Accept</h2>\n<p id=\"accept-what\"></p>\n<pre><code id=\"accept-command\" \
             data-base=\"{}\">{}</code></pre>\n<button type=\"button\" id=\"accept-copy\">Copy\
             </button> <span id=\"accept-copied\"></span>\n</section>",
            escape(&all),
            escape(&all),
            escape(&all)
        )?;
    }
    write_sets(out, c, dir_arg)?;
    write_lists(out, c)?;
    if !failing.is_empty() {
        writeln!(out, "<h2>Failing images ({})</h2>", failing.len())?;
    }
    let mut budget = MAX_EMBEDDED_BYTES;
    let mut shown = 0;
    for i in &failing {
        let pictures = i.width > 0 && shown < embedded;
        shown += usize::from(pictures);
        let mut extra = String::new();
        if i.masked_pixels > 0 {
            extra.push_str(&format!(
                "<p class=\"note\">{} pixels masked (left out of the comparison).</p>\n",
                i.masked_pixels
            ));
        }
        extra.push_str(&accept_markup(dir_arg, &i.name));
        write_failing(out, (r, src), i, pictures, &mut budget, &extra)?;
    }
    if shown < failing.iter().filter(|i| i.width > 0).count() {
        writeln!(
            out,
            "<p class=\"note\">Pictures are embedded for the first {embedded} failing images \
             only; the others are described without them.</p>"
        )?;
    }
    write_missing(out, r)?;
    write_passing(out, r)?;
    writeln!(
        out,
        "<script>{SCRIPT}{ACCEPT_SCRIPT}</script>\n</body>\n</html>"
    )
}

/// One entry per set with a problem: its label, the problems, its manifest and scenario, and
/// its box when `--update` can accept it.
fn write_sets(out: &mut dyn Write, c: &CheckReport, dir_arg: &str) -> io::Result<()> {
    let sets: Vec<&SetReport> = c.sets.iter().filter(|s| !s.problems.is_empty()).collect();
    if sets.is_empty() {
        return Ok(());
    }
    writeln!(out, "<h2>Sets that failed as sets ({})</h2>", sets.len())?;
    for s in sets {
        writeln!(
            out,
            "<article class=\"failing set-problem\" id=\"set-{}\">\n<h3>{} {}</h3>\n\
             <ul class=\"failures\">",
            url_path(&s.label),
            escape(&s.label),
            badge(false)
        )?;
        for p in &s.problems {
            writeln!(out, "<li>{}</li>", escape(&p.words()))?;
        }
        write!(
            out,
            "</ul>\n<p class=\"muted\">Manifest <code>{}</code>",
            escape(&s.manifest)
        )?;
        if let Some(sc) = &s.scenario {
            write!(out, "; scenario <code>{}</code>", escape(sc))?;
            if let Some(res) = s.scenario_resolved.as_ref().filter(|r| *r != sc) {
                write!(out, " (<code>{}</code>)", escape(res))?;
            }
        }
        writeln!(out, ".</p>")?;
        if s.problems.iter().all(accept::acceptable) {
            write!(out, "{}", accept_markup(dir_arg, &s.label))?;
        }
        writeln!(out, "</article>")?;
    }
    Ok(())
}

/// The sets' notes and the scenarios without a set.
fn write_lists(out: &mut dyn Write, c: &CheckReport) -> io::Result<()> {
    let notes: Vec<(&str, &String)> = c
        .sets
        .iter()
        .flat_map(|s| s.notes.iter().map(move |n| (s.label.as_str(), n)))
        .collect();
    if !notes.is_empty() {
        writeln!(
            out,
            "<h2>Notes ({})</h2>\n<ul class=\"notes\">",
            notes.len()
        )?;
        for (label, n) in notes {
            writeln!(
                out,
                "<li><strong>{}</strong>: {}</li>",
                escape(label),
                escape(n)
            )?;
        }
        writeln!(out, "</ul>")?;
    }
    if !c.uncovered.is_empty() {
        writeln!(
            out,
            "<h2>Scenarios without a golden set ({})</h2>\n<ul class=\"failures\">",
            c.uncovered.len()
        )?;
        for u in &c.uncovered {
            writeln!(out, "<li>{}</li>", escape(u))?;
        }
        writeln!(out, "</ul>")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compare::fixtures;
    use std::path::Path;

    fn page(c: &CheckReport, dir: &str) -> String {
        let src = Sources {
            expected: Path::new("/nonexistent"),
            actual: Path::new("/nonexistent"),
            diff_dir: None,
        };
        let mut out = Vec::new();
        write(c, &src, dir, &mut out).unwrap();
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn sets_are_entries_and_each_failure_has_its_box_and_command() {
        let html = page(&fixtures::mixed(), "my goldens");
        assert!(!html.contains("0 x 0"), "no image row for a set");
        assert!(!html.contains("not a PNG file"));
        assert!(html.contains("<article class=\"failing set-problem\" id=\"set-dave%20diff\">"));
        assert!(html.contains("<li>the run draws 57 frames, the golden set was made from 56</li>"));
        assert!(html.contains("Manifest <code>goldens/judy-swerve/golden.toml</code>; scenario <code>../../scenarios/judy-swerve.toml</code> (<code>scenarios/judy-swerve.toml</code>)"));
        assert!(
            html.contains(
                "<li><strong>alice</strong>: made by wmr 0.0.9, checked by wmr 0.1.0</li>"
            )
        );
        assert!(html.contains("<li>scenarios/erin.toml</li>"));
        assert!(html.contains("340 pixels masked"));
        assert!(
            html.contains("key `half_trak`\n    5 | half_trak = 0.5</li>"),
            "the whole message"
        );
        // Two failing images and the frame-count set; the invalid set has no box.
        assert_eq!(html.matches("class=\"accept-tick\"").count(), 3);
        assert!(html.contains(
            "Accept: <code>wmr check &#39;my goldens&#39; --update --only carol-mecanum/frames/frame_0001.png</code>"
        ));
        assert!(html.contains("data-only=\"&#39;dave diff&#39;\""));
        assert!(!html.contains("--only judy-swerve"));
    }

    #[test]
    fn hostile_names_are_escaped_everywhere() {
        let evil = "<script>alert(1)</script>\"'&";
        let c = fixtures::check(vec![fixtures::set(evil, 1, 1, Vec::new())]);
        let html = page(&c, "d");
        assert_eq!(html.matches("<script>").count(), 1, "only the page's own");
        assert!(html.contains("&lt;script&gt;alert(1)&lt;/script&gt;&quot;&#39;&amp;"));
    }
}
