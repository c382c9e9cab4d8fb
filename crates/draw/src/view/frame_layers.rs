//! The static layers of a run's frames, built once for the whole run: under the data the
//! background, grid, desired path and waypoint paths; over it the box, ticks and labels; and
//! last, over every per-frame mark, the legend, with entries for the marks
//! [`super::FramePlan::marks`] draws, placed where it hides the least of what the whole run
//! draws (path, robot at every frame, marks, reference, waypoints, other runs). Pure layout,
//! like the frame plan it belongs to.

use super::FramePlan;
use super::frame_plan::placed_parts;
use crate::draw::Primitive;
use crate::plot::legend::{Cover, Legend, LegendEntry, Swatch};
use crate::plot::{AxesLayout, LineStyle, Marker, decimate, marker};
use wmr_base::color::Rgba;
use wmr_model::kinematics::{Pose, Run, Simulation};
use wmr_model::scenario::RenderSettings;

/// The lookahead circle's and point's colours (MATLAB's red and a darker green).
pub(super) const LOOKAHEAD_CIRCLE: Rgba = [1.0, 0.0, 0.0, 1.0];
pub(super) const LOOKAHEAD_POINT: Rgba = [0.0, 0.8, 0.0, 1.0];
pub(super) const WAYPOINT_COLOR: Rgba = [0.0, 0.0, 0.0, 1.0];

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

/// Each path follower's waypoints, in pixels, one list per segment that has them.
fn waypoint_paths(sim: &Simulation, axes: &AxesLayout) -> Vec<Vec<[f32; 2]>> {
    sim.waypoint_lists()
        .iter()
        .map(|w| w.iter().map(|p| axes.to_px(p[0], p[1])).collect())
        .collect()
}

/// The path followers' waypoint paths, a thin black line through black squares at the
/// waypoints, clipped to the plot, and their legend entry; nothing when no segment has
/// waypoints.
fn waypoint_layer(
    paths: &[Vec<[f32; 2]>],
    axes: &AxesLayout,
) -> Option<(Vec<Primitive>, LegendEntry)> {
    if paths.is_empty() {
        return None;
    }
    let style = &axes.style;
    let (size, width_px) = (9.0 * style.unit, style.thin_px(1.0));
    let line_px = (0.5 * style.data_line_px).max(1.0);
    let mut out = Vec::new();
    for path in paths {
        if path.len() > 1 {
            out.push(Primitive::line(path.clone(), line_px, WAYPOINT_COLOR).with_clip(axes.plot));
        }
        out.extend(
            path.iter()
                .flat_map(|&w| {
                    marker::primitives(Marker::Square, w, size, width_px, WAYPOINT_COLOR, None)
                })
                .map(|p| p.with_clip(axes.plot)),
        );
    }
    let entry = LegendEntry {
        label: "Waypoints".into(),
        swatch: Swatch::Marker {
            marker: Marker::Square,
            color: WAYPOINT_COLOR,
            width_px: line_px,
            fill: None,
            line: Some(None),
        },
    };
    Some((out, entry))
}

/// Legend entries of the per-frame marks a run has: the desired pose, and pure pursuit's
/// lookahead circle and point.
fn mark_entries(run: &Run, cfg: &RenderSettings, unit: f32) -> Vec<LegendEntry> {
    let mut out = Vec::new();
    if run
        .reference
        .as_ref()
        .is_some_and(|r| r.iter().any(|p| p.is_finite()))
    {
        out.push(LegendEntry {
            label: "Desired pose".into(),
            swatch: Swatch::Pose {
                fill: cfg.reference_color,
                width_px: unit.max(1.0) * cfg.line_width,
            },
        });
    }
    if run
        .markers
        .as_ref()
        .is_some_and(|m| m.iter().any(|(p, _)| p[0].is_finite() && p[1].is_finite()))
    {
        out.push(LegendEntry {
            label: "Lookahead circle".into(),
            swatch: Swatch::Line {
                color: LOOKAHEAD_CIRCLE,
                width_px: unit.max(1.0) * cfg.line_width,
                dash: None,
            },
        });
        out.push(LegendEntry {
            label: "Lookahead point".into(),
            swatch: Swatch::Marker {
                marker: Marker::Point,
                color: LOOKAHEAD_POINT,
                width_px: unit,
                fill: None,
                line: None,
            },
        });
    }
    out
}

/// The legend of runs drawn together: one entry per run (replacing the single run's "Path"),
/// and pixel points of the other runs the legend should avoid.
pub(super) struct LegendRuns {
    pub entries: Vec<LegendEntry>,
    pub samples: Vec<[f32; 2]>,
}

