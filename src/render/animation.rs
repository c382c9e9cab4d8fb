//! Renders every frame of a [`FramePlan`]: static layers tessellated once, the path built once
//! by a compute pass, the robot placed per frame by another, and frames kept in flight so the
//! GPU renders frame k+1 while frame k is read back and handed to the sink (PNG workers).

use std::collections::VecDeque;

use super::compute::RunGeometry;
use super::pipeline::{Draw, PendingFrame, Renderer};
use super::{GpuContext, RenderError};
use crate::animation::FramePlan;
use crate::draw::Vertex;
use crate::kinematics::Trajectory;
use crate::plot::color::WHITE;

/// Frames submitted ahead of the one being read back.
const IN_FLIGHT: usize = 2;

/// A failure while rendering frames: the GPU's, or the sink's.
#[derive(Debug)]
pub enum FrameError<E> {
    Render(RenderError),
    Sink(E),
}

impl<E> From<RenderError> for FrameError<E> {
    fn from(e: RenderError) -> Self {
        Self::Render(e)
    }
}

/// Draws the frames of `plan` in order, passing each (index, image) to `sink`.
pub fn render_frames<E>(
    ctx: &GpuContext,
    plan: &FramePlan,
    traj: &Trajectory,
    mut sink: impl FnMut(usize, image::RgbaImage) -> Result<(), E>,
) -> Result<(), FrameError<E>> {
    let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let style = plan.axes.style;
    let mut renderer = Renderer::new(
        ctx,
        plan.width,
        plan.height,
        style.title_px.max(style.font_px),
    )?;

    // Static layers, and the glyphs every title will need, once.
    let mut under = Vec::new();
    renderer.tessellate(&plan.under, &mut under)?;
    let mut over = Vec::new();
    renderer.tessellate(&plan.over, &mut over)?;
    let mut title_capacity = 0;
    if let Some(tpl) = &plan.title {
        let mut probe = Vec::new();
        let sample = crate::draw::Primitive::text(
            [0.0, 0.0],
            style.title_px,
            &format!("{tpl}0123456789.-"),
            WHITE,
            crate::draw::Anchor::new(crate::draw::HAnchor::Left, crate::draw::VAnchor::Baseline),
        );
        renderer.tessellate(&[sample], &mut probe)?;
        title_capacity = probe.len() + 6 * 24;
    }
    renderer.upload_atlas(&ctx.queue);
    let none = wgpu::BufferUsages::empty();
    let under_buf = Renderer::vertex_buffer(&ctx.device, "under", &under, none);
    let over_buf = Renderer::vertex_buffer(&ctx.device, "over", &over, none);
    let title_buf = Renderer::vertex_buffer(
        &ctx.device,
        "title",
        &vec![Vertex::solid([0.0, 0.0], [0.0; 4]); title_capacity.max(1)],
        wgpu::BufferUsages::COPY_DST,
    );

    let mut enc = ctx.device.create_command_encoder(&Default::default());
    let geometry = RunGeometry::new(ctx, plan, &mut enc);
    ctx.queue.submit([enc.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(RenderError::Validation(e.to_string()).into());
    }

    let mut in_flight: VecDeque<(usize, PendingFrame)> = VecDeque::with_capacity(IN_FLIGHT + 1);
    let mut title = Vec::new();
    for frame in 0..plan.rows.len() {
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        geometry.encode_robot(&ctx.queue, &mut enc, frame);
        title.clear();
        if let Some(t) = plan.title_primitive(traj, frame) {
            renderer.tessellate(&[t], &mut title)?;
            title.truncate(title_capacity);
            ctx.queue
                .write_buffer(&title_buf, 0, bytemuck::cast_slice(&title));
        }
        // New glyphs (a character the probe did not cover) go up before this frame's pass.
        renderer.upload_atlas(&ctx.queue);
        let draws = [
            Draw {
                buffer: &under_buf,
                vertices: 0..under.len() as u32,
            },
            Draw {
                buffer: &geometry.path,
                vertices: 0..RunGeometry::path_vertices(plan, frame),
            },
            Draw {
                buffer: &geometry.robot,
                vertices: 0..geometry.robot_vertices,
            },
            Draw {
                buffer: &over_buf,
                vertices: 0..over.len() as u32,
            },
            Draw {
                buffer: &title_buf,
                vertices: 0..title.len() as u32,
            },
        ];
        in_flight.push_back((frame, renderer.submit(ctx, enc, WHITE, &draws)?));
        if in_flight.len() > IN_FLIGHT {
            let (i, pending) = in_flight.pop_front().expect("queue is not empty");
            sink(i, pending.wait(&ctx.device)?).map_err(FrameError::Sink)?;
        }
    }
    while let Some((i, pending)) = in_flight.pop_front() {
        sink(i, pending.wait(&ctx.device)?).map_err(FrameError::Sink)?;
    }
    Ok(())
}
