//! Monte Carlo runs of a simulation with noisy wheels: the CPU path (f64, on all cores) and the
//! statistics every path folds its samples into.
//!
//! The noise model: sample s is the simulation run again with every wheel's commanded speed
//! perturbed by sigma z, z a standard normal drawn per wheel per step from
//! [`super::noise::standard_normal`] keyed by (seed, s, step, wheel) and held over the step; the
//! body twist moves by W (sigma z). Controllers step per sample, on the sample's own pose. With
//! encoder ticks, an odometry integrates each wheel's angle quantised to whole ticks through the
//! nominal W (the same integrator) from the same start, and its final error against the
//! sample's true pose is reported.
//!
//! Only statistics are kept: at chosen trajectory rows the mean and covariance of the samples'
//! poses, and the (x, y) of the first few samples (the cloud the frames draw); a sample that
//! ends before a row (a controller reached its goal) is held at its end. Samples are folded in
//! sample order, so the numbers are the same for any thread count.

use super::input::SegmentInput;
use super::noise::{noise_key, standard_normal};
use super::simulate::{RunError, Simulation};
use super::{Pose, Twist, wrap_angle};

/// Most samples a `[noise]` table may ask for.
pub const MAX_SAMPLES: usize = 100_000;
/// Most samples x steps one Monte Carlo run may take (about a minute on two cores).
pub const MAX_SAMPLE_STEPS: u64 = 2_000_000_000;
/// Bytes of sample poses held at once while a wave of samples is folded.
const WAVE_BYTES: usize = 64 << 20;

/// The noise of a scenario's `[noise]` table, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct NoiseModel {
    /// Standard deviation of each wheel's speed noise, rad/s.
    pub wheel_speed_std: f64,
    /// Encoder resolution an odometry sees, ticks per wheel revolution.
    pub encoder_ticks_per_rev: Option<u32>,
    pub samples: usize,
    pub seed: u32,
}

/// Why a simulation cannot take wheel noise, if it cannot: the noise perturbs wheel speeds
/// through a fixed W, so the robot needs wheels that do not turn about a vertical axis.
pub fn unsupported(sim: &Simulation) -> Option<&'static str> {
    let Some(model) = sim.robot.wheels.as_ref() else {
        return Some("the robot has no wheels whose speeds could be noisy");
    };
    if model.is_steered() {
        return Some(
            "robots with steerable or castor wheels are not covered (W changes with the steering angles)",
        );
    }
    if sim
        .segments
        .iter()
        .any(|s| matches!(s.input, SegmentInput::Steered(_)))
    {
        return Some("steered inputs (car, synchro) are not covered");
    }
    None
}

/// W's columns: the twist one rad/s of each wheel adds.
pub fn w_columns(sim: &Simulation) -> Vec<[f64; 3]> {
    sim.robot.wheels.as_ref().map_or_else(Vec::new, |m| {
        (0..m.len())
            .map(|i| [m.w[(0, i)], m.w[(1, i)], m.w[(2, i)]])
            .collect()
    })
}

/// One sample's poses at the statistics' rows, its final pose and its odometry's.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleOutcome {
    pub at_rows: Vec<Pose>,
    pub end: Pose,
    pub odometry_end: Option<Pose>,
}

/// Where each piece of a segment's command comes from within one sample.
enum Source {
    Constant(super::input::Command),
    Controlled(Box<dyn super::input::Controller>),
}

/// The encoder-tick odometry of one sample.
struct Odometry {
    tick: f64,
    angle: Vec<f64>,
    ticks: Vec<f64>,
    pose: Pose,
}

