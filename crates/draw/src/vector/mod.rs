//! Vector output of the drawing vocabulary: a [`crate::draw::Scene`] as SVG text ([`svg`]) and
//! that SVG as a one-page PDF ([`pdf`]), so the summary plots stay sharp in slides and LaTeX.
//! The SVG is drawn from the same primitives the rasterizers draw, with the same rules (pixel-
//! snapped clips, round joins, butt ends, glyph pens), so it rasterizes to the PNG. Knows
//! nothing of robots, plots, GPUs, files or commands: callers hand in a scene and get text or
//! bytes back.

pub mod pdf;
pub mod svg;

pub use pdf::{VectorError, svg_to_pdf};
pub use svg::{FONT_FAMILY, to_svg};
