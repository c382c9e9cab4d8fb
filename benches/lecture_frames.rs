//! The baselines' scene (lecture 10 differential drive, a = 0.2 m, d = 0.5 m, 201 frames of
//! 800 x 800, axis [-1 3 -1 3]) rendered by wmr, and in the same run the project's own
//! matplotlib script `benches/baselines/lecture_frames.py` when numpy and matplotlib are
//! installed.
//! Prints frames per second for each and their ratio, split into render + read-back and PNG
//! encoding. Run with `cargo bench --bench lecture_frames`. Timings are the best of three.

use std::path::Path;
use std::process::Command;
use std::sync::Arc;
use std::time::Instant;

use wmr::output::png::PngPool;
use wmr::render::GpuContext;
use wmr::render::frames::render_frames;
use wmr::scenario::Scenario;
use wmr::view::FramePlan;

fn best_of<F: FnMut()>(n: usize, mut f: F) -> f64 {
    (0..n)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::MAX, f64::min)
}

fn main() {
    let scenario = Scenario::from_path_or_builtin("lecture10-spiral").expect("built-in scenario");
    let run = scenario.simulation.run().expect("simulation");
    let plan = FramePlan::new(&scenario.simulation, &run, &scenario.render);
    let n = plan.rows.len();
    let ctx = GpuContext::new().expect("a GPU adapter (apt-get install mesa-vulkan-drivers)");
    println!("adapter: {}", ctx.adapter_description());
    println!("scene: {} frames of {} x {} px", n, plan.width, plan.height);
    let workers = std::thread::available_parallelism()
        .map_or(2, |n| n.get())
        .clamp(1, 4);

    // 1. Render + read-back only (frames dropped as they arrive).
    let render_s = best_of(3, || {
        let mut checksum = 0u64;
        render_frames::<()>(&ctx, &plan, &run.trajectory, |_, img| {
            checksum = checksum.wrapping_add(u64::from(img.as_raw()[img.as_raw().len() / 2]));
            Ok(())
        })
        .unwrap_or_else(|_| panic!("render"));
        std::hint::black_box(checksum);
    });

    // 2. PNG encoding alone, on the worker pool the CLI uses.
    let mut frames = Vec::with_capacity(n);
    render_frames::<()>(&ctx, &plan, &run.trajectory, |_, img| {
        frames.push(Arc::new(img));
        Ok(())
    })
    .unwrap_or_else(|_| panic!("render"));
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

    // 3. End to end, as `wmr run` does it (render while the workers encode).
    let total_s = best_of(3, || {
        let out = tempfile::tempdir().expect("temp dir");
        let pool = PngPool::new(workers, 4);
        render_frames::<()>(&ctx, &plan, &run.trajectory, |i, img| {
            if pool.submit(out.path().join(format!("f{i:04}.png")), Arc::new(img)) {
                Ok(())
            } else {
                Err(())
            }
        })
        .unwrap_or_else(|_| panic!("render"));
        pool.finish().expect("png");
    });

    let fps = |s: f64| n as f64 / s;
    println!(
        "wmr render + read-back: {render_s:.3} s ({:.1} frames/s, {:.2} ms/frame)",
        fps(render_s),
        1e3 * render_s / n as f64
    );
    println!(
        "wmr PNG encoding ({workers} workers): {png_s:.3} s ({:.1} frames/s), {:.1} KiB a frame",
        fps(png_s),
        bytes as f64 / n as f64 / 1024.0
    );
    println!(
        "wmr end to end: {total_s:.3} s ({:.1} frames/s)",
        fps(total_s)
    );

    // The matplotlib baseline, same machine, same run.
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/baselines/lecture_frames.py");
    let out = tempfile::tempdir().expect("temp dir");
    let t = Instant::now();
    let status = Command::new("python3")
        .arg(&script)
        .arg(out.path())
        .arg("5")
        .status();
    let mpl_s = t.elapsed().as_secs_f64();
    match status {
        Ok(s) if s.success() => {
            let m = std::fs::read_dir(out.path())
                .map(|d| d.count())
                .unwrap_or(0);
            let mpl_fps = m as f64 / mpl_s;
            println!("matplotlib: {m} frames in {mpl_s:.3} s ({mpl_fps:.1} frames/s)");
            println!(
                "ratio, frames per second, wmr end to end / matplotlib: {:.1}x",
                fps(total_s) / mpl_fps
            );
            println!(
                "ratio, frames per second, wmr render + read-back / matplotlib: {:.1}x",
                fps(render_s) / mpl_fps
            );
        }
        _ => println!(
            "matplotlib baseline not run: `pip install numpy matplotlib` to include it ({})",
            script.display()
        ),
    }
}
