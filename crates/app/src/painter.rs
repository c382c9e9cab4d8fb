//! Which renderer draws a command's pictures: a GPU adapter through `render`, or the embedded
//! CPU renderer `raster`. `--renderer auto` takes a hardware GPU when there is one and the CPU
//! renderer otherwise: on this project's 2-core machines the CPU renderer draws the lecture
//! scene faster than Mesa's software Vulkan driver, and gives the same bytes everywhere.

use crate::Error;
use wmr_draw::draw::Scene;
use wmr_draw::raster;
use wmr_draw::view::FramePlan;
use wmr_gpu::render::frames::{FrameError, Redraw, render_frames_reusing};
use wmr_gpu::render::{GpuContext, RenderError, Renderer};
use wmr_model::kinematics::Trajectory;
use wmr_model::scenario::RendererChoice;
use wmr_output::output::frames::FrameSink;

/// The renderer a command draws with, opened once and shared by its frames and plots.
pub enum Painter {
    Gpu(Box<GpuContext>),
    /// The embedded CPU renderer on this many threads.
    Cpu {
        threads: usize,
    },
}

/// The one line a command prints when `auto` drew with the CPU renderer, `why` the reason.
pub fn fallback_note(why: &str) -> String {
    format!("note: no hardware GPU ({why}): drawing with the embedded CPU renderer")
}

/// What `auto` fell back from, for the one line it prints.
pub struct Opened {
    pub painter: Painter,
    /// Why `auto` chose the CPU renderer, when it did.
    pub fallback: Option<String>,
}

impl Painter {
    /// Opens the renderer `choice` names.
    pub fn open(choice: RendererChoice) -> Result<Opened, Error> {
        match choice {
            RendererChoice::Gpu => Ok(Opened {
                painter: Painter::Gpu(Box::new(GpuContext::new()?)),
                fallback: None,
            }),
            RendererChoice::Cpu => Ok(Opened {
                painter: Painter::cpu(),
                fallback: None,
            }),
            RendererChoice::Auto => match GpuContext::new_hardware() {
                Ok(ctx) => Ok(Opened {
                    painter: Painter::Gpu(Box::new(ctx)),
                    fallback: None,
                }),
                Err(RenderError::NoAdapter(why)) => Ok(Opened {
                    painter: Painter::cpu(),
                    fallback: Some(why),
                }),
                Err(e) => Err(e.into()),
            },
        }
    }

    /// The CPU renderer on every core.
    pub fn cpu() -> Painter {
        Painter::Cpu {
            threads: wmr_output::compare::parallel::workers(),
        }
    }

    /// "gpu" or "cpu".
    pub fn kind(&self) -> &'static str {
        match self {
            Painter::Gpu(_) => "gpu",
            Painter::Cpu { .. } => "cpu",
        }
    }

    /// The adapter, or the CPU renderer and its threads, in words.
    pub fn description(&self) -> String {
        match self {
            Painter::Gpu(ctx) => ctx.adapter_description(),
            // No thread count: the images are the same bytes for any, and so is summary.json.
            Painter::Cpu { .. } => format!("wmr CPU renderer (tiny-skia {TINY_SKIA_VERSION})"),
        }
    }

    /// Largest image side this renderer draws.
    pub fn max_side(&self) -> u32 {
        match self {
            Painter::Gpu(ctx) => ctx.max_side(),
            Painter::Cpu { .. } => raster::MAX_SIDE,
        }
    }

    /// A drawer of whole scenes of one size (plots, figures).
    pub fn scenes(&self, width: u32, height: u32, title_px: f32) -> Result<SceneDrawer<'_>, Error> {
        Ok(match self {
            Painter::Gpu(ctx) => {
                SceneDrawer::Gpu(ctx, Box::new(Renderer::new(ctx, width, height, title_px)?))
            }
            Painter::Cpu { .. } => SceneDrawer::Cpu,
        })
    }

    /// Draws the frames of `plan` into `sink`; `Ok(false)` when the sink refused a frame (its
    /// writers' error then comes from [`FrameSink::finish`]). The GPU hands frames over in
    /// order to the sink's PNG workers; the CPU renderer's workers encode the frames they
    /// draw, and copy them in order only for a GIF or a video.
    pub fn frames(
        &self,
        plan: &FramePlan,
        traj: &Trajectory,
        sink: &FrameSink,
        wanted: Option<&[bool]>,
    ) -> Result<bool, Error> {
        let keep = |i: usize| wanted.is_none_or(|w| w.get(i).copied().unwrap_or(false));
        match self {
            Painter::Gpu(ctx) => {
                let result = render_frames_reusing(
                    ctx,
                    plan,
                    traj,
                    Redraw::Changed,
                    || sink.spare(),
                    // The GPU redraws what changed since the previous frame, so it draws every
                    // frame; only the wanted ones are written.
                    |i, img| {
                        if !keep(i) || sink.push(i, img) {
                            Ok(())
                        } else {
                            Err(())
                        }
                    },
                );
                match result {
                    Ok(()) => Ok(true),
                    Err(FrameError::Render(e)) => Err(e.into()),
                    Err(FrameError::Sink(())) => Ok(false),
                }
            }
            Painter::Cpu { threads } => {
                let (w, h) = (plan.width, plan.height);
                let each = |i: usize, rgba: &[u8]| {
                    if sink.write_here(i, w, h, rgba) {
                        Ok(())
                    } else {
                        Err(())
                    }
                };
                let mut spare = || sink.spare();
                let mut in_order_writers = |_: usize, img| {
                    if sink.push_in_order(img) {
                        Ok(())
                    } else {
                        Err(())
                    }
                };
                let in_order: Option<(&mut dyn FnMut() -> _, &mut dyn FnMut(_, _) -> _)> =
                    match sink.wants_images_in_order() {
                        true => Some((&mut spare, &mut in_order_writers)),
                        false => None,
                    };
                let result = raster::frames::render_some_frames_in_place(
                    plan, traj, *threads, &each, in_order, wanted,
                );
                match result {
                    Ok(()) => Ok(true),
                    Err(raster::frames::FrameError::Raster(e)) => Err(e.into()),
                    Err(raster::frames::FrameError::Panicked) => {
                        Err(Error::Internal("a CPU render worker panicked".into()))
                    }
                    Err(raster::frames::FrameError::Sink(())) => Ok(false),
                }
            }
        }
    }
}

/// The tiny-skia release the CPU renderer is built with (recorded with the images it draws).
const TINY_SKIA_VERSION: &str = "0.12";

/// Draws whole scenes of one size with the chosen renderer.
pub enum SceneDrawer<'a> {
    Gpu(&'a GpuContext, Box<Renderer>),
    Cpu,
}

impl SceneDrawer<'_> {
    pub fn draw(&mut self, scene: &Scene) -> Result<image::RgbaImage, Error> {
        Ok(match self {
            SceneDrawer::Gpu(ctx, r) => r.render(ctx, scene)?,
            SceneDrawer::Cpu => raster::render_scene(scene)?,
        })
    }
}
