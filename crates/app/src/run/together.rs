//! `wmr run A.toml B.toml ... --together` and `wmr run SCENARIO --integrator euler,rk4,exact`:
//! several runs drawn in the same frames and summary plots, written as one transaction.
//!
//! Runs are the product of the scenarios and the integrators, scenario by scenario (A with each
//! integrator in the order given, then B, ...). A run is named by its scenario; with a list of
//! integrators the integrator is part of the name (`lecture10-spiral (rk4)`); a name that
//! repeats gets ` (2)`, ` (3)`, ... Every scenario is loaded and checked before anything runs.
//! The output folder holds the frames and plots of all runs, `runs/<slug>/trajectory.csv` per
//! run and one `summary.json` with an entry per run.

use std::path::{Path, PathBuf};

use super::animation::render_plan_animation;
use super::page::{PageRun, write_overview};
use super::plots::render_plots;
use super::{RunOptions, check_frame_count, describe_simulation, load, slip_warnings};
use crate::Error;
use crate::painter::Painter;
use wmr_draw::view::together_plots::together_plots;
use wmr_draw::view::{RunToDraw, plan_together};
use wmr_model::kinematics::{Integrator, Run};
use wmr_model::scenario::{MAX_STEPS, Scenario, builtin};
use wmr_output::output::summary::{self, RenderReport, RunEntry, TogetherDocument};
use wmr_output::output::transaction::Transaction;
use wmr_output::output::{self, create_dir};

/// One run of a together run, before and after simulating.
pub struct TogetherRun {
    pub name: String,
    /// Folder name under `runs/`.
    pub slug: String,
    pub scenario: Scenario,
    pub run: Run,
}

/// What a together run produced.
pub struct TogetherOutcome {
    pub runs: Vec<TogetherRun>,
    pub out_dir: PathBuf,
    pub files: Vec<PathBuf>,
    pub render: Option<RenderReport>,
    pub renderer: Option<String>,
    pub renderer_fallback: Option<String>,
}

/// `name` as a folder name: lower-case letters and digits, other runs of characters as one `-`.
pub fn slug(name: &str) -> String {
    let mut out = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') && !out.is_empty() {
            out.push('-');
        }
    }
    let out = out.trim_end_matches('-').to_string();
    if out.is_empty() { "run".into() } else { out }
}

/// `names` made unique: a name seen before gets ` (2)`, ` (3)`, ... (`sep` " (" and ")") or
/// `-2`, `-3` for slugs.
fn unique(names: Vec<String>, mark: impl Fn(&str, usize) -> String) -> Vec<String> {
    let mut out: Vec<String> = Vec::with_capacity(names.len());
    for n in names {
        let mut candidate = n.clone();
        let mut k = 2;
        while out.contains(&candidate) {
            candidate = mark(&n, k);
            k += 1;
        }
        out.push(candidate);
    }
    out
}

/// Loads every scenario of `sources` (the default one when empty) and pairs it with each of
/// `integrators` (its own when empty): the runs, named and in order, not yet simulated. How
/// many there may be is [`RunOptions::validate`]'s rule.
fn plan_runs(
    sources: &[String],
    integrators: &[Integrator],
) -> Result<Vec<(String, Scenario)>, Error> {
    let default = [builtin::DEFAULT.to_string()];
    let sources = if sources.is_empty() {
        &default[..]
    } else {
        sources
    };
    let count = sources.len() * integrators.len().max(1);
    // Every scenario is checked before anything runs.
    let loaded = sources
        .iter()
        .map(|s| load(Some(s)))
        .collect::<Result<Vec<_>, _>>()?;
    check_together_rows(&loaded, integrators.len().max(1))?;
    let mut runs = Vec::with_capacity(count);
    for scenario in loaded {
        if integrators.is_empty() {
            runs.push((scenario.simulation.name.clone(), scenario));
            continue;
        }
        for &i in integrators {
            let mut s = scenario.clone();
            s.simulation.integrator = i;
            let name = match integrators.len() {
                1 => s.simulation.name.clone(),
                _ => format!("{} ({})", s.simulation.name, i.name()),
            };
            runs.push((name, s));
        }
    }
    let names = unique(runs.iter().map(|(n, _)| n.clone()).collect(), |n, k| {
        format!("{n} ({k})")
    });
    Ok(names
        .into_iter()
        .zip(runs)
        .map(|(n, (_, s))| (n, s))
        .collect())
}

