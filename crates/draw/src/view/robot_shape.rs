//! The robot as drawn: its body rectangle with a darker outline, each wheel as a bar along its
//! rolling direction at its real position, angle and radius (as in the paper's robot model
//! figure), drawn over the body with a thin outline of its own, Swedish wheels with their
//! rollers, and a heading mark: the pose mark's dart ([`crate::plot::marker::DART`]), long and
//! notched along +x, so its direction reads the same at every heading. Built in the robot's
//! own frame, in metres.
//!
//! Rollers are drawn as the rollers on top of the wheel look from above: a roller touching the
//! ground at angle phi to the wheel's rolling direction (`kinematics::wheel`'s roller angle)
//! is at -phi on top (half a turn about the axle mirrors it), so the mecanum preset shows the
//! "X" its documentation names. An omni wheel (phi = 0, rollers along the rim) shows the gaps
//! between its rollers, across the wheel.
//!
//! Steerable wheels and castors turn relative to the body, so they are kept apart
//! ([`RobotShape::steered`]) and placed per frame at the run's steering angles, a castor with
//! the link from its steering axis to its wheel.

use crate::draw::scene::{tessellate_polygon, tessellate_polyline};
use crate::draw::{Rect, Vertex};
use crate::plot::marker::{DART, DART_WIDTH};
use wmr_base::color::{Rgba, darker};
use wmr_model::kinematics::wheel::WheelType;
use wmr_model::kinematics::{Robot, RobotKind, Wheel};

const WHEEL_COLOR: Rgba = [0.2, 0.2, 0.2, 1.0];
const WHEEL_EDGE: Rgba = [0.0, 0.0, 0.0, 1.0];
const ROLLER_COLOR: Rgba = [0.72, 0.72, 0.72, 1.0];
/// Strokes drawn across a Swedish wheel.
const ROLLER_STROKES: usize = 4;

/// A closed convex outline in the robot frame (x forward, y left, metres) and how it is drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapePart {
    pub points: Vec<[f64; 2]>,
    pub fill: Rgba,
    /// Outline colour and width in pixels.
    pub outline: Option<(Rgba, f32)>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RobotShape {
    /// Drawn in order: body, heading mark ([`HEADING_PARTS`] parts), then each fixed or
    /// Swedish wheel followed by its rollers.
    pub parts: Vec<ShapePart>,
    /// The steerable wheels and castors, in wheel order (the order of the steering angles).
    pub steered: Vec<SteeredShape>,
}

/// A wheel that turns about a vertical axis, drawn at its angle of the frame.
#[derive(Clone, Debug, PartialEq)]
pub struct SteeredShape {
    /// The steering axis in the robot frame (m).
    pub axis: [f64; 2],
    /// How far the wheel trails its axis (a castor's offset; 0 for a steerable wheel).
    pub offset: f64,
    /// The wheel's parts with its centre at the origin, rolling along +x.
    pub parts: Vec<ShapePart>,
}

/// How many parts the heading mark takes, after the body (the dart's two halves).
pub const HEADING_PARTS: usize = 2;

/// Share of the body's length the heading mark spans (less where the body is narrow).
const HEADING_LENGTH: f64 = 0.5;

/// Where the heading mark's tip is, as a share of the body's length ahead of its centre.
const HEADING_TIP: f64 = 0.45;

/// The heading mark of a body `length` x `width`: the dart along +x, as its two triangles
/// (tip, back corner, notch), at most [`HEADING_LENGTH`] of the length long and 0.8 of the
/// width wide, its tip [`HEADING_TIP`] of the length ahead of the centre: most of it lies
/// ahead of the centre, and the centre itself, in the dart's notch, shows the body's colour.
fn heading_mark(length: f64, width: f64) -> [Vec<[f64; 2]>; HEADING_PARTS] {
    let scale = (HEADING_LENGTH * length).min(0.8 * width / f64::from(DART_WIDTH));
    let shift = HEADING_TIP * length - scale * f64::from(DART[0][0]);
    let p = DART.map(|q| [shift + scale * f64::from(q[0]), scale * f64::from(q[1])]);
    [vec![p[0], p[1], p[2]], vec![p[0], p[2], p[3]]]
}

/// Width of a castor's link from its steering axis to its wheel (m per m of wheel radius).
const LINK_WIDTH: f64 = 0.25;

fn rect(cx: f64, cy: f64, angle: f64, half_len: f64, half_wid: f64) -> Vec<[f64; 2]> {
    let (s, c) = angle.sin_cos();
    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|(a, b)| {
            let (lx, ly) = (a * half_len, b * half_wid);
            [cx + c * lx - s * ly, cy + s * lx + c * ly]
        })
        .collect()
}

