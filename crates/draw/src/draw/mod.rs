//! The drawing vocabulary shared by layout and rendering: primitives in pixel space (filled
//! polygons, thick dashed polylines, text), the one rectangle and colour types, their CPU
//! tessellation into triangles, and text measurement from the font embedded in the crate. No
//! GPU here: layout code and its tests use this module alone, and `render` turns its output into
//! pixels. The vertex layout here is the one `shaders/common.wgsl` declares for every shader.

pub use wmr_base::color;
pub mod rect;
pub mod scene;
pub mod tex;
pub mod text;

pub use color::Rgba;
pub use rect::Rect;
pub use scene::{Anchor, HAnchor, Primitive, Scene, VAnchor, Vertex};
