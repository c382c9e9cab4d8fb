//! Plot layout: data-to-pixel scales, round ticks, axes decorations, legends and MATLAB line
//! specs, producing [`crate::draw::Primitive`]s. Pure code, tested without a GPU; it knows
//! nothing of wgpu or files.

pub mod axes;
pub mod color;
pub mod decimate;
pub mod figure;
pub mod legend;
pub mod marker;
pub mod ticks;

pub use axes::{AxesLayout, AxesSpec, Rect, Style};
pub use color::{LineSpec, LineStyle, Marker, Rgba};
pub use figure::{Axes, Figure, Patch, Series};
