//! Several runs in one animation (`wmr run A B --together`, `--integrator euler,rk4,exact`):
//! the first run is planned as a single run (its colours, the fast path of both renderers),
//! and every other run becomes a [`Companion`], whose path so far and robot are per-frame
//! content both renderers draw. The order is MATLAB's `hold on`: later runs over earlier ones,
//! every path under every robot: the first run's path, then the others' paths in run order
//! ([`FramePlan::companion_paths`]), then the first run's robot, then the others' robots in run
//! order ([`FramePlan::companion_robots`]), so where robots overlap the last run's shows.
//!
//! Shared axes: the fixed axes contain every run. Shared time: frame k is at the first run's
//! frame time t_k; when another run is longer, the first run is held at its end pose (rows
//! repeated at later times, so its frames cover the longest run). Another run shows at t_k the
//! last of its rows at or before t_k, with no interpolation, so a run with another dt is
//! sampled, and a run that ended stays at its end pose. The runs after the first are drawn in
//! MATLAB's default colour order (`lines`), cycling. Pure layout, like the frame plan.

use super::frame_layers::LegendRuns;
use super::frame_plan::{FramePlan, frame_geometry, placed_parts, view_extent};
use super::robot_shape::RobotShape;
use crate::draw::{Primitive, Rect};
use crate::plot::figure::COLOR_ORDER;
use crate::plot::legend::{LegendEntry, Swatch};
use crate::plot::{AxesLayout, Marker, Style};
use wmr_base::color::Rgba;
use wmr_model::kinematics::{Pose, Run, Simulation};
use wmr_model::scenario::RenderSettings;

/// Most runs one picture holds: beyond that the legend and the colours stop telling them apart.
pub const MAX_RUNS: usize = 16;

/// Most path points a companion keeps (it is tessellated again for every frame).
const COMPANION_PATH_POINTS: usize = 4096;

/// The colour of run `index` (0-based) drawn after the first: MATLAB's `lines` colour number
/// `index + 1`, cycling, as if the first run had taken colour 1 the way a `hold on` plot does.
/// The first run keeps its scenario's own colours (a blue path by default), so the second run
/// is orange rather than a second blue.
pub fn run_color(index: usize) -> Rgba {
    COLOR_ORDER[index % COLOR_ORDER.len()]
}

/// One of the runs drawn together: its name (the legend's), scenario and run.
#[derive(Clone, Copy)]
pub struct RunToDraw<'a> {
    pub name: &'a str,
    pub sim: &'a Simulation,
    pub run: &'a Run,
    pub cfg: &'a RenderSettings,
}

/// The frames of runs drawn together: the plan, and the first run as its frames show it (held
/// at its end pose up to the longest run's end), which the renderers take as the trajectory.
pub struct TogetherPlan {
    pub plan: FramePlan,
    pub first: Run,
}

/// Plans the frames of `runs` (at least one) drawn together, with the first run's render
/// settings (size, stride, title, colours).
pub fn plan_together(runs: &[RunToDraw<'_>]) -> TogetherPlan {
    let head = runs[0];
    let until = runs
        .iter()
        .filter_map(|r| r.run.trajectory.t.last().copied())
        .fold(f64::MIN, f64::max);
    let first = hold_until(head.run, head.sim.dt, head.cfg.stride, until);
    let together = Together {
        first_name: head.name,
        others: &runs[1..],
    };
    let plan = FramePlan::build(head.sim, &first, head.cfg, Some(&together), None);
    TogetherPlan { plan, first }
}

/// `run` with its last row repeated every `dt` (its reference and marks absent there) until a
/// frame at stride `stride` falls at or after `until`; `run` itself when it reaches `until`.
pub fn hold_until(run: &Run, dt: f64, stride: usize, until: f64) -> Run {
    let mut out = run.clone();
    let traj = &mut out.trajectory;
    let (Some(&t0), Some(&t_last)) = (traj.t.first(), traj.t.last()) else {
        return out;
    };
    if until.is_nan() || until <= t_last + 1e-9 * dt || dt.is_nan() || dt <= 0.0 {
        return out;
    }
    let frame_dt = dt * stride.max(1) as f64;
    let frames = ((until - t0) / frame_dt - 1e-9).ceil() as usize;
    let last_row = frames * stride.max(1);
    let have = traj.len() - 1;
    let extra = last_row.saturating_sub(have);
    let (pose, twist) = (traj.pose[have], traj.twist[have]);
    let wheels = traj.wheel_speeds_at(have).to_vec();
    let steering = traj.steering_at(have).to_vec();
    for k in 1..=extra {
        traj.t.push(t_last + k as f64 * dt);
        traj.pose.push(pose);
        traj.twist.push(twist);
        traj.wheel_speeds.extend_from_slice(&wheels);
        traj.steering.extend_from_slice(&steering);
    }
    let none = Pose {
        x: f64::NAN,
        y: f64::NAN,
        psi: f64::NAN,
    };
    if let Some(r) = &mut out.reference {
        r.resize(have + 1 + extra, none);
    }
    if let Some(m) = &mut out.markers {
        m.resize(have + 1 + extra, ([f64::NAN; 2], f64::NAN));
    }
    out
}

/// Rows of a trajectory with times `t` that frames at `times` show: the last at or before each
/// (a billionth of a second's rounding allowed), the first row before it starts.
pub fn rows_at(t: &[f64], times: &[f64]) -> Vec<usize> {
    times
        .iter()
        .map(|&tk| {
            let tol = 1e-9 * tk.abs().max(1.0);
            t.partition_point(|&x| x <= tk + tol).saturating_sub(1)
        })
        .collect()
}

/// The smallest [x0, x1, y0, y1] holding both `a` and `b`.
pub(super) fn union_extent(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0].min(b[0]),
        a[1].max(b[1]),
        a[2].min(b[2]),
        a[3].max(b[3]),
    ]
}

