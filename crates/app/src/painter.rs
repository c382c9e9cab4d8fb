//! Which renderer draws a command's pictures, chosen once: a GPU adapter through `render`
//! (with the `gpu` feature), or the embedded CPU renderer `raster`, behind the one
//! [`Renderer`] trait. `--renderer auto` takes a hardware GPU when there is one and the CPU
//! renderer otherwise: on this project's 2-core machines the CPU renderer draws the lecture
//! scene faster than Mesa's software Vulkan driver, and gives the same bytes everywhere. A
//! build without the `gpu` feature has the CPU renderer only: `auto` is it, and `gpu` is
//! refused (exit 2).

use crate::Error;
#[cfg(feature = "gpu")]
use crate::error::RenderError;
use wmr_draw::raster::CpuRenderer;
use wmr_draw::renderer::{FrameError, Only, Renderer, SceneDrawer};
use wmr_draw::view::FramePlan;
#[cfg(feature = "gpu")]
use wmr_gpu::render::GpuContext;
use wmr_model::kinematics::Trajectory;
use wmr_model::scenario::RendererChoice;
use wmr_output::output::frames::FrameSink;

/// The renderer a command draws with, opened once and shared by its frames and plots.
pub struct Painter {
    renderer: Box<dyn Renderer>,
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
                painter: open_gpu()?,
                fallback: None,
            }),
            RendererChoice::Cpu => Ok(Opened {
                painter: Painter::cpu(),
                fallback: None,
            }),
            RendererChoice::Auto => open_auto(),
        }
    }

    /// The CPU renderer on every core.
    pub fn cpu() -> Painter {
        Painter {
            renderer: Box::new(CpuRenderer {
                threads: wmr_output::compare::parallel::workers(),
            }),
        }
    }

    /// The renderer itself.
    pub fn renderer(&self) -> &dyn Renderer {
        &*self.renderer
    }

    /// The GPU this painter draws on, when it is the GPU renderer (for the compute passes).
    #[cfg(feature = "gpu")]
    pub fn gpu(&self) -> Option<&GpuContext> {
        let any: &dyn std::any::Any = &*self.renderer;
        any.downcast_ref::<GpuContext>()
    }

    /// "gpu" or "cpu".
    pub fn kind(&self) -> &'static str {
        self.renderer.kind()
    }

    /// The adapter, or the CPU renderer, in words.
    pub fn description(&self) -> String {
        self.renderer.description()
    }

    /// Largest image side this renderer draws.
    pub fn max_side(&self) -> u32 {
        self.renderer.max_side()
    }

    /// A drawer of whole scenes of one size (plots, figures).
    pub fn scenes(
        &self,
        width: u32,
        height: u32,
        title_px: f32,
    ) -> Result<Box<dyn SceneDrawer + '_>, Error> {
        Ok(self.renderer.scenes(width, height, title_px)?)
    }

    /// Draws the frames of `plan` into `sink`, only those `wanted` marks when given;
    /// `Ok(false)` when the sink refused a frame (its writers' error then comes from
    /// [`FrameSink::finish`]).
    pub fn frames(
        &self,
        plan: &FramePlan,
        traj: &Trajectory,
        sink: &FrameSink,
        wanted: Option<&[bool]>,
    ) -> Result<bool, Error> {
        let result = match wanted {
            Some(wanted) => self.renderer.frames(plan, traj, &Only { sink, wanted }),
            None => self.renderer.frames(plan, traj, sink),
        };
        match result {
            Ok(()) => Ok(true),
            Err(FrameError::Refused) => Ok(false),
            Err(e) => Err(e.into()),
        }
    }
}

/// `--renderer gpu`: any adapter, software ones too.
#[cfg(feature = "gpu")]
fn open_gpu() -> Result<Painter, Error> {
    Ok(Painter {
        renderer: Box::new(GpuContext::new()?),
    })
}

/// `--renderer gpu` in a build without the GPU renderer: refused, naming the feature.
#[cfg(not(feature = "gpu"))]
fn open_gpu() -> Result<Painter, Error> {
    Err(crate::error::RenderError::NotBuilt.into())
}

/// `--renderer auto`: a hardware GPU, or the CPU renderer and why.
#[cfg(feature = "gpu")]
fn open_auto() -> Result<Opened, Error> {
    match GpuContext::new_hardware() {
        Ok(ctx) => Ok(Opened {
            painter: Painter {
                renderer: Box::new(ctx),
            },
            fallback: None,
        }),
        Err(RenderError::NoAdapter(why)) => Ok(Opened {
            painter: Painter::cpu(),
            fallback: Some(why),
        }),
        Err(e) => Err(e.into()),
    }
}

/// `--renderer auto` in a build without the GPU renderer: the CPU renderer, with nothing to
/// note (there was no GPU to look for).
#[cfg(not(feature = "gpu"))]
fn open_auto() -> Result<Opened, Error> {
    Ok(Opened {
        painter: Painter::cpu(),
        fallback: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cpu_renderer_is_chosen_once_and_is_no_gpu() {
        let opened = Painter::open(RendererChoice::Cpu).expect("the CPU renderer opens");
        assert!(opened.fallback.is_none());
        let p = opened.painter;
        assert_eq!(p.kind(), "cpu");
        assert_eq!(p.renderer().kind(), "cpu");
        assert!(p.description().contains("tiny-skia"), "{}", p.description());
        assert_eq!(p.max_side(), wmr_draw::raster::MAX_SIDE);
        #[cfg(feature = "gpu")]
        assert!(
            p.gpu().is_none(),
            "the CPU renderer has no GPU for the compute passes"
        );
    }

    /// The GPU painter is the GPU's context too, for the Monte Carlo compute pass. Without an
    /// adapter this is skipped with a note, except in CI (as the integration tests do).
    #[cfg(feature = "gpu")]
    #[test]
    fn the_gpu_renderer_lends_its_context_to_the_compute_passes() {
        let opened = match Painter::open(RendererChoice::Gpu) {
            Ok(opened) => opened,
            Err(e) if std::env::var_os("CI").is_some() => panic!("CI has no GPU adapter: {e}"),
            Err(e) => return eprintln!("skipping: {e}"),
        };
        assert_eq!(opened.painter.kind(), "gpu");
        assert!(opened.painter.gpu().is_some());
    }

    /// `auto` opens something in every build: a hardware GPU, or the CPU renderer.
    #[test]
    fn auto_opens_a_renderer() {
        let opened = Painter::open(RendererChoice::Auto).expect("auto always opens one");
        match opened.painter.kind() {
            "cpu" => {}
            "gpu" => assert!(opened.fallback.is_none()),
            other => panic!("unknown renderer {other}"),
        }
    }

    /// Without the `gpu` feature, `gpu` is refused as bad input naming the feature, and `auto`
    /// is the CPU renderer with nothing to note.
    #[cfg(not(feature = "gpu"))]
    #[test]
    fn without_the_gpu_feature_gpu_is_refused_naming_it() {
        let Err(e) = Painter::open(RendererChoice::Gpu) else {
            panic!("a build without the GPU renderer opened one");
        };
        assert_eq!(e.exit_code(), 2);
        let msg = e.to_string();
        assert!(msg.contains("without the `gpu` feature"), "{msg}");
        let auto = Painter::open(RendererChoice::Auto).expect("auto opens the CPU renderer");
        assert_eq!(auto.painter.kind(), "cpu");
        assert!(
            auto.fallback.is_none(),
            "no note: there was no GPU to look for"
        );
    }
}
