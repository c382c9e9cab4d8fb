//! `summary.json`: what the run was and what it did, in SI units named in every key.

use serde::Serialize;

use wmr_model::kinematics::robot::wheel_rad_s_to_rpm;
use wmr_model::kinematics::steer::rear_axle_turning_radius;
use wmr_model::kinematics::{Pose, Robot, Run, Simulation, Twist, WheelModel};

#[derive(Serialize)]
pub struct PoseJson {
    pub x_m: f64,
    pub y_m: f64,
    pub psi_rad: f64,
    pub psi_deg: f64,
}

impl From<Pose> for PoseJson {
    fn from(p: Pose) -> Self {
        Self {
            x_m: p.x,
            y_m: p.y,
            psi_rad: p.psi,
            psi_deg: p.psi.to_degrees(),
        }
    }
}

#[derive(Serialize)]
pub struct TwistJson {
    pub u_m_s: f64,
    pub v_m_s: f64,
    pub r_rad_s: f64,
}

impl From<Twist> for TwistJson {
    fn from(t: Twist) -> Self {
        Self {
            u_m_s: t.u,
            v_m_s: t.v,
            r_rad_s: t.r,
        }
    }
}

#[derive(Serialize)]
pub struct RobotJson {
    pub kind: &'static str,
    pub wheel_count: usize,
    pub wheel_names: Vec<String>,
    /// The wheels whose angles are the CSV's beta1.. columns (steerable and castor).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub steered_wheels: Vec<String>,
    pub gear_ratio: f64,
}

#[derive(Serialize)]
pub struct SimJson {
    pub dt_s: f64,
    pub integrator: &'static str,
    /// Steps actually run: fewer than planned when a controller reached its goal early.
    pub steps: usize,
    pub duration_s: f64,
    /// What the segments' durations asked for.
    pub planned_steps: usize,
    pub planned_duration_s: f64,
    /// A controller finished before its segment's time limit.
    pub ended_early: bool,
}

#[derive(Serialize)]
pub struct SegmentJson {
    /// The segment's place in the scenario, from 0: as messages and sweep keys number it
    /// (`segment[0]`).
    pub index: usize,
    pub label: Option<String>,
    pub input: &'static str,
    pub start_time_s: f64,
    pub duration_s: f64,
    pub steps: usize,
    pub body_twist: TwistJson,
    /// Signed radius of the centre's circle: + counter-clockwise, null when not turning.
    pub turn_radius_m: Option<f64>,
    /// Instantaneous centre of rotation in the body frame, null when not turning.
    pub icr_body_m: Option<[f64; 2]>,
    pub wheel_speeds_rad_s: Vec<f64>,
    pub motor_rpm: Vec<f64>,
    pub start_pose: PoseJson,
    pub end_pose: PoseJson,
    /// A controller's numbers (keys carry their units) and notes, for closed-loop segments.
    pub control: Option<serde_json::Map<String, serde_json::Value>>,
    /// The controller finished (reached its goal) before the segment's time limit.
    pub ended_early: bool,
    /// Steering angles (deg) of the steerable and castor wheels at the segment's start.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub steering_deg: Vec<f64>,
    /// A car-like robot's rear-axle turning radius (m, + to the left; null when straight).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rear_axle_turning_radius_m: Option<f64>,
    /// The largest constraint residual over the segment (m/s): how fast wheels slip because
    /// the inputs over-determine the motion. Wheeled robots only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slip_m_s: Option<f64>,
}

#[derive(Serialize)]
pub struct Summary {
    pub scenario: String,
    pub source: String,
    pub wmr_version: &'static str,
    pub robot: RobotJson,
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    #[serde(rename = "W")]
    pub w: Vec<Vec<f64>>,
    pub rank: usize,
    pub omnidirectional: bool,
    pub sim: SimJson,
    pub initial_pose: PoseJson,
    pub final_pose: PoseJson,
    pub path_length_m: f64,
    pub segments: Vec<SegmentJson>,
}

