//! The baselines' scene (lecture 10 differential drive, a = 0.2 m, d = 0.5 m, 201 frames of
//! 800 x 800, axis [-1 3 -1 3]) rendered by wmr, and in the same run the project's own
//! matplotlib script `benches/baselines/lecture_frames.py` when numpy and matplotlib are
//! installed.
//! Prints frames per second for each renderer (the embedded CPU renderer, and the GPU one
//! when there is an adapter) and their ratio to matplotlib, split into render and PNG
//! encoding; then the whole process, `wmr run lecture10-spiral --renderer cpu|gpu --out TMP
//! -q` (frames and the four summary plots, cold start included), against the matplotlib script and, when `octave`
//! and `xvfb-run` are installed, the same scene's Octave script `lecture_frames.m`, as wall
//! times and ratios. Run with `cargo bench --bench lecture_frames` (`-- --process` for the
//! whole-process part alone). wmr's timings are the best of three; the baselines run once.

use std::path::Path;
use std::process::Command;
use std::sync::Arc;
use std::time::Instant;

use image::RgbaImage;
use wmr_app::kinematics::Trajectory;
use wmr_app::output::png::PngPool;
use wmr_app::raster::CpuRenderer;
use wmr_app::render::GpuContext;
use wmr_app::renderer::{PushFn, Renderer};
use wmr_app::scenario::Scenario;
use wmr_app::view::FramePlan;

fn best_of<F: FnMut()>(n: usize, mut f: F) -> f64 {
    (0..n)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::MAX, f64::min)
}

/// Draws every frame of `plan` with `renderer` into `sink`, in order.
fn render(
    renderer: &dyn Renderer,
    plan: &FramePlan,
    traj: &Trajectory,
    mut sink: impl FnMut(usize, RgbaImage) + Send,
) {
    let sink = PushFn::new(|i, img| {
        sink(i, img);
        Ok(())
    });
    renderer
        .frames(plan, traj, &sink)
        .unwrap_or_else(|e| panic!("{} render: {e}", renderer.kind()));
}

fn in_process() {
    let scenario = Scenario::from_path_or_builtin("lecture10-spiral").expect("built-in scenario");
    let run = scenario.simulation.run().expect("simulation");
    let plan = FramePlan::new(&scenario.simulation, &run, &scenario.render);
    let n = plan.rows.len();
    println!("scene: {} frames of {} x {} px", n, plan.width, plan.height);
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    let mut renderers: Vec<(String, Box<dyn Renderer>)> = Vec::new();
    let cpu = CpuRenderer { threads: cores };
    renderers.push((format!("CPU renderer ({cores} threads)"), Box::new(cpu)));
    match GpuContext::new() {
        Ok(ctx) => {
            let name = format!("GPU renderer ({})", ctx.adapter_description());
            renderers.push((name, Box::new(ctx)));
        }
        Err(e) => println!("GPU renderer not measured: {e}"),
    }
    let mpl = matplotlib();
    for (name, renderer) in &renderers {
        println!("{name}:");
        measure(&plan, &run.trajectory, &**renderer, cores, mpl);
    }
}

/// Render alone, PNG encoding alone and both together (as `wmr run` does) for one renderer.
fn measure(
    plan: &FramePlan,
    traj: &Trajectory,
    renderer: &dyn Renderer,
    workers: usize,
    mpl: Option<(usize, f64)>,
) {
    let n = plan.rows.len();
    // 1. Render (and read-back) only, frames dropped as they arrive.
    let render_s = best_of(3, || {
        let mut checksum = 0u64;
        render(renderer, plan, traj, |_, img| {
            checksum = checksum.wrapping_add(u64::from(img.as_raw()[img.as_raw().len() / 2]));
        });
        std::hint::black_box(checksum);
    });
    // 2. PNG encoding alone, on the worker pool the CLI uses.
    let mut frames = Vec::with_capacity(n);
    render(renderer, plan, traj, |_, img| frames.push(Arc::new(img)));
    let dir = tempfile::tempdir().expect("temp dir");
    let png_s = best_of(3, || {
        let pool = PngPool::new(workers, 4);
        for (i, f) in frames.iter().enumerate() {
            assert!(pool.submit(dir.path().join(format!("f{i:04}.png")), f.clone()));
        }
        pool.finish().expect("png");
    });
    let bytes: u64 = std::fs::read_dir(dir.path())
        .expect("dir")
        .map(|e| e.expect("entry").metadata().expect("size").len())
        .sum();
    drop(frames);
    // 3. End to end: render while the workers encode.
    let total_s = best_of(3, || {
        let out = tempfile::tempdir().expect("temp dir");
        let pool = PngPool::new(workers, 4);
        render(renderer, plan, traj, |i, img| {
            assert!(pool.submit(out.path().join(format!("f{i:04}.png")), Arc::new(img)));
        });
        pool.finish().expect("png");
    });
    let fps = |s: f64| n as f64 / s;
    println!(
        "  render: {render_s:.3} s ({:.1} frames/s, {:.2} ms/frame)",
        fps(render_s),
        1e3 * render_s / n as f64
    );
    println!(
        "  PNG encoding ({workers} workers): {png_s:.3} s ({:.1} frames/s), {:.1} KiB a frame",
        fps(png_s),
        bytes as f64 / n as f64 / 1024.0
    );
    println!(
        "  end to end: {total_s:.3} s ({:.1} frames/s)",
        fps(total_s)
    );
    if let Some((m, mpl_s)) = mpl {
        let mpl_fps = m as f64 / mpl_s;
        println!("  matplotlib: {m} frames in {mpl_s:.3} s ({mpl_fps:.1} frames/s)");
        println!(
            "  ratio, frames per second, end to end / matplotlib: {:.1}x",
            fps(total_s) / mpl_fps
        );
    }
}

