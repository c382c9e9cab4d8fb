//! The `[render]` table: how frames and summary plots are to be drawn, checked into
//! [`RenderSettings`] (frame and plot size, axis, stride, playback rate and speed, body, title,
//! colours: a MATLAB name or an RGB triple, see `color_spec.rs`; length unit). The body's size
//! defaults to one that spans the robot's wheels ([`default_body`]), and a body given that
//! leaves a wheel far outside it gets a warning ([`RenderSettings::body_warning`]).
//!
//! This is scenario data, not drawing: it must not know the animation, the plots or the GPU
//! that consume it.

use super::check::{exact, positive};
use super::color_spec::resolve as color;
use super::error::{Located, ScenarioError};
use super::file::{RenderFile, S};
use crate::kinematics::wheel::WheelType;
use crate::kinematics::{Robot, Wheel};
use wmr_base::color::{Rgba, matlab_color};

/// The largest frame side accepted, in pixels (within every adapter's texture limit).
pub const MAX_SIDE: u32 = 8192;

/// The highest `[render] fps` accepted (a GIF shows at most 50 frames a second anyway).
pub const MAX_FPS: f64 = 1000.0;

/// The range of `[render] fps`: from a frame every 100 s to 1000 a second. With `speed`'s
/// range, a frame then lasts 1e-5 s to 10^4 s, which the MP4's timescale holds exactly and the
/// GIF's centiseconds as whole delays (or every m-th frame).
pub const FPS_RANGE: (f64, f64) = (0.01, MAX_FPS);

/// The range of `[render] speed`: from a hundredth of real time (slow motion) to a hundred
/// times faster.
pub const SPEED_RANGE: (f64, f64) = (0.01, 100.0);

/// The range of `[render] font_scale`: text from a quarter to four times its usual size.
pub const FONT_SCALE_RANGE: (f64, f64) = (0.25, 4.0);

/// The range of `[render] line_width`: lines (path, grid, box, outlines, plot series) from a
/// quarter to eight times their usual width.
pub const LINE_WIDTH_RANGE: (f64, f64) = (0.25, 8.0);

/// The longest title accepted, in characters (a title is one line over the frame).
pub const MAX_TITLE: usize = 200;

/// How frames are drawn: the scenario's `[render]` table, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    /// Where the file gives `size`, for the frame-size limits that depend on the outputs asked
    /// for (`--gif`, `--video`), checked after parsing; `None` for the default size.
    pub size_at: Option<SizeAt>,
    /// Fixed limits [xmin, xmax, ymin, ymax]; `None` fits the whole run with a margin.
    pub axis: Option<[f64; 4]>,
    /// Every `stride`-th step is drawn (the lecture uses 5).
    pub stride: usize,
    /// How many drawn frames the GIF and the MP4 play per second; `None` plays in real time
    /// (each frame lasts stride * dt).
    pub fps: Option<f64>,
    /// Playback speed factor: a frame lasts its time (stride * dt or 1 / fps) divided by this
    /// (2: twice as fast, 0.5: slow motion).
    pub speed: f64,
    /// Text size factor for frames and plots (1: the usual size), for slides seen from afar.
    pub font_scale: f32,
    /// Line width factor for frames and plots (1: the usual widths), for slides seen from afar.
    pub line_width: f32,
    /// The body rectangle drawn for the robot, along its x and y axes (m): the file's
    /// `body`, or [`default_body`] of the robot when the file gives none.
    pub body_length: f64,
    pub body_width: f64,
    /// Whether the file gives `[render] body` (only a given body is warned about).
    pub body_given: bool,
    /// Title template (checked by `scenario::title`): `{t}` becomes the frame's time, e.g.
    /// `t = 12.5 s`, `{t:.2f}` the time with 2 decimals; drawn as a MATLAB TeX label.
    pub title: Option<String>,
    pub body_color: Rgba,
    pub path_color: Rgba,
    /// Colour of a desired path, drawn dashed (MATLAB 'r--').
    pub reference_color: Rgba,
    /// The unit of lengths in axis labels ("m"; a scenario in another unit says so).
    pub length_unit: String,
    /// Size of the summary plots in `plots/`.
    pub plot_width: u32,
    pub plot_height: u32,
    /// Which renderer draws the pictures.
    pub renderer: RendererChoice,
}

