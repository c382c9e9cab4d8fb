//! `wmr identify`: encoder record in, grey-box model out (a TOML snippet, a report and the
//! measured-against-simulated plot); and `--synthesize`, which writes a record from known
//! parameters. The record format is in [`record`]; the math is in [`wmr_model::dynamics`].

pub mod record;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::{Verdict, non_negative, positive};
use crate::Error;
use record::{MAX_RECORD_SAMPLES, MIN_RECORD_SAMPLES, Record, bad, read_record, sample_time};
use wmr_model::dynamics::{self, Fit, IdentifyInput, Params, SynthesisInput};
use wmr_output::output::transaction::Transaction;
use wmr_output::output::{self, create_dir};

/// `wmr identify DATA.csv [...]` or `wmr identify --synthesize PARAMS --out data.csv [...]`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// The record to fit (not with --synthesize).
    #[arg(required_unless_present = "synthesize", conflicts_with = "synthesize")]
    pub data: Option<PathBuf>,
    /// Write a synthetic record from p1,p2,p3,p4,p5,p6 (or a TOML file with [dynamics.model]) to --out.
    #[arg(long, value_name = "PARAMS", requires = "out")]
    pub synthesize: Option<String>,
    /// Output folder (identify; default out/identify-<name>) or CSV file (--synthesize).
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    #[arg(long, default_value_t = 540.0, value_parser = positive)]
    pub ticks_per_rev: f64,
    /// Wheel radius r, m.
    #[arg(long, default_value_t = 0.05, value_parser = positive)]
    pub wheel_radius: f64,
    /// Distance between the wheels L, m.
    #[arg(long, default_value_t = 0.13, value_parser = positive)]
    pub wheel_distance: f64,
    /// Median filter window (0: off; at most 10000, and shorter than the record).
    #[arg(long, default_value_t = 3, value_parser = window)]
    pub median: usize,
    /// Moving-average window (0: off; at most 10000, and shorter than the record).
    #[arg(long, default_value_t = 12, value_parser = window)]
    pub average: usize,
    /// Samples of a synthetic record (20 to 2000000).
    #[arg(long, default_value_t = 750, value_parser = at_least_min_samples)]
    pub samples: usize,
    /// Sample time of a synthetic record, s.
    #[arg(long, default_value_t = 0.03, value_parser = positive)]
    pub sample_time: f64,
    /// Encoder noise of a synthetic record, ticks (standard deviation).
    #[arg(long, default_value_t = 1.0, value_parser = non_negative)]
    pub noise: f64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// Do not draw plots/identification.png.
    #[arg(long)]
    pub no_render: bool,
    /// Which renderer draws the plot (as for `wmr run`).
    #[arg(long, value_enum, default_value = "auto")]
    pub renderer: wmr_model::scenario::RendererChoice,
}

/// Longest filter window `--median` and `--average` accept.
pub const MAX_WINDOW: usize = 10_000;

fn whole_number(s: &str) -> Result<usize, String> {
    s.parse().map_err(|_| {
        if !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) {
            format!("`{s}` is far too large")
        } else {
            format!("`{s}` is not a whole number")
        }
    })
}

fn at_least_min_samples(s: &str) -> Result<usize, String> {
    let n = whole_number(s)?;
    if !(MIN_RECORD_SAMPLES..=MAX_RECORD_SAMPLES).contains(&n) {
        return Err(format!(
            "must be {MIN_RECORD_SAMPLES} to {MAX_RECORD_SAMPLES} (got {n})"
        ));
    }
    Ok(n)
}

fn window(s: &str) -> Result<usize, String> {
    let n = whole_number(s)?;
    if n > MAX_WINDOW {
        return Err(format!("must be at most {MAX_WINDOW} samples (got {n})"));
    }
    Ok(n)
}

/// Refuses filter windows that are not shorter than the record (they would average it away).
fn check_windows(data: &Path, samples: usize, p: &Processing) -> Result<(), Error> {
    for (flag, n) in [("--median", p.median), ("--average", p.average)] {
        if n >= samples {
            return Err(Error::Usage(format!(
                "{flag} {n} is not shorter than the record: {} has {samples} samples",
                wmr_base::shown::path(data)
            )));
        }
    }
    Ok(())
}