/// The direction of a wheel's roller strokes seen from above, in the wheel's frame (radians
/// from its rolling direction), or None for a wheel without rollers.
pub fn roller_stroke_angle(kind: RobotKind, wheel: &Wheel) -> Option<f64> {
    if wheel.roller_angle.abs() > 1e-9 {
        Some(-wheel.roller_angle)
    } else if matches!(kind, RobotKind::Omni3 | RobotKind::Omni4)
        || wheel.kind == WheelType::Swedish
    {
        Some(std::f64::consts::FRAC_PI_2)
    } else {
        None
    }
}

/// The part of convex polygon `poly` with `a x + b y <= c`.
fn clip_half_plane(poly: &[[f64; 2]], (a, b, c): (f64, f64, f64)) -> Vec<[f64; 2]> {
    let side = |p: [f64; 2]| a * p[0] + b * p[1] - c;
    let mut out = Vec::with_capacity(poly.len() + 1);
    for (i, &p) in poly.iter().enumerate() {
        let q = poly[(i + 1) % poly.len()];
        let (sp, sq) = (side(p), side(q));
        if sp <= 0.0 {
            out.push(p);
        }
        if (sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0) {
            let t = sp / (sp - sq);
            out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
        }
    }
    out
}

/// Roller strokes across a wheel `2 half_len` long and `2 half_wid` wide, in the wheel's frame:
/// thin bands at `angle` to its rolling direction, evenly spaced and cut to an inset of the
/// wheel's outline (so the outline stays whole).
fn roller_strokes(half_len: f64, half_wid: f64, angle: f64) -> Vec<Vec<[f64; 2]>> {
    let inset = 0.2 * half_wid;
    let (xi, yi) = (half_len - inset, half_wid - inset);
    let (s, c) = angle.sin_cos();
    // A stroke through (x0, 0) leaves the wheel's band |y| <= yi at x0 +- yi |cot|: spread the
    // strokes' centres over the length plus that, so the end strokes are cut like the others.
    let reach = if s.abs() > 1e-9 {
        yi * (c / s).abs()
    } else {
        0.0
    };
    let pitch = 2.0 * (xi + reach) / ROLLER_STROKES as f64;
    let half_stroke = 0.07 * half_len.min(2.0 * half_wid);
    let long = 2.0 * (half_len + half_wid);
    (0..ROLLER_STROKES)
        .filter_map(|k| {
            let x0 = -xi - reach + (k as f64 + 0.5) * pitch;
            let (dx, dy) = (c * long, s * long);
            let (nx, ny) = (-s * half_stroke, c * half_stroke);
            let band = vec![
                [x0 - dx - nx, -dy - ny],
                [x0 + dx - nx, dy - ny],
                [x0 + dx + nx, dy + ny],
                [x0 - dx + nx, -dy + ny],
            ];
            let cut = [
                (1.0, 0.0, xi),
                (-1.0, 0.0, xi),
                (0.0, 1.0, yi),
                (0.0, -1.0, yi),
            ]
            .into_iter()
            .fold(band, |p, h| clip_half_plane(&p, h));
            (cut.len() >= 3).then_some(cut)
        })
        .collect()
}

/// Wheel `w`'s bar, outlined, and its roller strokes, in the robot frame.
fn wheel_parts(kind: RobotKind, w: &Wheel, body_min: f64) -> Vec<ShapePart> {
    let rollers = roller_stroke_angle(kind, w);
    // Swedish wheels are about as wide as their radius; plain ones about half.
    let share = if rollers.is_some() { 1.0 } else { 0.5 };
    let half_wid = 0.5 * (share * w.radius).max(0.06 * body_min);
    let mut parts = vec![ShapePart {
        points: rect(w.x, w.y, w.mount_angle, w.radius, half_wid),
        fill: WHEEL_COLOR,
        outline: Some((WHEEL_EDGE, 1.0)),
    }];
    if let Some(angle) = rollers {
        let (s, c) = w.mount_angle.sin_cos();
        parts.extend(
            roller_strokes(w.radius, half_wid, angle)
                .into_iter()
                .map(|stroke| ShapePart {
                    points: stroke
                        .iter()
                        .map(|p| [w.x + c * p[0] - s * p[1], w.y + s * p[0] + c * p[1]])
                        .collect(),
                    fill: ROLLER_COLOR,
                    outline: None,
                }),
        );
    }
    parts
}

