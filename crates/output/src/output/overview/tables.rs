//! The overview page's tables: the runs at a glance, and per run the robot's model report
//! (wheels, A, W, C1, rank, Campion's type) and the summary (segments, control statistics,
//! motor sizing). A number shows rounded for reading, with the exact value `summary.json`
//! holds as its tooltip.

use std::fmt::Write as _;

use super::super::summary::{PoseJson, SegmentJson, Summary};
use super::{RunSection, escape};
use wmr_base::numfmt::Fixed;
use wmr_model::dynamics::sizing::Sizing;

/// A table cell for a number: `decimals` shown, the JSON value in the title.
fn num(x: f64, decimals: usize) -> String {
    format!(
        "<td class=\"n\" title=\"{}\">{}</td>",
        json_number(x),
        Fixed(x, decimals)
    )
}

/// A number as `summary.json` writes it (`null` for what JSON cannot hold).
pub(super) fn json_number(x: f64) -> String {
    serde_json::Value::from(x).to_string()
}

/// [`num`], or a dash for a value that does not apply (no turn radius when driving straight).
fn opt_num(x: Option<f64>, decimals: usize) -> String {
    x.map_or_else(
        || "<td class=\"n\" title=\"null\">–</td>".into(),
        |x| num(x, decimals),
    )
}

/// The runs side by side: robot, integration, final pose and path length.
pub(super) fn at_a_glance(s: &mut String, runs: &[RunSection], first: &Summary) {
    s.push_str("<div class=\"glance\">\n<h2>At a glance</h2>\n<table>\n<thead><tr><th></th>");
    for r in runs {
        let _ = write!(s, "<th scope=\"col\">{}</th>", escape(r.name));
    }
    s.push_str("</tr></thead>\n<tbody>\n");
    let mut row = |label: &str, cell: &dyn Fn(&Summary) -> String| {
        let _ = write!(s, "<tr><th scope=\"row\">{label}</th>");
        for r in runs {
            s.push_str(&cell(r.summary));
        }
        s.push_str("</tr>\n");
    };
    row("robot", &|m| format!("<td>{}</td>", escape(m.robot.kind)));
    row("integrator", &|m| format!("<td>{}</td>", m.sim.integrator));
    row("time step (s)", &|m| {
        format!("<td class=\"n\">{}</td>", json_number(m.sim.dt_s))
    });
    row("steps", &|m| {
        let early = if m.sim.ended_early {
            " (ended early)"
        } else {
            ""
        };
        format!("<td class=\"n\">{}{early}</td>", m.sim.steps)
    });
    row("duration (s)", &|m| num(m.sim.duration_s, 3));
    row("final x (m)", &|m| num(m.final_pose.x_m, 4));
    row("final y (m)", &|m| num(m.final_pose.y_m, 4));
    row("final ψ (rad)", &|m| num(m.final_pose.psi_rad, 4));
    row("final ψ (deg)", &|m| num(m.final_pose.psi_deg, 2));
    row("path length (m)", &|m| num(m.path_length_m, 4));
    s.push_str("</tbody>\n</table>\n");
    if first.segments.len() > 1 || runs.len() > 1 {
        s.push_str("<p class=\"note\">Hover over a number for its full precision.</p>\n");
    }
    s.push_str("</div>\n");
}

/// One run: the robot's model report, the segments, their control statistics, motor sizing.
pub(super) fn run_section(s: &mut String, run: &RunSection, several: bool) {
    let h = if several { "h3" } else { "h2" };
    s.push_str("<section class=\"run\">\n");
    if several {
        let _ = writeln!(s, "<h2>{}</h2>", escape(run.name));
    }
    let _ = writeln!(s, "<{h}>Robot model</{h}>");
    model(s, run);
    let _ = writeln!(s, "<{h}>Segments</{h}>");
    segments(s, &run.summary.segments);
    control(s, &run.summary.segments, h);
    if let Some(z) = run.motor_sizing {
        let _ = writeln!(s, "<{h}>Motor sizing</{h}>");
        sizing(s, z);
    }
    s.push_str("</section>\n");
}

