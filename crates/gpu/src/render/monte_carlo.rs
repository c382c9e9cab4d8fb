//! The Monte Carlo compute pass (`shaders/monte_carlo.wgsl`): every sample of an open-loop run
//! stepped together in f32, one invocation per sample, with the same counter-based noise as
//! the CPU path. It covers runs whose wheel commands do not depend on the state (every
//! segment a constant input), Euler steps and no encoder ticks; [`covers`] says why not
//! otherwise, and the caller steps those on the CPU. The poses at the statistics' rows come back
//! in chunks of samples and are folded, in sample order, by the same
//! [`Accumulator`] as the CPU's.

use super::compute::{buffer, pipeline};
use super::{GpuContext, RenderError, check_buffer, shader};
use wmr_model::kinematics::monte_carlo::{
    Accumulator, MonteCarloRun, NoiseModel, SampleOutcome, w_columns,
};
use wmr_model::kinematics::{Integrator, Pose, Simulation};

const WORKGROUP: u32 = 64;
const MAX_GROUPS_X: u32 = 65535;
/// Bytes of poses one chunk of samples writes.
const CHUNK_BYTES: u64 = 64 << 20;
/// Sample-steps one dispatch takes at most, so no submission runs for long.
const CHUNK_SAMPLE_STEPS: u64 = 1 << 27;

/// `McParams` of `shaders/monte_carlo.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct McUniforms {
    n_samples: u32,
    first_sample: u32,
    n_wheels: u32,
    n_segments: u32,
    n_rows: u32,
    seed: u32,
    dt: f32,
    sigma: f32,
    psi0: f32,
    row_stride: u32,
    _pad: [u32; 2],
}

/// `McSegment` of the shader.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct McSegment {
    steps: u32,
    _pad: [u32; 3],
    twist: [f32; 4],
}

/// Whether the compute pass can step `sim`'s samples, and why not.
pub fn covers(sim: &Simulation, noise: &NoiseModel) -> Result<(), &'static str> {
    if sim.integrator != Integrator::Euler {
        return Err("the compute pass steps Euler only");
    }
    if noise.encoder_ticks_per_rev.is_some() {
        return Err("the encoder-tick odometry runs on the CPU");
    }
    if sim
        .segments
        .iter()
        .any(|s| s.input.constant(&sim.robot).is_none())
    {
        return Err("closed-loop segments step their controllers per sample on the CPU");
    }
    if sim.segments.len() > u32::MAX as usize || sim.total_steps() > u32::MAX as usize {
        return Err("the run is too long for the compute pass's counters");
    }
    Ok(())
}

/// A storage buffer the pass reads.
fn read_only(
    ctx: &GpuContext,
    what: &'static str,
    data: &[u8],
) -> Result<wgpu::Buffer, RenderError> {
    check_buffer(ctx, what, data.len() as u64)?;
    Ok(buffer(&ctx.device, what, data, wgpu::BufferUsages::STORAGE))
}

/// A bind group of `entries` (binding number, buffer) for `p`.
fn bind(
    ctx: &GpuContext,
    p: &wgpu::ComputePipeline,
    entries: &[(u32, &wgpu::Buffer)],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = entries
        .iter()
        .map(|(binding, b)| wgpu::BindGroupEntry {
            binding: *binding,
            resource: b.as_entire_binding(),
        })
        .collect();
    ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("monte carlo"),
        layout: &p.get_bind_group_layout(0),
        entries: &entries,
    })
}

/// Encodes one dispatch of `invocations` (in workgroups of 64, spread over y beyond x's limit).
fn dispatch(
    enc: &mut wgpu::CommandEncoder,
    p: &wgpu::ComputePipeline,
    group: &wgpu::BindGroup,
    invocations: u32,
) {
    let groups = invocations.div_ceil(WORKGROUP).max(1);
    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: Some("monte carlo"),
        timestamp_writes: None,
    });
    pass.set_pipeline(p);
    pass.set_bind_group(0, group, &[]);
    pass.dispatch_workgroups(groups.min(MAX_GROUPS_X), groups.div_ceil(MAX_GROUPS_X), 1);
}

/// A read-write buffer of `bytes` the pass writes and the CPU reads back.
fn output(ctx: &GpuContext, what: &'static str, bytes: u64) -> Result<wgpu::Buffer, RenderError> {
    check_buffer(ctx, what, bytes)?;
    Ok(ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(what),
        size: bytes.max(16),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    }))
}

