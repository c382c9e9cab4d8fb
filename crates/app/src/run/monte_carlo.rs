//! The Monte Carlo samples of a run with `[noise]`: which rows their statistics are kept at,
//! which path steps them (the GPU compute pass when the run draws with a GPU and the scenario
//! is one it covers, the CPU threads otherwise), and the `monte_carlo` entry of `summary.json`.

use crate::Error;
use crate::painter::Painter;
use wmr_draw::view::monte_carlo::MAX_CLOUD_DOTS;
use wmr_model::kinematics::monte_carlo::{Accumulator, MonteCarloRun, NoiseModel, run_cpu};
use wmr_model::kinematics::{Run, Simulation};
use wmr_model::scenario::Scenario;
use wmr_output::output::summary::MonteCarloJson;

/// A standard deviation to 4 significant digits (a spread is often well under a millimetre).
struct Sig(f64);

impl std::fmt::Display for Sig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        if v == 0.0 || !v.is_finite() {
            return write!(f, "{v}");
        }
        let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
        write!(f, "{v:.digits$}")
    }
}

/// Rows the spread plot has at most (besides the frames' rows).
const SPREAD_ROWS: usize = 1000;
/// Most cloud positions kept over all rows (16 bytes each: 64 MiB).
const CLOUD_BUDGET: usize = 1 << 22;

/// The samples' statistics and which path computed them.
pub struct MonteCarloOutcome {
    pub run: MonteCarloRun,
    /// "cpu" or "gpu".
    pub path: &'static str,
    /// Why the GPU run's samples were stepped on the CPU, for one terminal line.
    pub note: Option<String>,
}

impl MonteCarloOutcome {
    /// `summary.json`'s `monte_carlo` entry.
    pub fn json(&self, noise: &NoiseModel) -> MonteCarloJson {
        MonteCarloJson::new(&self.run, noise, self.path)
    }

    /// The terminal's line about the samples' final spread: the standard deviations of x, y
    /// (m) and psi (rad, and deg as the final pose line gives it) over the samples' end poses,
    /// `summary.json`'s `final_pose_std`.
    pub fn describe(&self) -> String {
        let sd = |i: usize| self.run.final_cov[i][i].max(0.0).sqrt();
        format!(
            "monte carlo: {} samples; final spread (std): x = {} m, y = {} m, psi = {} rad ({} deg)",
            self.run.samples,
            Sig(sd(0)),
            Sig(sd(1)),
            Sig(sd(2)),
            Sig(sd(2).to_degrees()),
        )
    }
}

/// The rows statistics are kept at: every frame row (when frames are drawn), up to
/// [`SPREAD_ROWS`] evenly spaced rows for the spread plot, and the last row.
pub fn statistics_rows(rows: usize, frame_rows: Option<&[usize]>) -> Vec<usize> {
    let last = rows.saturating_sub(1);
    let every = last.div_ceil(SPREAD_ROWS).max(1);
    let mut out: Vec<usize> = (0..=last).step_by(every).collect();
    out.push(last);
    out.extend(frame_rows.unwrap_or_default());
    out.sort_unstable();
    out.dedup();
    out
}

/// An accumulator for `sim`'s samples at `rows`, shifted by the nominal `run`.
pub fn accumulator(run: &Run, rows: Vec<usize>, cloud: bool, noise: &NoiseModel) -> Accumulator {
    let traj = &run.trajectory;
    let last = traj.len().saturating_sub(1);
    let nominal: Vec<_> = rows.iter().map(|&r| traj.pose[r.min(last)]).collect();
    let cloud_samples = if cloud {
        noise
            .samples
            .min(MAX_CLOUD_DOTS)
            .min(CLOUD_BUDGET / rows.len().max(1))
    } else {
        0
    };
    Accumulator::new(
        rows,
        &nominal,
        traj.pose[last],
        cloud_samples,
        noise.encoder_ticks_per_rev,
    )
}

/// Steps `scenario`'s samples, if it has `[noise]`: on the GPU when `painter` is one and the
/// scenario is one the compute pass covers, on the CPU otherwise. `frame_rows` are the rows the
/// frames draw (None when none are drawn).
pub fn run_monte_carlo(
    scenario: &Scenario,
    run: &Run,
    frame_rows: Option<&[usize]>,
    painter: Option<&Painter>,
) -> Result<Option<MonteCarloOutcome>, Error> {
    let Some(noise) = &scenario.noise else {
        return Ok(None);
    };
    let sim: &Simulation = &scenario.simulation;
    let rows = statistics_rows(run.trajectory.len(), frame_rows);
    // The cloud is kept with or without frames: `path.png` draws the last row's.
    let acc = accumulator(run, rows, true, noise);
    #[cfg(feature = "gpu")]
    let note = match painter.and_then(Painter::gpu) {
        None => None,
        Some(ctx) => match wmr_gpu::render::monte_carlo::covers(sim, noise) {
            Ok(()) => {
                let mc = wmr_gpu::render::monte_carlo::run_gpu(ctx, sim, noise, acc)?;
                return Ok(Some(MonteCarloOutcome {
                    run: mc,
                    path: "gpu",
                    note: None,
                }));
            }
            Err(why) => Some(format!(
                "note: [noise]: the {} samples are stepped on the CPU, not the GPU: {why}",
                noise.samples
            )),
        },
    };
    // Without the `gpu` feature there is no GPU to step them on.
    #[cfg(not(feature = "gpu"))]
    let (note, _) = (None, painter);
    let mc = run_cpu(sim, noise, acc, wmr_output::compare::parallel::workers())?;
    Ok(Some(MonteCarloOutcome {
        run: mc,
        path: "cpu",
        note,
    }))
}
