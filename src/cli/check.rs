//! `wmr check DIR`: its flags, turned into [`wmr_app::golden::CheckOptions`], and what it prints:
//! each failing image as soon as its set is checked (above a progress bar on a terminal), the
//! summary or the JSON report, and where the report, page and difference images are. Also the
//! lines of `wmr run --check DIR` where DIR holds a manifest ([`run_check`]). With `--update`,
//! `--propose OUT` or `--apply OUT`, what the update changed and what still fails.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use super::compare::CheckArgs;
use wmr_app::compare::Coverage;
use wmr_app::compare::check_markdown::ReportMode;
use wmr_app::compare::check_report::CheckReport;
use wmr_app::compare::manifest::Manifest;
use wmr_app::golden::{
    self, ApplyOptions, CheckEvent, CheckOptions, UpdateMode, UpdateOptions, failure_line,
    problem_line, summary_line,
};
use wmr_app::run::RunOutcome;
use wmr_app::{Error, Verdict, shown};

/// `wmr check DIR`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Folder searched for `golden.toml` manifests (itself and below).
    pub dir: PathBuf,
    /// The folder every scenario and image a manifest names must lie in (after `..` and
    /// links); default: the repository holding DIR (the nearest folder above it with a
    /// `.git`), else DIR itself.
    #[arg(long, value_name = "DIR")]
    pub root: Option<PathBuf>,
    /// Print nothing on success, and only the failures otherwise.
    #[arg(long, short)]
    pub quiet: bool,
    /// Write a difference image and an expected | actual | difference strip per failing image.
    #[arg(long)]
    pub diff_dir: Option<PathBuf>,
    /// Write a markdown summary (for a CI job summary, e.g. "$GITHUB_STEP_SUMMARY").
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Write a self-contained HTML page of the check (every picture embedded; opens from a
    /// CI artifact).
    #[arg(long, value_name = "R.html")]
    pub html: Option<PathBuf>,
    /// Print the report as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Scenario files that must each have a golden set (a glob such as 'scenarios/*.toml',
    /// quoted; repeatable): one without a set fails the check.
    #[arg(long, value_name = "GLOB")]
    pub scenarios: Vec<String>,
    /// Fail a set made by another wmr version (otherwise a note).
    #[arg(long)]
    pub strict_version: bool,
    /// How the --report links: `local` links the difference images and page relative to the
    /// report's folder; `summary` (for "$GITHUB_STEP_SUMMARY", which cannot show the runner's
    /// files) links none and names each image's files inside the artifact, linking
    /// --artifact-url.
    #[arg(long, value_enum, default_value_t = ReportModeArg::Local)]
    pub report_mode: ReportModeArg,
    /// The page listing the CI artifact that holds the difference images and the page;
    /// default: "$GITHUB_SERVER_URL/$GITHUB_REPOSITORY/actions/runs/$GITHUB_RUN_ID" when
    /// those are set.
    #[arg(long, value_name = "URL", value_parser = parse_url)]
    pub artifact_url: Option<String>,
    /// Write a compact Markdown body for a sticky pull-request comment (a `<!-- wmr-check -->`
    /// marker line, the counts, the failing names, the command that accepts them).
    #[arg(long, value_name = "FILE")]
    pub pr_comment: Option<PathBuf>,
    /// Accept what fails into the golden sets, with each manifest's own settings kept:
    /// `failing` (the default) rewrites the failing images and removes PNGs the new manifest
    /// does not list; `missing` only draws listed images missing from their folders.
    #[arg(
        long,
        value_enum,
        value_name = "WHAT",
        num_args = 0..=1,
        default_missing_value = "failing",
        require_equals = true,
        conflicts_with = "json"
    )]
    pub update: Option<UpdateArg>,
    /// With --update: only the sets (by label, `carol-mecanum`) and images (by name,
    /// `carol-mecanum/frames/frame_0000.png`) named; globs allowed.
    #[arg(
        long,
        value_name = "PATTERN",
        value_delimiter = ',',
        requires = "update"
    )]
    pub only: Vec<String>,
    /// With --update: write the changed images and manifests into OUT (their paths below DIR
    /// mirrored), leaving DIR untouched; `--apply OUT` puts them in place.
    #[arg(long, value_name = "OUT", requires = "update")]
    pub propose: Option<PathBuf>,
    /// Put a proposal written by --propose (e.g. a CI artifact) into the sets of DIR; it is
    /// checked as untrusted input first.
    #[arg(
        long,
        value_name = "OUT",
        conflicts_with_all = ["update", "json", "diff_dir", "report", "html", "root"]
    )]
    pub apply: Option<PathBuf>,
}

/// `--update`'s values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum UpdateArg {
    /// Everything that fails.
    Failing,
    /// Only listed images missing from their folders.
    Missing,
}

/// `--report-mode`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ReportModeArg {
    Local,
    Summary,
}

