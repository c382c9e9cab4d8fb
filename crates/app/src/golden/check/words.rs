//! A check's findings in words for the terminal: a failing image's line, a set-level
//! finding's line and the summary line. Names from outside are shown escaped; no line a
//! finding prints can begin with something a CI runner reads as a command.

use wmr_base::shown;
use wmr_output::compare::ImageReport;
use wmr_output::compare::check_report::{CheckReport, SetProblem, SetReport, counts_line};

/// A failing image's line: its measures when it was compared, else why it was not. The name
/// (from file names and the manifest) is shown escaped: it cannot start a line of its own.
pub fn failure_line(i: &ImageReport) -> String {
    let name = shown::text(&i.name);
    if i.width == 0 {
        format!("FAIL {name}: {}\n", shown::text(&i.failures.join("; ")))
    } else {
        wmr_output::compare::report::image_line(&ImageReport {
            name: name.into_owned(),
            ..i.clone()
        })
    }
}

/// `3 of 615 images differ in 2 of 30 sets; 1 set could not be checked`, or `all 615 images
/// match in 30 sets` ([`counts_line`]: images and set-level findings counted apart).
pub fn summary_line(r: &CheckReport) -> String {
    counts_line(r)
}

/// The line of a set-level finding.
///
/// A finding of several lines (a scenario error quotes its line) keeps its first line on the
/// `FAIL` line and indents the others, each escaped on its own, so none can begin a line.
pub fn problem_line(set: &SetReport, p: &SetProblem) -> String {
    let words = p.words();
    let mut lines = words.lines();
    let mut s = format!(
        "FAIL {}: {}\n",
        shown::text(&set.label),
        shown::text(lines.next().unwrap_or_default())
    );
    for more in lines {
        s.push_str(&format!("    {}\n", shown::text(more)));
    }
    s
}
