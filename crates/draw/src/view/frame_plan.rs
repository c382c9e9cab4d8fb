//! The lecture's animation as data: which steps become frames, the fixed axes of the whole run,
//! the static layers under and over the data (built in `frame_layers`), the marks each frame
//! adds (lookahead circle and point, desired pose), the legend drawn last over all of them, and
//! the robot's shape in its own frame. Pure
//! layout: the renderer places the shape at each frame's pose (on the GPU) and draws the layers;
//! the CPU versions here are the reference the GPU output is tested against. It must not know
//! `control` (controllers are seen only through `kinematics`' trait), the GPU or files.

use crate::draw::{Primitive, Rect, Vertex};
use crate::plot::legend::POSE_EDGE;
use crate::plot::{AxesLayout, AxesSpec, Marker, Style, marker, ticks};
use wmr_base::color::{Rgba, darker};
use wmr_model::kinematics::{Run, Simulation, Trajectory};
use wmr_model::scenario::RenderSettings;

use super::frame_layers::{LOOKAHEAD_CIRCLE, LOOKAHEAD_POINT, static_layers};
pub use super::robot_shape::{Affine2, RobotShape, place};
pub use super::together::Companion;

/// Most points of a run's path the frames draw (each becomes 24 vertices of 48 bytes: 144 MiB).
pub const MAX_PATH_POINTS: usize = 1 << 17;

/// Rows of the trajectory that become frames: 0, stride, 2 stride, ... up to the last row
/// (MATLAB's `for i = 1:stride:length(t)`).
pub fn frame_rows(rows: usize, stride: usize) -> Vec<usize> {
    (0..rows).step_by(stride.max(1)).collect()
}

/// Everything a renderer needs for a run's frames.
#[derive(Clone, Debug)]
pub struct FramePlan {
    pub width: u32,
    pub height: u32,
    pub axes: AxesLayout,
    /// Figure and axes background, grid: drawn first.
    pub under: Vec<Primitive>,
    /// Box, ticks, labels: drawn over the data, under the frame's marks.
    pub over: Vec<Primitive>,
    /// The legend: drawn last, over the frame's marks and everything else, inside the plot.
    pub legend_layer: Vec<Primitive>,
    pub robot: RobotShape,
    /// The robot's triangles in its own frame (metres).
    pub robot_local: Vec<Vertex>,
    pub path_color: Rgba,
    pub path_width_px: f32,
    /// Trajectory rows drawn as frames.
    pub rows: Vec<usize>,
    /// Pose of each frame relative to `origin` (x, y in metres, psi in radians), as f32.
    pub frame_poses: Vec<[f32; 3]>,
    /// The path, decimated in pixel space, relative to `origin`.
    pub path: Vec<[f32; 2]>,
    /// How many points of `path` frame i draws.
    pub path_count: Vec<u32>,
    /// Data origin subtracted before going to f32, and the map from there to pixels.
    pub origin: (f64, f64),
    pub map: Affine2,
    pub title: Option<String>,
    /// Decimals that tell the frames' times apart in a title.
    pub time_decimals: usize,
    /// Each frame's marked point and circle radius (pure pursuit's lookahead), in data units:
    /// the circle is drawn about the frame's robot, the point on it.
    pub markers: Option<Vec<([f64; 2], f64)>>,
    /// Each frame's desired pose (x, y, psi) on the reference, non-finite where it has none.
    pub desired: Option<Vec<[f64; 3]>>,
    pub reference_color: Rgba,
    /// Each frame's steering angles (rad, [`RobotShape::steered`]'s order): the steered wheels
    /// are drawn with the frame's marks, over the robot. Empty when no wheel turns.
    pub steering: Vec<Vec<f64>>,
    /// Where the legend is, in pixels.
    pub legend: Rect,
    /// The other runs drawn in the same frames (`wmr run --together`); empty for one run.
    pub companions: Vec<Companion>,
    /// The Monte Carlo samples' cloud and ellipse per frame (`[noise]`), drawn with the marks.
    pub monte_carlo: Option<super::monte_carlo::CloudFrames>,
}