/// A run drawn in another run's frames: its robot and path so far in one colour.
#[derive(Clone, Debug)]
pub struct Companion {
    /// The run's name, as the legend shows it.
    pub name: String,
    pub color: Rgba,
    pub robot: RobotShape,
    /// The row each frame shows: the last at or before the frame's time.
    pub rows: Vec<usize>,
    /// Pose of each frame relative to the plan's origin, as the plan's own.
    pub frame_poses: Vec<[f32; 3]>,
    /// The path, decimated in pixel space, relative to the plan's origin.
    pub path: Vec<[f32; 2]>,
    /// How many points of `path` frame i draws.
    pub path_count: Vec<u32>,
    /// Each frame's steering angles; empty when no wheel turns.
    pub steering: Vec<Vec<f64>>,
}

/// The runs after the first, as [`FramePlan::build`] takes them.
pub(super) struct Together<'a> {
    first_name: &'a str,
    others: &'a [RunToDraw<'a>],
}

fn shape(r: &RunToDraw<'_>, index: usize) -> RobotShape {
    RobotShape::new(
        &r.sim.robot,
        r.cfg.body_length,
        r.cfg.body_width,
        run_color(index),
    )
    .with_line_width(r.cfg.line_width)
}

impl Together<'_> {
    /// The extent of every other run (poses, desired poses, robot outline) as [x0, x1, y0,
    /// y1]; `None` when there is none.
    pub(super) fn others_extent(&self) -> Option<[f64; 4]> {
        self.others
            .iter()
            .enumerate()
            .map(|(i, r)| view_extent(r.run, shape(r, i + 1).reach()))
            .reduce(union_extent)
    }

    /// The other runs at the frames' `times`, placed like the first run's geometry.
    pub(super) fn companions(
        &self,
        times: &[f64],
        axes: &AxesLayout,
        origin: (f64, f64),
    ) -> Vec<Companion> {
        self.others
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let traj = &r.run.trajectory;
                let rows = rows_at(&traj.t, times);
                // Frames that show the same row share one must-keep point of the path.
                let mut distinct = rows.clone();
                distinct.dedup();
                let (poses, path, counts) =
                    frame_geometry(traj, &distinct, axes, origin, COMPANION_PATH_POINTS);
                let mut slot = 0;
                let (mut frame_poses, mut path_count) = (Vec::new(), Vec::new());
                for &row in &rows {
                    while distinct[slot] != row {
                        slot += 1;
                    }
                    frame_poses.push(poses[slot]);
                    path_count.push(counts[slot]);
                }
                let steering = match traj.steer_count {
                    0 => Vec::new(),
                    _ => rows.iter().map(|&k| traj.steering_at(k).to_vec()).collect(),
                };
                Companion {
                    name: r.name.to_string(),
                    color: run_color(i + 1),
                    robot: shape(r, i + 1),
                    rows,
                    frame_poses,
                    path,
                    path_count,
                    steering,
                }
            })
            .collect()
    }

    /// One legend entry per run, by name (a line in its path colour through a square of its
    /// robot's colour), and the other runs' paths and robots for the legend to avoid.
    pub(super) fn legend_runs(
        &self,
        companions: &[Companion],
        cfg: &RenderSettings,
        axes: &AxesLayout,
        map: &super::Affine2,
    ) -> LegendRuns {
        let style: Style = axes.style;
        let entry = |label: &str, line: Rgba, fill: Rgba| LegendEntry {
            label: crate::draw::tex::escape(label),
            swatch: Swatch::Marker {
                marker: Marker::Square,
                color: line,
                width_px: style.data_line_px,
                fill: Some(fill),
                line: Some(None),
            },
        };
        let mut entries = vec![entry(self.first_name, cfg.path_color, cfg.body_color)];
        let mut samples = Vec::new();
        for c in companions {
            entries.push(entry(&c.name, c.color, c.color));
            let reach = (c.robot.reach() * axes.px_per_unit().0) as f32 * 0.7;
            for p in &c.path {
                let q = map.apply(*p);
                samples.push(q);
                for (dx, dy) in [(reach, 0.0), (-reach, 0.0), (0.0, reach), (0.0, -reach)] {
                    samples.push([q[0] + dx, q[1] + dy]);
                }
            }
        }
        LegendRuns { entries, samples }
    }
}