impl RobotShape {
    pub fn new(robot: &Robot, length: f64, width: f64, color: Rgba) -> Self {
        let edge = darker(color, 0.5);
        let mut parts = vec![ShapePart {
            points: rect(0.0, 0.0, 0.0, length / 2.0, width / 2.0),
            fill: color,
            outline: Some((edge, 1.5)),
        }];
        // The heading mark goes on the body, under the wheels: a wheel near the front stays whole.
        parts.extend(heading_mark(length, width).map(|points| ShapePart {
            points,
            fill: darker(color, 0.45),
            outline: None,
        }));
        let mut steered = Vec::new();
        if let Some(m) = &robot.wheels {
            for w in &m.wheels {
                if !w.kind.is_steered() {
                    parts.extend(wheel_parts(robot.kind, w, length.min(width)));
                    continue;
                }
                let centred = Wheel {
                    x: 0.0,
                    y: 0.0,
                    mount_angle: 0.0,
                    ..w.clone()
                };
                steered.push(SteeredShape {
                    axis: [w.x, w.y],
                    offset: match w.kind {
                        WheelType::Castor { offset } => offset,
                        _ => 0.0,
                    },
                    parts: wheel_parts(robot.kind, &centred, length.min(width)),
                });
            }
        }
        Self { parts, steered }
    }

    /// The heading mark's parts (the dart's two halves), in the robot frame.
    pub fn heading(&self) -> &[ShapePart] {
        &self.parts[1..1 + HEADING_PARTS]
    }

    /// The same shape with every outline (body, heading mark, wheels) `line_width` times as
    /// wide (`[render] line_width`).
    pub fn with_line_width(mut self, line_width: f32) -> Self {
        let parts = self.parts.iter_mut();
        let steered = self.steered.iter_mut().flat_map(|w| w.parts.iter_mut());
        for part in parts.chain(steered) {
            if let Some((_, width_px)) = &mut part.outline {
                *width_px *= line_width;
            }
        }
        self
    }

    /// The widest outline, in pixels: how far past [`RobotShape::reach`] an outline reaches,
    /// twice over.
    pub fn outline_px(&self) -> f32 {
        let steered = self.steered.iter().flat_map(|w| &w.parts);
        self.parts
            .iter()
            .chain(steered)
            .filter_map(|p| p.outline.map(|o| o.1))
            .fold(0.0, f32::max)
    }

    /// The steered wheels' parts in the robot frame with the wheels at `angles` (rad, rolling
    /// direction in the robot frame, in the order of [`RobotShape::steered`]): each wheel
    /// turned about its axis, a castor's behind it on its link.
    pub fn steered_parts(&self, angles: &[f64]) -> Vec<ShapePart> {
        let mut out = Vec::new();
        for (wheel, &angle) in self.steered.iter().zip(angles) {
            let (s, c) = angle.sin_cos();
            let centre = [
                wheel.axis[0] - wheel.offset * c,
                wheel.axis[1] - wheel.offset * s,
            ];
            if wheel.offset > 0.0 {
                let half = 0.5 * wheel.offset;
                let radius = wheel.parts[0]
                    .points
                    .iter()
                    .map(|p| p[0].abs())
                    .fold(0.0, f64::max);
                out.push(ShapePart {
                    points: rect(
                        wheel.axis[0] - half * c,
                        wheel.axis[1] - half * s,
                        angle,
                        half,
                        0.5 * LINK_WIDTH * radius,
                    ),
                    fill: WHEEL_EDGE,
                    outline: None,
                });
            }
            out.extend(wheel.parts.iter().map(|part| {
                ShapePart {
                    points: part
                        .points
                        .iter()
                        .map(|p| {
                            [
                                centre[0] + c * p[0] - s * p[1],
                                centre[1] + s * p[0] + c * p[1],
                            ]
                        })
                        .collect(),
                    ..part.clone()
                }
            }));
        }
        out
    }

    /// Farthest point from the robot's centre, in metres (to fit axes to a run).
    pub fn reach(&self) -> f64 {
        let steered = self.steered.iter().map(|w| {
            let size = w
                .parts
                .iter()
                .flat_map(|p| p.points.iter())
                .map(|q| q[0].hypot(q[1]))
                .fold(0.0, f64::max);
            w.axis[0].hypot(w.axis[1]) + w.offset + size
        });
        self.parts
            .iter()
            .flat_map(|p| p.points.iter())
            .map(|q| q[0].hypot(q[1]))
            .chain(steered)
            .fold(0.0, f64::max)
    }