/// Length of the desired-pose mark at 800 x 800, in pixels.
const POSE_MARK_PX: f32 = 20.0;

/// Points of `px` (pixel positions of every row) that a path drawing needs: a point is kept when
/// it is at least `tol` px from the last kept one, and every row in `must_keep` (sorted) is
/// kept, so each frame's path ends exactly at its robot. Returns kept row indices and, for each
/// `must_keep` row, how many kept points lie at or before it.
pub fn decimate_path(px: &[[f32; 2]], must_keep: &[usize], tol: f32) -> (Vec<usize>, Vec<u32>) {
    let mut kept = Vec::new();
    let mut counts = Vec::with_capacity(must_keep.len());
    let mut next_forced = must_keep.iter().peekable();
    let mut last: Option<[f32; 2]> = None;
    for (i, p) in px.iter().enumerate() {
        let forced = next_forced.peek().is_some_and(|&&r| r == i);
        let far = last.is_none_or(|q| (p[0] - q[0]).hypot(p[1] - q[1]) >= tol);
        if forced || far {
            kept.push(i);
            last = Some(*p);
        }
        if forced {
            counts.push(kept.len() as u32);
            next_forced.next();
        }
    }
    (kept, counts)
}

/// Time of a frame for a title: `{t}` with enough decimals for the frame spacing, `{t:.Nf}`
/// with N (`wmr_model::scenario::title`).
pub fn title_for(template: &str, t: f64, decimals: usize) -> String {
    wmr_model::scenario::title::format(template, t, decimals)
}

/// The data extent to keep in view: every pose and every finite desired pose, grown by `reach`
/// (the robot's outline) on each side, as [x0, x1, y0, y1].
pub(super) fn view_extent(run: &Run, reach: f64) -> [f64; 4] {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    let reference = run.reference.iter().flatten().filter(|p| p.is_finite());
    // The desired path belongs in view too.
    for p in run.trajectory.pose.iter().chain(reference) {
        x0 = x0.min(p.x - reach);
        x1 = x1.max(p.x + reach);
        y0 = y0.min(p.y - reach);
        y1 = y1.max(p.y + reach);
    }
    [x0, x1, y0, y1]
}

/// The run's fixed axes, titled with the last frame's time (the widest title).
fn run_axes(
    run: &Run,
    cfg: &RenderSettings,
    style: Style,
    extent: [f64; 4],
    limits: Option<[f64; 4]>,
    decimals: usize,
) -> AxesLayout {
    let last_t = run.trajectory.t.last().copied().unwrap_or(0.0);
    let spec = AxesSpec {
        data: Some(extent),
        limits,
        margin: 0.05,
        equal: true,
        xlabel: format!("x, [{}]", cfg.length_unit),
        ylabel: format!("y, [{}]", cfg.length_unit),
        title: cfg.title.as_ref().map(|t| title_for(t, last_t, decimals)),
        grid: true,
    };
    AxesLayout::new(
        Rect::new(0.0, 0.0, cfg.width as f32, cfg.height as f32),
        &spec,
        style,
    )
}

/// The per-frame geometry relative to `origin`: each frame's pose, the decimated path, and how
/// many of its points each frame draws.
/// `rows` are strictly increasing; at most `max_points` path points are kept where the frames
/// allow.
pub(super) fn frame_geometry(
    traj: &Trajectory,
    rows: &[usize],
    axes: &AxesLayout,
    origin: (f64, f64),
    max_points: usize,
) -> (Vec<[f32; 3]>, Vec<[f32; 2]>, Vec<u32>) {
    let rel = |x: f64, y: f64| [(x - origin.0) as f32, (y - origin.1) as f32];
    let frame_poses = rows
        .iter()
        .map(|&r| {
            let p = traj.pose[r];
            let q = rel(p.x, p.y);
            [q[0], q[1], p.psi as f32]
        })
        .collect();
    let all_px: Vec<[f32; 2]> = traj.pose.iter().map(|p| axes.to_px(p.x, p.y)).collect();
    // A path that revisits the same pixels many times keeps fewer points, so its geometry
    // stays within every adapter's buffer limits.
    let mut tol = 0.25;
    let (kept, path_count) = loop {
        let (kept, counts) = decimate_path(&all_px, rows, tol);
        if kept.len() <= max_points || kept.len() <= rows.len() || !tol.is_finite() {
            break (kept, counts);
        }
        tol *= 2.0;
    };
    let path = kept
        .iter()
        .map(|&i| rel(traj.pose[i].x, traj.pose[i].y))
        .collect();
    (frame_poses, path, path_count)
}

