//! The scenario file as written: serde structs that mirror the TOML keys one to one.
//!
//! Nothing here is checked beyond TOML types and key names (`deny_unknown_fields`); values
//! that must be checked keep their source span so an error can point at the line. Fixed-length
//! arrays are read as lists and their length checked by the resolvers (serde would silently
//! drop extra elements of a Rust array).

use serde::Deserialize;
use toml::Spanned;

use super::color_spec::ColorSpec;
use crate::kinematics::{Integrator, RobotKind};

pub type S<T> = Spanned<T>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    pub name: Option<S<String>>,
    pub description: Option<String>,
    pub robot: S<RobotFile>,
    pub sim: S<SimFile>,
    pub segment: Option<S<Vec<S<SegmentFile>>>>,
    pub render: Option<S<RenderFile>>,
    pub dynamics: Option<S<DynamicsFile>>,
    pub noise: Option<S<NoiseFile>>,
}

/// `[noise]`: Monte Carlo samples with noisy wheel speeds (see `scenario/noise.rs`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseFile {
    /// Standard deviation of each wheel's speed noise, rad/s, drawn per step.
    pub wheel_speed_std: S<f64>,
    pub samples: S<i64>,
    pub seed: Option<S<i64>>,
    pub encoder_ticks_per_rev: Option<S<i64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicsFile {
    /// Motor sizing (the paper): masses in kg, the motor speed to reach in rad/s and the time.
    pub body_mass: Option<S<f64>>,
    pub wheel_mass: Option<S<f64>>,
    pub wheel_radius: Option<S<f64>>,
    pub rolling_coefficient: Option<S<f64>>,
    pub speed_to_reach: Option<S<f64>>,
    pub time_to_reach: Option<S<f64>>,
    /// The grey-box PWM model (the assignment).
    pub model: Option<S<ModelFile>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    pub p1: S<f64>,
    pub p2: S<f64>,
    pub p3: S<f64>,
    pub p4: S<f64>,
    pub p5: S<f64>,
    pub p6: S<f64>,
    pub v0: Option<S<f64>>,
    pub w0: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderFile {
    /// [width, height] in pixels.
    pub size: Option<S<Vec<u32>>>,
    /// [width, height] of the summary plots in pixels.
    pub plot_size: Option<S<Vec<u32>>>,
    /// [xmin, xmax, ymin, ymax] in metres.
    pub axis: Option<S<Vec<f64>>>,
    /// Draw every n-th step.
    pub stride: Option<S<i64>>,
    /// Playback rate of the GIF and the MP4, frames per second (default: real time,
    /// 1 / (stride * dt)).
    pub fps: Option<S<f64>>,
    /// Playback speed factor of the GIF and the MP4 (default 1: real time, or `fps`).
    pub speed: Option<S<f64>>,
    /// Text size factor (1: the usual size).
    pub font_scale: Option<S<f64>>,
    /// Line width factor (1: the usual widths).
    pub line_width: Option<S<f64>>,
    pub body: Option<S<BodyFile>>,
    /// Title (MATLAB TeX); `{t}` or `{t:.1f}` is replaced by the frame's time.
    pub title: Option<S<String>>,
    /// MATLAB colour letters or names, or RGB triples in 0..1 (`scenario/color_spec.rs`).
    pub body_color: Option<S<ColorSpec>>,
    pub path_color: Option<S<ColorSpec>>,
    pub reference_color: Option<S<ColorSpec>>,
    /// The unit of lengths shown in axis labels (default "m").
    pub length_unit: Option<S<String>>,
    /// "auto", "gpu" or "cpu".
    pub renderer: Option<S<super::render::RendererChoice>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyFile {
    pub length: S<f64>,
    pub width: S<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotFile {
    pub kind: S<RobotKind>,
    pub wheel_radius: Option<S<f64>>,
    pub half_track: Option<S<f64>>,
    pub track_width: Option<S<f64>>,
    pub half_wheelbase: Option<S<f64>>,
    pub wheelbase: Option<S<f64>>,
    pub center_distance: Option<S<f64>>,
    pub first_wheel_angle_deg: Option<S<f64>>,
    pub gear_ratio: Option<S<f64>>,
    /// The number of wheels of a synchro drive.
    pub wheels: Option<S<i64>>,
    pub wheel: Option<S<Vec<S<WheelFile>>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelFile {
    pub name: Option<S<String>>,
    pub radius: S<f64>,
    pub x: S<f64>,
    pub y: S<f64>,
    #[serde(default)]
    pub mount_angle_deg: Option<S<f64>>,
    #[serde(default)]
    pub roller_angle_deg: Option<S<f64>>,
    #[serde(rename = "type")]
    pub kind: Option<S<WheelTypeName>>,
    pub driven: Option<S<bool>>,
    /// A castor's offset (m) between its steering axis and the contact point.
    pub offset: Option<S<f64>>,
}

/// `type` of a `[[robot.wheel]]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WheelTypeName {
    Fixed,
    Steerable,
    Castor,
    Swedish,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimFile {
    pub dt: S<f64>,
    #[serde(default)]
    pub integrator: Integrator,
    pub initial_pose: Option<S<PoseFile>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseFile {
    pub x: Option<S<f64>>,
    pub y: Option<S<f64>>,
    pub psi_deg: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentFile {
    pub label: Option<String>,
    /// Seconds; for pursuit and go-to-pose the time limit; optional for a profile.
    pub duration: Option<S<f64>>,
    pub wheel_speeds: Option<S<Vec<f64>>>,
    pub motor_rpm: Option<S<Vec<f64>>>,
    pub body_velocity: Option<S<Vec<f64>>>,
    pub unicycle: Option<S<Vec<f64>>>,
    pub reference: Option<S<ReferenceFile>>,
    pub profile: Option<S<ProfileFile>>,
    pub pursuit: Option<S<PursuitFile>>,
    pub goto: Option<S<GotoFile>>,
    /// Feedback gains (k_x, k_y, k_psi) for a reference.
    pub gain: Option<S<Vec<f64>>>,
    /// Wheel speed limit in rad/s for reference, pursuit and go-to-pose segments.
    pub max_wheel_speed: Option<S<f64>>,
    /// PWM inputs [left, right] in percent, through `[dynamics.model]`.
    pub pwm: Option<S<Vec<f64>>>,
    /// A car-like robot's [v (m/s), steering angle (deg)].
    pub car: Option<S<Vec<f64>>>,
    /// A synchro drive's [v (m/s), steering angle (deg)].
    pub synchro: Option<S<Vec<f64>>>,
    /// Steering angles (deg), one per steerable wheel, held over the segment.
    pub steering_deg: Option<S<Vec<f64>>>,
    /// Steering rates (deg/s), one per steerable wheel.
    pub steering_rate_deg_s: Option<S<Vec<f64>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceFile {
    /// circle | line | figure8 | polyline; absent: formulas x, y (and psi).
    pub shape: Option<S<String>>,
    pub center: Option<S<Vec<f64>>>,
    pub radius: Option<S<f64>>,
    /// Seconds per lap (circle, figure eight).
    pub period: Option<S<f64>>,
    pub start_angle_deg: Option<S<f64>>,
    pub clockwise: Option<S<bool>>,
    pub size: Option<S<f64>>,
    pub start: Option<S<Vec<f64>>>,
    pub velocity: Option<S<Vec<f64>>>,
    pub points: Option<S<Vec<S<Vec<f64>>>>>,
    pub speed: Option<S<f64>>,
    pub x: Option<S<String>>,
    pub y: Option<S<String>>,
    pub psi: Option<S<String>>,
    pub x_dot: Option<S<String>>,
    pub y_dot: Option<S<String>>,
    pub psi_dot: Option<S<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProfileFile {
    /// Metres forward (negative: backwards).
    pub distance: Option<S<f64>>,
    /// A rotation in place, in degrees or radians (accel, decel and max_speed then in the same
    /// angle unit per second).
    pub rotation_deg: Option<S<f64>>,
    pub rotation_rad: Option<S<f64>>,
    pub accel: S<f64>,
    pub decel: S<f64>,
    pub max_speed: S<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PursuitFile {
    pub waypoints: S<Vec<S<Vec<f64>>>>,
    pub lookahead: S<f64>,
    pub speed: S<f64>,
    pub max_angular_speed: S<f64>,
    pub goal_radius: Option<S<f64>>,
    /// Shape the speed with a trapezoidal profile over the path length (top speed = speed).
    pub accel: Option<S<f64>>,
    pub decel: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GotoFile {
    pub x: S<f64>,
    pub y: S<f64>,
    pub psi_deg: S<f64>,
    pub lookahead: S<f64>,
    pub speed: S<f64>,
    pub accel: S<f64>,
    pub decel: S<f64>,
    pub max_angular_speed: S<f64>,
    pub goal_radius: Option<S<f64>>,
}
