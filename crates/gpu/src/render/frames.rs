//! Renders every frame of a [`FramePlan`] into a [`FrameSink`]: static layers tessellated
//! once, the path built once by a compute pass, the robot placed per frame by another, and
//! frames kept in flight so the GPU renders frame k+1 while frame k is read back and handed to
//! the sink (PNG workers).
//!
//! Only what changed is rasterized: frame 0 is drawn whole, and each later frame redraws, in
//! full (every layer, clipped to the rectangle), the rectangle covering the robot's previous
//! and current place and the path's new segments (and those of the other runs drawn together),
//! plus the title's own box when its text
//! changes. Everything outside those rectangles is the same in both frames, so it
//! is kept from the previous frame. On a software rasterizer this is most of the speed. A
//! rectangle is rasterized at an offset, whose rounding may, rarely, put an anti-aliased edge
//! pixel one step from where a whole-frame render puts it; the same scenario always gives the
//! same bytes.

use std::collections::{HashMap, VecDeque};

use super::compute::RunGeometry;
use super::pipeline::{Draw, PendingFrame, Region, Renderer, Target};
use super::{GpuContext, RenderError};
use wmr_base::color::WHITE;
use wmr_draw::draw::Rect;
use wmr_draw::draw::Vertex;
use wmr_draw::renderer::{FrameError, FrameSink};
use wmr_draw::view::FramePlan;
use wmr_model::kinematics::Trajectory;

/// Frames submitted ahead of the one being read back.
const IN_FLIGHT: usize = 2;

/// Rectangles are grown to a multiple of this many pixels, so a few target sizes serve a whole
/// run (32 rasterizes a quarter fewer pixels than 64 for the lecture's robot).
const SNAP: u32 = 32;

/// Render targets kept by size; beyond that many sizes the map starts again (a target still in
/// flight stays alive until its commands are done).
const MAX_TARGETS: usize = 16;

/// How much of each frame is rasterized.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Redraw {
    /// Only the rectangles that changed since the previous frame (the GPU renderer's
    /// [`wmr_draw::renderer::Renderer::frames`]).
    Changed,
    /// Every frame whole (the reference the default is tested against).
    Whole,
}

/// Draws the frames of `plan` in order and hands those `sink` wants to its
/// [`FrameSink::push`] (each frame is drawn from the previous, so every frame is drawn), in
/// images [`FrameSink::spare`] hands back when it has them: no fresh pages to fault in for
/// every frame.
pub fn render_frames(
    ctx: &GpuContext,
    plan: &FramePlan,
    traj: &Trajectory,
    redraw: Redraw,
    sink: &dyn FrameSink,
) -> Result<(), FrameError> {
    let mut layers = Layers::new(ctx, plan)?;
    let (w, h) = (plan.width, plan.height);
    let mut canvas = image::RgbaImage::from_pixel(w, h, image::Rgba([255, 255, 255, 255]));
    let mut in_flight: VecDeque<(usize, Vec<PendingFrame>)> =
        VecDeque::with_capacity(IN_FLIGHT + 1);
    let finish = |frame: usize,
                  parts: Vec<PendingFrame>,
                  canvas: &mut image::RgbaImage|
     -> Result<(), FrameError> {
        for part in parts {
            part.wait_into(&ctx.device, canvas)?;
        }
        if !sink.wants(frame) {
            return Ok(());
        }
        let mut out = sink
            .spare()
            .filter(|img| img.dimensions() == canvas.dimensions())
            .unwrap_or_else(|| image::RgbaImage::new(w, h));
        out.copy_from_slice(canvas);
        Ok(sink.push(frame, out)?)
    };
    for frame in 0..plan.rows.len() {
        let rects = if frame == 0 || redraw == Redraw::Whole {
            vec![(0u8, Rect::new(0.0, 0.0, w as f32, h as f32))]
        } else {
            changed_rects(plan, traj, frame)
        };
        let parts = layers.encode_frame(ctx, plan, traj, frame, &rects)?;
        in_flight.push_back((frame, parts));
        if in_flight.len() > IN_FLIGHT {
            let (i, parts) = in_flight.pop_front().expect("queue is not empty");
            finish(i, parts, &mut canvas)?;
        }
    }
    while let Some((i, parts)) = in_flight.pop_front() {
        finish(i, parts, &mut canvas)?;
    }
    Ok(())
}

