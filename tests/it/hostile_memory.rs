//! Hostile sizes and names (issue 26): runs drawn together that would not fit in memory are
//! refused (exit 2) before anything is simulated or written; GIF and MP4 frames over their
//! limits are refused with an error at the scenario's `size` key; the frame queues and the CPU
//! renderer's workers hold a bounded number of bytes however large the frames; and
//! `wmr compare` prints hostile file names escaped, so no line it prints can be a CI runner's
//! command (`::error ...`) and no escape sequence reaches the terminal.

use std::path::Path;
use std::time::{Duration, Instant};

use crate::common;
use common::wmr_within;

/// A scenario of `steps` steps of 0.01 s drawn at `size` with `render` added to `[render]`.
fn scenario(steps: usize, size: [u32; 2], render: &str) -> String {
    format!(
        "name = \"hostile\"\n[robot]\nkind = \"differential\"\nwheel_radius = 0.2\nhalf_track = 0.5\n\
         [sim]\ndt = 0.01\n[[segment]]\nduration = {:?}\nwheel_speeds = [0.5, 0.2]\n\
         [render]\nsize = [{}, {}]\n{render}",
        steps as f64 * 0.01,
        size[0],
        size[1]
    )
}

/// The entries of `dir` other than `keep`.
fn left_in(dir: &Path, keep: &[&str]) -> Vec<std::ffi::OsString> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .filter(|n| !keep.iter().any(|k| n == k))
        .collect()
}

/// Runs `args` in a folder holding `s.toml` (`src`); asserts exit 2 within `limit`, a message
/// holding each of `says`, and nothing written beside `s.toml`. Returns stderr.
fn refused(src: &str, args: &[&str], says: &[&str], limit: Duration) -> String {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("s.toml"), src).unwrap();
    let start = Instant::now();
    let o = wmr_within(tmp.path(), args, Duration::from_secs(120));
    let took = start.elapsed();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
    for s in says {
        assert!(stderr.contains(s), "{args:?}: no `{s}` in {stderr}");
    }
    assert!(took < limit, "{args:?} took {took:?}: refused too late");
    let left = left_in(tmp.path(), &["s.toml"]);
    assert!(left.is_empty(), "{args:?} wrote {left:?}");
    stderr
}

#[test]
fn seventeen_runs_of_one_scenario_together_are_refused_before_anything_runs() {
    // The case: 17 runs of a scenario at the step limit aborted on an 80 MB
    // allocation; the run count is checked before any scenario is loaded or simulated.
    let big = scenario(5_000_000, [64, 64], "");
    let mut args = vec!["run"];
    args.extend(["s.toml"; 17]);
    args.extend(["--together", "--renderer", "cpu", "--out", "o"]);
    refused(
        &big,
        &args,
        &["17 runs", "at most 16"],
        Duration::from_secs(5),
    );
    // Six scenarios times three integrators are 18 runs.
    let mut args = vec!["run"];
    args.extend(["s.toml"; 6]);
    args.extend([
        "--together",
        "--integrator",
        "euler,rk4,exact",
        "--no-render",
        "--out",
        "o",
    ]);
    refused(
        &big,
        &args,
        &["18 runs", "at most 16"],
        Duration::from_secs(5),
    );
}

#[test]
fn together_runs_holding_more_rows_than_one_run_may_are_refused_before_simulating() {
    // Two runs of 5,000,000 steps are 10,000,002 rows (about 720 MB of trajectories), over
    // the one-run limit of 5,000,001: refused before either is simulated (simulating them
    // takes several seconds and the memory the issue ran out of).
    let big = scenario(5_000_000, [64, 64], "");
    let stderr = refused(
        &big,
        &[
            "run",
            "s.toml",
            "s.toml",
            "--together",
            "--no-render",
            "--out",
            "o",
        ],
        &[
            "2 runs",
            "10000002 rows",
            "over the limit of 5000001",
            "s.toml",
        ],
        Duration::from_secs(5),
    );
    assert!(!stderr.contains("memory allocation"), "{stderr}");
    // Also through an integrator list of one scenario.
    refused(
        &big,
        &["run", "s.toml", "--integrator", "euler,rk4", "--no-render"],
        &["2 runs", "rows in all"],
        Duration::from_secs(5),
    );
}