impl FramePlan {
    pub fn new(sim: &Simulation, run: &Run, cfg: &RenderSettings) -> Self {
        Self::build(sim, run, cfg, None, None)
    }

    /// The plan of `run` with `together`'s other runs drawn in the same frames (see
    /// [`super::together`]); `None` is [`FramePlan::new`].
    pub(super) fn build(
        sim: &Simulation,
        run: &Run,
        cfg: &RenderSettings,
        together: Option<&super::together::Together<'_>>,
        monte_carlo: Option<&wmr_model::kinematics::monte_carlo::MonteCarloRun>,
    ) -> Self {
        let traj = &run.trajectory;
        let robot = RobotShape::new(&sim.robot, cfg.body_length, cfg.body_width, cfg.body_color);
        let style = Style::for_size(cfg.width, cfg.height)
            .scaled_text(cfg.font_scale)
            .scaled_lines(cfg.line_width);
        let robot = robot.with_line_width(cfg.line_width);
        let reach = robot.reach();
        let rows = frame_rows(traj.len(), cfg.stride);
        let markers = run
            .markers
            .as_ref()
            .map(|m| rows.iter().map(|&r| m[r]).collect());
        let desired = run.reference.as_ref().map(|d| {
            rows.iter()
                .map(|&r| d.get(r).map_or([f64::NAN; 3], |p| [p.x, p.y, p.psi]))
                .collect()
        });
        let frame_dt = sim.dt * cfg.stride as f64;
        let time_decimals = ticks::decimals_for((frame_dt * 1e9).round() / 1e9).min(6);
        let (mut extent, mut limits) = (view_extent(run, reach), cfg.axis);
        // Runs drawn together: the axes hold every run, fixed limits widened to hold them.
        if let Some(others) = together.and_then(|t| t.others_extent()) {
            extent = super::together::union_extent(extent, others);
            limits = limits.map(|l| super::together::union_extent(l, others));
        }
        let axes = run_axes(run, cfg, style, extent, limits, time_decimals);
        let origin = (
            0.5 * (axes.xlim.0 + axes.xlim.1),
            0.5 * (axes.ylim.0 + axes.ylim.1),
        );
        let (sx, sy) = axes.px_per_unit();
        let map = Affine2 {
            m0: [sx as f32, 0.0],
            m1: [0.0, -(sy as f32)],
            t: axes.to_px(origin.0, origin.1),
        };
        let (frame_poses, path, path_count) =
            frame_geometry(traj, &rows, &axes, origin, MAX_PATH_POINTS);
        let steering = if traj.steer_count > 0 {
            rows.iter().map(|&r| traj.steering_at(r).to_vec()).collect()
        } else {
            Vec::new()
        };
        let robot_local = robot.triangles(sx);
        let times: Vec<f64> = rows.iter().map(|&r| traj.t[r]).collect();
        let companions = together.map_or_else(Vec::new, |t| t.companions(&times, &axes, origin));
        let legend_runs = together.map(|t| t.legend_runs(&companions, cfg, &axes, &map));
        let cloud = monte_carlo.map(|mc| super::monte_carlo::CloudFrames::new(mc, &rows));
        let cloud_entries = match monte_carlo {
            Some(_) => super::monte_carlo::legend_entries(style.unit),
            None => Vec::new(),
        };
        let layers = static_layers(sim, run, cfg, &axes, legend_runs.as_ref(), &cloud_entries);
        let mut plan = Self {
            width: cfg.width,
            height: cfg.height,
            axes,
            under: layers.under,
            over: layers.over,
            legend_layer: Vec::new(),
            robot,
            robot_local,
            path_color: cfg.path_color,
            path_width_px: style.data_line_px,
            rows,
            frame_poses,
            path,
            path_count,
            origin,
            map,
            title: cfg.title.clone(),
            time_decimals,
            markers,
            desired,
            reference_color: cfg.reference_color,
            steering,
            legend: Rect::new(0.0, 0.0, 0.0, 0.0),
            companions,
            monte_carlo: cloud,
        };
        plan.place_legend(layers.entries, &layers.data, legend_runs.as_ref());
        plan
    }

