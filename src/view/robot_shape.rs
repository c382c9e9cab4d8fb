//! The robot as drawn: its body rectangle with a darker outline, each wheel as a bar along its
//! rolling direction at its real position, angle and radius (as in the paper's robot model
//! figure), and a heading mark. Built in the robot's own frame, in metres.

use crate::draw::color::{Rgba, darker};
use crate::draw::scene::{tessellate_polygon, tessellate_polyline};
use crate::draw::{Rect, Vertex};
use crate::kinematics::Robot;

const WHEEL_COLOR: Rgba = [0.2, 0.2, 0.2, 1.0];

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
    /// Drawn in order: body, wheels, heading mark.
    pub parts: Vec<ShapePart>,
}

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

impl RobotShape {
    pub fn new(robot: &Robot, length: f64, width: f64, color: Rgba) -> Self {
        let edge = darker(color, 0.5);
        let mut parts = vec![ShapePart {
            points: rect(0.0, 0.0, 0.0, length / 2.0, width / 2.0),
            fill: color,
            outline: Some((edge, 1.5)),
        }];
        if let Some(m) = &robot.wheels {
            for w in &m.wheels {
                let thick = (0.3 * w.radius).max(0.02 * length.min(width));
                parts.push(ShapePart {
                    points: rect(w.x, w.y, w.mount_angle, w.radius, thick / 2.0),
                    fill: WHEEL_COLOR,
                    outline: None,
                });
            }
        }
        let half_base = (0.3 * width).min(0.2 * length);
        parts.push(ShapePart {
            points: vec![
                [0.45 * length, 0.0],
                [0.1 * length, half_base],
                [0.1 * length, -half_base],
            ],
            fill: darker(color, 0.45),
            outline: None,
        });
        Self { parts }
    }

    /// Farthest point from the robot's centre, in metres (to fit axes to a run).
    pub fn reach(&self) -> f64 {
        self.parts
            .iter()
            .flat_map(|p| p.points.iter())
            .map(|q| q[0].hypot(q[1]))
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