#[test]
fn sixteen_short_runs_together_still_run() {
    // The limits leave room: 16 runs of 100 steps, numbers only.
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("s.toml"), scenario(100, [64, 64], "")).unwrap();
    let mut args = vec!["run"];
    args.extend(["s.toml"; 16]);
    args.extend(["--together", "--no-render", "--out", "o", "-q"]);
    let o = wmr_within(tmp.path(), &args, Duration::from_secs(60));
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let runs = std::fs::read_dir(tmp.path().join("o/runs"))
        .unwrap()
        .count();
    assert_eq!(runs, 16);
}

#[test]
fn gif_frames_over_the_limit_are_refused_at_the_size_key() {
    // `size` is on line 12 of the scenario, after `[render]`.
    let src = scenario(10, [8192, 8192], "stride = 5\n");
    let stderr = refused(
        &src,
        &["run", "s.toml", "--gif", "--renderer", "cpu", "--out", "o"],
        &[
            "s.toml:12:8: key `render.size`: --gif: 8192 x 8192 px",
            "over the GIF limit of 16777216",
        ],
        Duration::from_secs(10),
    );
    assert!(stderr.contains("size = [8192, 8192]"), "{stderr}");
    // Just over: one column more than 4096 x 4096.
    refused(
        &scenario(10, [4097, 4096], "stride = 5\n"),
        &["run", "s.toml", "--gif", "--renderer", "cpu", "--out", "o"],
        &["s.toml:12:8: key `render.size`: --gif: 4097 x 4096"],
        Duration::from_secs(10),
    );
    // The same scenario drawn together with another is refused the same way.
    refused(
        &src,
        &[
            "run",
            "s.toml",
            "s.toml",
            "--together",
            "--gif",
            "--renderer",
            "cpu",
            "--out",
            "o",
        ],
        &["s.toml:12:8: key `render.size`: --gif"],
        Duration::from_secs(10),
    );
    // The limit in pixels, not per side.
    use wmr_app::output::gif::{MAX_PIXELS, check_size};
    assert_eq!(MAX_PIXELS, 4096 * 4096);
    assert!(check_size(4096, 4096).is_ok());
    assert!(check_size(8192, 2048).is_ok());
    assert!(check_size(16, 16).is_ok());
    assert!(check_size(4097, 4096).is_err());
    assert!(check_size(8192, 8192).is_err());
}

#[test]
fn mp4_frames_over_the_limit_are_refused_at_the_size_key() {
    let src = scenario(10, [4000, 16], "stride = 5\n");
    refused(
        &src,
        &[
            "run",
            "s.toml",
            "--video",
            "--renderer",
            "cpu",
            "--out",
            "o",
        ],
        &[
            "s.toml:12:8: key `render.size`: --video: 4000 x 16 px",
            "3840 x 2160",
        ],
        Duration::from_secs(10),
    );
}

#[test]
fn in_flight_frames_stay_within_a_fixed_budget_however_large() {
    use wmr_app::output::frames::{MAX_PNG_WORKERS, QUEUE, frames_within_budget};
    use wmr_app::raster::frames::{WINDOW_PER_THREAD, workers_within_budget};
    // Small frames: every core and full queues, as before.
    assert_eq!(workers_within_budget(800, 800, 16, true), 16);
    assert_eq!(frames_within_budget(800, 800, QUEUE), QUEUE);
    // 8192 x 8192 (256 MiB a frame): one worker, one frame a queue, one PNG worker.
    assert_eq!(workers_within_budget(8192, 8192, 16, true), 1);
    assert_eq!(workers_within_budget(8192, 8192, 16, false), 1);
    assert_eq!(frames_within_budget(8192, 8192, QUEUE), 1);
    assert_eq!(frames_within_budget(8192, 8192, MAX_PNG_WORKERS), 1);
    // The frames a GIF or MP4 run of the largest frames each allows holds at most (a model of
    // the CPU path: the two static layers, each worker's frame and path layer and its window
    // ahead of the sink, the one the sink hands over, a queue and the frame being encoded, and
    // the GIF's previous frame) stay under 1 GiB on a machine of any size.
    for (w, h) in [(4096u32, 4096u32), (8192, 2048), (3840, 2160), (2160, 3840)] {
        for cores in [1, 2, 16, 128] {
            let frame = 4 * u64::from(w) * u64::from(h);
            let workers = workers_within_budget(w, h, cores, true) as u64;
            let depth = frames_within_budget(w, h, QUEUE) as u64;
            let frames = 2 + workers * (2 + WINDOW_PER_THREAD as u64) + 1 + depth + 1 + 1;
            assert!(
                frames * frame <= 1 << 30,
                "{w} x {h} on {cores} cores: {frames} frames of {frame} bytes"
            );
        }
    }
}

