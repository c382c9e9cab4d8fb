//! Monte Carlo noise (`[noise]`): the CPU path against closed forms and an independent Monte
//! Carlo written here, determinism, the encoder odometry's quantisation bound, the GPU pass and
//! hash against the CPU's (lavapipe), the frames' cloud and ellipse read back as pixels, the
//! `summary.json` entry and the refusals of bad `[noise]` tables.

use crate::common;
use crate::common::gpu_tests::GpuTest;

use rand::{Rng, SeedableRng, rngs::StdRng};
use wmr_app::kinematics::monte_carlo::{
    Accumulator, MonteCarloRun, NoiseModel, run_cpu, run_sample, w_columns,
};
use wmr_app::kinematics::noise::{noise_key, pcg4d, standard_normal};
use wmr_app::kinematics::{Integrator, Pose, Robot, Run, SegmentInput, SegmentPlan, Simulation};
use wmr_app::render::GpuContext;
use wmr_app::scenario::Scenario;

/// The case: a = 0.1 m, d = 0.2 m, dt = 0.01 s, K = 1000 steps, both wheels at 5 rad/s
/// (u = 0.5 m/s) along +x.
const A: f64 = 0.1;
const D: f64 = 0.2;
const DT: f64 = 0.01;
const K: usize = 1000;
const SIGMA: f64 = 0.5;
const OMEGA: f64 = 5.0;
/// Samples for the statistical checks: the relative standard deviation of a sample variance
/// is sqrt(2 / (N - 1)) = 1.58 % (normal approximation of the chi-square, excellent at this N).
const N: usize = 8000;

fn straight(steps: usize) -> Simulation {
    Simulation {
        name: "straight".into(),
        robot: Robot::differential(A, D).unwrap(),
        dt: DT,
        integrator: Integrator::Euler,
        initial_pose: Pose::default(),
        segments: vec![SegmentPlan {
            label: None,
            steps,
            input: SegmentInput::WheelSpeeds(vec![OMEGA, OMEGA]),
            steering: Default::default(),
        }],
    }
}

fn noise(samples: usize, sigma: f64, ticks: Option<u32>, seed: u32) -> NoiseModel {
    NoiseModel {
        wheel_speed_std: sigma,
        encoder_ticks_per_rev: ticks,
        samples,
        seed,
    }
}

/// Statistics at every `every`-th row and the last, with `cloud` samples kept.
fn monte_carlo(sim: &Simulation, noise: &NoiseModel, threads: usize) -> (Run, MonteCarloRun) {
    let run = sim.run().unwrap();
    let rows: Vec<usize> = (0..run.trajectory.len()).step_by(50).collect();
    let nominal: Vec<Pose> = rows.iter().map(|&r| run.trajectory.pose[r]).collect();
    let end = *run.trajectory.pose.last().unwrap();
    let acc = Accumulator::new(rows, &nominal, end, 20, noise.encoder_ticks_per_rev);
    let mc = run_cpu(sim, noise, acc, threads).unwrap();
    (run, mc)
}

#[test]
fn heading_variance_is_the_closed_form_exactly_and_in_the_sample() {
    let sim = straight(K);
    let nz = noise(N, SIGMA, None, 11);
    // Exactly, through the noise model: psi_K = dt a / (2d) sigma sum_k (z_right - z_left).
    let w = w_columns(&sim);
    let one = run_sample(&sim, &nz, &w, 3, &[K]).unwrap();
    let sum: f64 = (0..K as u32)
        .map(|k| standard_normal(noise_key(11, 3, k, 1)) - standard_normal(noise_key(11, 3, k, 0)))
        .sum();
    let expected = DT * A / (2.0 * D) * SIGMA * sum;
    assert!(
        (one.end.psi - expected).abs() < 1e-12,
        "{} vs {expected}",
        one.end.psi
    );
    // In the sample: var(psi) = K dt^2 a^2 sigma^2 / (2 d^2) = 3.125e-3 rad^2; the sample
    // variance of N normals is within 4 standard deviations (4 sqrt(2 / (N - 1)) = 6.3 %).
    let (_, mc) = monte_carlo(&sim, &nz, 2);
    let exact = K as f64 * DT * DT * A * A * SIGMA * SIGMA / (2.0 * D * D);
    assert!((exact - 3.125e-3).abs() < 1e-15);
    let rel = (mc.final_cov[2][2] - exact) / exact;
    let bound = 4.0 * (2.0 / (N as f64 - 1.0)).sqrt();
    assert!(
        rel.abs() < bound,
        "var(psi) {} vs {exact}: {rel:+.4}",
        mc.final_cov[2][2]
    );
    // The mean heading is 0 to within 4 standard errors.
    assert!(mc.final_mean[2].abs() < 4.0 * (exact / N as f64).sqrt());
}

