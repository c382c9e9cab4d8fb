//! Dynamics: motor sizing after the paper, the assignment's grey-box PWM-to-velocity model
//! driving a robot, and the model's identification from encoder data. Pure math; the scenario
//! and command layers read and write the files.
//!
//! The grey-box model is [`model`] (parameters, the one RK4 step, simulation); [`drive`] runs
//! it in a scenario; [`signal`] turns encoder counts into filtered body speeds; [`fit`]
//! identifies the model from them; [`synthesis`] makes synthetic encoder records.

pub mod drive;
pub mod fit;
pub mod model;
pub mod signal;
pub mod sizing;
pub mod synthesis;

#[cfg(test)]
mod fixtures;

pub use fit::{Fit, IdentifyError, IdentifyInput, MIN_SAMPLES, check_inputs, identify};
pub use model::{Params, Sampled, simulate, simulate_with_means};
pub use signal::{
    Measurement, body_speeds, fit_percent, median_filter, moving_average, wheel_speeds,
};
pub use synthesis::{PWM_SCHEDULE, PWM_STEP_SECONDS, SynthesisInput, Synthetic, synthesize};