/// The wheel table, A, W and C1, the rank and Campion's type: what `wmr model` prints.
fn model(s: &mut String, run: &RunSection) {
    let m = run.model;
    let _ = writeln!(
        s,
        "<p>{} robot: rank {}, {}; Campion type ({}, {}): <strong>{}</strong>; mobility {}, \
         steerability {}, maneuverability {}.</p>",
        escape(m.kind),
        m.rank,
        if m.omnidirectional {
            "omnidirectional (any body twist can be produced)"
        } else {
            "not omnidirectional (some twists, e.g. sideways motion, cannot be produced)"
        },
        m.mobility,
        m.steerability,
        escape(m.campion_description),
        m.mobility,
        m.steerability,
        m.maneuverability
    );
    if m.wheels.is_empty() {
        s.push_str("<p class=\"note\">No wheels: the inputs drive the body directly.</p>\n");
        return;
    }
    s.push_str(
        "<div class=\"wide\"><table>\n<thead><tr><th>#</th><th>wheel</th><th>type</th>\
         <th>driven</th><th>radius (m)</th><th>x (m)</th><th>y (m)</th><th>mount (deg)</th>\
         <th>roller (deg)</th><th>castor offset (m)</th></tr></thead>\n<tbody>\n",
    );
    for (i, w) in m.wheels.iter().enumerate() {
        let _ = writeln!(
            s,
            "<tr><td class=\"n\">{}</td><td>{}</td><td>{}</td><td>{}</td>{}{}{}{}{}{}</tr>",
            i + 1,
            escape(&w.name),
            w.kind,
            if w.driven { "yes" } else { "no" },
            num(w.radius_m, 4),
            num(w.x_m, 4),
            num(w.y_m, 4),
            num(w.mount_angle_deg, 2),
            num(w.roller_angle_deg, 2),
            opt_num(w.offset_m, 4)
        );
    }
    s.push_str("</tbody>\n</table></div>\n<div class=\"matrices\">\n");
    matrix(s, "A: ω = A ζ, ζ = (u, v, r)", &m.a);
    matrix(s, "W: ζ = W ω (least squares)", &m.w);
    if !m.c1.is_empty() {
        matrix(s, "C1: no sideways slip, C1 ζ = 0", &m.c1);
    }
    s.push_str("</div>\n");
}