/// What stays on the GPU for a whole run: the static layers (tessellated once, with an index of
/// where each primitive's vertices are), the path and robot geometry of the compute passes, the
/// per-frame overlay buffer, and the render targets by size.
struct Layers {
    renderer: Renderer,
    under: wgpu::Buffer,
    under_index: RangeIndex,
    over: wgpu::Buffer,
    over_index: RangeIndex,
    /// The legend, drawn after the overlay (over every mark).
    legend: wgpu::Buffer,
    legend_index: RangeIndex,
    path_index: RangeIndex,
    geometry: RunGeometry,
    overlay: wgpu::Buffer,
    overlay_capacity: usize,
    overlay_vertices: Vec<Vertex>,
    targets: HashMap<(u8, u32, u32), Target>,
}

impl Layers {
    fn new(ctx: &GpuContext, plan: &FramePlan) -> Result<Self, RenderError> {
        let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let style = plan.axes.style;
        let mut renderer = Renderer::new(
            ctx,
            plan.width,
            plan.height,
            style.title_px.max(style.font_px),
        )?;
        // Static layers, and the glyphs every title will need, once.
        let (under, under_index) = tessellate_indexed(&mut renderer, &plan.under)?;
        let (over, over_index) = tessellate_indexed(&mut renderer, &plan.over)?;
        let (legend, legend_index) = tessellate_indexed(&mut renderer, &plan.legend_layer)?;
        let most = under.len().max(over.len()).max(legend.len());
        let bytes = (most * std::mem::size_of::<Vertex>()) as u64;
        super::check_buffer(ctx, "static layers", bytes)?;
        let mut overlay_capacity = 0;
        if let Some(tpl) = &plan.title {
            let mut probe = Vec::new();
            let anchor = wmr_draw::draw::Anchor::new(
                wmr_draw::draw::HAnchor::Left,
                wmr_draw::draw::VAnchor::Baseline,
            );
            // The title is a TeX label (its glyphs, scripts at their sizes), and the digits.
            let at = |text: &str| {
                wmr_draw::draw::Primitive::text([0.0, 0.0], style.title_px, text, WHITE, anchor)
            };
            let label = wmr_draw::draw::Primitive::label(
                [0.0, 0.0],
                style.title_px,
                &wmr_draw::view::title_for(tpl, 0.0, 1),
                WHITE,
                anchor,
            );
            renderer.tessellate(&[at(&format!("{tpl}0123456789.-")), label], &mut probe)?;
            overlay_capacity = probe.len() + 6 * 24;
        }
        renderer.upload_atlas(&ctx.queue);
        let none = wgpu::BufferUsages::empty();
        let under = Renderer::vertex_buffer(&ctx.device, "under", &under, none);
        let over = Renderer::vertex_buffer(&ctx.device, "over", &over, none);
        let legend = Renderer::vertex_buffer(&ctx.device, "legend", &legend, none);
        let overlay_capacity = overlay_capacity.max(1);
        let overlay = overlay_buffer(&ctx.device, overlay_capacity);
        let vertex = std::mem::size_of::<Vertex>() as u64;
        let segments = plan.path.len().saturating_sub(1) as u64;
        let per = u64::from(super::compute::PATH_VERTS_PER_SEGMENT);
        super::check_buffer(ctx, "path", segments * per * vertex)?;
        super::check_buffer(ctx, "robot", plan.robot_local.len() as u64 * vertex)?;
        super::check_buffer(ctx, "frame poses", plan.frame_poses.len() as u64 * 12)?;
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        let geometry = RunGeometry::new(ctx, plan, &mut enc);
        ctx.queue.submit([enc.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Validation(e.to_string()));
        }
        Ok(Self {
            renderer,
            under,
            under_index,
            over,
            over_index,
            legend,
            legend_index,
            path_index: path_index(plan),
            geometry,
            overlay,
            overlay_capacity,
            overlay_vertices: Vec::new(),
            targets: HashMap::new(),
        })
    }

