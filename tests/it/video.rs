//! `wmr run --video`: `animation.mp4` parsed with the `mp4` crate's reader (boxes, one `avc1`
//! track of the even coded size, one sample per drawn frame at exactly the closed-form times),
//! its first sample decoded by openh264 against `frame_0000.png`, `[render] speed` on the MP4
//! and the GIF alike, located refusals of bad speeds, and, where ffprobe is installed, what
//! ffprobe reads from the file.

use crate::common;

use std::io::Cursor;
use std::path::Path;

use wmr_app::run::{RunOptions, RunOutcome, run_scenario};
use wmr_app::scenario::{RendererChoice, Scenario};

/// A 1 s run at `dt`, frames of `size`, with more `[render]` keys; `[render]` is line 12.
fn short_run(dt: f64, size: [u32; 2], render: &str) -> String {
    format!(
        "name = \"short\"\n[robot]\nkind = \"differential\"\nwheel_radius = 0.2\nhalf_track = 0.5\n\
         [sim]\ndt = {dt}\n[[segment]]\nduration = 1.0\nwheel_speeds = [0.5, 0.2]\n\
         [render]\nsize = [{}, {}]\n{render}",
        size[0], size[1]
    )
}

/// Runs `scenario` with a video and a GIF into `out` (no plots), on the CPU renderer.
fn run_with_video(scenario: Scenario, out: &Path) -> RunOutcome {
    let opts = RunOptions {
        out: Some(out.to_path_buf()),
        plots: false,
        gif: true,
        video: true,
        renderer: Some(RendererChoice::Cpu),
        ..RunOptions::default()
    };
    run_scenario(scenario, &opts).unwrap()
}

/// The top-level boxes of an MP4 file, by type, in order.
fn top_level_boxes(bytes: &[u8]) -> Vec<String> {
    let mut out = Vec::new();
    let mut at = 0usize;
    while at + 8 <= bytes.len() {
        let size = u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap()) as u64;
        let size = match size {
            1 => u64::from_be_bytes(bytes[at + 8..at + 16].try_into().unwrap()),
            0 => (bytes.len() - at) as u64,
            s => s,
        };
        out.push(String::from_utf8_lossy(&bytes[at + 4..at + 8]).into_owned());
        assert!(size >= 8, "box {} of {size} bytes", out.last().unwrap());
        at += size as usize;
    }
    assert_eq!(at, bytes.len(), "the boxes fill the file");
    out
}

fn reader(bytes: &[u8]) -> mp4::Mp4Reader<Cursor<&[u8]>> {
    mp4::Mp4Reader::read_header(Cursor::new(bytes), bytes.len() as u64).unwrap()
}

/// The first sample of track 1 decoded by openh264 (parameter sets from `avcC`, the AVCC
/// length prefixes turned into start codes), as RGB at the coded size.
fn decode_first(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    use openh264::formats::YUVSource;
    let mut r = reader(bytes);
    let track = &r.tracks()[&1];
    let mut annex_b = Vec::new();
    for nal in [
        track.sequence_parameter_set().unwrap(),
        track.picture_parameter_set().unwrap(),
    ] {
        annex_b.extend_from_slice(&[0, 0, 0, 1]);
        annex_b.extend_from_slice(nal);
    }
    let sample = r.read_sample(1, 1).unwrap().unwrap();
    let mut rest = &sample.bytes[..];
    while !rest.is_empty() {
        let len = u32::from_be_bytes(rest[..4].try_into().unwrap()) as usize;
        annex_b.extend_from_slice(&[0, 0, 0, 1]);
        annex_b.extend_from_slice(&rest[4..4 + len]);
        rest = &rest[4 + len..];
    }
    let mut dec = openh264::decoder::Decoder::new().unwrap();
    let yuv = dec
        .decode(&annex_b)
        .unwrap()
        .expect("the first sample is a picture");
    let (w, h) = yuv.dimensions();
    let mut rgb = vec![0; w * h * 3];
    yuv.write_rgb8(&mut rgb);
    (w as u32, h as u32, rgb)
}

