//! The scene pipeline: triangles and glyph quads in pixel space, drawn in order with 4x MSAA
//! into an `Rgba8Unorm` texture, resolved, copied into a buffer with 256-byte row alignment and
//! read back without the padding.
//!
//! The target is `Rgba8Unorm`, not an sRGB format: colours written by the shader are stored as
//! given, so MATLAB's pure green [0 1 0] reads back as (0, 255, 0) and 0.5 grey as 128, and
//! blending happens on the stored values as in MATLAB and matplotlib.
//!
//! It draws primitives and knows nothing of what they show (robots, plots, runs) or of files.

use std::ops::Range;
use std::sync::{Arc, Mutex, mpsc};

use wgpu::util::DeviceExt;

use super::{GpuContext, RenderError, shader};
use wmr_draw::draw::scene::{tessellate_polygon, tessellate_polyline};
use wmr_draw::draw::text::{GlyphAtlas, layout_primitive};
use wmr_draw::draw::{Primitive, Scene, Vertex};

pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
pub const SAMPLE_COUNT: u32 = 4;

mod setup;
use setup::{atlas_texture, bind_layout, globals, scene_pipeline};

/// Bytes per row of a readback buffer: width * 4 rounded up to 256.
pub fn padded_bytes_per_row(width: u32) -> u32 {
    (width * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

/// Copies the rows out of a padded buffer.
pub fn strip_padding(data: &[u8], width: u32, height: u32, padded_bpr: u32) -> Vec<u8> {
    let row = (width * 4) as usize;
    let mut out = Vec::with_capacity(row * height as usize);
    for y in 0..height as usize {
        let start = y * padded_bpr as usize;
        out.extend_from_slice(&data[start..start + row]);
    }
    out
}

/// What one pass draws into some rows of a stacked target: the rectangle of the image at
/// `origin`, `width` x `height`, in the rows from `row`.
pub struct Region<'a> {
    pub origin: (u32, u32),
    pub row: u32,
    pub width: u32,
    pub height: u32,
    pub draws: Vec<Draw<'a>>,
}

/// A range of vertices in a buffer, drawn in order.
#[derive(Clone)]
pub struct Draw<'a> {
    pub buffer: &'a wgpu::Buffer,
    pub vertices: Range<u32>,
}

type BufferPool = Arc<Mutex<Vec<wgpu::Buffer>>>;

/// A frame (or a rectangle of one) on its way back from the GPU.
pub struct PendingFrame {
    buffer: wgpu::Buffer,
    pool: BufferPool,
    /// Where the pixels go in the full image.
    pub origin: (u32, u32),
    pub width: u32,
    pub height: u32,
    /// Rectangles of a stacked target: (origin in the image, first row, width, height).
    regions: Vec<((u32, u32), u32, u32, u32)>,
    padded_bpr: u32,
    submission: Option<wgpu::SubmissionIndex>,
    mapped: mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
}

impl PendingFrame {
    /// Starts mapping the readback buffer once the commands that fill it are submitted.
    pub fn start(&mut self, submission: wgpu::SubmissionIndex) {
        let (tx, rx) = mpsc::channel();
        self.buffer.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.mapped = rx;
        self.submission = Some(submission);
    }

    /// Waits for the GPU, then returns the pixels (RGBA, rows top to bottom, no padding).
    pub fn wait(self, device: &wgpu::Device) -> Result<image::RgbaImage, RenderError> {
        let (w, h) = (self.width, self.height);
        let mut pixels = Vec::new();
        self.wait_with(device, |view, padded_bpr| {
            pixels = strip_padding(view, w, h, padded_bpr);
        })?;
        image::RgbaImage::from_raw(w, h, pixels)
            .ok_or_else(|| RenderError::Readback("read-back size mismatch".into()))
    }

    /// Waits for the GPU, then copies the pixels into `canvas` at [`PendingFrame::origin`]
    /// (which must hold them), with no image of their own in between.
    pub fn wait_into(
        self,
        device: &wgpu::Device,
        canvas: &mut image::RgbaImage,
    ) -> Result<(), RenderError> {
        let stride = canvas.width() as usize * 4;
        let fits = |&((ox, oy), _, w, h): &((u32, u32), u32, u32, u32)| {
            ox + w <= canvas.width() && oy + h <= canvas.height()
        };
        if !self.regions.iter().all(fits) {
            return Err(RenderError::Readback("rectangle outside the frame".into()));
        }
        let regions = self.regions.clone();
        let dst: &mut [u8] = canvas;
        self.wait_with(device, |view, padded_bpr| {
            for ((ox, oy), row0, w, h) in regions {
                let (ox, oy, w) = (ox as usize, oy as usize, w as usize * 4);
                for y in 0..h as usize {
                    let src = (row0 as usize + y) * padded_bpr as usize;
                    let at = (oy + y) * stride + ox * 4;
                    dst[at..at + w].copy_from_slice(&view[src..src + w]);
                }
            }
        })
    }

