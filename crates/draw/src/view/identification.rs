//! The identification figure: measured (grey) against simulated (blue) v and w, as the
//! navigation assignment's figure 11. Pure layout over a fit; knows nothing of files or GPUs.

use crate::plot::figure::letter;
use crate::plot::{Axes, Figure, Series};
use wmr_model::dynamics::Fit;

/// Measured (grey) against simulated (blue) v and w, as the assignment's figure 11.
pub fn figure(t: &[f64], v: &[f64], w: &[f64], fit: &Fit, width: u32, height: u32) -> Figure {
    let grey = [0.6, 0.6, 0.6, 1.0];
    let axes = |title: &str, ylabel: &str, y: &[f64], y_hat: &[f64], pct: f64| Axes {
        title: Some(title.to_string()),
        xlabel: "t, [s]".into(),
        ylabel: ylabel.into(),
        grid: true,
        legend: true,
        series: vec![
            Series::new(Some("measured"), t.to_vec(), y.to_vec(), "-")
                .expect("\"-\" is a valid line spec")
                .with_color(grey),
            Series::new(
                Some(&format!("model, fit {pct:.1} %")),
                t.to_vec(),
                y_hat.to_vec(),
                "-",
            )
            .expect("\"-\" is a valid line spec")
            .with_color(letter("b")),
        ],
        ..Default::default()
    };
    Figure::new(
        width,
        height,
        vec![
            axes("linear velocity", "v, [m/s]", v, &fit.v_hat, fit.fit_v),
            axes("angular velocity", "w, [rad/s]", w, &fit.w_hat, fit.fit_w),
        ],
    )
}