/// PSNR (dB) of the decoded `rgb` (`w` wide) over `png`'s pixels.
fn psnr(png: &image::RgbaImage, w: u32, rgb: &[u8]) -> f64 {
    let mut se = 0.0;
    for (x, y, p) in png.enumerate_pixels() {
        let i = 3 * (y * w + x) as usize;
        for c in 0..3 {
            se += (f64::from(p[c]) - f64::from(rgb[i + c])).powi(2);
        }
    }
    let mse = se / f64::from(3 * png.width() * png.height());
    10.0 * (255.0 * 255.0 / mse).log10()
}

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// Each sample's (start, duration, sync) in ticks, with the track's timescale.
fn sample_times(bytes: &[u8]) -> (u32, Vec<(u64, u32, bool)>) {
    let mut r = reader(bytes);
    let track = &r.tracks()[&1];
    let (timescale, n) = (track.timescale(), track.sample_count());
    let samples = (1..=n)
        .map(|i| {
            let s = r.read_sample(1, i).unwrap().unwrap();
            (s.start_time, s.duration, s.is_sync)
        })
        .collect();
    (timescale, samples)
}

#[test]
fn the_video_holds_every_frame_at_its_exact_time_and_decodes_close_to_the_png() {
    let tmp = tempfile::tempdir().unwrap();
    // dt = 0.05 s, 21 rows, stride 2: 11 frames of 0.1 s each, 100 ticks of 1/1000 s. An odd
    // width (65) is coded one column wider.
    let s = Scenario::parse(&short_run(0.05, [65, 48], "stride = 2\n"), "s.toml", "s").unwrap();
    let o = run_with_video(s, &tmp.path().join("o"));
    let out = &o.out_dir;
    assert!(
        o.files.contains(&out.join("animation.mp4")),
        "{:?}",
        o.files
    );
    let bytes = std::fs::read(out.join("animation.mp4")).unwrap();
    let boxes = top_level_boxes(&bytes);
    for b in ["ftyp", "mdat", "moov"] {
        assert!(boxes.iter().any(|x| x == b), "{b} in {boxes:?}");
    }
    assert_eq!(boxes[0], "ftyp");
    let r = reader(&bytes);
    assert_eq!(r.tracks().len(), 1);
    let track = &r.tracks()[&1];
    assert_eq!(track.box_type().unwrap().to_string(), "avc1");
    assert_eq!(track.media_type().unwrap(), mp4::MediaType::H264);
    assert_eq!((track.width(), track.height()), (66, 48));
    assert_eq!(r.moov.mvhd.timescale, 1000);
    assert_eq!(r.moov.mvhd.duration, 1100);
    let (timescale, samples) = sample_times(&bytes);
    assert_eq!(timescale, 1000);
    assert_eq!(samples.len(), 11);
    for (i, &(start, duration, _)) in samples.iter().enumerate() {
        assert_eq!((start, duration), (100 * i as u64, 100), "sample {i}");
    }
    assert!(samples[0].2, "the first sample is a key frame");

    let png = image::open(out.join("frames/frame_0000.png"))
        .unwrap()
        .to_rgba8();
    let (w, h, rgb) = decode_first(&bytes);
    assert_eq!((w, h), (66, 48));
    // Thin saturated lines lose some colour to 4:2:0 chroma; 30 dB is 8 grey levels RMS.
    let db = psnr(&png, w, &rgb);
    assert!(db > 30.0, "first frame decodes at {db:.1} dB PSNR");
    // The padding column is the background, white, within the codec's error.
    for y in 0..h {
        let i = 3 * (y * w + 65) as usize;
        assert!(rgb[i..i + 3].iter().all(|&c| c >= 230), "pad at row {y}");
    }

    let json = summary(out);
    assert_eq!(json["render"]["video"], "animation.mp4");
    assert_eq!(json["render"]["video_frames"], 11);
    assert_eq!(json["render"]["video_fps"], 10.0);
    assert_eq!(json["render"]["video_timescale"], 1000);
    assert_eq!(json["render"]["video_frame_ticks"], 100);
}

