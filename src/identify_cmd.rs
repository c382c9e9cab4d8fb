//! `wmr identify`: encoder record in, grey-box model out (a TOML snippet, a report and the
//! measured-against-simulated plot); and `--synthesize`, which writes a record from known
//! parameters. File formats live here; the math is in [`crate::dynamics`].

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::Error;
use crate::dynamics::{self, Fit, IdentifyInput, Params, SynthesisInput};
use crate::output;
use crate::plot::figure::letter;
use crate::plot::{Axes, Figure, Series};

/// The CSV columns `wmr identify` reads and `--synthesize` writes.
pub const COLUMNS: [&str; 5] = ["t", "enc_left", "enc_right", "pwm_left", "pwm_right"];

/// Encoder and filter settings (defaults: the assignment's).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Processing {
    pub ticks_per_rev: f64,
    pub wheel_radius_m: f64,
    pub wheel_distance_m: f64,
    /// Median filter window (0 or 1: off).
    pub median: usize,
    /// Trailing moving-average window (0 or 1: off).
    pub average: usize,
}

impl Default for Processing {
    fn default() -> Self {
        Self {
            ticks_per_rev: 540.0,
            wheel_radius_m: 0.05,
            wheel_distance_m: 0.13,
            median: 3,
            average: 12,
        }
    }
}

/// A record read from CSV.
#[derive(Clone, Debug, Default)]
pub struct Record {
    pub t: Vec<f64>,
    pub enc_left: Vec<f64>,
    pub enc_right: Vec<f64>,
    pub pwm_left: Vec<f64>,
    pub pwm_right: Vec<f64>,
}

fn bad(path: &Path, line: Option<u64>, msg: impl Into<String>) -> Error {
    let at = line.map_or(String::new(), |l| format!(":{l}"));
    Error::Usage(format!("{}{at}: {}", path.display(), msg.into()))
}

/// Reads a record: a header naming the five columns (in any order), then one sample a line.
pub fn read_record(path: &Path) -> Result<Record, Error> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| bad(path, None, format!("cannot read: {e}")))?;
    let headers = rdr
        .headers()
        .map_err(|e| bad(path, Some(1), format!("bad header: {e}")))?
        .clone();
    let mut idx = [0usize; 5];
    for (i, name) in COLUMNS.iter().enumerate() {
        idx[i] = headers.iter().position(|h| h == *name).ok_or_else(|| {
            bad(
                path,
                Some(1),
                format!(
                    "the header must name the columns {} (missing `{name}`; found: {})",
                    COLUMNS.join(","),
                    headers.iter().collect::<Vec<_>>().join(",")
                ),
            )
        })?;
    }
    let mut rec = Record::default();
    for row in rdr.records() {
        let row = row.map_err(|e| {
            bad(
                path,
                e.position().map(|p| p.line()),
                format!("malformed CSV: {e}"),
            )
        })?;
        let line = row.position().map(|p| p.line());
        let mut vals = [0.0; 5];
        for (i, &j) in idx.iter().enumerate() {
            let cell = row.get(j).unwrap_or("");
            vals[i] = cell.parse::<f64>().map_err(|_| {
                bad(
                    path,
                    line,
                    format!("`{cell}` in column `{}` is not a number", COLUMNS[i]),
                )
            })?;
            if !vals[i].is_finite() {
                return Err(bad(
                    path,
                    line,
                    format!("{} in column `{}` is not finite", vals[i], COLUMNS[i]),
                ));
            }
        }
        if let Some(&prev) = rec.t.last()
            && vals[0] <= prev
        {
            return Err(bad(
                path,
                line,
                format!("time must increase: {} after {prev}", vals[0]),
            ));
        }
        rec.t.push(vals[0]);
        rec.enc_left.push(vals[1]);
        rec.enc_right.push(vals[2]);
        rec.pwm_left.push(vals[3]);
        rec.pwm_right.push(vals[4]);
    }
    Ok(rec)
}

/// The sample time of a record (its mean step), refusing irregular sampling.
pub fn sample_time(path: &Path, t: &[f64]) -> Result<f64, Error> {
    if t.len() < 2 {
        return Err(bad(
            path,
            None,
            format!("too few samples: {} (need at least 20)", t.len()),
        ));
    }
    let ts = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    if let Some(k) = t
        .windows(2)
        .position(|w| ((w[1] - w[0]) - ts).abs() > 0.05 * ts)
    {
        return Err(bad(
            path,
            Some(k as u64 + 3),
            format!(
                "samples must be evenly spaced ({} s apart on average, {} s here)",
                ts,
                t[k + 1] - t[k]
            ),
        ));
    }
    Ok(ts)
}

