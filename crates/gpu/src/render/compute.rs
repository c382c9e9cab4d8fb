//! Compute passes that turn a run into geometry: the path's thick-line triangles once per run,
//! and the robot's triangles at each frame's pose.

use wgpu::util::DeviceExt;

use super::{GpuContext, shader};
use wmr_draw::draw::Vertex;
use wmr_draw::view::{Affine2, FramePlan};

/// Vertices per path segment written by `pose_path.wgsl` (a quad and a hexagonal join).
pub const PATH_VERTS_PER_SEGMENT: u32 = 24;
const WORKGROUP: u32 = 64;
const MAX_GROUPS_X: u32 = 65535;

/// Size of the compute uniforms, as `shaders/common.wgsl` declares them (checked by a test).
pub const PARAMS_WGSL_SIZE: usize = std::mem::size_of::<PassUniforms>();

/// Uniforms of both compute passes (the layout of `Params` in `shaders/common.wgsl`; named
/// apart from `dynamics::Params`, the grey-box model's parameters).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct PassUniforms {
    m0: [f32; 2],
    m1: [f32; 2],
    t: [f32; 2],
    k: u32,
    n_vertices: u32,
    line_width_px: f32,
    n_poses: u32,
    _pad: [f32; 2],
    color: [f32; 4],
    clip: [f32; 4],
}

impl PassUniforms {
    fn new(map: &Affine2, clip: [f32; 4]) -> Self {
        Self {
            m0: map.m0,
            m1: map.m1,
            t: map.t,
            k: 0,
            n_vertices: 0,
            line_width_px: 0.0,
            n_poses: 0,
            _pad: [0.0; 2],
            color: [0.0; 4],
            clip,
        }
    }
}

pub(super) fn buffer(
    device: &wgpu::Device,
    label: &str,
    data: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    // Storage bindings may not be empty.
    let pad = [0u8; 16];
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: if data.is_empty() { &pad } else { data },
        usage,
    })
}

fn output(device: &wgpu::Device, label: &str, vertices: u32) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: u64::from(vertices.max(1)) * std::mem::size_of::<Vertex>() as u64,
        usage: wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::VERTEX
            | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    })
}

/// The compute pipeline of `file`'s `entry`, made once per device.
pub(super) fn pipeline(ctx: &GpuContext, file: &'static str, entry: &str) -> wgpu::ComputePipeline {
    ctx.compute_pipeline(file, || {
        let device = &ctx.device;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(file),
            source: wgpu::ShaderSource::Wgsl(shader(file).into()),
        });
        device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(file),
            layout: None,
            module: &module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        })
    })
}

fn bind(
    device: &wgpu::Device,
    p: &wgpu::ComputePipeline,
    buffers: &[&wgpu::Buffer],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = buffers
        .iter()
        .enumerate()
        .map(|(i, b)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: b.as_entire_binding(),
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &p.get_bind_group_layout(0),
        entries: &entries,
    })
}

/// The GPU side of a [`FramePlan`]: path triangles (built by [`RunGeometry::new`]) and the robot
/// at a frame (rebuilt by [`RunGeometry::encode_robot`]).
pub struct RunGeometry {
    body_pipeline: wgpu::ComputePipeline,
    body_params: wgpu::Buffer,
    body_bind: wgpu::BindGroup,
    body_template: PassUniforms,
    pub robot: wgpu::Buffer,
    pub robot_vertices: u32,
    pub path: wgpu::Buffer,
}

impl RunGeometry {
    /// Uploads the plan's poses and path and encodes the path pass into `enc`.
    pub fn new(ctx: &GpuContext, plan: &FramePlan, enc: &mut wgpu::CommandEncoder) -> Self {
        let device = &ctx.device;
        let clip = plan.axes.plot.as_array();
        let storage = wgpu::BufferUsages::STORAGE;
        let uniform = wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST;

        // Path: every segment once.
        let path_pipeline = pipeline(ctx, "pose_path.wgsl", "path_main");
        let points = buffer(
            device,
            "path points",
            bytemuck::cast_slice(&plan.path),
            storage,
        );
        let segments = (plan.path.len() as u32).saturating_sub(1);
        let path = output(device, "path vertices", segments * PATH_VERTS_PER_SEGMENT);
        let mut pp = PassUniforms::new(&plan.map, clip);
        pp.k = segments;
        pp.n_poses = plan.path.len() as u32;
        pp.line_width_px = plan.path_width_px;
        pp.color = plan.path_color;
        let path_params = buffer(device, "path params", bytemuck::bytes_of(&pp), uniform);
        let path_bind = bind(device, &path_pipeline, &[&path_params, &points, &path]);
        if segments > 0 {
            let groups = segments.div_ceil(WORKGROUP);
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("path"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&path_pipeline);
            pass.set_bind_group(0, &path_bind, &[]);
            pass.dispatch_workgroups(groups.min(MAX_GROUPS_X), groups.div_ceil(MAX_GROUPS_X), 1);
        }

        // Robot: its triangles and every frame's pose; one small dispatch per frame.
        let body_pipeline = pipeline(ctx, "pose_body.wgsl", "body_main");
        let poses = buffer(
            device,
            "frame poses",
            bytemuck::cast_slice(&plan.frame_poses),
            storage,
        );
        let local = buffer(
            device,
            "robot triangles",
            bytemuck::cast_slice(&plan.robot_local),
            storage,
        );
        let robot_vertices = plan.robot_local.len() as u32;
        let robot = output(device, "robot vertices", robot_vertices);
        let mut bp = PassUniforms::new(&plan.map, clip);
        bp.n_vertices = robot_vertices;
        bp.n_poses = plan.frame_poses.len() as u32;
        let body_params = buffer(device, "robot params", bytemuck::bytes_of(&bp), uniform);
        let body_bind = bind(
            device,
            &body_pipeline,
            &[&body_params, &poses, &local, &robot],
        );
        Self {
            body_pipeline,
            body_params,
            body_bind,
            body_template: bp,
            robot,
            robot_vertices,
            path,
        }
    }

