//! Headless instance, adapter and device creation, and the [`GpuContext`] as wmr's GPU
//! renderer behind [`wmr_draw::renderer::Renderer`].

use super::RenderError;
use wmr_draw::renderer::{FrameError, SceneDrawer};

/// A device and queue with a description of the adapter they run on.
pub struct GpuContext {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// Pipelines made once on this device and shared by every renderer on it, so a process
    /// that draws many runs (`wmr check`) compiles each shader once.
    pipelines: PipelineCache,
}

#[derive(Default)]
struct PipelineCache {
    scene: std::sync::OnceLock<(wgpu::RenderPipeline, wgpu::BindGroupLayout)>,
    compute: std::sync::Mutex<Vec<(&'static str, wgpu::ComputePipeline)>>,
}

/// Order of preference: real GPUs, then virtual, then CPU rasterizers (lavapipe, llvmpipe);
/// Vulkan/Metal/DX12 before GL.
fn adapter_rank(info: &wgpu::AdapterInfo) -> (u8, u8) {
    let ty = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    };
    let be = match info.backend {
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 0,
        wgpu::Backend::Gl => 1,
        _ => 2,
    };
    (ty, be)
}

/// "name (backend, device type, driver ...)".
pub fn describe_adapter(info: &wgpu::AdapterInfo) -> String {
    format!(
        "{} ({:?}, {:?}, driver: {} {})",
        info.name, info.backend, info.device_type, info.driver, info.driver_info
    )
    .trim_end()
    .to_string()
}

impl GpuContext {
    /// Opens a headless device. `WGPU_BACKEND` (e.g. `vulkan`, `gl`) restricts the backends;
    /// `WGPU_ADAPTER_NAME` picks the adapter whose name contains it (case-insensitive);
    /// otherwise a hardware adapter is preferred over a software one.
    ///
    /// What drivers print to standard error meanwhile is kept off the terminal
    /// ([`super::driver_output`]); when no adapter opens, the error quotes it.
    pub fn new() -> Result<Self, RenderError> {
        let (opened, drivers_said) =
            super::driver_output::captured(|| pollster::block_on(Self::new_async(true)));
        opened.map_err(|e| match e {
            RenderError::NoAdapter(why) if !drivers_said.is_empty() => {
                RenderError::NoAdapter(format!("{why}; the drivers said: {drivers_said}"))
            }
            e => e,
        })
    }

    /// [`GpuContext::new`] that takes only a hardware (or virtual) GPU: a software rasterizer
    /// such as lavapipe or llvmpipe counts as no adapter, unless `WGPU_ADAPTER_NAME` asks for
    /// it by name.
    /// What drivers print meanwhile is dropped: with no hardware GPU, wmr draws with the CPU
    /// renderer and the drivers' complaints are no news to the user.
    pub fn new_hardware() -> Result<Self, RenderError> {
        super::driver_output::captured(|| pollster::block_on(Self::new_async(false))).0
    }

    async fn new_async(accept_software: bool) -> Result<Self, RenderError> {
        let backends = wgpu::InstanceDescriptor::new_without_display_handle()
            .with_env()
            .backends;
        // GL (EGL) is slow to open: on a thread of its own, while the other backends open.
        let (gl, rest) = (
            backends & wgpu::Backends::GL,
            backends & !wgpu::Backends::GL,
        );
        let gl = (!gl.is_empty()).then(|| std::thread::spawn(move || open_instance(gl)));
        let mut opened = vec![open_instance(rest)];
        if let Some(gl) = gl {
            opened.push(
                gl.join()
                    .map_err(|_| RenderError::NoAdapter("opening GL panicked".into()))?,
            );
        }
        let mut adapters: Vec<(usize, wgpu::Adapter)> = opened
            .iter()
            .enumerate()
            .flat_map(|(i, (_, a))| a.iter().map(move |a| (i, a.clone())))
            .collect();
        let named = std::env::var("WGPU_ADAPTER_NAME").is_ok_and(|n| !n.is_empty());
        if !accept_software && !named {
            let mut software: Vec<String> =
                adapters.iter().map(|(_, a)| a.get_info().name).collect();
            software.sort();
            software.dedup();
            adapters.retain(|(_, a)| a.get_info().device_type != wgpu::DeviceType::Cpu);
            if adapters.is_empty() && !software.is_empty() {
                return Err(RenderError::NoAdapter(format!(
                    "only software rasterizers: {}",
                    software.join(", ")
                )));
            }
        }
        if adapters.is_empty() {
            return Err(RenderError::NoAdapter(format!(
                "backends {backends:?} offer none"
            )));
        }
        adapters.sort_by_key(|(_, a)| adapter_rank(&a.get_info()));
        let (which, adapter) = match std::env::var("WGPU_ADAPTER_NAME") {
            Ok(wanted) if !wanted.is_empty() => {
                let w = wanted.to_lowercase();
                match adapters
                    .iter()
                    .position(|(_, a)| a.get_info().name.to_lowercase().contains(&w))
                {
                    Some(i) => adapters.swap_remove(i),
                    None => {
                        return Err(RenderError::AdapterNameNotFound {
                            wanted,
                            available: adapters
                                .iter()
                                .map(|(_, a)| describe_adapter(&a.get_info()))
                                .collect(),
                        });
                    }
                }
            }
            _ => adapters.swap_remove(0),
        };
        let instance = opened
            .swap_remove(which)
            .0
            .ok_or_else(|| RenderError::NoAdapter("an adapter without its instance".into()))?;
        drop(opened);
        Self::from_adapter(instance, adapter).await
    }

