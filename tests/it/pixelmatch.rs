//! `wmr compare` counts what pixelmatch counts: pixelmatch v7.2.0's own test suite (its fixtures
//! in `tests/fixtures/pixelmatch/`, ISC licence beside them), each case with the mismatch count
//! its `test/test.js` expects, the `includeAA: true` and `checkerboard: false` counts that the
//! real pixelmatch 7.2.0 (node 20, pngjs 7.0.0) gives for the same pair, and its difference
//! images, byte for byte.

use std::path::{Path, PathBuf};
use std::process::Command;

use wmr_app::compare::{Alpha, Tolerances, compare_images, diff_image, load_png};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/pixelmatch")
        .join(format!("{name}.png"))
}

fn image(name: &str) -> image::RgbaImage {
    load_png(&fixture(name)).unwrap().0
}

/// One pair of pixelmatch's suite and what pixelmatch 7.2.0 counts for it.
struct Case {
    a: &'static str,
    b: &'static str,
    threshold: f64,
    /// `test/test.js`'s expected count (defaults: checkerboard, anti-aliasing excluded).
    count: u64,
    /// With `includeAA: true`.
    include_aa: u64,
    /// With `checkerboard: false`, then with `includeAA: true` as well.
    white: u64,
    white_include_aa: u64,
    /// pixelmatch's difference image for this pair with default colours, if its suite has one.
    diff: Option<&'static str>,
}

const fn case(a: &'static str, b: &'static str, threshold: f64, counts: [u64; 4]) -> Case {
    Case {
        a,
        b,
        threshold,
        count: counts[0],
        include_aa: counts[1],
        white: counts[2],
        white_include_aa: counts[3],
        diff: None,
    }
}

fn tolerances(threshold: f64, include_aa: bool, alpha: Alpha) -> Tolerances {
    Tolerances {
        threshold,
        include_aa,
        alpha,
        ..Tolerances::default()
    }
}

fn check(c: &Case) {
    let (a, b) = (image(c.a), image(c.b));
    let label = format!("{}/{}@{}", c.a, c.b, c.threshold);
    for (include_aa, alpha, want) in [
        (false, Alpha::Checkerboard, c.count),
        (true, Alpha::Checkerboard, c.include_aa),
        (false, Alpha::White, c.white),
        (true, Alpha::White, c.white_include_aa),
    ] {
        let tol = tolerances(c.threshold, include_aa, alpha);
        let (r, marks) = compare_images(&label, &a, &b, &tol);
        assert_eq!(
            r.diff_pixels, want,
            "{label} include_aa={include_aa} {alpha:?}"
        );
        // The anti-aliased pixels are the ones includeAA adds.
        let all = if alpha == Alpha::White {
            c.white_include_aa
        } else {
            c.include_aa
        };
        let aa = if include_aa { 0 } else { all - want };
        assert_eq!(r.aa_pixels, aa, "{label} {alpha:?}: anti-aliased pixels");
        if let (Some(d), false, Alpha::Checkerboard) = (c.diff, include_aa, alpha) {
            let ours = diff_image(&a, &marks);
            let theirs = image(d);
            assert_eq!(ours.dimensions(), theirs.dimensions());
            let bad = ours
                .pixels()
                .zip(theirs.pixels())
                .filter(|(p, q)| p != q)
                .count();
            assert_eq!(bad, 0, "{label}: pixels unlike pixelmatch's {d}.png");
        }
    }
}

#[test]
fn pair_1_at_0_05() {
    check(&Case {
        diff: Some("1diff"),
        ..case("1a", "1b", 0.05, [143, 251, 143, 251])
    });
}

#[test]
fn pair_1_at_the_default_threshold() {
    check(&Case {
        diff: Some("1diffdefaultthreshold"),
        ..case("1a", "1b", 0.1, [106, 167, 106, 167])
    });
}

#[test]
fn pair_2_at_0_05() {
    // Its suite's 2diff.png uses other colours and a 0.5 fade.
    check(&case("2a", "2b", 0.05, [12437, 13090, 12437, 13090]));
}

