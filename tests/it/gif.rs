//! `animation.gif` against the PNG frames it is made from: every pixel of a solid scene colour
//! is the same colour in the GIF, the GIF plays in real time (dropping frames when a frame would
//! last under the GIF minimum of 2 cs), and `[render] fps` sets the rate.

use crate::common::gpu_tests::GpuTest;

use std::path::Path;

use wmr_app::render::GpuContext;
use wmr_app::run::{RunOptions, RunOutcome, run_scenario};
use wmr_app::scenario::{RendererChoice, Scenario};

/// Runs `scenario` with a GIF into `out` (frames only, no plots), on the CPU renderer.
fn run_with_gif(scenario: Scenario, out: &Path) -> RunOutcome {
    run_with_gif_on(scenario, out, RendererChoice::Cpu)
}

fn run_with_gif_on(scenario: Scenario, out: &Path, renderer: RendererChoice) -> RunOutcome {
    let opts = RunOptions {
        out: Some(out.to_path_buf()),
        plots: false,
        gif: true,
        renderer: Some(renderer),
        ..RunOptions::default()
    };
    run_scenario(scenario, &opts).unwrap()
}

/// A GIF's frames as the player shows them (each drawn over the previous one, as their
/// disposal `Keep` says), with their delays in centiseconds.
fn decode(path: &Path) -> Vec<(image::RgbaImage, u16)> {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let (w, h) = (u32::from(dec.width()), u32::from(dec.height()));
    let mut canvas = image::RgbaImage::new(w, h);
    let mut out = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        assert_eq!(f.dispose, gif::DisposalMethod::Keep);
        let (fw, fh) = (u32::from(f.width), u32::from(f.height));
        for y in 0..fh {
            for x in 0..fw {
                let i = 4 * (y * fw + x) as usize;
                let p = image::Rgba([f.buffer[i], f.buffer[i + 1], f.buffer[i + 2], 255]);
                canvas.put_pixel(u32::from(f.left) + x, u32::from(f.top) + y, p);
            }
        }
        out.push((canvas.clone(), f.delay));
    }
    out
}

/// What a GIF frame differs by from its PNG frame: how many of the PNG's pixels of a solid
/// colour differ, and the largest channel difference over all pixels.
struct FrameDiff {
    solid_pixels: usize,
    solid_wrong: usize,
    max_diff: u8,
}

fn diff(png: &image::RgbaImage, gif: &image::RgbaImage, solid: &[[u8; 3]]) -> FrameDiff {
    let mut d = FrameDiff {
        solid_pixels: 0,
        solid_wrong: 0,
        max_diff: 0,
    };
    for (p, g) in png.pixels().zip(gif.pixels()) {
        let (p, g) = ([p[0], p[1], p[2]], [g[0], g[1], g[2]]);
        let most = (0..3).map(|k| p[k].abs_diff(g[k])).max().unwrap_or(0);
        d.max_diff = d.max_diff.max(most);
        if solid.contains(&p) {
            d.solid_pixels += 1;
            d.solid_wrong += usize::from(most > 0);
        }
    }
    d
}

/// Renders a built-in scenario with a GIF and checks every kept frame against its PNG.
/// `must_hold` are colours the scene is known to draw (MATLAB's letters it uses).
fn solid_colours_survive(name: &str, must_hold: &[[u8; 3]]) {
    solid_colours_survive_on(name, must_hold, RendererChoice::Cpu);
}

