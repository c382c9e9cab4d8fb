//! wmr's model: [`kinematics`] is pure math over poses and twists (the generalized wheel model,
//! integrators, Monte Carlo), [`control`] and [`dynamics`] are controllers and motor models on
//! top, and [`scenario`] turns a TOML file into a closed, validated model of a run. No image,
//! GPU or video code: its dependency tree has none.
#![forbid(unsafe_code)]

pub mod control;
pub mod dynamics;
pub mod kinematics;
pub mod scenario;