impl FramePlan {
    /// Everything the runs drawn together add to frame `frame`: [`FramePlan::companion_paths`]
    /// then [`FramePlan::companion_robots`] (the colours a frame may hold).
    pub fn companion_primitives(&self, frame: usize) -> Vec<Primitive> {
        let mut out = self.companion_paths(frame);
        out.extend(self.companion_robots(frame));
        out
    }

    /// The other runs' paths so far at frame `frame`, in run order, clipped to the plot: drawn
    /// over the first run's path and under every robot. Empty for a single run.
    pub fn companion_paths(&self, frame: usize) -> Vec<Primitive> {
        let clip = self.axes.plot;
        let mut out = Vec::new();
        for c in &self.companions {
            let n = c.path_count[frame] as usize;
            if n >= 2 {
                let points = c.path[..n].iter().map(|&p| self.map.apply(p)).collect();
                out.push(Primitive::line(points, self.path_width_px, c.color).with_clip(clip));
            }
        }
        out
    }

    /// What goes over the first run's robot at frame `frame`, clipped to the plot: its own
    /// steered wheels (which [`FramePlan::marks`] leaves out when runs are drawn together),
    /// then the other runs' robots in run order, the last on top (MATLAB's `hold on`). Empty
    /// for a single run.
    pub fn companion_robots(&self, frame: usize) -> Vec<Primitive> {
        let clip = self.axes.plot;
        let mut out = Vec::new();
        if self.companions.is_empty() {
            return out;
        }
        if let Some(angles) = self.steering.get(frame) {
            let steered = self.robot.steered_parts(angles);
            out.extend(placed_parts(
                &steered,
                self.frame_poses[frame],
                &self.map,
                clip,
            ));
        }
        for c in &self.companions {
            let pose = c.frame_poses[frame];
            out.extend(placed_parts(&c.robot.parts, pose, &self.map, clip));
            if let Some(angles) = c.steering.get(frame) {
                let steered = c.robot.steered_parts(angles);
                out.extend(placed_parts(&steered, pose, &self.map, clip));
            }
        }
        out
    }

    /// Pixel box of what the companions change from frame `frame - 1` to `frame` (their robots'
    /// old and new places, their paths' new stretches), with room for outlines and
    /// anti-aliasing: what a renderer redrawing only what changed must cover. `None` for a
    /// single run or frame 0.
    pub fn companion_rect(&self, frame: usize) -> Option<Rect> {
        let prev = frame.checked_sub(1)?;
        let pad = 0.5 * self.path_width_px / (std::f32::consts::PI / 6.0).cos() + 3.0;
        let mut out: Option<Rect> = None;
        let mut add = |r: Rect| out = Some(out.map_or(r, |o| o.union(r)));
        for c in &self.companions {
            let outline = 0.5 * c.robot.outline_px();
            let r = (c.robot.reach() * f64::from(self.map.m0[0])) as f32 + 3.25 + outline;
            for f in [prev, frame] {
                let [x, y, _] = c.frame_poses[f];
                add(Rect::around(self.map.apply([x, y]), r));
            }
            let from = c.path_count[prev].saturating_sub(1) as usize;
            let to = c.path_count[frame] as usize;
            for p in c.path.get(from..to).unwrap_or_default() {
                add(Rect::around(self.map.apply(*p), pad));
            }
        }
        out
    }
}