    /// What changes per frame besides the robot: the title, and the frame's [`FramePlan::marks`].
    pub fn overlay(&self, traj: &Trajectory, frame: usize) -> Vec<Primitive> {
        let mut out: Vec<Primitive> = self.title_primitive(traj, frame).into_iter().collect();
        out.extend(self.marks(frame));
        out
    }

    /// Frame `frame`'s marks, clipped to the plot: the steered wheels at their angles (for a
    /// single run; runs drawn together draw them in [`FramePlan::companion_robots`]), pure
    /// pursuit's lookahead circle about the robot with the lookahead point (where it meets the
    /// path) on it, the desired pose on the reference, and the Monte Carlo cloud and ellipse.
    pub fn marks(&self, frame: usize) -> Vec<Primitive> {
        let clip = self.axes.plot;
        let unit = self.axes.style.unit;
        // Runs drawn together put the steered wheels with the robot, under the later runs'.
        let mut out = match self
            .steering
            .get(frame)
            .filter(|_| self.companions.is_empty())
        {
            Some(angles) => self.place_parts(&self.robot.steered_parts(angles), frame),
            None => Vec::new(),
        };
        if let Some(([x, y], radius)) = self.markers.as_ref().map(|m| m[frame])
            && x.is_finite()
            && y.is_finite()
        {
            let [rx, ry, _] = self.frame_poses[frame];
            let c = self.map.apply([rx, ry]);
            let r = (radius * self.axes.px_per_unit().0) as f32;
            if r.is_finite() && r > 0.0 {
                let ring: Vec<[f32; 2]> = (0..96)
                    .map(|i| {
                        let a = std::f32::consts::TAU * i as f32 / 96.0;
                        [c[0] + r * a.cos(), c[1] + r * a.sin()]
                    })
                    .collect();
                out.push(Primitive::Polyline {
                    points: ring,
                    width_px: self.axes.style.thin_px(1.0),
                    color: LOOKAHEAD_CIRCLE,
                    dash: None,
                    closed: true,
                    clip: Some(clip),
                });
            }
            let point = self.axes.to_px(x, y);
            out.extend(
                marker::primitives(
                    Marker::Point,
                    point,
                    16.0 * unit,
                    unit,
                    LOOKAHEAD_POINT,
                    None,
                )
                .into_iter()
                .map(|p| p.with_clip(clip)),
            );
        }
        if let Some([x, y, psi]) = self.desired.as_ref().map(|d| d[frame])
            && x.is_finite()
            && y.is_finite()
            && psi.is_finite()
        {
            let mark = marker::pose(
                self.axes.to_px(x, y),
                psi as f32,
                POSE_MARK_PX * unit,
                self.axes.style.thin_px(1.0),
                self.reference_color,
                darker(self.reference_color, POSE_EDGE),
            );
            out.extend(mark.into_iter().map(|p| p.with_clip(clip)));
        }
        out.extend(self.cloud_marks(frame));
        out
    }

    /// Pixel box of frame `frame`'s marks (lookahead circle and point, desired pose), with room
    /// for anti-aliasing, if it has any: what a renderer redrawing only what changed must
    /// cover for the marks of the frame before and this one.
    pub fn marker_rect(&self, frame: usize) -> Option<Rect> {
        self.marks(frame)
            .iter()
            .filter_map(Primitive::bounds)
            .reduce(Rect::union)
            .map(|r| r.grown(2.0))
    }

