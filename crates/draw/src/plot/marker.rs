//! Marker shapes ('o', 's', 'd', '^', '+', 'x', '*', '.') as primitives around a pixel point,
//! and the pose mark: a hollow triangle pointing along a heading.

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

/// A pose mark: a triangle `size` px long centred on `c`, pointing along `heading` (radians
/// counter-clockwise from the x axis, as in the data: pixel y points down), filled with `fill`
/// and outlined `width` px wide in `edge`.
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
    let points = vec![at(0.6, 0.0), at(-0.4, 0.24), at(-0.4, -0.24)];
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
