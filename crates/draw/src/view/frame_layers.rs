//! The static layers of a run's frames, built once for the whole run: under the data the
//! background, grid, desired path and waypoint paths; over it the box, ticks, labels and the
//! legend, placed where the whole run (path, robot, reference, lookahead circles, waypoint
//! paths) leaves it free, with entries for the per-frame marks [`super::FramePlan::marks`]
//! draws. Pure layout, like the frame plan it belongs to.

use crate::draw::{Primitive, Rect};
use crate::plot::legend::{Legend, LegendEntry, Swatch};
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

/// Pixel points the legend should avoid: the whole path, the robot's extent around it, the
/// desired path, the lookahead circles about the robot and `extra` (the waypoint paths).
fn legend_samples(
    run: &Run,
    axes: &AxesLayout,
    reach: f64,
    extra: &[Vec<[f32; 2]>],
) -> Vec<[f32; 2]> {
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
    if let Some(markers) = &run.markers {
        for (p, (_, radius)) in traj.pose.iter().zip(markers).step_by(every) {
            if radius.is_finite() && *radius > 0.0 {
                samples.extend((0..8).map(|i| {
                    let a = std::f64::consts::FRAC_PI_4 * f64::from(i);
                    axes.to_px(p.x + radius * a.cos(), p.y + radius * a.sin())
                }));
            }
        }
    }
    for path in extra {
        crate::plot::figure::densify(path, 4.0, &mut samples);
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

/// The legend of runs drawn together: one entry per run (replacing the single run's "Path"),
/// and pixel points of the other runs the legend should avoid.
pub(super) struct LegendRuns {
    pub entries: Vec<LegendEntry>,
    pub samples: Vec<[f32; 2]>,
}

/// The static layers: under the data (background, grid, desired path, waypoints) and over it
/// (box, ticks, labels and the legend where the whole run covers least), and where the legend
/// went. A title is left out: it changes per frame. With `together`, the legend names every
/// run and avoids every run's path.
pub(super) fn static_layers(
    sim: &Simulation,
    run: &Run,
    cfg: &RenderSettings,
    axes: &AxesLayout,
    reach: f64,
    together: Option<&LegendRuns>,
    extra: &[LegendEntry],
) -> (Vec<Primitive>, Vec<Primitive>, Rect) {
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
    let legend = Legend::new(entries, axes);
    let mut samples = legend_samples(run, axes, reach, &waypoints);
    if let Some(t) = together {
        samples.extend_from_slice(&t.samples);
    }
    let place = legend.best_place(axes, &samples);
    let rect = legend.rect_at(axes, place);
    over.extend(legend.primitives(rect, axes));
    (under, over, rect)
}