fn baselines() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/baselines")
}

/// Runs `cmd` with the output folder appended and stride 5; (frames written, wall seconds).
fn baseline(mut cmd: Command) -> Option<(usize, f64)> {
    let out = tempfile::tempdir().expect("temp dir");
    cmd.arg(out.path()).arg("5");
    cmd.stdout(std::process::Stdio::null());
    let t = Instant::now();
    let status = cmd.status();
    let s = t.elapsed().as_secs_f64();
    let m = std::fs::read_dir(out.path()).map_or(0, |d| d.count());
    matches!(status, Ok(st) if st.success() && m > 0).then_some((m, s))
}

/// The matplotlib script, once.
fn matplotlib() -> Option<(usize, f64)> {
    let script = baselines().join("lecture_frames.py");
    let mut cmd = Command::new("python3");
    cmd.arg(&script);
    let r = baseline(cmd);
    if r.is_none() {
        println!(
            "matplotlib baseline not run: `pip install numpy matplotlib` to include it ({})",
            script.display()
        );
    }
    r
}

/// The Octave script under a virtual X server, once.
fn octave() -> Option<(usize, f64)> {
    let script = baselines().join("lecture_frames.m");
    let mut cmd = Command::new("xvfb-run");
    cmd.args(["-a", "octave", "--no-gui"]).arg(&script);
    cmd.stderr(std::process::Stdio::null());
    let r = baseline(cmd);
    if r.is_none() {
        println!(
            "Octave baseline not run: `apt-get install octave xvfb xauth fonts-freefont-otf` \
             to include it ({})",
            script.display()
        );
    }
    r
}

/// `wmr run lecture10-spiral --out TMP -q` as a whole process, best of three, against the
/// baselines' whole processes.
fn whole_process() {
    let exe = env!("CARGO_BIN_EXE_wmr");
    let mut times = Vec::new();
    for renderer in ["cpu", "gpu"] {
        let mut frames = 0;
        let mut ok = true;
        let s = best_of(3, || {
            let out = tempfile::tempdir().expect("temp dir");
            let dest = out.path().join("run");
            let status = Command::new(exe)
                .args([
                    "run",
                    "lecture10-spiral",
                    "-q",
                    "--renderer",
                    renderer,
                    "--out",
                ])
                .arg(&dest)
                .stderr(std::process::Stdio::null())
                .status()
                .expect("running wmr");
            ok &= status.success();
            frames = std::fs::read_dir(dest.join("frames")).map_or(0, |d| d.count());
        });
        if ok {
            println!(
                "wmr run lecture10-spiral --renderer {renderer} (whole process, {frames} frames + 4 plots): {s:.3} s"
            );
            times.push((renderer, s));
        } else {
            println!("wmr run --renderer {renderer} failed (no adapter?): not measured");
        }
    }
    for (name, r) in [("matplotlib", matplotlib()), ("Octave", octave())] {
        if let Some((m, s)) = r {
            for (renderer, wmr_s) in &times {
                println!(
                    "{name} (whole process, {m} frames): {s:.3} s; ratio {name} / wmr --renderer {renderer}: {:.1}x",
                    s / wmr_s
                );
            }
        }
    }
}

fn main() {
    if !std::env::args().any(|a| a == "--process") {
        in_process();
    }
    whole_process();
}
