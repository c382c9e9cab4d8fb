//! The solid colours of a run's frames: every colour a [`FramePlan`] draws with (its static
//! layers, path, robot and per-frame overlays) and the white it clears to, as the 8-bit RGB a
//! fully covered pixel gets. An animated GIF reserves them in its palette, so each solid pixel
//! of a GIF frame is the same colour as in the PNG frame.

use super::FramePlan;
use crate::draw::Primitive;
use wmr_base::color::{Rgba, WHITE};
use wmr_model::kinematics::Trajectory;

/// Frames whose overlays are looked at (evenly spread, first and last included): an overlay's
/// colours are the same in every frame that has it, so a sample finds them.
const OVERLAY_SAMPLES: usize = 64;

/// A channel in 0..1 as 8 bits, as both renderers store it: tiny-skia rounds `v * 255` to the
/// nearest, and so does the GPU's conversion to an 8-bit unorm target.
pub fn channel_u8(v: f32) -> u8 {
    let v = if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        0.0
    };
    (v * 255.0).round() as u8
}

/// The 8-bit RGB of an opaque colour; `None` for a translucent one, which has no pixel colour
/// of its own (it blends with what lies under it).
pub fn opaque_rgb8(c: Rgba) -> Option<[u8; 3]> {
    (channel_u8(c[3]) == 255).then(|| [channel_u8(c[0]), channel_u8(c[1]), channel_u8(c[2])])
}

fn primitive_color(p: &Primitive) -> Rgba {
    match p {
        Primitive::FillPolygon { color, .. }
        | Primitive::Polyline { color, .. }
        | Primitive::Text { color, .. } => *color,
    }
}

/// The distinct opaque colours of `plan`'s frames of `traj`, as 8-bit RGB, in the order first
/// drawn (the background first): what a fully covered pixel of a frame shows.
pub fn solid_colors(plan: &FramePlan, traj: &Trajectory) -> Vec<[u8; 3]> {
    let frames = plan.rows.len();
    let mut colors = vec![WHITE];
    colors.extend(plan.under.iter().map(primitive_color));
    colors.push(plan.path_color);
    if frames > 0 {
        colors.extend(plan.robot_primitives(0).iter().map(primitive_color));
        colors.extend(plan.robot_local.iter().map(|v| v.color));
        for frame in [0, frames - 1] {
            colors.extend(plan.companion_primitives(frame).iter().map(primitive_color));
        }
        let samples = OVERLAY_SAMPLES.min(frames);
        for k in 0..samples {
            let frame = k * (frames - 1) / (samples - 1).max(1);
            colors.extend(plan.overlay(traj, frame).iter().map(primitive_color));
        }
    }
    colors.extend(plan.over.iter().map(primitive_color));
    colors.extend(plan.legend_layer.iter().map(primitive_color));
    let mut out: Vec<[u8; 3]> = Vec::new();
    for rgb in colors.into_iter().filter_map(opaque_rgb8) {
        if !out.contains(&rgb) {
            out.push(rgb);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channels_round_to_nearest_as_the_renderers_do() {
        assert_eq!(channel_u8(0.0), 0);
        assert_eq!(channel_u8(1.0), 255);
        // 0.5 * 255 = 127.5: MATLAB's darker green outline is (0, 128, 0).
        assert_eq!(channel_u8(0.5), 128);
        assert_eq!(channel_u8(0.45), 115);
        assert_eq!(channel_u8(f32::NAN), 0);
        assert_eq!(channel_u8(2.0), 255);
        assert_eq!(opaque_rgb8([0.0, 0.0, 1.0, 1.0]), Some([0, 0, 255]));
        assert_eq!(opaque_rgb8([0.0, 0.0, 1.0, 0.5]), None);
    }
}