/// The static layers of a run's frames, and what the legend is made of.
pub(super) struct StaticLayers {
    /// Background, grid, desired path, waypoints: under the data.
    pub under: Vec<Primitive>,
    /// Box, ticks, labels: over the data, under the frame's marks.
    pub over: Vec<Primitive>,
    /// The legend's entries, placed once the frames are planned ([`FramePlan::place_legend`]).
    pub entries: Vec<LegendEntry>,
    /// The data of `under` (desired path, waypoint paths and squares), which the legend
    /// should not hide.
    pub data: Vec<Primitive>,
}

/// The static layers: under the data (background, grid, desired path, waypoints) and over it
/// (box, ticks, labels), and the legend's entries. A title is left out: it changes per frame.
/// With `together`, the legend names every run.
pub(super) fn static_layers(
    sim: &Simulation,
    run: &Run,
    cfg: &RenderSettings,
    axes: &AxesLayout,
    together: Option<&LegendRuns>,
    extra: &[LegendEntry],
) -> StaticLayers {
    let style = axes.style;
    // The renderer clears to white, the figure's colour: no full-frame rectangle to fill.
    let mut under = axes.background();
    let data_from = under.len();
    let over: Vec<Primitive> = axes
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
    if let Some(t) = together {
        entries.truncate(1);
        entries.extend(t.entries.iter().cloned());
    }
    // A desired path, where the run has one: dashed, under the path.
    if let Some(reference) = &run.reference {
        let (line, entry) = reference_layer(reference, axes, cfg, style.data_line_px);
        under.push(line);
        entries.push(entry);
    }
    let waypoints = waypoint_paths(sim, axes);
    if let Some((marks, entry)) = waypoint_layer(&waypoints, axes) {
        under.extend(marks);
        entries.push(entry);
    }
    entries.extend(mark_entries(run, cfg, style.unit));
    entries.extend_from_slice(extra);
    let data = under[data_from..].to_vec();
    StaticLayers {
        under,
        over,
        entries,
        data,
    }
}

/// Most frames whose robots and marks the legend's placement looks at: a longer run's frames
/// evenly sampled (its first and last among them), so placing stays quick however long the
/// run; the path is looked at whole.
pub const LEGEND_FRAMES: usize = 2048;

impl FramePlan {
    /// Places the legend of `entries` where it hides the least of what the frames draw, over
    /// the whole run: the whole path, the robot at every frame, every frame's marks (steered
    /// wheels, lookahead circle and point, desired pose, Monte Carlo cloud and ellipse), the
    /// runs drawn together (paths, robots, and `together`'s points), and `data` (the desired
    /// path, the waypoints). Sets [`FramePlan::legend`] and [`FramePlan::legend_layer`], the
    /// layer drawn last, over every mark.
    pub(super) fn place_legend(
        &mut self,
        entries: Vec<LegendEntry>,
        data: &[Primitive],
        together: Option<&LegendRuns>,
    ) {
        let mut cover = Cover::new(self.axes.plot);
        data.iter().for_each(|p| cover.add_primitive(p));
        let path: Vec<[f32; 2]> = self.path.iter().map(|&p| self.map.apply(p)).collect();
        cover.add_line(&path, self.path_width_px, false);
        let clip = self.axes.plot;
        for c in &self.companions {
            let path: Vec<[f32; 2]> = c.path.iter().map(|&p| self.map.apply(p)).collect();
            cover.add_line(&path, self.path_width_px, false);
        }
        let frames = self.rows.len();
        let every = frames.div_ceil(LEGEND_FRAMES).max(1);
        let sampled = (0..frames).step_by(every).chain(frames.checked_sub(1));
        for f in sampled {
            let mut drawn = self.robot_primitives(f);
            drawn.extend(self.marks(f));
            for c in &self.companions {
                let pose = c.frame_poses[f];
                drawn.extend(placed_parts(&c.robot.parts, pose, &self.map, clip));
                if let Some(angles) = c.steering.get(f) {
                    let steered = c.robot.steered_parts(angles);
                    drawn.extend(placed_parts(&steered, pose, &self.map, clip));
                }
            }
            drawn.iter().for_each(|p| cover.add_primitive(p));
        }
        if let Some(t) = together {
            let r = 0.5 * self.path_width_px;
            t.samples.iter().for_each(|&q| cover.add_dot(q, r));
        }
        let legend = Legend::new(entries, &self.axes);
        let (_, rect) = legend.place(&self.axes, &cover);
        self.legend = rect;
        self.legend_layer = legend.primitives(rect, &self.axes);
    }
}
