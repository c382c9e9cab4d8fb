//! The commands behind the `wmr` binary, as library functions that return data and errors, so
//! tests can call them and `main.rs` stays a thin front end.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Serialize;

use crate::Error;
use crate::view::FramePlan;
use crate::compare::{Coverage, Report, Tolerances, compare_paths};
use crate::kinematics::{Integrator, Run};
use crate::output::{self, summary};
use crate::view::summary::summary_plots;
use crate::render::frames::{FrameError, render_frames};
use crate::render::{GpuContext, Renderer};
use crate::scenario::{Scenario, builtin};

/// What `wmr run` was asked to do.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// File path or built-in name; `None` runs the default scenario.
    pub scenario: Option<String>,
    /// Output folder; `None` means `out/<scenario name>`.
    pub out: Option<PathBuf>,
    /// Overrides the scenario's integrator.
    pub integrator: Option<Integrator>,
    /// Draw the animation frames (off for `--no-render` and `--plots-only`).
    pub frames: bool,
    /// Draw the summary plots (off for `--no-render`).
    pub plots: bool,
    /// Also write `animation.gif`.
    pub gif: bool,
    /// Show a progress bar on stderr (only when it is a terminal).
    pub progress: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            scenario: None,
            out: None,
            integrator: None,
            frames: true,
            plots: true,
            gif: false,
            progress: false,
        }
    }
}

/// What rendering produced, for the terminal and `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct RenderReport {
    pub adapter: String,
    pub frames: usize,
    pub size_px: [u32; 2],
    pub stride: usize,
    pub frame_dir: String,
    pub gif: Option<String>,
    /// Animation time per GIF frame (stride * dt), as stored in the GIF (centiseconds).
    pub gif_frame_delay_s: Option<f64>,
    pub render_seconds: f64,
}

/// What `wmr run` produced.
pub struct RunOutcome {
    pub scenario: Scenario,
    pub run: Run,
    pub out_dir: PathBuf,
    pub files: Vec<PathBuf>,
    pub render: Option<RenderReport>,
}

pub fn load(arg: Option<&str>) -> Result<Scenario, Error> {
    Ok(Scenario::from_path_or_builtin(
        arg.unwrap_or(builtin::DEFAULT),
    )?)
}

/// Loads, checks and simulates a scenario, renders its frames, then writes `trajectory.csv`
/// and `summary.json`. Nothing is written unless the scenario is valid, the simulation
/// succeeded and (when rendering) a GPU adapter was found.
pub fn run(opts: &RunOptions) -> Result<RunOutcome, Error> {
    run_scenario(load(opts.scenario.as_deref())?, opts)
}

/// [`run`] for a scenario already loaded (and perhaps adjusted, as the golden tests do).
pub fn run_scenario(mut scenario: Scenario, opts: &RunOptions) -> Result<RunOutcome, Error> {
    if let Some(i) = opts.integrator {
        scenario.simulation.integrator = i;
    }
    let sim = &scenario.simulation;
    let run = sim.run()?;
    let gpu = if opts.frames || opts.plots {
        Some(GpuContext::new()?)
    } else {
        None
    };
    let out_dir = opts
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&sim.name));
    std::fs::create_dir_all(&out_dir).map_err(|e| Error::write(&out_dir, e))?;

    let mut files = Vec::new();
    let render = match &gpu {
        Some(ctx) if opts.frames => Some(render_animation(
            ctx, &scenario, &run, &out_dir, opts, &mut files,
        )?),
        _ => None,
    };
    let plots = match &gpu {
        Some(ctx) if opts.plots => render_plots(ctx, &scenario, &run, &out_dir, &mut files)?,
        _ => Vec::new(),
    };
    let csv_path = out_dir.join("trajectory.csv");
    output::write_atomically(&csv_path, |w| {
        output::csv::write(w, &run.trajectory, run.reference.as_deref())
    })?;
    let json_path = out_dir.join("summary.json");
    let summary = summary::build(sim, &scenario.source, &run);
    let doc = SummaryDoc {
        summary: &summary,
        render: render.as_ref(),
        adapter: gpu.as_ref().map(GpuContext::adapter_description),
        plots: &plots,
        motor_sizing: scenario.sizing.as_ref(),
    };
    output::write_atomically(&json_path, |w| {
        serde_json::to_writer_pretty(&mut *w, &doc)?;
        writeln!(w)
    })?;
    files.splice(0..0, [csv_path, json_path]);
    Ok(RunOutcome {
        scenario,
        run,
        out_dir,
        files,
        render,
    })
}

