//! Every command a transaction, against hostile output folders (the real binary, in temporary
//! folders, each with a temporary folder of its own as TMPDIR): a planted lock link or hard
//! link, markers that are FIFOs, links to /dev/zero or 3 GB files, `wmr golden` refused before
//! it writes anything, a failed write, SIGKILL during `wmr golden` and `wmr check --diff-dir`
//! followed by a complete rerun that leaves nothing behind, `--diff-dir` confined to the folder
//! it names, and `--json` keeping stdout pure JSON.

use crate::common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const LIMIT: Duration = Duration::from_secs(180);

/// A small scenario: 201 steps, 21 frames of 64 x 64, plots of 64 x 64.
const SMALL: &str = r#"
name = "small"
[robot]
kind = "differential"
wheel_radius = 0.05
half_track = 0.1
[sim]
dt = 0.1
integrator = "euler"
initial_pose = { x = 0.5, y = 0.5, psi_deg = 45.0 }
[[segment]]
duration = 20.0
wheel_speeds = [0.1, 0.2]
[render]
size = [64, 64]
plot_size = [64, 64]
axis = [-1.0, 3.0, -1.0, 3.0]
stride = 10
body = { length = 0.4, width = 0.2 }
"#;

/// A test's folders: `root` to work in, `tmp` as the processes' TMPDIR.
struct Place {
    _dir: tempfile::TempDir,
    root: PathBuf,
    tmp: PathBuf,
}

impl Place {
    fn new() -> Self {
        let dir = tempfile::tempdir().unwrap();
        let (root, tmp) = (dir.path().join("root"), dir.path().join("tmp"));
        std::fs::create_dir_all(&root).unwrap();
        std::fs::create_dir_all(&tmp).unwrap();
        // A repository: the root `wmr check` confines the manifests' paths to.
        std::fs::create_dir(root.join(".git")).unwrap();
        std::fs::write(root.join("small.toml"), SMALL).unwrap();
        Self {
            _dir: dir,
            root,
            tmp,
        }
    }

    fn command(&self, cwd: &Path, args: &[&str]) -> Command {
        let mut c = Command::new(env!("CARGO_BIN_EXE_wmr"));
        c.args(args)
            .current_dir(cwd)
            .env("TMPDIR", &self.tmp)
            .env("XDG_RUNTIME_DIR", &self.tmp)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        c
    }

    fn spawn(&self, args: &[&str]) -> Child {
        self.command(&self.root, args).spawn().unwrap()
    }

    /// Runs wmr in `cwd`, failing the test if it takes over [`LIMIT`].
    fn run_in(&self, cwd: &Path, args: &[&str]) -> Output {
        let child = self.command(cwd, args).spawn().unwrap();
        common::wait_within(child, LIMIT, &args)
    }

    fn run(&self, args: &[&str]) -> Output {
        self.run_in(&self.root, args)
    }
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{:?}: {}", o.status, err(o));
}

/// Names in `dir` that wmr's leftovers would have: hidden staging, old, lock and temporary
/// names, and scratch folders.
fn leftovers(dir: &Path) -> Vec<String> {
    common::tree(dir)
        .into_iter()
        .filter(|p| {
            let n = p.rsplit('/').next().unwrap();
            n.contains(".wmr-staging-")
                || n.contains(".wmr-old-")
                || n.ends_with(".wmr-lock")
                || n.contains(".tmp-")
                || n.contains("wmr-scratch-")
        })
        .collect()
}

fn assert_clean(p: &Place) {
    assert_eq!(
        leftovers(&p.root),
        Vec::<String>::new(),
        "beside the outputs"
    );
    assert_eq!(
        common::tree(&p.tmp),
        BTreeSet::new(),
        "in the temporary folder"
    );
}

