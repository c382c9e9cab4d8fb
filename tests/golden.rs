//! Golden images: the first, middle and last frames and the summary plots of every built-in
//! scenario, small, compared with `tests/golden/<scenario>/` through `wmr compare`'s code.
//! `UPDATE_GOLDEN=1 cargo test --test golden` rewrites the references; a failure writes the
//! actual images and difference images into `tests/failures/<scenario>/` (gitignored).

mod common;

use std::path::{Path, PathBuf};

use wmr::cmd::run::{Options, run_scenario};
use wmr::compare::{Coverage, Tolerances, compare_paths};
use wmr::scenario::{Scenario, builtin};

/// The references were made with Mesa lavapipe (llvmpipe, LLVM 15, Mesa 22.3), the adapter
/// CI has. On lavapipe a re-render is identical, so the defaults (no pixel over the 0.1
/// threshold outside anti-aliased edges, FLIP mean at most 0.01) leave room only for
/// another adapter's edge anti-aliasing.
fn tolerances() -> Tolerances {
    Tolerances::default()
}

const FRAME_SIZE: u32 = 240;
const PLOT_SIZE: (u32, u32) = (320, 240);

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests")
}

/// Renders `name` small into `out` and returns the files that make its golden set.
fn render(name: &str, out: &Path) -> Vec<String> {
    let mut s = Scenario::from_path_or_builtin(name).unwrap();
    (s.render.width, s.render.height) = (FRAME_SIZE, FRAME_SIZE);
    (s.render.plot_width, s.render.plot_height) = PLOT_SIZE;
    let opts = Options {
        out: Some(out.to_path_buf()),
        ..Options::default()
    };
    let outcome = run_scenario(s, &opts).unwrap_or_else(|e| panic!("{name}: {e:#}"));
    let n = outcome.render.as_ref().unwrap().frames;
    let mut files: Vec<String> = [0, n / 2, n - 1]
        .iter()
        .map(|&i| format!("frames/{}", wmr::output::frames::frame_name(i, n)))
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

#[test]
fn every_builtin_scenario_matches_its_golden_images() {
    let Some(_ctx) = common::gpu() else { return };
    let update = std::env::var_os("UPDATE_GOLDEN").is_some();
    let mut failures = Vec::new();
    for b in builtin::ALL {
        let tmp = tempfile::tempdir().unwrap();
        let files = render(b.name, tmp.path());
        let golden = root().join("golden").join(b.name);
        if update {
            let _ = std::fs::remove_dir_all(&golden);
            for f in &files {
                let to = golden.join(f);
                std::fs::create_dir_all(to.parent().unwrap()).unwrap();
                std::fs::copy(tmp.path().join(f), &to).unwrap();
            }
            continue;
        }
        assert!(
            golden.exists(),
            "{}: no golden images; run UPDATE_GOLDEN=1 cargo test --test golden",
            b.name
        );
        let failed_dir = root().join("failures").join(b.name);
        let _ = std::fs::remove_dir_all(&failed_dir);
        let report = compare_paths(
            &golden,
            tmp.path(),
            &tolerances(),
            Coverage::ExpectedOnly,
            Some(&failed_dir.join("diff")),
        )
        .unwrap_or_else(|e| panic!("{}: {e}", b.name));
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
            "{}: golden set differs from the rendered set; run UPDATE_GOLDEN=1",
            b.name
        );
        if !report.passed {
            for f in &files {
                let to = failed_dir.join("actual").join(f);
                std::fs::create_dir_all(to.parent().unwrap()).unwrap();
                let _ = std::fs::copy(tmp.path().join(f), &to);
            }
            failures.push(format!(
                "{}: see {}\n{}",
                b.name,
                failed_dir.display(),
                wmr::compare::report::text(&report)
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "golden images differ:\n{}",
        failures.join("\n")
    );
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
    assert!(
        total > 0 && total < 5 * 1024 * 1024,
        "golden images take {total} bytes"
    );
}
