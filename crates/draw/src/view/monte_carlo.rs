//! Monte Carlo samples as pictures: each frame's cloud of sampled positions (small dots) with
//! the 95 % covariance ellipse of (x, y) about their mean, the final cloud and ellipse added to
//! `plots/path.png`, and `plots/spread.png`, the standard deviations of x, y and psi against t
//! on an axis from 0.
//!
//! The cloud and the ellipse are part of a frame's marks ([`super::FramePlan::marks`]), so both
//! renderers draw them from these primitives and the GPU's redraw box covers them as it covers
//! every mark. Pure layout over a finished [`MonteCarloRun`]; an existing scenario without
//! `[noise]` has no cloud and draws exactly as before.

use crate::draw::{Primitive, Rect, color::Rgba};
use crate::plot::legend::{LegendEntry, Swatch};
use crate::plot::{Figure, Marker, Series, ticks};
use wmr_model::kinematics::monte_carlo::MonteCarloRun;
use wmr_model::kinematics::{Run, Simulation};
use wmr_model::scenario::RenderSettings;

use super::FramePlan;
use super::summary::{SummaryPlot, series, time_axes};

/// Chi-square quantile of 0.95 with 2 degrees of freedom: the 95 % ellipse is
/// (p - mean)^T cov^-1 (p - mean) = 5.991.
pub const CHI2_95_2DOF: f64 = 5.991;
/// Most sampled positions a frame draws (the first samples'); the statistics use all.
pub const MAX_CLOUD_DOTS: usize = 400;
/// The cloud's dots: MATLAB's second colour order entry (orange), opaque so the GIF's palette
/// keeps it.
pub const CLOUD_COLOR: Rgba = [0.85, 0.325, 0.098, 1.0];
/// The 95 % ellipse: MATLAB's purple (colour order entry 4).
pub const ELLIPSE_COLOR: Rgba = [0.494, 0.184, 0.556, 1.0];
/// Radius of a cloud dot at 800 x 800, in pixels.
const DOT_PX: f32 = 1.6;

/// What each frame draws of the samples.
#[derive(Clone, Debug, PartialEq)]
pub struct CloudFrames {
    /// Dots per frame.
    pub dots: usize,
    /// Frame after frame, `dots` sampled positions each (data units).
    pub points: Vec<[f64; 2]>,
    /// Each frame's mean (x, y) and (x, y) covariance [sxx, sxy, syy].
    pub ellipse: Vec<([f64; 2], [f64; 3])>,
}

impl CloudFrames {
    /// The frames' share of `mc`, whose rows must include every frame row of `rows`.
    pub fn new(mc: &MonteCarloRun, rows: &[usize]) -> Self {
        let dots = mc.cloud_samples.min(MAX_CLOUD_DOTS);
        let mut points = Vec::with_capacity(dots * rows.len());
        let mut ellipse = Vec::with_capacity(rows.len());
        for r in rows {
            let Ok(i) = mc.rows.binary_search(r) else {
                // Not a statistics row (it cannot happen for the frames' own rows): no cloud.
                points.extend(std::iter::repeat_n([f64::NAN; 2], dots));
                ellipse.push(([f64::NAN; 2], [f64::NAN; 3]));
                continue;
            };
            points.extend_from_slice(&mc.cloud_at(i)[..dots]);
            let (m, c) = (mc.row_mean[i], mc.row_cov[i]);
            ellipse.push(([m[0], m[1]], [c[0][0], c[0][1], c[1][1]]));
        }
        Self {
            dots,
            points,
            ellipse,
        }
    }
}

/// The 95 % ellipse of a 2 x 2 covariance [sxx, sxy, syy] about `mean`, as `n` points; `None`
/// when the covariance is not finite.
pub fn ellipse_points(mean: [f64; 2], cov: [f64; 3], n: usize) -> Option<Vec<[f64; 2]>> {
    let [a, b, c] = cov;
    if !(a.is_finite() && b.is_finite() && c.is_finite() && mean[0].is_finite()) {
        return None;
    }
    let half = 0.5 * (a - c);
    let root = half.hypot(b);
    let (l1, l2) = (0.5 * (a + c) + root, (0.5 * (a + c) - root).max(0.0));
    let angle = 0.5 * (2.0 * b).atan2(a - c);
    let (r1, r2) = ((CHI2_95_2DOF * l1).sqrt(), (CHI2_95_2DOF * l2).sqrt());
    let (s, co) = angle.sin_cos();
    Some(
        (0..n)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / n as f64;
                let (ex, ey) = (r1 * t.cos(), r2 * t.sin());
                [mean[0] + co * ex - s * ey, mean[1] + s * ex + co * ey]
            })
            .collect(),
    )
}