fn solid_colours_survive_on(name: &str, must_hold: &[[u8; 3]], renderer: RendererChoice) {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = Scenario::from_path_or_builtin(name).unwrap();
    let o = run_with_gif_on(scenario, &tmp.path().join("o"), renderer);
    let plan = wmr_app::view::FramePlan::new(&o.scenario.simulation, &o.run, &o.scenario.render);
    let solid = wmr_app::view::palette::solid_colors(&plan, &o.run.trajectory);
    for c in must_hold {
        assert!(solid.contains(c), "{name}: {c:?} not among {solid:?}");
    }
    let gif = decode(&o.out_dir.join("animation.gif"));
    assert_eq!(gif.len(), plan.rows.len(), "{name}: every frame is kept");
    let (mut max_diff, mut solid_pixels) = (0, 0);
    for (i, (g, _)) in gif.iter().enumerate() {
        let png = image::open(
            o.out_dir
                .join("frames")
                .join(wmr_app::output::frames::frame_name(i, plan.rows.len())),
        )
        .unwrap()
        .to_rgba8();
        let d = diff(&png, g, &solid);
        assert_eq!(
            d.solid_wrong, 0,
            "{name} frame {i}: solid pixels changed colour"
        );
        max_diff = max_diff.max(d.max_diff);
        solid_pixels += d.solid_pixels;
    }
    // Most of a frame is background, lines and text in solid colours.
    let all = gif.len() * (plan.width * plan.height) as usize;
    assert!(
        solid_pixels * 10 > all * 9,
        "{name}: {solid_pixels} of {all}"
    );
    // Anti-aliased shades are exact when a frame's changed rectangle has at most 256 colours,
    // else the farthest-first choice keeps each within a few steps (measured: 3 to 9; the old
    // 64-colour palette learnt from the first frame was 182 off).
    eprintln!(
        "{name}: {} frames, max channel difference over all pixels {max_diff}",
        gif.len()
    );
    assert!(max_diff <= 16, "{name}: max channel difference {max_diff}");
}

const WHITE: [u8; 3] = [255, 255, 255];
const BLACK: [u8; 3] = [0, 0, 0];
const BLUE: [u8; 3] = [0, 0, 255];
const RED: [u8; 3] = [255, 0, 0];
const GREEN: [u8; 3] = [0, 255, 0];

#[test]
fn the_lecture_gif_keeps_matlabs_colours() {
    solid_colours_survive("lecture10-spiral", &[WHITE, BLACK, BLUE, GREEN]);
}

/// The run opens its own context; `_ctx` says there is an adapter.
fn the_lecture_gif_drawn_on_a_gpu_keeps_matlabs_colours(_ctx: GpuContext) {
    // The GPU's 8-bit target rounds a solid colour as the CPU renderer does.
    solid_colours_survive_on(
        "lecture10-spiral",
        &[WHITE, BLACK, BLUE, GREEN],
        RendererChoice::Gpu,
    );
}

#[test]
fn a_pursuit_gif_keeps_its_marker_and_waypoint_colours() {
    solid_colours_survive("diff-waypoints", &[WHITE, BLACK, BLUE, GREEN, RED]);
}

#[test]
fn a_mecanum_tracking_gif_keeps_its_reference_colour() {
    solid_colours_survive("mecanum-figure8", &[WHITE, BLACK, BLUE, GREEN, RED]);
}

/// A 1 s drive at `dt`, frames of 64 x 64, with extra `[render]` lines.
fn short_run(dt: f64, render: &str) -> String {
    format!(
        "name = \"short\"\n[robot]\nkind = \"differential\"\nwheel_radius = 0.2\nhalf_track = 0.5\n\
         [sim]\ndt = {dt}\n[[segment]]\nduration = 1.0\nwheel_speeds = [0.5, 0.2]\n\
         [render]\nsize = [64, 64]\n{render}"
    )
}

