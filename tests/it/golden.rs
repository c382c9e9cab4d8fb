//! Golden images: the first, middle and last frames and the summary plots of every built-in
//! scenario, small, per renderer: `tests/golden/cpu/<scenario>/` drawn by the embedded CPU
//! renderer and compared exactly (it gives the same bytes on every machine), and
//! `tests/golden/gpu/<scenario>/` drawn on a GPU adapter and compared through `wmr compare`'s
//! tolerances (in the `gpu` target, ignored there without an adapter). One test per scenario
//! and renderer. `UPDATE_GOLDEN=1 cargo test --test it golden::cpu` rewrites every scenario's
//! CPU references (`--test gpu golden::gpu` the GPU ones), `UPDATE_GOLDEN=mecanum-square,omni3-drift`
//! just those; a failure writes the actual images and difference images into
//! `tests/failures/<renderer>/<scenario>/` (gitignored), names that folder, and says how to
//! update ([`update_hint`]).

use std::path::{Path, PathBuf};

use crate::common::gpu_tests::GpuTest;

use wmr_app::compare::{Coverage, Tolerances, compare_paths};
use wmr_app::run::{RunOptions, run_scenario};
use wmr_app::scenario::{RendererChoice, Scenario, builtin};

/// The GPU references were made with Mesa lavapipe (llvmpipe, LLVM 15, Mesa 22.3), the
/// adapter CI has. On lavapipe a re-render is identical, so the defaults (no pixel over the
/// 0.1 threshold outside anti-aliased edges, FLIP mean at most 0.01) leave room only for
/// another adapter's edge anti-aliasing. The CPU references must match exactly.
fn tolerances(renderer: RendererChoice) -> Tolerances {
    match renderer {
        RendererChoice::Cpu => Tolerances {
            exact: true,
            ..Tolerances::default()
        },
        _ => Tolerances::default(),
    }
}

const FRAME_SIZE: u32 = 240;
const PLOT_SIZE: (u32, u32) = (320, 240);

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests")
}

/// Renders `name` small into `out` and returns the files that make its golden set.
fn render(name: &str, renderer: RendererChoice, out: &Path) -> Vec<String> {
    let mut s = Scenario::from_path_or_builtin(name).unwrap();
    (s.render.width, s.render.height) = (FRAME_SIZE, FRAME_SIZE);
    (s.render.plot_width, s.render.plot_height) = PLOT_SIZE;
    let opts = RunOptions {
        out: Some(out.to_path_buf()),
        renderer: Some(renderer),
        ..RunOptions::default()
    };
    let outcome = run_scenario(s, &opts).unwrap_or_else(|e| panic!("{name}: {e:#}"));
    let n = outcome.render.as_ref().unwrap().frames;
    let mut files: Vec<String> = [0, n / 2, n - 1]
        .iter()
        .map(|&i| format!("frames/{}", wmr_app::output::frames::frame_name(i, n)))
        .collect();
    files.dedup();
    let mut plots: Vec<String> = std::fs::read_dir(out.join("plots"))
        .unwrap()
        .map(|e| format!("plots/{}", e.unwrap().file_name().to_string_lossy()))
        .collect();
    plots.sort();
    files.extend(plots);
    files
}

/// Whether `UPDATE_GOLDEN` asks to rewrite `name`'s references: `1` (or `all`) rewrites
/// every scenario's, a comma-separated list of names just those.
fn update_requested(name: &str) -> bool {
    std::env::var("UPDATE_GOLDEN").is_ok_and(|v| update_selects(&v, name))
}

fn update_selects(value: &str, name: &str) -> bool {
    value == "1" || value == "all" || value.split(',').any(|n| n.trim() == name)
}

/// What a failure against the references of scenario `name` ends with: how to rewrite them
/// when the change is intended (the command of the test target that holds the test).
fn update_hint(name: &str, renderer: RendererChoice) -> String {
    let (target, r) = match renderer {
        RendererChoice::Cpu => ("it", "cpu"),
        _ => ("gpu", "gpu"),
    };
    format!(
        "if the change is intended, rewrite the references with \
         `UPDATE_GOLDEN={name} cargo test --test {target} golden::{r}::` \
         (`UPDATE_GOLDEN=1 cargo test --test {target} golden::{r}::` rewrites every scenario's) \
         and review `git diff tests/golden`"
    )
}

