//! A comparison report as text: lines for the terminal and a markdown table for a CI job summary.

use std::fmt::Write as _;
use std::path::Path;

use super::{ImageReport, Report};

/// How the FLIP mean reads in a report: its value, or why it was not computed.
pub(super) fn flip_mean(i: &ImageReport) -> String {
    i.flip_mean
        .map_or_else(|| "not needed".to_string(), |m| format!("{m:.5}"))
}

/// One image's line of the text report. The name is shown with its control characters
/// escaped ([`wmr_base::shown::text`]), so a file name holding a newline or an escape sequence
/// stays on this one line and moves no cursor (the JSON report keeps it as it is).
pub fn image_line(i: &ImageReport) -> String {
    format!(
        "{} {}: max channel diff {}, {} pixels over threshold ({:.4} %), {} anti-aliased, FLIP mean {}{}\n",
        if i.passed { "PASS" } else { "FAIL" },
        wmr_base::shown::text(&i.name),
        i.max_channel_diff,
        i.diff_pixels,
        100.0 * i.diff_ratio,
        i.aa_pixels,
        flip_mean(i),
        if i.failures.is_empty() {
            String::new()
        } else {
            format!(" -- {}", i.failures.join("; "))
        }
    )
}

/// What the text report says after the images' lines: the missing files and the verdict.
pub fn tail(r: &Report) -> String {
    let mut s = String::new();
    let shown = wmr_base::shown::text;
    for m in &r.missing_in_actual {
        let _ = writeln!(s, "FAIL {}: missing from {}", shown(m), shown(&r.actual));
    }
    for m in &r.missing_in_expected {
        let _ = writeln!(
            s,
            "FAIL {}: not in {} (new file)",
            shown(m),
            shown(&r.expected)
        );
    }
    let failed = r.images.iter().filter(|i| !i.passed).count()
        + r.missing_in_actual.len()
        + r.missing_in_expected.len();
    let _ = writeln!(
        s,
        "{}: {} passed, {} failed",
        if r.passed {
            "images match"
        } else {
            "images differ"
        },
        r.images.iter().filter(|i| i.passed).count(),
        failed
    );
    s
}

/// One line per image and per missing file, then the verdict.
pub fn text(r: &Report) -> String {
    let mut s: String = r.images.iter().map(image_line).collect();
    s.push_str(&tail(r));
    s
}

/// How many failing rows (images, missing and new files) a markdown report lists at most.
pub const MARKDOWN_MAX_FAILURES: usize = 100;
/// How many passing images the markdown report's collapsed list names at most.
pub const MARKDOWN_MAX_PASSING: usize = 500;

/// `text` with every ASCII punctuation character markdown could read as markup escaped (and
/// line breaks flattened), so a file name shows as itself and cannot inject HTML or break a
/// table.
pub fn markdown_escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '\n' | '\r' => s.push(' '),
            '/' | '.' | '-' | ',' | ':' => s.push(c),
            c if c.is_ascii_punctuation() => {
                s.push('\\');
                s.push(c);
            }
            c => s.push(c),
        }
    }
    s
}

/// A relative path as a URL path: everything but unreserved characters and `/` percent-encoded.
pub fn url_path(path: &str) -> String {
    let mut s = String::with_capacity(path.len());
    for b in path.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            s.push(b as char);
        } else {
            let _ = write!(s, "%{b:02X}");
        }
    }
    s
}

/// How many images differ, and how many files are missing or new, in words.
pub fn counts_line(r: &Report) -> String {
    let total = r.images.len();
    let failing = r.images.iter().filter(|i| !i.passed).count();
    let mut s = if failing == 0 {
        format!("all {total} images match")
    } else {
        format!("{failing} of {total} images differ")
    };
    let (missing, new) = (r.missing_in_actual.len(), r.missing_in_expected.len());
    if missing > 0 {
        let _ = write!(s, ", {missing} missing from actual");
    }
    if new > 0 {
        let _ = write!(s, ", {new} new (not in expected)");
    }
    s
}

/// A markdown summary for a CI job summary: the counts, a table of the failing images (with
/// thumbnails of their strips and links to the difference images, relative to the folder of
/// `report_path` ([`super::links`]), where `diff_dir` holds them) and missing files, and the passing images in one collapsed
/// list.
pub fn markdown(r: &Report, report_path: &Path, diff_dir: Option<&Path>) -> String {
    let base = super::links::report_folder(report_path);
    let link = |rel: &str| -> String {
        match diff_dir {
            Some(d) => super::links::link(&base, &d.join(rel)),
            None => url_path(rel),
        }
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "## Image comparison: {}\n",
        if r.passed { "pass" } else { "FAIL" }
    );
    let _ = writeln!(s, "**{}**\n", counts_line(r));
    let _ = writeln!(
        s,
        "Expected `{}`, actual `{}`.\n",
        markdown_escape(&r.expected),
        markdown_escape(&r.actual)
    );
    let mut rows = Vec::new();
    for i in r.images.iter().filter(|i| !i.passed) {
        let name = markdown_escape(&i.name);
        let pictures = match (&i.diff_image, &i.strip_image) {
            (Some(d), Some(st)) => format!(
                "[![{name}]({})]({}) [diff]({})",
                link(st),
                link(st),
                link(d)
            ),
            _ => String::new(),
        };
        rows.push(format!(
            "| {name} | **FAIL**: {} | {} | {} ({:.4} %) | {} | {pictures} |",
            markdown_escape(&i.failures.join("; ")),
            i.max_channel_diff,
            i.diff_pixels,
            100.0 * i.diff_ratio,
            flip_mean(i),
        ));
    }
    for m in &r.missing_in_actual {
        let m = markdown_escape(m);
        rows.push(format!("| {m} | **FAIL**: missing from actual | | | | |"));
    }
    for m in &r.missing_in_expected {
        let m = markdown_escape(m);
        rows.push(format!("| {m} | **FAIL**: not in expected | | | | |"));
    }
    if !rows.is_empty() {
        let _ = writeln!(
            s,
            "| image | result | max channel diff | pixels over threshold | FLIP mean | expected \\| actual \\| difference |"
        );
        let _ = writeln!(s, "| --- | --- | ---: | ---: | ---: | --- |");
        for row in rows.iter().take(MARKDOWN_MAX_FAILURES) {
            let _ = writeln!(s, "{row}");
        }
        if rows.len() > MARKDOWN_MAX_FAILURES {
            let _ = writeln!(
                s,
                "\nand {} more failing files (the text or JSON report lists them all).",
                rows.len() - MARKDOWN_MAX_FAILURES
            );
        }
        s.push('\n');
    }
    passing_list(&mut s, r);
    s
}

/// The passing images: a count, and their names in a collapsed list.
pub(super) fn passing_list(s: &mut String, r: &Report) {
    let passing: Vec<&str> = r
        .images
        .iter()
        .filter(|i| i.passed)
        .map(|i| i.name.as_str())
        .collect();
    if passing.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "<details><summary>{} passing {}</summary>\n",
        passing.len(),
        if passing.len() == 1 {
            "image"
        } else {
            "images"
        }
    );
    for name in passing.iter().take(MARKDOWN_MAX_PASSING) {
        let _ = writeln!(s, "- {}", markdown_escape(name));
    }
    if passing.len() > MARKDOWN_MAX_PASSING {
        let _ = writeln!(s, "- and {} more", passing.len() - MARKDOWN_MAX_PASSING);
    }
    let _ = writeln!(s, "\n</details>");
}