/// The legend's entries for the cloud and the ellipse.
pub(super) fn legend_entries(unit: f32) -> Vec<LegendEntry> {
    vec![
        LegendEntry {
            label: "Samples".into(),
            swatch: Swatch::Marker {
                marker: Marker::Point,
                color: CLOUD_COLOR,
                width_px: unit.max(1.0),
                fill: Some(CLOUD_COLOR),
                line: None,
            },
        },
        LegendEntry {
            label: "95 % ellipse".into(),
            swatch: Swatch::Line {
                color: ELLIPSE_COLOR,
                width_px: (1.5 * unit).max(1.0),
                dash: None,
            },
        },
    ]
}

impl FramePlan {
    /// The plan of `run` with `mc`'s cloud and ellipse drawn in every frame and named in the
    /// legend; `mc`'s rows must include the frames' rows.
    pub fn with_monte_carlo(
        sim: &Simulation,
        run: &Run,
        cfg: &RenderSettings,
        mc: &MonteCarloRun,
    ) -> Self {
        Self::build(sim, run, cfg, None, Some(mc))
    }

    /// Frame `frame`'s cloud of sampled positions and their 95 % ellipse, clipped to the plot;
    /// empty without `[noise]`.
    pub(super) fn cloud_marks(&self, frame: usize) -> Vec<Primitive> {
        let Some(cloud) = &self.monte_carlo else {
            return Vec::new();
        };
        let clip: Rect = self.axes.plot;
        let unit = self.axes.style.unit;
        let r = DOT_PX * unit.max(0.75);
        let mut out = Vec::with_capacity(cloud.dots + 1);
        let points = &cloud.points[frame * cloud.dots..(frame + 1) * cloud.dots];
        for p in points
            .iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
        {
            let c = self.axes.to_px(p[0], p[1]);
            let dot = (0..6)
                .map(|i| {
                    let a = std::f32::consts::TAU * i as f32 / 6.0;
                    [c[0] + r * a.cos(), c[1] + r * a.sin()]
                })
                .collect();
            out.push(Primitive::FillPolygon {
                points: dot,
                color: CLOUD_COLOR,
                clip: Some(clip),
            });
        }
        let (mean, cov) = cloud.ellipse[frame];
        if let Some(ring) = ellipse_points(mean, cov, 96) {
            let ring: Vec<[f32; 2]> = ring.iter().map(|p| self.axes.to_px(p[0], p[1])).collect();
            out.push(Primitive::Polyline {
                points: ring,
                width_px: (1.5 * unit).max(1.0),
                color: ELLIPSE_COLOR,
                dash: None,
                closed: true,
                clip: Some(clip),
            });
        }
        out
    }
}

/// Label of the final cloud in `path.png`'s legend.
pub const FINAL_CLOUD_LABEL: &str = "Samples at the end";
/// Label of the final 95 % ellipse in `path.png`'s legend.
pub const FINAL_ELLIPSE_LABEL: &str = "95 % ellipse at the end";

/// Adds `mc`'s final cloud of sampled positions (dots) and their 95 % ellipse to the figure
/// named `path` among `plots`, with legend entries, drawn before the start and end markers so
/// that those stay on top. No figure named `path`, or a run without kept samples, adds the
/// ellipse alone (or nothing).
pub fn add_final_cloud(plots: &mut [SummaryPlot], mc: &MonteCarloRun) {
    let Some(axes) = plots
        .iter_mut()
        .find(|p| p.name == "path")
        .and_then(|p| p.figure.axes.first_mut())
    else {
        return;
    };
    let mut added = Vec::with_capacity(2);
    let last = mc.rows.len().checked_sub(1);
    let cloud = last.map_or(&[][..], |i| mc.cloud_at(i));
    let (cx, cy): (Vec<f64>, Vec<f64>) = cloud
        .iter()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .map(|p| (p[0], p[1]))
        .unzip();
    if !cx.is_empty()
        && let Ok(s) = Series::new(Some(FINAL_CLOUD_LABEL), cx, cy, ".")
    {
        added.push(s.with_color(CLOUD_COLOR).filled(CLOUD_COLOR));
    }
    let m = mc.final_mean;
    let c = mc.final_cov;
    if let Some(mut ring) = ellipse_points([m[0], m[1]], [c[0][0], c[0][1], c[1][1]], 96) {
        ring.push(ring[0]);
        let (ex, ey) = ring.iter().map(|p| (p[0], p[1])).unzip();
        if let Ok(s) = Series::new(Some(FINAL_ELLIPSE_LABEL), ex, ey, "-") {
            added.push(s.with_color(ELLIPSE_COLOR));
        }
    }
    let at = axes
        .series
        .iter()
        .position(|s| s.label.as_deref() == Some("Start"))
        .unwrap_or(axes.series.len());
    axes.series.splice(at..at, added);
}

