//! `wmr compare` (the binary, whole process) on the lecture scene's 201 frames of 800 x 800:
//! rendered by wmr twice, once with the wheel speeds 1 % faster, so 200 of the pairs differ,
//! and once more against an identical copy. In the same run, the anchors when installed:
//! ImageMagick (`compare -metric AE a.png b.png null:`, a process per pair) and pixelmatch
//! through node (`benches/baselines/pixelmatch_folders.mjs`, one process for the folder, with
//! pixelmatch and pngjs from the node_modules named by `WMR_BENCH_NODE_MODULES` or else
//! `benches/baselines/node_modules`: `npm ci` there). Prints each time (best of
//! `WMR_BENCH_RUNS`, default 3) and the ratios, and checks that wmr's per-image counts are
//! pixelmatch's. Run with `cargo bench --bench compare`; needs a GPU adapter to render.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use wmr_app::run::{RunOptions, run_scenario};
use wmr_app::scenario::{Scenario, builtin};

const SCENE: &str = "lecture10-spiral";
const SPEEDS: &str = "wheel_speeds = [0.5, 0.2]";
const SPEEDS_1_PERCENT_FASTER: &str = "wheel_speeds = [0.505, 0.202]";

fn runs() -> usize {
    std::env::var("WMR_BENCH_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3)
        .max(1)
}

fn best_of(n: usize, mut f: impl FnMut()) -> f64 {
    (0..n)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::MAX, f64::min)
}

/// Renders the scene's frames (no plots) from `source` into `out/frames`.
fn render(source: &str, out: &Path) -> PathBuf {
    let scenario = Scenario::parse(source, "bench.toml", SCENE).expect("the scene parses");
    let opts = RunOptions {
        out: Some(out.to_path_buf()),
        plots: false,
        progress: false,
        ..RunOptions::default()
    };
    run_scenario(scenario, &opts)
        .unwrap_or_else(|e| panic!("rendering needs a GPU adapter (lavapipe will do): {e:#}"));
    out.join("frames")
}

fn pngs(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".png"))
        .collect();
    v.sort();
    v
}

/// `wmr compare A B --json`: the exit code and each image's pixel count.
fn wmr_compare(a: &Path, b: &Path) -> (i32, Vec<(String, u64)>) {
    let o = Command::new(env!("CARGO_BIN_EXE_wmr"))
        .arg("compare")
        .args([a, b])
        .arg("--json")
        .output()
        .unwrap();
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|_| {
        panic!("wmr compare: {}", String::from_utf8_lossy(&o.stderr));
    });
    let counts = j["images"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| {
            let name = i["name"].as_str().unwrap().to_string();
            (name, i["diff_pixels"].as_u64().unwrap())
        })
        .collect();
    (o.status.code().unwrap_or(-1), counts)
}

/// ImageMagick's `compare`, if it is installed (and is ImageMagick's).
fn imagemagick() -> Option<&'static str> {
    let o = Command::new("compare").arg("-version").output().ok()?;
    String::from_utf8_lossy(&o.stdout)
        .contains("ImageMagick")
        .then_some("compare")
}

/// `compare -metric AE a.png b.png null:` for every pair, a process each.
fn imagemagick_folders(bin: &str, a: &Path, b: &Path, names: &[String]) {
    for n in names {
        let s = Command::new(bin)
            .args(["-metric", "AE"])
            .arg(a.join(n))
            .arg(b.join(n))
            .arg("null:")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .expect("running ImageMagick's compare");
        // 0: similar, 1: dissimilar, 2: an error.
        assert!(matches!(s.code(), Some(0 | 1)), "ImageMagick failed on {n}");
    }
}

/// The node script and the node_modules it needs, if node, pixelmatch and pngjs are there.
fn pixelmatch() -> Option<(PathBuf, PathBuf)> {
    let baselines = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/baselines");
    let modules = std::env::var_os("WMR_BENCH_NODE_MODULES")
        .map_or_else(|| baselines.join("node_modules"), PathBuf::from);
    let node = Command::new("node").arg("--version").output();
    let found = ["pixelmatch", "pngjs"]
        .iter()
        .all(|m| modules.join(m).join("package.json").exists());
    (node.is_ok_and(|o| o.status.success()) && found)
        .then(|| (baselines.join("pixelmatch_folders.mjs"), modules))
}

