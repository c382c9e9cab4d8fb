// Places the robot's triangles (robot frame, metres) at frame k's pose and maps them to pixels.
// Poses are relative to the plan's origin so f32 keeps its precision far from zero.

struct Pose { x: f32, y: f32, psi: f32 };

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> poses: array<Pose>;
@group(0) @binding(2) var<storage, read> local_verts: array<Vertex>;
@group(0) @binding(3) var<storage, read_write> out_verts: array<Vertex>;

fn to_px(p: vec2<f32>) -> vec2<f32> {
    return params.m0 * p.x + params.m1 * p.y + params.t;
}

@compute @workgroup_size(64)
fn body_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n_vertices) {
        return;
    }
    let pose = poses[params.k];
    let c = cos(pose.psi);
    let s = sin(pose.psi);
    let l = local_verts[i];
    let world = vec2<f32>(pose.x + c * l.pos.x - s * l.pos.y, pose.y + s * l.pos.x + c * l.pos.y);
    var o: Vertex;
    o.pos = to_px(world);
    o.uv = l.uv;
    o.color = l.color;
    o.clip = params.clip;
    out_verts[i] = o;
}
