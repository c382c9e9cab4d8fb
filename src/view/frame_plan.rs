//! The lecture's animation as data: which steps become frames, the fixed axes of the whole run,
//! the static layers under and over the data, and the robot's shape in its own frame. Pure
//! layout: the renderer places the shape at each frame's pose (on the GPU) and draws the layers;
//! the CPU versions here are the reference the GPU output is tested against. It must not know
//! `control` (controllers are seen only through `kinematics`' trait), the GPU or files.

use crate::draw::color::Rgba;
use crate::draw::{Primitive, Rect, Vertex};
use crate::kinematics::{Pose, Run, SegmentInput, Simulation, Trajectory};
use crate::plot::legend::{Legend, LegendEntry, Swatch};
use crate::plot::{AxesLayout, AxesSpec, LineStyle, Marker, Style, decimate, marker, ticks};
use crate::scenario::RenderSettings;

pub use super::robot_shape::{Affine2, RobotShape, place};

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
    /// Box, ticks, labels, legend: drawn over the data.
    pub over: Vec<Primitive>,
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
    /// Each frame's marked point and circle radius (pure pursuit's lookahead), in data units.
    pub markers: Option<Vec<([f64; 2], f64)>>,
}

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

/// Time of a frame for a title: enough decimals for the frame spacing.
pub fn title_for(template: &str, t: f64, decimals: usize) -> String {
    template.replace("{t}", &format!("{t:.decimals$}"))
}

