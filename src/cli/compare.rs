//! `wmr compare EXPECTED ACTUAL`: its flags, turned into
//! [`wmr_app::compare_files::CompareOptions`], and what it prints: each image's line as it is
//! compared (under a progress bar on a terminal), the tail or the JSON report, and where the
//! report, page and difference images are. [`CheckArgs`] are the tolerance and output flags
//! that `wmr run --check` shares.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use super::values::unit_interval;
use wmr_app::compare::{Alpha, Coverage, Progress, Tolerances};
use wmr_app::compare_files::{CompareOptions, CompareOutputs, compare};
use wmr_app::{Error, Verdict};

/// `wmr compare EXPECTED ACTUAL [tolerances]`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    pub expected: PathBuf,
    pub actual: PathBuf,
    /// Print nothing when all match, and only the failures otherwise.
    #[arg(long, short)]
    pub quiet: bool,
    #[command(flatten)]
    pub check: CheckArgs,
}

/// Comparison tolerances and outputs, shared by `compare` and `run --check` (flattened into
/// their Args).
#[derive(clap::Args, Debug, Clone)]
pub struct CheckArgs {
    /// YIQ colour-difference threshold per pixel, 0 to 1.
    #[arg(long, default_value_t = 0.1, value_parser = unit_interval)]
    pub threshold: f64,
    /// Count anti-aliased edge pixels as differences too.
    #[arg(long)]
    pub include_aa: bool,
    /// What semi-transparent pixels are blended against before comparing: pixelmatch's
    /// checkerboard (a transparent pixel differs from an opaque one) or plain white.
    #[arg(long, value_enum, default_value_t = AlphaArg::Checkerboard)]
    pub alpha: AlphaArg,
    /// Pixels over the threshold that still pass.
    #[arg(long, default_value_t = 0)]
    pub max_diff_pixels: u64,
    /// Fraction of pixels over the threshold that still pass (the larger allowance wins).
    #[arg(long, default_value_t = 0.0, value_parser = unit_interval)]
    pub max_diff_ratio: f64,
    /// Largest mean FLIP error, 0 to 1.
    #[arg(long, default_value_t = 0.01, value_parser = unit_interval)]
    pub flip_mean: f64,
    /// A FLIP percentile limit, P:LIMIT (P in 0..1 or 0..100), e.g. 0.99:0.3; repeatable.
    #[arg(long, value_parser = percentile_limit)]
    pub flip_percentile: Vec<(f64, f64)>,
    /// Require identical pixels (ignores the other limits).
    #[arg(long)]
    pub exact: bool,
    /// Compute FLIP for every image that differs, even one the pixel count has already failed
    /// (slower; by default FLIP is computed only where it can change the verdict).
    #[arg(long)]
    pub flip_always: bool,
    /// Write a difference image and an expected | actual | difference strip per failing image.
    #[arg(long)]
    pub diff_dir: Option<PathBuf>,
    /// Print the report as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write a markdown summary (for a CI job summary): the counts, then the failing images
    /// with thumbnails of their strips (from --diff-dir).
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Write a self-contained HTML report: every picture embedded, failing images first with
    /// their expected, actual and difference pictures.
    #[arg(long, value_name = "R.html")]
    pub html: Option<PathBuf>,
}

/// `--alpha`, as the command line names the blends.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum AlphaArg {
    Checkerboard,
    White,
}

impl From<AlphaArg> for Alpha {
    fn from(a: AlphaArg) -> Self {
        match a {
            AlphaArg::Checkerboard => Alpha::Checkerboard,
            AlphaArg::White => Alpha::White,
        }
    }
}