/// The processed record: v and w from the encoders, and the PWM inputs, all through the same
/// filters. Filtering the inputs too keeps them aligned with the outputs: a 12-sample trailing
/// average delays v and w by 5.5 samples, which the model cannot represent, and fitting them
/// against raw PWM biases p2, p3, p5, p6 by 30 to 40 % (measured on synthetic records).
pub struct Processed {
    pub v: Vec<f64>,
    pub w: Vec<f64>,
    pub pwm_left: Vec<f64>,
    pub pwm_right: Vec<f64>,
}

pub fn process(rec: &Record, ts: f64, p: &Processing) -> Processed {
    let wl = dynamics::wheel_speeds(&rec.enc_left, ts, p.ticks_per_rev);
    let wr = dynamics::wheel_speeds(&rec.enc_right, ts, p.ticks_per_rev);
    let (v, w) = dynamics::body_speeds(&wl, &wr, p.wheel_radius_m, p.wheel_distance_m);
    let f = |x: &[f64]| dynamics::moving_average(&dynamics::median_filter(x, p.median), p.average);
    Processed {
        v: f(&v),
        w: f(&w),
        pwm_left: f(&rec.pwm_left),
        pwm_right: f(&rec.pwm_right),
    }
}

/// What `wmr identify` found.
#[derive(Serialize)]
pub struct IdentifyReport {
    pub data: String,
    pub samples: usize,
    pub sample_time_s: f64,
    pub processing: Processing,
    pub parameters: Vec<ParamReport>,
    pub initial_state: [f64; 2],
    pub fit_percent_v: f64,
    pub fit_percent_w: f64,
    pub iterations: usize,
    pub evaluations: usize,
    pub termination: String,
}

#[derive(Serialize)]
pub struct ParamReport {
    pub name: String,
    pub value: f64,
    pub unit: &'static str,
}

/// The model as a TOML snippet a scenario can paste in.
pub fn model_toml(fit: &Fit, source: &str) -> String {
    let mut s = format!(
        "# Identified by wmr identify from {source}: fit {:.1} % (v), {:.1} % (w)\n[dynamics.model]\n",
        fit.fit_v, fit.fit_w
    );
    for (i, (p, unit)) in fit.params.0.iter().zip(Params::UNITS).enumerate() {
        let _ = writeln!(s, "p{} = {p:e}   # {unit}", i + 1);
    }
    let _ = writeln!(s, "v0 = {:e}   # m/s\nw0 = {:e}   # rad/s", fit.v0, fit.w0);
    s
}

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
                .expect("valid spec")
                .with_color(grey),
            Series::new(
                Some(&format!("model, fit {pct:.1} %")),
                t.to_vec(),
                y_hat.to_vec(),
                "-",
            )
            .expect("valid spec")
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

/// Identifies the model from `data`; writes `out/model.toml` (and the plot when `plot` renders).
pub fn identify_file(
    data: &Path,
    p: &Processing,
) -> Result<(IdentifyReport, Fit, Record, Processed), Error> {
    let rec = read_record(data)?;
    if rec.t.len() < 20 {
        return Err(bad(
            data,
            None,
            format!("too few samples: {} (need at least 20)", rec.t.len()),
        ));
    }
    let ts = sample_time(data, &rec.t)?;
    // Constant raw inputs say so plainly, before filtering smears their first samples.
    dynamics::check_inputs(&rec.pwm_left, &rec.pwm_right)
        .map_err(|e| bad(data, None, e.to_string()))?;
    let d = process(&rec, ts, p);
    let fit = dynamics::identify(&IdentifyInput {
        v: &d.v,
        w: &d.w,
        ul: &d.pwm_left,
        ur: &d.pwm_right,
        ts,
    })
    .map_err(|e| bad(data, None, e.to_string()))?;
    let report = IdentifyReport {
        data: data.display().to_string(),
        samples: rec.t.len(),
        sample_time_s: ts,
        processing: p.clone(),
        parameters: fit
            .params
            .0
            .iter()
            .zip(Params::UNITS)
            .enumerate()
            .map(|(i, (v, unit))| ParamReport {
                name: format!("p{}", i + 1),
                value: *v,
                unit,
            })
            .collect(),
        initial_state: [fit.v0, fit.w0],
        fit_percent_v: fit.fit_v,
        fit_percent_w: fit.fit_w,
        iterations: fit.iterations,
        evaluations: fit.evaluations,
        termination: fit.termination.clone(),
    };
    Ok((report, fit, rec, d))
}

pub fn describe(r: &IdentifyReport) -> String {
    let mut s = format!(
        "{}: {} samples every {} s\n",
        r.data, r.samples, r.sample_time_s
    );
    for p in &r.parameters {
        let _ = writeln!(s, "  {} = {:>12.6e}  [{}]", p.name, p.value, p.unit);
    }
    let _ = writeln!(
        s,
        "  initial state v0 = {:.6} m/s, w0 = {:.6} rad/s",
        r.initial_state[0], r.initial_state[1]
    );
    let _ = writeln!(
        s,
        "fit: {:.2} % (v), {:.2} % (w); {} iterations, {} evaluations; stopped: {}",
        r.fit_percent_v, r.fit_percent_w, r.iterations, r.evaluations, r.termination
    );
    s
}

