//! Marker shapes ('o', 's', 'd', '^', '+', 'x', '*', '.') as primitives around a pixel point,
//! and the pose mark: a notched arrowhead (a dart, [`DART`]) pointing along a heading, whose
//! sharp tip and notched back tell its direction at every angle (an equilateral triangle
//! reads as pointing along any of its three corners). The robot's heading mark is the same
//! dart ([`crate::view::RobotShape`]).

use crate::draw::Primitive;

use super::line_spec::Marker;
use crate::draw::Rgba;

fn ring(c: [f32; 2], r: f32, sides: usize, phase: f32) -> Vec<[f32; 2]> {
    (0..sides)
        .map(|i| {
            let a = phase + std::f32::consts::TAU * i as f32 / sides as f32;
            [c[0] + r * a.cos(), c[1] - r * a.sin()]
        })
        .collect()
}

/// The primitives of `marker` centred on `c`, `size` px across, drawn with lines `width` px wide;
/// closed shapes are filled with `fill` when given (MATLAB's MarkerFaceColor).
pub fn primitives(
    marker: Marker,
    c: [f32; 2],
    size: f32,
    width: f32,
    color: Rgba,
    fill: Option<Rgba>,
) -> Vec<Primitive> {
    let r = 0.5 * size;
    let closed = |points: Vec<[f32; 2]>| {
        let mut out = Vec::new();
        if let Some(f) = fill {
            out.push(Primitive::FillPolygon {
                points: points.clone(),
                color: f,
                clip: None,
            });
        }
        out.push(Primitive::Polyline {
            points,
            width_px: width,
            color,
            dash: None,
            closed: true,
            clip: None,
        });
        out
    };
    let line = |a: [f32; 2], b: [f32; 2]| Primitive::line(vec![a, b], width, color);
    match marker {
        Marker::Circle => closed(ring(c, r, 20, 0.0)),
        Marker::Square => closed(ring(
            c,
            r * std::f32::consts::SQRT_2 * 0.8,
            4,
            std::f32::consts::FRAC_PI_4,
        )),
        Marker::Diamond => closed(ring(c, r * 1.1, 4, 0.0)),
        Marker::TriangleUp => closed(ring(c, r * 1.1, 3, std::f32::consts::FRAC_PI_2)),
        Marker::Plus => vec![
            line([c[0] - r, c[1]], [c[0] + r, c[1]]),
            line([c[0], c[1] - r], [c[0], c[1] + r]),
        ],
        Marker::Cross => {
            let d = r * std::f32::consts::FRAC_1_SQRT_2;
            vec![
                line([c[0] - d, c[1] - d], [c[0] + d, c[1] + d]),
                line([c[0] - d, c[1] + d], [c[0] + d, c[1] - d]),
            ]
        }
        Marker::Star => {
            let d = r * std::f32::consts::FRAC_1_SQRT_2;
            vec![
                line([c[0] - r, c[1]], [c[0] + r, c[1]]),
                line([c[0], c[1] - r], [c[0], c[1] + r]),
                line([c[0] - d, c[1] - d], [c[0] + d, c[1] + d]),
                line([c[0] - d, c[1] + d], [c[0] + d, c[1] - d]),
            ]
        }
        Marker::Point => vec![Primitive::FillPolygon {
            points: ring(c, 0.35 * r + 0.5 * width, 12, 0.0),
            color,
            clip: None,
        }],
    }
}

/// The dart's outline pointing along +x, 1 long and [`DART_WIDTH`] wide, the point it marks
/// at the origin, 0.6 behind the tip (the back corners are nearer, so the tip is the point
/// farthest from it): the tip, one back corner, the notch, the other back corner (y up). Seen from the tip
/// every point is in view, so a triangle fan from the tip (the GPU's fill) covers it exactly;
/// it is also the union of two triangles, tip-corner-notch on each side.
pub const DART: [[f32; 2]; 4] = [
    [0.6, 0.0],
    [-0.4, 0.5 * DART_WIDTH],
    [-0.15, 0.0],
    [-0.4, -0.5 * DART_WIDTH],
];

/// The dart's width for a length of 1: much longer than wide, so its axis shows.
pub const DART_WIDTH: f32 = 0.42;

/// A pose mark: a dart ([`DART`]) `size` px long about `c`, pointing along `heading`
/// (radians counter-clockwise from the x axis, as in the data: pixel y points down), filled
/// with `fill` and outlined `width` px wide in `edge`.
pub fn pose(
    c: [f32; 2],
    heading: f32,
    size: f32,
    width: f32,
    fill: Rgba,
    edge: Rgba,
) -> Vec<Primitive> {
    let (s, co) = heading.sin_cos();
    // Along the heading and across it, in pixels (y down).
    let (d, n) = ([co, -s], [s, co]);
    let at = |a: f32, b: f32| {
        [
            c[0] + size * (a * d[0] + b * n[0]),
            c[1] + size * (a * d[1] + b * n[1]),
        ]
    };
    let points: Vec<[f32; 2]> = DART.iter().map(|p| at(p[0], p[1])).collect();
    vec![
        Primitive::FillPolygon {
            points: points.clone(),
            color: fill,
            clip: None,
        },
        Primitive::Polyline {
            points,
            width_px: width,
            color: edge,
            dash: None,
            closed: true,
            clip: None,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every point of a pose mark's outline at `heading`, in pixels.
    fn outline(heading: f32) -> Vec<[f32; 2]> {
        let mark = pose([100.0, 100.0], heading, 20.0, 1.0, [1.0; 4], [0.0; 4]);
        match &mark[1] {
            Primitive::Polyline { points, .. } => points.clone(),
            other => panic!("the outline comes second: {other:?}"),
        }
    }

    #[test]
    fn the_pose_mark_points_along_its_heading_at_every_angle() {
        for step in 0..24 {
            let heading = (15.0 * step as f32).to_radians();
            let pts = outline(heading);
            // Pixel y points down: the heading's direction in pixels.
            let dir = [heading.cos(), -heading.sin()];
            let along = |p: &[f32; 2]| (p[0] - 100.0) * dir[0] + (p[1] - 100.0) * dir[1];
            let across = |p: &[f32; 2]| -(p[0] - 100.0) * dir[1] + (p[1] - 100.0) * dir[0];
            let far = pts
                .iter()
                .max_by(|a, b| {
                    along(a)
                        .hypot(across(a))
                        .total_cmp(&along(b).hypot(across(b)))
                })
                .unwrap();
            assert!(
                across(far).abs() < 1e-3 && along(far) > 0.0,
                "heading {step} x 15 deg: farthest point {far:?}"
            );
            let span = |f: &dyn Fn(&[f32; 2]) -> f32| {
                let v: Vec<f32> = pts.iter().map(f).collect();
                v.iter().copied().fold(f32::MIN, f32::max)
                    - v.iter().copied().fold(f32::MAX, f32::min)
            };
            let (len, wid) = (span(&along), span(&across));
            assert!(len >= 2.0 * wid, "{len} long, {wid} wide");
            // The notch: a point behind the centre of the back corners, on the axis.
            assert!(pts.iter().any(|p| across(p).abs() < 1e-3 && along(p) < 0.0));
        }
    }
}