#[cfg(unix)]
#[test]
fn a_planted_lock_link_is_never_written_through() {
    let p = Place::new();
    let victim = p.root.join("thesis.tex");
    std::fs::write(&victim, "precious").unwrap();
    std::os::unix::fs::symlink(&victim, p.root.join(".o.wmr-lock")).unwrap();
    let o = p.run(&["run", "small.toml", "--out", "o", "--no-render", "-q"]);
    ok(&o);
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    common::whole(&p.root.join("o"));
    // A hard link to the user's file: its name is dropped, the file is untouched.
    std::fs::hard_link(&victim, p.root.join(".o.wmr-lock")).unwrap();
    ok(&p.run(&["run", "small.toml", "--out", "o", "--no-render", "-q"]));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    // The same for a file transaction (`identify --synthesize`) and a golden set.
    std::os::unix::fs::symlink(&victim, p.root.join(".s.csv.wmr-lock")).unwrap();
    let synth = ["identify", "--synthesize", "0.01,-3.0,0.004,-0.5,-4.0,0.06"];
    ok(&p.run(&[&synth[..], &["--out", "s.csv", "--samples", "120"]].concat()));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    std::fs::create_dir(p.root.join("G")).unwrap();
    std::os::unix::fs::symlink(&victim, p.root.join("G/.small.wmr-lock")).unwrap();
    ok(&p.run(&["golden", "small.toml", "--out", "G", "-q"]));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    // A folder in the lock's place is refused, naming it, and nothing is written.
    std::fs::create_dir(p.root.join(".n.wmr-lock")).unwrap();
    let o = p.run(&["run", "small.toml", "--out", "n", "--no-render"]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(
        err(&o).contains(".n.wmr-lock") && err(&o).contains("is a folder"),
        "{}",
        err(&o)
    );
    assert!(!p.root.join("n").exists());
    std::fs::remove_dir(p.root.join(".n.wmr-lock")).unwrap();
    assert_clean(&p);
}

/// Puts a hostile `.wmr-run` at the path it is given.
type Plant = dyn Fn(&Path);

#[cfg(unix)]
#[test]
fn markers_are_read_within_bounds() {
    let p = Place::new();
    let cases: [(&str, &Plant, &str); 3] = [
        (
            "fifo",
            &|m| {
                let made = Command::new("mkfifo").arg(m).status().unwrap();
                assert!(made.success());
            },
            "FIFO",
        ),
        (
            "zero",
            &|m| std::os::unix::fs::symlink("/dev/zero", m).unwrap(),
            "symbolic link",
        ),
        (
            "huge",
            // 3 GB, sparse: nothing of it is read.
            &|m| std::fs::File::create(m).unwrap().set_len(3 << 30).unwrap(),
            "over the limit",
        ),
    ];
    for (name, plant, why) in cases {
        let out = p.root.join(name);
        std::fs::create_dir(&out).unwrap();
        plant(&out.join(".wmr-run"));
        let before = common::tree(&out);
        let start = Instant::now();
        let o = p.run(&["run", "small.toml", "--out", name, "--no-render"]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", err(&o));
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "{name} did not hang"
        );
        let e = err(&o);
        assert!(e.contains(".wmr-run") && e.contains(why), "{name}: {e}");
        assert_eq!(common::tree(&out), before, "{name}: left as it was");
    }
    assert_clean(&p);
}

#[test]
fn golden_checks_every_scenario_before_writing_anything() {
    let p = Place::new();
    std::fs::write(
        p.root.join("bad.toml"),
        "name = \"bad\"\n[robot]\nkind = 3\n",
    )
    .unwrap();
    std::fs::write(p.root.join("twin.toml"), SMALL).unwrap();
    let refusals: [(&[&str], &str); 4] = [
        (&["small.toml", "bad.toml"], "bad.toml"),
        (
            &["small.toml", "--frames", "1000000000"],
            "frame 1000000000",
        ),
        (&["small.toml", "--frames", "first,nope"], "nope"),
        (&["small.toml", "twin.toml"], "named `small`"),
    ];
    for (extra, says) in refusals {
        let o = p.run(&[&["golden", "--out", "G"][..], extra].concat());
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", err(&o));
        assert!(err(&o).contains(says), "{extra:?}: {}", err(&o));
        assert!(!p.root.join("G").exists(), "{extra:?}: nothing written");
    }
    // A second set whose folder is not wmr's: refused before the first is written.
    std::fs::create_dir_all(p.root.join("G/lecture10-straight")).unwrap();
    std::fs::write(p.root.join("G/lecture10-straight/notes.txt"), "mine").unwrap();
    let o = p.run(&["golden", "small.toml", "lecture10-straight", "--out", "G"]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(err(&o).contains("notes.txt"), "{}", err(&o));
    assert_eq!(
        common::tree(&p.root.join("G")),
        ["lecture10-straight", "lecture10-straight/notes.txt"]
            .map(String::from)
            .into()
    );
    assert_clean(&p);
}

#[cfg(unix)]
#[test]
fn a_failed_write_leaves_no_temporary_files() {
    let p = Place::new();
    // Files over 2 KiB cannot be written (the shell ignores SIGXFSZ for wmr, so it sees
    // EFBIG): the small files (locks, markers) are written, the trajectory and plots are not.
    let script = format!(
        "trap '' XFSZ; ulimit -f 4; exec {} golden small.toml --out G",
        env!("CARGO_BIN_EXE_wmr")
    );
    let child = Command::new("sh")
        .args(["-c", &script])
        .current_dir(&p.root)
        .env("TMPDIR", &p.tmp)
        .env("XDG_RUNTIME_DIR", &p.tmp)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let o = common::wait_within(child, LIMIT, &["golden (file size limit)"]);
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    assert!(err(&o).contains("cannot write"), "{}", err(&o));
    assert!(!p.root.join("G/small").exists(), "no set");
    assert_clean(&p);
}

/// Sends SIGKILL to `child` after `ms` milliseconds and reaps it.
fn kill_after(child: Child, ms: u64) {
    std::thread::sleep(Duration::from_millis(ms));
    let mut child = child;
    let _ = child.kill();
    let _ = child.wait();
}

#[test]
fn a_rerun_after_sigkill_leaves_nothing_behind() {
    let p = Place::new();
    let golden = [
        "golden",
        "small.toml",
        "lecture10-straight",
        "--out",
        "G",
        "--size",
        "64x64",
    ];
    let golden = [&golden[..], &["--plot-size", "64x64", "-q"]].concat();
    let start = Instant::now();
    ok(&p.run(&golden));
    let span = start.elapsed().as_millis() as u64;
    for k in 1..=4 {
        kill_after(p.spawn(&golden), span * k / 5);
        ok(&p.run(&golden));
        for set in ["small", "lecture10-straight"] {
            common::whole(&p.root.join("G").join(set));
        }
        assert_clean(&p);
    }
    // A check that finds differences, killed while it draws, compares and writes.
    let changed = SMALL.replace("width = 0.2", "width = 0.3");
    std::fs::write(p.root.join("small.toml"), changed).unwrap();
    let check = [
        "check",
        "G",
        "--diff-dir",
        "d",
        "--report",
        "r.md",
        "--html",
        "r.html",
    ];
    let start = Instant::now();
    let o = p.run(&check);
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    let span = start.elapsed().as_millis() as u64;
    for k in 1..=4 {
        kill_after(p.spawn(&check), span * k / 5);
        assert_eq!(p.run(&check).status.code(), Some(1));
        common::whole(&p.root.join("d"));
        assert_clean(&p);
    }
}

#[test]
fn diff_images_stay_inside_the_folder_named() {
    let p = Place::new();
    // A golden set that is the folder itself, checked from a sibling folder through `..`.
    let golden = [
        "golden",
        "small.toml",
        "--out",
        ".",
        "--frames",
        "all",
        "-q",
    ];
    ok(&p.run(&golden));
    std::fs::write(
        p.root.join("small.toml"),
        SMALL.replace("width = 0.2", "width = 0.3"),
    )
    .unwrap();
    let sub = p.root.join("sub");
    std::fs::create_dir(&sub).unwrap();
    let before = common::tree(&p.root);
    let o = p.run_in(&sub, &["check", "../small", "--diff-dir", "d", "-q"]);
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    let added: Vec<String> = common::tree(&p.root).difference(&before).cloned().collect();
    assert!(!added.is_empty());
    for a in &added {
        assert!(a.starts_with("sub/d"), "{a} written outside sub/d");
    }
    let diffs: Vec<&String> = added.iter().filter(|a| a.ends_with(".diff.png")).collect();
    assert!(!diffs.is_empty(), "{added:?}");
    common::whole(&sub.join("d"));
    // The folder holds exactly this check's images: a passing check empties it.
    std::fs::write(p.root.join("small.toml"), SMALL).unwrap();
    ok(&p.run_in(&sub, &["check", "../small", "--diff-dir", "d", "-q"]));
    assert_eq!(
        common::tree(&sub.join("d")),
        [".wmr-run".to_string()].into()
    );
    // A folder that is not wmr's is refused before the check.
    std::fs::write(sub.join("d/mine.txt"), "mine").unwrap();
    let o = p.run_in(&sub, &["check", "../small", "--diff-dir", "d"]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(err(&o).contains("mine.txt"), "{}", err(&o));
    assert_clean(&p);
}

#[test]
fn json_keeps_stdout_pure_whatever_else_is_asked() {
    let p = Place::new();
    ok(&p.run(&["golden", "small.toml", "--out", "G", "-q"]));
    std::fs::write(
        p.root.join("small.toml"),
        SMALL.replace("width = 0.2", "width = 0.3"),
    )
    .unwrap();
    let o = p.run(&[
        "check",
        "G",
        "--json",
        "--html",
        "r.html",
        "--report",
        "r.md",
        "--diff-dir",
        "d",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "stdout is not JSON ({e}): {}",
            String::from_utf8_lossy(&o.stdout)
        )
    });
    assert_eq!(doc["report"]["passed"], false);
    let e = err(&o);
    assert!(
        e.contains("page: r.html") && e.contains("report: r.md"),
        "{e}"
    );
    assert!(e.contains("difference images: d"), "{e}");
    assert!(
        std::fs::read_to_string(p.root.join("r.md"))
            .unwrap()
            .contains("FAIL")
    );
    assert_clean(&p);
}

/// `wmr compare --diff-dir` and `wmr run --check G --diff-dir` write their difference images
/// as `wmr check` does: a folder transaction holding exactly this comparison's images, a folder
/// that is not wmr's refused untouched, and the report a file transaction beside it.
#[test]
fn compare_and_run_check_diff_folders_are_transactions() {
    let p = Place::new();
    ok(&p.run(&["run", "small.toml", "--out", "a", "-q", "--renderer", "cpu"]));
    std::fs::write(
        p.root.join("small.toml"),
        SMALL.replace("[0.1, 0.2]", "[3.0, 1.0]"),
    )
    .unwrap();
    ok(&p.run(&["run", "small.toml", "--out", "b", "-q", "--renderer", "cpu"]));
    let compare = ["compare", "a/frames", "b/frames", "--diff-dir", "d", "-q"];
    let compare = [&compare[..], &["--report", "r.md"]].concat();
    let o = p.run(&compare);
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    common::whole(&p.root.join("d"));
    let diffs = common::tree(&p.root.join("d"));
    assert!(diffs.iter().any(|f| f.ends_with(".diff.png")), "{diffs:?}");
    assert!(
        std::fs::read_to_string(p.root.join("r.md"))
            .unwrap()
            .contains("FAIL")
    );
    // A passing comparison leaves the folder holding only its list: no stale images.
    ok(&p.run(&["compare", "a/frames", "a/frames", "--diff-dir", "d", "-q"]));
    assert_eq!(
        common::tree(&p.root.join("d")),
        [".wmr-run".to_string()].into()
    );
    // Not wmr's: refused before comparing, left as it was.
    std::fs::write(p.root.join("d/mine.txt"), "mine").unwrap();
    let o = p.run(&compare);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(err(&o).contains("mine.txt"), "{}", err(&o));
    assert_eq!(
        std::fs::read_to_string(p.root.join("d/mine.txt")).unwrap(),
        "mine"
    );
    // `run --check` against a golden set's manifest: the same folder rules.
    std::fs::write(p.root.join("small.toml"), SMALL).unwrap();
    ok(&p.run(&["golden", "small.toml", "--out", "G", "-q"]));
    std::fs::write(
        p.root.join("small.toml"),
        SMALL.replace("[0.1, 0.2]", "[3.0, 1.0]"),
    )
    .unwrap();
    let check = [
        "run",
        "small.toml",
        "--out",
        "c",
        "-q",
        "--check",
        "G/small",
        "--diff-dir",
        "cd",
    ];
    let o = p.run(&check);
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    common::whole(&p.root.join("cd"));
    assert!(
        common::tree(&p.root.join("cd"))
            .iter()
            .any(|f| f.ends_with(".diff.png"))
    );
    assert_clean(&p);
}