/// An `http://` or `https://` URL of printable characters, at most 2,000 bytes.
fn parse_url(s: &str) -> Result<String, String> {
    let scheme = s.starts_with("https://") || s.starts_with("http://");
    if !scheme || s.len() > 2000 || s.chars().any(|c| c.is_control() || c.is_whitespace()) {
        return Err(
            "expected an http:// or https:// URL without spaces (at most 2,000 bytes)".into(),
        );
    }
    Ok(s.to_string())
}

/// The run's page on GitHub Actions, from the variables every job has; `None` elsewhere.
fn github_run_url() -> Option<String> {
    let var = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
    let url = format!(
        "{}/{}/actions/runs/{}",
        var("GITHUB_SERVER_URL")?.trim_end_matches('/'),
        var("GITHUB_REPOSITORY")?,
        var("GITHUB_RUN_ID")?
    );
    parse_url(&url).ok()
}

impl Args {
    pub fn options(&self) -> CheckOptions {
        CheckOptions {
            dir: self.dir.clone(),
            root: self.root.clone(),
            diff_dir: self.diff_dir.clone(),
            report: self.report.clone(),
            html: self.html.clone(),
            scenarios: self.scenarios.clone(),
            strict_version: self.strict_version,
            pr_comment: self.pr_comment.clone(),
            report_mode: match self.report_mode {
                ReportModeArg::Local => ReportMode::Local,
                ReportModeArg::Summary => ReportMode::Summary,
            },
            artifact_url: self.artifact_url.clone().or_else(github_run_url),
            dir_arg: self.dir.to_string_lossy().into_owned(),
        }
    }
}

/// Prints each set's failures (and, unless quiet, its adapter note) as it is checked, under a
/// progress bar when stderr is a terminal; nothing with `--json`.
struct Progress<'a> {
    args: &'a Args,
    bar: Option<indicatif::ProgressBar>,
    /// Print failures as they are found (not while updating: what is left is printed after).
    failures: bool,
}

impl Progress<'_> {
    fn event(&mut self, e: CheckEvent<'_>) {
        let args = self.args;
        match e {
            CheckEvent::Started(n) => {
                if !args.quiet && !args.json && std::io::stderr().is_terminal() {
                    let b = indicatif::ProgressBar::new(n as u64);
                    b.set_style(
                        indicatif::ProgressStyle::with_template(
                            "checking [{bar:40}] {pos}/{len} {msg}",
                        )
                        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
                    );
                    self.bar = Some(b);
                }
            }
            CheckEvent::Drawing(label) => {
                if let Some(b) = &self.bar {
                    b.set_message(shown::text(label).into_owned());
                }
            }
            CheckEvent::Checked { set, images } => {
                // Each failure as soon as its set is checked, above the progress bar: the
                // set's own findings first, then its images.
                let mut lines: String = set.problems.iter().map(|p| problem_line(set, p)).collect();
                lines.extend(images.iter().filter(|i| !i.passed).map(failure_line));
                let note: String = set
                    .notes
                    .iter()
                    .filter(|_| !args.quiet)
                    .map(|n| format!("note: {n}\n"))
                    .collect();
                if !self.failures {
                    lines.clear();
                }
                let anything = !(lines.is_empty() && note.is_empty());
                if anything && !args.json {
                    let out = shown::lines(&format!("{note}{lines}")).into_owned();
                    match &self.bar {
                        Some(b) => b.suspend(|| wmr_app::out!("{out}")),
                        None => wmr_app::out!("{out}"),
                    }
                }
                if let Some(b) = &self.bar {
                    b.inc(1);
                }
            }
        }
    }
}

pub fn execute(args: &Args) -> Result<Verdict, Error> {
    if let Some(from) = &args.apply {
        return apply(args, from);
    }
    if let Some(what) = args.update {
        return update(args, what);
    }
    let mut progress = Progress {
        args,
        bar: None,
        failures: true,
    };
    let report = golden::check(&args.options(), &mut |e| progress.event(e))?;
    if let Some(b) = progress.bar.take() {
        b.finish_and_clear();
    }
    print_check(args, &report)?;
    Ok(Verdict::from_exit_code(report.exit_code()))
}

/// The summary (or the JSON report) and where the written files are.
fn print_check(args: &Args, report: &CheckReport) -> Result<(), Error> {
    for u in &report.uncovered {
        let line = format!(
            "FAIL {}: no golden set draws this scenario\n",
            shown::text(u)
        );
        if !args.json {
            wmr_app::out!("{}", shown::lines(&line));
        }
    }
    let failed = usize::from(!report.passed());
    // With --json, stdout holds the JSON document alone; the other lines go to stderr.
    let note = |line: String| {
        if args.json {
            wmr_app::say_err!("{line}");
        } else {
            wmr_app::say!("{line}");
        }
    };
    if args.json {
        wmr_app::outln!("{}", wmr_app::to_json(report)?);
    } else if !args.quiet || failed > 0 {
        wmr_app::say!("{}", summary_line(report));
    }
    let loud = !args.quiet || failed > 0;
    for (path, what) in [
        (&args.report, "report"),
        (&args.html, "page"),
        (&args.pr_comment, "pr comment"),
    ] {
        if let Some(p) = path.as_ref().filter(|_| loud) {
            note(format!("{what}: {}", shown::path(p)));
        }
    }
    if let Some(d) = args.diff_dir.as_ref().filter(|_| failed > 0) {
        note(format!("difference images: {}", shown::path(d)));
    }
    Ok(())
}

