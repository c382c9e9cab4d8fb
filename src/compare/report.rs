//! A comparison report as text: lines for the terminal and a markdown table for a CI job summary.

use std::fmt::Write as _;
use std::path::Path;

use super::{ImageReport, Report};

/// How the FLIP mean reads in a report: its value, or why it was not computed.
fn flip_mean(i: &ImageReport) -> String {
    i.flip_mean
        .map_or_else(|| "not needed".to_string(), |m| format!("{m:.5}"))
}

/// One image's line of the text report.
pub fn image_line(i: &ImageReport) -> String {
    format!(
        "{} {}: max channel diff {}, {} pixels over threshold ({:.4} %), {} anti-aliased, FLIP mean {}{}\n",
        if i.passed { "PASS" } else { "FAIL" },
        i.name,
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
    for m in &r.missing_in_actual {
        let _ = writeln!(s, "FAIL {m}: missing from {}", r.actual);
    }
    for m in &r.missing_in_expected {
        let _ = writeln!(s, "FAIL {m}: not in {} (new file)", r.expected);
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

/// A markdown summary, with links to the difference images relative to `report_path`.
pub fn markdown(r: &Report, report_path: &Path, diff_dir: Option<&Path>) -> String {
    let base = report_path.parent().unwrap_or(Path::new(""));
    let link = |rel: &str| -> String {
        let Some(d) = diff_dir else {
            return rel.to_string();
        };
        let full = d.join(rel);
        let p = full
            .strip_prefix(base)
            .map(|p| p.to_path_buf())
            .unwrap_or(full);
        p.to_string_lossy().replace('\\', "/")
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "## Image comparison: {}\n",
        if r.passed { "pass" } else { "FAIL" }
    );
    let _ = writeln!(s, "Expected `{}`, actual `{}`.\n", r.expected, r.actual);
    let _ = writeln!(
        s,
        "| image | result | max diff | pixels over threshold | anti-aliased | FLIP mean | difference |"
    );
    let _ = writeln!(s, "| --- | --- | ---: | ---: | ---: | ---: | --- |");
    for i in &r.images {
        let diff = match (&i.diff_image, &i.strip_image) {
            (Some(d), Some(st)) => format!("[diff]({}) [strip]({})", link(d), link(st)),
            _ => String::new(),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} ({:.4} %) | {} | {} | {} |",
            i.name,
            if i.passed { "pass" } else { "**FAIL**" },
            i.max_channel_diff,
            i.diff_pixels,
            100.0 * i.diff_ratio,
            i.aa_pixels,
            flip_mean(i),
            diff
        );
    }
    for m in &r.missing_in_actual {
        let _ = writeln!(s, "| {m} | **FAIL**: missing from actual | | | | | |");
    }
    for m in &r.missing_in_expected {
        let _ = writeln!(s, "| {m} | **FAIL**: not in expected | | | | | |");
    }
    s
}