/// Names a pull request could give PNG files: a GitHub workflow command after a newline, and
/// terminal escape sequences (retitle, clear screen).
const INJECTED: &str = "x\n::error title=pwned::injected.png";
const ESCAPES: &str = "e\u{1b}]0;pwned\u{7}\u{1b}[2J.png";

fn png(path: &Path, shade: u8) {
    image::RgbaImage::from_pixel(8, 8, image::Rgba([shade, shade, shade, 255]))
        .save_with_format(path, image::ImageFormat::Png)
        .unwrap();
}

/// Asserts that no line of `out` is a workflow command and no ESC reaches it.
fn assert_safe(what: &str, out: &[u8]) {
    let text = String::from_utf8_lossy(out);
    assert!(!text.contains('\u{1b}'), "{what}: an ESC byte in {text:?}");
    assert!(!text.contains('\u{7}'), "{what}: a BEL byte in {text:?}");
    for line in text.lines() {
        assert!(
            !line.trim_start().starts_with("::"),
            "{what}: a workflow command line {line:?}"
        );
    }
}

#[test]
fn compare_prints_hostile_file_names_escaped_and_keeps_json_pure() {
    let tmp = tempfile::tempdir().unwrap();
    let (exp, act) = (tmp.path().join("exp"), tmp.path().join("act"));
    std::fs::create_dir_all(&exp).unwrap();
    std::fs::create_dir_all(&act).unwrap();
    // One name differs, one matches, one is only in the expected folder.
    png(&exp.join(INJECTED), 0);
    png(&act.join(INJECTED), 255);
    png(&exp.join(ESCAPES), 10);
    png(&act.join(ESCAPES), 10);
    png(&exp.join("gone\n::add-mask::secret.png"), 10);
    let o = wmr_within(
        tmp.path(),
        &["compare", "exp", "act"],
        Duration::from_secs(60),
    );
    assert_eq!(o.status.code(), Some(1), "{o:?}");
    assert_safe("compare stdout", &o.stdout);
    assert_safe("compare stderr", &o.stderr);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("FAIL x\\n::error title=pwned::injected.png: max channel diff 255"),
        "{stdout}"
    );
    assert!(
        stdout.contains("PASS e\\x1b]0;pwned\\x07\\x1b[2J.png:"),
        "{stdout}"
    );
    assert!(
        stdout.contains("FAIL gone\\n::add-mask::secret.png: missing from"),
        "{stdout}"
    );
    // --json: stdout is one JSON document holding the names as they are.
    let o = wmr_within(
        tmp.path(),
        &["compare", "exp", "act", "--json"],
        Duration::from_secs(60),
    );
    assert_eq!(o.status.code(), Some(1));
    assert_safe("compare --json stdout", &o.stdout);
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).expect("pure JSON");
    let names: Vec<&str> = doc["images"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["name"].as_str().unwrap())
        .collect();
    assert!(
        names.contains(&INJECTED) && names.contains(&ESCAPES),
        "{names:?}"
    );
    // Two files named on the command line, each with a hostile name.
    let o = wmr_within(
        &exp,
        &["compare", INJECTED, ESCAPES, "--exact"],
        Duration::from_secs(60),
    );
    assert_eq!(o.status.code(), Some(1), "{o:?}");
    assert_safe("compare of two files, stdout", &o.stdout);
    assert_safe("compare of two files, stderr", &o.stderr);
}
