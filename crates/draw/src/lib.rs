//! wmr's pictures without a GPU: the [`draw`] vocabulary (primitives, text), [`plot`] layout,
//! [`view`] (a finished run laid out as frames, plots and overlays), [`raster`] (the embedded
//! CPU renderer, the same bytes on every machine) and [`vector`] (SVG and PDF). Layout is pure
//! and emits primitives; it knows nothing of files, commands or the GPU. [`renderer`] is the
//! one interface every renderer implements, the GPU's too (frames of a plan into a sink, a
//! scene into an image).
#![forbid(unsafe_code)]

pub mod draw;
pub mod plot;
pub mod raster;
pub mod renderer;
pub mod vector;
pub mod view;