/// Renders scenario `name` and compares it with `tests/golden/<renderer>/<name>/`, or rewrites
/// those references when `UPDATE_GOLDEN` asks to.
fn check_golden(name: &str, renderer: RendererChoice) {
    check_golden_in(&root(), name, renderer, update_requested(name));
}

/// [`check_golden`] with the references under `root/golden/` (the failures under
/// `root/failures/`), rewriting them when `update` is set.
fn check_golden_in(root: &Path, name: &str, renderer: RendererChoice, update: bool) {
    let tmp = tempfile::tempdir().unwrap();
    let files = render(name, renderer, tmp.path());
    let golden = root.join("golden").join(renderer.name()).join(name);
    let hint = update_hint(name, renderer);
    if update {
        let _ = std::fs::remove_dir_all(&golden);
        for f in &files {
            let to = golden.join(f);
            std::fs::create_dir_all(to.parent().unwrap()).unwrap();
            std::fs::copy(tmp.path().join(f), &to).unwrap();
        }
        return;
    }
    assert!(golden.exists(), "{name}: no golden images; {hint}");
    let failed_dir = root.join("failures").join(renderer.name()).join(name);
    let _ = std::fs::remove_dir_all(&failed_dir);
    let report = compare_paths(
        &golden,
        tmp.path(),
        &tolerances(renderer),
        Coverage::ExpectedOnly,
        Some(&failed_dir.join("diff")),
    )
    .unwrap_or_else(|e| panic!("{name}: {e}; {hint}"));
    // The golden set is exactly what the test picks (no stale references).
    let mut refs: Vec<String> = report
        .images
        .iter()
        .map(|i| i.name.clone())
        .chain(report.missing_in_actual.iter().cloned())
        .collect();
    refs.sort();
    let mut want = files.clone();
    want.sort();
    assert_eq!(
        refs, want,
        "{name}: golden set differs from the rendered set; {hint}"
    );
    if !report.passed {
        for f in &files {
            let to = failed_dir.join("actual").join(f);
            std::fs::create_dir_all(to.parent().unwrap()).unwrap();
            let _ = std::fs::copy(tmp.path().join(f), &to);
        }
        panic!(
            "{name}: golden images differ; actual and difference images are in {}\n{}\n{hint}",
            failed_dir.display(),
            wmr_app::compare::report::text(&report)
        );
    }
}

/// One test per built-in scenario, so a failure names its scenario.
macro_rules! golden_tests {
    ($($test:ident => $name:literal,)*) => {
        mod cpu {
            $(
                #[test]
                fn $test() {
                    super::check_golden($name, wmr_app::scenario::RendererChoice::Cpu);
                }
            )*
        }
        /// The GPU references, a test per scenario (the `gpu` target runs them).
        pub(crate) const GPU: &[GpuTest] = &[$(
            GpuTest::new(concat!("gpu::", stringify!($test)), |_| {
                check_golden($name, RendererChoice::Gpu)
            }),
        )*];

        /// Every built-in scenario has its test above, and every test a scenario.
        #[test]
        fn every_builtin_scenario_has_a_golden_test() {
            let mut listed = vec![$($name),*];
            listed.sort_unstable();
            let mut builtins: Vec<&str> = builtin::ALL.iter().map(|b| b.name).collect();
            builtins.sort_unstable();
            assert_eq!(listed, builtins);
        }
    };
}

