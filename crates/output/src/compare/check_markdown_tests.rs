//! The check's Markdown report, rendered by a real Markdown parser: every link and picture
//! resolves to a file from the report's own folder (local), none points at a file (summary),
//! the sets' problems are lines of their own, and the size is bounded.

use std::path::{Path, PathBuf};

use pulldown_cmark::{Event, Options, Parser, Tag, TagEnd};

use super::*;
use crate::compare::fixtures;

/// Every link and picture target of `md`, as a CommonMark + GFM-tables renderer reads them.
pub(crate) fn targets(md: &str) -> Vec<String> {
    Parser::new_ext(md, Options::ENABLE_TABLES)
        .filter_map(|e| match e {
            Event::Start(Tag::Link { dest_url, .. } | Tag::Image { dest_url, .. }) => {
                Some(dest_url.to_string())
            }
            _ => None,
        })
        .collect()
}

/// `%XX` decoded.
fn percent_decoded(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut k = 0;
    while k < b.len() {
        if b[k] == b'%' && k + 2 < b.len() + 1 {
            let hex = std::str::from_utf8(&b[k + 1..k + 3]).unwrap();
            out.push(u8::from_str_radix(hex, 16).unwrap());
            k += 3;
        } else {
            out.push(b[k]);
            k += 1;
        }
    }
    String::from_utf8(out).unwrap()
}

/// The text a renderer shows of `md` (HTML blocks left out).
fn rendered_text(md: &str) -> String {
    Parser::new_ext(md, Options::ENABLE_TABLES)
        .filter_map(|e| match e {
            Event::Text(t) | Event::Code(t) => Some(t.to_string()),
            Event::End(TagEnd::Strong | TagEnd::Emphasis | TagEnd::Link | TagEnd::Image) => None,
            Event::SoftBreak | Event::HardBreak | Event::End(_) => Some("\n".into()),
            _ => None,
        })
        .collect()
}

/// Writes every difference image and strip of `c` below `diff`, and the page.
fn write_files(c: &CheckReport, diff: &Path, html: &Path) {
    for i in &c.report.images {
        for rel in [&i.diff_image, &i.strip_image].into_iter().flatten() {
            let p = diff.join(rel);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(p, b"png").unwrap();
        }
    }
    std::fs::create_dir_all(html.parent().unwrap()).unwrap();
    std::fs::write(html, b"<html>").unwrap();
}

fn options<'a>(report: &'a Path, diff: &'a Path, html: &'a Path) -> MarkdownOptions<'a> {
    MarkdownOptions {
        report_path: report,
        diff_dir: Some(diff),
        html: Some(html),
        mode: ReportMode::Local,
        artifact_url: None,
        dir_arg: "goldens",
    }
}

#[test]
fn every_link_resolves_from_the_reports_folder_wherever_it_is() {
    let t = tempfile::tempdir().unwrap();
    let root = t.path();
    let c = fixtures::mixed();
    // (report, diff folder, page): in a subfolder, in a sibling, diffs inside the report's
    // folder, and the same written with `..` in it.
    let layouts: [(PathBuf, PathBuf, PathBuf); 4] = [
        (
            root.join("sub/summary.md"),
            root.join("diffs"),
            root.join("r.html"),
        ),
        (
            root.join("a/summary.md"),
            root.join("b/diffs"),
            root.join("b/r.html"),
        ),
        (
            root.join("rep/summary.md"),
            root.join("rep/diffs"),
            root.join("rep/r.html"),
        ),
        (
            root.join("x/../y/s.md"),
            root.join("y/../d"),
            root.join("y/p.html"),
        ),
    ];
    for (report, diff, html) in &layouts {
        write_files(&c, diff, html);
        std::fs::create_dir_all(links::absolute(report).parent().unwrap()).unwrap();
        let md = markdown(&c, &options(report, diff, html));
        let found = targets(&md);
        // Two per failing image (thumbnail and its link) plus the difference, and the page.
        assert_eq!(found.len(), 3 * 2 + 1, "{md}");
        let folder = links::absolute(report.parent().unwrap());
        for target in &found {
            assert!(!target.starts_with('/'), "relative: {target}");
            let file = links::absolute(&folder.join(percent_decoded(target)));
            assert!(file.is_file(), "{target} from {}: {md}", folder.display());
        }
    }
    // A sibling folder is reached through `..`.
    let (report, diff, html) = &layouts[1];
    let md = markdown(&c, &options(report, diff, html));
    assert!(
        md.contains("(../b/diffs/carol-mecanum/frames/frame_0000.strip.png)"),
        "{md}"
    );
}

