//! wmr: a headless simulator for wheeled mobile robots.
//!
//! The crate is layered: [`kinematics`] is pure math over poses and twists; [`scenario`] turns a
//! TOML file into a validated [`kinematics::Simulation`]; [`output`] writes a finished run as
//! files; [`app`] strings them together for the command line. Later layers (rendering, plots,
//! controllers) consume a [`kinematics::Run`] as data.
#![forbid(unsafe_code)]

pub mod app;
pub mod error;
pub mod kinematics;
pub mod output;
pub mod scenario;

pub use error::Error;
