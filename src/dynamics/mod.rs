//! Dynamics: motor sizing after the paper, the assignment's grey-box PWM-to-velocity model
//! driving a robot, and the model's identification from encoder data. Pure math; the scenario
//! and command layers read and write the files.

pub mod drive;
pub mod identify;
pub mod sizing;
