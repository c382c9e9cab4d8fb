//! Plot layout: data-to-pixel scales, round ticks, axes decorations, legends and MATLAB line
//! specs, producing [`crate::draw::Primitive`]s. Pure code, tested without a GPU; it knows
//! nothing of the GPU or files.

pub mod axes;
pub mod decimate;
pub mod figure;
pub mod legend;
pub mod line_spec;
pub mod marker;
mod stack;
pub mod ticks;

pub use axes::{AxesLayout, AxesSpec, Style};
pub use figure::{Axes, Figure, Patch, Series};
pub use line_spec::{LineSpec, LineSpecError, LineStyle, Marker};