/// `plots/spread.png`: the samples' standard deviations of x, y and psi against t, on a y axis
/// from 0 (a standard deviation is never negative).
pub fn spread_plot(sim: &Simulation, mc: &MonteCarloRun, cfg: &RenderSettings) -> SummaryPlot {
    let t: Vec<f64> = mc.rows.iter().map(|&r| r as f64 * sim.dt).collect();
    let sd =
        |i: usize| -> Vec<f64> { mc.row_cov.iter().map(|c| c[i][i].max(0.0).sqrt()).collect() };
    let unit = &cfg.length_unit;
    let title = format!(
        "{}: spread of {} samples",
        crate::draw::tex::escape(&sim.name),
        mc.samples
    );
    let mut axes = time_axes(
        title,
        &format!("σ of x, y [{unit}], ψ [rad]"),
        vec![
            series(&format!("σx, [{unit}]"), &t, sd(0), "r-"),
            series(&format!("σy, [{unit}]"), &t, sd(1), "b--"),
            series("σψ, [rad]", &t, sd(2), "m-"),
        ],
    );
    axes.limits = spread_limits(&t, &[sd(0), sd(1), sd(2)]);
    SummaryPlot {
        name: "spread",
        figure: Figure::new(cfg.plot_width, cfg.plot_height, vec![axes])
            .with_font_scale(cfg.font_scale)
            .with_line_width(cfg.line_width),
    }
}

/// The spread plot's limits: round ones about the data, as a fitted axes has, but the y axis
/// from exactly 0 (fitting would pad below the zero of the first row). None without data.
fn spread_limits(t: &[f64], sds: &[Vec<f64>]) -> Option<[f64; 4]> {
    let finite = |v: &&f64| v.is_finite();
    let (t0, t1) = t
        .iter()
        .filter(finite)
        .fold(None, |acc: Option<(f64, f64)>, &v| {
            Some(acc.map_or((v, v), |(a, b)| (a.min(v), b.max(v))))
        })?;
    let top = sds
        .iter()
        .flatten()
        .filter(finite)
        .fold(0.0f64, |a, &v| a.max(v));
    let (x0, x1) = ticks::nice_limits(t0, t1, 7);
    // The same room above the top as a fitted axes leaves; an all-zero spread gets 0 to 1.
    let (_, y1) = if top > 0.0 {
        ticks::nice_limits(0.0, top * 1.01, 7)
    } else {
        (0.0, 1.0)
    };
    Some([x0, x1, 0.0, y1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ellipse_of_a_diagonal_covariance_has_the_chi_square_radii() {
        // sxx = 4, syy = 1: semi-axes sqrt(5.991 * 4) along x and sqrt(5.991) along y.
        let ring = ellipse_points([1.0, 2.0], [4.0, 0.0, 1.0], 4).unwrap();
        let rx = (CHI2_95_2DOF * 4.0).sqrt();
        let ry = CHI2_95_2DOF.sqrt();
        assert!((ring[0][0] - (1.0 + rx)).abs() < 1e-12 && (ring[0][1] - 2.0).abs() < 1e-12);
        assert!((ring[1][0] - 1.0).abs() < 1e-12 && (ring[1][1] - (2.0 + ry)).abs() < 1e-12);
    }

    #[test]
    fn every_ellipse_point_is_on_the_chi_square_contour() {
        // A correlated covariance: each point p satisfies (p - m)^T C^-1 (p - m) = 5.991.
        let (m, c) = ([0.5, -0.25], [0.3, 0.12, 0.1]);
        let det = c[0] * c[2] - c[1] * c[1];
        for p in ellipse_points(m, c, 37).unwrap() {
            let (dx, dy) = (p[0] - m[0], p[1] - m[1]);
            let q = (c[2] * dx * dx - 2.0 * c[1] * dx * dy + c[0] * dy * dy) / det;
            assert!((q - CHI2_95_2DOF).abs() < 1e-9, "{q}");
        }
        assert!(ellipse_points([f64::NAN, 0.0], c, 8).is_none());
    }

    #[test]
    fn the_spread_axis_starts_at_zero() {
        let t = [0.0, 5.0, 10.0];
        let l = spread_limits(&t, &[vec![0.0, 0.02, 0.041], vec![0.0, 0.01, 0.02]]).unwrap();
        assert_eq!(l[2], 0.0);
        assert!(l[3] >= 0.041 && l[3] <= 0.06, "{l:?}");
        assert_eq!((l[0], l[1]), (0.0, 10.0));
        assert_eq!(spread_limits(&t, &[vec![0.0; 3]]).unwrap()[2..], [0.0, 1.0]);
        assert!(spread_limits(&[], &[]).is_none());
    }
}
