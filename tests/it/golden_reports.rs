//! `wmr check`'s reports for pull requests, through the binary: the Markdown report's links and
//! pictures resolve from the report's own folder wherever it is (rendered by a real Markdown
//! parser), `--report-mode summary` links no file of the runner but the artifact's page,
//! `--pr-comment` writes a bounded body under its marker, and the HTML page's accept boxes give
//! the command for the ticked images (headless Chromium), with each image's own command shown
//! when JavaScript is off.

use crate::common;
use common::browser::{chromium_for, headless, screenshot};

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

use pulldown_cmark::{Event, Options, Parser, Tag};

const GITHUB: [&str; 3] = ["GITHUB_SERVER_URL", "GITHUB_REPOSITORY", "GITHUB_RUN_ID"];

/// The binary in `dir` with `env` set and GitHub's run variables removed otherwise.
fn wmr_env(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_wmr"));
    c.args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    for k in GITHUB {
        c.env_remove(k);
    }
    for (k, v) in env {
        c.env(k, v);
    }
    common::wait_within(c.spawn().unwrap(), Duration::from_secs(120), &args)
}

fn wmr(dir: &Path, args: &[&str]) -> Output {
    wmr_env(dir, args, &[])
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const SCENARIO: &str = "name = \"spin-test\"\n[robot]\nkind = \"differential\"\nwheel_radius = 0.2\nhalf_track = 0.5\n[sim]\ndt = 0.1\n[[segment]]\nduration = 10.0\nwheel_speeds = [0.5, 0.2]\n[render]\nstride = 5\n";

/// A golden set of small images whose scenario then changed: its later frames and plots fail.
fn failing_set() -> tempfile::TempDir {
    let t = tempfile::tempdir().unwrap();
    std::fs::create_dir(t.path().join(".git")).unwrap();
    std::fs::write(t.path().join("spin.toml"), SCENARIO).unwrap();
    let o = wmr(
        t.path(),
        &[
            "golden",
            "spin.toml",
            "--out",
            "g",
            "--size",
            "120x120",
            "--plot-size",
            "160x120",
            "-q",
        ],
    );
    assert!(o.status.success(), "{}", err(&o));
    let changed = SCENARIO.replace("[0.5, 0.2]", "[0.55, 0.2]");
    std::fs::write(t.path().join("spin.toml"), changed).unwrap();
    t
}

/// Every link and picture target of `md` as a CommonMark renderer (with GFM tables) reads it.
fn targets(md: &str) -> Vec<String> {
    Parser::new_ext(md, Options::ENABLE_TABLES)
        .filter_map(|e| match e {
            Event::Start(Tag::Link { dest_url, .. } | Tag::Image { dest_url, .. }) => {
                Some(dest_url.to_string())
            }
            _ => None,
        })
        .collect()
}

/// `%XX` decoded (the links' paths are percent-encoded).
fn decoded(s: &str) -> String {
    let mut out = Vec::new();
    let b = s.as_bytes();
    let mut k = 0;
    while k < b.len() {
        if b[k] == b'%' {
            out.push(
                u8::from_str_radix(std::str::from_utf8(&b[k + 1..k + 3]).unwrap(), 16).unwrap(),
            );
            k += 3;
        } else {
            out.push(b[k]);
            k += 1;
        }
    }
    String::from_utf8(out).unwrap()
}

/// Asserts that every target of the report at `report` (below `t`) is a file found from the
/// report's folder, and returns how many there are.
fn assert_links_resolve(t: &Path, report: &str) -> usize {
    let md = std::fs::read_to_string(t.join(report)).unwrap();
    let folder: PathBuf = t.join(report).parent().unwrap().to_path_buf();
    let found = targets(&md);
    for target in &found {
        assert!(
            !target.starts_with('/') && !target.contains(':'),
            "{target}"
        );
        let file = folder.join(decoded(target));
        assert!(file.is_file(), "{target} from {}:\n{md}", folder.display());
    }
    found.len()
}

#[test]
fn every_link_of_the_report_resolves_from_its_own_folder() {
    let t = failing_set();
    // (report, diff folder): a subfolder, a sibling folder, the diffs inside the report's.
    for (report, diffs) in [
        ("sub/summary.md", "diffs"),
        ("a/summary.md", "b/diffs"),
        ("rep/summary.md", "rep/diffs"),
    ] {
        std::fs::create_dir_all(t.path().join(report).parent().unwrap()).unwrap();
        let o = wmr(
            t.path(),
            &[
                "check",
                "g",
                "--diff-dir",
                diffs,
                "--report",
                report,
                "--html",
                "r.html",
            ],
        );
        assert_eq!(o.status.code(), Some(1), "{}", err(&o));
        let n = assert_links_resolve(t.path(), report);
        assert!(n >= 4, "thumbnails, links and the page: {n}");
    }
    // A report folder reached through a link to a deeper folder: the links are the ones a
    // browser follows from where the file really is.
    std::fs::create_dir_all(t.path().join("a/b")).unwrap();
    std::os::unix::fs::symlink("a/b", t.path().join("deep")).unwrap();
    let o = wmr(
        t.path(),
        &["check", "g", "--diff-dir", "diffs", "--report", "deep/s.md"],
    );
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    assert!(assert_links_resolve(t.path(), "deep/s.md") >= 3);
    let md = std::fs::read_to_string(t.path().join("sub/summary.md")).unwrap();
    assert!(md.contains("](../diffs/spin-test/frames/"), "{md}");
    assert!(md.contains("[HTML report](../r.html)"), "{md}");
    assert!(
        md.contains("```sh\nwmr check g --update\nwmr check g --update --only spin-test\n```"),
        "{md}"
    );

    // `wmr compare --report` links the same way.
    let o = wmr(
        t.path(),
        &[
            "compare",
            "g/spin-test",
            "g/spin-test",
            "--report",
            "sub/c.md",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    std::fs::create_dir_all(t.path().join("x")).unwrap();
    for f in ["exp", "act"] {
        std::fs::create_dir_all(t.path().join(f)).unwrap();
    }
    let frames = t.path().join("g/spin-test/frames");
    let mut pngs: Vec<_> = std::fs::read_dir(&frames)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    pngs.sort();
    std::fs::copy(&pngs[0], t.path().join("exp/a.png")).unwrap();
    std::fs::copy(&pngs[1], t.path().join("act/a.png")).unwrap();
    let o = wmr(
        t.path(),
        &[
            "compare",
            "exp",
            "act",
            "--diff-dir",
            "d",
            "--report",
            "x/c.md",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    assert_eq!(assert_links_resolve(t.path(), "x/c.md"), 3);
}

#[test]
fn a_job_summary_links_the_artifact_and_no_file_of_the_runner() {
    let t = failing_set();
    let run = [
        ("GITHUB_SERVER_URL", "https://github.com"),
        ("GITHUB_REPOSITORY", "o/course"),
        ("GITHUB_RUN_ID", "42"),
    ];
    let args = [
        "check",
        "g",
        "--diff-dir",
        "diffs",
        "--html",
        "r.html",
        "--report",
        "s.md",
        "--report-mode",
        "summary",
    ];
    let o = wmr_env(t.path(), &args, &run);
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    let md = std::fs::read_to_string(t.path().join("s.md")).unwrap();
    let found = targets(&md);
    let url = "https://github.com/o/course/actions/runs/42";
    assert!(!found.is_empty(), "{md}");
    assert!(found.iter().all(|t| t == url), "{found:?}");
    assert!(
        md.contains("diffs/spin\\-test/frames/") || md.contains("diffs/spin-test/frames/"),
        "{md}"
    );
    assert!(md.contains(".strip.png and diffs/"), "{md}");
    // --artifact-url wins over the variables; without either nothing is linked.
    let mut with_url = args.to_vec();
    with_url.extend(["--artifact-url", "https://ci.example/run/7"]);
    let o = wmr_env(t.path(), &with_url, &run);
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    let md = std::fs::read_to_string(t.path().join("s.md")).unwrap();
    assert!(
        targets(&md).iter().all(|t| t == "https://ci.example/run/7"),
        "{md}"
    );
    let o = wmr(t.path(), &args);
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    let md = std::fs::read_to_string(t.path().join("s.md")).unwrap();
    assert!(targets(&md).is_empty(), "{md}");
    let o = wmr(
        t.path(),
        &["check", "g", "--artifact-url", "javascript:alert(1)"],
    );
    common::assert_refused(&o, &["--artifact-url"]);
}

#[test]
fn the_pr_comment_names_the_failures_under_its_marker() {
    let t = failing_set();
    let o = wmr(
        t.path(),
        &[
            "check",
            "g",
            "--pr-comment",
            "pr.md",
            "--artifact-url",
            "https://ci.example/r/1",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("pr comment: pr.md"),
        "{o:?}"
    );
    let b = std::fs::read_to_string(t.path().join("pr.md")).unwrap();
    assert!(b.starts_with("<!-- wmr-check -->\n"), "{b}");
    assert!(
        b.contains("wmr check: FAIL") && b.contains("images differ in 1 of 1 set"),
        "{b}"
    );
    assert!(b.contains("- spin-test/frames/frame\\_0020.png"), "{b}");
    assert!(b.contains("```sh\nwmr check g --update\n```"), "{b}");
    assert!(b.contains("[artifact](<https://ci.example/r/1>)"), "{b}");
    assert!(b.len() <= 60_000);
    // The same path twice is refused before anything is written.
    let o = wmr(
        t.path(),
        &["check", "g", "--pr-comment", "x.md", "--report", "x.md"],
    );
    common::assert_refused(&o, &["--pr-comment", "--report"]);
    assert!(!t.path().join("x.md").exists());
    // A pass says so.
    std::fs::write(t.path().join("spin.toml"), SCENARIO).unwrap();
    let o = wmr(t.path(), &["check", "g", "--pr-comment", "pr.md", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let b = std::fs::read_to_string(t.path().join("pr.md")).unwrap();
    assert!(
        b.contains("wmr check: pass") && b.contains("all 7 images match in 1 set"),
        "{b}"
    );
}

/// The text of the element with id `id` in `dom` (no nested markup).
fn text_of(dom: &str, id: &str) -> String {
    let start = dom
        .find(&format!("id=\"{id}\""))
        .unwrap_or_else(|| panic!("{id}: {dom}"));
    let from = start + dom[start..].find('>').unwrap() + 1;
    dom[from..from + dom[from..].find('<').unwrap()].to_string()
}

#[test]
fn the_page_gives_the_command_for_the_ticked_images() {
    let t = failing_set();
    let o = wmr(
        t.path(),
        &["check", "g", "--diff-dir", "d", "--html", "r.html"],
    );
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    let page = std::fs::read_to_string(t.path().join("r.html")).unwrap();
    // Without JavaScript: each failing image lists its own command; the panel is hidden.
    let statics: Vec<&str> = page
        .match_indices("Accept: <code>")
        .map(|(k, m)| {
            let s = &page[k + m.len()..];
            &s[..s.find("</code>").unwrap()]
        })
        .collect();
    let failing = page.matches("<article class=\"failing\"").count();
    assert!(failing >= 2, "{page}");
    assert_eq!(statics.len(), failing);
    assert!(
        statics
            .iter()
            .all(|c| c.starts_with("wmr check g --update --only spin-test/")),
        "{statics:?}"
    );
    assert!(page.contains("<section id=\"accept-panel\" hidden>"));
    let only: Vec<String> = statics
        .iter()
        .map(|c| c.rsplit_once(' ').unwrap().1.to_string())
        .collect();

    let Some(browser) = chromium_for("the accept boxes") else {
        return;
    };
    // With JavaScript: tick the first two boxes as a user would, then read the command.
    let ticked = t.path().join("ticked.html");
    let clicks = "<script>document.querySelectorAll('input.accept-tick').forEach(function (b, k) \
                  { if (k < 2) { b.click(); } });</script>\n</body>";
    std::fs::write(&ticked, page.replace("</body>", clicks)).unwrap();
    let dom = headless(&browser, &ticked, &["--dump-dom".to_string()]);
    assert_eq!(
        text_of(&dom, "accept-command"),
        format!("wmr check g --update --only {},{}", only[0], only[1]),
        "{dom}"
    );
    assert!(
        dom.contains("<section id=\"accept-panel\" data-ticked=\"2\">"),
        "{dom}"
    );
    assert!(text_of(&dom, "accept-what").contains("accepts the 2 ticked"));
    assert!(
        !dom.contains("<span class=\"accept-static\">Accept:"),
        "the static commands are hidden"
    );
    // Untouched, the command accepts everything.
    let dom = headless(
        &browser,
        &t.path().join("r.html"),
        &["--dump-dom".to_string()],
    );
    assert_eq!(text_of(&dom, "accept-command"), "wmr check g --update");
    // JavaScript off (Chromium's switch for it stops --dump-dom too): the page without its
    // script keeps the static commands and the hidden panel.
    let nojs = t.path().join("nojs.html");
    let cut = page.find("<script>").unwrap();
    std::fs::write(&nojs, format!("{}</body>\n</html>\n", &page[..cut])).unwrap();
    let dom = headless(&browser, &nojs, &["--dump-dom".to_string()]);
    assert!(
        dom.contains("<section id=\"accept-panel\" hidden=\"\">"),
        "{dom}"
    );
    assert_eq!(
        dom.matches("<span class=\"accept-static\">Accept:").count(),
        failing
    );
    let shot = t.path().join("nojs.png");
    screenshot(&browser, &nojs, &shot, (1200, 900));
    let keep = Path::new(env!("CARGO_TARGET_TMPDIR")).join("golden_reports_nojs.png");
    std::fs::copy(&shot, &keep).unwrap();

    let shot = t.path().join("shot.png");
    let img = screenshot(&browser, &ticked, &shot, (1200, 900));
    let inked = img
        .pixels()
        .filter(|p| p.0[..3].iter().any(|&c| c < 200))
        .count();
    assert!(inked > 1200 * 9, "the screenshot is not blank: {inked}");
    let keep = Path::new(env!("CARGO_TARGET_TMPDIR")).join("golden_reports_accept.png");
    std::fs::copy(&shot, &keep).unwrap();
    eprintln!("screenshot: {}", keep.display());
}

#[test]
fn sets_that_fail_as_sets_are_entries_of_their_own_in_every_report() {
    let t = failing_set();
    let p = t.path();
    // A second set whose scenario then gets a typo, a third whose run draws more frames.
    let bob = SCENARIO.replace("spin-test", "bob");
    let carol = SCENARIO.replace("spin-test", "carol");
    std::fs::write(p.join("bob.toml"), &bob).unwrap();
    std::fs::write(p.join("carol.toml"), &carol).unwrap();
    for s in ["bob.toml", "carol.toml"] {
        let o = wmr(
            p,
            &[
                "golden",
                s,
                "--out",
                "g",
                "--size",
                "120x120",
                "--plot-size",
                "160x120",
                "-q",
            ],
        );
        assert!(o.status.success(), "{}", err(&o));
    }
    std::fs::write(p.join("bob.toml"), bob.replace("half_track", "half_trak")).unwrap();
    std::fs::write(
        p.join("carol.toml"),
        carol.replace("duration = 10.0", "duration = 12.0"),
    )
    .unwrap();
    let o = wmr(
        p,
        &[
            "check",
            "g",
            "--diff-dir",
            "d",
            "--report",
            "r.md",
            "--html",
            "r.html",
            "--pr-comment",
            "pr.md",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    let md = std::fs::read_to_string(p.join("r.md")).unwrap();
    let line = md
        .lines()
        .find(|l| l.starts_with("- **bob**: "))
        .unwrap_or_else(|| panic!("{md}"));
    assert!(
        line.contains("half\\_trak") && line.ends_with("(manifest g/bob/golden.toml)"),
        "{line}"
    );
    let carol_line = md
        .lines()
        .find(|l| l.starts_with("- **carol**: "))
        .unwrap_or_else(|| panic!("{md}"));
    assert!(carol_line.contains("frames"), "{carol_line}");
    assert!(
        !md.contains("| bob |") && !md.contains("| 0 | 0 (0.0000 %)"),
        "{md}"
    );
    assert!(md.contains("wmr check g --update --only carol\n"), "{md}");
    assert!(
        !md.contains("--only bob"),
        "a broken scenario is fixed, not accepted: {md}"
    );
    assert_eq!(
        assert_links_resolve(p, "r.md") % 3,
        1,
        "three per image and the page"
    );

    let page = std::fs::read_to_string(p.join("r.html")).unwrap();
    assert!(page.contains("<article class=\"failing set-problem\" id=\"set-bob\">"));
    assert!(page.contains("<article class=\"failing set-problem\" id=\"set-carol\">"));
    assert!(
        !page.contains("0 x 0") && !page.contains("not a PNG file"),
        "{page}"
    );
    assert!(page.contains("data-only=\"carol\""), "the set's own box");
    assert!(!page.contains("data-only=\"bob\""));

    let b = std::fs::read_to_string(p.join("pr.md")).unwrap();
    assert!(b.contains("- set **bob**: g/bob/golden.toml"), "{b}");
    assert!(b.contains("- set **carol**: "), "{b}");
}
