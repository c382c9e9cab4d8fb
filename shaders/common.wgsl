// Declarations every wmr shader shares, prepended to each at build time (`render::SHADERS`):
// the vertex layout of the Rust `draw::Vertex` and the compute passes' uniform block.

// Same layout as the Rust `Vertex` (48 bytes): pos, uv, color, clip. The scene shader reads
// the same four fields as vertex attributes 0 to 3.
struct Vertex {
    pos: vec2<f32>,
    uv: vec2<f32>,
    color: vec4<f32>,
    clip: vec4<f32>,
};

// Uniforms of the compute passes (the Rust `render::compute::Params`).
struct Params {
    // pixel = m0 * x + m1 * y + t
    m0: vec2<f32>,
    m1: vec2<f32>,
    t: vec2<f32>,
    k: u32,
    n_vertices: u32,
    line_width_px: f32,
    n_poses: u32,
    _pad: vec2<f32>,
    color: vec4<f32>,
    clip: vec4<f32>,
};

