//! wmr: a headless simulator for wheeled mobile robots.
//!
//! The crate is layered (ARCHITECTURE.md has the map): [`kinematics`] is pure math over poses
//! and twists, with [`control`] and [`dynamics`] as controllers on top; [`scenario`] turns a
//! TOML file into a validated model; [`view`] lays out a finished [`kinematics::Run`] as
//! pictures through [`plot`] and the [`draw`] vocabulary; [`render`] (the only GPU code) or [`raster`] (the
//! embedded CPU renderer) turns them into pixels; [`output`] writes a run as a transaction; [`compare`] checks images; [`cmd`]
//! strings them together for the command line.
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
pub mod infile;
pub mod kinematics;
pub mod located;
pub mod markup;
pub mod numfmt;
pub mod output;
pub mod plot;
pub mod raster;
pub mod render;
pub mod scenario;
pub mod shown;
pub mod vector;
pub mod view;

pub use error::Error;