/// `wmr run SCEN --check DIR`'s comparison and lines, after the run: where DIR holds the
/// manifest `m` (the run was drawn with its settings), the images it lists, printing the
/// failures (and with `quiet` nothing else) and the summary; otherwise every image of DIR
/// against the run's file of the same path, as `wmr compare` prints it.
pub fn run_check(
    dir: &Path,
    m: Option<&Manifest>,
    outcome: &RunOutcome,
    compare: &CheckArgs,
    quiet: bool,
) -> Result<Verdict, Error> {
    match m {
        Some(m) => {
            let diff_dir = compare.diff_dir.as_deref();
            let checked = golden::check_outcome(dir, m, outcome, diff_dir)?;
            Ok(print_run_check(&checked, quiet))
        }
        None => compare.run(dir, &outcome.out_dir, Coverage::ExpectedOnly, quiet),
    }
}

/// What [`run_check`] prints, for a report of the one set made already.
pub fn print_run_check(checked: &CheckReport, quiet: bool) -> Verdict {
    for set in &checked.sets {
        for n in set.notes.iter().filter(|_| !quiet) {
            wmr_app::say!("note: {n}");
        }
        for p in &set.problems {
            wmr_app::out!("{}", shown::lines(&problem_line(set, p)));
        }
    }
    let report = &checked.report;
    for i in report.images.iter().filter(|i| !i.passed) {
        wmr_app::out!("{}", shown::lines(&failure_line(i)));
    }
    if !quiet || !checked.passed() {
        wmr_app::outln!("{}", summary_line(checked));
    }
    Verdict::from_exit_code(checked.exit_code())
}

/// `wmr check DIR --update[=WHAT] [--only ...] [--propose OUT]`: the check, then the update;
/// prints what is still failing and what changed (nothing with -q when all is in place).
fn update(args: &Args, what: UpdateArg) -> Result<Verdict, Error> {
    let opts = UpdateOptions {
        check: args.options(),
        mode: match what {
            UpdateArg::Failing => UpdateMode::Failing,
            UpdateArg::Missing => UpdateMode::Missing,
        },
        only: args.only.clone(),
        propose: args.propose.clone(),
    };
    // A proposal leaves DIR as it is: the check's failures are printed as the check prints
    // them; an update prints what it left failing after it.
    let proposing = args.propose.is_some();
    let mut progress = Progress {
        args,
        bar: None,
        failures: proposing,
    };
    let summary = golden::update(&opts, &mut |e| progress.event(e))?;
    if let Some(b) = progress.bar.take() {
        b.finish_and_clear();
    }
    if let Some(checked) = summary.checked.as_ref().filter(|_| proposing) {
        print_check(args, checked)?;
        if !args.quiet || summary.sets > 0 {
            wmr_app::say!("{}", summary.line("proposed"));
        }
        return Ok(Verdict::from_exit_code(summary.exit_code));
    }
    let mut lines: String = summary
        .remaining_problems
        .iter()
        .map(|(set, p)| problem_line(set, p))
        .collect();
    lines.extend(summary.remaining.iter().map(failure_line));
    for u in &summary.uncovered {
        lines.push_str(&format!(
            "FAIL {}: no golden set draws this scenario\n",
            shown::text(u)
        ));
    }
    wmr_app::out!("{}", shown::lines(&lines));
    if !args.quiet || summary.exit_code != 0 {
        wmr_app::say!("{}", summary.line("updated"));
        for (path, what) in [
            (&args.report, "report (of the check before the update)"),
            (&args.html, "page"),
            (&args.pr_comment, "pr comment"),
        ] {
            if let Some(p) = path {
                wmr_app::say!("{what}: {}", shown::path(p));
            }
        }
    }
    Ok(Verdict::from_exit_code(summary.exit_code))
}

/// `wmr check DIR --apply OUT`.
fn apply(args: &Args, from: &Path) -> Result<Verdict, Error> {
    let opts = ApplyOptions {
        dir: args.dir.clone(),
        from: from.to_path_buf(),
    };
    let summary = golden::apply(&opts)?;
    if !args.quiet {
        wmr_app::say!("{}", summary.line("applied"));
    }
    Ok(Verdict::from_exit_code(summary.exit_code))
}
