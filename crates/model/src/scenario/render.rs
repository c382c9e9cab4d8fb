//! The `[render]` table: how frames and summary plots are to be drawn, checked into
//! [`RenderSettings`] (frame and plot size, axis, stride, playback rate and speed, body, title,
//! colours, length unit).
//!
//! This is scenario data, not drawing: it must not know the animation, the plots or the GPU
//! that consume it.

use super::check::{exact, positive};
use super::error::{Located, ScenarioError};
use super::file::{RenderFile, S};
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
    pub body_length: f64,
    pub body_width: f64,
    /// Title template; `{t}` becomes the frame's time, e.g. `t = 12.5 s`.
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
            body_length: 0.4,
            body_width: 0.2,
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

/// Checks a `[render]` table; keys it leaves out keep their defaults.
pub(super) fn resolve(loc: &Located, r: &RenderFile) -> Result<RenderSettings, ScenarioError> {
    let mut cfg = RenderSettings::default();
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
    if let Some(b) = &r.body {
        let b = b.get_ref();
        cfg.body_length = positive(loc, &b.length, "render.body.length", "m")?;
        cfg.body_width = positive(loc, &b.width, "render.body.width", "m")?;
    }
    if let Some(t) = &r.title {
        let v = t.get_ref();
        if v.chars().count() > MAX_TITLE || v.chars().any(char::is_control) {
            return Err(loc.at(
                t.span(),
                "render.title",
                format!("a title is one line of at most {MAX_TITLE} characters, without control characters such as newlines"),
            ));
        }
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

/// A MATLAB colour letter or name; `default` when the key is absent.
fn color(
    loc: &Located,
    c: &Option<S<String>>,
    key: &str,
    default: Rgba,
) -> Result<Rgba, ScenarioError> {
    match c {
        None => Ok(default),
        Some(c) => matlab_color(c.get_ref()).ok_or_else(|| loc.at(c.span(), key, format!(
            "`{}` is not a MATLAB colour: use r, g, b, c, m, y, k, w or red, green, blue, cyan, magenta, yellow, black, white",
            c.get_ref()
        ))),
    }
}