#[derive(Serialize)]
struct SummaryDoc<'a> {
    #[serde(flatten)]
    summary: &'a summary::Summary,
    render: Option<&'a RenderReport>,
    /// The GPU adapter that drew the frames and plots.
    adapter: Option<String>,
    /// Summary plots, relative to the output folder.
    plots: &'a [String],
    /// The paper's motor sizing, from `[dynamics]`.
    motor_sizing: Option<&'a crate::dynamics::sizing::Sizing>,
}

/// Draws the summary plots into `DIR/plots/`; returns their paths relative to `DIR`.
fn render_plots(
    ctx: &GpuContext,
    scenario: &Scenario,
    run: &Run,
    out_dir: &Path,
    files: &mut Vec<PathBuf>,
) -> Result<Vec<String>, Error> {
    let cfg = &scenario.render;
    let figures = summary_plots(
        &scenario.simulation,
        run,
        cfg,
        cfg.plot_width,
        cfg.plot_height,
    );
    let dir = out_dir.join("plots");
    std::fs::create_dir_all(&dir).map_err(|e| Error::write(&dir, e))?;
    let style = crate::plot::Style::for_size(cfg.plot_width, cfg.plot_height);
    let mut renderer = Renderer::new(ctx, cfg.plot_width, cfg.plot_height, style.title_px)?;
    let mut names = Vec::new();
    for p in figures {
        let img = renderer.render(ctx, &p.figure.scene())?;
        let path = dir.join(format!("{}.png", p.name));
        output::png::write(&path, &img)?;
        names.push(format!("plots/{}.png", p.name));
        files.push(path);
    }
    Ok(names)
}

/// File name of frame `i` of `n` (at least four digits, more when needed).
pub fn frame_name(i: usize, n: usize) -> String {
    let digits = n.saturating_sub(1).to_string().len().max(4);
    format!("frame_{i:0digits$}.png")
}