/// The same Euler loop, written out with rand's StdRng and its own Box-Muller: the final
/// poses of `n` samples.
fn independent_monte_carlo(n: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut normal = move || {
        let u1: f64 = 1.0 - rng.random::<f64>();
        let u2: f64 = rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).sin()
    };
    (0..n)
        .map(|_| {
            let (mut x, mut y, mut psi) = (0.0f64, 0.0f64, 0.0f64);
            for _ in 0..K {
                let (wl, wr) = (OMEGA + SIGMA * normal(), OMEGA + SIGMA * normal());
                let u = A / 2.0 * (wl + wr);
                let r = A / (2.0 * D) * (wr - wl);
                x += DT * psi.cos() * u;
                y += DT * psi.sin() * u;
                psi += DT * r;
            }
            [x, y, psi]
        })
        .collect()
}

fn variance(v: &[[f64; 3]], i: usize) -> f64 {
    let n = v.len() as f64;
    let mean = v.iter().map(|p| p[i]).sum::<f64>() / n;
    v.iter().map(|p| (p[i] - mean).powi(2)).sum::<f64>() / (n - 1.0)
}

#[test]
fn position_variances_match_an_independent_monte_carlo_and_show_the_second_order_term() {
    let sim = straight(K);
    let (_, mc) = monte_carlo(&sim, &noise(N, SIGMA, None, 5), 2);
    let reference = independent_monte_carlo(N, 99);
    // Two independent estimates of one variance differ by 4 sqrt(4 / (N - 1)) = 9 % at most.
    let bound = 4.0 * (4.0 / (N as f64 - 1.0)).sqrt();
    for (i, name) in [(0, "x"), (1, "y"), (2, "psi")] {
        let (ours, theirs) = (mc.final_cov[i][i], variance(&reference, i));
        let rel = (ours - theirs) / theirs;
        assert!(
            rel.abs() < bound,
            "var({name}): {ours} vs {theirs} ({rel:+.4})"
        );
    }
    // First order, var(x) = K dt^2 a^2 sigma^2 / 2; the heading noise adds about 16 % (1.158
    // measured with 20,000 samples): both estimates sit well above 1 (5 standard deviations of
    // 1.58 % each side of 1.08).
    let first_order = K as f64 * DT * DT * A * A * SIGMA * SIGMA / 2.0;
    for (who, v) in [
        ("wmr", mc.final_cov[0][0]),
        ("independent", variance(&reference, 0)),
    ] {
        let ratio = v / first_order;
        assert!(
            ratio > 1.08 && ratio < 1.24,
            "{who}: var(x) / first order = {ratio}"
        );
    }
}

#[test]
fn without_noise_every_sample_is_the_nominal_run_even_under_a_controller() {
    for name in [
        "lecture10-spiral",
        "pucp-pursuit",
        "diff-waypoints",
        "pucp-profile",
    ] {
        let s = Scenario::from_path_or_builtin(name).unwrap();
        let sim = &s.simulation;
        let (run, mc) = monte_carlo(sim, &noise(3, 0.0, None, 0), 1);
        for (i, &r) in mc.rows.iter().enumerate() {
            let p = run.trajectory.pose[r];
            assert_eq!(mc.row_mean[i], [p.x, p.y, p.psi], "{name} row {r}");
        }
        let end = *run.trajectory.pose.last().unwrap();
        assert_eq!(mc.final_mean, [end.x, end.y, end.psi], "{name}");
        assert!(mc.final_cov.iter().flatten().all(|&c| c == 0.0), "{name}");
    }
}

