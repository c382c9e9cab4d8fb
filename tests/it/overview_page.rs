//! `DIR/index.html`, the overview page every run writes, in a real browser. For every built-in
//! scenario (drawn small and with few frames so CI stays quick), headless Chromium opens a copy
//! of the page with a checking script appended, in the same folder so its relative links
//! resolve the same: every `<img>` must have loaded (complete, naturalWidth > 0) and every
//! `<video>` its data (readyState >= 2, videoWidth > 0); then a screenshot of the page itself
//! must show ink and the plots' colours. The page needs no script: the one here only reports.
//! Where Chromium is not installed the browser part is skipped, unless `CI` is set (then it
//! fails: `.ci/run` installs Chromium).

use crate::common;

use std::path::{Path, PathBuf};

use common::browser::{chromium_for, headless, screenshot};
use wmr_app::run::{RunOptions, VectorFormats, run_scenario};
use wmr_app::scenario::{RendererChoice, Scenario, builtin};

/// Appended to a copy of the page: once the page has loaded and every video has its data (or
/// gave up), writes what loaded into `#load-status`.
const CHECK: &str = r#"<div id="load-status" class="pending"></div>
<script>
addEventListener("load", () => {
  const status = document.getElementById("load-status");
  const images = [...document.images];
  const videos = [...document.querySelectorAll("video")];
  let tries = 0;
  const report = () => {
    const settled = videos.every(v => v.readyState >= 2 || v.error);
    if (!settled && tries++ < 50) { setTimeout(report, 100); return; }
    const loaded = images.filter(i => i.complete && i.naturalWidth > 0);
    const playable = videos.filter(v => v.readyState >= 2 && v.videoWidth > 0);
    status.dataset.images = images.length;
    status.dataset.loaded = loaded.length;
    status.dataset.videos = videos.length;
    status.dataset.playable = playable.length;
    status.dataset.broken = images.filter(i => !loaded.includes(i))
      .map(i => i.getAttribute("src")).join(" ");
    status.className = loaded.length === images.length && playable.length === videos.length
      ? "ok" : "bad";
  };
  report();
});
</script>
"#;

/// The value of attribute `attr` of the element whose id is `id`, in serialized HTML.
fn attribute(html: &str, id: &str, attr: &str) -> Option<String> {
    let start = html.find(&format!("id=\"{id}\""))?;
    let tag = &html[html[..start].rfind('<')?..];
    let tag = &tag[..tag.find('>')?];
    let at = tag.find(&format!(" {attr}=\""))? + attr.len() + 3;
    Some(tag[at..at + tag[at..].find('"')?].to_string())
}

/// What a test run writes besides frames and PNG plots.
#[derive(Clone, Copy, Default)]
struct Extras {
    gif: bool,
    video: bool,
    vector: bool,
}

/// Runs built-in scenario `name` into `dir` on the CPU renderer with small pictures and about
/// eight frames (the page is what is tested, not the drawing).
fn small_run(name: &str, dir: &Path, extras: Extras, frames: bool) {
    let mut sc = Scenario::from_path_or_builtin(name).unwrap();
    let rows = sc.simulation.total_steps() + 1;
    sc.render.stride = rows.div_ceil(8).max(1);
    sc.render.width = 240;
    sc.render.height = 240;
    sc.render.plot_width = 360;
    sc.render.plot_height = 270;
    let opts = RunOptions {
        out: Some(dir.to_path_buf()),
        frames,
        gif: extras.gif,
        video: extras.video,
        vector: VectorFormats {
            svg: extras.vector,
            pdf: extras.vector,
        },
        renderer: Some(RendererChoice::Cpu),
        ..RunOptions::default()
    };
    let outcome = run_scenario(sc, &opts).unwrap();
    assert_eq!(
        outcome.files.last(),
        Some(&dir.join("index.html")),
        "the page is the run's last file"
    );
}

/// Opens `dir/index.html` (through a checking copy) and asserts that everything loaded;
/// returns (images, videos).
fn check_loads(browser: &Path, dir: &Path) -> (usize, usize) {
    let page = std::fs::read_to_string(dir.join("index.html")).unwrap();
    let checked = page.replacen("</body>", &format!("{CHECK}</body>"), 1);
    assert_ne!(checked, page, "the page has a body");
    let copy = dir.join("index.check.html");
    std::fs::write(&copy, checked).unwrap();
    let dom = headless(browser, &copy, &["--dump-dom".to_string()]);
    std::fs::remove_file(&copy).unwrap();
    let status = |attr| attribute(&dom, "load-status", attr).unwrap_or_default();
    let count = |attr| status(attr).parse::<usize>().unwrap();
    assert_eq!(
        status("class"),
        "ok",
        "{}: broken images [{}], {} of {} videos playable",
        dir.display(),
        status("data-broken"),
        status("data-playable"),
        status("data-videos")
    );
    assert_eq!(count("data-loaded"), count("data-images"));
    (count("data-images"), count("data-videos"))
}