    /// A device on `adapter` (of `instance`), with the limits [`GpuContext::new`] asks for: for
    /// a caller that picks its own backend or adapter (a test that wants GL whatever
    /// `WGPU_BACKEND` says).
    pub async fn from_adapter(
        instance: wgpu::Instance,
        adapter: wgpu::Adapter,
    ) -> Result<Self, RenderError> {
        let info = adapter.get_info();
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("wmr device"),
                required_features: wgpu::Features::empty(),
                // Downlevel defaults keep the GL path (llvmpipe) working; the texture size
                // limit is raised to what the adapter offers.
                required_limits: wgpu::Limits::downlevel_defaults()
                    .using_resolution(adapter.limits()),
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::MemoryUsage,
                trace: wgpu::Trace::Off,
            })
            .await
            .map_err(|e| RenderError::RequestDevice(e.to_string()))?;
        Ok(Self {
            instance,
            adapter,
            device,
            queue,
            info,
            pipelines: PipelineCache::default(),
        })
    }

    /// The scene pipeline and its bind group layout, made by `make` on first use.
    pub(crate) fn scene_pipeline(
        &self,
        make: impl FnOnce() -> (wgpu::RenderPipeline, wgpu::BindGroupLayout),
    ) -> (wgpu::RenderPipeline, wgpu::BindGroupLayout) {
        self.pipelines.scene.get_or_init(make).clone()
    }

    /// The compute pipeline of shader `file`, made by `make` on first use.
    pub(crate) fn compute_pipeline(
        &self,
        file: &'static str,
        make: impl FnOnce() -> wgpu::ComputePipeline,
    ) -> wgpu::ComputePipeline {
        let mut cache = self
            .pipelines
            .compute
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        if let Some((_, p)) = cache.iter().find(|(f, _)| *f == file) {
            return p.clone();
        }
        let p = make();
        cache.push((file, p.clone()));
        p
    }

    pub fn adapter_description(&self) -> String {
        describe_adapter(&self.info)
    }

    /// Largest texture side this device accepts.
    pub fn max_side(&self) -> u32 {
        self.device.limits().max_texture_dimension_2d
    }
}

/// The GPU renderer: frames redrawn where they changed ([`super::frames::Redraw::Changed`]),
/// scenes on one [`Renderer`](super::Renderer) per size, whose pipelines serve every scene.
impl wmr_draw::renderer::Renderer for GpuContext {
    fn kind(&self) -> &'static str {
        "gpu"
    }

    fn description(&self) -> String {
        self.adapter_description()
    }

    fn max_side(&self) -> u32 {
        GpuContext::max_side(self)
    }

    fn frames(
        &self,
        plan: &wmr_draw::view::FramePlan,
        traj: &wmr_model::kinematics::Trajectory,
        sink: &dyn wmr_draw::renderer::FrameSink,
    ) -> Result<(), FrameError> {
        super::frames::render_frames(self, plan, traj, super::frames::Redraw::Changed, sink)
    }

    fn scenes(
        &self,
        width: u32,
        height: u32,
        title_px: f32,
    ) -> Result<Box<dyn SceneDrawer + '_>, FrameError> {
        let renderer = super::Renderer::new(self, width, height, title_px)?;
        Ok(Box::new(Scenes {
            ctx: self,
            renderer,
        }))
    }

    fn parallel_scenes(&self) -> bool {
        false
    }
}

/// The GPU's scene drawer: one pipeline renderer of one size.
struct Scenes<'a> {
    ctx: &'a GpuContext,
    renderer: super::Renderer,
}

impl SceneDrawer for Scenes<'_> {
    fn draw(&mut self, scene: &wmr_draw::draw::Scene) -> Result<image::RgbaImage, FrameError> {
        Ok(self.renderer.render(self.ctx, scene)?)
    }
}

/// An instance of `backends` (none when empty) and its adapters.
fn open_instance(backends: wgpu::Backends) -> (Option<wgpu::Instance>, Vec<wgpu::Adapter>) {
    if backends.is_empty() {
        return (None, Vec::new());
    }
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle().with_env();
    desc.backends = backends;
    let instance = wgpu::Instance::new(desc);
    let adapters = pollster::block_on(instance.enumerate_adapters(backends));
    (Some(instance), adapters)
}