/// Which renderer draws a run's pictures (`[render] renderer`, `--renderer`; the flag's value
/// enum, `RendererArg`, is the CLI's).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RendererChoice {
    /// A hardware GPU when there is one, the embedded CPU renderer otherwise.
    #[default]
    Auto,
    /// A GPU adapter (hardware, or a software driver such as Mesa's lavapipe).
    Gpu,
    /// The embedded CPU renderer (tiny-skia): the same bytes on every machine.
    Cpu,
}

impl RendererChoice {
    pub fn name(self) -> &'static str {
        match self {
            RendererChoice::Auto => "auto",
            RendererChoice::Gpu => "gpu",
            RendererChoice::Cpu => "cpu",
        }
    }
}

/// Where a scenario file gives `[render] size`: 1-based line and column and that line's text.
#[derive(Clone, Debug, PartialEq)]
pub struct SizeAt {
    pub line: usize,
    pub column: usize,
    pub source_line: String,
}

impl RenderSettings {
    /// An error about the frame size (`render.size`) of the scenario `file`, located at the
    /// file's `size` key when it has one (the default size has no place in the file).
    pub fn size_error(&self, file: &str, message: impl Into<String>) -> ScenarioError {
        let at = self.size_at.as_ref();
        ScenarioError {
            file: file.to_string(),
            line: at.map(|a| a.line),
            column: at.map(|a| a.column),
            key: Some("render.size".into()),
            message: message.into(),
            source_line: at.map(|a| a.source_line.clone()),
        }
    }

    /// How long each drawn frame plays in the GIF and the MP4 of a run with steps of `dt`:
    /// 1 / `fps`, or stride * dt (real time), divided by `speed`.
    pub fn frame_seconds(&self, dt: f64) -> f64 {
        let at_speed_1 = match self.fps {
            Some(fps) => 1.0 / fps,
            None => dt * self.stride as f64,
        };
        at_speed_1 / self.speed
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            width: 800,
            height: 800,
            size_at: None,
            axis: None,
            stride: 1,
            fps: None,
            speed: 1.0,
            font_scale: 1.0,
            line_width: 1.0,
            body_length: WHEELLESS_BODY.0,
            body_width: WHEELLESS_BODY.1,
            body_given: false,
            title: None,
            body_color: matlab_color("g").expect("g is a MATLAB colour"),
            path_color: matlab_color("b").expect("b is a MATLAB colour"),
            reference_color: matlab_color("r").expect("r is a MATLAB colour"),
            length_unit: "m".into(),
            plot_width: 800,
            plot_height: 600,
            renderer: RendererChoice::Auto,
        }
    }
}

/// The body of a robot without wheels (`body`, `unicycle`): the lecture's 0.4 x 0.2 m patch.
pub const WHEELLESS_BODY: (f64, f64) = (0.4, 0.2);

/// The shorter side of a default body is at least this share of the longer one (a bicycle's
/// wheels, all on the x axis, would give no width).
pub const BODY_MIN_RATIO: f64 = 0.3;

/// A given body whose wheel has its centre more than this many wheel radii outside it is
/// warned about: a gap of about a wheel radius or more between the wheel and the body.
pub const BODY_WARN_RADII: f64 = 1.5;

/// How far wheel `w` reaches from the robot's centre along x and y, as the default body holds
/// it: its centre (a castor's steering axis) plus its half length along its rolling direction
/// (straight ahead for a wheel that steers, a castor trailing behind its axis by its offset).
/// Across its rolling direction the centre is what counts, so the wheel sits on the body's
/// edge, as the lecture draws it (`w = 2*d`).
fn wheel_reach(w: &Wheel) -> (f64, f64) {
    let (angle, trail) = match w.kind {
        WheelType::Fixed | WheelType::Swedish => (w.mount_angle, 0.0),
        WheelType::Steerable => (0.0, 0.0),
        WheelType::Castor { offset } => (0.0, offset),
    };
    let (s, c) = angle.sin_cos();
    (
        w.x.abs() + trail + w.radius * c.abs(),
        w.y.abs() + w.radius * s.abs(),
    )
}