#[test]
fn the_same_seed_gives_the_same_numbers_on_any_thread_count() {
    let s = Scenario::from_path_or_builtin("pucp-pursuit").unwrap();
    let nz = noise(37, 0.4, Some(360), 8);
    let (_, one) = monte_carlo(&s.simulation, &nz, 1);
    let (_, three) = monte_carlo(&s.simulation, &nz, 3);
    assert_eq!(one, three);
    let (_, other) = monte_carlo(&s.simulation, &noise(37, 0.4, Some(360), 9), 2);
    assert_ne!(one.final_mean, other.final_mean);
    assert_eq!(one.cloud_samples, 20);
    assert_eq!(one.cloud.len(), 20 * one.rows.len());
}

#[test]
fn encoder_odometry_is_within_one_tick_and_vanishes_with_fine_ticks() {
    // No noise, straight: both wheels see the same ticks, so the odometry's heading stays 0
    // and its distance is a times the whole ticks' angle: short of the truth by less than one
    // tick of wheel, a 2 pi / N.
    for ticks in [16u32, 100, 1024] {
        let (_, mc) = monte_carlo(&straight(K), &noise(2, 0.0, Some(ticks), 0), 1);
        let o = mc.odometry.unwrap();
        let bound = A * std::f64::consts::TAU / f64::from(ticks);
        assert!(o.position_error_mean_m < bound, "{ticks}: {o:?}");
        assert_eq!(o.heading_error_rms_rad, 0.0);
        // The closed form: x = a * (5 rad/s * 10 s) is 50 rad of wheel, floor(50 / tick) ticks.
        let tick = std::f64::consts::TAU / f64::from(ticks);
        let exact = A * (50.0 - (50.0 / tick).floor() * tick);
        assert!(
            (o.position_error_mean_m - exact).abs() < 1e-9,
            "{ticks}: {o:?} vs {exact}"
        );
    }
    // With noise on a turning run, coarse ticks leave centimetres and fine ticks nothing.
    let s = Scenario::from_path_or_builtin("lecture10-spiral").unwrap();
    let err = |ticks| {
        let (_, mc) = monte_carlo(&s.simulation, &noise(8, 0.2, Some(ticks), 2), 2);
        mc.odometry.unwrap().position_error_rms_m
    };
    let (coarse, fine) = (err(32), err(1 << 22));
    assert!(coarse > 1e-3, "coarse {coarse}");
    assert!(fine < 1e-5, "fine {fine}");
}

fn the_wgsl_hash_is_the_rust_hash_bit_for_bit(ctx: GpuContext) {
    let mut keys: Vec<[u32; 4]> = (0..4096u32)
        .map(|i| noise_key(i.wrapping_mul(2_654_435_761), i / 3, i * 7, i % 4))
        .collect();
    keys.extend([[0; 4], [u32::MAX; 4], [1, 0, 0, 0], [0, 0, 0, 1]]);
    let gpu = wmr_app::render::monte_carlo::hash_gpu(&ctx, &keys).unwrap();
    let cpu: Vec<[u32; 4]> = keys.iter().map(|&k| pcg4d(k)).collect();
    assert_eq!(gpu, cpu);
}

