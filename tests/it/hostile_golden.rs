//! Golden sets as a hostile pull request writes them, through the binary: a manifest that
//! names files outside the repository, devices, FIFOs, `/proc` or huge files is refused (exit
//! 2, naming the manifest and key) without the file being read or quoted; links out of the root
//! are refused, links inside followed; file names cannot inject CI workflow commands or
//! terminal escapes; deep sets and impossible manifest values are errors; wmr's staging
//! folders are not sets; and a check running while `wmr golden` rewrites the set passes.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const SCENARIO: &str = "name = \"small\"\n[robot]\nkind = \"differential\"\nwheel_radius = 0.2\nhalf_track = 0.5\n[sim]\ndt = 0.1\n[[segment]]\nduration = 2.0\nwheel_speeds = [0.5, 0.2]\n[render]\nstride = 5\n";

const LIMIT: Duration = Duration::from_secs(60);

/// `wmr ARGS` in `dir` with extra environment variables, killed (failing) after [`LIMIT`].
fn wmr_env(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(args)
        .current_dir(dir)
        .envs(env.iter().copied())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > LIMIT {
            child.kill().unwrap();
            panic!("wmr {args:?} took more than {LIMIT:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.wait_with_output().unwrap()
}

fn wmr(dir: &Path, args: &[&str]) -> Output {
    common::wmr_within(dir, args, LIMIT)
}

/// stdout and stderr together.
fn all(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A repository (a `.git` folder, so it is the root) with `small.toml` and its golden set
/// `g/small` (64 x 64 px, first and last frames).
fn repo() -> tempfile::TempDir {
    let t = tempfile::tempdir().unwrap();
    std::fs::create_dir(t.path().join(".git")).unwrap();
    std::fs::write(t.path().join("small.toml"), SCENARIO).unwrap();
    golden(t.path(), "g");
    t
}

fn golden(dir: &Path, out: &str) {
    golden_of(dir, "small.toml", out, "first,last");
}

/// `wmr golden SCENARIO --out OUT --frames FRAMES` at 64 x 64 px on the CPU.
fn golden_of(dir: &Path, scenario: &str, out: &str, frames: &str) {
    let o = wmr(
        dir,
        &[
            "golden",
            scenario,
            "--out",
            out,
            "--size",
            "64x64",
            "--plot-size",
            "64x64",
            "--frames",
            frames,
            "--renderer",
            "cpu",
            "-q",
        ],
    );
    assert!(o.status.success(), "{}", all(&o));
}

fn manifest(t: &tempfile::TempDir) -> PathBuf {
    t.path().join("g/small/golden.toml")
}

fn set_scenario(t: &tempfile::TempDir, value: &str) {
    let text = std::fs::read_to_string(manifest(t)).unwrap();
    let line = text.lines().find(|l| l.starts_with("scenario =")).unwrap();
    let quoted = toml::Value::String(value.into()).to_string();
    std::fs::write(
        manifest(t),
        text.replacen(line, &format!("scenario = {quoted}"), 1),
    )
    .unwrap();
}

/// A check of `g` that must be refused as bad input naming the manifest and `key`.
fn refused(t: &tempfile::TempDir, extra: &[&str], key: &str) -> String {
    let mut args = vec!["check", "g"];
    args.extend_from_slice(extra);
    let o = wmr_env(t.path(), &args, &[("HOSTILE_CANARY", "canary-secret-42")]);
    let text = all(&o);
    assert_eq!(o.status.code(), Some(2), "{text}");
    // The set's error entry, on stdout with the other findings.
    assert!(
        text.contains(&format!("small/golden.toml: key `{key}`:")),
        "{text}"
    );
    assert!(!text.contains("canary-secret-42"), "{text}");
    assert!(!text.contains("root:x:0:0"), "{text}");
    text
}

#[test]
fn scenarios_outside_the_root_are_refused_unread() {
    let t = repo();
    let outside = tempfile::tempdir().unwrap();
    std::fs::write(
        outside.path().join("secret.toml"),
        "top-secret-contents = 1\n",
    )
    .unwrap();
    for name in ["/etc/passwd", "../../../../../../../../etc/passwd"] {
        set_scenario(&t, name);
        let text = refused(&t, &[], "scenario");
        assert!(text.contains("outside the root"), "{text}");
    }
    std::os::unix::fs::symlink(
        outside.path().join("secret.toml"),
        t.path().join("g/small/link.toml"),
    )
    .unwrap();
    set_scenario(&t, "link.toml");
    let text = refused(&t, &[], "scenario");
    assert!(!text.contains("top-secret-contents"), "{text}");
    // A path is never taken for a built-in name.
    set_scenario(&t, "sub/lecture10-spin");
    refused(&t, &[], "scenario");
    // Inside the root and valid: the check runs (and passes).
    set_scenario(&t, "../../small.toml");
    let o = wmr(t.path(), &["check", "g"]);
    assert_eq!(o.status.code(), Some(0), "{}", all(&o));
}

#[test]
fn proc_devices_fifos_and_huge_files_are_refused_at_once() {
    let t = repo();
    set_scenario(&t, "/proc/self/environ");
    refused(&t, &[], "scenario");
    // With the whole file system as the root, /proc is still not a regular file.
    let text = refused(&t, &["--root", "/"], "scenario");
    assert!(text.contains("proc"), "{text}");
    set_scenario(&t, "/dev/zero");
    refused(&t, &[], "scenario");
    let text = refused(&t, &["--root", "/"], "scenario");
    assert!(text.contains("character device"), "{text}");
    // A FIFO in the set's folder: refused without waiting for a writer.
    let fifo = t.path().join("g/small/pipe.toml");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    set_scenario(&t, "pipe.toml");
    let start = Instant::now();
    let text = refused(&t, &[], "scenario");
    assert!(start.elapsed() < Duration::from_secs(20), "{text}");
    assert!(text.contains("FIFO"), "{text}");
    // A 2 MiB scenario file: over the bound, refused from its size.
    let big = "# padding padding padding padding padding padding padding\n".repeat(40_000);
    assert!(big.len() > 2 << 20);
    std::fs::write(t.path().join("big.toml"), big).unwrap();
    set_scenario(&t, "../../big.toml");
    let text = refused(&t, &[], "scenario");
    assert!(text.contains("over the limit"), "{text}");
}

#[test]
fn images_linked_out_of_the_set_are_refused() {
    let t = repo();
    let outside = tempfile::tempdir().unwrap();
    let frame = t.path().join("g/small/frames/frame_0000.png");
    // The same pixels outside: followed, it would pass.
    std::fs::copy(&frame, outside.path().join("f.png")).unwrap();
    std::fs::remove_file(&frame).unwrap();
    std::os::unix::fs::symlink(outside.path().join("f.png"), &frame).unwrap();
    let text = refused(&t, &[], "image[0].path");
    assert!(text.contains("outside the set's folder"), "{text}");
    // `wmr run --check` reads the same set the same way.
    let o = wmr(
        t.path(),
        &["run", "small.toml", "--out", "r", "--check", "g/small"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", all(&o));
    assert!(err(&o).contains("key `image[0].path`"), "{}", all(&o));
}

/// No line a CI runner reads (leading white space ignored) begins with `::`, and no escape
/// character reaches the terminal.
fn assert_no_injection(o: &Output) {
    let text = all(o);
    for line in text.lines() {
        assert!(!line.trim_start().starts_with("::"), "{line:?} in {text}");
    }
    assert!(!text.contains('\u{1b}'), "{text:?}");
}

#[test]
fn file_names_cannot_inject_workflow_commands_or_escapes() {
    let t = repo();
    let plots = t.path().join("g/small/plots");
    std::fs::copy(
        plots.join("path.png"),
        plots.join("x\n::error title=pwned::.png"),
    )
    .unwrap();
    let o = wmr(t.path(), &["check", "g"]);
    assert_eq!(o.status.code(), Some(1), "{}", all(&o));
    assert_no_injection(&o);
    assert!(
        all(&o).contains("plots/x\\n::error title=pwned::.png"),
        "{}",
        all(&o)
    );
    std::fs::remove_file(plots.join("x\n::error title=pwned::.png")).unwrap();
    // The same through an `[[image]] path` of the manifest.
    let text = std::fs::read_to_string(manifest(&t)).unwrap();
    let hash = "0".repeat(64);
    std::fs::write(
        manifest(&t),
        format!(
            "{text}\n[[image]]\npath = \"plots/x\\n::error title=pwned::injected.png\"\nsha256 = \"{hash}\"\n"
        ),
    )
    .unwrap();
    let o = wmr(t.path(), &["check", "g"]);
    assert_eq!(o.status.code(), Some(1), "{}", all(&o));
    assert_no_injection(&o);
    assert!(all(&o).contains("listed in the manifest but missing"));
    // And through the scenario key, with terminal escapes.
    std::fs::write(manifest(&t), &text).unwrap();
    set_scenario(&t, "\u{1b}]0;pwned\u{7}\u{1b}[2J\n::error title=pwned::");
    let o = wmr(t.path(), &["check", "g"]);
    assert_eq!(o.status.code(), Some(2), "{}", all(&o));
    assert_no_injection(&o);
    assert!(all(&o).contains("\\x1b]0;pwned"), "{}", all(&o));
}

#[test]
fn linked_sets_are_followed_inside_the_root_and_refused_outside() {
    let t = repo();
    // A second set elsewhere in the repository, linked into g: checked too.
    golden(t.path(), "elsewhere");
    std::os::unix::fs::symlink(t.path().join("elsewhere"), t.path().join("g/linked")).unwrap();
    let o = wmr(t.path(), &["check", "g"]);
    assert_eq!(o.status.code(), Some(0), "{}", all(&o));
    assert!(all(&o).contains("match in 2 sets"), "{}", all(&o));
    // Checked, not just counted: a changed image of the linked set fails.
    let p = t.path().join("elsewhere/small/frames/frame_0000.png");
    let mut img = image::open(&p).unwrap().to_rgba8();
    img.put_pixel(1, 1, image::Rgba([255, 0, 0, 255]));
    img.save(&p).unwrap();
    let o = wmr(t.path(), &["check", "g"]);
    assert_eq!(o.status.code(), Some(1), "{}", all(&o));
    assert!(all(&o).contains("linked/small/frames/frame_0000.png"));
    std::fs::remove_file(t.path().join("g/linked")).unwrap();
    // A set, or a manifest, linked from outside the repository: refused, not skipped.
    let outside = tempfile::tempdir().unwrap();
    std::fs::write(outside.path().join("small.toml"), SCENARIO).unwrap();
    golden(outside.path(), "g2");
    std::os::unix::fs::symlink(outside.path().join("g2"), t.path().join("g/out")).unwrap();
    let o = wmr(t.path(), &["check", "g"]);
    assert_eq!(o.status.code(), Some(2), "{}", all(&o));
    assert!(
        err(&o).contains("g/out: key `symbolic link`"),
        "{}",
        all(&o)
    );
    assert!(err(&o).contains("outside"), "{}", all(&o));
    std::fs::remove_file(t.path().join("g/out")).unwrap();
    let m = manifest(&t);
    std::fs::rename(&m, outside.path().join("golden.toml")).unwrap();
    std::os::unix::fs::symlink(outside.path().join("golden.toml"), &m).unwrap();
    let o = wmr(t.path(), &["check", "g"]);
    assert_eq!(o.status.code(), Some(2), "{}", all(&o));
    assert!(err(&o).contains("outside"), "{}", all(&o));
    // A link loop ends.
    std::fs::remove_file(&m).unwrap();
    std::fs::rename(outside.path().join("golden.toml"), &m).unwrap();
    std::os::unix::fs::symlink(t.path().join("g"), t.path().join("g/small/loop")).unwrap();
    let o = wmr(t.path(), &["check", "g"]);
    assert_eq!(o.status.code(), Some(0), "{}", all(&o));
}

#[test]
fn a_set_deeper_than_the_limit_is_an_error_not_a_skip() {
    let t = repo();
    let eleven = (1..=11)
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join("/");
    golden(t.path(), &format!("deep/{eleven}"));
    let o = wmr(t.path(), &["check", "deep"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "11 levels are searched: {}",
        all(&o)
    );
    let hundred = (1..=100)
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join("/");
    golden(t.path(), &format!("deeper/{hundred}"));
    let o = wmr(t.path(), &["check", "deeper"]);
    assert_eq!(o.status.code(), Some(2), "{}", all(&o));
    assert!(
        err(&o).contains("more than 16 folders below"),
        "{}",
        all(&o)
    );
}

#[test]
fn staging_and_scratch_folders_are_not_sets() {
    let t = repo();
    for name in [
        ".small.wmr-staging-999",
        ".small.wmr-old-999",
        ".small.wmr-staging-5-abandoned",
        "wmr-scratch-7-0",
    ] {
        let copy = t.path().join("g").join(name);
        std::fs::create_dir_all(copy.join("frames")).unwrap();
        // Half-written: a manifest without its images.
        std::fs::copy(manifest(&t), copy.join("golden.toml")).unwrap();
    }
    let o = wmr(t.path(), &["check", "g"]);
    assert_eq!(o.status.code(), Some(0), "{}", all(&o));
    assert!(all(&o).contains("match in 1 set"), "{}", all(&o));
    assert!(!all(&o).contains("wmr-"), "{}", all(&o));
}

#[test]
fn impossible_manifest_values_are_located_bad_input() {
    let t = repo();
    let good = std::fs::read_to_string(manifest(&t)).unwrap();
    let sha = good
        .lines()
        .find_map(|l| l.strip_prefix("sha256 = \""))
        .unwrap()
        .trim_end_matches('"')
        .to_string();
    let frames = good.lines().find(|l| l.starts_with("frames =")).unwrap();
    let cases = [
        (
            "size = [64, 64]",
            "size = [0, 0]".to_string(),
            "render.size",
        ),
        (
            "size = [64, 64]",
            "size = [64, 64, 64]".into(),
            "render.size",
        ),
        (sha.as_str(), sha.to_uppercase(), "image[0].sha256"),
        (frames, "frames = [0, 1000]".into(), "render.frames"),
        (frames, "frames = [4, 0]".into(), "render.frames"),
        ("stride = 5", "stride = 0".into(), "render.stride"),
    ];
    for (from, to, key) in cases {
        std::fs::write(manifest(&t), good.replacen(from, &to, 1)).unwrap();
        let o = wmr(t.path(), &["check", "g"]);
        let e = all(&o);
        assert_eq!(o.status.code(), Some(2), "{to}: {}", all(&o));
        let at = e.find("small/golden.toml:").expect("names the manifest");
        let place = &e[at + "small/golden.toml:".len()..];
        let (line, rest) = place.split_once(':').unwrap();
        let (column, rest) = rest.split_once(':').unwrap();
        assert!(
            line.parse::<u32>().is_ok() && column.parse::<u32>().is_ok(),
            "{to}: line:column in {e}"
        );
        assert!(rest.starts_with(&format!(" key `{key}`")), "{to}: {e}");
        if to.contains("ABC") || to.chars().any(|c| c.is_ascii_uppercase()) {
            assert!(e.contains("upper-case"), "{e}");
        }
    }
}

/// A set of 61 frames and the plots: rewriting it keeps its staging folder long enough for a
/// check to meet it (before staging folders were skipped, about a third of the checks failed on
/// `.small.wmr-staging-PID/frames/...: listed in the manifest but missing`).
#[test]
fn a_check_during_a_rewrite_sees_the_old_or_the_new_set() {
    let t = tempfile::tempdir().unwrap();
    std::fs::create_dir(t.path().join(".git")).unwrap();
    let many = SCENARIO
        .replace("duration = 2.0", "duration = 6.0")
        .replace("stride = 5", "stride = 1");
    std::fs::write(t.path().join("many.toml"), many).unwrap();
    golden_of(t.path(), "many.toml", "g", "all");
    let dir = t.path().to_path_buf();
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let writer = {
        let (dir, stop) = (dir.clone(), stop.clone());
        std::thread::spawn(move || {
            let mut rewrites = 0;
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                golden_of(&dir, "many.toml", "g", "all");
                rewrites += 1;
            }
            rewrites
        })
    };
    for check in 0..15 {
        let o = wmr(&dir, &["check", "g"]);
        assert_eq!(o.status.code(), Some(0), "check {check}: {}", all(&o));
        assert!(
            all(&o).contains("all 65 images match in 1 set"),
            "{}",
            all(&o)
        );
    }
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let rewrites = writer.join().unwrap();
    assert!(
        rewrites >= 5,
        "the set was rewritten during the checks ({rewrites})"
    );
}