#[test]
fn sets_notes_and_scenarios_are_lines_of_their_own() {
    let c = fixtures::mixed();
    let (r, d, h) = (Path::new("r.md"), Path::new("d"), Path::new("r.html"));
    let md = markdown(&c, &options(r, d, h));
    let text = rendered_text(&md);
    assert!(
        text.contains("2 of 11 images differ in 1 of 4 sets; 1 set draws a different number of frames; 1 set could not be checked; 1 scenario has no golden set"),
        "{text}"
    );
    assert!(
        text.contains("dave diff: the run draws 57 frames, the golden set was made from 56 (manifest goldens/dave diff/golden.toml)"),
        "{text}"
    );
    assert!(text.contains("judy-swerve: goldens/judy-swerve/golden.toml: key `scenario`"));
    assert!(
        text.contains("key `half_trak` (manifest goldens/judy-swerve/golden.toml)"),
        "the headline only, on the set's line: {text}"
    );
    assert!(!text.contains("5 | half_trak"), "{text}");
    assert!(text.contains("alice: made by wmr 0.0.9, checked by wmr 0.1.0"));
    assert!(text.contains("scenarios/erin.toml"));
    // Images only in the table: no row for a set.
    assert_eq!(md.matches("| **FAIL**").count(), 2, "{md}");
    assert!(!md.contains("| 0 | 0 (0.0000 %)"), "{md}");
    assert!(md.contains("| 12 (0.0019 %), 340 masked |"), "{md}");
    assert!(md.contains("<summary>9 passing images</summary>"), "{md}");
    // The accept commands: everything, then each set that --update can accept.
    assert!(
        text.contains(
            "wmr check goldens --update\nwmr check goldens --update --only carol-mecanum\n\
             wmr check goldens --update --only 'dave diff'\n"
        ),
        "{text}"
    );
    assert!(
        !text.contains("--only judy-swerve"),
        "an invalid set needs a fix"
    );
}

#[test]
fn a_summary_links_no_file_of_the_runner() {
    let c = fixtures::mixed();
    let (r, d, h) = (
        Path::new("r.md"),
        Path::new("diffs"),
        Path::new("out/r.html"),
    );
    let url = "https://github.com/o/r/actions/runs/42";
    let mut o = options(r, d, h);
    o.mode = ReportMode::Summary;
    o.artifact_url = Some(url);
    let md = markdown(&c, &o);
    let found = targets(&md);
    assert!(!found.is_empty());
    assert!(
        found.iter().all(|t| t == url),
        "only the artifact: {found:?}"
    );
    let text = rendered_text(&md);
    assert!(
        text.contains("diffs/carol-mecanum/frames/frame_0000.strip.png and diffs/carol-mecanum/frames/frame_0000.diff.png in the artifact"),
        "{text}"
    );
    assert!(
        text.contains("The HTML report r.html in the artifact"),
        "{text}"
    );
    assert!(!md.contains("runner"), "no path of the runner: {md}");
    o.artifact_url = None;
    let md = markdown(&c, &o);
    assert!(targets(&md).is_empty(), "{md}");
    assert!(!md.contains("!["));
}

#[test]
fn hostile_names_stay_text_and_the_report_is_bounded() {
    let evil = "x|<img src=x onerror=alert(1)>`](javascript:alert(1))\n# h";
    let mut sets = vec![fixtures::set(evil, 1, 0, Vec::new())];
    for k in 0..300 {
        sets.push(fixtures::set(&format!("s{k:03}"), 2, 30, Vec::new()));
    }
    let c = fixtures::check(sets);
    let (r, d, h) = (Path::new("r.md"), Path::new("d"), Path::new("r.html"));
    let md = markdown(&c, &options(r, d, h));
    assert!(md.len() < 200_000, "{} bytes", md.len());
    assert_eq!(md.matches("| **FAIL**").count(), MARKDOWN_MAX_FAILURES);
    assert!(md.contains("and 501 more failing images"), "{md}");
    assert!(md.contains("- and 8500 more"));
    for t in targets(&md) {
        assert!(!t.contains(':'), "no scheme: {t}");
    }
    let html_events = Parser::new_ext(&md, Options::ENABLE_TABLES)
        .filter(|e| matches!(e, Event::Html(_) | Event::InlineHtml(_)))
        .map(|e| format!("{e:?}"))
        .filter(|e| !e.contains("details") && !e.contains("summary"))
        .count();
    assert_eq!(
        html_events,
        0,
        "no HTML from a name: {:?}",
        Parser::new_ext(&md, Options::ENABLE_TABLES)
            .filter(|e| matches!(e, Event::Html(_) | Event::InlineHtml(_)))
            .collect::<Vec<_>>()
    );
    // The accept command quotes the name on one line.
    assert!(md.contains("--only $'x|<img"), "{md}");
}
