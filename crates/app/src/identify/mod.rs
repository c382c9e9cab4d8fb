//! `wmr identify`: encoder record in, grey-box model out (a TOML snippet, a report and the
//! measured-against-simulated plot); and `--synthesize`, which writes a record from known
//! parameters. The record format is in [`record`]; the math is in [`wmr_model::dynamics`].

pub use crate::record;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::Error;
use record::{MAX_RECORD_SAMPLES, MIN_RECORD_SAMPLES, Record, bad, read_record, sample_time};
use wmr_model::dynamics::{self, Fit, IdentifyInput, Params, SynthesisInput};
use wmr_model::scenario::RendererChoice;
use wmr_output::output::transaction::Transaction;
use wmr_output::output::{self, create_dir};

/// Longest filter window `--median` and `--average` accept.
pub const MAX_WINDOW: usize = 10_000;

/// What `wmr identify DATA.csv` is asked to do.
#[derive(Clone, Debug)]
pub struct IdentifyOptions {
    /// The record to fit.
    pub data: PathBuf,
    /// Output folder; `None` means `out/identify-<data's stem>`.
    pub out: Option<PathBuf>,
    pub processing: Processing,
    /// Which renderer draws `plots/identification.png`; `None` draws nothing.
    pub renderer: Option<RendererChoice>,
}

impl IdentifyOptions {
    /// The output folder: `out`, or `out/identify-<stem>`.
    pub fn out_dir(&self) -> PathBuf {
        let stem = self
            .data
            .file_stem()
            .map_or("data".into(), |s| s.to_string_lossy().into_owned());
        self.out
            .clone()
            .unwrap_or_else(|| PathBuf::from("out").join(format!("identify-{stem}")))
    }
}

/// What `wmr identify --synthesize PARAMS --out FILE` is asked to do.
#[derive(Clone, Debug)]
pub struct SynthesisOptions {
    /// `p1,p2,p3,p4,p5,p6`, or a TOML file with `[dynamics.model]`.
    pub params: String,
    /// The record file to write.
    pub out: PathBuf,
    /// The encoder of the record (its filters are not used).
    pub processing: Processing,
    /// Samples, [`MIN_RECORD_SAMPLES`] to [`MAX_RECORD_SAMPLES`].
    pub samples: usize,
    /// Sample time, s.
    pub sample_time: f64,
    /// Encoder noise, ticks (standard deviation).
    pub noise: f64,
    pub seed: u64,
}

/// Refuses filter windows that are not shorter than the record (they would average it away),
/// or longer than [`MAX_WINDOW`].
fn check_windows(data: &Path, samples: usize, p: &Processing) -> Result<(), Error> {
    for (flag, n) in [("--median", p.median), ("--average", p.average)] {
        if n > MAX_WINDOW {
            return Err(Error::Usage(format!(
                "{flag} {n}: must be at most {MAX_WINDOW} samples"
            )));
        }
        if n >= samples {
            return Err(Error::Usage(format!(
                "{flag} {n} is not shorter than the record: {} has {samples} samples",
                wmr_base::shown::path(data)
            )));
        }
    }
    Ok(())
}

/// Parameters from `p1,p2,p3,p4,p5,p6` or a TOML file with `[dynamics.model]`.
pub fn parse_params(arg: &str) -> Result<Params, Error> {
    let path = Path::new(arg);
    // Anything at that path is meant as a parameter file (a folder or a FIFO is refused).
    if std::fs::symlink_metadata(path).is_ok() {
        return Ok(record::read_params(path)?);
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

/// Writes a synthetic record from known parameters to `opts.out` as a transaction, or
/// refuses, writing nothing, when the record would hold non-finite or absurd values (a
/// diverging model, say).
pub fn synthesize(opts: &SynthesisOptions) -> Result<(), Error> {
    if !(MIN_RECORD_SAMPLES..=MAX_RECORD_SAMPLES).contains(&opts.samples) {
        return Err(Error::Usage(format!(
            "--samples {}: must be {MIN_RECORD_SAMPLES} to {MAX_RECORD_SAMPLES}",
            opts.samples
        )));
    }
    let p = &opts.processing;
    let input = SynthesisInput {
        params: parse_params(&opts.params)?,
        ts: opts.sample_time,
        samples: opts.samples,
        wheel_radius_m: p.wheel_radius_m,
        track_width_m: p.wheel_distance_m,
        ticks_per_rev: p.ticks_per_rev,
        noise_ticks: opts.noise,
        seed: opts.seed,
    };
    let tx = Transaction::file(&opts.out)?;
    let syn = dynamics::synthesize(&input);
    dynamics::synthesis::check_synthetic(&syn).map_err(|e| {
        Error::Usage(format!(
            "--synthesize {}: {e}; {} not written",
            record::quoted(&opts.params),
            opts.out.display()
        ))
    })?;
    record::write_record(&syn, tx.path())?;
    tx.commit()?;
    Ok(())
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

impl IdentifyReport {
    /// The report as the JSON `wmr identify --json` prints (without the final newline).
    pub fn json(&self) -> Result<String, Error> {
        crate::to_json(self)
    }
}

/// The report as the lines `wmr identify` prints.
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
/// a `renderer`) `plots/identification.png` into the output folder as a transaction; returns
/// the report and the files written. Nothing is written if the data are bad.
pub fn identify(opts: &IdentifyOptions) -> Result<(IdentifyReport, Vec<PathBuf>), Error> {
    let (data, out_dir) = (opts.data.as_path(), opts.out_dir());
    let (report, fit, rec, d) = identify_file(data, &opts.processing)?;
    let painter = match opts.renderer {
        Some(choice) => Some(crate::painter::Painter::open(choice)?.painter),
        None => None,
    };
    // A transaction, as for `wmr run`: the folder holds the previous complete identification
    // or this one, never a mix.
    let tx = Transaction::folder(&out_dir)?;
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
    crate::interrupt::check()?;
    tx.commit()?;
    let files = files
        .into_iter()
        .map(|f| f.strip_prefix(&dir).map_or(f.clone(), |r| out_dir.join(r)))
        .collect();
    Ok((report, files))
}
