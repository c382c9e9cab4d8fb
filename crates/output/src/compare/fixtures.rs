//! Check reports made up for the reports' unit tests: sets of failing and passing images and
//! set-level problems, with the names a user's folders could hold. Test code only.

use super::check_report::{CheckReport, SetProblem, SetReport};
use super::{ImageReport, Report, Tolerances};

/// An image of `set`: failing ones carry numbers, a failure and their difference images.
pub(crate) fn image(set: &str, frame: usize, passed: bool) -> ImageReport {
    let rel = format!("{set}/frames/frame_{frame:04}");
    ImageReport {
        name: format!("{rel}.png"),
        passed,
        failures: if passed {
            Vec::new()
        } else {
            vec!["12 pixels (0.0019 %) differ beyond threshold 0.1 (allowed: 0)".into()]
        },
        width: 800,
        height: 800,
        max_channel_diff: if passed { 0 } else { 200 },
        diff_pixels: if passed { 0 } else { 12 },
        diff_ratio: if passed { 0.0 } else { 12.0 / 640_000.0 },
        diff_image: (!passed).then(|| format!("{rel}.diff.png")),
        strip_image: (!passed).then(|| format!("{rel}.strip.png")),
        ..ImageReport::unmeasured(String::new())
    }
}

/// A set of `passing` and `failing` images (failing first) with `problems`.
pub(crate) fn set(
    label: &str,
    failing: usize,
    passing: usize,
    problems: Vec<SetProblem>,
) -> (SetReport, Vec<ImageReport>) {
    let images: Vec<ImageReport> = (0..failing)
        .map(|k| image(label, k, false))
        .chain((0..passing).map(|k| image(label, failing + k, true)))
        .collect();
    let s = SetReport {
        label: label.into(),
        manifest: format!("goldens/{label}/golden.toml"),
        scenario: Some(format!("../../scenarios/{label}.toml")),
        scenario_resolved: Some(format!("scenarios/{label}.toml")),
        made_by: Some("0.1.0".into()),
        problems,
        notes: Vec::new(),
        first_image: 0,
        image_count: images.len(),
    };
    (s, images)
}

/// The check of these sets, images placed one set after the other.
pub(crate) fn check(sets: Vec<(SetReport, Vec<ImageReport>)>) -> CheckReport {
    let mut all = Vec::new();
    let mut reports = Vec::new();
    for (mut s, images) in sets {
        s.first_image = all.len();
        s.image_count = images.len();
        all.extend(images);
        reports.push(s);
    }
    let passed = all.iter().all(|i| i.passed);
    CheckReport {
        report: Report {
            expected: "goldens".into(),
            actual: "the run".into(),
            tolerances: Tolerances::default(),
            passed,
            images: all,
            missing_in_actual: Vec::new(),
            missing_in_expected: Vec::new(),
        },
        sets: reports,
        uncovered: Vec::new(),
        wmr_version: "0.1.0".into(),
    }
}

/// A check of every kind of finding: failing images (one masked), a frame count, a broken
/// set, another version as a note, an uncovered scenario and passing sets.
pub(crate) fn mixed() -> CheckReport {
    let mut carol = set("carol-mecanum", 2, 3, Vec::new());
    carol.1[0].masked_pixels = 340;
    carol.1[0].masked = vec![[0, 0, 20, 17]];
    let mut c = check(vec![
        carol,
        set(
            "dave diff",
            0,
            2,
            vec![SetProblem::FrameCount {
                drawn: 57,
                golden: 56,
            }],
        ),
        set(
            "judy-swerve",
            0,
            0,
            vec![SetProblem::Invalid {
                message: "goldens/judy-swerve/golden.toml: key `scenario`: \
                          ../../scenarios/judy-swerve.toml (scenarios/judy-swerve.toml): \
                          scenarios/judy-swerve.toml:5:1: key `half_trak`\n    5 | half_trak = 0.5"
                    .into(),
            }],
        ),
        set("alice", 0, 4, Vec::new()),
    ]);
    c.sets[3].notes = vec!["made by wmr 0.0.9, checked by wmr 0.1.0".into()];
    c.uncovered = vec!["scenarios/erin.toml".into()];
    c
}