#[test]
fn speed_divides_every_frames_time_in_the_video_and_the_gif() {
    let tmp = tempfile::tempdir().unwrap();
    // (extra keys, ticks a frame at 1000 a second or the given timescale, GIF delay in cs):
    // 0.1 s frames at speed 2 last 0.05 s, at 0.5 0.2 s; 1 / fps = 1/20 s at speed 0.25 is 0.2 s.
    let cases = [
        ("stride = 2\nspeed = 2.0\n", 1000, 50, 5),
        ("stride = 2\nspeed = 0.5\n", 1000, 200, 20),
        ("stride = 2\nfps = 20\nspeed = 0.25\n", 1000, 200, 20),
        // 1 / (30 * 1.5) s = 1/45 s: 23 ticks of 1/1035 s.
        ("stride = 2\nfps = 30\nspeed = 1.5\n", 1035, 23, 2),
    ];
    for (k, (keys, timescale, ticks, delay_cs)) in cases.into_iter().enumerate() {
        let s = Scenario::parse(&short_run(0.05, [32, 32], keys), "s.toml", "s").unwrap();
        let o = run_with_video(s, &tmp.path().join(k.to_string()));
        let bytes = std::fs::read(o.out_dir.join("animation.mp4")).unwrap();
        let (got_timescale, samples) = sample_times(&bytes);
        assert_eq!(got_timescale, timescale, "{keys}");
        assert_eq!(samples.len(), 11, "{keys}");
        for (i, &(start, duration, _)) in samples.iter().enumerate() {
            assert_eq!(
                (start, duration),
                (ticks * i as u64, ticks as u32),
                "{keys}"
            );
        }
        let timing = wmr_app::run::gif_timing(&o.scenario, 11);
        assert_eq!(timing.delays_cs[0], delay_cs, "{keys}");
        // The GIF lasts as long as the video, to its centisecond rounding.
        let video_cs = 11.0 * ticks as f64 / f64::from(timescale) * 100.0;
        assert!(
            (timing.total_cs() as f64 - video_cs).abs() <= 1.0,
            "{keys}: GIF {} cs, video {video_cs} cs",
            timing.total_cs()
        );
        let gif = std::fs::read(o.out_dir.join("animation.gif")).unwrap();
        let mut dec = gif::DecodeOptions::new().read_info(&gif[..]).unwrap();
        let first = dec.read_next_frame().unwrap().unwrap();
        assert_eq!(first.delay, delay_cs, "{keys}: the GIF's own first delay");
    }
}

#[test]
fn a_bad_speed_names_file_line_and_key() {
    for bad in ["0", "-1", "0.001", "101", "nan", "inf", "\"fast\""] {
        let src = short_run(0.05, [32, 32], &format!("speed = {bad}\n"));
        let Err(e) = Scenario::parse(&src, "s.toml", "s") else {
            panic!("speed = {bad} accepted");
        };
        // `speed` is the 13th line of the file.
        assert_eq!(e.line, Some(13), "{e}");
        assert!(e.to_string().starts_with("s.toml"), "{e}");
        if bad != "\"fast\"" {
            assert_eq!(e.key.as_deref(), Some("render.speed"), "{e}");
            assert!(e.message.contains("from 0.01 to 100"), "{e}");
        }
    }
    // From the command line: exit 2, nothing written.
    let tmp = tempfile::tempdir().unwrap();
    let src = short_run(0.05, [32, 32], "speed = 0\n");
    std::fs::write(tmp.path().join("s.toml"), src).unwrap();
    let o = common::wmr_within(
        tmp.path(),
        &["run", "s.toml", "--video", "--out", "o", "-q"],
        std::time::Duration::from_secs(60),
    );
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("s.toml:13") && stderr.contains("render.speed"),
        "{stderr}"
    );
    assert!(!tmp.path().join("o").exists());
}

#[test]
fn frames_too_large_for_h264_are_refused_before_drawing() {
    let tmp = tempfile::tempdir().unwrap();
    let src = short_run(0.05, [4000, 16], "stride = 20\n");
    std::fs::write(tmp.path().join("s.toml"), src).unwrap();
    let o = common::wmr_within(
        tmp.path(),
        &[
            "run",
            "s.toml",
            "--video",
            "--renderer",
            "cpu",
            "--out",
            "o",
            "-q",
        ],
        std::time::Duration::from_secs(60),
    );
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("render.size") && stderr.contains("3840"),
        "{stderr}"
    );
    assert!(!tmp.path().join("o").exists());
}

