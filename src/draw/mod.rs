//! The drawing vocabulary shared by layout and rendering: primitives in pixel space (filled
//! polygons, thick dashed polylines, text), their CPU tessellation into triangles, and text
//! measurement from the font embedded in the crate. No GPU here: layout code and its tests use
//! this module alone, and `render` turns its output into pixels.

pub mod scene;
pub mod text;

pub use scene::{Anchor, ClipRect, HAnchor, Primitive, Scene, VAnchor, Vertex};