/// Most rows (steps and the start) all runs drawn together hold in all: as many as one run
/// may have, so that a together run needs no more memory for its trajectories than the
/// longest single run (16 runs of 5,000,000 steps would need about 6 GB).
pub const MAX_TOGETHER_ROWS: usize = MAX_STEPS + 1;

/// Refuses, before anything is simulated, runs whose trajectories would hold more than
/// [`MAX_TOGETHER_ROWS`] rows in all (each scenario run `per_scenario` times).
fn check_together_rows(scenarios: &[Scenario], per_scenario: usize) -> Result<(), Error> {
    let rows: Vec<usize> = scenarios
        .iter()
        .map(|s| s.simulation.total_steps().saturating_add(1))
        .collect();
    let total = rows.iter().fold(0usize, |t, r| {
        t.saturating_add(r.saturating_mul(per_scenario))
    });
    if total <= MAX_TOGETHER_ROWS {
        return Ok(());
    }
    let (longest, at) = rows
        .iter()
        .zip(scenarios)
        .max_by_key(|(r, _)| **r)
        .map(|(r, s)| (*r, s.source.as_str()))
        .unwrap_or((0, ""));
    Err(Error::Usage(format!(
        "{} runs drawn together would hold {total} rows in all, over the limit of {MAX_TOGETHER_ROWS} (as many as one run may have); the longest, {}, has {longest}: raise its dt, shorten it, or draw fewer runs together",
        scenarios.len() * per_scenario,
        wmr_base::shown::text(at)
    )))
}

/// Refuses together frames that would be too many: the first run's frame spacing over the
/// longest run's planned time.
fn check_together_frames(runs: &[(String, Scenario)]) -> Result<(), Error> {
    for (_, s) in runs {
        check_frame_count(s)?;
    }
    let first = &runs[0].1;
    let longest = runs
        .iter()
        .map(|(_, s)| s.simulation.duration())
        .fold(0.0, f64::max);
    let rows = (longest / first.simulation.dt).ceil() + 1.0;
    let frames = rows / first.render.stride.max(1) as f64;
    if rows > MAX_STEPS as f64 || frames > super::MAX_FRAMES as f64 {
        return Err(Error::Usage(format!(
            "{}: key `render.stride`: the longest run ({longest} s) makes {frames:.0} frames of the first run's dt * stride, over the limit of {}",
            first.source,
            super::MAX_FRAMES
        )));
    }
    Ok(())
}

/// Loads, checks and simulates every run of `opts.scenarios` x `opts.integrators`, draws them
/// together and writes them into one output folder (default `out/<first scenario's
/// name>-together`) as one transaction. Nothing is written unless every scenario is valid and
/// every run succeeded.
pub fn run_together(opts: &RunOptions) -> Result<TogetherOutcome, Error> {
    opts.validate()?;
    let planned = plan_runs(&opts.scenarios, &opts.integrators)?;
    if opts.frames {
        check_together_frames(&planned)?;
        // The frames are the first run's size.
        super::animation::check_output_size(&planned[0].1, opts)?;
    }
    let slugs = unique(planned.iter().map(|(n, _)| slug(n)).collect(), |n, k| {
        format!("{n}-{k}")
    });
    let mut runs = Vec::with_capacity(planned.len());
    for ((name, scenario), slug) in planned.into_iter().zip(slugs) {
        let run = scenario.simulation.run()?;
        runs.push(TogetherRun {
            name,
            slug,
            scenario,
            run,
        });
    }
    let first = &runs[0].scenario;
    let (painter, renderer_fallback) = if opts.frames || opts.plots {
        let opened = Painter::open(opts.renderer.unwrap_or(first.render.renderer))?;
        (Some(opened.painter), opened.fallback)
    } else {
        (None, None)
    };
    let target = opts
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(format!("{}-together", first.simulation.name)));
    crate::interrupt::check()?;
    let tx = Transaction::folder(&target)?;
    let staging = tx.path().to_path_buf();
    let (render, mut files) = write_together(&runs, painter.as_ref(), &staging, opts)?;
    crate::interrupt::check()?;
    tx.commit()?;
    for f in &mut files {
        if let Ok(rel) = f.strip_prefix(&staging) {
            *f = target.join(rel);
        }
    }
    Ok(TogetherOutcome {
        runs,
        out_dir: target,
        files,
        render,
        renderer: painter.as_ref().map(Painter::description),
        renderer_fallback,
    })
}

