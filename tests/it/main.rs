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
mod navigation;
mod parser_robustness;
mod scenario_bounds;
mod scenario_errors;
mod steering;

// Drawing and rendering: frames, plots, the CPU renderer, shaders.
mod frame_marks;
mod plots;
mod raster;
mod render;
mod renderer_parity;
mod shaders;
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
mod pixelmatch;

// Commands end to end through the binary.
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
