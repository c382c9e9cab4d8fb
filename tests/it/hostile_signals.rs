//! SIGINT and SIGTERM at several moments of every command that writes (`run`, `golden`,
//! `check --diff-dir --report --html`, `sweep`, `identify --synthesize`), the real binary in
//! temporary folders with a temporary folder of its own as TMPDIR: the exit code is 130 or 143
//! (or the command's own when it had finished first), the output is the previous complete one
//! or the new complete one, and nothing is left beside it or in the temporary folder.

use crate::common;

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Longest a signalled command may take to stop (its handler gives up after 10 s).
const STOP_LIMIT: Duration = Duration::from_secs(30);

/// The lecture's spiral, smaller: 501 frames of 96 x 96.
fn spiral() -> String {
    include_str!("../../scenarios/lecture10-spiral.toml")
        .replace(
            "size = [800, 800]",
            "size = [96, 96]\nplot_size = [160, 120]",
        )
        .replace("stride = 5", "stride = 2")
}

const SWEEP: &str = r#"
scenario = "spiral.toml"
[[vary]]
key = "sim.integrator"
values = ["euler", "rk4", "exact"]
[[vary]]
key = "segment[0].wheel_speeds[0]"
values = [0.1, 0.2]
[output]
render = "plots"
"#;

const SYNTH: &str = "0.01,-3.0,0.004,-0.5,-4.0,0.06";
const SAMPLES: usize = 1_000_000;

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
        std::fs::write(root.join("spiral.toml"), spiral()).unwrap();
        std::fs::write(root.join("s.toml"), SWEEP).unwrap();
        Self {
            _dir: dir,
            root,
            tmp,
        }
    }

    fn spawn(&self, args: &[&str]) -> Child {
        Command::new(env!("CARGO_BIN_EXE_wmr"))
            .args(args)
            .current_dir(&self.root)
            .env("TMPDIR", &self.tmp)
            .env("XDG_RUNTIME_DIR", &self.tmp)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    }

    /// Runs to the end; returns the output and how long it took.
    fn run(&self, args: &[&str]) -> (Output, Duration) {
        let start = Instant::now();
        let o = common::wait_within(self.spawn(args), Duration::from_secs(300), &args);
        (o, start.elapsed())
    }
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn assert_clean(p: &Place, what: &str) {
    let left: Vec<String> = common::tree(&p.root)
        .into_iter()
        .filter(|n| {
            let n = n.rsplit('/').next().unwrap();
            n.contains(".wmr-") && n != ".wmr-run" || n.contains(".tmp-")
        })
        .collect();
    assert_eq!(left, Vec::<String>::new(), "{what}: beside the outputs");
    assert_eq!(
        common::tree(&p.tmp),
        BTreeSet::new(),
        "{what}: in the temporary folder"
    );
}

fn signal(child: &Child, name: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .is_ok_and(|s| s.success());
    assert!(ok, "kill -{name}");
}

/// Runs `args` to the end once (its complete output is then the previous one), then signals
/// it with SIGINT and SIGTERM at 15 %, 50 % and 85 % of that run's time; `done` are the exit
/// codes of a command that finished first, `complete` checks the output after each trial.
/// Returns how many trials the signal stopped.
fn trials(p: &Place, args: &[&str], done: &[i32], complete: &dyn Fn(&Place)) -> usize {
    let (o, span) = p.run(args);
    assert!(
        done.contains(&o.status.code().unwrap_or(-1)),
        "{args:?}: {}",
        err(&o)
    );
    complete(p);
    let mut stopped = 0;
    for (sig, code) in [("INT", 130), ("TERM", 143)] {
        for pct in [15, 50, 85] {
            let child = p.spawn(args);
            std::thread::sleep(span * pct / 100);
            signal(&child, sig);
            let start = Instant::now();
            let o = common::wait_within(child, STOP_LIMIT, &args);
            let got = o.status.code().unwrap_or(-1);
            let what = format!("{args:?} SIG{sig} at {pct} %");
            if got == code {
                stopped += 1;
                assert!(
                    err(&o).contains(&format!("interrupted by SIG{sig}")),
                    "{what}: {}",
                    err(&o)
                );
                assert!(
                    start.elapsed() < Duration::from_secs(12),
                    "{what}: stopped late"
                );
            } else {
                assert!(done.contains(&got), "{what}: exit {got}: {}", err(&o));
            }
            complete(p);
            assert_clean(p, &what);
        }
    }
    stopped
}

#[test]
fn run_and_sweep_stop_on_signals_and_keep_a_whole_output() {
    let p = Place::new();
    let run = [
        "run",
        "spiral.toml",
        "--out",
        "o",
        "--renderer",
        "cpu",
        "-q",
    ];
    let n = trials(&p, &run, &[0], &|p| common::whole(&p.root.join("o")));
    assert!(n > 0, "some signal landed while `run` was going");
    let sweep = ["sweep", "s.toml", "--out", "sw", "--renderer", "cpu", "-q"];
    let n = trials(&p, &sweep, &[0], &|p| common::whole(&p.root.join("sw")));
    assert!(n > 0, "some signal landed while `sweep` was going");
}

#[test]
fn golden_and_check_stop_on_signals_and_keep_a_whole_output() {
    let p = Place::new();
    let golden = [
        "golden",
        "spiral.toml",
        "lecture10-straight",
        "--out",
        "G",
        "-q",
    ];
    let golden = [
        &golden[..],
        &[
            "--frames",
            "0,20,40,60,80,100,120,140,160,180,200",
            "--size",
            "96x96",
            "--plot-size",
            "160x120",
        ],
    ]
    .concat();
    let sets = |p: &Place| {
        for set in ["lecture10-spiral", "lecture10-straight"] {
            common::whole(&p.root.join("G").join(set));
        }
    };
    let n = trials(&p, &golden, &[0], &sets);
    assert!(n > 0, "some signal landed while `golden` was going");
    // Now a check that finds differences in every frame of the spiral.
    let changed = spiral().replace("length = 0.4", "length = 0.5");
    assert_ne!(changed, spiral());
    std::fs::write(p.root.join("spiral.toml"), changed).unwrap();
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
    let outputs = |p: &Place| {
        sets(p);
        common::whole(&p.root.join("d"));
        let md = std::fs::read_to_string(p.root.join("r.md")).unwrap();
        assert!(md.starts_with("## Image comparison: FAIL"), "{md}");
        let page = std::fs::read_to_string(p.root.join("r.html")).unwrap();
        assert!(page.trim_end().ends_with("</html>"), "a whole page");
    };
    let n = trials(&p, &check, &[1], &outputs);
    assert!(n > 0, "some signal landed while `check` was going");
}

#[test]
fn identify_synthesize_stops_on_signals_and_writes_nothing_half() {
    let p = Place::new();
    let samples = SAMPLES.to_string();
    let synth = [
        "identify",
        "--synthesize",
        SYNTH,
        "--out",
        "s.csv",
        "--samples",
        &samples,
    ];
    let whole_record = |p: &Place| {
        let text = std::fs::read_to_string(p.root.join("s.csv")).unwrap();
        assert_eq!(text.lines().count(), SAMPLES + 1, "header and every sample");
    };
    let n = trials(&p, &synth, &[0], &whole_record);
    assert!(
        n > 0,
        "some signal landed while `identify --synthesize` was going"
    );
}
