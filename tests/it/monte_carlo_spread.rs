//! What a Monte Carlo run (`[noise]`) tells the user of its spread (issue 29): the terminal's
//! line with the final standard deviations of x, y and psi (against the samples' end poses
//! stepped here one by one, and `summary.json`), silent under `-q`; `plots/path.png` with the
//! final cloud and its 95 % ellipse, named in the legend; `plots/spread.png`'s axis from 0.

use std::time::Duration;

use crate::common;
use wmr_app::kinematics::monte_carlo::{run_sample, w_columns};
use wmr_app::scenario::Scenario;
use wmr_app::view::monte_carlo::{CLOUD_COLOR, ELLIPSE_COLOR, FINAL_CLOUD_LABEL};

const LIMIT: Duration = Duration::from_secs(300);

fn run(dir: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "run",
        "lecture10-noisy",
        "--plots-only",
        "--renderer",
        "cpu",
        "--out",
        "o",
    ];
    args.extend_from_slice(extra);
    common::wmr_within(dir, &args, LIMIT)
}

/// The number after `name = ` in `line`.
fn value(line: &str, name: &str) -> f64 {
    let at = line
        .find(&format!("{name} = "))
        .unwrap_or_else(|| panic!("{name} in {line}"));
    let rest = &line[at + name.len() + 3..];
    let end = rest.find(' ').unwrap_or(rest.len());
    rest[..end]
        .parse()
        .unwrap_or_else(|e| panic!("{e}: {line}"))
}

/// Pixels within 40 levels (of 255) of `c` on every channel.
fn count(img: &image::RgbaImage, c: [f32; 4]) -> usize {
    let want = c.map(|v| (v * 255.0).round() as i32);
    img.pixels()
        .filter(|p| (0..3).all(|k| (i32::from(p.0[k]) - want[k]).abs() <= 40))
        .count()
}

#[test]
fn the_terminal_names_the_final_spread_and_path_png_draws_the_cloud() {
    let tmp = tempfile::tempdir().unwrap();
    let o = run(tmp.path(), &[]);
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let line = out
        .lines()
        .find(|l| l.starts_with("monte carlo: "))
        .unwrap_or_else(|| panic!("no spread line in\n{out}"));
    assert!(line.contains("500 samples"), "{line}");
    let (sx, sy, sp) = (value(line, "x"), value(line, "y"), value(line, "psi"));
    let deg = line.rsplit('(').next().unwrap();
    let sp_deg: f64 = deg.split(' ').next().unwrap().parse().unwrap();

    // Independently: every sample's end pose, stepped one by one, and their standard
    // deviations (the sample's, n - 1).
    let s = Scenario::from_path_or_builtin("lecture10-noisy").unwrap();
    let (sim, nz) = (&s.simulation, s.noise.as_ref().unwrap());
    let w = w_columns(sim);
    let ends: Vec<[f64; 3]> = (0..nz.samples as u32)
        .map(|i| {
            let e = run_sample(sim, nz, &w, i, &[]).unwrap().end;
            [e.x, e.y, e.psi]
        })
        .collect();
    let n = ends.len() as f64;
    let sd = |k: usize| {
        let mean = ends.iter().map(|e| e[k]).sum::<f64>() / n;
        let var = ends.iter().map(|e| (e[k] - mean).powi(2)).sum::<f64>() / (n - 1.0);
        var.sqrt()
    };
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("o/summary.json")).unwrap())
            .unwrap();
    let from_json = &json["monte_carlo"]["final_pose_std"];
    for (k, (shown, name)) in [(sx, "x"), (sy, "y"), (sp, "psi")].into_iter().enumerate() {
        // Four significant digits on the terminal.
        let tol = 6e-4 * shown.abs();
        let (mine, theirs) = (sd(k), from_json[k].as_f64().unwrap());
        assert!(
            (shown - mine).abs() <= tol,
            "{name}: terminal {shown}, independent {mine} (population sd {})",
            mine * ((n - 1.0) / n).sqrt()
        );
        assert!(
            (shown - theirs).abs() <= tol,
            "{name}: terminal {shown}, json {theirs}"
        );
    }
    assert!((sp_deg - sp.to_degrees()).abs() <= 6e-4 * sp_deg, "{line}");
    assert!(
        sx > 0.01 && sy > 0.01 && sp > 0.01,
        "a visible spread: {line}"
    );

    // path.png: the cloud's orange and the ellipse's purple, which a run without noise does
    // not have.
    let path = image::open(tmp.path().join("o/plots/path.png"))
        .unwrap()
        .to_rgba8();
    let (cloud, ellipse) = (count(&path, CLOUD_COLOR), count(&path, ELLIPSE_COLOR));
    let quiet = tempfile::tempdir().unwrap();
    let plain = common::wmr_within(
        quiet.path(),
        &[
            "run",
            "lecture10-spiral",
            "--plots-only",
            "--renderer",
            "cpu",
            "--out",
            "o",
            "-q",
        ],
        LIMIT,
    );
    assert!(plain.status.success());
    let plain = image::open(quiet.path().join("o/plots/path.png"))
        .unwrap()
        .to_rgba8();
    assert!(
        cloud > 300 && cloud > 20 * count(&plain, CLOUD_COLOR).max(1),
        "cloud pixels {cloud}, without noise {}",
        count(&plain, CLOUD_COLOR)
    );
    assert!(
        ellipse > 200 && ellipse > 20 * count(&plain, ELLIPSE_COLOR).max(1),
        "ellipse pixels {ellipse}, without noise {}",
        count(&plain, ELLIPSE_COLOR)
    );
}