    /// Tessellates frame `frame`'s per-frame content into the overlay buffer: the other runs'
    /// paths (drawn before the robot), the other runs' robots (after it: later runs over
    /// earlier ones, MATLAB's `hold on`), then the overlay (title, marks: over everything but the
    /// legend).
    /// Returns where the other runs' robots start and end in it.
    fn upload_overlay(
        &mut self,
        ctx: &GpuContext,
        plan: &FramePlan,
        traj: &Trajectory,
        frame: usize,
    ) -> Result<(u32, u32), RenderError> {
        self.overlay_vertices.clear();
        self.renderer
            .tessellate(&plan.companion_paths(frame), &mut self.overlay_vertices)?;
        let paths_end = self.overlay_vertices.len() as u32;
        self.renderer
            .tessellate(&plan.companion_robots(frame), &mut self.overlay_vertices)?;
        let robots_end = self.overlay_vertices.len() as u32;
        self.renderer
            .tessellate(&plan.overlay(traj, frame), &mut self.overlay_vertices)?;
        if self.overlay_vertices.len() > self.overlay_capacity {
            // A bigger overlay than any before: a new buffer (frames in flight keep the old one).
            self.overlay_capacity = self.overlay_vertices.len().next_power_of_two();
            self.overlay = overlay_buffer(&ctx.device, self.overlay_capacity);
        }
        if !self.overlay_vertices.is_empty() {
            ctx.queue.write_buffer(
                &self.overlay,
                0,
                bytemuck::cast_slice(&self.overlay_vertices),
            );
        }
        Ok((paths_end, robots_end))
    }

    /// Uploads frame `frame`'s robot pose and overlay, and encodes one render pass per
    /// rectangle; returns the rectangles' read-backs, started.
    fn encode_frame(
        &mut self,
        ctx: &GpuContext,
        plan: &FramePlan,
        traj: &Trajectory,
        frame: usize,
        rects: &[(u8, Rect)],
    ) -> Result<Vec<PendingFrame>, RenderError> {
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        self.geometry.encode_robot(&ctx.queue, &mut enc, frame);
        let (paths_end, robots_end) = self.upload_overlay(ctx, plan, traj, frame)?;
        // New glyphs (a character the probe did not cover) go up before this frame's pass.
        self.renderer.upload_atlas(&ctx.queue);
        let segments = (plan.path_count[frame] as usize).saturating_sub(1);
        let region = |r: Rect| {
            let (origin, size) = snap(r, plan.width, plan.height);
            let area = Rect::new(
                origin.0 as f32,
                origin.1 as f32,
                (origin.0 + size.0) as f32,
                (origin.1 + size.1) as f32,
            );
            // Only geometry that reaches the rectangle: the software rasterizer pays for every
            // vertex it is given, drawn or not.
            let mut draws = Vec::new();
            let under = &self.under;
            draws.extend(self.under_index.select(area, usize::MAX).map(|v| Draw {
                buffer: under,
                vertices: v,
            }));
            let path = &self.geometry.path;
            draws.extend(self.path_index.select(area, segments).map(|v| Draw {
                buffer: path,
                vertices: v,
            }));
            if paths_end > 0 {
                draws.push(Draw {
                    buffer: &self.overlay,
                    vertices: 0..paths_end,
                });
            }
            draws.push(Draw {
                buffer: &self.geometry.robot,
                vertices: 0..self.geometry.robot_vertices,
            });
            if robots_end > paths_end {
                draws.push(Draw {
                    buffer: &self.overlay,
                    vertices: paths_end..robots_end,
                });
            }
            let over = &self.over;
            draws.extend(self.over_index.select(area, usize::MAX).map(|v| Draw {
                buffer: over,
                vertices: v,
            }));
            draws.push(Draw {
                buffer: &self.overlay,
                vertices: robots_end..self.overlay_vertices.len() as u32,
            });
            let legend = &self.legend;
            draws.extend(self.legend_index.select(area, usize::MAX).map(|v| Draw {
                buffer: legend,
                vertices: v,
            }));
            Region {
                origin,
                row: 0,
                width: size.0,
                height: size.1,
                draws,
            }
        };
        let regions: Vec<Region<'_>> = rects.iter().map(|&(_, r)| region(r)).collect();
        let mut parts = Vec::with_capacity(1);
        if let [a, b] = &regions[..] {
            // Two rectangles (the robot's and the title's) share one pass, one above the
            // other in a stacked target: a software rasterizer pays for every pass.
            let size = (a.width.max(b.width), a.height + b.height);
            let regions = [
                Region {
                    row: 0,
                    draws: a.draws.clone(),
                    ..*a
                },
                Region {
                    row: a.height,
                    draws: b.draws.clone(),
                    ..*b
                },
            ];
            let t = target(&mut self.targets, &self.renderer, ctx, (2, size.0, size.1));
            parts.push(
                self.renderer
                    .encode_regions(ctx, &mut enc, t, WHITE, &regions)?,
            );
        } else {
            for r in &regions {
                let t = target(
                    &mut self.targets,
                    &self.renderer,
                    ctx,
                    (0, r.width, r.height),
                );
                parts.push(
                    self.renderer
                        .encode(ctx, &mut enc, t, r.origin, WHITE, &r.draws)?,
                );
            }
        }
        let submission = ctx.queue.submit([enc.finish()]);
        for p in &mut parts {
            p.start(submission.clone());
        }
        Ok(parts)
    }
}