/// Runs sample `sample` of `sim` under `noise`, recording its pose after each step in `rows`
/// (sorted, distinct trajectory rows); rows past the sample's end hold its end pose.
pub fn run_sample(
    sim: &Simulation,
    noise: &NoiseModel,
    w: &[[f64; 3]],
    sample: u32,
    rows: &[usize],
) -> Result<SampleOutcome, RunError> {
    let (dt, robot) = (sim.dt, &sim.robot);
    let mut pose = sim.initial_pose;
    let mut at_rows = Vec::with_capacity(rows.len());
    let mut next = rows.iter().peekable();
    let mut record = |step: usize, pose: Pose, at_rows: &mut Vec<Pose>| {
        while next.next_if(|&&r| r == step).is_some() {
            at_rows.push(pose);
        }
    };
    record(0, pose, &mut at_rows);
    let mut odometry = noise.encoder_ticks_per_rev.map(|n| Odometry {
        tick: std::f64::consts::TAU / f64::from(n),
        angle: vec![0.0; w.len()],
        ticks: vec![0.0; w.len()],
        pose,
    });
    let mut omega = vec![0.0; w.len()];
    let mut step = 0usize;
    for (index, seg) in sim.segments.iter().enumerate() {
        let mut source = match (&seg.input, seg.input.constant(robot)) {
            (_, Some(c)) => Source::Constant(c),
            (SegmentInput::Controlled(c), None) => Source::Controlled(c.clone()),
            _ => unreachable!("unsupported() refuses steered inputs"),
        };
        for k in 0..seg.steps {
            let owned;
            let command = match &mut source {
                Source::Constant(c) => &*c,
                Source::Controlled(ctl) => {
                    let s = ctl.step(k as f64 * dt, dt, pose, robot).map_err(|error| {
                        RunError::Control {
                            segment: index + 1,
                            t: step as f64 * dt,
                            error,
                        }
                    })?;
                    if s.done {
                        break;
                    }
                    owned = s.command;
                    &owned
                }
            };
            let mut twist = command.twist;
            for (i, col) in w.iter().enumerate() {
                let z = noise.wheel_speed_std
                    * standard_normal(noise_key(noise.seed, sample, step as u32, i as u32));
                omega[i] = command.wheel_speeds.get(i).copied().unwrap_or(0.0) + z;
                twist.u += col[0] * z;
                twist.v += col[1] * z;
                twist.r += col[2] * z;
            }
            if let Some(o) = odometry.as_mut() {
                o.advance(w, &omega, dt, sim);
            }
            pose = sim.integrator.step(pose, twist, dt);
            step += 1;
            if !pose.is_finite() {
                return Err(RunError::NonFinitePose {
                    t: (step - 1) as f64 * dt,
                    step,
                });
            }
            record(step, pose, &mut at_rows);
        }
    }
    at_rows.resize(rows.len(), pose);
    Ok(SampleOutcome {
        at_rows,
        end: pose,
        odometry_end: odometry.map(|o| o.pose),
    })
}

impl Odometry {
    /// Turns the wheels by `omega` over one step and dead-reckons the whole ticks they passed.
    fn advance(&mut self, w: &[[f64; 3]], omega: &[f64], dt: f64, sim: &Simulation) {
        let mut twist = Twist::default();
        for (i, col) in w.iter().enumerate() {
            self.angle[i] += omega[i] * dt;
            let ticks = (self.angle[i] / self.tick).floor();
            let turned = (ticks - self.ticks[i]) * self.tick / dt;
            self.ticks[i] = ticks;
            twist.u += col[0] * turned;
            twist.v += col[1] * turned;
            twist.r += col[2] * turned;
        }
        self.pose = sim.integrator.step(self.pose, twist, dt);
    }
}

/// Sums of one row's sample poses, taken about the nominal pose there (for round-off).
#[derive(Clone, Debug)]
struct Moments {
    about: [f64; 3],
    sum: [f64; 3],
    sum_sq: [[f64; 3]; 3],
}

impl Moments {
    fn new(about: Pose) -> Self {
        Self {
            about: [about.x, about.y, about.psi],
            sum: [0.0; 3],
            sum_sq: [[0.0; 3]; 3],
        }
    }

    fn add(&mut self, p: Pose) {
        let d = [
            p.x - self.about[0],
            p.y - self.about[1],
            p.psi - self.about[2],
        ];
        for i in 0..3 {
            self.sum[i] += d[i];
            for j in 0..3 {
                self.sum_sq[i][j] += d[i] * d[j];
            }
        }
    }

    /// The mean and the sample covariance (n - 1 in the denominator; zero for one sample).
    fn finish(&self, n: usize) -> ([f64; 3], [[f64; 3]; 3]) {
        let nf = n.max(1) as f64;
        let mean = std::array::from_fn(|i| self.about[i] + self.sum[i] / nf);
        let cov = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                if n < 2 {
                    0.0
                } else {
                    (self.sum_sq[i][j] - self.sum[i] * self.sum[j] / nf) / (nf - 1.0)
                }
            })
        });
        (mean, cov)
    }
}

/// The odometry's final error over the samples.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct OdometryError {
    pub encoder_ticks_per_rev: u32,
    /// Distance between the odometry's and the true final position, m.
    pub position_error_mean_m: f64,
    pub position_error_rms_m: f64,
    /// The odometry's final heading minus the true one, wrapped, rad.
    pub heading_error_mean_rad: f64,
    pub heading_error_rms_rad: f64,
}

/// What the samples come to.
#[derive(Clone, Debug, PartialEq)]
pub struct MonteCarloRun {
    pub samples: usize,
    /// The trajectory rows the per-row statistics and the cloud are at.
    pub rows: Vec<usize>,
    pub row_mean: Vec<[f64; 3]>,
    pub row_cov: Vec<[[f64; 3]; 3]>,
    /// Statistics of each sample's own final pose.
    pub final_mean: [f64; 3],
    pub final_cov: [[f64; 3]; 3],
    /// (x, y) of the first `cloud_samples` samples at each row, row after row.
    pub cloud: Vec<[f64; 2]>,
    pub cloud_samples: usize,
    pub odometry: Option<OdometryError>,
}

impl MonteCarloRun {
    /// The cloud at row index `i` (of [`MonteCarloRun::rows`]).
    pub fn cloud_at(&self, i: usize) -> &[[f64; 2]] {
        &self.cloud[i * self.cloud_samples..(i + 1) * self.cloud_samples]
    }
}