#[test]
fn quiet_runs_print_no_spread_and_the_figures_have_the_cloud_and_a_zero_floor() {
    let tmp = tempfile::tempdir().unwrap();
    let o = run(tmp.path(), &["-q"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        o.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );

    // The figures as laid out: path's legend names the cloud, spread's y axis starts at 0.
    let s = Scenario::from_path_or_builtin("lecture10-noisy").unwrap();
    let run = s.simulation.run().unwrap();
    let mc = wmr_app::run::monte_carlo::run_monte_carlo(&s, &run, None, None)
        .unwrap()
        .unwrap();
    let cfg = &s.render;
    let mut plots =
        wmr_app::view::summary_plots(&s.simulation, &run, cfg, cfg.plot_width, cfg.plot_height);
    wmr_app::view::monte_carlo::add_final_cloud(&mut plots, &mc.run);
    let path = plots.iter().find(|p| p.name == "path").unwrap();
    let labels: Vec<_> = path.figure.axes[0]
        .series
        .iter()
        .filter_map(|s| s.label.clone())
        .collect();
    assert!(labels.iter().any(|l| l == FINAL_CLOUD_LABEL), "{labels:?}");
    assert!(
        labels.iter().any(|l| l.contains("95 % ellipse")),
        "{labels:?}"
    );
    let cloud = path.figure.axes[0]
        .series
        .iter()
        .find(|s| s.label.as_deref() == Some(FINAL_CLOUD_LABEL))
        .unwrap();
    assert_eq!(cloud.x.len(), mc.run.cloud_samples);
    assert!(mc.run.cloud_samples > 0);
    let spread = wmr_app::view::monte_carlo::spread_plot(&s.simulation, &mc.run, cfg);
    let layout = &spread.figure.layouts()[0];
    assert_eq!(layout.ylim.0, 0.0, "{:?}", layout.ylim);
    let top = mc
        .run
        .row_cov
        .iter()
        .flat_map(|c| (0..3).map(move |i| c[i][i].sqrt()))
        .fold(0.0, f64::max);
    assert!(layout.ylim.1 >= top, "{:?} below {top}", layout.ylim);
}
