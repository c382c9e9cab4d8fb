// 2D scene shader: solid triangles and glyph quads share one pipeline so that draw
// order is preserved. uv.x < 0 marks a solid vertex; otherwise the R8 glyph atlas
// gives coverage that multiplies the colour's alpha.

struct Globals {
    // render target size in pixels
    viewport: vec2<f32>,
    // where the target's top-left corner lies in the full image (a sub-rectangle is rendered
    // when only part of a frame changed)
    origin: vec2<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var atlas: texture_2d<f32>;
@group(0) @binding(2) var atlas_sampler: sampler;

struct VsIn {
    @location(0) pos_px: vec2<f32>,
    @location(1) uv: vec2<f32>,
    @location(2) color: vec4<f32>,
    // x0, y0, x1, y1 (px): exact per-pixel clip, independent of scissor rounding
    @location(3) clip_rect: vec4<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) color: vec4<f32>,
    @location(2) @interpolate(flat) clip_rect: vec4<f32>,
};

@vertex
fn vs_main(in: VsIn) -> VsOut {
    var out: VsOut;
    // pixel coordinates (y down) -> NDC (y up)
    let p = in.pos_px - globals.origin;
    let ndc = vec2<f32>(p.x / globals.viewport.x * 2.0 - 1.0,
                        1.0 - p.y / globals.viewport.y * 2.0);
    out.clip = vec4<f32>(ndc, 0.0, 1.0);
    out.uv = in.uv;
    out.color = in.color;
    out.clip_rect = in.clip_rect;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    // in.clip.xy is the pixel centre in the target (x + 0.5, y + 0.5); clip rectangles are in
    // full-image pixels
    let p = in.clip.xy + globals.origin;
    if (p.x < in.clip_rect.x || p.y < in.clip_rect.y || p.x >= in.clip_rect.z || p.y >= in.clip_rect.w) {
        discard;
    }
    // textureSampleLevel is allowed in non-uniform control flow; sample unconditionally
    // and select, so uniformity analysis is happy.
    let cov = textureSampleLevel(atlas, atlas_sampler, max(in.uv, vec2<f32>(0.0)), 0.0).r;
    let a = select(cov, 1.0, in.uv.x < 0.0);
    // premultiplied output; blend state is (One, OneMinusSrcAlpha)
    let alpha = in.color.a * a;
    return vec4<f32>(in.color.rgb * alpha, alpha);
}
