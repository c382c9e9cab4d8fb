//! The tests that need a GPU adapter, as data: each test module lists its own in a `GPU` table
//! of [`GpuTest`]s, and the `gpu` test target (`tests/gpu/main.rs`) runs every table as trials
//! that report *ignored*, with the reason, where no adapter opens, and fail where `CI` is set,
//! so that CI cannot pass without rendering. libtest's `#[test]` cannot ignore a test at run
//! time; that is why these are not `#[test]`s. Knows nothing of what the tests check.

use wmr_app::render::{GpuContext, RenderError};

/// The adapter a test needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Adapter {
    /// The one [`GpuContext::new`] picks (`WGPU_BACKEND` and `WGPU_ADAPTER_NAME` apply):
    /// required where `CI` is set.
    Default,
    /// One on the GL backend (llvmpipe through EGL, say) whatever `WGPU_BACKEND` says: optional
    /// everywhere, CI included (an image may lack EGL).
    Gl,
}

/// A test that needs a GPU: `run` gets a context of its own on the adapter it asks for.
#[allow(dead_code)] // the `gpu` target reads the fields, `it` only the names
pub struct GpuTest {
    pub name: &'static str,
    pub adapter: Adapter,
    pub run: fn(GpuContext),
}

impl GpuTest {
    /// A test on the default adapter.
    pub const fn new(name: &'static str, run: fn(GpuContext)) -> Self {
        GpuTest {
            name,
            adapter: Adapter::Default,
            run,
        }
    }

    /// A test on a GL adapter.
    pub const fn gl(name: &'static str, run: fn(GpuContext)) -> Self {
        GpuTest {
            name,
            adapter: Adapter::Gl,
            run,
        }
    }
}

#[allow(dead_code)] // only the `gpu` target opens adapters
impl Adapter {
    /// A context on this adapter, or why there is none.
    pub fn open(self) -> Result<GpuContext, RenderError> {
        match self {
            Adapter::Default => GpuContext::new(),
            Adapter::Gl => {
                let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
                desc.backends = wgpu::Backends::GL;
                let instance = wgpu::Instance::new(desc);
                let adapter = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::GL))
                    .into_iter()
                    .next()
                    .ok_or_else(|| RenderError::NoAdapter("GL offers none".into()))?;
                let ctx = pollster::block_on(GpuContext::from_adapter(instance, adapter));
                Ok(ctx.unwrap_or_else(|e| panic!("a GL adapter but no device: {e}")))
            }
        }
    }

    /// Whether a missing adapter fails the test rather than ignoring it: where `CI` is set,
    /// for the default adapter.
    pub fn required(self) -> bool {
        self == Adapter::Default && std::env::var_os("CI").is_some()
    }
}
