//! What drivers print while wmr looks for an adapter, kept off the user's terminal.
//!
//! Opening a Vulkan instance loads the system's implicit layers, and some write to the
//! process's standard error themselves: Mesa's device-select layer, for one, tries to reach a
//! Wayland compositor and prints `error: XDG_RUNTIME_DIR is invalid or not set in the
//! environment.` on every machine without a desktop session (a CI runner, a container), once
//! per instance, even though the probe then succeeds or falls back to the CPU renderer as it
//! should. wmr promises that its standard error holds only its own messages, so while the
//! adapter is probed and its device opened, file descriptor 2 points at an anonymous file;
//! afterwards it points back, and what the drivers wrote is kept (bounded) for an error that
//! wants to say why no adapter opened.
//!
//! This swaps a process-wide file descriptor, so probes are serialized by a lock, and a
//! process whose standard error cannot be duplicated simply probes without the redirect. It
//! knows nothing of adapters or wgpu: it only holds the descriptor while a closure runs.

use std::io::{Read, Seek, SeekFrom};
use std::sync::Mutex;

/// The most of the drivers' output kept for an error message, in bytes.
pub const MAX_KEPT: usize = 4096;

/// Serializes the redirects: two probes at once (tests on several threads) would otherwise
/// restore each other's descriptors in the wrong order.
static REDIRECT: Mutex<()> = Mutex::new(());

/// Runs `probe` with the process's standard error sent to an anonymous file, and returns its
/// result with what was written there meanwhile (at most [`MAX_KEPT`] bytes, lossily decoded,
/// trimmed). Without a way to redirect (not a Unix, or no temporary file), `probe` runs as is
/// and nothing is captured.
pub fn captured<T>(probe: impl FnOnce() -> T) -> (T, String) {
    let _one_at_a_time = REDIRECT.lock().unwrap_or_else(|e| e.into_inner());
    match Redirect::start() {
        Some(redirect) => {
            let result = probe();
            (result, redirect.finish())
        }
        None => (probe(), String::new()),
    }
}

#[cfg(unix)]
struct Redirect {
    saved: std::os::fd::OwnedFd,
    file: std::fs::File,
}

#[cfg(unix)]
impl Redirect {
    fn start() -> Option<Redirect> {
        use std::os::fd::AsFd;
        let file = tempfile::tempfile().ok()?;
        let saved = rustix::io::dup(std::io::stderr().as_fd()).ok()?;
        rustix::stdio::dup2_stderr(file.as_fd()).ok()?;
        Some(Redirect { saved, file })
    }

    fn finish(mut self) -> String {
        self.restore();
        let mut kept = Vec::new();
        if self.file.seek(SeekFrom::Start(0)).is_ok() {
            let _ = (&mut self.file)
                .take(MAX_KEPT as u64)
                .read_to_end(&mut kept);
        }
        String::from_utf8_lossy(&kept).trim().to_string()
    }

    fn restore(&self) {
        let _ = rustix::stdio::dup2_stderr(&self.saved);
    }
}

#[cfg(unix)]
impl Drop for Redirect {
    /// Also on a panic inside the probe: standard error must never stay redirected.
    fn drop(&mut self) {
        self.restore();
    }
}

#[cfg(not(unix))]
struct Redirect;

#[cfg(not(unix))]
impl Redirect {
    fn start() -> Option<Redirect> {
        None
    }

    fn finish(self) -> String {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    /// What is written to descriptor 2 during the probe is captured, not shown, and the
    /// descriptor is restored afterwards (a second capture starts empty).
    #[cfg(unix)]
    #[test]
    fn output_during_the_probe_is_captured_and_stderr_restored() {
        let (value, said) = captured(|| {
            let mut err = std::io::stderr();
            let _ = err.write_all(b"error: XDG_RUNTIME_DIR is invalid\n");
            let _ = err.flush();
            42
        });
        assert_eq!(value, 42);
        assert_eq!(said, "error: XDG_RUNTIME_DIR is invalid");
        let ((), again) = captured(|| ());
        assert_eq!(again, "", "the second probe starts with an empty capture");
    }

    /// A chatty driver cannot make the kept text grow without bound.
    #[cfg(unix)]
    #[test]
    fn the_kept_output_is_bounded() {
        let ((), said) = captured(|| {
            let line = "x".repeat(1000) + "\n";
            let mut err = std::io::stderr();
            for _ in 0..100 {
                let _ = err.write_all(line.as_bytes());
            }
        });
        assert!(said.len() <= MAX_KEPT, "{}", said.len());
        assert!(said.len() >= MAX_KEPT - 2, "{}", said.len());
    }
}
