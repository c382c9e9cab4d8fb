//! `wmr identify`'s flags (with their clap value parsers), their mapping onto the library's
//! [`IdentifyOptions`] and [`SynthesisOptions`], and what the command prints. Nothing here
//! reads a record or fits a model.

use std::path::PathBuf;

use super::values::{RendererArg, non_negative, positive};
use wmr_app::identify::record::{MAX_RECORD_SAMPLES, MIN_RECORD_SAMPLES};
use wmr_app::identify::{self, IdentifyOptions, MAX_WINDOW, Processing, SynthesisOptions};
use wmr_app::{Error, Verdict};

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
    pub renderer: RendererArg,
}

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

impl Args {
    fn processing(&self) -> Processing {
        Processing {
            ticks_per_rev: self.ticks_per_rev,
            wheel_radius_m: self.wheel_radius,
            wheel_distance_m: self.wheel_distance,
            median: self.median,
            average: self.average,
        }
    }
}

pub fn execute(args: &Args) -> Result<Verdict, Error> {
    if let (Some(params), Some(out)) = (&args.synthesize, &args.out) {
        let opts = SynthesisOptions {
            params: params.clone(),
            out: out.clone(),
            processing: args.processing(),
            samples: args.samples,
            sample_time: args.sample_time,
            noise: args.noise,
            seed: args.seed,
        };
        wmr_app::interrupt::install();
        identify::synthesize(&opts)?;
        wmr_app::say!(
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
    let opts = IdentifyOptions {
        data: data.clone(),
        out: args.out.clone(),
        processing: args.processing(),
        renderer: (!args.no_render).then_some(args.renderer.into()),
    };
    wmr_app::interrupt::install();
    let (report, files) = identify::identify(&opts)?;
    if args.json {
        wmr_app::outln!("{}", report.json()?);
    } else {
        wmr_app::say!("{}", identify::describe(&report).trim_end());
        for f in files {
            wmr_app::say!("wrote {}", f.display());
        }
    }
    Ok(Verdict::Pass)
}