fn wmr(dir: &Path, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

#[test]
fn frames_of_one_centisecond_are_halved_and_the_gif_plays_in_real_time() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("s.toml"), short_run(0.01, "stride = 1\n")).unwrap();
    let o = wmr(
        tmp.path(),
        &["run", "s.toml", "--gif", "--renderer", "cpu", "--out", "o"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stderr = String::from_utf8_lossy(&o.stderr);
    let notes: Vec<&str> = stderr.lines().filter(|l| l.starts_with("note:")).collect();
    assert_eq!(notes.len(), 1, "{stderr}");
    assert!(notes[0].contains("50 of 101 frames"), "{}", notes[0]);
    assert!(notes[0].contains("every 2nd"), "{}", notes[0]);
    // 101 frames of 0.01 s (t = 0 .. 1 s) are all written as PNG.
    assert_eq!(
        std::fs::read_dir(tmp.path().join("o/frames"))
            .unwrap()
            .count(),
        101
    );
    // The GIF keeps frames 0, 2, ..., 96 and the last (100), which shows for the final 2 cs:
    // 50 frames, 101 cs in all, the run's 1 s and its last frame's 0.01 s.
    let gif = decode(&tmp.path().join("o/animation.gif"));
    assert_eq!(gif.len(), 50);
    let delays: Vec<u16> = gif.iter().map(|g| g.1).collect();
    assert!(delays.iter().all(|&d| d >= 2), "{delays:?}");
    let total: u32 = delays.iter().map(|&d| u32::from(d)).sum();
    assert!(total.abs_diff(100) <= 1, "{total} cs for a 1 s run");
    // Frame 2k of the GIF is drawn frame 2k (its PNG), the last one frame 100.
    let png = |i: usize| {
        image::open(tmp.path().join(format!("o/frames/frame_{i:04}.png")))
            .unwrap()
            .to_rgba8()
    };
    let solid = [WHITE, BLACK, BLUE];
    assert_eq!(diff(&png(20), &gif[10].0, &solid).solid_wrong, 0);
    assert_eq!(diff(&png(100), &gif[49].0, &solid).solid_wrong, 0);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("o/summary.json")).unwrap())
            .unwrap();
    assert_eq!(json["render"]["frames"], 101);
    assert_eq!(json["render"]["gif_frames"], 50);
    assert_eq!(json["render"]["gif_frame_delay_s"], 1.01 / 50.0);
}

#[test]
fn fps_sets_each_frames_delay() {
    let tmp = tempfile::tempdir().unwrap();
    // 10 frames a second: 0.1 s each, all 101 kept, 10.1 s in all; no note.
    let s = Scenario::parse(&short_run(0.01, "fps = 10\n"), "s.toml", "s").unwrap();
    assert_eq!(s.render.fps, Some(10.0));
    let o = run_with_gif(s, &tmp.path().join("a"));
    let gif = decode(&o.out_dir.join("animation.gif"));
    assert_eq!(gif.len(), 101);
    assert!(gif.iter().all(|g| g.1 == 10));
    assert_eq!(wmr_app::run::gif_note(&o), None);
    // 200 a second, 0.5 cs each: every 4th frame while 2 cs remain for the last, which starts
    // at 50.5 cs rounded (51) - 2 = 49 cs: frames 0, 4, ..., 92 (from 46 cs), then 100.
    let s = Scenario::parse(&short_run(0.01, "fps = 200\n"), "s.toml", "s").unwrap();
    let o = run_with_gif(s, &tmp.path().join("b"));
    let gif = decode(&o.out_dir.join("animation.gif"));
    let delays: Vec<u16> = gif.iter().map(|g| g.1).collect();
    let mut want = vec![2; 23];
    want.extend([3, 2]);
    assert_eq!(delays, want);
    assert!(
        wmr_app::run::gif_note(&o)
            .unwrap()
            .contains("25 of 101 frames (every 4th")
    );
    // stride 5 at dt = 0.01: 0.05 s each, 21 frames, as before fps existed.
    let s = Scenario::parse(&short_run(0.01, "stride = 5\n"), "s.toml", "s").unwrap();
    let o = run_with_gif(s, &tmp.path().join("c"));
    let gif = decode(&o.out_dir.join("animation.gif"));
    assert_eq!(gif.len(), 21);
    assert!(gif.iter().all(|g| g.1 == 5));
}

#[test]
fn a_bad_fps_names_file_line_and_key() {
    for bad in ["0", "-5", "1001", "nan", "inf", "\"fast\""] {
        let src = short_run(0.01, &format!("fps = {bad}\n"));
        let Err(e) = Scenario::parse(&src, "s.toml", "s") else {
            panic!("fps = {bad} accepted");
        };
        // The line of `fps` is the 13th of the file.
        assert_eq!(e.line, Some(13), "{e}");
        assert!(e.to_string().starts_with("s.toml"), "{e}");
        if bad != "\"fast\"" {
            assert_eq!(e.key.as_deref(), Some("render.fps"), "{e}");
            assert!(e.message.contains("frames per second"), "{e}");
        }
    }
}

/// The tests of this module that need an adapter (the `gpu` target runs them).
pub(crate) const GPU: &[GpuTest] = &[GpuTest::new(
    "the_lecture_gif_drawn_on_a_gpu_keeps_matlabs_colours",
    the_lecture_gif_drawn_on_a_gpu_keeps_matlabs_colours,
)];
