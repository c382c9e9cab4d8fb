//! `wmr sweep` against what a user would otherwise do, a shell loop of `wmr run` processes.
//!
//! 1. 1,000 variants of the lecture scene (40 left-wheel speeds x 25 right-wheel speeds) with
//!    `render = "none"`: the whole `wmr sweep` process, wall time (target: under 2 s on 2
//!    cores).
//! 2. 100 variants with `render = "plots"` (each variant's summary plots, CSV, JSON and page)
//!    against 100 `wmr run --plots-only` processes of the same scenarios, one after another
//!    (a shell loop) and as many at a time as there are cores (`xargs -P`); target: the sweep
//!    at least 5x faster than the loop.
//!
//! Both with `--renderer cpu`, and again with `--renderer gpu` when an adapter is there
//! (lavapipe without a GPU). Best of three for wmr sweep, the loops run once. Run with
//! `cargo bench --bench sweep`.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

const EXE: &str = env!("CARGO_BIN_EXE_wmr");

fn wall(mut cmd: Command) -> f64 {
    let t = Instant::now();
    let o = cmd.output().expect("the wmr binary runs");
    assert!(
        o.status.success(),
        "{cmd:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    t.elapsed().as_secs_f64()
}

fn sweep_file(
    dir: &Path,
    name: &str,
    left: usize,
    right: usize,
    render: &str,
) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(
        &path,
        format!(
            "scenario = \"lecture10-spiral\"\n[[vary]]\nkey = \"segment[0].wheel_speeds[0]\"\nrange = {{ start = 0.05, stop = 1.0, count = {left} }}\n[[vary]]\nkey = \"segment[0].wheel_speeds[1]\"\nrange = {{ start = 0.05, stop = 1.0, count = {right} }}\n[output]\nrender = \"{render}\"\n"
        ),
    )
    .unwrap();
    path
}

fn sweep(dir: &Path, file: &Path, renderer: &str) -> f64 {
    (0..3)
        .map(|_| {
            let mut c = Command::new(EXE);
            c.args(["sweep", file.to_str().unwrap(), "--out"])
                .arg(dir.join("out"))
                .args(["--renderer", renderer, "-q"]);
            wall(c)
        })
        .fold(f64::MAX, f64::min)
}

/// The 100 variants as scenario files, as a shell loop would write them.
fn scenario_files(dir: &Path) -> Vec<std::path::PathBuf> {
    let base = wmr_app::scenario::builtin::find("lecture10-spiral")
        .unwrap()
        .source;
    let mut files = Vec::new();
    for i in 0..10 {
        for j in 0..10 {
            let (l, r) = (0.05 + 0.95 * i as f64 / 9.0, 0.05 + 0.95 * j as f64 / 9.0);
            let text = base.replace(
                "wheel_speeds = [0.5, 0.2]",
                &format!("wheel_speeds = [{l}, {r}]"),
            );
            assert_ne!(text, base);
            let f = dir.join(format!("v{}.toml", i * 10 + j));
            std::fs::write(&f, text).unwrap();
            files.push(f);
        }
    }
    files
}

fn loop_of_runs(dir: &Path, files: &[std::path::PathBuf], renderer: &str, at_once: usize) -> f64 {
    let t = Instant::now();
    for chunk in files.chunks(at_once) {
        let children: Vec<_> = chunk
            .iter()
            .enumerate()
            .map(|(k, f)| {
                Command::new(EXE)
                    .arg("run")
                    .arg(f)
                    .arg("--out")
                    .arg(dir.join(format!("run{k}")))
                    .args(["--plots-only", "--renderer", renderer, "-q"])
                    .spawn()
                    .unwrap()
            })
            .collect();
        for mut c in children {
            assert!(c.wait().unwrap().success());
        }
    }
    t.elapsed().as_secs_f64()
}

fn main() {
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let has_gpu = wmr_app::render::GpuContext::new().is_ok();
    let renderers: &[&str] = if has_gpu { &["cpu", "gpu"] } else { &["cpu"] };
    println!(
        "{cores} cores{}",
        if has_gpu {
            ""
        } else {
            "; no GPU adapter: CPU renderer only"
        }
    );
    let thousand = sweep_file(d, "thousand.toml", 40, 25, "none");
    for r in renderers {
        let s = sweep(d, &thousand, r);
        println!(
            "1000 variants, render = none, plots by {r}: {s:.3} s ({:.0} variants/s)",
            1000.0 / s
        );
    }
    let hundred = sweep_file(d, "hundred.toml", 10, 10, "plots");
    let files = scenario_files(d);
    for r in renderers {
        let s = sweep(d, &hundred, r);
        let serial = loop_of_runs(d, &files, r, 1);
        let parallel = loop_of_runs(d, &files, r, cores);
        println!(
            "100 variants with plots by {r}: wmr sweep {s:.2} s; 100 `wmr run --plots-only` one after another {serial:.2} s ({:.1}x), {cores} at a time {parallel:.2} s ({:.1}x)",
            serial / s,
            parallel / s
        );
    }
}
