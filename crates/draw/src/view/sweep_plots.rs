//! The plots of a sweep: each metric against each swept key whose values are numbers, one
//! line per combination of the other keys' values (in the order the variants first show it),
//! from the table alone, so a merged sweep draws what the unsharded one drew. Pure layout over
//! table cells; knows nothing of runs, files or renderers.

use crate::plot::{Axes, Figure, Series};

/// Plot size in pixels: fixed, so every sweep of the same table draws the same bytes.
pub const SWEEP_PLOT_SIZE: (u32, u32) = (800, 600);
/// The most lines a plot names in its legend; more are drawn unnamed.
const MAX_LEGEND: usize = 8;
/// The most lines a plot draws (the first, in variant order; the title says how many are
/// left out), so that a sweep of many combinations draws in bounded time and memory.
pub const MAX_LINES: usize = 400;
/// The most points a plot marks with circles; past that, lines only.
pub const MAX_MARKED_POINTS: usize = 2000;

/// A column of `sweep.csv`: its header and its cells, one per variant, in variant order.
pub struct Column<'a> {
    pub name: &'a str,
    pub cells: Vec<&'a str>,
}

/// One sweep plot: `name` is the PNG's stem in `plots/`.
pub struct SweepPlot {
    pub name: String,
    pub figure: Figure,
}

/// `segment[0].wheel_speeds[1]` -> `segment_0_wheel_speeds_1`, for file names.
pub fn slug(key: &str) -> String {
    let mut out = String::new();
    for c in key.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c);
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    out.trim_matches('_').to_string()
}

/// Readable names and units of the metrics of `sweep.csv`.
const METRIC_NAMES: [(&str, &str, &str); 8] = [
    ("final_x_m", "final x", "m"),
    ("final_y_m", "final y", "m"),
    ("final_psi_rad", "final heading ψ", "rad"),
    ("path_length_m", "path length", "m"),
    ("tracking_error_max_m", "max tracking error", "m"),
    ("tracking_error_rms_m", "RMS tracking error", "m"),
    ("time_to_goal_s", "time to goal", "s"),
    ("saturation_time_s", "saturation time", "s"),
];

/// Readable names and units of the scenario keys a sweep varies, by the key's last name.
const KEY_NAMES: [(&str, &str, &str); 27] = [
    ("wheel_radius", "wheel radius", "m"),
    ("half_track", "half track", "m"),
    ("track_width", "track width", "m"),
    ("half_wheelbase", "half wheelbase", "m"),
    ("wheelbase", "wheelbase", "m"),
    ("center_distance", "centre distance", "m"),
    ("first_wheel_angle_deg", "first wheel angle", "°"),
    ("gear_ratio", "gear ratio", ""),
    ("radius", "radius", "m"),
    ("offset", "offset", "m"),
    ("dt", "time step dt", "s"),
    ("duration", "duration", "s"),
    ("wheel_speeds", "wheel speed", "rad/s"),
    ("max_wheel_speed", "max wheel speed", "rad/s"),
    ("motor_rpm", "motor speed", "rpm"),
    ("pwm", "PWM", "%"),
    ("gain", "gain", ""),
    ("steering_deg", "steering angle", "°"),
    ("steering_rate_deg_s", "steering rate", "°/s"),
    ("psi_deg", "ψ", "°"),
    ("x", "x", "m"),
    ("y", "y", "m"),
    ("lookahead", "lookahead", "m"),
    ("speed", "speed", "m/s"),
    ("max_angular_speed", "max angular speed", "rad/s"),
    ("accel", "acceleration", ""),
    ("decel", "deceleration", ""),
];

/// Unit suffixes of column and key names, and the units they stand for.
const SUFFIXES: [(&str, &str); 6] = [
    ("_m_s", "m/s"),
    ("_rad_s", "rad/s"),
    ("_deg", "°"),
    ("_rad", "rad"),
    ("_m", "m"),
    ("_s", "s"),
];

/// A name without underscores: `max_angular_speed` -> `max angular speed`.
fn spaced(name: &str) -> String {
    name.replace('_', " ")
}

/// A metric's readable name and unit: from the table, else the column name with its unit
/// suffix taken off (`lap_time_s` -> ("lap time", "s")).
fn metric_name(column: &str) -> (String, String) {
    if let Some((_, name, unit)) = METRIC_NAMES.iter().find(|m| m.0 == column) {
        return (name.to_string(), unit.to_string());
    }
    for (suffix, unit) in SUFFIXES {
        if let Some(stem) = column.strip_suffix(suffix).filter(|s| !s.is_empty()) {
            return (spaced(stem), unit.to_string());
        }
    }
    (spaced(column), String::new())
}

