//! `wmr compare` catches what a user cares about and refuses what it cannot read.

use crate::common::gpu_tests::GpuTest;

use std::path::Path;
use std::process::{Command, Output};

use wmr_app::compare::{Tolerances, compare_images};
use wmr_app::draw::Primitive;
use wmr_app::kinematics::Run;
use wmr_app::render::GpuContext;
use wmr_app::renderer::{PushFn, Renderer};
use wmr_app::scenario::RenderSettings;
use wmr_app::scenario::Scenario;
use wmr_app::view::FramePlan;

fn wmr(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn first_frame(ctx: &GpuContext, plan: &FramePlan, run: &Run) -> image::RgbaImage {
    let mut out = None;
    let sink = PushFn::new(|i, img| {
        if i == 0 {
            out = Some(img);
        }
        Ok(())
    });
    ctx.frames(plan, &run.trajectory, &sink)
        .unwrap_or_else(|_| panic!("render"));
    out.unwrap()
}

fn spiral(cfg: impl FnOnce(&mut RenderSettings), pose_dx: f64) -> (Scenario, Run) {
    let mut s = Scenario::from_path_or_builtin("lecture10-spiral").unwrap();
    s.render.width = 400;
    s.render.height = 400;
    s.render.stride = 1000;
    cfg(&mut s.render);
    s.simulation.initial_pose.x += pose_dx;
    let run = s.simulation.run().unwrap();
    (s, run)
}

fn passes(a: &image::RgbaImage, b: &image::RgbaImage) -> bool {
    compare_images("x", a, b, &Tolerances::default()).0.passed
}

fn what_a_user_cares_about_fails_and_a_rerender_passes_exactly(ctx: GpuContext) {
    let (s, run) = spiral(|_| {}, 0.0);
    let plan = FramePlan::new(&s.simulation, &run, &s.render);
    let reference = first_frame(&ctx, &plan, &run);

    // The same scenario again: identical, so even --exact passes.
    let again = first_frame(&ctx, &FramePlan::new(&s.simulation, &run, &s.render), &run);
    let exact = Tolerances {
        exact: true,
        ..Tolerances::default()
    };
    let (r, _) = compare_images("again", &reference, &again, &exact);
    assert!(r.passed && r.max_channel_diff == 0, "{r:?}");

    // The robot one pixel to the right (axes fixed by [render] axis, so only the robot moves).
    let px_per_m = f64::from(plan.map.m0[0]);
    let (s1, run1) = spiral(|_| {}, 1.0 / px_per_m);
    let moved = first_frame(
        &ctx,
        &FramePlan::new(&s1.simulation, &run1, &s1.render),
        &run1,
    );
    let (r, _) = compare_images("moved", &reference, &moved, &Tolerances::default());
    assert!(
        !r.passed && r.diff_pixels > 0,
        "a robot one pixel off passed: {r:?}"
    );

    // A changed colour: MATLAB 'c' for the body instead of 'g'.
    let (s2, run2) = spiral(|c| c.body_color = [0.0, 1.0, 1.0, 1.0], 0.0);
    let recoloured = first_frame(
        &ctx,
        &FramePlan::new(&s2.simulation, &run2, &s2.render),
        &run2,
    );
    assert!(!passes(&reference, &recoloured), "a changed colour passed");

    // A missing legend: the same plan without its legend's labels.
    let mut no_legend = plan.clone();
    no_legend
        .legend_layer
        .retain(|p| !matches!(p, Primitive::Text { text, .. } if text == "MR" || text == "Path"));
    assert!(no_legend.legend_layer.len() < plan.legend_layer.len());
    let unlabelled = first_frame(&ctx, &no_legend, &run);
    assert!(!passes(&reference, &unlabelled), "a missing legend passed");

    // Faint anti-aliasing noise: +-2 on every edge pixel (not one of the pure fills) passes the
    // default limits, but not --exact.
    let pure = [
        [255, 255, 255, 255],
        [0, 255, 0, 255],
        [0, 0, 255, 255],
        [0, 0, 0, 255],
    ];
    let mut noisy = reference.clone();
    let mut touched = 0;
    for (i, p) in noisy.pixels_mut().enumerate() {
        if !pure.contains(&p.0) {
            let d: i16 = if i % 2 == 0 { 2 } else { -2 };
            for c in 0..3 {
                p.0[c] = (i16::from(p.0[c]) + d).clamp(0, 255) as u8;
            }
            touched += 1;
        }
    }
    assert!(touched > 1000);
    let (r, _) = compare_images("noisy", &reference, &noisy, &Tolerances::default());
    assert!(r.passed, "faint noise failed: {r:?}");
    let mean = r.flip_mean.expect("FLIP decides a pass on pixels");
    assert!(mean > 0.0 && mean < 0.01);
    assert!(!compare_images("noisy", &reference, &noisy, &exact).0.passed);
}

fn save(img: &image::RgbaImage, p: &Path) {
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    img.save(p).unwrap();
}

fn solid(w: u32, h: u32, c: [u8; 4]) -> image::RgbaImage {
    image::RgbaImage::from_pixel(w, h, image::Rgba(c))
}

#[test]
fn folders_compare_file_by_file_and_missing_files_fail() {
    let t = tempfile::tempdir().unwrap();
    let (a, b) = (t.path().join("a"), t.path().join("b"));
    for d in [&a, &b] {
        save(
            &solid(8, 8, [255, 255, 255, 255]),
            &d.join("frames/frame_0000.png"),
        );
        save(&solid(8, 8, [0, 0, 255, 255]), &d.join("plots/path.png"));
    }
    let o = wmr(t.path(), &["compare", "a", "b"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("2 passed, 0 failed"));
    // A missing frame fails and is named; so does a file only the actual folder has.
    std::fs::remove_file(b.join("frames/frame_0000.png")).unwrap();
    save(&solid(8, 8, [0, 0, 0, 255]), &b.join("extra.png"));
    let o = wmr(t.path(), &["compare", "a", "b", "--json"]);
    assert_eq!(o.status.code(), Some(1));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        j["missing_in_actual"],
        serde_json::json!(["frames/frame_0000.png"])
    );
    assert_eq!(j["missing_in_expected"], serde_json::json!(["extra.png"]));
    assert_eq!(j["passed"], false);
    // A changed pixel: diff images and a markdown report with links to them.
    save(
        &solid(8, 8, [255, 255, 255, 255]),
        &b.join("frames/frame_0000.png"),
    );
    std::fs::remove_file(b.join("extra.png")).unwrap();
    let mut changed = solid(8, 8, [0, 0, 255, 255]);
    changed.put_pixel(3, 3, image::Rgba([255, 0, 0, 255]));
    save(&changed, &b.join("plots/path.png"));
    let o = wmr(
        t.path(),
        &[
            "compare",
            "a",
            "b",
            "--diff-dir",
            "out/diff",
            "--report",
            "out/report.md",
        ],
    );
    assert_eq!(o.status.code(), Some(1));
    let md = std::fs::read_to_string(t.path().join("out/report.md")).unwrap();
    assert!(md.contains("| plots/path.png | **FAIL**"), "{md}");
    assert!(md.contains("(diff/plots/path.diff.png)"), "{md}");
    let diff = image::open(t.path().join("out/diff/plots/path.diff.png"))
        .unwrap()
        .to_rgba8();
    assert_eq!(
        diff.get_pixel(3, 3).0,
        [255, 0, 0, 255],
        "the changed pixel is highlighted"
    );
    assert_ne!(diff.get_pixel(0, 0).0, [255, 0, 0, 255]);
    let strip = image::open(t.path().join("out/diff/plots/path.strip.png")).unwrap();
    assert_eq!(
        (strip.width(), strip.height()),
        (3 * 8 + 8, 8 + wmr_app::compare::STRIP_LABEL_HEIGHT)
    );
    // The tolerance flags let it through (one pixel in 64 is a large FLIP mean, so that limit
    // is lifted too).
    let code = |extra: &[&str]| {
        let mut args = vec!["compare", "a", "b", "--flip-mean", "1"];
        args.extend_from_slice(extra);
        wmr(t.path(), &args).status.code()
    };
    assert_eq!(code(&[]), Some(1));
    assert_eq!(code(&["--max-diff-pixels", "1"]), Some(0));
    assert_eq!(code(&["--max-diff-ratio", "0.02"]), Some(0));
    assert_eq!(code(&["--max-diff-ratio", "0.01"]), Some(1));
    assert_eq!(
        wmr(t.path(), &["compare", "a", "b", "--max-diff-pixels", "1"])
            .status
            .code(),
        Some(1),
        "FLIP mean still fails"
    );
    assert_eq!(
        code(&["--max-diff-pixels", "1", "--flip-percentile", "99:0.001"]),
        Some(1)
    );
}

/// A PNG whose header claims `w` x `h` (the data is a 1 x 1 image's).
fn huge_png_header(w: u32, h: u32) -> Vec<u8> {
    let mut bytes = Vec::new();
    wmr_app::output::png::encode(&solid(1, 1, [0, 0, 0, 255]), &mut bytes).unwrap();
    // IHDR data starts at byte 16: width, height; its CRC covers type + data (bytes 12..29).
    bytes[16..20].copy_from_slice(&w.to_be_bytes());
    bytes[20..24].copy_from_slice(&h.to_be_bytes());
    let crc = crc32fast::hash(&bytes[12..29]);
    bytes[29..33].copy_from_slice(&crc.to_be_bytes());
    bytes
}

#[test]
fn bad_input_is_refused_with_exit_2_and_no_panic() {
    let t = tempfile::tempdir().unwrap();
    save(
        &solid(16, 16, [10, 20, 30, 255]),
        &t.path().join("good.png"),
    );
    let good = std::fs::read(t.path().join("good.png")).unwrap();
    std::fs::write(t.path().join("truncated.png"), &good[..good.len() / 2]).unwrap();
    std::fs::write(
        t.path().join("photo.png"),
        [0xFF, 0xD8, 0xFF, 0xE0, 0, 0x10, b'J', b'F', b'I', b'F'],
    )
    .unwrap();
    std::fs::write(t.path().join("huge.png"), huge_png_header(20_000, 20_000)).unwrap();
    save(
        &solid(17, 16, [10, 20, 30, 255]),
        &t.path().join("wider.png"),
    );
    std::fs::create_dir_all(t.path().join("empty")).unwrap();
    std::fs::create_dir_all(t.path().join("empty2")).unwrap();
    for (args, fragment) in [
        (vec!["compare", "good.png", "truncated.png"], "truncated"),
        (vec!["compare", "photo.png", "good.png"], "a JPEG file"),
        (
            vec!["compare", "good.png", "huge.png"],
            "20000x20000 is larger than",
        ),
        (
            vec!["compare", "good.png", "wider.png"],
            "16x16 but wider.png is 17x16",
        ),
        (vec!["compare", "empty", "empty2"], "holds no PNG files"),
        (vec!["compare", "good.png", "nowhere.png"], "no such file"),
        (
            vec!["compare", "good.png", "empty"],
            "compare two files or two folders",
        ),
        (
            vec!["compare", "good.png", "good.png", "--threshold", "2"],
            "not between 0 and 1",
        ),
        (
            vec!["compare", "good.png", "good.png", "--flip-percentile", "99"],
            "P:LIMIT",
        ),
    ] {
        let o = wmr(t.path(), &args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(fragment),
            "{args:?}: `{fragment}` not in {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn sixteen_bit_and_grey_pngs_compare_by_their_8_bit_colours() {
    let t = tempfile::tempdir().unwrap();
    let grey8 = image::GrayImage::from_pixel(8, 8, image::Luma([128]));
    grey8.save(t.path().join("grey.png")).unwrap();
    let rgba = solid(8, 8, [128, 128, 128, 255]);
    rgba.save(t.path().join("rgba.png")).unwrap();
    let deep: image::ImageBuffer<image::Rgba<u16>, Vec<u16>> =
        image::ImageBuffer::from_pixel(8, 8, image::Rgba([128 * 257, 128 * 257, 128 * 257, 65535]));
    image::DynamicImage::ImageRgba16(deep)
        .save(t.path().join("deep.png"))
        .unwrap();
    for other in ["grey.png", "deep.png"] {
        let o = wmr(
            t.path(),
            &["compare", "rgba.png", other, "--exact", "--json"],
        );
        assert_eq!(
            o.status.code(),
            Some(0),
            "{other}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let note = j["images"][0]["notes"][0].as_str().unwrap();
        assert!(
            note.contains("converted from") && note.contains("8-bit RGBA"),
            "{note}"
        );
    }
}

#[test]
fn run_check_renders_and_compares_in_one_step() {
    let t = tempfile::tempdir().unwrap();
    // References from a first run (its plots), then a check against them passes ...
    assert!(
        wmr(
            t.path(),
            &[
                "run",
                "lecture10-body-twist",
                "--plots-only",
                "--out",
                "ref",
                "-q"
            ]
        )
        .status
        .success()
    );
    std::fs::create_dir_all(t.path().join("golden")).unwrap();
    std::fs::rename(t.path().join("ref/plots"), t.path().join("golden/plots")).unwrap();
    let o = wmr(
        t.path(),
        &[
            "run",
            "lecture10-body-twist",
            "--out",
            "now",
            "-q",
            "--check",
            "golden",
        ],
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    // -q prints nothing on success.
    assert!(
        o.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    // ... and a reference that differs fails with exit 1.
    let p = t.path().join("golden/plots/states.png");
    let mut img = image::open(&p).unwrap().to_rgba8();
    for x in 100..140 {
        for y in 100..140 {
            img.put_pixel(x, y, image::Rgba([255, 0, 255, 255]));
        }
    }
    img.save(&p).unwrap();
    let o = wmr(
        t.path(),
        &[
            "run",
            "lecture10-body-twist",
            "--out",
            "now",
            "-q",
            "--check",
            "golden",
            "--diff-dir",
            "d",
        ],
    );
    assert_eq!(o.status.code(), Some(1));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("FAIL plots/states.png"));
    // Quiet: the failures and the verdict only, no passing images.
    assert!(!text.contains("PASS"), "{text}");
    assert!(t.path().join("d/plots/states.diff.png").exists());
}

/// Many pairs compare on all cores, reported in name order with what each pair alone gives;
/// FLIP is computed only where the pixel count has not already failed the image (or with
/// --flip-always); a pair that cannot be compared is refused, naming the first such file.
#[test]
fn folders_compare_in_parallel_in_name_order() {
    let t = tempfile::tempdir().unwrap();
    let (a, b) = (t.path().join("a"), t.path().join("b"));
    let base = solid(24, 24, [240, 240, 240, 255]);
    for i in 0..40u32 {
        let name = format!("f{i:03}.png");
        save(&base, &a.join(&name));
        let mut other = base.clone();
        // Every third differs a lot, every third faintly (passes on pixels), the rest not.
        match i % 3 {
            0 => other.put_pixel(i % 24, 5, image::Rgba([0, 0, 0, 255])),
            1 => other.put_pixel(i % 24, 5, image::Rgba([236, 240, 240, 255])),
            _ => {}
        }
        save(&other, &b.join(&name));
    }
    let json = |extra: &[&str]| {
        let mut args = vec!["compare", "a", "b", "--json"];
        args.extend_from_slice(extra);
        let o = wmr(t.path(), &args);
        assert_eq!(o.status.code(), Some(1));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let j = json(&[]);
    let images = j["images"].as_array().unwrap();
    assert_eq!(images.len(), 40);
    for (i, img) in images.iter().enumerate() {
        assert_eq!(img["name"], format!("f{i:03}.png"));
        let single = wmr(
            t.path(),
            &[
                "compare",
                &format!("a/f{i:03}.png"),
                &format!("b/f{i:03}.png"),
                "--json",
            ],
        );
        let single: serde_json::Value = serde_json::from_slice(&single.stdout).unwrap();
        assert_eq!(img, &single["images"][0], "{i}");
        match i % 3 {
            0 => {
                assert_eq!(img["diff_pixels"], 1);
                assert!(img["flip_mean"].is_null(), "{img}");
            }
            1 => {
                assert_eq!(img["diff_pixels"], 0);
                assert!(img["flip_mean"].as_f64().unwrap() > 0.0, "{img}");
            }
            _ => assert_eq!(img["flip_mean"], 0.0),
        }
    }
    let always = json(&["--flip-always"]);
    assert!(always["images"][0]["flip_mean"].as_f64().unwrap() > 0.0);
    assert_eq!(always["images"][1], images[1]);
    // A truncated file in the middle is refused (exit 2) and named; the lines printed are
    // those of the pairs before it, in order (each line comes as its pair is compared).
    let good = std::fs::read(b.join("f020.png")).unwrap();
    std::fs::write(b.join("f020.png"), &good[..good.len() / 2]).unwrap();
    std::fs::write(b.join("f030.png"), b"not a png").unwrap();
    let o = wmr(t.path(), &["compare", "a", "b"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("f020.png") && !err.contains("f030.png"),
        "{err}"
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        !out.contains("f020.png") && !out.contains("f030.png"),
        "{out}"
    );
    assert!(
        !out.contains("images match") && !out.contains("images differ"),
        "{out}"
    );
}

/// A made-up report of `failing` failing and `passing` passing images, diff images named.
fn made_up_report(failing: usize, passing: usize) -> wmr_app::compare::Report {
    let image = |name: String, passed: bool| wmr_app::compare::ImageReport {
        passed,
        failures: if passed {
            Vec::new()
        } else {
            vec!["3 pixels (0.1 %) differ".into()]
        },
        width: 8,
        height: 8,
        max_channel_diff: if passed { 0 } else { 255 },
        diff_pixels: if passed { 0 } else { 3 },
        diff_image: (!passed).then(|| name.replace(".png", ".diff.png")),
        strip_image: (!passed).then(|| name.replace(".png", ".strip.png")),
        ..wmr_app::compare::ImageReport::unmeasured(name)
    };
    let mut images: Vec<_> = (0..failing)
        .map(|k| image(format!("fail_{k:03}.png"), false))
        .collect();
    images.extend((0..passing).map(|k| image(format!("ok/p{k:03}.png"), true)));
    wmr_app::compare::Report {
        expected: "golden".into(),
        actual: "out".into(),
        tolerances: Tolerances::default(),
        passed: failing == 0,
        images,
        missing_in_actual: Vec::new(),
        missing_in_expected: Vec::new(),
    }
}

#[test]
fn the_markdown_report_counts_then_shows_only_the_failures_with_thumbnails() {
    use wmr_app::compare::report::markdown;
    let mut r = made_up_report(2, 3);
    r.missing_in_actual = vec!["gone.png".into()];
    r.missing_in_expected = vec!["new|<b>.png".into()];
    let md = markdown(&r, Path::new("ci/report.md"), Some(Path::new("ci/diff")));
    assert!(
        md.contains("**2 of 5 images differ, 1 missing from actual, 1 new (not in expected)**"),
        "{md}"
    );
    assert!(
        md.contains("[![fail\\_000.png](diff/fail_000.strip.png)](diff/fail_000.strip.png)"),
        "a thumbnail of the strip, relative to the report: {md}"
    );
    assert!(md.contains("[diff](diff/fail_001.diff.png)"), "{md}");
    assert!(md.contains("| gone.png | **FAIL**: missing from actual |"));
    // A name cannot break the table or inject HTML.
    assert!(
        md.contains("| new\\|\\<b\\>.png | **FAIL**: not in expected |"),
        "{md}"
    );
    // Passing images: a count and a collapsed list, no table rows.
    assert!(md.contains("<details><summary>3 passing images</summary>"));
    assert!(md.contains("- ok/p002.png"));
    assert!(!md.contains("| ok/p000.png"));

    // A large run stays compact: 100 failures listed, the rest counted.
    let big = made_up_report(150, 2000);
    let md = markdown(&big, Path::new("report.md"), Some(Path::new("diff")));
    assert!(md.contains("**150 of 2150 images differ**"));
    assert_eq!(md.matches("| **FAIL**").count(), 100);
    assert!(md.contains("and 50 more failing files"));
    assert!(md.contains("- and 1500 more"));
    assert!(md.len() < 100_000, "{} bytes", md.len());

    // A pass is one line and the collapsed list.
    let md = markdown(&made_up_report(0, 4), Path::new("r.md"), None);
    assert!(md.contains("**all 4 images match**"), "{md}");
    assert!(!md.contains("| image |"));
}

#[test]
fn the_strip_labels_its_three_panels() {
    let (e, a, d) = (
        solid(120, 30, [0, 0, 0, 255]),
        solid(120, 30, [0, 0, 255, 255]),
        solid(120, 30, [255, 0, 0, 255]),
    );
    let s = wmr_app::compare::strip(&e, &a, &d);
    let band = wmr_app::compare::STRIP_LABEL_HEIGHT;
    assert_eq!(s.dimensions(), (3 * 120 + 8, 30 + band));
    for (k, colour) in [[0, 0, 0, 255], [0, 0, 255, 255], [255, 0, 0, 255]]
        .into_iter()
        .enumerate()
    {
        let x0 = k as u32 * 124;
        let lit = (0..band)
            .flat_map(|y| (x0..x0 + 120).map(move |x| (x, y)))
            .filter(|&(x, y)| s.get_pixel(x, y).0[0] > 150)
            .count();
        assert!(lit > 20, "panel {k} has a label: {lit} lit pixels");
        assert_eq!(s.get_pixel(x0 + 60, band + 15).0, colour);
    }
}

/// The tests of this module that need an adapter (the `gpu` target runs them).
pub(crate) const GPU: &[GpuTest] = &[GpuTest::new(
    "what_a_user_cares_about_fails_and_a_rerender_passes_exactly",
    what_a_user_cares_about_fails_and_a_rerender_passes_exactly,
)];