/// Draws every frame into `DIR/frames/` (and `DIR/animation.gif`), removing frames a
/// previous run left there.
fn render_animation(
    ctx: &GpuContext,
    scenario: &Scenario,
    run: &Run,
    out_dir: &Path,
    opts: &RunOptions,
    files: &mut Vec<PathBuf>,
) -> Result<RenderReport, Error> {
    let start = std::time::Instant::now();
    let sim = &scenario.simulation;
    let cfg = &scenario.render;
    let plan = FramePlan::new(sim, run, cfg);
    let n = plan.rows.len();
    let frame_dir = out_dir.join("frames");
    std::fs::create_dir_all(&frame_dir).map_err(|e| Error::write(&frame_dir, e))?;
    if let Ok(entries) = std::fs::read_dir(&frame_dir) {
        for e in entries.flatten() {
            let name = e.file_name();
            let name = name.to_string_lossy();
            if name.starts_with("frame_") && name.ends_with(".png") {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    let bar = if opts.progress && std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(n as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} frames ({eta})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b.set_message(sim.name.clone());
        Some(b)
    } else {
        None
    };
    let workers = std::thread::available_parallelism()
        .map_or(2, |n| n.get())
        .clamp(1, 4);
    let pool = output::png::PngPool::new(workers, 4);
    let frame_seconds = sim.dt * cfg.stride as f64;
    let gif_path = out_dir.join("animation.gif");
    let (gif_tx, gif_thread) = if opts.gif {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Arc<image::RgbaImage>>(4);
        let path = gif_path.clone();
        let delay = output::gif::delay_cs(frame_seconds);
        let handle = std::thread::spawn(move || -> Result<(), Error> {
            let Ok(first) = rx.recv() else { return Ok(()) };
            let gif_err = |e: ::gif::EncodingError| Error::write(&path, std::io::Error::other(e));
            let mut file = output::AtomicFile::create(&path)?;
            {
                let mut stream =
                    output::gif::GifStream::new(&mut file, &first, delay).map_err(gif_err)?;
                stream.push(&first).map_err(gif_err)?;
                for img in rx {
                    stream.push(&img).map_err(gif_err)?;
                }
            } // dropping the stream writes the GIF trailer
            file.commit()
        });
        (Some(tx), Some(handle))
    } else {
        (None, None)
    };
    let result = render_frames(ctx, &plan, &run.trajectory, |i, img| {
        let img = Arc::new(img);
        if let Some(tx) = &gif_tx {
            let _ = tx.send(img.clone());
        }
        if let Some(b) = &bar {
            b.inc(1);
        }
        if pool.submit(frame_dir.join(frame_name(i, n)), img) {
            Ok(())
        } else {
            Err(())
        }
    });
    drop(gif_tx);
    let written = pool.finish()?;
    if let Some(h) = gif_thread {
        h.join()
            .map_err(|_| Error::Usage("the GIF writer panicked".into()))??;
        files.push(gif_path);
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    match result {
        Ok(()) => {}
        Err(FrameError::Render(e)) => return Err(e.into()),
        // The PNG workers stopped; `finish` above returned their error unless it was lost.
        Err(FrameError::Sink(())) => {
            return Err(Error::write(
                &frame_dir,
                std::io::Error::other("PNG workers stopped"),
            ));
        }
    }
    files.push(frame_dir.clone());
    Ok(RenderReport {
        adapter: ctx.adapter_description(),
        frames: written,
        size_px: [plan.width, plan.height],
        stride: cfg.stride,
        frame_dir: "frames".into(),
        gif: opts.gif.then(|| "animation.gif".into()),
        gif_frame_delay_s: opts
            .gif
            .then(|| f64::from(output::gif::delay_cs(frame_seconds)) / 100.0),
        render_seconds: start.elapsed().as_secs_f64(),
    })
}

/// Where a comparison's outputs go.
#[derive(Clone, Debug, Default)]
pub struct CompareOutputs {
    pub diff_dir: Option<PathBuf>,
    pub report_md: Option<PathBuf>,
}

/// Compares `expected` with `actual` (files or folders) and writes the requested diff images
/// and markdown report. The report says whether they matched; errors mean they could not be
/// compared.
pub fn compare(
    expected: &Path,
    actual: &Path,
    tol: &Tolerances,
    coverage: Coverage,
    out: &CompareOutputs,
) -> Result<Report, Error> {
    let report = compare_paths(expected, actual, tol, coverage, out.diff_dir.as_deref())?;
    if let Some(md) = &out.report_md {
        let text = crate::compare::report::markdown(&report, md, out.diff_dir.as_deref());
        output::write_atomically(md, |w| w.write_all(text.as_bytes()))?;
    }
    Ok(report)
}

/// A few lines for the terminal about a finished run.
pub fn describe_run(o: &RunOutcome) -> String {
    let sim = &o.scenario.simulation;
    let end = o.run.trajectory.pose.last().copied().unwrap_or_default();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {} robot, {} steps of {} s ({}), {} segment(s)",
        sim.name,
        sim.robot.kind.name(),
        sim.total_steps(),
        sim.dt,
        sim.integrator.name(),
        sim.segments.len()
    );
    let _ = writeln!(
        s,
        "final pose: x = {:.4} m, y = {:.4} m, psi = {:.4} rad ({:.2} deg); path length {:.4} m",
        end.x,
        end.y,
        end.psi,
        end.psi.to_degrees(),
        o.run.trajectory.path_length()
    );
    if let Some(z) = &o.scenario.sizing {
        let _ = writeln!(s, "{}", z.describe());
    }
    for (i, seg) in o.run.segments.iter().enumerate() {
        if let Some(c) = &seg.control {
            for n in &c.notes {
                let _ = writeln!(s, "segment {}: {n}", i + 1);
            }
        }
    }
    if let Some(r) = &o.render {
        let _ = writeln!(
            s,
            "rendered {} frames of {} x {} px in {:.2} s",
            r.frames, r.size_px[0], r.size_px[1], r.render_seconds
        );
    }
    for f in &o.files {
        let _ = writeln!(s, "wrote {}", f.display());
    }
    s
}

/// The `wmr model --json` document.
#[derive(Serialize)]
pub struct ModelJson {
    pub kind: &'static str,
    pub wheels: Vec<WheelJson>,
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    #[serde(rename = "W")]
    pub w: Vec<Vec<f64>>,
    pub rank: usize,
    pub omnidirectional: bool,
}

#[derive(Serialize)]
pub struct WheelJson {
    pub name: String,
    pub radius_m: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub mount_angle_deg: f64,
    pub roller_angle_deg: f64,
}

pub fn model_json(scenario: &Scenario) -> ModelJson {
    let robot = &scenario.simulation.robot;
    let (a, w) = summary::matrices(robot);
    ModelJson {
        kind: robot.kind.name(),
        wheels: robot.wheels.as_ref().map_or_else(Vec::new, |m| {
            m.wheels
                .iter()
                .map(|w| WheelJson {
                    name: w.name.clone(),
                    radius_m: w.radius,
                    x_m: w.x,
                    y_m: w.y,
                    mount_angle_deg: w.mount_angle.to_degrees(),
                    roller_angle_deg: w.roller_angle.to_degrees(),
                })
                .collect()
        }),
        a,
        w,
        rank: robot.rank(),
        omnidirectional: robot.omnidirectional(),
    }
}

fn matrix_text(name: &str, rows: &[Vec<f64>]) -> String {
    let mut s = format!(
        "{name} ({} x {}):\n",
        rows.len(),
        rows.first().map_or(0, Vec::len)
    );
    for r in rows {
        s.push_str("  [");
        for (j, v) in r.iter().enumerate() {
            let v = if *v == 0.0 { 0.0 } else { *v }; // no "-0"
            let _ = write!(s, "{}{v:>12.6}", if j > 0 { " " } else { "" });
        }
        s.push_str(" ]\n");
    }
    s
}

/// The human-readable `wmr model` report: the lecture's hand derivation, done by the program.
pub fn model_text(scenario: &Scenario) -> String {
    let m = model_json(scenario);
    let mut s = format!("{} robot `{}`\n", m.kind, scenario.simulation.name);
    if m.wheels.is_empty() {
        let _ = writeln!(
            s,
            "no wheels: the inputs are {} directly",
            if m.kind == "unicycle" {
                "v and omega"
            } else {
                "the body twist (u, v, r)"
            }
        );
    } else {
        let _ = writeln!(
            s,
            "  #  name          radius_m       x_m       y_m  mount_deg  roller_deg"
        );
        for (i, w) in m.wheels.iter().enumerate() {
            let _ = writeln!(
                s,
                "{:>3}  {:<12} {:>9.4} {:>9.4} {:>9.4} {:>10.2} {:>11.2}",
                i + 1,
                w.name,
                w.radius_m,
                w.x_m,
                w.y_m,
                w.mount_angle_deg,
                w.roller_angle_deg
            );
        }
        s.push_str("omega = A zeta, zeta = (u, v, r)\n");
        s.push_str(&matrix_text("A", &m.a));
        s.push_str("zeta = W omega, W = pinv(A)\n");
        s.push_str(&matrix_text("W", &m.w));
    }
    let _ = writeln!(
        s,
        "rank {}: {}",
        m.rank,
        if m.omnidirectional {
            "omnidirectional (any body twist can be produced)"
        } else {
            "not omnidirectional (some twists, e.g. sideways motion, cannot be produced)"
        }
    );
    s
}

/// `wmr list`: the built-in scenarios with their descriptions.
pub fn list_text() -> String {
    let mut s = String::new();
    for b in builtin::ALL {
        let desc = Scenario::parse(b.source, b.name, b.name)
            .ok()
            .and_then(|sc| sc.description)
            .unwrap_or_default();
        let mark = if b.name == builtin::DEFAULT {
            " (default)"
        } else {
            ""
        };
        let _ = writeln!(s, "{:<24} {desc}{mark}", b.name);
    }
    s
}