/// The data extent to keep in view: every pose and every finite desired pose, grown by `reach`
/// (the robot's outline) on each side, as [x0, x1, y0, y1].
fn view_extent(run: &Run, reach: f64) -> [f64; 4] {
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
    reach: f64,
    decimals: usize,
) -> AxesLayout {
    let last_t = run.trajectory.t.last().copied().unwrap_or(0.0);
    let spec = AxesSpec {
        data: Some(view_extent(run, reach)),
        limits: cfg.axis,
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
fn frame_geometry(
    traj: &Trajectory,
    rows: &[usize],
    axes: &AxesLayout,
    origin: (f64, f64),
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
        if kept.len() <= MAX_PATH_POINTS || kept.len() <= rows.len() || !tol.is_finite() {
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

/// The desired path, dashed and clipped to the plot, and its legend entry.
fn reference_layer(
    reference: &[Pose],
    axes: &AxesLayout,
    cfg: &RenderSettings,
    width_px: f32,
) -> (Primitive, LegendEntry) {
    let dash = LineStyle::Dashed.dash_pattern(width_px);
    let mut points: Vec<[f32; 2]> = reference
        .iter()
        .filter(|p| p.is_finite())
        .map(|p| axes.to_px(p.x, p.y))
        .collect();
    // A long run's reference is thinned like its path, so its geometry stays bounded.
    if points.len() > decimate::THIN_ABOVE {
        let keep = decimate::by_distance_capped(&points, 0.25);
        points = keep.into_iter().map(|i| points[i]).collect();
    }
    let line = Primitive::Polyline {
        points,
        width_px,
        color: cfg.reference_color,
        dash: dash.clone(),
        closed: false,
        clip: Some(axes.plot),
    };
    let entry = LegendEntry {
        label: "Reference".into(),
        swatch: Swatch::Line {
            color: cfg.reference_color,
            width_px,
            dash,
        },
    };
    (line, entry)
}

/// Black squares at the path followers' waypoints, clipped to the plot, and their legend
/// entry; nothing when no segment has waypoints.
fn waypoint_layer(sim: &Simulation, axes: &AxesLayout) -> Option<(Vec<Primitive>, LegendEntry)> {
    let waypoints: Vec<[f64; 2]> = sim
        .segments
        .iter()
        .filter_map(|s| match &s.input {
            SegmentInput::Controlled(c) => Some(c.waypoints()),
            _ => None,
        })
        .flatten()
        .collect();
    if waypoints.is_empty() {
        return None;
    }
    let style = &axes.style;
    let (size, width_px, black) = (9.0 * style.unit, style.unit.max(1.0), [0.0, 0.0, 0.0, 1.0]);
    let squares = waypoints
        .iter()
        .flat_map(|w| {
            marker::primitives(
                Marker::Square,
                axes.to_px(w[0], w[1]),
                size,
                width_px,
                black,
                None,
            )
        })
        .map(|p| p.with_clip(axes.plot))
        .collect();
    let entry = LegendEntry {
        label: "Waypoints".into(),
        swatch: Swatch::Marker {
            marker: Marker::Square,
            color: black,
            width_px,
            fill: None,
            line: None,
        },
    };
    Some((squares, entry))
}

/// Pixel points the legend should avoid: the whole path, the robot's extent around it, and the
/// desired path.
fn legend_samples(run: &Run, axes: &AxesLayout, reach: f64) -> Vec<[f32; 2]> {
    let traj = &run.trajectory;
    // Every row of a run of ordinary length; a long run's rows evenly sampled, so the samples
    // stay bounded (the legend still sees the whole run's extent).
    let every = traj.len().div_ceil(decimate::THIN_ABOVE).max(1);
    let mut samples = Vec::with_capacity(traj.len().div_ceil(every) * 5);
    for p in traj.pose.iter().step_by(every) {
        samples.push(axes.to_px(p.x, p.y));
        for (dx, dy) in [(reach, 0.0), (-reach, 0.0), (0.0, reach), (0.0, -reach)] {
            samples.push(axes.to_px(p.x + dx * 0.7, p.y + dy * 0.7));
        }
    }
    if let Some(reference) = &run.reference {
        let every = reference.len().div_ceil(decimate::THIN_ABOVE).max(1);
        samples.extend(
            reference
                .iter()
                .step_by(every)
                .map(|p| axes.to_px(p.x, p.y)),
        );
    }
    samples
}

/// The static layers: under the data (background, grid, desired path, waypoints) and over it
/// (box, ticks, labels and the legend where the whole run covers least). A title is left out:
/// it changes per frame.
fn static_layers(
    sim: &Simulation,
    run: &Run,
    cfg: &RenderSettings,
    axes: &AxesLayout,
    reach: f64,
) -> (Vec<Primitive>, Vec<Primitive>) {
    let style = axes.style;
    // The renderer clears to white, the figure's colour: no full-frame rectangle to fill.
    let mut under = axes.background();
    let mut over: Vec<Primitive> = axes
        .foreground()
        .into_iter()
        .filter(|p| !matches!(p, Primitive::Text { size_px, .. } if *size_px == style.title_px && cfg.title.is_some()))
        .collect();
    let mut entries = vec![
        LegendEntry {
            label: "MR".into(),
            swatch: Swatch::Patch {
                fill: cfg.body_color,
            },
        },
        LegendEntry {
            label: "Path".into(),
            swatch: Swatch::Line {
                color: cfg.path_color,
                width_px: style.data_line_px,
                dash: None,
            },
        },
    ];
    // A desired path, where the run has one: dashed, under the path.
    if let Some(reference) = &run.reference {
        let (line, entry) = reference_layer(reference, axes, cfg, style.data_line_px);
        under.push(line);
        entries.push(entry);
    }
    if let Some((squares, entry)) = waypoint_layer(sim, axes) {
        under.extend(squares);
        entries.push(entry);
    }
    let legend = Legend::new(entries, axes);
    let place = legend.best_place(axes, &legend_samples(run, axes, reach));
    over.extend(legend.primitives(legend.rect_at(axes, place), axes));
    (under, over)
}

impl FramePlan {
    pub fn new(sim: &Simulation, run: &Run, cfg: &RenderSettings) -> Self {
        let traj = &run.trajectory;
        let robot = RobotShape::new(&sim.robot, cfg.body_length, cfg.body_width, cfg.body_color);
        let style = Style::for_size(cfg.width, cfg.height);
        let reach = robot.reach();
        let rows = frame_rows(traj.len(), cfg.stride);
        let markers = run
            .markers
            .as_ref()
            .map(|m| rows.iter().map(|&r| m[r]).collect());
        let frame_dt = sim.dt * cfg.stride as f64;
        let time_decimals = ticks::decimals_for((frame_dt * 1e9).round() / 1e9).min(6);
        let axes = run_axes(run, cfg, style, reach, time_decimals);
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
        let (frame_poses, path, path_count) = frame_geometry(traj, &rows, &axes, origin);
        let robot_local = robot.triangles(sx);
        let (under, over) = static_layers(sim, run, cfg, &axes, reach);
        Self {
            width: cfg.width,
            height: cfg.height,
            axes,
            under,
            over,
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
        }
    }

    /// What changes per frame besides the robot: the title, and a marked point with its circle.
    pub fn overlay(&self, traj: &Trajectory, frame: usize) -> Vec<Primitive> {
        let mut out: Vec<Primitive> = self.title_primitive(traj, frame).into_iter().collect();
        if let Some(([x, y], radius)) = self.markers.as_ref().map(|m| m[frame])
            && x.is_finite()
            && y.is_finite()
        {
            let c = self.axes.to_px(x, y);
            let r = (radius * self.axes.px_per_unit().0) as f32;
            let clip = self.axes.plot;
            let unit = self.axes.style.unit;
            if r.is_finite() && r > 0.0 {
                let ring: Vec<[f32; 2]> = (0..72)
                    .map(|i| {
                        let a = std::f32::consts::TAU * i as f32 / 72.0;
                        [c[0] + r * a.cos(), c[1] + r * a.sin()]
                    })
                    .collect();
                out.push(Primitive::Polyline {
                    points: ring,
                    width_px: unit.max(1.0),
                    color: [1.0, 0.0, 0.0, 1.0],
                    dash: None,
                    closed: true,
                    clip: Some(clip),
                });
            }
            out.extend(
                marker::primitives(
                    Marker::Point,
                    c,
                    10.0 * unit,
                    unit,
                    [0.0, 0.8, 0.0, 1.0],
                    None,
                )
                .into_iter()
                .map(|p| p.with_clip(clip)),
            );
        }
        out
    }

    /// Pixel box of frame `frame`'s marker and circle, if it has one.
    pub fn marker_rect(&self, frame: usize) -> Option<Rect> {
        let ([x, y], radius) = self.markers.as_ref()?[frame];
        if !(x.is_finite() && y.is_finite()) {
            return None;
        }
        let c = self.axes.to_px(x, y);
        let r = if radius.is_finite() {
            (radius * self.axes.px_per_unit().0) as f32
        } else {
            0.0
        } + 8.0 * self.axes.style.unit
            + 3.0;
        Some(Rect::around(c, r))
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
        let clip = self.axes.plot;
        let mut out = Vec::with_capacity(2 * self.robot.parts.len());
        let [x, y, psi] = self.frame_poses[frame];
        let (s, c) = psi.sin_cos();
        for part in &self.robot.parts {
            let points: Vec<[f32; 2]> = part
                .points
                .iter()
                .map(|p| {
                    let (lx, ly) = (p[0] as f32, p[1] as f32);
                    self.map.apply([x + c * lx - s * ly, y + s * lx + c * ly])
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
