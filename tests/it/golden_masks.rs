//! `[[mask]]` entries of a golden manifest through the binary: a changed title passes with the
//! title masked and fails without (`wmr check` and `wmr run --check`), a rect mask over a
//! changed region passes with its area as the masked pixel count, the masked pixels show
//! hatched in the written difference image and strip, `images` limits a mask to the images it
//! names, and a bad mask is bad input (exit 2) naming the line and the key.

use crate::common;

use std::path::Path;
use std::process::Output;
use std::time::Duration;

use wmr_app::compare::mask::{HATCH_GREY, HATCH_WHITE, on_grey_stripe};

fn wmr(dir: &Path, args: &[&str]) -> Output {
    common::wmr_within(dir, args, Duration::from_secs(120))
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const SCENARIO: &str = "name = \"spin-test\"\n[robot]\nkind = \"differential\"\nwheel_radius = 0.2\nhalf_track = 0.5\n[sim]\ndt = 0.1\n[[segment]]\nduration = 10.0\nwheel_speeds = [0.5, 0.2]\n[render]\nstride = 5\ntitle = \"t = {t} s\"\n";

const MANIFEST: &str = "g/spin-test/golden.toml";

/// A scenario with a title and its golden set (120 x 120 frames, 160 x 120 plots).
fn golden_set() -> tempfile::TempDir {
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
    t
}

/// The scenario edited after its golden set was made.
fn edit_scenario(t: &Path, from: &str, to: &str) {
    let s = SCENARIO.replacen(from, to, 1);
    assert_ne!(s, SCENARIO);
    std::fs::write(t.join("spin.toml"), s).unwrap();
}

/// Appends `masks` to the set's manifest; returns the line the first appended one starts on.
fn add_masks(t: &Path, masks: &str) -> usize {
    let path = t.join(MANIFEST);
    let mut m = std::fs::read_to_string(&path).unwrap();
    let line = m.lines().count() + 2;
    m.push('\n');
    m.push_str(masks);
    std::fs::write(&path, m).unwrap();
    line
}

fn check_json(t: &Path, extra: &[&str]) -> (Output, serde_json::Value) {
    let mut args = vec!["check", "g", "--json"];
    args.extend_from_slice(extra);
    let o = wmr(t, &args);
    let v = serde_json::from_slice(&o.stdout).unwrap_or(serde_json::Value::Null);
    (o, v)
}

/// `(name, passed, masked_pixels)` of every image of a check's JSON report.
fn images(v: &serde_json::Value) -> Vec<(String, bool, u64)> {
    let images = v["images"]
        .as_array()
        .or_else(|| v["report"]["images"].as_array())
        .unwrap_or_else(|| panic!("no images in {v}"));
    images
        .iter()
        .map(|i| {
            (
                i["name"].as_str().unwrap().to_string(),
                i["passed"].as_bool().unwrap(),
                i["masked_pixels"].as_u64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn a_changed_title_passes_with_the_title_masked_and_fails_without() {
    let t = golden_set();
    let before = std::fs::read(t.path().join(MANIFEST)).unwrap();
    edit_scenario(t.path(), "t = {t} s", "a new, much longer title at {t} s");
    let (o, v) = check_json(t.path(), &[]);
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    let failing: Vec<_> = images(&v).into_iter().filter(|i| !i.1).collect();
    assert_eq!(failing.len(), 3, "the three frames: {failing:?}");
    assert!(failing.iter().all(|i| i.0.contains("/frames/")));

    add_masks(t.path(), "[[mask]]\nelement = \"title\"\n");
    let (o, v) = check_json(t.path(), &[]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    for (name, passed, masked) in images(&v) {
        assert!(passed, "{name}");
        // The title's band across each frame and figure.
        assert!(masked >= 120 * 5, "{name}: {masked}");
        assert!(masked < 120 * 40, "{name}: {masked}");
    }
    // `wmr run --check` resolves the masks the same way.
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
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    // The time is the title's `{t}`: the title's band, masked the same.
    std::fs::write(t.path().join(MANIFEST), &before).unwrap();
    add_masks(
        t.path(),
        "[[mask]]\nelement = \"time\"\nimages = [\"frames/*\"]\n",
    );
    let (o, _) = check_json(t.path(), &[]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
}

#[test]
fn a_rect_over_the_change_passes_and_counts_its_area() {
    let t = golden_set();
    edit_scenario(t.path(), "t = {t} s", "another title, {t} s");
    add_masks(
        t.path(),
        "[[mask]]\nrect = [0, 0, 120, 20]\nimages = [\"frames/*\"]\n",
    );
    let (o, v) = check_json(t.path(), &[]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    for (name, passed, masked) in images(&v) {
        assert!(passed, "{name}");
        let want = if name.contains("/frames/") {
            120 * 20
        } else {
            0
        };
        assert_eq!(
            masked, want,
            "{name}: `images` limits the mask to the frames"
        );
    }
}

#[test]
fn masked_pixels_are_hatched_in_the_difference_image_and_strip() {
    let t = golden_set();
    edit_scenario(t.path(), "t = {t} s", "another title, {t} s");
    // A corner that holds none of the change: the frames still fail, with the corner hatched.
    add_masks(t.path(), "[[mask]]\nrect = [0, 60, 24, 40]\n");
    let (o, v) = check_json(t.path(), &["--diff-dir", "diffs"]);
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    let frames: Vec<_> = images(&v)
        .into_iter()
        .filter(|i| i.0.contains("/frames/"))
        .collect();
    assert!(frames.iter().all(|i| !i.1 && i.2 == 24 * 40), "{frames:?}");
    let diff = image::open(t.path().join("diffs/spin-test/frames/frame_0000.diff.png"))
        .unwrap()
        .to_rgba8();
    let (mut grey, mut red) = (0, 0);
    for (x, y, p) in diff.enumerate_pixels() {
        if (0..24).contains(&x) && (60..100).contains(&y) {
            let want = if on_grey_stripe(x, y) {
                HATCH_GREY
            } else {
                HATCH_WHITE
            };
            assert_eq!(p.0, want, "({x}, {y})");
            grey += usize::from(p.0 == HATCH_GREY);
        } else {
            red += usize::from(p.0 == [255, 0, 0, 255]);
        }
    }
    assert!(grey > 24 * 40 / 3, "{grey}");
    assert!(red > 10, "the title's change is still red: {red}");
    let strip = image::open(t.path().join("diffs/spin-test/frames/frame_0000.strip.png"))
        .unwrap()
        .to_rgba8();
    // The difference panel (the third, after two 120 px panels and 4 px gaps) shows it too.
    let band = wmr_app::compare::STRIP_LABEL_HEIGHT;
    let at = |x: u32, y: u32| strip.get_pixel(2 * 124 + x, band + y).0;
    for (x, y) in [(0, 60), (2, 62), (5, 70), (23, 99)] {
        let want = if on_grey_stripe(x, y) {
            HATCH_GREY
        } else {
            HATCH_WHITE
        };
        assert_eq!(at(x, y), want, "({x}, {y})");
    }
}

#[test]
fn a_title_mask_for_frames_only_leaves_the_plots_checked() {
    let t = golden_set();
    // The figures' titles name the scenario: renamed, and its frames' title changed.
    let s = SCENARIO
        .replacen("name = \"spin-test\"", "name = \"spin-test-renamed\"", 1)
        .replacen("t = {t} s", "t = {t} s (renamed)", 1);
    std::fs::write(t.path().join("spin.toml"), s).unwrap();
    add_masks(
        t.path(),
        "[[mask]]\nelement = \"title\"\nimages = [\"frames/*\"]\n",
    );
    let (o, v) = check_json(t.path(), &[]);
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    for (name, passed, masked) in images(&v) {
        if name.contains("/frames/") {
            assert!(passed && masked > 0, "{name}");
        } else {
            assert!(!passed && masked == 0, "{name}: a plot is not masked");
        }
    }
    // Masked everywhere, the figures' titles are covered too.
    let path = t.path().join(MANIFEST);
    let m = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, m.replace("images = [\"frames/*\"]\n", "")).unwrap();
    let (o, v) = check_json(t.path(), &[]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert!(images(&v).iter().all(|i| i.1 && i.2 > 0));
}

#[test]
fn a_bad_mask_is_bad_input_naming_its_line_and_key() {
    let cases: [(&str, usize, &str); 5] = [
        (
            "element = \"titel\"\n",
            1,
            "key `mask[0].element`: `titel` is not an element",
        ),
        (
            "element = \"title\"\nrect = [0, 0, 4, 4]\n",
            2,
            "key `mask[0].rect`: a mask is either an `element` or a `rect`",
        ),
        (
            "rect = [0, 0, 0, 4]\n",
            1,
            "key `mask[0].rect`: 0 x 4 px covers nothing",
        ),
        (
            "element = \"legend\"\nimages = [\"frames/[x\"]\n",
            2,
            "key `mask[0].images`: `frames/[x` is not a glob",
        ),
        (
            "element = \"title\"\nrun = \"spin-test\"\n",
            2,
            "key `mask[0].run`: names the run of a robot",
        ),
    ];
    let t = golden_set();
    let path = t.path().join(MANIFEST);
    let original = std::fs::read_to_string(&path).unwrap();
    for (mask, line_in, want) in cases {
        std::fs::write(&path, &original).unwrap();
        let first = add_masks(t.path(), &format!("[[mask]]\n{mask}"));
        let o = wmr(t.path(), &["check", "g"]);
        assert_eq!(o.status.code(), Some(2), "{mask}: {}", err(&o));
        let e = err(&o);
        let at = format!("golden.toml:{}:", first + line_in);
        assert!(
            e.contains(&at) && e.contains(want),
            "{mask}: want {at} {want}: {e}"
        );
    }
    // A robot's run must be one the set draws.
    std::fs::write(&path, &original).unwrap();
    add_masks(
        t.path(),
        "[[mask]]\nelement = \"robot\"\nrun = \"spin-test\"\n",
    );
    let o = wmr(t.path(), &["check", "g", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    std::fs::write(&path, &original).unwrap();
    add_masks(t.path(), "[[mask]]\nelement = \"robot\"\nrun = \"other\"\n");
    let o = wmr(t.path(), &["check", "g", "-q"]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(
        err(&o).contains("golden.toml: key `mask[0].run`: no run named `other`"),
        "{}",
        err(&o)
    );
}