fn the_compute_pass_agrees_with_the_cpu_path(ctx: GpuContext) {
    let sim = straight(K);
    let nz = noise(4000, SIGMA, None, 3);
    assert!(wmr_app::render::monte_carlo::covers(&sim, &nz).is_ok());
    let run = sim.run().unwrap();
    let rows: Vec<usize> = (0..run.trajectory.len()).step_by(100).collect();
    let nominal: Vec<Pose> = rows.iter().map(|&r| run.trajectory.pose[r]).collect();
    let end = *run.trajectory.pose.last().unwrap();
    let acc = || Accumulator::new(rows.clone(), &nominal, end, 10, None);
    let cpu = run_cpu(&sim, &nz, acc(), 2).unwrap();
    let gpu = wmr_app::render::monte_carlo::run_gpu(&ctx, &sim, &nz, acc()).unwrap();
    assert_eq!(gpu.samples, 4000);
    // Independent samples of n = 4000 would put the means within 4 sqrt(2 var / n) and the
    // variances within 4 sqrt(4 / (n - 1)) = 12.6 % of each other; the two paths draw the
    // same numbers, so they agree far closer, to f32's round-off over 1000 steps.
    for i in 0..3 {
        let v = cpu.final_cov[i][i];
        let mean_bound = 4.0 * (2.0 * v / 4000.0).sqrt();
        let dm = (gpu.final_mean[i] - cpu.final_mean[i]).abs();
        assert!(dm < mean_bound, "mean {i}: {dm} vs {mean_bound}");
        assert!(dm < 1e-4, "mean {i}: f32 round-off {dm}");
        let rel = (gpu.final_cov[i][i] - v) / v;
        assert!(rel.abs() < 4.0 * (4.0f64 / 3999.0).sqrt(), "var {i}: {rel}");
        assert!(rel.abs() < 1e-2, "var {i}: f32 round-off {rel}");
    }
    for (g, c) in gpu.cloud.iter().zip(&cpu.cloud) {
        assert!((g[0] - c[0]).abs() < 1e-3 && (g[1] - c[1]).abs() < 1e-3);
    }
}

#[test]
fn frames_draw_the_cloud_around_the_mean_and_the_ellipse() {
    use wmr_app::view::monte_carlo::{CLOUD_COLOR, ELLIPSE_COLOR};
    let s = Scenario::from_path_or_builtin("lecture10-noisy").unwrap();
    let sim = &s.simulation;
    let run = sim.run().unwrap();
    let plan = wmr_app::view::FramePlan::new(sim, &run, &s.render);
    let rows = wmr_app::run::monte_carlo::statistics_rows(run.trajectory.len(), Some(&plan.rows));
    let nz = s.noise.clone().unwrap();
    let acc = wmr_app::run::monte_carlo::accumulator(&run, rows, true, &nz);
    let mc = run_cpu(sim, &nz, acc, 2).unwrap();
    let frame = plan.rows.len() - 1;
    let plain = wmr_app::raster::frames::render_frame_whole(&plan, &run.trajectory, frame).unwrap();
    let plan = wmr_app::view::FramePlan::with_monte_carlo(sim, &run, &s.render, &mc);
    let img = wmr_app::raster::frames::render_frame_whole(&plan, &run.trajectory, frame).unwrap();
    let rgb = |c: [f32; 4]| c.map(|v| (v * 255.0).round() as u8);
    let (cloud, ellipse) = (rgb(CLOUD_COLOR), rgb(ELLIPSE_COLOR));
    let near = |p: &image::Rgba<u8>, c: [u8; 4]| (0..3).all(|i| p.0[i].abs_diff(c[i]) <= 8);
    let count = |img: &image::RgbaImage, c, around: Option<([f32; 2], f32)>| {
        img.enumerate_pixels()
            .filter(|(x, y, p)| {
                near(p, c)
                    && around.is_none_or(|(m, r)| (*x as f32 - m[0]).hypot(*y as f32 - m[1]) <= r)
            })
            .count()
    };
    // The cloud's dots lie about the samples' mean position (within the ellipse's reach).
    let i = mc.rows.binary_search(&plan.rows[frame]).unwrap();
    let mean = plan.axes.to_px(mc.row_mean[i][0], mc.row_mean[i][1]);
    let sd = mc.row_cov[i][0][0].max(mc.row_cov[i][1][1]).sqrt();
    let reach = (3.0 * sd * plan.axes.px_per_unit().0) as f32;
    let inside = count(&img, cloud, Some((mean, reach)));
    assert!(inside > 200, "cloud pixels near the mean: {inside}");
    assert!(count(&img, ellipse, None) > 200, "ellipse pixels");
    assert_eq!(count(&plain, cloud, None), 0, "no cloud without samples");
    assert_eq!(
        count(&plain, ellipse, None),
        0,
        "no ellipse without samples"
    );
}