pub fn execute(args: &Args) -> Result<Verdict, Error> {
    let processing = Processing {
        ticks_per_rev: args.ticks_per_rev,
        wheel_radius_m: args.wheel_radius,
        wheel_distance_m: args.wheel_distance,
        median: args.median,
        average: args.average,
    };
    if let (Some(params), Some(out)) = (&args.synthesize, &args.out) {
        let input = SynthesisInput {
            params: record::parse_params(params)?,
            ts: args.sample_time,
            samples: args.samples,
            wheel_radius_m: processing.wheel_radius_m,
            track_width_m: processing.wheel_distance_m,
            ticks_per_rev: processing.ticks_per_rev,
            noise_ticks: args.noise,
            seed: args.seed,
        };
        super::interrupt::install();
        let tx = Transaction::file(out)?;
        record::synthesize_file(&input, params, out, tx.path())?;
        tx.commit()?;
        wmr_base::say!(
            "wrote {} ({} samples every {} s)",
            out.display(),
            args.samples,
            args.sample_time
        );
        return Ok(Verdict::Pass);
    }
    let Some(data) = &args.data else {
        return Err(Error::Usage(
            "identify needs DATA.csv, or --synthesize PARAMS --out FILE".into(),
        ));
    };
    let stem = data
        .file_stem()
        .map_or("data".into(), |s| s.to_string_lossy().into_owned());
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("identify-{stem}")));
    super::interrupt::install();
    let renderer = (!args.no_render).then_some(args.renderer);
    let (report, files) = run(data, &dir, &processing, renderer)?;
    if args.json {
        println!("{}", super::to_json(&report)?);
    } else {
        wmr_base::say!("{}", describe(&report).trim_end());
        for f in files {
            wmr_base::say!("wrote {}", f.display());
        }
    }
    Ok(Verdict::Pass)
}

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

/// The processed record: v and w from the encoders through the filters, and how they were
/// made. The fit passes the model's simulated speeds through the same chain (differences of
/// the encoder counts, median, moving average), so the filters' lag and the difference's
/// half-sample lead act on both sides; the PWM inputs stay as the motors got them.
pub struct Processed {
    pub v: Vec<f64>,
    pub w: Vec<f64>,
    pub measurement: dynamics::Measurement,
}

pub fn process(rec: &Record, ts: f64, p: &Processing) -> Processed {
    let measurement = dynamics::Measurement {
        differenced: true,
        median: p.median,
        average: p.average,
    };
    let (v, w) = measurement.of_counts(
        (&rec.enc_left, &rec.enc_right),
        ts,
        p.ticks_per_rev,
        (p.wheel_radius_m, p.wheel_distance_m),
    );
    Processed { v, w, measurement }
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

/// Reads `data` and fits the model to it; writes nothing.
pub fn identify_file(
    data: &Path,
    p: &Processing,
) -> Result<(IdentifyReport, Fit, Record, Processed), Error> {
    let rec = read_record(data)?;
    if rec.t.len() < MIN_RECORD_SAMPLES {
        return Err(bad(
            data,
            None,
            format!(
                "too few samples: {} (need at least {MIN_RECORD_SAMPLES})",
                rec.t.len()
            ),
        )
        .into());
    }
    check_windows(data, rec.t.len(), p)?;
    let ts = sample_time(data, &rec.t)?;
    let identify_error = |reason| Error::Identify {
        data: data.to_path_buf(),
        reason,
    };
    dynamics::check_inputs(&rec.pwm_left, &rec.pwm_right).map_err(identify_error)?;
    let d = process(&rec, ts, p);
    let fit = dynamics::identify(&IdentifyInput {
        v: &d.v,
        w: &d.w,
        ul: &rec.pwm_left,
        ur: &rec.pwm_right,
        ts,
        measurement: d.measurement,
    })
    .map_err(identify_error)?;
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

/// Output paths of an identification.
pub fn outputs(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    (
        dir.join("model.toml"),
        dir.join("identification.json"),
        dir.join("plots").join("identification.png"),
    )
}

/// `wmr identify DATA`: fits the model and writes `model.toml`, `identification.json` and (with
/// a `renderer`) `plots/identification.png` into `out_dir`. Nothing is written if the data are
/// bad.
pub fn run(
    data: &Path,
    out_dir: &Path,
    p: &Processing,
    renderer: Option<wmr_model::scenario::RendererChoice>,
) -> Result<(IdentifyReport, Vec<PathBuf>), Error> {
    let (report, fit, rec, d) = identify_file(data, p)?;
    let painter = match renderer {
        Some(choice) => Some(super::painter::Painter::open(choice)?.painter),
        None => None,
    };
    // A transaction, as for `wmr run`: the folder holds the previous complete identification
    // or this one, never a mix.
    let tx = Transaction::folder(out_dir)?;
    let dir = tx.path().to_path_buf();
    let (model, json, plot) = outputs(&dir);
    output::write_atomically(&model, |w| {
        w.write_all(model_toml(&fit, &wmr_base::shown::path(data)).as_bytes())
    })?;
    output::write_atomically(&json, |w| {
        serde_json::to_writer_pretty(&mut *w, &report)?;
        writeln!(w)
    })?;
    let mut files = vec![model, json];
    if let Some(painter) = painter {
        let fig = wmr_draw::view::identification::figure(
            &rec.t.iter().map(|t| t - rec.t[0]).collect::<Vec<_>>(),
            &d.v,
            &d.w,
            &fit,
            800,
            600,
        );
        let style = wmr_draw::plot::Style::for_size(800, 300);
        let img = painter
            .scenes(800, 600, style.title_px)?
            .draw(&fig.scene())?;
        create_dir(&dir.join("plots"))?;
        output::png::write(&plot, &img)?;
        files.push(plot);
    }
    super::interrupt::check()?;
    tx.commit()?;
    let files = files
        .into_iter()
        .map(|f| f.strip_prefix(&dir).map_or(f.clone(), |r| out_dir.join(r)))
        .collect();
    Ok((report, files))
}