/// A screenshot of the page itself: not blank, and showing the plots' and frames' colours.
fn check_screenshot(browser: &Path, dir: &Path) -> PathBuf {
    let shot = dir.with_extension("png");
    let img = screenshot(browser, &dir.join("index.html"), &shot, (1280, 1400));
    let inked = img
        .pixels()
        .filter(|p| p.0[..3].iter().any(|&c| c < 160))
        .count();
    // Colour, not grey: the path's and the plots' lines.
    let coloured = img
        .pixels()
        .filter(|p| {
            let [r, g, b, _] = p.0.map(i32::from);
            r.max(g).max(b) - r.min(g).min(b) > 80
        })
        .count();
    assert!(
        inked > 1280 * 20 && coloured > 500,
        "{}: the screenshot shows the page: {inked} dark, {coloured} coloured pixels",
        shot.display()
    );
    shot
}

#[test]
fn every_builtin_scenarios_page_loads_in_chromium() {
    let Some(browser) = chromium_for("index.html") else {
        return;
    };
    let t = tempfile::tempdir().unwrap();
    for (i, b) in builtin::ALL.iter().enumerate() {
        let dir = t.path().join(b.name);
        // A few with a GIF, some with the MP4 (the GIF inside it as the fallback), some with
        // SVG and PDF copies of the plots, which the page links but does not show.
        let extras = Extras {
            gif: i % 5 == 0,
            video: i % 3 == 0,
            vector: i % 4 == 1,
        };
        small_run(b.name, &dir, extras, true);
        let page = std::fs::read_to_string(dir.join("index.html")).unwrap();
        assert_eq!(
            page.contains("src=\"animation.gif\""),
            extras.gif,
            "{}",
            b.name
        );
        assert_eq!(
            page.contains("src=\"animation.mp4\""),
            extras.video,
            "{}",
            b.name
        );
        assert_eq!(page.contains(".pdf\">PDF</a>"), extras.vector, "{}", b.name);
        let (images, videos) = check_loads(&browser, &dir);
        assert_eq!(videos, usize::from(extras.video), "{}: the video", b.name);
        let plots = std::fs::read_dir(dir.join("plots"))
            .unwrap()
            .filter(|e| e.as_ref().unwrap().path().extension().unwrap() == "png")
            .count();
        // The animation's picture: the first frame or the GIF, which stands inside the video
        // when there is one (a browser loads it even where it plays the video).
        assert_eq!(images, plots + 1, "{}: the plots and the animation", b.name);
        let shot = check_screenshot(&browser, &dir);
        if b.name == builtin::DEFAULT {
            let keep = Path::new(env!("CARGO_TARGET_TMPDIR")).join("overview_page.png");
            std::fs::copy(&shot, &keep).unwrap();
            eprintln!("screenshot: {}", keep.display());
        }
    }
}

#[test]
fn a_page_without_frames_loads_too() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("plots-only");
    small_run("car-circle", &dir, Extras::default(), false);
    let page = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(page.contains("This run drew no animation frames."));
    assert!(!page.contains("frames/"));
    let Some(browser) = chromium_for("a plots-only index.html") else {
        return;
    };
    let (images, videos) = check_loads(&browser, &dir);
    assert_eq!(
        (images, videos),
        (std::fs::read_dir(dir.join("plots")).unwrap().count(), 0)
    );
}

#[test]
fn a_page_of_runs_drawn_together_has_a_section_per_run_and_loads() {
    let t = tempfile::tempdir().unwrap();
    let scenario = |name: &str, speeds: &str| {
        let path = t.path().join(format!("{name}.toml"));
        let text = format!(
            "name = \"{name}\"\ndescription = \"wheels {speeds}\"\n[robot]\nkind = \"differential\"\n\
             wheel_radius = 0.2\nhalf_track = 0.5\n[sim]\ndt = 0.5\n[[segment]]\nduration = 5.0\n\
             wheel_speeds = [{speeds}]\n[render]\nsize = [240, 240]\nplot_size = [360, 270]\n"
        );
        std::fs::write(&path, text).unwrap();
        path.display().to_string()
    };
    let sources = [scenario("left", "0.5, 0.2"), scenario("right", "0.2, 0.5")];
    let dir = t.path().join("together");
    let opts = RunOptions {
        scenarios: sources.to_vec(),
        integrators: vec![
            wmr_app::kinematics::Integrator::Euler,
            wmr_app::kinematics::Integrator::Exact,
        ],
        together: true,
        out: Some(dir.clone()),
        video: true,
        vector: VectorFormats {
            svg: true,
            pdf: false,
        },
        renderer: Some(RendererChoice::Cpu),
        ..RunOptions::default()
    };
    let outcome = wmr_app::run::run_together(&opts).unwrap();
    assert_eq!(outcome.files.last(), Some(&dir.join("index.html")));
    let page = std::fs::read_to_string(dir.join("index.html")).unwrap();
    for name in [
        "left (euler)",
        "left (exact)",
        "right (euler)",
        "right (exact)",
    ] {
        assert!(page.contains(&format!("<h2>{name}</h2>")), "{name}");
        assert!(
            page.contains(&format!("<th scope=\"col\">{name}</th>")),
            "{name}"
        );
    }
    assert!(page.contains("href=\"runs/right-exact/trajectory.csv\""));
    assert!(page.contains("src=\"animation.mp4\""));
    let Some(browser) = chromium_for("a together index.html") else {
        return;
    };
    let (images, videos) = check_loads(&browser, &dir);
    assert_eq!(videos, 1);
    let plots = ["path", "states", "twist"].len();
    assert_eq!(images, plots + 1, "the plots and the first frame");
    check_screenshot(&browser, &dir);
}