/// Writes every file of the runs into `dir`: frames, plots, each run's `trajectory.csv`, one
/// `summary.json`.
fn write_together(
    runs: &[TogetherRun],
    painter: Option<&Painter>,
    dir: &Path,
    opts: &RunOptions,
) -> Result<(Option<RenderReport>, Vec<PathBuf>), Error> {
    let draw: Vec<RunToDraw<'_>> = runs
        .iter()
        .map(|r| RunToDraw {
            name: &r.name,
            sim: &r.scenario.simulation,
            run: &r.run,
            cfg: &r.scenario.render,
        })
        .collect();
    let first = &runs[0].scenario;
    let mut files = Vec::new();
    let render = match painter {
        Some(p) if opts.frames => {
            let together = plan_together(&draw);
            Some(render_plan_animation(
                p,
                first,
                &together.first,
                &together.plan,
                dir,
                opts,
                &mut files,
            )?)
        }
        _ => None,
    };
    let plots = match painter {
        Some(p) if opts.plots => {
            let cfg = &first.render;
            let figures = together_plots(&draw, cfg.plot_width, cfg.plot_height);
            render_plots(p, figures, cfg, opts.vector, dir, &mut files)?
        }
        _ => Vec::new(),
    };
    let runs_dir = dir.join("runs");
    create_dir(&runs_dir)?;
    let mut csvs = Vec::with_capacity(runs.len());
    for r in runs {
        let run_dir = runs_dir.join(&r.slug);
        create_dir(&run_dir)?;
        let path = run_dir.join("trajectory.csv");
        output::write_in_staging(&path, |w| {
            output::csv::write(w, &r.run.trajectory, r.run.reference.as_deref())
        })?;
        csvs.push(path);
    }
    let summaries: Vec<summary::Summary> = runs
        .iter()
        .map(|r| summary::build(&r.scenario.simulation, &r.scenario.source, &r.run))
        .collect();
    let doc = TogetherDocument {
        runs: runs
            .iter()
            .zip(&summaries)
            .map(|(r, s)| RunEntry {
                name: &r.name,
                trajectory: format!("runs/{}/trajectory.csv", r.slug),
                summary: s,
                motor_sizing: r.scenario.sizing.as_ref(),
            })
            .collect(),
        render: render.as_ref(),
        renderer: painter.map(Painter::kind),
        adapter: painter.map(Painter::description),
        plots: &plots,
    };
    let json_path = dir.join("summary.json");
    output::write_in_staging(&json_path, |w| {
        serde_json::to_writer_pretty(&mut *w, &doc)?;
        writeln!(w)
    })?;
    files.splice(0..0, std::iter::once(json_path).chain(csvs));
    // Last, so that the page shows exactly what the runs wrote.
    let trajectories: Vec<String> = runs
        .iter()
        .map(|r| format!("runs/{}/trajectory.csv", r.slug))
        .collect();
    let page_runs: Vec<PageRun> = runs
        .iter()
        .zip(&summaries)
        .zip(&trajectories)
        .map(|((r, summary), trajectory)| PageRun {
            name: &r.name,
            trajectory,
            scenario: &r.scenario,
            summary,
        })
        .collect();
    let title = format!("{} together", first.simulation.name);
    files.push(write_overview(
        dir,
        &title,
        &page_runs,
        render.as_ref(),
        &plots,
    )?);
    Ok((render, files))
}

/// What `wmr run --together` prints: each run's lines (as a single run's), then what was drawn
/// and written.
pub fn describe_together(o: &TogetherOutcome) -> String {
    let mut s = String::new();
    for r in &o.runs {
        for w in slip_warnings(&r.run) {
            s.push_str(&format!("{}: {w}\n", r.name));
        }
        s.push_str(&format!(
            "[{}] {}",
            r.name,
            describe_simulation(&r.scenario, &r.run)
        ));
    }
    if let Some(r) = &o.render {
        s.push_str(&format!(
            "rendered {} frames of {} runs together, {} x {} px, in {:.2} s\n",
            r.frames,
            o.runs.len(),
            r.size_px[0],
            r.size_px[1],
            r.render_seconds
        ));
    }
    for f in &o.files {
        s.push_str(&format!("wrote {}\n", f.display()));
    }
    s
}