/// A swept key's readable name and unit: its last name from the table (or without its unit
/// suffix) with its index, after the names before it that tell which one
/// (`segment[0].wheel_speeds[1]` -> ("segment[0] wheel speed [1]", "rad/s"),
/// `robot.wheel_radius` -> ("wheel radius", "m")).
pub fn key_name(key: &str) -> (String, String) {
    let parts: Vec<&str> = key.split('.').collect();
    let (last, context) = parts.split_last().unwrap_or((&key, &[]));
    let (stem, index) = match last.find('[') {
        Some(i) => (&last[..i], format!(" {}", &last[i..])),
        None => (*last, String::new()),
    };
    let (name, unit) = match KEY_NAMES.iter().find(|k| k.0 == stem) {
        Some((_, name, unit)) => (name.to_string(), unit.to_string()),
        None => metric_name(stem),
    };
    let roots = ["robot", "sim", "render", "dynamics", "noise"];
    let mut words: Vec<String> = context
        .iter()
        .filter(|c| !roots.contains(c))
        .map(|c| spaced(c))
        .collect();
    words.push(format!("{name}{index}"));
    (words.join(" "), unit)
}

/// An axis label: `name (unit)`, or the name alone without a unit.
fn label((name, unit): &(String, String)) -> String {
    if unit.is_empty() {
        name.clone()
    } else {
        format!("{name} ({unit})")
    }
}

fn numbers(cells: &[&str]) -> Option<Vec<f64>> {
    cells
        .iter()
        .map(|c| c.parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect()
}

/// Every metric against every numeric key; a metric with no value in any variant, and a key
/// whose values are not all numbers (an integrator's name, say), get no plot.
pub fn sweep_plots(keys: &[Column], metrics: &[Column]) -> Vec<SweepPlot> {
    let mut out = Vec::new();
    for (k, key) in keys.iter().enumerate() {
        let Some(x) = numbers(&key.cells) else {
            continue;
        };
        let others: Vec<&Column> = keys
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != k)
            .map(|(_, c)| c)
            .collect();
        let groups = group_rows(&others, x.len());
        for m in metrics {
            let y: Vec<f64> = m
                .cells
                .iter()
                .map(|c| c.parse().unwrap_or(f64::NAN))
                .collect();
            if !y.iter().any(|v: &f64| v.is_finite()) {
                continue;
            }
            out.push(SweepPlot {
                name: format!("{}-vs-{}", m.name, slug(key.name)),
                figure: figure(key.name, m.name, &x, &y, &groups),
            });
        }
    }
    out
}

/// Rows grouped by the other keys' cells: (label, rows), groups in order of first row.
fn group_rows(others: &[&Column], rows: usize) -> Vec<(String, Vec<usize>)> {
    let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
    let mut index = std::collections::HashMap::new();
    for r in 0..rows {
        let label = others
            .iter()
            .map(|c| {
                format!(
                    "{} = {}",
                    crate::draw::tex::escape(&key_name(c.name).0),
                    crate::draw::tex::escape(c.cells[r])
                )
            })
            .collect::<Vec<_>>()
            .join(", ");
        let g = *index.entry(label.clone()).or_insert_with(|| {
            groups.push((label, Vec::new()));
            groups.len() - 1
        });
        groups[g].1.push(r);
    }
    groups
}

