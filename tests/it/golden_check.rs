//! `wmr golden` and `wmr check` through the binary: a golden set describes itself (manifest
//! with settings and pixel hashes), a re-render passes, a changed scenario, a missing or an
//! extra image fails (exit 1), a bad manifest is bad input (exit 2), and a check that cannot be
//! made (no adapter of the goldens' kind, a truncated image) exits 3.

use crate::common;

use std::path::Path;
use std::process::Output;
use std::time::Duration;

fn wmr(dir: &Path, args: &[&str]) -> Output {
    common::wmr_within(dir, args, Duration::from_secs(120))
}

fn out(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const SCENARIO: &str = "name = \"spin-test\"\n[robot]\nkind = \"differential\"\nwheel_radius = 0.2\nhalf_track = 0.5\n[sim]\ndt = 0.1\n[[segment]]\nduration = 10.0\nwheel_speeds = [0.5, 0.2]\n[render]\nstride = 5\n";

/// A scenario file and its golden set (small images) in a fresh folder.
fn golden_set() -> tempfile::TempDir {
    let t = tempfile::tempdir().unwrap();
    // A repository: the root a check confines the manifests' paths to (`../../spin.toml`).
    std::fs::create_dir(t.path().join(".git")).unwrap();
    std::fs::write(t.path().join("spin.toml"), SCENARIO).unwrap();
    let o = wmr(
        t.path(),
        &[
            "golden",
            "spin.toml",
            "lecture10-spin",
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
    assert!(out(&o).is_empty(), "-q: {}", out(&o));
    t
}

#[test]
fn a_golden_set_describes_itself_and_a_rerender_passes() {
    let t = golden_set();
    let m = std::fs::read_to_string(t.path().join("g/spin-test/golden.toml")).unwrap();
    let v: toml::Value = toml::from_str(&m).unwrap();
    assert_eq!(v["scenario"].as_str(), Some("../../spin.toml"));
    assert_eq!(v["render"]["renderer"].as_str(), Some("cpu"));
    assert_eq!(v["render"]["size"].as_array().unwrap().len(), 2);
    assert_eq!(v["render"]["frame_count"].as_integer(), Some(21));
    assert_eq!(
        v["render"]["frames"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_integer().unwrap())
            .collect::<Vec<_>>(),
        [0, 10, 20]
    );
    assert_eq!(v["tolerances"]["exact"].as_bool(), Some(true));
    let images = v["image"].as_array().unwrap();
    assert_eq!(images.len(), 3 + 4, "three frames and four plots");
    for i in images {
        let rel = i["path"].as_str().unwrap();
        let img = image::open(t.path().join("g/spin-test").join(rel))
            .unwrap()
            .to_rgba8();
        assert_eq!(
            i["sha256"].as_str().unwrap(),
            wmr_app::compare::manifest::pixel_hash(&img),
            "{rel}"
        );
    }
    // Only the kept frames are in the folder.
    assert_eq!(
        std::fs::read_dir(t.path().join("g/spin-test/frames"))
            .unwrap()
            .count(),
        3
    );
    let o = wmr(t.path(), &["check", "g"]);
    assert!(o.status.success(), "{}{}", out(&o), err(&o));
    assert!(
        out(&o).contains("all 14 images match in 2 sets"),
        "{}",
        out(&o)
    );
    let o = wmr(t.path(), &["check", "g", "-q"]);
    assert!(o.status.success());
    assert!(out(&o).is_empty(), "-q on success: {}", out(&o));
    // `wmr run --check` reads the manifest: drawn at the golden size, compared, passing.
    let o = wmr(
        t.path(),
        &[
            "run",
            "spin.toml",
            "--out",
            "r",
            "--check",
            "g/spin-test",
            "-q",
        ],
    );
    assert!(o.status.success(), "{}{}", out(&o), err(&o));
    assert!(out(&o).is_empty(), "{}", out(&o));
    let f = image::open(t.path().join("r/frames/frame_0000.png")).unwrap();
    assert_eq!((f.width(), f.height()), (120, 120));
}

#[test]
fn a_changed_scenario_and_missing_or_extra_images_fail() {
    let t = golden_set();
    std::fs::write(
        t.path().join("spin.toml"),
        SCENARIO.replace("[0.5, 0.2]", "[0.55, 0.2]"),
    )
    .unwrap();
    let g = t.path().join("g/lecture10-spin");
    std::fs::remove_file(g.join("plots/wheels.png")).unwrap();
    std::fs::copy(g.join("plots/path.png"), g.join("plots/extra.png")).unwrap();
    let o = wmr(
        t.path(),
        &[
            "check",
            "g",
            "--diff-dir",
            "d",
            "--report",
            "r.md",
            "--html",
            "page.html",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}{}", out(&o), err(&o));
    let text = out(&o);
    assert!(
        text.contains("FAIL spin-test/frames/frame_0010.png"),
        "{text}"
    );
    assert!(
        text.contains("FAIL lecture10-spin/plots/wheels.png: listed in the manifest but missing"),
        "{text}"
    );
    assert!(
        text.contains(
            "FAIL lecture10-spin/plots/extra.png: in the golden folder but not in its manifest"
        ),
        "{text}"
    );
    assert!(text.contains("images differ in 2 of 2 sets"), "{text}");
    assert!(
        text.contains("report: r.md") && text.contains("difference images: d"),
        "{text}"
    );
    assert!(
        t.path()
            .join("d/spin-test/frames/frame_0010.diff.png")
            .is_file()
    );
    assert!(t.path().join("r.md").is_file());
    // The page embeds the failing frame's pictures (golden, drawn, difference).
    let page = std::fs::read_to_string(t.path().join("page.html")).unwrap();
    assert!(
        page.contains("spin-test/frames/frame_0010.png"),
        "page names the failure"
    );
    assert!(
        page.matches("data:image/png;base64,").count() >= 3,
        "pictures embedded"
    );
    assert!(text.contains("page: page.html"), "{text}");
    // Quiet: only the failures.
    let o = wmr(t.path(), &["check", "g", "-q"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        out(&o)
            .lines()
            .all(|l| l.starts_with("FAIL") || l.contains("images differ")),
        "{}",
        out(&o)
    );
    // A golden image edited by hand no longer matches its manifest.
    let fresh = golden_set();
    let p = fresh.path().join("g/lecture10-spin/frames/frame_0000.png");
    let mut img = image::open(&p).unwrap().to_rgba8();
    img.put_pixel(1, 1, image::Rgba([255, 0, 0, 255]));
    img.save(&p).unwrap();
    let o = wmr(fresh.path(), &["check", "g"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        out(&o).contains("not the ones its manifest lists"),
        "{}",
        out(&o)
    );
}

#[test]
fn bad_manifests_are_bad_input_and_impossible_checks_exit_3() {
    let t = golden_set();
    let m = t.path().join("g/spin-test/golden.toml");
    let good = std::fs::read_to_string(&m).unwrap();
    std::fs::write(
        &m,
        good.replace("renderer = \"cpu\"", "renderer = \"vulkan\""),
    )
    .unwrap();
    let o = wmr(t.path(), &["check", "g"]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    // The set's error entry is reported with the findings, on stdout.
    assert!(
        out(&o).contains("golden.toml") && out(&o).contains("render.renderer"),
        "{}",
        out(&o)
    );
    std::fs::write(&m, good.replace("[[image]]", "[[image]]\nbogus = 1")).unwrap();
    let o = wmr(t.path(), &["check", "g"]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    // Goldens drawn on a GPU, checked where that GPU cannot be opened: exit 3, not "differ".
    std::fs::write(&m, good.replace("renderer = \"cpu\"", "renderer = \"gpu\"")).unwrap();
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_wmr"));
    let o = cmd
        .args(["check", "g"])
        .current_dir(t.path())
        .env("WGPU_ADAPTER_NAME", "no-such-gpu-anywhere")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3), "{}", err(&o));
    assert!(out(&o).contains("could not be made"), "{}", out(&o));
    // The same for `wmr run --check` without a manifest, when the GPU asked for is missing.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args([
            "run",
            "spin.toml",
            "--renderer",
            "gpu",
            "--out",
            "x",
            "--check",
            "g/spin-test/plots",
        ])
        .current_dir(t.path())
        .env("WGPU_ADAPTER_NAME", "no-such-gpu-anywhere")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3), "{}", err(&o));
    // A truncated golden image: exit 3.
    std::fs::write(&m, &good).unwrap();
    let p = t.path().join("g/spin-test/frames/frame_0010.png");
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
    let o = wmr(t.path(), &["check", "g"]);
    assert_eq!(o.status.code(), Some(3), "{}{}", out(&o), err(&o));
    // No manifest at all: bad usage.
    std::fs::create_dir(t.path().join("empty")).unwrap();
    let o = wmr(t.path(), &["check", "empty"]);
    assert_eq!(o.status.code(), Some(2));
    // A frame that does not exist.
    let o = wmr(
        t.path(),
        &["golden", "spin.toml", "--out", "h", "--frames", "0,99"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(err(&o).contains("frame 99 does not exist"), "{}", err(&o));
}