    /// Triangles in the robot frame (metres); outlines are `width px / px_per_m` wide, which
    /// stays right after a rigid motion and the equal-scale data-to-pixel map.
    pub fn triangles(&self, px_per_m: f64) -> Vec<Vertex> {
        let mut out = Vec::new();
        for part in &self.parts {
            let pts: Vec<[f32; 2]> = part
                .points
                .iter()
                .map(|p| [p[0] as f32, p[1] as f32])
                .collect();
            tessellate_polygon(&pts, part.fill, &mut out);
            if let Some((color, width_px)) = part.outline {
                let w = (f64::from(width_px) / px_per_m) as f32;
                tessellate_polyline(&pts, w, color, None, true, &mut out);
            }
        }
        out
    }
}

/// The data-to-pixel map for coordinates taken relative to an origin (so f32 keeps its
/// precision far from zero): px = m0 * x + m1 * y + t.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine2 {
    pub m0: [f32; 2],
    pub m1: [f32; 2],
    pub t: [f32; 2],
}

impl Affine2 {
    pub fn apply(&self, p: [f32; 2]) -> [f32; 2] {
        [
            self.m0[0] * p[0] + self.m1[0] * p[1] + self.t[0],
            self.m0[1] * p[0] + self.m1[1] * p[1] + self.t[1],
        ]
    }
}