#[test]
fn summary_json_has_the_monte_carlo_entry_only_with_noise() {
    let dir = tempfile::tempdir().unwrap();
    let opts = |name: &str| wmr_app::run::RunOptions {
        scenarios: vec![name.into()],
        out: Some(dir.path().join(name)),
        frames: false,
        plots: false,
        ..Default::default()
    };
    let read = |name: &str| -> serde_json::Value {
        wmr_app::run::run(&opts(name)).unwrap();
        let text = std::fs::read_to_string(dir.path().join(name).join("summary.json")).unwrap();
        serde_json::from_str(&text).unwrap()
    };
    let noisy = read("lecture10-noisy");
    let mc = &noisy["monte_carlo"];
    assert_eq!(mc["samples"], 500);
    assert_eq!(mc["computed_on"], "cpu");
    assert_eq!(mc["final_pose_mean"].as_array().unwrap().len(), 3);
    let cov = mc["final_pose_cov"].as_array().unwrap();
    assert_eq!(cov.len(), 3);
    for (i, row) in cov.iter().enumerate() {
        let row = row.as_array().unwrap();
        assert_eq!(row.len(), 3);
        for (j, v) in row.iter().enumerate() {
            assert_eq!(v, &cov[j][i], "symmetric");
        }
        assert!(row[i].as_f64().unwrap() > 0.0);
    }
    assert!(read("lecture10-spiral").get("monte_carlo").is_none());
}

#[test]
fn bad_noise_tables_name_the_key() {
    let base = |noise: &str, robot: &str| {
        format!(
            "[robot]\n{robot}\n[sim]\ndt = 0.1\n[[segment]]\nduration = 1.0\nwheel_speeds = [1.0, 1.0]\n[noise]\n{noise}\n"
        )
    };
    let diff = "kind = \"differential\"\nwheel_radius = 0.1\nhalf_track = 0.2";
    let cases = [
        (
            "wheel_speed_std = -1.0\nsamples = 10",
            "noise.wheel_speed_std",
        ),
        (
            "wheel_speed_std = nan\nsamples = 10",
            "noise.wheel_speed_std",
        ),
        ("wheel_speed_std = 0.1\nsamples = 0", "noise.samples"),
        ("wheel_speed_std = 0.1\nsamples = 100001", "noise.samples"),
        (
            "wheel_speed_std = 0.1\nsamples = 10\nseed = -1",
            "noise.seed",
        ),
        (
            "wheel_speed_std = 0.1\nsamples = 10\nencoder_ticks_per_rev = 0",
            "noise.encoder_ticks_per_rev",
        ),
        ("wheel_speed_std = 0.1\nsamples = 10\nsigma = 1", "sigma"),
    ];
    for (noise, key) in cases {
        let e = Scenario::parse(&base(noise, diff), "bad.toml", "bad").unwrap_err();
        let text = e.to_string();
        assert!(
            text.contains(key) && text.contains("bad.toml:"),
            "{noise}: {text}"
        );
    }
    // Too much work, refused before anything runs: 100,000 samples of 50,000 steps.
    let long = "[robot]\nkind = \"differential\"\nwheel_radius = 0.1\nhalf_track = 0.2\n[sim]\ndt = 0.001\n[[segment]]\nduration = 50.0\nwheel_speeds = [1.0, 1.0]\n[noise]\nwheel_speed_std = 0.1\nsamples = 100000\n";
    let e = Scenario::parse(long, "long.toml", "long")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("noise.samples") && e.contains("sample-steps"),
        "{e}"
    );
    // A robot without wheels cannot have noisy wheels.
    let body = "[robot]\nkind = \"body\"\n[sim]\ndt = 0.1\n[[segment]]\nduration = 1.0\nbody_velocity = [1.0, 0.0, 0.0]\n[noise]\nwheel_speed_std = 0.1\nsamples = 10\n";
    let e = Scenario::parse(body, "body.toml", "body")
        .unwrap_err()
        .to_string();
    assert!(e.contains("`noise`") || e.contains("noise"), "{e}");
    // Through the binary: exit 2 and the key on stderr.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, base("wheel_speed_std = 0.1\nsamples = 0", diff)).unwrap();
    let out = common::wmr_within(
        dir.path(),
        &["run", "bad.toml", "--no-render"],
        std::time::Duration::from_secs(60),
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("noise.samples"), "{err}");
}

