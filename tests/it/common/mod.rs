//! Shared by the integration tests: the binary run with a time limit, the renderer under test,
//! run-folder checks, the browser, and the GPU tables (`gpu_tests`) the `gpu` target runs.

#[allow(dead_code)] // only the browser tests use it
pub mod browser;
pub mod gpu_tests;

/// Runs the binary in `dir`, killing it (and failing the test) if it takes over `limit`.
#[allow(dead_code)] // not every test crate that shares this module runs the binary this way
pub fn wmr_within<S: AsRef<std::ffi::OsStr> + std::fmt::Debug>(
    dir: &std::path::Path,
    args: &[S],
    limit: std::time::Duration,
) -> std::process::Output {
    use std::process::{Command, Stdio};
    let child = Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the wmr binary runs");
    wait_within(child, limit, &args)
}

/// A renderer under test: the embedded CPU renderer, or the GPU one on the context a `gpu`
/// trial opened (ignored where there is no adapter, failed in CI), both through the one
/// [`Renderer`](wmr_app::renderer::Renderer) trait.
#[allow(dead_code)] // a handful live for a test at a time
pub struct TestRenderer(Box<dyn wmr_app::renderer::Renderer>);

#[allow(dead_code)]
impl TestRenderer {
    pub fn cpu() -> TestRenderer {
        TestRenderer(Box::new(wmr_app::raster::CpuRenderer { threads: 2 }))
    }

    /// The GPU renderer on the context a `GpuTest` trial opened.
    pub fn gpu(ctx: wmr_app::render::GpuContext) -> TestRenderer {
        TestRenderer(Box::new(ctx))
    }

    pub fn name(&self) -> &'static str {
        self.0.kind()
    }

    /// A whole scene (a plot).
    pub fn scene(&self, scene: &wmr_app::draw::Scene, title_px: f32) -> image::RgbaImage {
        self.0
            .scene(scene, title_px)
            .unwrap_or_else(|e| panic!("{} render: {e}", self.name()))
    }

    /// Every frame of `plan`, in order.
    pub fn frames(
        &self,
        plan: &wmr_app::view::FramePlan,
        traj: &wmr_app::kinematics::Trajectory,
    ) -> Vec<image::RgbaImage> {
        let sink = wmr_app::renderer::Collect::default();
        self.0
            .frames(plan, traj, &sink)
            .unwrap_or_else(|e| panic!("{} render failed: {e}", self.name()));
        sink.into_frames()
    }
}

/// Every entry below `dir`, relative and '/'-separated.
#[allow(dead_code)]
pub fn tree(dir: &std::path::Path) -> std::collections::BTreeSet<String> {
    let mut out = std::collections::BTreeSet::new();
    let mut stack = vec![std::path::PathBuf::new()];
    while let Some(rel) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(dir.join(&rel)) else {
            continue;
        };
        for e in entries.flatten() {
            let r = rel.join(e.file_name());
            if e.file_type().unwrap().is_dir() {
                stack.push(r.clone());
            }
            out.insert(r.to_string_lossy().replace('\\', "/"));
        }
    }
    out
}

/// Asserts that run folder `dir` holds exactly what its `.wmr-run` lists.
#[allow(dead_code)]
pub fn whole(dir: &std::path::Path) {
    let text = std::fs::read_to_string(dir.join(".wmr-run"))
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let marker: serde_json::Value = serde_json::from_str(&text).unwrap();
    let listed: std::collections::BTreeSet<String> = marker["entries"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .chain([".wmr-run".to_string()])
        .collect();
    assert_eq!(
        tree(dir),
        listed,
        "{} holds what its list says",
        dir.display()
    );
}

/// Waits for `child` with its output, killing it (and failing the test) if it runs over
/// `limit`; `what` names it in the failure.
#[allow(dead_code)]
pub fn wait_within(
    mut child: std::process::Child,
    limit: std::time::Duration,
    what: &dyn std::fmt::Debug,
) -> std::process::Output {
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("wmr {what:?} took more than {limit:?}");
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.wait_with_output().unwrap()
}

/// Asserts exit 2 with a message holding every needle, and no panic.
#[allow(dead_code)]
pub fn assert_refused(o: &std::process::Output, needles: &[&str]) {
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    for n in needles {
        assert!(e.contains(n), "`{n}` not in: {e}");
    }
}