/// Places robot-frame triangles at pose (x, y, psi) (relative to the map's origin) and maps
/// them to pixels: the CPU twin of `shaders/pose_body.wgsl`.
pub fn place(local: &[Vertex], x: f32, y: f32, psi: f32, map: &Affine2, clip: Rect) -> Vec<Vertex> {
    let (s, c) = psi.sin_cos();
    local
        .iter()
        .map(|l| {
            let w = [
                x + c * l.pos[0] - s * l.pos[1],
                y + s * l.pos[0] + c * l.pos[1],
            ];
            Vertex {
                pos: map.apply(w),
                uv: l.uv,
                color: l.color,
                clip: clip.as_array(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The robot's wheels as drawn: for each bar (in wheel order), the roller strokes after it.
    fn wheels_of(shape: &RobotShape) -> Vec<(&ShapePart, Vec<&ShapePart>)> {
        let mut out: Vec<(&ShapePart, Vec<&ShapePart>)> = Vec::new();
        for part in &shape.parts {
            if part.fill == WHEEL_COLOR {
                out.push((part, Vec::new()));
            } else if part.fill == ROLLER_COLOR {
                out.last_mut().expect("rollers follow a wheel").1.push(part);
            }
        }
        out
    }

    /// Direction (radians, modulo pi) of a stroke's longest edge.
    fn stroke_angle(part: &ShapePart) -> f64 {
        let p = &part.points;
        let (a, b) = (0..p.len())
            .map(|i| (p[i], p[(i + 1) % p.len()]))
            .max_by(|x, y| {
                let l = |(a, b): &([f64; 2], [f64; 2])| (b[0] - a[0]).hypot(b[1] - a[1]);
                l(x).total_cmp(&l(y))
            })
            .unwrap();
        (b[1] - a[1])
            .atan2(b[0] - a[0])
            .rem_euclid(std::f64::consts::PI)
    }

    fn same_line(a: f64, b: f64) -> bool {
        let d = (a - b).rem_euclid(std::f64::consts::PI);
        d.min(std::f64::consts::PI - d) < 1e-9
    }

    /// Whether `q` lies in the convex polygon `poly` (either winding), to `tol`.
    fn inside(poly: &[[f64; 2]], q: [f64; 2], tol: f64) -> bool {
        let sides: Vec<f64> = (0..poly.len())
            .map(|i| {
                let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
                let len = (b[0] - a[0]).hypot(b[1] - a[1]);
                ((b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0])) / len
            })
            .collect();
        sides.iter().all(|&s| s >= -tol) || sides.iter().all(|&s| s <= tol)
    }

    #[test]
    fn mecanum_rollers_show_the_x_seen_from_above() {
        let robot = Robot::mecanum(0.05, 0.2, 0.15).unwrap();
        let shape = RobotShape::new(&robot, 0.5, 0.4, [0.0, 1.0, 0.0, 1.0]);
        let wheels = wheels_of(&shape);
        assert_eq!(wheels.len(), 4);
        // Front-left and rear-right on one diagonal of the X ("/", 45 deg from the body's x
        // axis), front-right and rear-left on the other (-45 deg), as the preset's
        // documentation pictures it.
        let x = [45.0_f64, -45.0, -45.0, 45.0].map(f64::to_radians);
        for ((bar, rollers), want) in wheels.iter().zip(x) {
            assert!(rollers.len() >= 3, "{} strokes", rollers.len());
            assert!(bar.outline.is_some());
            for r in rollers {
                assert!(same_line(stroke_angle(r), want), "{}", stroke_angle(r));
                assert!(r.points.iter().all(|&q| inside(&bar.points, q, 1e-12)));
            }
        }
    }

    #[test]
    fn omni_rollers_run_across_the_wheel_and_plain_wheels_have_none() {
        let robot = Robot::omni(3, 0.03, 0.15, 0.0).unwrap();
        let shape = RobotShape::new(&robot, 0.34, 0.34, [0.0, 1.0, 0.0, 1.0]);
        let wheels = robot.wheels.as_ref().unwrap();
        for ((bar, rollers), w) in wheels_of(&shape).iter().zip(&wheels.wheels) {
            assert!(rollers.len() >= 3);
            for r in rollers {
                let across = w.mount_angle + std::f64::consts::FRAC_PI_2;
                assert!(same_line(stroke_angle(r), across));
                assert!(r.points.iter().all(|&q| inside(&bar.points, q, 1e-12)));
            }
        }
        let diff = Robot::differential(0.2, 0.5).unwrap();
        let shape = RobotShape::new(&diff, 0.4, 1.0, [0.0, 1.0, 0.0, 1.0]);
        let wheels = wheels_of(&shape);
        assert_eq!(wheels.len(), 2);
        assert!(wheels.iter().all(|(_, rollers)| rollers.is_empty()));
    }

    #[test]
    fn wheels_are_drawn_after_the_body_and_are_a_visible_bar() {
        // The lecture's robot: wheels of radius 0.2 m centred on the body's long edges.
        let diff = Robot::differential(0.2, 0.5).unwrap();
        let shape = RobotShape::new(&diff, 0.4, 1.0, [0.0, 1.0, 0.0, 1.0]);
        let first_wheel = shape
            .parts
            .iter()
            .position(|p| p.fill == WHEEL_COLOR)
            .unwrap();
        assert!(first_wheel > 0, "the body comes first");
        assert!(
            shape.parts[..first_wheel]
                .iter()
                .any(|p| p.outline.is_some())
        );
        for (bar, _) in wheels_of(&shape) {
            let p = &bar.points;
            let (len, wid) = (
                (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]),
                (p[2][0] - p[1][0]).hypot(p[2][1] - p[1][1]),
            );
            assert!((len - 0.4).abs() < 1e-12, "2 a long: {len}");
            assert!(
                wid >= 0.5 * 0.2 - 1e-12,
                "at least half the radius wide: {wid}"
            );
        }
        // The bars reach past the body's edge: the shape's reach includes them.
        assert!(shape.reach() > 0.2_f64.hypot(0.5));
    }

    #[test]
    fn the_heading_mark_is_a_long_dart_pointing_forward_at_every_heading() {
        let diff = Robot::differential(0.2, 0.5).unwrap();
        for (length, width) in [(0.4, 1.0), (0.4, 0.2), (1.6, 0.3), (0.3, 0.3)] {
            let shape = RobotShape::new(&diff, length, width, [0.0, 1.0, 0.0, 1.0]);
            let mark = shape.heading();
            assert_eq!(mark.len(), HEADING_PARTS);
            for step in 0..24 {
                let psi = (15.0 * f64::from(step)).to_radians();
                let (s, c) = psi.sin_cos();
                let pts: Vec<[f64; 2]> = mark
                    .iter()
                    .flat_map(|p| p.points.iter())
                    .map(|p| [c * p[0] - s * p[1], s * p[0] + c * p[1]])
                    .collect();
                let along = |p: &[f64; 2]| p[0] * c + p[1] * s;
                let across = |p: &[f64; 2]| -p[0] * s + p[1] * c;
                let far = pts
                    .iter()
                    .max_by(|a, b| a[0].hypot(a[1]).total_cmp(&b[0].hypot(b[1])))
                    .unwrap();
                assert!(
                    across(far).abs() < 1e-9 && along(far) > 0.0,
                    "{length} x {width} at {step} x 15 deg: farthest {far:?}"
                );
                let span = |f: &dyn Fn(&[f64; 2]) -> f64| {
                    let v: Vec<f64> = pts.iter().map(f).collect();
                    v.iter().copied().fold(f64::MIN, f64::max)
                        - v.iter().copied().fold(f64::MAX, f64::min)
                };
                let (len, wid) = (span(&along), span(&across));
                assert!(len >= 2.0 * wid - 1e-12, "{len} long, {wid} wide");
                // On the body: inside its outline.
                assert!(mark.iter().flat_map(|p| p.points.iter()).all(|q| inside(
                    &shape.parts[0].points,
                    *q,
                    1e-12
                )));
            }
        }
    }
}