    /// Waits for the GPU, hands the mapped rows (and their padded length) to `read`, then
    /// returns the buffer to its pool.
    fn wait_with(
        self,
        device: &wgpu::Device,
        read: impl FnOnce(&[u8], u32),
    ) -> Result<(), RenderError> {
        device
            .poll(wgpu::PollType::Wait {
                submission_index: self.submission.clone(),
                timeout: None,
            })
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        self.mapped
            .recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        {
            let view = self
                .buffer
                .get_mapped_range(..)
                .map_err(|e| RenderError::Readback(format!("{e:?}")))?;
            read(&view, self.padded_bpr);
        }
        self.buffer.unmap();
        self.pool
            .lock()
            .map_err(|_| RenderError::Readback("buffer pool poisoned".into()))?
            .push(self.buffer);
        Ok(())
    }
}

/// An off-screen target: a 4x MSAA colour texture resolved into a copyable one, the uniform
/// that places it in the full image, and a pool of readback buffers.
pub struct Target {
    pub width: u32,
    pub height: u32,
    /// One uniform and bind group per rectangle the target holds (see [`Region`]).
    globals: Vec<(wgpu::Buffer, wgpu::BindGroup)>,
    msaa_view: wgpu::TextureView,
    resolve: wgpu::Texture,
    resolve_view: wgpu::TextureView,
    padded_bpr: u32,
    pool: BufferPool,
}

/// The scene pipeline and its glyph atlas; draws into [`Target`]s.
pub struct Renderer {
    pipeline: wgpu::RenderPipeline,
    bind_layout: wgpu::BindGroupLayout,
    atlas_tex: wgpu::Texture,
    atlas_view: wgpu::TextureView,
    sampler: wgpu::Sampler,
    pub atlas: GlyphAtlas,
    /// Size of the full image.
    pub width: u32,
    pub height: u32,
    limit: u32,
    full: Option<Target>,
}