golden_tests! {
    diff_waypoints => "diff-waypoints",
    firda_two_trajectories => "firda-two-trajectories",
    lecture10_body_twist => "lecture10-body-twist",
    lecture10_noisy => "lecture10-noisy",
    lecture10_one_wheel => "lecture10-one-wheel",
    lecture10_spin => "lecture10-spin",
    car_circle => "car-circle",
    synchro_square => "synchro-square",
    swerve_diagonal => "swerve-diagonal",
    castor_trailing => "castor-trailing",
    lecture10_spiral => "lecture10-spiral",
    lecture10_straight => "lecture10-straight",
    lecture10_tracking => "lecture10-tracking",
    mecanum_figure8 => "mecanum-figure8",
    mecanum_square => "mecanum-square",
    omni3_drift => "omni3-drift",
    pucp_greybox => "pucp-greybox",
    pucp_kinematic_circles => "pucp-kinematic-circles",
    pucp_kinematic_straight => "pucp-kinematic-straight",
    pucp_profile => "pucp-profile",
    pucp_pursuit => "pucp-pursuit",
}

#[test]
fn update_golden_selects_by_name() {
    let pick = update_selects;
    assert!(pick("1", "omni3-drift") && pick("all", "omni3-drift"));
    assert!(pick("mecanum-square, omni3-drift", "omni3-drift"));
    assert!(!pick("mecanum-square", "omni3-drift") && !pick("0", "omni3-drift"));
}

#[test]
fn the_golden_set_stays_small() {
    let mut total = 0;
    let mut stack = vec![root().join("golden")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            if e.path().is_dir() {
                stack.push(e.path());
            } else {
                total += e.metadata().unwrap().len();
            }
        }
    }
    // About 150 KB a scenario per renderer: 20 built-ins take 5.6 MB. The cap keeps a size or
    // frame-count change from bloating the repository unnoticed.
    assert!(
        total > 0 && total < 8 * 1024 * 1024,
        "golden images take {total} bytes"
    );
}

/// A copy of the CPU references of `name` under `root/golden/cpu/`.
fn copy_references(name: &str, root: &Path) {
    let from = self::root().join("golden/cpu").join(name);
    for sub in ["frames", "plots"] {
        let to = root.join("golden/cpu").join(name).join(sub);
        std::fs::create_dir_all(&to).unwrap();
        for e in std::fs::read_dir(from.join(sub)).unwrap() {
            let e = e.unwrap();
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// The message of the panic `f` ends in.
fn panic_message(f: impl FnOnce() + std::panic::UnwindSafe) -> String {
    let payload = std::panic::catch_unwind(f).expect_err("the check fails");
    payload
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_default()
}

#[test]
fn a_golden_failure_says_how_to_update_the_references() {
    let name = "lecture10-straight";
    let tmp = tempfile::tempdir().unwrap();
    let update = "`UPDATE_GOLDEN=1 cargo test --test it golden::cpu::`";
    // No references at all.
    let msg = panic_message(|| check_golden_in(tmp.path(), name, RendererChoice::Cpu, false));
    assert!(
        msg.contains("no golden images") && msg.contains(update),
        "{msg}"
    );
    assert!(
        msg.contains("`UPDATE_GOLDEN=lecture10-straight cargo test --test it golden::cpu::`"),
        "{msg}"
    );
    // A reference one pixel off.
    copy_references(name, tmp.path());
    let png = tmp
        .path()
        .join("golden/cpu")
        .join(name)
        .join("plots/path.png");
    let mut img = image::open(&png).unwrap().to_rgba8();
    let p = img.get_pixel_mut(img.width() / 2, img.height() / 2);
    p.0 = [255 - p.0[0], 255 - p.0[1], 255 - p.0[2], 255];
    img.save(&png).unwrap();
    let msg = panic_message(|| check_golden_in(tmp.path(), name, RendererChoice::Cpu, false));
    assert!(
        msg.contains("golden images differ") && msg.contains(update),
        "{msg}"
    );
    assert!(
        tmp.path()
            .join("failures/cpu")
            .join(name)
            .join("actual")
            .exists()
    );
    // A reference too many: the set differs.
    std::fs::copy(&png, png.with_file_name("extra.png")).unwrap();
    let msg = panic_message(|| check_golden_in(tmp.path(), name, RendererChoice::Cpu, false));
    assert!(
        msg.contains("golden set differs") && msg.contains(update),
        "{msg}"
    );
    // And the GPU's names its own target.
    assert!(
        update_hint(name, RendererChoice::Gpu)
            .contains("UPDATE_GOLDEN=1 cargo test --test gpu golden::gpu::")
    );
}