fn the_gpu_redraw_box_covers_the_cloud(ctx: GpuContext) {
    use wmr_app::render::frames::{Redraw, render_frames};
    let mut s = Scenario::from_path_or_builtin("lecture10-noisy").unwrap();
    (s.render.width, s.render.height, s.render.stride) = (400, 400, 20);
    let sim = &s.simulation;
    let run = sim.run().unwrap();
    let plan = wmr_app::view::FramePlan::new(sim, &run, &s.render);
    let rows = wmr_app::run::monte_carlo::statistics_rows(run.trajectory.len(), Some(&plan.rows));
    let nz = s.noise.clone().unwrap();
    let acc = wmr_app::run::monte_carlo::accumulator(&run, rows, true, &nz);
    let mc = wmr_app::render::monte_carlo::run_gpu(&ctx, sim, &nz, acc).unwrap();
    let plan = wmr_app::view::FramePlan::with_monte_carlo(sim, &run, &s.render, &mc);
    let frames = |redraw| {
        let mut out = Vec::new();
        let sink = wmr_app::renderer::PushFn::new(|_, img| {
            out.push(img);
            Ok(())
        });
        render_frames(&ctx, &plan, &run.trajectory, redraw, &sink)
            .unwrap_or_else(|_| panic!("render failed"));
        out
    };
    let (changed, whole) = (frames(Redraw::Changed), frames(Redraw::Whole));
    // As tests/it/render.rs allows: a handful of edge pixels off by part of a sample, no stale
    // dots (a dot left behind differs by far more than 80 levels over several pixels).
    for (i, (a, b)) in changed.iter().zip(&whole).enumerate() {
        let diff = |p: &image::Rgba<u8>, q: &image::Rgba<u8>| {
            p.0.iter()
                .zip(&q.0)
                .map(|(x, y)| x.abs_diff(*y))
                .max()
                .unwrap_or(0)
        };
        let differing = a
            .pixels()
            .zip(b.pixels())
            .filter(|(p, q)| diff(p, q) > 0)
            .count();
        let max = a
            .pixels()
            .zip(b.pixels())
            .map(|(p, q)| diff(p, q))
            .max()
            .unwrap_or(0);
        assert!(
            differing <= 4 && max <= 80,
            "frame {i}: {differing} pixels, up to {max}"
        );
    }
}

/// The tests of this module that need an adapter (the `gpu` target runs them).
pub(crate) const GPU: &[GpuTest] = &[
    GpuTest::new(
        "the_wgsl_hash_is_the_rust_hash_bit_for_bit",
        the_wgsl_hash_is_the_rust_hash_bit_for_bit,
    ),
    GpuTest::new(
        "the_compute_pass_agrees_with_the_cpu_path",
        the_compute_pass_agrees_with_the_cpu_path,
    ),
    GpuTest::new(
        "the_gpu_redraw_box_covers_the_cloud",
        the_gpu_redraw_box_covers_the_cloud,
    ),
];