#[test]
fn pair_3_at_0_05() {
    check(&Case {
        diff: Some("3diff"),
        ..case("3a", "3b", 0.05, [212, 404, 212, 404])
    });
}

#[test]
fn pair_4_at_0_05() {
    check(&Case {
        diff: Some("4diff"),
        ..case("4a", "4b", 0.05, [36049, 41623, 36049, 41623])
    });
}

#[test]
fn pair_5_with_transparency_at_0_05() {
    check(&Case {
        diff: Some("5diff"),
        ..case("5a", "5b", 0.05, [6, 256, 0, 256])
    });
}

#[test]
fn pair_6_at_0_05() {
    check(&Case {
        diff: Some("6diff"),
        ..case("6a", "6b", 0.05, [51, 4900, 51, 4900])
    });
}

#[test]
fn pair_7_at_the_default_threshold() {
    // Its suite's 7diff.png draws darkening differences green (diffColorAlt).
    check(&case("7a", "7b", 0.1, [2448, 2737, 2448, 2737]));
}

#[test]
fn opaque_white_and_transparent_differ_on_the_checkerboard_only() {
    // 8a is opaque white where 5b is fully transparent.
    check(&Case {
        diff: Some("8diff"),
        ..case("8a", "5b", 0.05, [32896, 32896, 0, 0])
    });
}

#[test]
fn identical_images_at_threshold_0() {
    check(&Case {
        diff: Some("6empty"),
        ..case("6a", "6a", 0.0, [0, 0, 0, 0])
    });
}

/// pixelmatch's own one-pixel test: 50 % transparent black is grey on white, not on the
/// checkerboard.
#[test]
fn half_transparent_black_is_grey_on_white_only() {
    let a = image::RgbaImage::from_pixel(1, 1, image::Rgba([0, 0, 0, 128]));
    let b = image::RgbaImage::from_pixel(1, 1, image::Rgba([127, 127, 127, 255]));
    let count = |alpha| {
        compare_images("px", &a, &b, &tolerances(0.1, false, alpha))
            .0
            .diff_pixels
    };
    assert_eq!(count(Alpha::White), 0);
    assert_eq!(count(Alpha::Checkerboard), 1);
}

/// The binary reports the same counts (`wmr compare --threshold T --json`), and `--alpha white`
/// and `--include-aa` reach the count.
#[test]
fn the_command_reports_pixelmatch_counts() {
    let json = |a: &str, b: &str, t: f64, extra: &[&str]| {
        let t = t.to_string();
        let (pa, pb) = (fixture(a), fixture(b));
        let mut args = vec![
            "compare".as_ref(),
            pa.as_os_str(),
            pb.as_os_str(),
            "--threshold".as_ref(),
            t.as_ref(),
            "--json".as_ref(),
        ];
        args.extend(extra.iter().map(|s| std::ffi::OsStr::new(*s)));
        let o = Command::new(env!("CARGO_BIN_EXE_wmr"))
            .args(&args)
            .output()
            .unwrap();
        assert!(
            matches!(o.status.code(), Some(0 | 1)),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        j["images"][0]["diff_pixels"].as_u64().unwrap()
    };
    for (a, b, t, want) in [
        ("1a", "1b", 0.05, 143),
        ("1a", "1b", 0.1, 106),
        ("2a", "2b", 0.05, 12437),
        ("3a", "3b", 0.05, 212),
        ("4a", "4b", 0.05, 36049),
        ("5a", "5b", 0.05, 6),
        ("6a", "6b", 0.05, 51),
        ("7a", "7b", 0.1, 2448),
        ("8a", "5b", 0.05, 32896),
        ("6a", "6a", 0.0, 0),
    ] {
        assert_eq!(json(a, b, t, &[]), want, "{a}/{b}@{t}");
    }
    assert_eq!(json("8a", "5b", 0.05, &["--alpha", "white"]), 0);
    assert_eq!(json("1a", "1b", 0.05, &["--include-aa"]), 251);
}
