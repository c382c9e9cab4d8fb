//! The one interface to wmr's renderers: [`Renderer`] draws the frames of a
//! [`FramePlan`] into a [`FrameSink`] and whole [`Scene`]s into images, and fails with the one
//! [`FrameError`]. The embedded CPU renderer ([`crate::raster::CpuRenderer`]) and the GPU
//! renderer (`wmr_gpu::render::GpuContext`) implement it; a command chooses one once and
//! hands it around as `&dyn Renderer`. Where frames go (PNG files, a GIF, a test's vector) is
//! the sink's business: this module knows nothing of files, wgpu or commands.

use crate::draw::Scene;
use crate::raster::RasterError;
use crate::view::FramePlan;
use wmr_model::kinematics::Trajectory;

/// A renderer: the frames of a plan into a sink, a scene into an image.
pub trait Renderer: std::any::Any + Send + Sync {
    /// "gpu" or "cpu": what manifests and `summary.json` record.
    fn kind(&self) -> &'static str;

    /// The adapter, or the CPU renderer, in words (recorded with the images it draws).
    fn description(&self) -> String;

    /// Largest image side this renderer draws.
    fn max_side(&self) -> u32;

    /// Draws the frames of `plan` into `sink`, those [`FrameSink::wants`] at least; `Err`
    /// with [`FrameError::Refused`] when the sink refused one (its own error says why).
    fn frames(
        &self,
        plan: &FramePlan,
        traj: &Trajectory,
        sink: &dyn FrameSink,
    ) -> Result<(), FrameError>;

    /// A drawer of whole scenes of `width` x `height` (plots, figures), the text's largest
    /// size `title_px`.
    fn scenes(
        &self,
        width: u32,
        height: u32,
        title_px: f32,
    ) -> Result<Box<dyn SceneDrawer + '_>, FrameError>;

    /// Whether many scenes are drawn faster each on a drawer of its own, on several threads at
    /// once (the CPU renderer), than one after another on one drawer (the GPU's pipelines).
    fn parallel_scenes(&self) -> bool;

    /// One scene into an image.
    fn scene(&self, scene: &Scene, title_px: f32) -> Result<image::RgbaImage, FrameError> {
        self.scenes(scene.width, scene.height, title_px)?
            .draw(scene)
    }
}

/// Draws whole scenes of one size with the renderer that made it.
pub trait SceneDrawer {
    fn draw(&mut self, scene: &Scene) -> Result<image::RgbaImage, FrameError>;
}

/// Where a renderer hands the frames it draws. Every sink takes whole frames in index order
/// ([`FrameSink::push`]); one that can also take frames on the threads that draw them, in any
/// order and without a copy, says so with [`FrameSink::here`].
pub trait FrameSink: Sync {
    /// Whether frame `i` is to be handed over (all are, unless the sink says otherwise). A
    /// renderer that draws each frame from the previous one still draws the others.
    fn wants(&self, _i: usize) -> bool {
        true
    }

    /// An image the sink is done with, to be filled again instead of a new one.
    fn spare(&self) -> Option<image::RgbaImage> {
        None
    }

    /// Takes frame `i`, whole; frames come in index order, on the thread that called
    /// [`Renderer::frames`]. `Err` stops the renderer.
    fn push(&self, i: usize, img: image::RgbaImage) -> Result<(), Refused>;

    /// The sink's way of taking frames on the drawing threads, when it has one.
    fn here(&self) -> Option<&dyn FrameSinkHere> {
        None
    }
}

/// A [`FrameSink`] that does its work for each frame on the thread that drew it, in any
/// order, and needs frames in order only for what must see them in order (a GIF, a video).
/// A renderer that uses it hands each frame to [`FrameSinkHere::write_here`] and, when
/// [`FrameSinkHere::wants_in_order`], also to [`FrameSinkHere::push_in_order`] instead of
/// [`FrameSink::push`].
pub trait FrameSinkHere: Sync {
    /// Takes frame `i` as straight RGBA bytes (`width * height * 4`) on the thread that drew
    /// it, in any order.
    fn write_here(&self, i: usize, width: u32, height: u32, rgba: &[u8]) -> Result<(), Refused>;

    /// Whether the frames must also come, as images in index order, to
    /// [`FrameSinkHere::push_in_order`] (then every frame comes, wanted or not).
    fn wants_in_order(&self) -> bool;

    /// Takes frame `i`, whole, in index order, for what needs the frames in order only.
    fn push_in_order(&self, i: usize, img: image::RgbaImage) -> Result<(), Refused>;
}

/// A sink refused a frame; the sink itself knows why.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Refused;

/// Why a renderer stopped drawing frames or a scene.
#[derive(Debug, thiserror::Error)]
pub enum FrameError {
    /// The sink refused a frame (a writer failed, or the run was interrupted): the sink's own
    /// error says why.
    #[error("the frame sink stopped taking frames")]
    Refused,
    /// The CPU rasterizer's.
    #[error(transparent)]
    Raster(#[from] RasterError),
    /// The GPU's (`wmr_gpu::render::RenderError`; this crate cannot name it).
    #[error(transparent)]
    Gpu(Box<dyn std::error::Error + Send + Sync>),
    /// A CPU render worker panicked: a bug in wmr.
    #[error("a CPU render worker panicked")]
    Panicked,
}

impl From<Refused> for FrameError {
    fn from(_: Refused) -> Self {
        Self::Refused
    }
}

/// `sink` taking only the frames `wanted` marks (by index; frames past its end are not
/// wanted), as a golden check needs.
pub struct Only<'a> {
    pub sink: &'a dyn FrameSink,
    pub wanted: &'a [bool],
}

impl FrameSink for Only<'_> {
    fn wants(&self, i: usize) -> bool {
        self.wanted.get(i).copied().unwrap_or(false) && self.sink.wants(i)
    }

    fn spare(&self) -> Option<image::RgbaImage> {
        self.sink.spare()
    }

    fn push(&self, i: usize, img: image::RgbaImage) -> Result<(), Refused> {
        self.sink.push(i, img)
    }

    fn here(&self) -> Option<&dyn FrameSinkHere> {
        self.sink.here()
    }
}

/// A sink that hands each frame, in index order, to a function: a run drawn to memory frame
/// by frame. The function's `Err` stops the renderer.
pub struct PushFn<F>(std::sync::Mutex<F>);

impl<F> PushFn<F>
where
    F: FnMut(usize, image::RgbaImage) -> Result<(), Refused> + Send,
{
    pub fn new(f: F) -> Self {
        Self(std::sync::Mutex::new(f))
    }
}

impl<F> FrameSink for PushFn<F>
where
    F: FnMut(usize, image::RgbaImage) -> Result<(), Refused> + Send,
{
    fn push(&self, i: usize, img: image::RgbaImage) -> Result<(), Refused> {
        (self.0.lock().unwrap_or_else(|e| e.into_inner()))(i, img)
    }
}

/// A sink that keeps every frame it is handed, in order (for tests and for a run drawn to
/// memory).
#[derive(Default)]
pub struct Collect {
    frames: std::sync::Mutex<Vec<image::RgbaImage>>,
}

impl Collect {
    /// The frames handed over, in index order.
    pub fn into_frames(self) -> Vec<image::RgbaImage> {
        self.frames.into_inner().unwrap_or_else(|e| e.into_inner())
    }
}

impl FrameSink for Collect {
    fn push(&self, _i: usize, img: image::RgbaImage) -> Result<(), Refused> {
        self.frames
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(img);
        Ok(())
    }
}
