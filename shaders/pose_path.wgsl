// Turns the (decimated) path points into thick line geometry in pixel space, once per run:
// per segment a quad (6 vertices) plus a hexagon at the segment's end (6 triangles, 18
// vertices) as a round join, so there are no gaps at joins. 24 vertices per segment; frame i
// draws the first 24 * (count_i - 1) vertices.

const VERTS_PER_SEGMENT: u32 = 24u;
const JOIN_SIDES: u32 = 6u;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> points: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read_write> out_verts: array<Vertex>;

fn to_px(p: vec2<f32>) -> vec2<f32> {
    return params.m0 * p.x + params.m1 * p.y + params.t;
}

fn put(idx: u32, p: vec2<f32>) {
    var o: Vertex;
    o.pos = p;
    o.uv = vec2<f32>(-1.0, -1.0);
    o.color = params.color;
    o.clip = params.clip;
    out_verts[idx] = o;
}

@compute @workgroup_size(64)
fn path_main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    // Long paths are dispatched as a 2D grid (at most 65535 workgroups per dimension).
    let seg = gid.x + gid.y * nwg.x * 64u;
    // segments 0..k-1 connect point seg -> seg+1 (n_poses counts the points)
    if (seg >= params.k || seg + 1u >= params.n_poses) {
        return;
    }
    let a = to_px(points[seg]);
    let b = to_px(points[seg + 1u]);
    let hw = 0.5 * params.line_width_px;
    let d = b - a;
    let len = length(d);
    var n = vec2<f32>(0.0, 0.0);
    if (len > 1e-6) {
        n = vec2<f32>(-d.y, d.x) / len * hw;
    }
    let base = seg * VERTS_PER_SEGMENT;
    put(base + 0u, a + n);
    put(base + 1u, a - n);
    put(base + 2u, b + n);
    put(base + 3u, b + n);
    put(base + 4u, a - n);
    put(base + 5u, b - n);
    // hexagon fan (JOIN_SIDES triangles, circumscribing radius hw/cos(pi/N)) at b
    let r = hw / cos(3.14159265 / f32(JOIN_SIDES));
    for (var j = 0u; j < JOIN_SIDES; j = j + 1u) {
        let t0 = 6.2831853 * f32(j) / f32(JOIN_SIDES);
        let t1 = 6.2831853 * f32(j + 1u) / f32(JOIN_SIDES);
        let o = base + 6u + j * 3u;
        put(o + 0u, b);
        put(o + 1u, b + r * vec2<f32>(cos(t0), sin(t0)));
        put(o + 2u, b + r * vec2<f32>(cos(t1), sin(t1)));
    }
}
