//! `wmr check`'s Markdown report: the counts, the sets that failed as sets (one line each:
//! label, what is wrong, manifest), notes, scenarios without a set, the table of failing images
//! (as `wmr compare`'s), the passing images collapsed, and the commands that accept what failed.
//! Two modes: `local` links the difference images relative to the report's own folder;
//! `summary` (a CI job summary, which cannot show the runner's files) links none and names each
//! image's files inside the artifact instead (the difference folder's name, then the file's
//! path in it; the page's file name), linking the artifact's page when known. Bounded
//! however large the check. Knows nothing of how the check was made.

use std::fmt::Write as _;
use std::path::Path;

use super::check_report::{CheckReport, counts_line};
use super::report::{MARKDOWN_MAX_FAILURES, flip_mean, markdown_escape, passing_list};
use super::{ImageReport, accept, links};

/// How many sets, notes, scenarios or accept commands each list names at most.
pub const MAX_LISTED: usize = 100;
/// How many characters of one message (a set's problem, a note) a report keeps.
pub const MAX_MESSAGE_CHARS: usize = 1000;

/// Where the report's links may point.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ReportMode {
    /// Links to the difference images and page, relative to the report's folder.
    #[default]
    Local,
    /// No links to files on the machine that checked: names inside the artifact instead.
    Summary,
}

/// What the Markdown report needs beyond the check.
#[derive(Clone, Copy, Debug)]
pub struct MarkdownOptions<'a> {
    /// Where the report is written (its links are relative to its folder).
    pub report_path: &'a Path,
    /// The folder of difference images, as given (`--diff-dir`).
    pub diff_dir: Option<&'a Path>,
    /// The HTML page, as given (`--html`).
    pub html: Option<&'a Path>,
    pub mode: ReportMode,
    /// The page listing the artifact that holds the difference images and the page.
    pub artifact_url: Option<&'a str>,
    /// The checked folder as given on the command line, for the accept commands.
    pub dir_arg: &'a str,
}

/// The first line of a message (a scenario error's excerpt of its file follows on the next
/// lines, which a Markdown list item would run together), [`clip`]ped.
pub fn headline(text: &str) -> String {
    clip(text.lines().next().unwrap_or_default())
}

/// `text` cut to [`MAX_MESSAGE_CHARS`] characters, with `...` when cut.
pub fn clip(text: &str) -> String {
    match text.char_indices().nth(MAX_MESSAGE_CHARS) {
        Some((at, _)) => format!("{}...", &text[..at]),
        None => text.to_string(),
    }
}

/// `text` as a fenced code block whose fence is longer than any run of backticks in it, so
/// nothing in it can close the block.
pub fn code_block(text: &str) -> String {
    let longest = text.split(|c| c != '`').map(str::len).max().unwrap_or(0);
    let fence = "`".repeat((longest + 1).max(3));
    format!("{fence}sh\n{text}\n{fence}\n")
}

/// Where a file written below `folder` lies inside an artifact that uploads that folder (or
/// the folder holding it): the folder's own name, then `rel` (`diffs/SET/frames/x.strip.png`
/// for `--diff-dir "$RUNNER_TEMP/report/diffs"` as for `--diff-dir diffs`), with `/` between
/// the parts.
fn in_artifact(folder: &Path, rel: &str) -> String {
    let name = links::absolute(folder)
        .file_name()
        .map(|n| format!("{}/", n.to_string_lossy()))
        .unwrap_or_default();
    format!("{name}{}", rel.replace('\\', "/"))
}

/// `[artifact](URL)` when the URL is known, else `the artifact`.
pub fn artifact_words(url: Option<&str>) -> String {
    match url {
        Some(u) => format!("the [artifact]({})", link_target(u)),
        None => "the artifact".into(),
    }
}

/// A URL from outside as a link target: in `<...>`, with the characters that would end it
/// (and any space or control character) percent-encoded.
fn link_target(url: &str) -> String {
    let mut s = String::from("<");
    for c in url.chars() {
        match c {
            '<' | '>' | '\\' | ' ' | '|' => s.push_str(&format!("%{:02X}", c as u32)),
            c if c.is_control() => {}
            c => s.push(c),
        }
    }
    s.push('>');
    s
}

/// The whole Markdown report of `c`.
pub fn markdown(c: &CheckReport, o: &MarkdownOptions) -> String {
    let mut s = String::new();
    let verdict = if c.passed() { "pass" } else { "FAIL" };
    let _ = writeln!(s, "## Image comparison: {verdict}\n");
    let _ = writeln!(s, "**{}**\n", markdown_escape(&counts_line(c)));
    where_things_are(&mut s, o);
    set_problems(&mut s, c);
    notes(&mut s, c);
    if !c.uncovered.is_empty() {
        let _ = writeln!(s, "### Scenarios without a golden set\n");
        list(&mut s, c.uncovered.iter().map(|u| markdown_escape(u)));
    }
    failing_table(&mut s, c, o);
    passing_list(&mut s, &c.report);
    // A blank line ends the collapsed list's HTML block, so what follows is Markdown again.
    s.push('\n');
    accept_commands(&mut s, c, o.dir_arg);
    s
}

/// Where the page is (a link, or its name in the artifact).
fn where_things_are(s: &mut String, o: &MarkdownOptions) {
    let Some(html) = o.html else {
        return;
    };
    let _ = match o.mode {
        ReportMode::Local => writeln!(
            s,
            "The [HTML report]({}) shows every failing image and the boxes to accept them.\n",
            links::link(&links::report_folder(o.report_path), html)
        ),
        ReportMode::Summary => writeln!(
            s,
            "The HTML report {} in {} shows every failing image and the boxes to accept them.\n",
            markdown_escape(&html.file_name().unwrap_or_default().to_string_lossy()),
            artifact_words(o.artifact_url)
        ),
    };
}