/// Folds samples, in sample order, into a [`MonteCarloRun`]; every path (CPU or GPU) feeds one.
pub struct Accumulator {
    rows: Vec<usize>,
    per_row: Vec<Moments>,
    end: Moments,
    cloud_samples: usize,
    cloud: Vec<Vec<[f64; 2]>>,
    odometry: Option<(u32, [f64; 4])>,
    count: usize,
}

impl Accumulator {
    /// For statistics at `rows`, shifted by the nominal poses there (`nominal[i]` at `rows[i]`,
    /// `nominal_end` the nominal run's end), keeping `cloud_samples` samples' positions.
    pub fn new(
        rows: Vec<usize>,
        nominal: &[Pose],
        nominal_end: Pose,
        cloud_samples: usize,
        ticks: Option<u32>,
    ) -> Self {
        Self {
            per_row: nominal.iter().map(|&p| Moments::new(p)).collect(),
            cloud: vec![Vec::with_capacity(cloud_samples); rows.len()],
            rows,
            end: Moments::new(nominal_end),
            cloud_samples,
            odometry: ticks.map(|t| (t, [0.0; 4])),
            count: 0,
        }
    }

    /// The trajectory rows the statistics are kept at.
    pub fn rows(&self) -> &[usize] {
        &self.rows
    }

    /// Adds the next sample.
    pub fn add(&mut self, s: &SampleOutcome) {
        for ((m, cloud), p) in self.per_row.iter_mut().zip(&mut self.cloud).zip(&s.at_rows) {
            m.add(*p);
            if self.count < self.cloud_samples {
                cloud.push([p.x, p.y]);
            }
        }
        self.end.add(s.end);
        if let (Some((_, sums)), Some(o)) = (self.odometry.as_mut(), s.odometry_end) {
            let dist = (o.x - s.end.x).hypot(o.y - s.end.y);
            let heading = wrap_angle(o.psi - s.end.psi);
            sums[0] += dist;
            sums[1] += dist * dist;
            sums[2] += heading;
            sums[3] += heading * heading;
        }
        self.count += 1;
    }

    pub fn finish(self) -> MonteCarloRun {
        let n = self.count;
        let (row_mean, row_cov) = self.per_row.iter().map(|m| m.finish(n)).unzip();
        let (final_mean, final_cov) = self.end.finish(n);
        let nf = n.max(1) as f64;
        let cloud_samples = self.cloud_samples.min(n);
        MonteCarloRun {
            samples: n,
            rows: self.rows,
            row_mean,
            row_cov,
            final_mean,
            final_cov,
            cloud: self.cloud.into_iter().flatten().collect(),
            cloud_samples,
            odometry: self.odometry.map(|(ticks, s)| OdometryError {
                encoder_ticks_per_rev: ticks,
                position_error_mean_m: s[0] / nf,
                position_error_rms_m: (s[1] / nf).sqrt(),
                heading_error_mean_rad: s[2] / nf,
                heading_error_rms_rad: (s[3] / nf).sqrt(),
            }),
        }
    }
}

/// How many samples to hold at once, each with `rows` poses: at least one per thread.
pub fn wave_size(rows: usize, threads: usize) -> usize {
    let per_sample = (rows.max(1) * std::mem::size_of::<Pose>()).max(1);
    (WAVE_BYTES / per_sample).clamp(threads.max(1), 4096)
}

/// The CPU path: every sample on `threads` threads, folded in sample order into `acc`.
pub fn run_cpu(
    sim: &Simulation,
    noise: &NoiseModel,
    mut acc: Accumulator,
    threads: usize,
) -> Result<MonteCarloRun, RunError> {
    let w = w_columns(sim);
    let rows = acc.rows.clone();
    let threads = threads.max(1);
    let wave = wave_size(rows.len(), threads);
    // Controllers are `Send` but not `Sync`: each thread steps its own copy of the simulation.
    let mut copies: Vec<Simulation> = (0..threads).map(|_| sim.clone()).collect();
    let mut first = 0usize;
    while first < noise.samples {
        let count = wave.min(noise.samples - first);
        let mut slots: Vec<Option<Result<SampleOutcome, RunError>>> = Vec::new();
        slots.resize_with(count, || None);
        std::thread::scope(|s| {
            let workers: Vec<_> = copies
                .iter_mut()
                .take(count)
                .enumerate()
                .map(|(t, local)| {
                    let (w, rows) = (&w, &rows);
                    s.spawn(move || {
                        (t..count)
                            .step_by(threads)
                            .map(|j| (j, run_sample(local, noise, w, (first + j) as u32, rows)))
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            for worker in workers {
                let done = worker
                    .join()
                    .unwrap_or_else(|p| std::panic::resume_unwind(p));
                for (j, r) in done {
                    slots[j] = Some(r);
                }
            }
        });
        for slot in slots {
            acc.add(&slot.expect("every sample of the wave ran")?);
        }
        first += count;
    }
    Ok(acc.finish())
}