/// The pixelmatch script on two folders: each pair's count.
fn pixelmatch_folders(script: &Path, modules: &Path, a: &Path, b: &Path) -> serde_json::Value {
    let o = Command::new("node")
        .arg(script)
        .args([a, b])
        .env("WMR_BENCH_NODE_MODULES", modules)
        .output()
        .expect("running node");
    assert!(
        o.status.success(),
        "pixelmatch: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("the script prints JSON")
}

/// One folder pair's times: wmr, then each installed anchor.
struct Row {
    wmr: f64,
    imagemagick: Option<f64>,
    pixelmatch: Option<f64>,
}

fn time_pair(label: &str, a: &Path, b: &Path, names: &[String], want_exit: i32) -> Row {
    let n = runs();
    let (code, counts) = wmr_compare(a, b);
    assert_eq!(code, want_exit, "wmr compare on the {label} folders");
    let wmr = best_of(n, || {
        std::hint::black_box(wmr_compare(a, b));
    });
    let imagemagick = imagemagick().map(|bin| best_of(n, || imagemagick_folders(bin, a, b, names)));
    let pixelmatch = pixelmatch().map(|(script, modules)| {
        let j = pixelmatch_folders(&script, &modules, a, b);
        let agree = counts
            .iter()
            .filter(|(name, c)| j["counts"][name].as_u64() == Some(*c))
            .count();
        println!(
            "{label}: pixelmatch's counts and wmr's agree on {agree} of {} pairs",
            counts.len()
        );
        assert_eq!(agree, counts.len(), "wmr counts what pixelmatch counts");
        best_of(n, || {
            std::hint::black_box(pixelmatch_folders(&script, &modules, a, b));
        })
    });
    Row {
        wmr,
        imagemagick,
        pixelmatch,
    }
}

fn report(label: &str, pairs: usize, r: &Row) {
    let per = |t: f64| 1000.0 * t / pairs as f64;
    println!(
        "{label} ({pairs} pairs): wmr compare {:.2} s ({:.1} ms a pair)",
        r.wmr,
        per(r.wmr)
    );
    for (name, t) in [("ImageMagick", r.imagemagick), ("pixelmatch", r.pixelmatch)] {
        match t {
            Some(t) => println!(
                "  {name}: {t:.2} s ({:.1} ms a pair): wmr is {:.1}x faster",
                per(t),
                t / r.wmr
            ),
            None => println!("  {name}: not installed, skipped"),
        }
    }
    let fastest = [r.imagemagick, r.pixelmatch]
        .into_iter()
        .flatten()
        .fold(f64::MAX, f64::min);
    if fastest < f64::MAX {
        println!(
            "  against the faster anchor: {:.1}x (target: at least 5x)",
            fastest / r.wmr
        );
    }
}

fn main() {
    let source = builtin::find(SCENE).expect("the built-in scene").source;
    assert!(source.contains(SPEEDS), "the scene's wheel speeds");
    let tmp = tempfile::tempdir().unwrap();
    let t = Instant::now();
    let a = render(source, &tmp.path().join("a"));
    let b = render(
        &source.replace(SPEEDS, SPEEDS_1_PERCENT_FASTER),
        &tmp.path().join("b"),
    );
    let names = pngs(&a);
    let same = tmp.path().join("same");
    std::fs::create_dir_all(&same).unwrap();
    for n in &names {
        std::fs::copy(a.join(n), same.join(n)).unwrap();
    }
    println!(
        "scene: {} frames of 800 x 800 rendered twice in {:.1} s ({} workers)",
        names.len(),
        t.elapsed().as_secs_f64(),
        wmr_app::compare::parallel::workers()
    );
    if imagemagick().is_none() {
        println!("ImageMagick's compare not found (apt-get install imagemagick): skipped");
    }
    if pixelmatch().is_none() {
        println!(
            "node with pixelmatch and pngjs not found (npm ci in benches/baselines, or set \
             WMR_BENCH_NODE_MODULES): skipped"
        );
    }
    let differing = time_pair("differing", &a, &b, &names, 1);
    let identical = time_pair("identical", &a, &same, &names, 0);
    report("differing", names.len(), &differing);
    report("identical", names.len(), &identical);
}