#[test]
fn an_encoder_error_names_the_video_file() {
    use wmr_app::output::frames::{FrameSink, FrameSinkConfig, VideoConfig};
    use wmr_app::output::video::VideoTiming;
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("animation.mp4");
    let sink = FrameSink::new(&FrameSinkConfig {
        dir: tmp.path().join("frames"),
        count: 2,
        gif: None,
        video: Some(VideoConfig {
            path: path.clone(),
            timing: VideoTiming::new(0.1),
            pad: [255; 3],
        }),
        progress: None,
    })
    .unwrap();
    // The second frame is of another size: the encoder refuses it.
    use wmr_app::renderer::FrameSink as _;
    assert!(sink.push(0, image::RgbaImage::new(32, 32)).is_ok());
    let _ = sink.push(1, image::RgbaImage::new(16, 32));
    let e = sink.finish().unwrap_err();
    let chain = format!("{:#}", anyhow_like(&e));
    assert!(chain.contains(&path.display().to_string()), "{chain}");
    assert!(chain.contains("frame 1 is (16, 32) px"), "{chain}");
    assert!(!path.exists(), "no half-written video is left");
    let code = wmr_app::Error::from(e).exit_code();
    assert_eq!(code, 1);
}

/// An error with its causes, as `main` prints them.
fn anyhow_like(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        s += &format!(": {c}");
        cause = c.source();
    }
    s
}

/// ffprobe's JSON about the video stream of `path`, counting its frames; `None` (the checks
/// skipped) when ffprobe is not installed.
fn ffprobe(path: &Path) -> Option<serde_json::Value> {
    let o = std::process::Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args([
            "-show_entries",
            "stream=codec_name,pix_fmt,width,height,nb_read_frames,nb_frames,duration,r_frame_rate",
        ])
        .args(["-of", "json"])
        .arg(path)
        .output();
    match o {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            assert!(
                std::env::var_os("CI").is_none(),
                "CI is set but ffprobe is not installed (.ci/run installs ffmpeg)"
            );
            eprintln!("ffprobe is not installed: its checks are skipped");
            None
        }
        Err(e) => panic!("ffprobe: {e}"),
        Ok(o) => {
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            Some(serde_json::from_slice(&o.stdout).unwrap())
        }
    }
}

#[test]
fn ffprobe_reads_h264_yuv420p_with_every_frame_and_the_right_duration() {
    let tmp = tempfile::tempdir().unwrap();
    // 21 frames at 30 a second: 0.7 s.
    let s = Scenario::parse(&short_run(0.05, [48, 33], "fps = 30\n"), "s.toml", "s").unwrap();
    let o = run_with_video(s, &tmp.path().join("o"));
    let Some(json) = ffprobe(&o.out_dir.join("animation.mp4")) else {
        return;
    };
    let st = &json["streams"][0];
    assert_eq!(st["codec_name"], "h264", "{json}");
    assert_eq!(st["pix_fmt"], "yuv420p", "{json}");
    assert_eq!(
        (st["width"].as_u64(), st["height"].as_u64()),
        (Some(48), Some(34))
    );
    assert_eq!(st["nb_read_frames"], "21", "{json}");
    assert_eq!(st["nb_frames"], "21", "{json}");
    assert_eq!(st["r_frame_rate"], "30/1", "{json}");
    let duration: f64 = st["duration"].as_str().unwrap().parse().unwrap();
    assert!((duration - 21.0 / 30.0).abs() < 1e-3, "{duration} s");
}

/// The check, on the lecture scene as it is built in (800 x 800, dt = 0.1 s, stride 1):
/// one H.264 frame per drawn frame, at 1 / (stride * dt) frames a second, and a duration of
/// frames / fps.
#[test]
fn ffprobe_on_the_lecture_scenes_video() {
    let tmp = tempfile::tempdir().unwrap();
    let s = Scenario::from_path_or_builtin("lecture10-spiral").unwrap();
    let o = run_with_video(s, &tmp.path().join("lecture"));
    let render = o.render.as_ref().unwrap();
    let frames = render.frames;
    let fps = summary(&o.out_dir)["render"]["video_fps"].as_f64().unwrap();
    // A frame per stride * dt of simulated time, played in real time.
    let cfg = &o.scenario.render;
    let expected_fps = 1.0 / (cfg.stride as f64 * o.scenario.simulation.dt);
    assert!((fps - expected_fps).abs() < 1e-9, "{fps} fps");
    let Some(json) = ffprobe(&o.out_dir.join("animation.mp4")) else {
        return;
    };
    let st = &json["streams"][0];
    assert_eq!(st["codec_name"], "h264", "{json}");
    assert_eq!(st["pix_fmt"], "yuv420p", "{json}");
    assert_eq!(st["nb_read_frames"], frames.to_string(), "{json}");
    let duration: f64 = st["duration"].as_str().unwrap().parse().unwrap();
    assert!(
        (duration - frames as f64 / fps).abs() < 1e-3,
        "{duration} s for {frames} frames at {fps} fps"
    );
}