/// The body (length along x, width along y, metres) drawn for `robot` when the file gives
/// none: the smallest rectangle centred on the robot's centre that holds every wheel's
/// [`wheel_reach`], so each wheel's centre is on or inside its edge (a differential drive of
/// half track d and wheel radius a gets 2a x 2d, the lecture's body for a = 0.2, d = 0.5),
/// its shorter side at least [`BODY_MIN_RATIO`] of its longer one; [`WHEELLESS_BODY`] for a
/// robot without wheels.
pub fn default_body(robot: &Robot) -> (f64, f64) {
    let Some(model) = &robot.wheels else {
        return WHEELLESS_BODY;
    };
    let (hx, hy) = model
        .wheels
        .iter()
        .map(wheel_reach)
        .fold((0.0_f64, 0.0_f64), |(a, b), (x, y)| (a.max(x), b.max(y)));
    let (length, width) = (2.0 * hx, 2.0 * hy);
    let long = length.max(width);
    if !(long.is_finite() && long > 0.0) {
        return WHEELLESS_BODY;
    }
    (
        length.max(BODY_MIN_RATIO * long),
        width.max(BODY_MIN_RATIO * long),
    )
}

impl RenderSettings {
    /// The defaults for `robot`: its [`default_body`].
    pub fn for_robot(robot: &Robot) -> Self {
        let (body_length, body_width) = default_body(robot);
        Self {
            body_length,
            body_width,
            ..Self::default()
        }
    }

    /// The warning, naming the scenario `file`, for a given body that leaves a wheel of
    /// `robot` far outside it: the first of the wheels whose centres (a castor's steering
    /// axis) are farthest outside the body rectangle, when that is more than
    /// [`BODY_WARN_RADII`] of its radius.
    /// `None` for a body the file leaves out (the default spans the wheels).
    pub fn body_warning(&self, robot: &Robot, file: &str) -> Option<String> {
        if !self.body_given {
            return None;
        }
        let (hl, hw) = (0.5 * self.body_length, 0.5 * self.body_width);
        let outside = |w: &Wheel| {
            let dx = (w.x.abs() - hl).max(0.0);
            let dy = (w.y.abs() - hw).max(0.0);
            dx.hypot(dy)
        };
        let (w, d) = robot
            .wheels
            .as_ref()?
            .wheels
            .iter()
            .map(|w| (w, outside(w)))
            .filter(|(w, d)| *d > BODY_WARN_RADII * w.radius)
            .reduce(|a, b| if b.1 > a.1 { b } else { a })?;
        let (dl, dw) = default_body(robot);
        Some(format!(
            "warning: {file}: [render] body {} x {} m leaves wheel `{}` {:.3} m outside it (its centre, more than {BODY_WARN_RADII} wheel radii): the wheels are drawn apart from the body; leave `body` out to draw one that spans the wheels ({:.3} x {:.3} m)",
            self.body_length, self.body_width, w.name, d, dl, dw
        ))
    }
}