/// Items of a bulleted list, at most [`MAX_LISTED`], then how many more.
fn list(s: &mut String, items: impl ExactSizeIterator<Item = String>) {
    let n = items.len();
    for item in items.take(MAX_LISTED) {
        let _ = writeln!(s, "- {item}");
    }
    if n > MAX_LISTED {
        let _ = writeln!(s, "- and {} more", n - MAX_LISTED);
    }
    s.push('\n');
}

/// One line per set with a problem: its label, the problems' words and its manifest.
fn set_problems(s: &mut String, c: &CheckReport) {
    let sets: Vec<_> = c.sets.iter().filter(|x| !x.problems.is_empty()).collect();
    if sets.is_empty() {
        return;
    }
    let _ = writeln!(s, "### Sets that failed as sets\n");
    list(
        s,
        sets.iter().map(|x| {
            let words: Vec<String> = x.problems.iter().map(|p| headline(&p.words())).collect();
            format!(
                "**{}**: {} (manifest {})",
                markdown_escape(&x.label),
                markdown_escape(&clip(&words.join("; "))),
                markdown_escape(&x.manifest)
            )
        }),
    );
}

/// The sets' notes (another wmr version made the set; another adapter drew).
fn notes(s: &mut String, c: &CheckReport) {
    let all: Vec<String> = c
        .sets
        .iter()
        .flat_map(|x| x.notes.iter().map(move |n| (x, n)))
        .map(|(x, n)| {
            format!(
                "{}: {}",
                markdown_escape(&x.label),
                markdown_escape(&headline(n))
            )
        })
        .collect();
    if !all.is_empty() {
        let _ = writeln!(s, "### Notes\n");
        list(s, all.into_iter());
    }
}

/// The numbers of a failing image's row; empty cells for one that was not measured.
fn numbers(i: &ImageReport) -> String {
    if i.width == 0 {
        return " | | ".into();
    }
    let masked = if i.masked_pixels > 0 {
        format!(", {} masked", i.masked_pixels)
    } else {
        String::new()
    };
    format!(
        "{} | {} ({:.4} %){masked} | {}",
        i.max_channel_diff,
        i.diff_pixels,
        100.0 * i.diff_ratio,
        flip_mean(i)
    )
}

/// The pictures' cell of a failing image: thumbnails and links (local), or the files' names in
/// the artifact (summary).
fn pictures(i: &ImageReport, o: &MarkdownOptions) -> String {
    let (Some(d), Some(diff), Some(strip)) = (o.diff_dir, &i.diff_image, &i.strip_image) else {
        return String::new();
    };
    let name = markdown_escape(&i.name);
    match o.mode {
        ReportMode::Local => {
            let base = links::report_folder(o.report_path);
            let (st, df) = (
                links::link(&base, &d.join(strip)),
                links::link(&base, &d.join(diff)),
            );
            format!("[![{name}]({st})]({st}) [diff]({df})")
        }
        ReportMode::Summary => format!(
            "{} and {} in {}",
            markdown_escape(&in_artifact(d, strip)),
            markdown_escape(&in_artifact(d, diff)),
            artifact_words(o.artifact_url)
        ),
    }
}

/// The table of failing images, at most [`MARKDOWN_MAX_FAILURES`] rows.
fn failing_table(s: &mut String, c: &CheckReport, o: &MarkdownOptions) {
    let failing: Vec<&ImageReport> = c.report.images.iter().filter(|i| !i.passed).collect();
    if failing.is_empty() {
        return;
    }
    let _ = writeln!(s, "### Failing images\n");
    let _ = writeln!(
        s,
        "| image | result | max channel diff | pixels over threshold | FLIP mean | expected \\| actual \\| difference |"
    );
    let _ = writeln!(s, "| --- | --- | ---: | ---: | ---: | --- |");
    for i in failing.iter().take(MARKDOWN_MAX_FAILURES) {
        let _ = writeln!(
            s,
            "| {} | **FAIL**: {} | {} | {} |",
            markdown_escape(&i.name),
            markdown_escape(&clip(&i.failures.join("; "))),
            numbers(i),
            pictures(i, o)
        );
    }
    if failing.len() > MARKDOWN_MAX_FAILURES {
        let _ = writeln!(
            s,
            "\nand {} more failing images (the JSON report lists them all).",
            failing.len() - MARKDOWN_MAX_FAILURES
        );
    }
    s.push('\n');
}

/// The command that accepts everything that failed, and one per failing set.
fn accept_commands(s: &mut String, c: &CheckReport, dir_arg: &str) {
    if !accept::anything_to_accept(c) {
        return;
    }
    let sets = accept::failing_sets(c);
    let mut lines = vec![accept::command(dir_arg, &[])];
    lines.extend(
        sets.iter()
            .take(MAX_LISTED)
            .map(|x| accept::command(dir_arg, &[x.label.as_str()])),
    );
    let _ = writeln!(
        s,
        "### Accept\n\nTo accept every failing image (each set's settings kept), or one set's:\n"
    );
    s.push_str(&code_block(&lines.join("\n")));
    if sets.len() > MAX_LISTED {
        let _ = writeln!(s, "\nand {} more sets.", sets.len() - MAX_LISTED);
    }
}

#[cfg(test)]
#[path = "check_markdown_tests.rs"]
mod tests;
