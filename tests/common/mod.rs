//! Shared by the integration tests: a GPU context, or a skip when there is none (a failure in
//! CI), and the binary run with a time limit.

use wmr::render::GpuContext;

/// A context on the machine's adapter. Without one the test is skipped with a note, except
/// when `CI` is set: there a missing adapter is a failure, so CI cannot pass without rendering.
#[allow(dead_code)] // a test crate may share this module for its other helpers only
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

/// Runs the binary in `dir`, killing it (and failing the test) if it takes over `limit`.
#[allow(dead_code)] // not every test crate that shares this module runs the binary this way
pub fn wmr_within<S: AsRef<std::ffi::OsStr> + std::fmt::Debug>(
    dir: &std::path::Path,
    args: &[S],
    limit: std::time::Duration,
) -> std::process::Output {
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the wmr binary runs");
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("wmr {args:?} took more than {limit:?}");
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.wait_with_output().unwrap()
}