impl Renderer {
    /// A renderer for `width` x `height` images whose largest text is `max_font_px` (it sizes
    /// the glyph atlas).
    pub fn new(
        ctx: &GpuContext,
        width: u32,
        height: u32,
        max_font_px: f32,
    ) -> Result<Self, RenderError> {
        let limit = ctx.max_side();
        if width == 0 || height == 0 || width > limit || height > limit {
            return Err(RenderError::TooLarge {
                width,
                height,
                limit,
            });
        }
        let device = &ctx.device;
        let (pipeline, bind_layout) = ctx.scene_pipeline(|| {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("scene.wgsl"),
                source: wgpu::ShaderSource::Wgsl(shader("scene.wgsl").into()),
            });
            let layout = bind_layout(device);
            (scene_pipeline(device, &module, &layout), layout)
        });
        // Room for a few hundred glyphs at the largest size in use.
        let atlas_side = ((16.0 * max_font_px.max(8.0)).ceil() as u32)
            .next_power_of_two()
            .clamp(512, limit.min(8192));
        let atlas_tex = atlas_texture(device, atlas_side);
        let atlas_view = atlas_tex.create_view(&Default::default());
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("atlas"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Ok(Self {
            pipeline,
            bind_layout,
            atlas_tex,
            atlas_view,
            sampler,
            atlas: GlyphAtlas::new(atlas_side, atlas_side),
            width,
            height,
            limit,
            full: None,
        })
    }

    /// A target of `width` x `height` pixels (a whole image or a rectangle of one).
    pub fn target(&self, ctx: &GpuContext, width: u32, height: u32) -> Target {
        self.stacked_target(ctx, width, height, 1)
    }

    /// A target for `regions` rectangles drawn in one pass (see [`Renderer::encode_regions`]).
    pub fn stacked_target(
        &self,
        ctx: &GpuContext,
        width: u32,
        height: u32,
        regions: usize,
    ) -> Target {
        let device = &ctx.device;
        let (width, height) = (width.clamp(1, self.limit), height.clamp(1, self.limit));
        let globals = (0..regions.max(1))
            .map(|_| globals(device, &self.bind_layout, &self.atlas_view, &self.sampler))
            .collect();
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label, samples, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format: COLOR_FORMAT,
                usage,
                view_formats: &[],
            })
        };
        let msaa = texture("msaa", SAMPLE_COUNT, wgpu::TextureUsages::RENDER_ATTACHMENT);
        let resolve = texture(
            "resolved",
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        Target {
            width,
            height,
            globals,
            msaa_view: msaa.create_view(&Default::default()),
            resolve_view: resolve.create_view(&Default::default()),
            resolve,
            padded_bpr: padded_bytes_per_row(width),
            pool: Arc::new(Mutex::new(Vec::new())),
        }
    }

    /// Appends the triangles of `items` to `out`, rasterizing glyphs into the atlas as needed.
    /// Each vertex carries its primitive's clip rectangle (exact per-pixel clipping).
    pub fn tessellate(
        &mut self,
        items: &[Primitive],
        out: &mut Vec<Vertex>,
    ) -> Result<(), RenderError> {
        for item in items {
            let start = out.len();
            match item {
                Primitive::FillPolygon { points, color, .. } => {
                    tessellate_polygon(points, *color, out)
                }
                Primitive::Polyline {
                    points,
                    width_px,
                    color,
                    dash,
                    closed,
                    ..
                } => tessellate_polyline(points, *width_px, *color, dash.as_deref(), *closed, out),
                Primitive::Text { .. } => layout_primitive(&mut self.atlas, item, out),
            }
            if let Some(c) = item.clip() {
                for v in &mut out[start..] {
                    v.clip = c.as_array();
                }
            }
        }
        if self.atlas.overflowed {
            return Err(RenderError::Validation(format!(
                "the {} px glyph atlas is full ({} glyphs)",
                self.atlas.width,
                self.atlas.glyph_count()
            )));
        }
        Ok(())
    }

    /// Uploads the glyph atlas if glyphs were added since the last upload.
    pub fn upload_atlas(&mut self, queue: &wgpu::Queue) {
        if !self.atlas.dirty {
            return;
        }
        let side = self.atlas.width;
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &self.atlas_tex,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            &self.atlas.pixels,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(side),
                rows_per_image: Some(side),
            },
            wgpu::Extent3d {
                width: side,
                height: side,
                depth_or_array_layers: 1,
            },
        );
        self.atlas.dirty = false;
    }

    /// A vertex buffer holding `verts` (at least one vertex's worth, so it is never empty).
    pub fn vertex_buffer(
        device: &wgpu::Device,
        label: &str,
        verts: &[Vertex],
        extra: wgpu::BufferUsages,
    ) -> wgpu::Buffer {
        let zero = [Vertex::solid([0.0, 0.0], [0.0; 4])];
        let data: &[Vertex] = if verts.is_empty() { &zero } else { verts };
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::cast_slice(data),
            usage: wgpu::BufferUsages::VERTEX | extra,
        })
    }

    /// Encodes one render pass into `target`, placed at `origin` in the full image, that clears
    /// to `background` and draws `draws` in order; then the copy of the resolved pixels into a
    /// readback buffer. Submits `enc` and starts mapping.
    pub fn submit(
        &self,
        ctx: &GpuContext,
        mut enc: wgpu::CommandEncoder,
        target: &Target,
        origin: (u32, u32),
        background: [f32; 4],
        draws: &[Draw<'_>],
    ) -> Result<PendingFrame, RenderError> {
        let mut pending = self.encode(ctx, &mut enc, target, origin, background, draws)?;
        let submission = ctx.queue.submit([enc.finish()]);
        pending.start(submission);
        Ok(pending)
    }

    /// Encodes what [`Renderer::submit`] does without submitting, so several targets can go in
    /// one submission; call [`PendingFrame::start`] after submitting.
    pub fn encode(
        &self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        target: &Target,
        origin: (u32, u32),
        background: [f32; 4],
        draws: &[Draw<'_>],
    ) -> Result<PendingFrame, RenderError> {
        let region = Region {
            origin,
            row: 0,
            width: target.width,
            height: target.height,
            draws: draws.to_vec(),
        };
        self.encode_regions(ctx, enc, target, background, &[region])
    }

    /// Encodes one pass that draws each region into its own rows of `target` (a
    /// [`Renderer::stacked_target`] with room for them, one above the other), and one read-back
    /// of the whole target.
    pub fn encode_regions(
        &self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        target: &Target,
        background: [f32; 4],
        regions: &[Region<'_>],
    ) -> Result<PendingFrame, RenderError> {
        let device = &ctx.device;
        let t = target;
        if regions.len() > t.globals.len()
            || regions
                .iter()
                .any(|r| r.width > t.width || r.row + r.height > t.height)
        {
            return Err(RenderError::Readback(
                "regions do not fit the target".into(),
            ));
        }
        for (r, (globals, _)) in regions.iter().zip(&t.globals) {
            let (ox, oy) = (r.origin.0 as f32, r.origin.1 as f32 - r.row as f32);
            let uniform = [t.width as f32, t.height as f32, ox, oy];
            ctx.queue
                .write_buffer(globals, 0, bytemuck::cast_slice(&uniform));
        }
        let readback = t
            .pool
            .lock()
            .map_err(|_| RenderError::Readback("buffer pool poisoned".into()))?
            .pop()
            .unwrap_or_else(|| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("readback"),
                    size: u64::from(t.padded_bpr) * u64::from(t.height),
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            });
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &t.msaa_view,
                    depth_slice: None,
                    resolve_target: Some(&t.resolve_view),
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: background[0] as f64,
                            g: background[1] as f64,
                            b: background[2] as f64,
                            a: background[3] as f64,
                        }),
                        // Only the resolved image is needed afterwards.
                        store: wgpu::StoreOp::Discard,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.draw_regions(&mut pass, t, regions);
        }
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &t.resolve,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(t.padded_bpr),
                    rows_per_image: Some(t.height),
                },
            },
            wgpu::Extent3d {
                width: t.width,
                height: t.height,
                depth_or_array_layers: 1,
            },
        );
        let (_tx, rx) = mpsc::channel();
        Ok(PendingFrame {
            buffer: readback,
            pool: t.pool.clone(),
            origin: regions[0].origin,
            width: t.width,
            height: t.height,
            regions: regions
                .iter()
                .map(|r| (r.origin, r.row, r.width, r.height))
                .collect(),
            padded_bpr: t.padded_bpr,
            submission: None,
            mapped: rx,
        })
    }

    /// Draws each region's draws into its rows of `t` (scissored to them when there are
    /// several), in one pass.
    fn draw_regions(&self, pass: &mut wgpu::RenderPass<'_>, t: &Target, regions: &[Region<'_>]) {
        pass.set_pipeline(&self.pipeline);
        for (r, (_, bind_group)) in regions.iter().zip(&t.globals) {
            pass.set_bind_group(0, bind_group, &[]);
            if regions.len() > 1 {
                pass.set_scissor_rect(0, r.row, r.width, r.height);
            }
            for d in &r.draws {
                if d.vertices.is_empty() {
                    continue;
                }
                pass.set_vertex_buffer(0, d.buffer.slice(..));
                pass.draw(d.vertices.clone(), 0..1);
            }
        }
        if regions.len() > 1 {
            // wgpu's GL backend resolves MSAA at the pass's end with glBlitFramebuffer, which
            // the scissor test clips: without the whole target here only the last region's
            // rows were resolved (the others read back blank). Vulkan resolves the whole render
            // area whatever the scissor, so this changes nothing there.
            pass.set_scissor_rect(0, 0, t.width, t.height);
        }
    }

    /// Renders a whole scene at once (plots, tests).
    pub fn render(
        &mut self,
        ctx: &GpuContext,
        scene: &Scene,
    ) -> Result<image::RgbaImage, RenderError> {
        let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut verts = Vec::new();
        self.tessellate(&scene.items, &mut verts)?;
        super::check_buffer(
            ctx,
            "figure",
            (verts.len() * std::mem::size_of::<Vertex>()) as u64,
        )?;
        self.upload_atlas(&ctx.queue);
        let vbuf = Self::vertex_buffer(&ctx.device, "scene", &verts, wgpu::BufferUsages::empty());
        if self.full.is_none() {
            self.full = Some(self.target(ctx, self.width, self.height));
        }
        let target = self.full.as_ref().expect("created above");
        let enc = ctx.device.create_command_encoder(&Default::default());
        let pending = self.submit(
            ctx,
            enc,
            target,
            (0, 0),
            scene.background,
            &[Draw {
                buffer: &vbuf,
                vertices: 0..verts.len() as u32,
            }],
        )?;
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Validation(e.to_string()));
        }
        pending.wait(&ctx.device)
    }
}
