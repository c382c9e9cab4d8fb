//! Monte Carlo throughput: samples x steps per second of the straight run (a = 0.1 m,
//! d = 0.2 m, dt = 0.01 s, 1000 steps, sigma = 0.5 rad/s) on the CPU path (f64, every core)
//! and on the GPU compute pass (f32; lavapipe where there is no hardware GPU), statistics at
//! 101 rows folded in both. Prints both rates and their ratio. Run with
//! `cargo bench --bench monte_carlo` (`-- SAMPLES` for another sample count; default 20,000).

use std::time::Instant;

use wmr_app::kinematics::monte_carlo::{Accumulator, NoiseModel, run_cpu};
use wmr_app::kinematics::{Integrator, Pose, Robot, SegmentInput, SegmentPlan, Simulation};
use wmr_app::render::GpuContext;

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
    let samples: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(20_000);
    let steps = 1000;
    let sim = Simulation {
        name: "straight".into(),
        robot: Robot::differential(0.1, 0.2).unwrap(),
        dt: 0.01,
        integrator: Integrator::Euler,
        initial_pose: Pose::default(),
        segments: vec![SegmentPlan {
            label: None,
            steps,
            input: SegmentInput::WheelSpeeds(vec![5.0, 5.0]),
            steering: Default::default(),
        }],
    };
    let noise = NoiseModel {
        wheel_speed_std: 0.5,
        encoder_ticks_per_rev: None,
        samples,
        seed: 1,
    };
    let run = sim.run().unwrap();
    let rows: Vec<usize> = (0..=steps).step_by(10).collect();
    let nominal: Vec<Pose> = rows.iter().map(|&r| run.trajectory.pose[r]).collect();
    let end = *run.trajectory.pose.last().unwrap();
    let acc = || Accumulator::new(rows.clone(), &nominal, end, 0, None);
    let work = (samples * steps) as f64;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cpu = best_of(3, || {
        run_cpu(&sim, &noise, acc(), threads).unwrap();
    });
    println!(
        "cpu ({threads} threads, f64): {samples} samples x {steps} steps in {cpu:.3} s = {:.3e} sample-steps/s",
        work / cpu
    );
    match GpuContext::new() {
        Ok(ctx) => {
            // Once to compile the pipeline, then timed.
            wmr_app::render::monte_carlo::run_gpu(&ctx, &sim, &noise, acc()).unwrap();
            let gpu = best_of(3, || {
                wmr_app::render::monte_carlo::run_gpu(&ctx, &sim, &noise, acc()).unwrap();
            });
            println!(
                "gpu ({}, f32): {samples} samples x {steps} steps in {gpu:.3} s = {:.3e} sample-steps/s ({:.2}x the cpu)",
                ctx.adapter_description(),
                work / gpu,
                cpu / gpu
            );
        }
        Err(e) => println!("gpu: skipped ({e})"),
    }
}
