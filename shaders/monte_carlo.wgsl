// Monte Carlo samples of an open-loop run with noisy wheel speeds, one invocation per sample,
// in f32 (the CPU path in `kinematics::monte_carlo` is the f64 reference). The random numbers
// are `pcg4d` keyed by (sample, step, wheel, seed word), bit for bit the Rust
// `kinematics::noise::pcg4d`, so a sample's noise does not depend on which path draws it. The
// seed word (`kinematics::noise::seed_word` of the seed) comes in the uniforms.

// pcg4d (Jarzynski and Olano, JCGT 2020): wrapping 32-bit arithmetic, as in Rust.
fn pcg4d(key: vec4<u32>) -> vec4<u32> {
    var v = key * 1664525u + 1013904223u;
    v.x += v.y * v.w;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v.w += v.y * v.z;
    v = v ^ (v >> vec4<u32>(16u));
    v.x += v.y * v.w;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v.w += v.y * v.z;
    return v;
}

// Box-Muller's cosine branch of two 24-bit uniforms, u1 in (0, 1] and u2 in [0, 1).
fn standard_normal(key: vec4<u32>) -> f32 {
    let h = pcg4d(key);
    let scale = 1.0 / 16777216.0;
    let u1 = f32((h.x >> 8u) + 1u) * scale;
    let u2 = f32(h.y >> 8u) * scale;
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

// The hash alone, for the test that it matches the Rust one.
@group(0) @binding(0) var<storage, read> hash_keys: array<vec4<u32>>;
@group(0) @binding(1) var<storage, read_write> hash_out: array<vec4<u32>>;

@compute @workgroup_size(64)
fn hash_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i < arrayLength(&hash_keys)) {
        hash_out[i] = pcg4d(hash_keys[i]);
    }
}

// The Rust `render::monte_carlo::McUniforms`.
struct McParams {
    n_samples: u32,
    first_sample: u32,
    n_wheels: u32,
    n_segments: u32,
    n_rows: u32,
    // seed_word(seed), computed on the CPU.
    seed: u32,
    dt: f32,
    sigma: f32,
    // The initial heading (positions start at 0: the Rust side adds the initial position).
    psi0: f32,
    row_stride: u32,
    _pad: vec2<u32>,
};

// A constant segment: its steps and nominal twist (u, v, r).
struct McSegment {
    steps: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    twist: vec4<f32>,
};

@group(0) @binding(2) var<uniform> mc: McParams;
@group(0) @binding(3) var<storage, read> segments: array<McSegment>;
// W's columns (u, v, r per rad/s of each wheel).
@group(0) @binding(4) var<storage, read> w_cols: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> rows: array<u32>;
// Per sample, `row_stride` floats: (x, y, psi) at each row, then at the end.
@group(0) @binding(6) var<storage, read_write> out_poses: array<f32>;

fn write_pose(base: u32, slot: u32, p: vec3<f32>) {
    let o = base + 3u * slot;
    out_poses[o] = p.x;
    out_poses[o + 1u] = p.y;
    out_poses[o + 2u] = p.z;
}

@compute @workgroup_size(64)
fn mc_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let local = gid.x + gid.y * 65535u * 64u;
    if (local >= mc.n_samples) {
        return;
    }
    let sample = mc.first_sample + local;
    let base = local * mc.row_stride;
    var pose = vec3<f32>(0.0, 0.0, mc.psi0);
    var step = 0u;
    var next_row = 0u;
    while (next_row < mc.n_rows && rows[next_row] == 0u) {
        write_pose(base, next_row, pose);
        next_row += 1u;
    }
    for (var s = 0u; s < mc.n_segments; s += 1u) {
        let seg = segments[s];
        for (var k = 0u; k < seg.steps; k += 1u) {
            var tw = seg.twist.xyz;
            for (var i = 0u; i < mc.n_wheels; i += 1u) {
                let z = mc.sigma * standard_normal(vec4<u32>(sample, step, i, mc.seed));
                tw += w_cols[i].xyz * z;
            }
            let c = cos(pose.z);
            let sn = sin(pose.z);
            pose += mc.dt * vec3<f32>(c * tw.x - sn * tw.y, sn * tw.x + c * tw.y, tw.z);
            step += 1u;
            while (next_row < mc.n_rows && rows[next_row] == step) {
                write_pose(base, next_row, pose);
                next_row += 1u;
            }
        }
    }
    while (next_row < mc.n_rows) {
        write_pose(base, next_row, pose);
        next_row += 1u;
    }
    write_pose(base, mc.n_rows, pose);
}
