//! Shared by the render tests: a GPU context, or a skip when there is none (a failure in CI).

use wmr::render::GpuContext;

/// A context on the machine's adapter. Without one the test is skipped with a note, except
/// when `CI` is set: there a missing adapter is a failure, so CI cannot pass without rendering.
pub fn gpu() -> Option<GpuContext> {
    match GpuContext::new() {
        Ok(ctx) => Some(ctx),
        Err(e) if std::env::var_os("CI").is_some() => panic!("CI has no GPU adapter: {e}"),
        Err(e) => {
            eprintln!("skipping: {e}");
            None
        }
    }
}