/// Parameters from `p1,p2,p3,p4,p5,p6` or a TOML file with `[dynamics.model]`.
pub fn parse_params(arg: &str) -> Result<Params, Error> {
    let path = Path::new(arg);
    if path.exists() {
        #[derive(serde::Deserialize)]
        struct F {
            dynamics: D,
        }
        #[derive(serde::Deserialize)]
        struct D {
            model: M,
        }
        #[derive(serde::Deserialize)]
        struct M {
            p1: f64,
            p2: f64,
            p3: f64,
            p4: f64,
            p5: f64,
            p6: f64,
        }
        let text = std::fs::read_to_string(path)
            .map_err(|e| bad(path, None, format!("cannot read: {e}")))?;
        let f: F = toml::from_str(&text).map_err(|e| {
            bad(
                path,
                None,
                format!("needs [dynamics.model] with p1..p6: {}", e.message()),
            )
        })?;
        let m = f.dynamics.model;
        return Ok(Params([m.p1, m.p2, m.p3, m.p4, m.p5, m.p6]));
    }
    let vals: Result<Vec<f64>, _> = arg.split(',').map(|v| v.trim().parse::<f64>()).collect();
    match vals {
        Ok(v) if v.len() == 6 && v.iter().all(|x| x.is_finite()) => {
            Ok(Params([v[0], v[1], v[2], v[3], v[4], v[5]]))
        }
        _ => Err(Error::Usage(format!(
            "--synthesize takes p1,p2,p3,p4,p5,p6 (six numbers) or a TOML file with [dynamics.model]; got `{arg}`"
        ))),
    }
}

/// Writes a synthetic record of `samples` samples to `out`.
pub fn synthesize_file(
    params: &Params,
    out: &Path,
    samples: usize,
    noise_ticks: f64,
    seed: u64,
    p: &Processing,
    ts: f64,
) -> Result<(), Error> {
    if samples < 20 {
        return Err(Error::Usage(format!(
            "--samples must be at least 20 (got {samples})"
        )));
    }
    let syn = dynamics::synthesize(&SynthesisInput {
        params: *params,
        ts,
        samples,
        wheel_radius_m: p.wheel_radius_m,
        track_width_m: p.wheel_distance_m,
        ticks_per_rev: p.ticks_per_rev,
        noise_ticks,
        seed,
    });
    output::write_atomically(out, |w| {
        writeln!(w, "{}", COLUMNS.join(","))?;
        for k in 0..syn.t.len() {
            writeln!(
                w,
                "{:?},{:?},{:?},{:?},{:?}",
                syn.t[k],
                syn.counts_left[k],
                syn.counts_right[k],
                syn.pwm_left[k],
                syn.pwm_right[k]
            )?;
        }
        Ok(())
    })
}

/// Output paths of an identification.
pub fn outputs(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    (
        dir.join("model.toml"),
        dir.join("identification.json"),
        dir.join("plots").join("identification.png"),
    )
}

/// `wmr identify DATA`: fits the model and writes `model.toml`, `identification.json` and (when
/// `render`) `plots/identification.png` into `out_dir`. Nothing is written if the data are bad.
pub fn run(
    data: &Path,
    out_dir: &Path,
    p: &Processing,
    render: bool,
) -> Result<(IdentifyReport, Vec<PathBuf>), Error> {
    let (report, fit, rec, d) = identify_file(data, p)?;
    let ctx = if render {
        Some(crate::render::GpuContext::new()?)
    } else {
        None
    };
    std::fs::create_dir_all(out_dir).map_err(|e| Error::write(out_dir, e))?;
    let (model, json, plot) = outputs(out_dir);
    output::write_atomically(&model, |w| {
        w.write_all(model_toml(&fit, &data.display().to_string()).as_bytes())
    })?;
    output::write_atomically(&json, |w| {
        serde_json::to_writer_pretty(&mut *w, &report)?;
        writeln!(w)
    })?;
    let mut files = vec![model, json];
    if let Some(ctx) = ctx {
        let fig = figure(
            &rec.t.iter().map(|t| t - rec.t[0]).collect::<Vec<_>>(),
            &d.v,
            &d.w,
            &fit,
            800,
            600,
        );
        let style = crate::plot::Style::for_size(800, 300);
        let mut r = crate::render::Renderer::new(&ctx, 800, 600, style.title_px)?;
        let img = r.render(&ctx, &fig.scene())?;
        std::fs::create_dir_all(plot.parent().expect("plots/ has a parent"))
            .map_err(|e| Error::write(&plot, e))?;
        output::png::write(&plot, &img)?;
        files.push(plot);
    }
    Ok((report, files))
}
