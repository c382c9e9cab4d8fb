//! `--html R.html`: a self-contained page that a browser shows with every picture loaded. The
//! browser test runs headless Chromium where it is installed (CI installs it, and with `CI` set
//! its absence fails the test); the page's own script reports on `load` whether every `<img>`
//! loaded and is visible, and the screenshot must not be blank.

use crate::common;

use std::path::Path;
use std::process::{Command, Output};

use common::browser::{chromium_for, headless, screenshot};
use image::{Rgba, RgbaImage};

fn wmr(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

/// A 64 x 48 picture: a grey gradient with a blue square at `x`.
fn picture(x: u32) -> RgbaImage {
    RgbaImage::from_fn(64, 48, |px, py| {
        if (x..x + 16).contains(&px) && (16..32).contains(&py) {
            Rgba([30, 60, 200, 255])
        } else {
            let v = 120 + (px + py) as u8;
            Rgba([v, v, v, 255])
        }
    })
}

fn save(img: &RgbaImage, path: &Path) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    img.save(path).unwrap();
}

/// Folders `exp` and `act` under `dir`: `failing` differs (the square moved), two images match.
fn folders(dir: &Path, failing: &str) {
    for side in ["exp", "act"] {
        save(&picture(8), &dir.join(side).join("a_same.png"));
        save(&picture(30), &dir.join(side).join("plots/b_same.png"));
    }
    save(&picture(8), &dir.join("exp").join(failing));
    save(&picture(20), &dir.join("act").join(failing));
}

/// The value of attribute `attr` of the element whose id is `id`, in serialized HTML.
fn attribute(html: &str, id: &str, attr: &str) -> Option<String> {
    let start = html.find(&format!("id=\"{id}\""))?;
    let tag = &html[html[..start].rfind('<')?..];
    let tag = &tag[..tag.find('>')?];
    let at = tag.find(&format!(" {attr}=\""))? + attr.len() + 3;
    Some(tag[at..at + tag[at..].find('"')?].to_string())
}

#[test]
fn the_page_embeds_the_failing_pictures_and_escapes_names() {
    let t = tempfile::tempdir().unwrap();
    let evil = "<img src=x onerror=alert(1)> & \"q\".png";
    folders(t.path(), evil);
    // Without --diff-dir the difference image is drawn for the page.
    let o = wmr(t.path(), &["compare", "exp", "act", "--html", "r.html"]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let page = std::fs::read_to_string(t.path().join("r.html")).unwrap();
    assert!(!page.contains("<img src=x"), "the name is escaped");
    assert!(page.contains("&lt;img src=x onerror=alert(1)&gt; &amp; &quot;q&quot;.png"));
    assert!(page.contains("1 of 3 images differ"));
    assert_eq!(page.matches("src=\"data:image/png;base64,").count(), 3);
    for label in ["expected", "actual", "difference"] {
        assert!(page.contains(&format!("<figcaption>{label}</figcaption>")));
    }
    assert!(page.contains("plots/b_same.png") && page.contains("a_same.png"));
    assert!(page.find("Failing images") < page.find("Passing images"));
    for remote in ["http://", "https://", "src=\"//"] {
        assert!(!page.contains(remote), "nothing is fetched: {remote}");
    }
    // With --diff-dir the page embeds the difference image that was written.
    let o = wmr(
        t.path(),
        &[
            "compare",
            "exp",
            "act",
            "--diff-dir",
            "d",
            "--html",
            "r2.html",
        ],
    );
    assert_eq!(o.status.code(), Some(1));
    let page2 = std::fs::read_to_string(t.path().join("r2.html")).unwrap();
    assert_eq!(page2.matches("src=\"data:image/png;base64,").count(), 3);
    // A passing comparison embeds no pictures and says so.
    std::fs::copy(
        t.path().join("exp").join(evil),
        t.path().join("act").join(evil),
    )
    .unwrap();
    let o = wmr(t.path(), &["compare", "exp", "act", "--html", "ok.html"]);
    assert_eq!(o.status.code(), Some(0));
    let ok = std::fs::read_to_string(t.path().join("ok.html")).unwrap();
    assert!(ok.contains("all 3 images match") && !ok.contains("data:image/png"));
}

#[test]
fn run_check_takes_html_too() {
    let o = wmr(Path::new("."), &["run", "--help"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("--html"));
}

#[test]
fn chromium_shows_every_picture_of_the_page() {
    let Some(browser) = chromium_for("--html") else {
        return;
    };
    let t = tempfile::tempdir().unwrap();
    folders(t.path(), "frames/robot & path.png");
    let page = t.path().join("report.html");
    let o = wmr(
        t.path(),
        &[
            "compare",
            "exp",
            "act",
            "--diff-dir",
            "diff",
            "--html",
            "report.html",
        ],
    );
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );

    let dom = headless(&browser, &page, &["--dump-dom".to_string()]);
    let status = |attr| attribute(&dom, "load-status", attr);
    assert_eq!(status("class").as_deref(), Some("ok"), "{dom}");
    assert_eq!(status("data-images").as_deref(), Some("3"), "{dom}");
    assert_eq!(
        status("data-loaded").as_deref(),
        Some("3"),
        "every <img> loaded"
    );
    assert_eq!(
        status("data-visible").as_deref(),
        Some("3"),
        "every <img> is visible"
    );
    assert!(dom.contains("All 3 pictures loaded."));
    assert!(dom.contains("robot &amp; path.png"));
    assert_eq!(
        attribute(&dom, "filters", "hidden"),
        None,
        "the script showed the filter"
    );
    let article = &dom[dom
        .find("<article class=\"failing\"")
        .expect("the failing image")..];
    let article = &article[..article.find("</article>").unwrap()];
    for label in ["expected", "actual", "difference"] {
        assert!(article.contains(&format!("<figcaption>{label}</figcaption>")));
        assert!(article.contains(&format!("alt=\"{label}: frames/robot &amp; path.png\"")));
    }

    let shot = t.path().join("shot.png");
    let img = screenshot(&browser, &page, &shot, (1200, 900));
    let inked = img
        .pixels()
        .filter(|p| p.0[..3].iter().any(|&c| c < 200))
        .count();
    assert!(
        inked > 1200 * 9,
        "the screenshot is not blank: {inked} dark pixels"
    );
    let keep = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report_html_screenshot.png");
    std::fs::copy(&shot, &keep).unwrap();
    eprintln!("screenshot: {}", keep.display());
}