/// The target of `key` (regions, width, height), made on first use; past [`MAX_TARGETS`]
/// sizes the map starts again (a target still in flight stays alive until its commands are
/// done).
fn target<'a>(
    targets: &'a mut HashMap<(u8, u32, u32), Target>,
    renderer: &Renderer,
    ctx: &GpuContext,
    key: (u8, u32, u32),
) -> &'a Target {
    if targets.len() >= MAX_TARGETS && !targets.contains_key(&key) {
        targets.clear();
    }
    targets
        .entry(key)
        .or_insert_with(|| renderer.stacked_target(ctx, key.1, key.2, usize::from(key.0.max(1))))
}

fn overlay_buffer(device: &wgpu::Device, capacity: usize) -> wgpu::Buffer {
    Renderer::vertex_buffer(
        device,
        "overlay",
        &vec![Vertex::solid([0.0, 0.0], [0.0; 4]); capacity],
        wgpu::BufferUsages::COPY_DST,
    )
}

/// Vertex ranges of a buffer with the pixel bounding box of each, in drawing order.
struct RangeIndex {
    items: Vec<(std::ops::Range<u32>, Rect)>,
}

impl RangeIndex {
    /// Ranges among the first `limit` items whose boxes meet `area`, adjacent ones merged.
    fn select(&self, area: Rect, limit: usize) -> impl Iterator<Item = std::ops::Range<u32>> + '_ {
        let mut runs: Vec<std::ops::Range<u32>> = Vec::new();
        for (r, b) in self.items.iter().take(limit) {
            if !b.meets(&area) {
                continue;
            }
            match runs.last_mut() {
                Some(last) if last.end == r.start => last.end = r.end,
                _ => runs.push(r.clone()),
            }
        }
        runs.into_iter()
    }
}

/// Tessellates primitives one by one, remembering where each one's vertices are.
fn tessellate_indexed(
    renderer: &mut Renderer,
    items: &[wmr_draw::draw::Primitive],
) -> Result<(Vec<Vertex>, RangeIndex), RenderError> {
    let mut verts = Vec::new();
    let mut index = RangeIndex {
        items: Vec::with_capacity(items.len()),
    };
    for item in items {
        let start = verts.len();
        renderer.tessellate(std::slice::from_ref(item), &mut verts)?;
        if let Some(b) = Rect::bounding(verts[start..].iter().map(|v| v.pos)) {
            index.items.push((start as u32..verts.len() as u32, b));
        }
    }
    Ok((verts, index))
}

/// The path's segments as ranges of the compute pass's output, with their boxes.
fn path_index(plan: &FramePlan) -> RangeIndex {
    let pad = 0.5 * plan.path_width_px / (std::f32::consts::PI / 6.0).cos() + 1.0;
    let per = super::compute::PATH_VERTS_PER_SEGMENT;
    let items = plan
        .path
        .windows(2)
        .enumerate()
        .map(|(i, w)| {
            let (a, b) = (plan.map.apply(w[0]), plan.map.apply(w[1]));
            let i = i as u32;
            let bounds = Rect::new(
                a[0].min(b[0]),
                a[1].min(b[1]),
                a[0].max(b[0]),
                a[1].max(b[1]),
            );
            (i * per..(i + 1) * per, bounds.grown(pad))
        })
        .collect();
    RangeIndex { items }
}

/// Pixel rectangle [x0, y0, x1, y1] holding the robot at `frame`, with room for its outline
/// and anti-aliasing.
fn robot_rect(plan: &FramePlan, frame: usize) -> Rect {
    let [x, y, _] = plan.frame_poses[frame];
    let c = plan.map.apply([x, y]);
    let outline = 0.5 * plan.robot.outline_px();
    let r = (plan.robot.reach() * f64::from(plan.map.m0[0])) as f32 + 3.25 + outline;
    Rect::around(c, r)
}

