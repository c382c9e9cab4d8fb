//! Off-screen rendering with wgpu: the only module that imports it.
//!
//! [`gpu::GpuContext`] picks an adapter (hardware first, Mesa's lavapipe otherwise).
//! [`pipeline::Renderer`] draws [`wmr_draw::draw::Primitive`]s with 4x MSAA into an off-screen
//! texture and reads the pixels back; [`compute`] adds the compute passes that place the robot
//! and build the path for every frame of a run, and [`frames`] renders a run's frames with
//! them. A `GpuContext` is the GPU renderer behind [`wmr_draw::renderer::Renderer`] (in
//! [`gpu`]). All GPU work borrows a `GpuContext`, so tests hand in their own. WGSL sources live in
//! `shaders/` and are embedded at build time. It draws what `view` and `plot` lay out and knows
//! nothing of control, dynamics or scenario files.

pub mod compute;
pub mod driver_output;
pub mod frames;
pub mod gpu;
pub mod monte_carlo;
pub mod pipeline;

pub use gpu::GpuContext;
pub use pipeline::Renderer;

/// Declarations every shader shares (the vertex layout, the compute uniforms), prepended to each.
pub const COMMON_WGSL: &str = include_str!("../../../../shaders/common.wgsl");

/// A shader file of `shaders/` with `common.wgsl` prepended, at build time.
macro_rules! with_common {
    ($file:literal) => {
        concat!(
            include_str!("../../../../shaders/common.wgsl"),
            include_str!(concat!("../../../../shaders/", $file))
        )
    };
}

/// The WGSL sources as compiled (each with `common.wgsl` first), by file name, for validation
/// and pipeline creation.
pub const SHADERS: &[(&str, &str)] = &[
    ("scene.wgsl", with_common!("scene.wgsl")),
    ("pose_body.wgsl", with_common!("pose_body.wgsl")),
    ("pose_path.wgsl", with_common!("pose_path.wgsl")),
    ("monte_carlo.wgsl", with_common!("monte_carlo.wgsl")),
];

/// Refuses a buffer of `bytes` that the adapter cannot hold (as vertex or storage buffer),
/// instead of letting wgpu fail validation.
pub(crate) fn check_buffer(
    ctx: &GpuContext,
    what: &'static str,
    bytes: u64,
) -> Result<(), RenderError> {
    let limits = ctx.device.limits();
    let limit = limits
        .max_buffer_size
        .min(limits.max_storage_buffer_binding_size);
    if bytes > limit {
        Err(RenderError::BufferTooLarge { what, bytes, limit })
    } else {
        Ok(())
    }
}

pub(crate) fn shader(name: &str) -> &'static str {
    SHADERS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, s)| *s)
        .expect("shader is listed in SHADERS")
}

/// Why rendering failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no GPU adapter found ({0}); on Debian/Ubuntu install Mesa's software Vulkan driver with `apt-get install mesa-vulkan-drivers`, or run with --no-render"
    )]
    NoAdapter(String),
    #[error("WGPU_ADAPTER_NAME={wanted:?} matches no adapter; available: {}", available.join("; "))]
    AdapterNameNotFound {
        wanted: String,
        available: Vec<String>,
    },
    #[error("could not open the GPU device: {0}")]
    RequestDevice(String),
    #[error("GPU validation error: {0}")]
    Validation(String),
    #[error("reading pixels back from the GPU failed: {0}")]
    Readback(String),
    #[error(
        "the {what} needs a {bytes}-byte GPU buffer, over this adapter's limit of {limit} bytes (a shorter run, or for frames a larger [render] stride)"
    )]
    BufferTooLarge {
        what: &'static str,
        bytes: u64,
        limit: u64,
    },
    #[error("image size {width} x {height} exceeds this adapter's limit of {limit} px")]
    TooLarge { width: u32, height: u32, limit: u32 },
}

impl From<RenderError> for wmr_draw::renderer::FrameError {
    fn from(e: RenderError) -> Self {
        Self::Gpu(Box::new(e))
    }
}
