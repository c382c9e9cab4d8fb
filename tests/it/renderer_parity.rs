//! Parity of the two renderers: the CPU and GPU golden images of every built-in scenario
//! (`tests/golden/cpu/` and `tests/golden/gpu/`, each checked against a fresh render by
//! `tests/it/golden.rs`) compared with `wmr compare`'s measures. The layout is shared, so only
//! rasterization differs: edge anti-aliasing (tiny-skia's analytic coverage against 4x MSAA),
//! and the GPU path's hexagon joins, which make a path of many short segments slightly
//! heavier. Prints one line per image (`cargo test --test it renderer_parity -- --nocapture`)
//! and fails when any image is further apart than the bounds below, which a missing layer, a
//! wrong colour or a shifted label exceeds.

use std::path::{Path, PathBuf};

use wmr_app::compare::{Tolerances, compare_images};

/// How to rewrite the references after an intended change to a renderer.
const UPDATE: &str = "if a renderer's change is intended, rewrite its references with \
                      `UPDATE_GOLDEN=1 cargo test --test it golden::cpu::` (CPU) or \
                      `UPDATE_GOLDEN=1 cargo test --test gpu golden::gpu::` (GPU)";

/// Largest FLIP mean between the renderers' images (measured: at most 0.031, on the
/// 240 x 240 frames of the densest paths).
const MAX_FLIP_MEAN: f64 = 0.045;
/// Largest share of pixels over pixelmatch's 0.1 threshold, anti-aliased edges not counted
/// (measured: at most 0.62 %).
const MAX_DIFF_RATIO: f64 = 0.015;

fn golden(renderer: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(renderer)
}

fn images(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "png") {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn cpu_and_gpu_images_look_alike_for_every_builtin_scenario() {
    let (cpu, gpu) = (golden("cpu"), golden("gpu"));
    let names = images(&cpu);
    assert_eq!(
        names,
        images(&gpu),
        "both renderers have the same golden set; {UPDATE}"
    );
    assert!(names.len() > 50, "{} images", names.len());
    let tol = Tolerances {
        flip_always: true,
        ..Tolerances::default()
    };
    let (mut worst_flip, mut worst_ratio) = (0.0f64, 0.0f64);
    let mut failures = Vec::new();
    for name in &names {
        let a = image::open(gpu.join(name)).unwrap().to_rgba8();
        let b = image::open(cpu.join(name)).unwrap().to_rgba8();
        let (r, _) = compare_images(&name.to_string_lossy(), &a, &b, &tol);
        let flip = r.flip_mean.expect("flip_always computes it");
        println!(
            "{:<60} FLIP mean {flip:.4}, {} px over threshold ({:.3} %), {} anti-aliased",
            name.display(),
            r.diff_pixels,
            100.0 * r.diff_ratio,
            r.aa_pixels
        );
        worst_flip = worst_flip.max(flip);
        worst_ratio = worst_ratio.max(r.diff_ratio);
        if flip > MAX_FLIP_MEAN || r.diff_ratio > MAX_DIFF_RATIO {
            failures.push(format!(
                "{}: FLIP mean {flip:.4}, {:.3} % of pixels",
                name.display(),
                100.0 * r.diff_ratio
            ));
        }
    }
    println!(
        "worst: FLIP mean {worst_flip:.4}, {:.3} % of pixels over threshold",
        100.0 * worst_ratio
    );
    assert!(
        failures.is_empty(),
        "renderers differ:\n{}\n{UPDATE}",
        failures.join("\n")
    );
}