/// What differs between frame `frame - 1` and `frame`, as (slot, rectangle): the robot's old
/// and new places with the path drawn in between and both frames' marks (the lookahead circle
/// about the robot, the desired pose), and the title band above the axes.
fn changed_rects(plan: &FramePlan, traj: &Trajectory, frame: usize) -> Vec<(u8, Rect)> {
    let mut r = robot_rect(plan, frame - 1).union(robot_rect(plan, frame));
    let from = plan.path_count[frame - 1].saturating_sub(1) as usize;
    let to = plan.path_count[frame] as usize;
    // A segment's join hexagon reaches hw / cos 30 deg beyond its points.
    let pad = 0.5 * plan.path_width_px / (std::f32::consts::PI / 6.0).cos() + 3.0;
    for p in &plan.path[from..to] {
        let q = plan.map.apply(*p);
        r = r.union(Rect::around(q, pad));
    }
    for f in [frame - 1, frame] {
        if let Some(m) = plan.marker_rect(f) {
            r = r.union(m);
        }
    }
    if let Some(c) = plan.companion_rect(frame) {
        r = r.union(c);
    }
    let mut out = vec![(0u8, r)];
    // The title's old and new text, when it changed.
    let (before, now) = (
        plan.title_primitive(traj, frame - 1),
        plan.title_primitive(traj, frame),
    );
    if before != now
        && let (Some(a), Some(b)) = (
            before.as_ref().and_then(text_box),
            now.as_ref().and_then(text_box),
        )
    {
        let title = a.union(b);
        // Overlapping rectangles would rasterize the same pixels twice at different offsets
        // (which may round an edge differently): one rectangle covers both.
        if title.meets(&r) {
            out[0].1 = r.union(title);
        } else {
            out.push((1u8, title));
        }
    }
    out
}

/// Pixel box of a text primitive, with room for anti-aliasing.
fn text_box(p: &wmr_draw::draw::Primitive) -> Option<Rect> {
    let wmr_draw::draw::Primitive::Text {
        pos,
        size_px,
        text,
        tex,
        anchor,
        rotate_90: false,
        ..
    } = p
    else {
        return None;
    };
    let ext = wmr_draw::draw::text::extent(text, *size_px, *tex);
    let off = wmr_draw::draw::text::anchor_offset(&ext, *anchor);
    let (x0, y0) = (pos[0] + off[0], pos[1] + off[1] - ext.ascent);
    Some(Rect::new(x0, y0, x0 + ext.width, pos[1] + off[1] - ext.descent).grown(3.0))
}

/// Whole pixels covering `r` inside the image, grown to a multiple of [`SNAP`] px so a few
/// target sizes serve a whole run: (origin, size).
fn snap(r: Rect, w: u32, h: u32) -> ((u32, u32), (u32, u32)) {
    let x0 = r.x0.floor().clamp(0.0, w as f32) as u32;
    let y0 = r.y0.floor().clamp(0.0, h as f32) as u32;
    let x1 = (r.x1.ceil().clamp(0.0, w as f32) as u32).max(x0 + 1);
    let y1 = (r.y1.ceil().clamp(0.0, h as f32) as u32).max(y0 + 1);
    let tw = (x1 - x0).div_ceil(SNAP).saturating_mul(SNAP).min(w);
    let th = (y1 - y0).div_ceil(SNAP).saturating_mul(SNAP).min(h);
    ((x0.min(w - tw), y0.min(h - th)), (tw, th))
}

#[cfg(test)]
mod tests {
    use super::snap;
    use wmr_draw::draw::Rect;

    #[test]
    fn snapped_rectangles_cover_and_stay_inside() {
        for (r, w, h) in [
            ([10.3, 20.7, 50.1, 90.0], 800, 600),
            ([780.0, 590.0, 830.0, 640.0], 800, 600),
            ([-5.0, -5.0, 3.0, 3.0], 801, 601),
            ([0.0, 0.0, 801.0, 601.0], 801, 601),
        ] {
            let ((x0, y0), (tw, th)) = snap(Rect::new(r[0], r[1], r[2], r[3]), w, h);
            assert!(x0 + tw <= w && y0 + th <= h, "{r:?}");
            assert!(
                x0 as f32 <= r[0].max(0.0) && y0 as f32 <= r[1].max(0.0),
                "{r:?}"
            );
            assert!(
                (x0 + tw) as f32 >= r[2].min(w as f32) && (y0 + th) as f32 >= r[3].min(h as f32),
                "{r:?}"
            );
        }
    }
}
