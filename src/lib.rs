//! wmr: a headless simulator for wheeled mobile robots.
//!
//! The crate is layered: [`kinematics`] is pure math over poses and twists; [`scenario`] turns a
//! TOML file into a validated [`kinematics::Simulation`]; [`output`] writes a finished run as
//! files; [`app`] strings them together for the command line. Later layers (rendering, plots,
//! controllers) consume a [`kinematics::Run`] as data.
#![forbid(unsafe_code)]
// Errors carry their file, line, key and source line for the user; they are built once, on the
// way out of a failed command, so their size costs nothing worth boxing for.
#![allow(clippy::result_large_err)]

pub mod cmd;
pub mod compare;
pub mod control;
pub mod draw;
pub mod dynamics;
pub mod error;
pub mod kinematics;
pub mod output;
pub mod plot;
pub mod render;
pub mod scenario;
pub mod view;

pub use error::Error;