/// Checks a `[render]` table for `robot`; keys it leaves out keep their defaults (the body
/// [`default_body`]).
pub(super) fn resolve(
    loc: &Located,
    r: &RenderFile,
    robot: &Robot,
) -> Result<RenderSettings, ScenarioError> {
    let mut cfg = RenderSettings::for_robot(robot);
    if let Some(s) = size(loc, &r.size, "render.size")? {
        (cfg.width, cfg.height) = s;
        cfg.size_at = r.size.as_ref().and_then(|v| size_at(loc, v.span()));
    }
    if let Some(s) = size(loc, &r.plot_size, "render.plot_size")? {
        (cfg.plot_width, cfg.plot_height) = s;
    }
    if let Some(a) = &r.axis {
        let [x0, x1, y0, y1] =
            exact::<f64, 4>(loc, a, "render.axis", "numbers [xmin, xmax, ymin, ymax]")?;
        if ![x0, x1, y0, y1].iter().all(|v| v.is_finite()) || x1 <= x0 || y1 <= y0 {
            return Err(loc.at(a.span(), "render.axis", format!(
                "[xmin, xmax, ymin, ymax] must be finite with xmin < xmax and ymin < ymax (got [{x0}, {x1}, {y0}, {y1}])"
            )));
        }
        cfg.axis = Some([x0, x1, y0, y1]);
    }
    if let Some(st) = &r.stride {
        let v = *st.get_ref();
        if !(1..=super::MAX_STEPS as i64).contains(&v) {
            return Err(loc.at(
                st.span(),
                "render.stride",
                format!(
                    "must be a whole number of steps, at least 1 and at most {} (got {v})",
                    super::MAX_STEPS
                ),
            ));
        }
        cfg.stride = v as usize;
    }
    if let Some(f) = &r.fps {
        let v = *f.get_ref();
        let (lo, hi) = FPS_RANGE;
        if !(v.is_finite() && (lo..=hi).contains(&v)) {
            return Err(loc.at(
                f.span(),
                "render.fps",
                format!(
                    "must be a number of frames per second from {lo} to {hi} (got {})",
                    if (1e-3..1e6).contains(&v.abs()) {
                        format!("{v}")
                    } else {
                        format!("{v:e}")
                    }
                ),
            ));
        }
        cfg.fps = Some(v);
    }
    if let Some(f) = &r.speed {
        let v = *f.get_ref();
        let (lo, hi) = SPEED_RANGE;
        if !(v.is_finite() && (lo..=hi).contains(&v)) {
            return Err(loc.at(
                f.span(),
                "render.speed",
                format!("must be a playback speed factor from {lo} to {hi} (got {v})"),
            ));
        }
        cfg.speed = v;
    }
    cfg.font_scale = factor(loc, &r.font_scale, "render.font_scale", FONT_SCALE_RANGE)?
        .unwrap_or(cfg.font_scale);
    cfg.line_width = factor(loc, &r.line_width, "render.line_width", LINE_WIDTH_RANGE)?
        .unwrap_or(cfg.line_width);
    body(loc, r, &mut cfg)?;
    if let Some(t) = &r.title {
        let v = t.get_ref();
        if v.chars().count() > MAX_TITLE || v.chars().any(char::is_control) {
            return Err(loc.at(
                t.span(),
                "render.title",
                format!("a title is one line of at most {MAX_TITLE} characters, without control characters such as newlines"),
            ));
        }
        super::title::check(v).map_err(|e| loc.at(t.span(), "render.title", e.0))?;
        cfg.title = Some(v.clone());
    }
    if let Some(u) = &r.length_unit {
        let v = u.get_ref().trim();
        if v.is_empty() || v.len() > 16 || v.chars().any(char::is_control) {
            return Err(loc.at(
                u.span(),
                "render.length_unit",
                "a short unit name, e.g. \"m\" or \"units\"",
            ));
        }
        cfg.length_unit = v.to_string();
    }
    if let Some(r) = &r.renderer {
        cfg.renderer = *r.get_ref();
    }
    cfg.body_color = color(loc, &r.body_color, "render.body_color", cfg.body_color)?;
    cfg.path_color = color(loc, &r.path_color, "render.path_color", cfg.path_color)?;
    cfg.reference_color = color(
        loc,
        &r.reference_color,
        "render.reference_color",
        cfg.reference_color,
    )?;
    Ok(cfg)
}

/// The file's `body`, when it gives one, into `cfg`.
fn body(loc: &Located, r: &RenderFile, cfg: &mut RenderSettings) -> Result<(), ScenarioError> {
    if let Some(b) = &r.body {
        let b = b.get_ref();
        cfg.body_length = positive(loc, &b.length, "render.body.length", "m")?;
        cfg.body_width = positive(loc, &b.width, "render.body.width", "m")?;
        cfg.body_given = true;
    }
    Ok(())
}

/// A size factor (`font_scale`, `line_width`) within `(lo, hi)`; `None` when absent.
fn factor(
    loc: &Located,
    f: &Option<S<f64>>,
    key: &str,
    (lo, hi): (f64, f64),
) -> Result<Option<f32>, ScenarioError> {
    let Some(f) = f else { return Ok(None) };
    let v = *f.get_ref();
    if !(v.is_finite() && (lo..=hi).contains(&v)) {
        return Err(loc.at(
            f.span(),
            key,
            format!("must be a factor from {lo} to {hi} (got {v})"),
        ));
    }
    Ok(Some(v as f32))
}

/// A `[width, height]` in pixels, each side 16 to [`MAX_SIDE`].
fn size(
    loc: &Located,
    v: &Option<S<Vec<u32>>>,
    key: &str,
) -> Result<Option<(u32, u32)>, ScenarioError> {
    let Some(size) = v else { return Ok(None) };
    let [w, h] = exact::<u32, 2>(loc, size, key, "numbers [width, height] in px")?;
    if !(16..=MAX_SIDE).contains(&w) || !(16..=MAX_SIDE).contains(&h) {
        return Err(loc.at(
            size.span(),
            key,
            format!("{w} x {h} px is out of range: each side must be 16 to {MAX_SIDE} px"),
        ));
    }
    Ok(Some((w, h)))
}

/// Where `span` starts in the file, as [`Located`] names places.
fn size_at(loc: &Located, span: std::ops::Range<usize>) -> Option<SizeAt> {
    let e = loc.error(Some(span), None, "");
    Some(SizeAt {
        line: e.line?,
        column: e.column?,
        source_line: e.source_line?,
    })
}