fn percentile_limit(s: &str) -> Result<(f64, f64), String> {
    let (p, l) = s
        .split_once(':')
        .ok_or_else(|| format!("`{s}` is not P:LIMIT"))?;
    let mut p: f64 = p
        .trim()
        .parse()
        .map_err(|_| format!("percentile `{p}` is not a number"))?;
    if p > 1.0 {
        p /= 100.0;
    }
    if !(0.0..=1.0).contains(&p) {
        return Err(format!("percentile {p} is outside 0..1 (or 0..100)"));
    }
    Ok((p, unit_interval(l.trim())?))
}

impl CheckArgs {
    pub fn options(&self) -> CompareOptions {
        CompareOptions {
            tolerances: self.tolerances(),
            outputs: CompareOutputs {
                diff_dir: self.diff_dir.clone(),
                report_md: self.report.clone(),
                html: self.html.clone(),
            },
        }
    }

    pub fn tolerances(&self) -> Tolerances {
        Tolerances {
            threshold: self.threshold,
            include_aa: self.include_aa,
            alpha: self.alpha.into(),
            max_diff_pixels: self.max_diff_pixels,
            max_diff_ratio: self.max_diff_ratio,
            flip_mean: self.flip_mean,
            flip_percentiles: self.flip_percentile.clone(),
            exact: self.exact,
            flip_always: self.flip_always,
        }
    }

    /// Runs the comparison, prints the report (with `quiet`, only the failures), and says
    /// whether it passed.
    pub fn run(
        &self,
        expected: &Path,
        actual: &Path,
        coverage: Coverage,
        quiet: bool,
    ) -> Result<Verdict, Error> {
        // Each image's line as it is compared (in name order; only failures with `quiet`),
        // under a progress bar on a terminal; the JSON report once at the end.
        let mut bar: Option<indicatif::ProgressBar> = None;
        let json = self.json;
        let mut progress = |p: Progress<'_>| match p {
            Progress::Started(n) if !json && std::io::stderr().is_terminal() => {
                let b = indicatif::ProgressBar::new(n as u64);
                b.set_style(
                    indicatif::ProgressStyle::with_template("comparing [{bar:40}] {pos}/{len}")
                        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
                );
                bar = Some(b);
            }
            Progress::Started(_) => {}
            Progress::Compared(i) => {
                if !json && (!quiet || !i.passed) {
                    let line = wmr_app::compare::report::image_line(i);
                    let line = wmr_app::shown::lines(&line);
                    match &bar {
                        Some(b) => b.suspend(|| wmr_app::out!("{line}")),
                        None => wmr_app::out!("{line}"),
                    }
                }
                if let Some(b) = &bar {
                    b.inc(1);
                }
            }
        };
        let report = compare(expected, actual, coverage, &self.options(), &mut progress);
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        let report = report?;
        if self.json {
            wmr_app::outln!("{}", wmr_app::to_json(&report)?);
        } else if !quiet || !report.passed {
            // A single file pair has no folder progress: its line comes here.
            if report.images.len() == 1 && !std::path::Path::new(expected).is_dir() {
                let i = &report.images[0];
                if !quiet || !i.passed {
                    let line = wmr_app::compare::report::image_line(i);
                    wmr_app::out!("{}", wmr_app::shown::lines(&line));
                }
            }
            let tail = wmr_app::compare::report::tail(&report);
            wmr_app::out!("{}", wmr_app::shown::lines(&tail));
        }
        if !self.json && (!quiet || !report.passed) {
            // Where the reader finds the details.
            let failed = !report.passed;
            for (what, path) in [
                ("report", self.report.as_ref()),
                ("page", self.html.as_ref()),
                (
                    "difference images",
                    self.diff_dir.as_ref().filter(|_| failed),
                ),
            ] {
                if let Some(p) = path {
                    wmr_app::say!("{what}: {}", wmr_app::shown::path(p));
                }
            }
        }
        Ok(Verdict::from_passed(report.passed))
    }
}

pub fn execute(args: &Args) -> Result<Verdict, Error> {
    args.check
        .run(&args.expected, &args.actual, Coverage::Same, args.quiet)
}
