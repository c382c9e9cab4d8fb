//! wmr's own pictures, as layout: the animation's frame plan and the robot's shape, the summary
//! figures of a run, and the identification figure. Everything here is pure data built from a
//! finished run (or a fit) through the generic [`crate::plot`] layer and the [`crate::draw`]
//! vocabulary; it knows nothing of the GPU, files or the command line, and never feeds back into
//! the simulation. [`wmr_gpu::render`] turns what it builds into pixels.

pub mod elements;
mod frame_layers;
pub mod frame_plan;
pub mod identification;
pub mod monte_carlo;
pub mod palette;
pub mod robot_shape;
pub mod summary;
pub mod sweep_plots;
pub mod together;
pub mod together_plots;

pub use frame_plan::{FramePlan, decimate_path, frame_rows, title_for};
pub use robot_shape::{Affine2, RobotShape, place};
pub use summary::{SummaryPlot, summary_plots, wheel_labels};
pub use together::{MAX_RUNS, RunToDraw, TogetherPlan, plan_together};
