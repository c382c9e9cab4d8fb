//! The tests that need a GPU adapter, one binary without libtest's harness (`harness = false`):
//! it runs the `GPU` table of each test module of `tests/it/` (compiled here a second time, for
//! those tables; their `#[test]`s are the `it` target's) as libtest-mimic trials. A trial
//! opens its own context; where none opens it is reported as ignored, with the reason, except
//! where `CI` is set: there a missing adapter fails it, so CI cannot pass without rendering.
//! `cargo test --test gpu -- --list` lists them; filters and `--exact` work as with libtest.

use libtest_mimic::{Arguments, Completion, Failed, Trial};

use common::gpu_tests::GpuTest;

#[path = "../it/common/mod.rs"]
#[allow(dead_code)] // the helpers only the `it` target uses
mod common;

// Modules of `tests/it/`; only their `GPU` tables are used here (their `#[test]`s and the
// helpers only those call are compiled out or dead in this target).
#[path = "../it/cli.rs"]
#[allow(dead_code, unused_imports)]
mod cli;
#[path = "../it/compare.rs"]
#[allow(dead_code, unused_imports)]
mod compare;
#[path = "../it/frame_marks.rs"]
#[allow(dead_code, unused_imports)]
mod frame_marks;
#[path = "../it/gif.rs"]
#[allow(dead_code, unused_imports)]
mod gif;
#[path = "../it/golden.rs"]
#[allow(dead_code, unused_imports)]
mod golden;
#[path = "../it/monte_carlo.rs"]
#[allow(dead_code, unused_imports)]
mod monte_carlo;
#[path = "../it/navigation.rs"]
#[allow(dead_code, unused_imports)]
mod navigation;
#[path = "../it/plots.rs"]
#[allow(dead_code, unused_imports)]
mod plots;
#[path = "../it/render.rs"]
#[allow(dead_code, unused_imports)]
mod render;
#[path = "../it/robot_marks.rs"]
#[allow(dead_code, unused_imports)]
mod robot_marks;
#[path = "../it/tex_labels.rs"]
#[allow(dead_code, unused_imports)]
mod tex_labels;
#[path = "../it/together.rs"]
#[allow(dead_code, unused_imports)]
mod together;

/// Every table, with the module it comes from.
const TABLES: &[(&str, &[GpuTest])] = &[
    ("cli", cli::GPU),
    ("compare", compare::GPU),
    ("frame_marks", frame_marks::GPU),
    ("gif", gif::GPU),
    ("golden", golden::GPU),
    ("monte_carlo", monte_carlo::GPU),
    ("navigation", navigation::GPU),
    ("plots", plots::GPU),
    ("render", render::GPU),
    ("robot_marks", robot_marks::GPU),
    ("tex_labels", tex_labels::GPU),
    ("together", together::GPU),
];

/// A trial that runs `test` on its adapter, or is ignored (failed where required) without one.
fn trial(module: &str, test: &'static GpuTest) -> Trial {
    Trial::ignorable_test(format!("{module}::{}", test.name), move || {
        match test.adapter.open() {
            Ok(ctx) => {
                (test.run)(ctx);
                Ok(Completion::Completed)
            }
            Err(e) if test.adapter.required() => {
                Err(Failed::from(format!("CI has no GPU adapter: {e}")))
            }
            Err(e) => Ok(Completion::ignored_with(e)),
        }
    })
}

fn main() {
    let args = Arguments::from_args();
    let trials = TABLES
        .iter()
        .flat_map(|(module, tests)| tests.iter().map(|t| trial(module, t)))
        .collect();
    libtest_mimic::run(&args, trials).exit();
}