/// What rendering produced, for the terminal and `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct RenderReport {
    /// "gpu" or "cpu" (in `summary.json` once, at the top level).
    #[serde(skip)]
    pub renderer: String,
    /// In words (in `summary.json` once, at the top level).
    #[serde(skip)]
    pub adapter: String,
    pub frames: usize,
    pub size_px: [u32; 2],
    pub stride: usize,
    pub frame_dir: String,
    pub gif: Option<String>,
    /// Frames the GIF keeps (fewer than `frames` when a frame would last under 0.02 s).
    pub gif_frames: Option<usize>,
    /// The GIF frames' mean delay in seconds (their delays are whole centiseconds; the GIF
    /// plays `gif_frames * gif_frame_delay_s` s in all).
    pub gif_frame_delay_s: Option<f64>,
    /// The H.264 video, relative to the output folder, and its frames (every drawn one).
    pub video: Option<String>,
    pub video_frames: Option<usize>,
    /// Its frames a second: `video_timescale / video_frame_ticks`, each frame lasting exactly
    /// `video_frame_ticks` ticks of `1 / video_timescale` s.
    pub video_fps: Option<f64>,
    pub video_timescale: Option<u32>,
    pub video_frame_ticks: Option<u32>,
    /// Wall-clock time, for the terminal only: `summary.json` is the same bytes for the same
    /// scenario and renderer.
    #[serde(skip)]
    pub render_seconds: f64,
}

/// The whole `summary.json`: the run's summary with what was drawn.
#[derive(Serialize)]
pub struct Document<'a> {
    #[serde(flatten)]
    pub summary: &'a Summary,
    pub render: Option<&'a RenderReport>,
    /// "gpu" or "cpu": which renderer drew the frames and plots.
    pub renderer: Option<&'static str>,
    /// The GPU adapter (or the CPU renderer) that drew them, in words.
    pub adapter: Option<String>,
    /// Summary plots, relative to the output folder.
    pub plots: &'a [String],
    /// The paper's motor sizing, from `[dynamics]`.
    pub motor_sizing: Option<&'a wmr_model::dynamics::sizing::Sizing>,
    /// The Monte Carlo samples' statistics (`[noise]`); absent without the table, so every
    /// other summary stays as it was.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub monte_carlo: Option<MonteCarloJson>,
}

/// `monte_carlo` in `summary.json`: the noise, which path stepped the samples, and the mean
/// and sample covariance (n - 1) of the samples' final poses [x (m), y (m), psi (rad)].
#[derive(Serialize)]
pub struct MonteCarloJson {
    pub samples: usize,
    pub seed: u32,
    pub wheel_speed_std_rad_s: f64,
    /// "cpu" (f64 threads) or "gpu" (the f32 compute pass).
    pub computed_on: &'static str,
    pub final_pose_mean: [f64; 3],
    pub final_pose_cov: [[f64; 3]; 3],
    /// Square roots of the covariance's diagonal.
    pub final_pose_std: [f64; 3],
    /// The encoder-tick odometry's final error (with `encoder_ticks_per_rev`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub odometry: Option<wmr_model::kinematics::monte_carlo::OdometryError>,
}

impl MonteCarloJson {
    pub fn new(
        mc: &wmr_model::kinematics::monte_carlo::MonteCarloRun,
        noise: &wmr_model::kinematics::monte_carlo::NoiseModel,
        computed_on: &'static str,
    ) -> Self {
        Self {
            samples: mc.samples,
            seed: noise.seed,
            wheel_speed_std_rad_s: noise.wheel_speed_std,
            computed_on,
            final_pose_mean: mc.final_mean,
            final_pose_cov: mc.final_cov,
            final_pose_std: std::array::from_fn(|i| mc.final_cov[i][i].max(0.0).sqrt()),
            odometry: mc.odometry,
        }
    }
}

