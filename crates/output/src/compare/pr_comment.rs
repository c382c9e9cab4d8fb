//! The body of a sticky pull-request comment for `wmr check` (`--pr-comment FILE`): a hidden
//! marker line a workflow finds the comment by, pass or fail, the counts, the failing sets and
//! images by name (the first [`MAX_NAMES`]), the command that accepts them and the artifact's
//! link. Never over [`MAX_BYTES`] (GitHub takes 65,536), whatever the names. Knows nothing of
//! GitHub's API.

use std::fmt::Write as _;

use super::accept;
use super::check_markdown::{artifact_words, clip, code_block, headline};
use super::check_report::{CheckReport, counts_line};
use super::report::markdown_escape;

/// The line a workflow finds its earlier comment by.
pub const MARKER: &str = "<!-- wmr-check -->";
/// How many failing names the comment lists.
pub const MAX_NAMES: usize = 20;
/// The comment's largest size in bytes.
pub const MAX_BYTES: usize = 60_000;
/// How many characters of one name the comment keeps.
const MAX_NAME_CHARS: usize = 300;

/// One name as a list item's text: escaped and cut.
fn shown_name(name: &str) -> String {
    let cut: String = name.chars().take(MAX_NAME_CHARS).collect();
    let dots = if cut.len() < name.len() { "..." } else { "" };
    format!("{}{dots}", markdown_escape(&cut))
}

/// The comment's Markdown for `c`; `dir_arg` is the checked folder as given, `artifact_url` the
/// page listing the artifact with the pictures and the HTML report.
pub fn body(c: &CheckReport, dir_arg: &str, artifact_url: Option<&str>) -> String {
    let mut s = format!("{MARKER}\n");
    let passed = c.passed();
    let _ = writeln!(
        s,
        "### {} wmr check: {}\n",
        if passed { "✅" } else { "❌" },
        if passed { "pass" } else { "FAIL" }
    );
    let _ = writeln!(s, "**{}**\n", markdown_escape(&counts_line(c)));
    if passed {
        return s;
    }
    if artifact_url.is_some() {
        let _ = writeln!(
            s,
            "The difference images and the HTML report (with boxes to pick what to accept) are in {}.\n",
            artifact_words(artifact_url)
        );
    }
    if accept::anything_to_accept(c) {
        let _ = writeln!(
            s,
            "To accept the failing images (each set's settings kept; `--only NAME,...` picks some):\n"
        );
        s.push_str(&code_block(&clip(&accept::command(dir_arg, &[]))));
        s.push('\n');
    }
    let mut names: Vec<String> = c
        .sets
        .iter()
        .filter(|x| !x.problems.is_empty())
        .map(|x| {
            let words: Vec<String> = x.problems.iter().map(|p| headline(&p.words())).collect();
            format!(
                "set **{}**: {}",
                shown_name(&x.label),
                shown_name(&words.join("; "))
            )
        })
        .collect();
    names.extend(
        c.report
            .images
            .iter()
            .filter(|i| !i.passed)
            .map(|i| shown_name(&i.name)),
    );
    names.extend(
        c.uncovered
            .iter()
            .map(|u| format!("no golden set: {}", shown_name(u))),
    );
    let _ = writeln!(s, "Failing:\n");
    for n in names.iter().take(MAX_NAMES) {
        let _ = writeln!(s, "- {n}");
    }
    if names.len() > MAX_NAMES {
        let _ = writeln!(s, "- and {} more", names.len() - MAX_NAMES);
    }
    bounded(s)
}

/// `s` cut at a line's end to at most [`MAX_BYTES`] (never reached with the limits above:
/// the last guard).
fn bounded(mut s: String) -> String {
    const CUT: &str = "\n(cut to fit a comment)\n";
    if s.len() <= MAX_BYTES {
        return s;
    }
    let mut at = MAX_BYTES - CUT.len();
    while !s.is_char_boundary(at) {
        at -= 1;
    }
    let at = s[..at].rfind('\n').unwrap_or(at);
    s.truncate(at);
    s.push_str(CUT);
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compare::check_report::SetProblem;
    use crate::compare::fixtures;

    #[test]
    fn names_the_failures_and_the_command_under_the_marker() {
        let c = fixtures::mixed();
        let b = body(
            &c,
            "goldens",
            Some("https://github.com/o/r/actions/runs/42"),
        );
        assert!(b.starts_with("<!-- wmr-check -->\n"), "{b}");
        assert!(b.contains("wmr check: FAIL"));
        assert!(b.contains(&markdown_escape(&counts_line(&c))));
        assert!(
            b.contains("- set **dave diff**: the run draws 57 frames"),
            "{b}"
        );
        assert!(
            b.contains("- set **judy-swerve**: goldens/judy-swerve/golden.toml"),
            "{b}"
        );
        assert!(b.contains("- carol-mecanum/frames/frame\\_0001.png"), "{b}");
        assert!(b.contains("- no golden set: scenarios/erin.toml"), "{b}");
        assert!(b.contains("```sh\nwmr check goldens --update\n```"), "{b}");
        assert!(
            b.contains("[artifact](<https://github.com/o/r/actions/runs/42>)"),
            "{b}"
        );
        let ok = fixtures::check(vec![fixtures::set("a", 0, 3, Vec::new())]);
        let b = body(&ok, "goldens", None);
        assert_eq!(
            b,
            "<!-- wmr-check -->\n### ✅ wmr check: pass\n\n**all 3 images match in 1 set**\n\n"
        );
    }

    #[test]
    fn stays_under_the_limit_whatever_the_names() {
        let long = "n".repeat(5000);
        let mut sets = Vec::new();
        for k in 0..200 {
            let label = format!("{long}{k}");
            let problems = vec![SetProblem::Invalid {
                message: "e".repeat(50_000),
            }];
            sets.push(fixtures::set(&label, 3, 1, problems));
        }
        let c = fixtures::check(sets);
        let b = body(&c, &"d".repeat(4000), None);
        assert!(b.len() <= MAX_BYTES, "{} bytes", b.len());
        assert!(
            b.contains("- and 780 more"),
            "200 sets + 600 images, 20 listed"
        );
        assert!(bounded("é".repeat(40_000)).len() <= MAX_BYTES);
    }
}
