//! The integration tests, one binary (one link instead of one a file): a module per area, each
//! what was once its own `tests/*.rs`. They call the library (`wmr_app::...`) or run the built
//! `wmr` binary; they never use the CLI crate's modules. The tests that need a GPU adapter are
//! in the `gpu` test target (`tests/gpu/`), which reports them as ignored where there is none.
//! Layout, goldens and what needs Chromium or ffprobe: `tests/README.md`.

mod common;

// The source tree's invariants.
mod architecture;

// The model: scenarios, kinematics, control, dynamics.
mod builtin_scenarios;
mod dynamics;
mod final_row;
mod monte_carlo;
mod monte_carlo_spread;
mod navigation;
mod parser_robustness;
mod pinv_w;
mod scenario_bounds;
mod scenario_errors;
mod steering;

// Drawing and rendering: frames, plots, the CPU renderer, shaders.
mod frame_marks;
mod legend_place;
mod mask_elements;
mod plot_details;
mod plots;
mod raster;
mod render;
mod renderer_parity;
mod robot_marks;
mod shaders;
mod tex_labels;
mod together;
mod vector_plots;

// Outputs: the run folder, animations, reports, summaries.
mod gif;
mod overview_page;
mod report_html;
mod summary_json;
mod transaction;
mod video;

// Comparison and goldens.
mod compare;
mod compare_flip;
mod golden;
mod golden_check;
mod golden_findings;
mod golden_masks;
mod golden_reports;
mod golden_update;
mod pixelmatch;

// Commands end to end through the binary.
mod action;
mod cli;
mod cli_mutations;
mod sweep;

// Hostile and bounded input.
mod hostile_golden;
mod hostile_input;
mod hostile_inputs;
mod hostile_memory;
mod hostile_signals;
mod hostile_sweep;
mod hostile_transactions;
mod input_bounds;

/// The tables of the tests that need a GPU adapter, which the `gpu` target runs (its
/// `tests/gpu/main.rs` lists the same modules).
const GPU_TABLES: &[&[common::gpu_tests::GpuTest]] = &[
    cli::GPU,
    compare::GPU,
    frame_marks::GPU,
    gif::GPU,
    golden::GPU,
    monte_carlo::GPU,
    navigation::GPU,
    plots::GPU,
    render::GPU,
    robot_marks::GPU,
    tex_labels::GPU,
    together::GPU,
];

#[test]
fn every_gpu_test_has_a_name_of_its_own() {
    let mut names: Vec<&str> = GPU_TABLES
        .iter()
        .flat_map(|t| t.iter().map(|g| g.name))
        .collect();
    assert!(names.len() > 40, "{names:?}");
    let n = names.len();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), n, "a GPU test name is listed twice");
}

/// A test that needs an adapter is in a `GPU` table, which the `gpu` target runs (and reports
/// as ignored without an adapter); none opens one itself and returns early, which would pass
/// silently.
#[test]
fn tests_that_need_an_adapter_are_in_gpu_tables_the_gpu_target_runs() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let gpu_main = std::fs::read_to_string(dir.join("gpu/main.rs")).unwrap();
    let mut tables = 0;
    for e in std::fs::read_dir(dir.join("it")).unwrap() {
        let path = e.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        if path.extension().is_none_or(|x| x != "rs") || name == "main" || name == "architecture" {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        for early in ["common::gpu()", "TestRenderer::all()", "GpuContext::new()"] {
            assert!(
                !text.contains(early),
                "{name}.rs: {early}: list the test in a GPU table"
            );
        }
        if text.contains("const GPU: &[GpuTest]") {
            tables += 1;
            let module = format!("#[path = \"../it/{name}.rs\"]");
            assert!(
                gpu_main.contains(&module),
                "tests/gpu/main.rs runs {name}'s GPU table"
            );
        }
    }
    assert_eq!(
        tables,
        GPU_TABLES.len(),
        "GPU_TABLES above lists every table"
    );
}