/// One run's entry in the `summary.json` of runs drawn together: its name, where its
/// trajectory is, the single-run summary and its motor sizing.
#[derive(Serialize)]
pub struct RunEntry<'a> {
    pub name: &'a str,
    /// Its `trajectory.csv`, relative to the output folder.
    pub trajectory: String,
    #[serde(flatten)]
    pub summary: &'a Summary,
    pub motor_sizing: Option<&'a wmr_model::dynamics::sizing::Sizing>,
}

/// The `summary.json` of runs drawn together (`wmr run --together`): one entry per run, in the
/// order drawn, and what was drawn, once.
#[derive(Serialize)]
pub struct TogetherDocument<'a> {
    pub runs: Vec<RunEntry<'a>>,
    pub render: Option<&'a RenderReport>,
    pub renderer: Option<&'static str>,
    pub adapter: Option<String>,
    pub plots: &'a [String],
}

/// A and W as nested rows (empty for robots without wheels).
pub fn matrices(robot: &Robot) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    robot.wheels.as_ref().map_or((vec![], vec![]), |m| {
        (WheelModel::rows(&m.a), WheelModel::rows(&m.w))
    })
}

pub fn build(sim: &Simulation, source: &str, run: &Run) -> Summary {
    let (a, w) = matrices(&sim.robot);
    let traj = &run.trajectory;
    Summary {
        scenario: sim.name.clone(),
        source: source.to_string(),
        wmr_version: env!("CARGO_PKG_VERSION"),
        robot: RobotJson {
            kind: sim.robot.kind.name(),
            wheel_count: sim.robot.wheel_count(),
            wheel_names: sim.robot.wheel_names(),
            steered_wheels: sim.robot.steered_names(),
            gear_ratio: sim.robot.gear_ratio,
        },
        a,
        w,
        rank: sim.robot.rank(),
        omnidirectional: sim.robot.omnidirectional(),
        sim: SimJson {
            dt_s: sim.dt,
            integrator: sim.integrator.name(),
            steps: run.steps(),
            duration_s: run.steps() as f64 * sim.dt,
            planned_steps: sim.total_steps(),
            planned_duration_s: sim.duration(),
            ended_early: run.segments.iter().any(|s| s.ended_early),
        },
        initial_pose: sim.initial_pose.into(),
        final_pose: (*traj
            .pose
            .last()
            .expect("a run has at least its initial row"))
        .into(),
        path_length_m: traj.path_length(),
        segments: run
            .segments
            .iter()
            .enumerate()
            .map(|(i, s)| SegmentJson {
                index: i,
                label: s.label.clone(),
                input: s.input.key(),
                start_time_s: s.start_time,
                duration_s: s.duration,
                steps: s.steps,
                body_twist: s.command.twist.into(),
                turn_radius_m: s.command.twist.turn_radius(),
                icr_body_m: s.command.twist.icr_body().map(|(x, y)| [x, y]),
                wheel_speeds_rad_s: s.command.wheel_speeds.clone(),
                motor_rpm: s
                    .command
                    .wheel_speeds
                    .iter()
                    .map(|&w| wheel_rad_s_to_rpm(w, sim.robot.gear_ratio))
                    .collect(),
                start_pose: s.start_pose.into(),
                end_pose: s.end_pose.into(),
                control: s.control.as_ref().map(|c| {
                    let mut m = serde_json::Map::new();
                    for (k, v) in &c.values {
                        m.insert((*k).to_string(), serde_json::json!(v));
                    }
                    for (k, v) in &c.flags {
                        m.insert((*k).to_string(), serde_json::json!(v));
                    }
                    m.insert("notes".into(), serde_json::json!(c.notes));
                    m
                }),
                ended_early: s.ended_early,
                steering_deg: s.command.steering.iter().map(|b| b.to_degrees()).collect(),
                rear_axle_turning_radius_m: rear_axle_turning_radius(&sim.robot, s.command.twist),
                slip_m_s: sim.robot.wheels.as_ref().map(|_| s.slip),
            })
            .collect(),
    }
}