/// Steps every sample of `sim` under `noise` on the GPU and folds them into `acc` (whose rows
/// are trajectory rows of the nominal run). Call only where [`covers`] is `Ok`.
pub fn run_gpu(
    ctx: &GpuContext,
    sim: &Simulation,
    noise: &NoiseModel,
    mut acc: Accumulator,
) -> Result<MonteCarloRun, RenderError> {
    let rows: Vec<u32> = acc.rows().iter().map(|&r| r as u32).collect();
    let w: Vec<[f32; 4]> = w_columns(sim)
        .iter()
        .map(|c| [c[0] as f32, c[1] as f32, c[2] as f32, 0.0])
        .collect();
    let segments: Vec<McSegment> = sim
        .segments
        .iter()
        .map(|s| {
            let t = s.input.constant(&sim.robot).unwrap_or_default().twist;
            McSegment {
                steps: s.steps as u32,
                _pad: [0; 3],
                twist: [t.u as f32, t.v as f32, t.r as f32, 0.0],
            }
        })
        .collect();
    let p = pipeline(ctx, "monte_carlo.wgsl", "mc_main");
    let seg_buf = read_only(ctx, "monte carlo segments", bytemuck::cast_slice(&segments))?;
    let w_buf = read_only(ctx, "monte carlo W", bytemuck::cast_slice(&w))?;
    let row_buf = read_only(ctx, "monte carlo rows", bytemuck::cast_slice(&rows))?;
    let row_stride = 3 * (rows.len() as u32 + 1);
    let per_sample = u64::from(row_stride) * 4;
    let steps = sim.total_steps().max(1) as u64;
    let chunk = (CHUNK_BYTES / per_sample)
        .min(CHUNK_SAMPLE_STEPS / steps)
        .clamp(1, noise.samples as u64) as usize;
    let out = output(ctx, "monte carlo poses", chunk as u64 * per_sample)?;
    let uniform = buffer(
        &ctx.device,
        "monte carlo params",
        &[0u8; std::mem::size_of::<McUniforms>()],
        wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    );
    let group = bind(
        ctx,
        &p,
        &[
            (2, &uniform),
            (3, &seg_buf),
            (4, &w_buf),
            (5, &row_buf),
            (6, &out),
        ],
    );
    let start = sim.initial_pose;
    let mut first = 0usize;
    while first < noise.samples {
        let count = chunk.min(noise.samples - first);
        let u = McUniforms {
            n_samples: count as u32,
            first_sample: first as u32,
            n_wheels: w.len() as u32,
            n_segments: segments.len() as u32,
            n_rows: rows.len() as u32,
            // The key's seed word, as `noise_key` makes it.
            seed: wmr_model::kinematics::noise::seed_word(noise.seed),
            dt: sim.dt as f32,
            sigma: noise.wheel_speed_std as f32,
            psi0: start.psi as f32,
            row_stride,
            _pad: [0; 2],
        };
        ctx.queue.write_buffer(&uniform, 0, bytemuck::bytes_of(&u));
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        dispatch(&mut enc, &p, &group, count as u32);
        ctx.queue.submit([enc.finish()]);
        let bytes = super::compute::read_buffer(ctx, &out, count as u64 * per_sample)?;
        let poses: &[f32] = bytemuck::cast_slice(&bytes);
        for sample in poses.chunks_exact(row_stride as usize) {
            let pose = |i: usize| {
                let q = &sample[3 * i..3 * i + 3];
                Pose::new(
                    start.x + f64::from(q[0]),
                    start.y + f64::from(q[1]),
                    f64::from(q[2]),
                )
            };
            acc.add(&SampleOutcome {
                at_rows: (0..rows.len()).map(pose).collect(),
                end: pose(rows.len()),
                odometry_end: None,
            });
        }
        first += count;
    }
    Ok(acc.finish())
}

/// `pcg4d` of each key on the GPU: what the test compares with the Rust hash.
pub fn hash_gpu(ctx: &GpuContext, keys: &[[u32; 4]]) -> Result<Vec<[u32; 4]>, RenderError> {
    let module = ctx
        .device
        .create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("monte_carlo.wgsl hash"),
            source: wgpu::ShaderSource::Wgsl(shader("monte_carlo.wgsl").into()),
        });
    // Not through the context's cache, which keeps one pipeline per file (the samples' pass).
    let p = ctx
        .device
        .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("pcg4d"),
            layout: None,
            module: &module,
            entry_point: Some("hash_main"),
            compilation_options: Default::default(),
            cache: None,
        });
    let bytes = std::mem::size_of_val(keys) as u64;
    let input = read_only(ctx, "hash keys", bytemuck::cast_slice(keys))?;
    let out = output(ctx, "hash out", bytes)?;
    let group = bind(ctx, &p, &[(0, &input), (1, &out)]);
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    dispatch(&mut enc, &p, &group, keys.len() as u32);
    ctx.queue.submit([enc.finish()]);
    let data = super::compute::read_buffer(ctx, &out, bytes)?;
    Ok(bytemuck::cast_slice(&data).to_vec())
}