    /// Vertices of the path that frame `frame` draws.
    pub fn path_vertices(plan: &FramePlan, frame: usize) -> u32 {
        plan.path_count[frame].saturating_sub(1) * PATH_VERTS_PER_SEGMENT
    }

    /// Writes frame `frame`'s index and encodes the robot pass. The queue orders this write
    /// after earlier submissions, so frames may be in flight.
    pub fn encode_robot(&self, queue: &wgpu::Queue, enc: &mut wgpu::CommandEncoder, frame: usize) {
        let mut p = self.body_template;
        p.k = frame as u32;
        queue.write_buffer(&self.body_params, 0, bytemuck::bytes_of(&p));
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("robot"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.body_pipeline);
        pass.set_bind_group(0, &self.body_bind, &[]);
        pass.dispatch_workgroups(self.robot_vertices.div_ceil(WORKGROUP).max(1), 1, 1);
    }
}

/// CPU twin of `pose_path.wgsl` for tests: the triangles of the first `points.len() - 1`
/// segments in pixels.
pub fn path_vertices_cpu(
    points_px: &[[f32; 2]],
    width_px: f32,
    color: [f32; 4],
    clip: [f32; 4],
) -> Vec<Vertex> {
    const SIDES: usize = 6;
    let v = |p: [f32; 2]| Vertex {
        pos: p,
        uv: [-1.0, -1.0],
        color,
        clip,
    };
    let hw = 0.5 * width_px;
    let mut out = Vec::new();
    for seg in points_px.windows(2) {
        let (a, b) = (seg[0], seg[1]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let len = d[0].hypot(d[1]);
        let n = if len > 1e-6 {
            [-d[1] / len * hw, d[0] / len * hw]
        } else {
            [0.0, 0.0]
        };
        let add = |p: [f32; 2], q: [f32; 2]| [p[0] + q[0], p[1] + q[1]];
        let sub = |p: [f32; 2], q: [f32; 2]| [p[0] - q[0], p[1] - q[1]];
        for p in [
            add(a, n),
            sub(a, n),
            add(b, n),
            add(b, n),
            sub(a, n),
            sub(b, n),
        ] {
            out.push(v(p));
        }
        let r = hw / (std::f32::consts::PI / SIDES as f32).cos();
        for j in 0..SIDES {
            let t0 = std::f32::consts::TAU * j as f32 / SIDES as f32;
            let t1 = std::f32::consts::TAU * (j + 1) as f32 / SIDES as f32;
            out.push(v(b));
            out.push(v([b[0] + r * t0.cos(), b[1] + r * t0.sin()]));
            out.push(v([b[0] + r * t1.cos(), b[1] + r * t1.sin()]));
        }
    }
    out
}

/// Reads a buffer back (tests and diagnostics).
pub fn read_buffer(
    ctx: &GpuContext,
    src: &wgpu::Buffer,
    bytes: u64,
) -> Result<Vec<u8>, super::RenderError> {
    use super::RenderError;
    if bytes == 0 {
        return Ok(Vec::new());
    }
    let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("staging"),
        size: bytes,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    enc.copy_buffer_to_buffer(src, 0, &staging, 0, bytes);
    let idx = ctx.queue.submit([enc.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    staging.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    ctx.device
        .poll(wgpu::PollType::Wait {
            submission_index: Some(idx),
            timeout: None,
        })
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    rx.recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let data = staging
        .get_mapped_range(..)
        .map_err(|e| RenderError::Readback(format!("{e:?}")))?
        .to_vec();
    staging.unmap();
    Ok(data)
}