fn figure(
    key: &str,
    metric: &str,
    x: &[f64],
    y: &[f64],
    groups: &[(String, Vec<usize>)],
) -> Figure {
    let named = groups.len() > 1 && groups.len() <= MAX_LEGEND;
    let drawn = &groups[..groups.len().min(MAX_LINES)];
    let marked = drawn.iter().map(|(_, rows)| rows.len()).sum::<usize>() <= MAX_MARKED_POINTS;
    let series = drawn
        .iter()
        .map(|(label, rows)| {
            let mut pts: Vec<(f64, f64)> = rows
                .iter()
                .map(|&r| (x[r], y[r]))
                .filter(|(_, v)| v.is_finite())
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let label = named.then_some(label.as_str());
            let spec = if pts.len() > 200 || !marked {
                "-"
            } else {
                "-o"
            };
            Series::new(
                label,
                pts.iter().map(|p| p.0).collect(),
                pts.iter().map(|p| p.1).collect(),
                spec,
            )
            .expect("built-in line specs are valid")
        })
        .collect();
    let (w, h) = SWEEP_PLOT_SIZE;
    // The readable names are names, not TeX labels (a fallback keeps what it does not know).
    let literal = |(name, unit): (String, String)| (crate::draw::tex::escape(&name), unit);
    let (key, metric) = (literal(key_name(key)), literal(metric_name(metric)));
    Figure::new(
        w,
        h,
        vec![Axes {
            title: Some(if drawn.len() < groups.len() {
                format!(
                    "{} against {} (first {} of {} lines)",
                    metric.0,
                    key.0,
                    drawn.len(),
                    groups.len()
                )
            } else {
                format!("{} against {}", metric.0, key.0)
            }),
            xlabel: label(&key),
            ylabel: label(&metric),
            grid: true,
            legend: named,
            series,
            ..Default::default()
        }],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn col<'a>(name: &'a str, cells: &[&'a str]) -> Column<'a> {
        Column {
            name,
            cells: cells.to_vec(),
        }
    }

    #[test]
    fn one_line_per_value_of_the_other_keys() {
        let keys = [
            col("a", &["1", "1", "2", "2", "3", "3"]),
            col(
                "sim.integrator",
                &["euler", "rk4", "euler", "rk4", "euler", "rk4"],
            ),
        ];
        let metrics = [
            col("m", &["10", "11", "20", "21", "30", ""]),
            col("none", &["", "", "", "", "", ""]),
        ];
        let plots = sweep_plots(&keys, &metrics);
        // `sim.integrator` is not numeric and `none` has no value: one plot.
        assert_eq!(plots.len(), 1);
        assert_eq!(plots[0].name, "m-vs-a");
        let ax = &plots[0].figure.axes[0];
        assert_eq!(ax.series.len(), 2);
        assert_eq!(ax.series[0].label.as_deref(), Some("integrator = euler"));
        assert_eq!(ax.series[0].x, [1.0, 2.0, 3.0]);
        assert_eq!(ax.series[0].y, [10.0, 20.0, 30.0]);
        // The empty cell is left out, not drawn as zero.
        assert_eq!(ax.series[1].x, [1.0, 2.0]);
        assert_eq!(ax.series[1].y, [11.0, 21.0]);
        assert!(ax.legend);
    }

    #[test]
    fn a_single_key_draws_one_unnamed_line_sorted_by_value() {
        let plots = sweep_plots(&[col("k", &["3", "1", "2"])], &[col("m", &["9", "1", "4"])]);
        let ax = &plots[0].figure.axes[0];
        assert_eq!(ax.series.len(), 1);
        assert_eq!(ax.series[0].label, None);
        assert_eq!(ax.series[0].x, [1.0, 2.0, 3.0]);
        assert_eq!(ax.series[0].y, [1.0, 4.0, 9.0]);
        assert!(!ax.legend);
    }

    #[test]
    fn axes_are_labelled_with_readable_names_and_units() {
        let plots = sweep_plots(
            &[col("robot.wheel_radius", &["0.03", "0.05"])],
            &[col("tracking_error_rms_m", &["0.1", "0.2"])],
        );
        let ax = &plots[0].figure.axes[0];
        assert_eq!(plots[0].name, "tracking_error_rms_m-vs-robot_wheel_radius");
        assert_eq!(ax.xlabel, "wheel radius (m)");
        assert_eq!(ax.ylabel, "RMS tracking error (m)");
        assert_eq!(
            ax.title.as_deref(),
            Some("RMS tracking error against wheel radius")
        );
        let label_of = |k: &str| label(&key_name(k));
        assert_eq!(
            label_of("segment[0].wheel_speeds[1]"),
            "segment[0] wheel speed [1] (rad/s)"
        );
        assert_eq!(label_of("sim.dt"), "time step dt (s)");
        assert_eq!(label_of("sim.initial_pose.psi_deg"), "initial pose ψ (°)");
        // Unknown names: underscores become spaces, a unit suffix the unit.
        assert_eq!(label_of("segment[2].foo_bar_m"), "segment[2] foo bar (m)");
        assert_eq!(label(&metric_name("lap_time_s")), "lap time (s)");
        assert_eq!(label(&metric_name("count")), "count");
    }

    #[test]
    fn slugs_are_plain_file_names() {
        assert_eq!(
            slug("segment[0].wheel_speeds[1]"),
            "segment_0_wheel_speeds_1"
        );
        assert_eq!(slug("sim.dt"), "sim_dt");
    }
}
