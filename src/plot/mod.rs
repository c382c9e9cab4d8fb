//! Plot layout: data-to-pixel scales, round ticks, axes decorations, legends and MATLAB line
//! specs, producing [`crate::draw::Primitive`]s. Pure code, tested without a GPU; it knows
//! nothing of wgpu or files.

pub mod axes;
pub mod color;
pub mod legend;
pub mod ticks;

pub use axes::{AxesLayout, AxesSpec, Rect, Style};
pub use color::{LineSpec, LineStyle, Rgba};
