//! wmr's library API: the pipelines behind every command (run, golden, check, sweep,
//! identify, compare, model, list) as functions over typed options that return typed results
//! and a typed [`Error`]. The `wmr` binary, the tests, the benches and the Python package call
//! this crate; it never parses flags or picks exit codes' wording for a terminal.
//!
//! The layers below are re-exported under their module names so that one dependency reaches
//! them all: [`kinematics`], [`control`], [`dynamics`] and [`scenario`] (the model crate),
//! [`draw`], [`plot`], [`view`], [`raster`] and [`vector`] (the drawing crate), [`render`]
//! (the GPU crate, with the `gpu` feature), [`output`] and [`compare`] (the output crate),
//! and the leaves ([`infile`], [`shown`], [`located`], [`numfmt`], [`markup`]).
#![forbid(unsafe_code)]

pub mod cmd;
pub mod error;

pub use wmr_base::{color, infile, located, markup, numfmt, say, say_err, shown};
pub use wmr_draw::{draw, plot, raster, vector, view};
#[cfg(feature = "gpu")]
pub use wmr_gpu::render;
pub use wmr_model::{control, dynamics, kinematics, scenario};
pub use wmr_output::{compare, output};

pub use error::Error;