    /// The frame's title, if any, as a primitive.
    pub fn title_primitive(&self, traj: &Trajectory, frame: usize) -> Option<Primitive> {
        let t = traj.t[self.rows[frame]];
        self.title.as_ref().map(|tpl| {
            self.axes
                .title_primitive(&title_for(tpl, t, self.time_decimals))
        })
    }

    /// The path drawn by frame `frame` in addition to frame `frame - 1`, as primitives
    /// clipped to the plot: the new stretch of the path (from the previous frame's last point),
    /// and a disc at that point as its round join to the stretch before. Frame `frame` shows
    /// the pieces of frames 0 to `frame`, drawn in order, so the path so far can be kept and
    /// extended frame by frame. The GPU builds its own joins in a compute pass.
    pub fn path_piece(&self, frame: usize) -> Vec<Primitive> {
        let clip = self.axes.plot;
        let end = self.path_count[frame] as usize;
        let start = match frame {
            0 => 0,
            _ => (self.path_count[frame - 1] as usize).saturating_sub(1),
        };
        let mut out = Vec::with_capacity(2);
        if end < start + 2 {
            return out;
        }
        let points: Vec<[f32; 2]> = self.path[start..end]
            .iter()
            .map(|&p| self.map.apply(p))
            .collect();
        if start > 0 {
            let (c, r) = (points[0], 0.5 * self.path_width_px);
            let disc = (0..16)
                .map(|i| {
                    let a = std::f32::consts::TAU * i as f32 / 16.0;
                    [c[0] + r * a.cos(), c[1] + r * a.sin()]
                })
                .collect();
            out.push(Primitive::FillPolygon {
                points: disc,
                color: self.path_color,
                clip: Some(clip),
            });
        }
        out.push(Primitive::line(points, self.path_width_px, self.path_color).with_clip(clip));
        out
    }

    /// The robot's parts at frame `frame`'s pose, as primitives clipped to the plot (the CPU
    /// renderer's; the GPU places the same shapes in a compute pass).
    pub fn robot_primitives(&self, frame: usize) -> Vec<Primitive> {
        self.place_parts(&self.robot.parts, frame)
    }

    /// Robot-frame parts at frame `frame`'s pose, as primitives clipped to the plot.
    fn place_parts(&self, parts: &[super::robot_shape::ShapePart], frame: usize) -> Vec<Primitive> {
        placed_parts(parts, self.frame_poses[frame], &self.map, self.axes.plot)
    }

    /// CPU reference of a frame's dynamic layer: the path up to the frame (pixels) and the
    /// robot's triangles at the frame's pose. The GPU computes the same geometry.
    pub fn dynamic_cpu(&self, frame: usize) -> (Vec<[f32; 2]>, Vec<Vertex>) {
        let n = self.path_count[frame] as usize;
        let path = self.path[..n].iter().map(|&p| self.map.apply(p)).collect();
        let [x, y, psi] = self.frame_poses[frame];
        (
            path,
            place(&self.robot_local, x, y, psi, &self.map, self.axes.plot),
        )
    }
}

/// Robot-frame parts at `pose` (x, y relative to the plan's origin, psi), mapped to pixels by
/// `map`, as primitives clipped to `clip`: fills, then their outlines.
pub(super) fn placed_parts(
    parts: &[super::robot_shape::ShapePart],
    pose: [f32; 3],
    map: &Affine2,
    clip: Rect,
) -> Vec<Primitive> {
    let mut out = Vec::with_capacity(2 * parts.len());
    let [x, y, psi] = pose;
    let (s, c) = psi.sin_cos();
    for part in parts {
        let points: Vec<[f32; 2]> = part
            .points
            .iter()
            .map(|p| {
                let (lx, ly) = (p[0] as f32, p[1] as f32);
                map.apply([x + c * lx - s * ly, y + s * lx + c * ly])
            })
            .collect();
        out.push(Primitive::FillPolygon {
            points: points.clone(),
            color: part.fill,
            clip: Some(clip),
        });
        if let Some((color, width_px)) = part.outline {
            out.push(Primitive::Polyline {
                points,
                width_px,
                color,
                dash: None,
                closed: true,
                clip: Some(clip),
            });
        }
    }
    out
}