fn matrix(s: &mut String, caption: &str, rows: &[Vec<f64>]) {
    let cols = rows.first().map_or(0, Vec::len);
    let _ = writeln!(
        s,
        "<table class=\"matrix\"><caption>{} ({} × {cols})</caption><tbody>",
        escape(caption),
        rows.len()
    );
    for r in rows {
        s.push_str("<tr>");
        for v in r {
            s.push_str(&num(*v, 4));
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</tbody></table>\n");
}

fn pose_cells(p: &PoseJson) -> String {
    format!("{}{}{}", num(p.x_m, 4), num(p.y_m, 4), num(p.psi_deg, 2))
}

/// One row per segment: its input, timing, body twist, turning radii and end pose.
fn segments(s: &mut String, segments: &[SegmentJson]) {
    let rear = segments
        .iter()
        .any(|g| g.rear_axle_turning_radius_m.is_some());
    let slip = segments.iter().any(|g| g.slip_m_s.is_some());
    s.push_str(
        "<div class=\"wide\"><table class=\"segments\">\n<thead><tr><th>#</th><th>label</th>\
         <th>input</th><th>start (s)</th><th>duration (s)</th><th>u (m/s)</th><th>v (m/s)</th>\
         <th>r (rad/s)</th><th>turn radius (m)</th>",
    );
    if rear {
        s.push_str("<th>rear-axle radius (m)</th>");
    }
    s.push_str("<th>wheel speeds (rad/s)</th>");
    if slip {
        s.push_str("<th>slip (m/s)</th>");
    }
    s.push_str("<th>end x (m)</th><th>end y (m)</th><th>end ψ (deg)</th></tr></thead>\n<tbody>\n");
    for g in segments {
        let speeds: Vec<String> = g
            .wheel_speeds_rad_s
            .iter()
            .map(|w| Fixed(*w, 3).to_string())
            .collect();
        let _ = write!(
            s,
            "<tr><td class=\"n\">{}</td><td>{}</td><td><code>{}</code></td>{}{}{}{}{}{}",
            g.index,
            g.label.as_deref().map_or_else(String::new, escape),
            escape(g.input),
            num(g.start_time_s, 3),
            num(g.duration_s, 3),
            num(g.body_twist.u_m_s, 4),
            num(g.body_twist.v_m_s, 4),
            num(g.body_twist.r_rad_s, 4),
            opt_num(g.turn_radius_m, 4)
        );
        if rear {
            s.push_str(&opt_num(g.rear_axle_turning_radius_m, 4));
        }
        let _ = write!(s, "<td class=\"n\">{}</td>", speeds.join(", "));
        if slip {
            s.push_str(&opt_num(g.slip_m_s, 4));
        }
        let _ = writeln!(s, "{}</tr>", pose_cells(&g.end_pose));
    }
    s.push_str("</tbody>\n</table></div>\n");
    if segments.iter().any(|g| g.control.is_some()) {
        s.push_str(
            "<p class=\"note\">u, v, r and the wheel speeds are each segment's first command; \
             closed-loop segments change them at every step.</p>\n",
        );
    }
}

/// The controllers' own numbers and notes, one small table per closed-loop segment.
fn control(s: &mut String, segments: &[SegmentJson], h: &str) {
    let with: Vec<_> = segments
        .iter()
        .filter_map(|g| g.control.as_ref().map(|c| (g, c)))
        .collect();
    if with.is_empty() {
        return;
    }
    let _ = writeln!(s, "<{h}>Control statistics</{h}>\n<div class=\"matrices\">");
    for (g, c) in with {
        let label = g
            .label
            .as_deref()
            .map_or_else(String::new, |l| format!(": {}", escape(l)));
        let _ = writeln!(
            s,
            "<div><table><caption>segment[{}]{label}</caption><tbody>",
            g.index
        );
        let mut notes = Vec::new();
        for (key, value) in c {
            match value {
                serde_json::Value::Number(n) => {
                    let x = n.as_f64().unwrap_or(f64::NAN);
                    let _ = writeln!(
                        s,
                        "<tr><th scope=\"row\">{}</th>{}</tr>",
                        escape(key),
                        num(x, 4)
                    );
                }
                serde_json::Value::Array(items) => {
                    notes.extend(items.iter().filter_map(|v| v.as_str()));
                }
                other => {
                    let _ = writeln!(
                        s,
                        "<tr><th scope=\"row\">{}</th><td>{}</td></tr>",
                        escape(key),
                        escape(&other.to_string())
                    );
                }
            }
        }
        s.push_str("</tbody></table>\n");
        if !notes.is_empty() {
            s.push_str("<ul class=\"notes\">\n");
            for n in notes {
                let _ = writeln!(s, "<li>{}</li>", escape(n));
            }
            s.push_str("</ul>\n");
        }
        s.push_str("</div>\n");
    }
    s.push_str("</div>\n");
}

/// The paper's motor sizing, from `[dynamics]`.
fn sizing(s: &mut String, z: &Sizing) {
    s.push_str("<table><tbody>\n");
    for (label, x, decimals) in [
        ("wheel acceleration, left (rad/s²)", z.alpha_left_rad_s2, 3),
        (
            "wheel acceleration, right (rad/s²)",
            z.alpha_right_rad_s2,
            3,
        ),
        (
            "torque as the paper computes it, masses as weights (N m)",
            z.torque_paper_nm,
            3,
        ),
        ("torque with masses in kg (N m)", z.torque_nm, 4),
        ("rolling resistance (N)", z.rolling_resistance_n, 3),
        ("top speed (m/s)", z.top_speed_m_s, 4),
        ("power (W)", z.power_w, 3),
    ] {
        let _ = writeln!(
            s,
            "<tr><th scope=\"row\">{label}</th>{}</tr>",
            num(x, decimals)
        );
    }
    s.push_str("</tbody></table>\n");
}
