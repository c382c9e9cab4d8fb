//! The GitHub Action (`action.yml`) through its shell steps, `action/{plan,install,check}.sh`,
//! run with bash in a temporary repository and the variables a runner sets (GITHUB_OUTPUT,
//! GITHUB_STEP_SUMMARY, RUNNER_TEMP, ...), nothing inherited: the renderer found from the
//! manifests (cpu or gpu) and what that installs (the lean build and no Vulkan driver for CPU
//! sets), the cache key, the flags and exit code of `wmr check`, the outputs file, and an end to
//! end check of a real golden set with the `wmr` cargo built. `cargo` and `sudo` are fakes
//! that log their arguments: nothing is installed. The YAML itself is validated against
//! GitHub's schemas by `.ci/validate-actions`, not here.

use crate::common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

fn repo_root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A temporary workspace: `repo/` (a repository: the root of its checks), `bin/` (first on
/// PATH: the fakes), `temp/` (RUNNER_TEMP) and the runner's command files.
struct Runner {
    t: tempfile::TempDir,
}

impl Runner {
    fn new() -> Runner {
        let t = tempfile::tempdir().unwrap();
        for d in ["repo/.git", "bin", "temp"] {
            std::fs::create_dir_all(t.path().join(d)).unwrap();
        }
        Runner { t }
    }

    fn path(&self, rel: &str) -> PathBuf {
        self.t.path().join(rel)
    }

    fn repo(&self) -> PathBuf {
        self.path("repo")
    }

    fn write(&self, rel: &str, text: &str) {
        let p = self.path(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }

    /// A fake command in `bin/` that logs `NAME ARGS...` to `calls.log` and runs `body`.
    fn fake(&self, name: &str, body: &str) {
        let log = self.path("calls.log");
        let script = format!(
            "#!/bin/bash\nprintf '%s' {name} >>'{}'; printf ' %s' \"$@\" >>'{}'; echo >>'{}'\n{body}\n",
            log.display(),
            log.display(),
            log.display()
        );
        let p = self.path(&format!("bin/{name}"));
        std::fs::write(&p, script).unwrap();
        let mut perm = std::fs::metadata(&p).unwrap().permissions();
        std::os::unix::fs::PermissionsExt::set_mode(&mut perm, 0o755);
        std::fs::set_permissions(&p, perm).unwrap();
    }

    fn calls(&self) -> String {
        std::fs::read_to_string(self.path("calls.log")).unwrap_or_default()
    }

    /// Runs `action/SCRIPT` with bash in `repo/`, with only the runner's variables, `env` and
    /// a PATH of `bin/`, `extra_path` and the system's.
    fn run(&self, script: &str, env: &[(&str, &str)], extra_path: Option<&Path>) -> Output {
        let _ = std::fs::remove_file(self.path("output"));
        let mut path = self.path("bin").display().to_string();
        if let Some(p) = extra_path {
            path = format!("{path}:{}", p.display());
        }
        let mut c = Command::new("bash");
        c.arg(repo_root().join("action").join(script))
            .current_dir(self.repo())
            .env_clear()
            .env("PATH", format!("{path}:/usr/local/bin:/usr/bin:/bin"))
            .env("HOME", self.t.path())
            .env("GITHUB_OUTPUT", self.path("output"))
            .env("GITHUB_STEP_SUMMARY", self.path("summary.md"))
            .env("GITHUB_SERVER_URL", "https://github.example")
            .env("GITHUB_REPOSITORY", "course/robots")
            .env("GITHUB_RUN_ID", "4242")
            .env("RUNNER_TEMP", self.path("temp"))
            .env("RUNNER_OS", "Linux")
            .env("GITHUB_ACTION_PATH", repo_root())
            .envs(env.iter().copied())
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        let child = c.spawn().expect("bash runs");
        common::wait_within(child, Duration::from_secs(180), &script)
    }

    /// The `key=value` lines the last step wrote to GITHUB_OUTPUT.
    fn outputs(&self) -> BTreeMap<String, String> {
        let text = std::fs::read_to_string(self.path("output")).unwrap_or_default();
        text.lines()
            .filter_map(|l| l.split_once('='))
            .map(|(k, v)| (k.to_owned(), v.to_owned()))
            .collect()
    }
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

const CPU_MANIFEST: &str =
    "wmr_version = \"0.1.0\"\nscenario = \"x\"\n[render]\nrenderer = \"cpu\"\n";
const GPU_MANIFEST: &str =
    "wmr_version = \"0.1.0\"\nscenario = \"x\"\n[render]\n  renderer   =   \"gpu\"  # lavapipe\n";

#[test]
fn plan_finds_the_renderer_from_the_manifests() {
    let r = Runner::new();
    r.write("repo/goldens/a/golden.toml", CPU_MANIFEST);
    // "gpu" elsewhere than the renderer key is no GPU set.
    r.write(
        "repo/goldens/b/golden.toml",
        &format!("{CPU_MANIFEST}adapter = \"renderer = \\\"gpu\\\"\"\n# renderer = \"gpu\"\n"),
    );
    let o = r.run("plan.sh", &[], None);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let out = r.outputs();
    assert_eq!(out["renderer"], "cpu");
    assert_eq!(out["features"], "lean");
    assert_eq!(out["source"], "path");

    // One GPU set, two folders down, makes it a GPU check: the default features.
    r.write("repo/goldens/c/deeper/golden.toml", GPU_MANIFEST);
    let o = r.run("plan.sh", &[], None);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let out = r.outputs();
    assert_eq!(out["renderer"], "gpu");
    assert_eq!(out["features"], "default");
    assert!(out["cache-key"].ends_with("-default"), "{out:?}");

    // Only what `path` names is read; the input overrides auto.
    let o = r.run("plan.sh", &[("WMR_PATH", "goldens/a")], None);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(r.outputs()["renderer"], "cpu");
    let o = r.run("plan.sh", &[("WMR_RENDERER", "cpu")], None);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(r.outputs()["features"], "lean");

    for (env, needle) in [
        (
            ("WMR_RENDERER", "vulkan"),
            "input renderer: `vulkan` is not one of auto, cpu, gpu",
        ),
        (
            ("WMR_PATH", "nowhere"),
            "input path: nowhere is not a folder",
        ),
    ] {
        let o = r.run("plan.sh", &[env], None);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        assert!(text(&o).contains(needle), "{}", text(&o));
        assert!(r.outputs().is_empty(), "no outputs after bad input");
    }
}

#[test]
fn the_cache_key_follows_the_source_the_action_builds() {
    let r = Runner::new();
    r.write("repo/goldens/a/golden.toml", CPU_MANIFEST);
    r.write("action/Cargo.toml", "[package]\n");
    r.write("action/Cargo.lock", "");
    r.write("action/src/main.rs", "fn main() {}\n");
    r.write("action/README.md", "not built from\n");
    let action = r.path("action");
    let action = action.to_str().unwrap();
    let key = |r: &Runner| {
        let o = r.run("plan.sh", &[("GITHUB_ACTION_PATH", action)], None);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        r.outputs()["cache-key"].clone()
    };
    let first = key(&r);
    assert!(first.starts_with("wmr-Linux-src-"), "{first}");
    assert!(first.ends_with("-lean"), "{first}");
    assert_eq!(key(&r), first, "the same source, the same key");
    r.write("action/README.md", "edited\n");
    assert_eq!(key(&r), first, "files that are not built from leave it");
    r.write("action/src/main.rs", "fn main() { }\n");
    assert_ne!(key(&r), first, "a changed source file changes it");
}

fn git(dir: &Path, args: &[&str]) -> String {
    let o = Command::new("git")
        .args(args)
        .current_dir(dir)
        .env("GIT_AUTHOR_NAME", "t")
        .env("GIT_AUTHOR_EMAIL", "t@example.com")
        .env("GIT_COMMITTER_NAME", "t")
        .env("GIT_COMMITTER_EMAIL", "t@example.com")
        .env("GIT_CONFIG_GLOBAL", "/dev/null")
        .output()
        .expect("git runs");
    assert!(o.status.success(), "git {args:?}: {}", text(&o));
    String::from_utf8_lossy(&o.stdout).trim().to_owned()
}

#[test]
fn a_version_input_pins_the_commit_it_names() {
    let r = Runner::new();
    r.write("repo/goldens/a/golden.toml", CPU_MANIFEST);
    // A wmr repository with an annotated release tag.
    let wmr = r.path("wmr-src");
    std::fs::create_dir_all(&wmr).unwrap();
    git(&wmr, &["init", "-q"]);
    git(&wmr, &["commit", "-q", "--allow-empty", "-m", "one"]);
    let commit = git(&wmr, &["rev-parse", "HEAD"]);
    git(&wmr, &["tag", "-a", "v0.1.0", "-m", "release"]);
    git(&wmr, &["commit", "-q", "--allow-empty", "-m", "two"]);
    let url = wmr.to_str().unwrap();

    let o = r.run(
        "plan.sh",
        &[("WMR_VERSION", "v0.1.0"), ("WMR_REPOSITORY", url)],
        None,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let out = r.outputs();
    assert_eq!(out["source"], "git");
    assert_eq!(
        out["revision"], commit,
        "the tag's commit, not the tag object"
    );
    assert_eq!(out["repository"], url);
    assert_eq!(out["cache-key"], format!("wmr-Linux-{commit}-lean"));

    // A full hash is taken as it is; the repository defaults to the action's own.
    let hash = "0123456789abcdef0123456789abcdef01234567";
    let o = r.run(
        "plan.sh",
        &[
            ("WMR_VERSION", hash),
            ("WMR_ACTION_REPOSITORY", "owner/wmr"),
        ],
        None,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(r.outputs()["revision"], hash);
    assert_eq!(
        r.outputs()["repository"],
        "https://github.example/owner/wmr"
    );

    let o = r.run(
        "plan.sh",
        &[("WMR_VERSION", "v9.9.9"), ("WMR_REPOSITORY", url)],
        None,
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("no tag or branch `v9.9.9`"),
        "{}",
        text(&o)
    );
}

#[test]
fn install_builds_the_lean_wmr_for_cpu_sets_and_vulkan_only_for_gpu_sets() {
    let r = Runner::new();
    r.fake("cargo", "");
    r.fake("sudo", "");
    r.fake("dpkg", "exit 1"); // mesa-vulkan-drivers is not installed
    let action = repo_root().to_str().unwrap();
    let plan = |renderer, features, source| {
        vec![
            ("WMR_RENDERER", renderer),
            ("WMR_FEATURES", features),
            ("WMR_SOURCE", source),
            ("WMR_REVISION", "abc123"),
            ("WMR_GIT_URL", "https://git.example/wmr.git"),
            ("WMR_CACHE_HIT", ""),
        ]
    };
    let o = r.run("install.sh", &plan("cpu", "lean", "path"), None);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(
        r.calls(),
        format!("cargo install --locked --force --no-default-features --path {action}\n"),
        "CPU sets: the lean build, no driver"
    );

    std::fs::remove_file(r.path("calls.log")).unwrap();
    let o = r.run("install.sh", &plan("gpu", "default", "git"), None);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let calls = r.calls();
    let lines: Vec<&str> = calls.lines().collect();
    assert_eq!(lines.len(), 4, "{calls}");
    assert!(
        lines[0].starts_with("dpkg -s mesa-vulkan-drivers"),
        "{calls}"
    );
    assert!(lines[1].contains("apt-get update"), "{calls}");
    assert!(
        lines[2].ends_with("apt-get install -y -q --no-install-recommends mesa-vulkan-drivers"),
        "{calls}"
    );
    assert_eq!(
        lines[3],
        "cargo install --locked --force --git https://git.example/wmr.git --rev abc123 wmr",
        "GPU sets: the default features"
    );

    // A cache hit with the binary restored installs nothing.
    std::fs::remove_file(r.path("calls.log")).unwrap();
    r.fake("wmr", "");
    let mut hit = plan("cpu", "lean", "path");
    hit.push(("WMR_CACHE_HIT", "true"));
    let o = r.run("install.sh", &hit, None);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(r.calls(), "", "nothing run on a hit");

    // install: false needs a wmr on PATH.
    std::fs::remove_file(r.path("bin/wmr")).unwrap();
    let o = r.run("install.sh", &[("WMR_INSTALL", "false")], None);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("no wmr on PATH"), "{}", text(&o));
}

#[test]
fn check_runs_wmr_with_every_report_and_fails_with_its_exit_code() {
    let r = Runner::new();
    let report = r.path("temp/wmr-golden-report");
    // A fake wmr that writes the PR comment it is asked for and exits as told.
    r.fake(
        "wmr",
        "while [ $# -gt 0 ]; do [ \"$1\" = --pr-comment ] && echo comment >\"$2\"; shift; done; exit \"$FAKE_EXIT\"",
    );
    for code in [0, 1, 2, 3] {
        let _ = std::fs::remove_file(r.path("calls.log"));
        let c = code.to_string();
        let o = r.run(
            "check.sh",
            &[
                ("FAKE_EXIT", &c),
                ("WMR_PATH", "golden sets"),
                (
                    "WMR_ARGS",
                    "--strict-version  --scenarios 'scenarios/*.toml'",
                ),
            ],
            None,
        );
        assert_eq!(o.status.code(), Some(code), "{}", text(&o));
        let r_ = report.display();
        assert_eq!(
            r.calls(),
            format!(
                "wmr check golden sets --diff-dir {r_}/diffs --html {r_}/report.html --report {} \
                 --report-mode summary --artifact-url https://github.example/course/robots/actions/runs/4242 \
                 --pr-comment {r_}/pr-comment.md --update --propose {r_}/proposal \
                 --strict-version --scenarios scenarios/*.toml\n",
                r.path("summary.md").display()
            )
        );
        let out = r.outputs();
        assert_eq!(out["exit-code"], c);
        assert_eq!(out["report-dir"], r_.to_string());
        assert_eq!(out["pr-comment"], format!("{r_}/pr-comment.md"));
        let errors = text(&o).matches("::error::").count();
        assert_eq!(errors, usize::from(code != 0), "{}", text(&o));
    }
    // No comment written: the output is empty, so a workflow posts nothing.
    r.fake("wmr", "exit 0");
    let o = r.run("check.sh", &[], None);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(r.outputs()["pr-comment"], "");

    // `args` is quoted as in a shell and never expanded.
    let argc = r.path("argc");
    r.fake(
        "wmr",
        &format!(
            "echo $# >'{}'; printf '%s\\n' \"$@\" | tail -3 >>'{}'",
            argc.display(),
            argc.display()
        ),
    );
    let o = r.run(
        "check.sh",
        &[("WMR_ARGS", r#"--only 'a b',"c d" $HOME"#)],
        None,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let seen = std::fs::read_to_string(&argc).unwrap();
    assert_eq!(seen, "20\n--only\na b,c d\n$HOME\n", "{seen}");
    let _ = std::fs::remove_file(r.path("calls.log"));
    let o = r.run("check.sh", &[("WMR_ARGS", "--only 'unclosed")], None);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("input args: unmatched quote"),
        "{}",
        text(&o)
    );
    assert_eq!(r.calls(), "", "wmr is not run");
}

const SCENARIO: &str = "name = \"spin-test\"\n[robot]\nkind = \"differential\"\nwheel_radius = 0.2\nhalf_track = 0.5\n[sim]\ndt = 0.1\n[[segment]]\nduration = 10.0\nwheel_speeds = [0.5, 0.2]\n[render]\nstride = 5\n";

/// A whole run of the action's check on a real golden set with the `wmr` cargo built (the
/// `install: false` case): it passes, then fails after a scenario change with the report, the
/// difference images, the PR comment and a proposal, and the golden folder untouched.
#[test]
fn the_action_checks_a_real_golden_set() {
    let r = Runner::new();
    r.write("repo/spin.toml", SCENARIO);
    let bin = Path::new(env!("CARGO_BIN_EXE_wmr")).parent().unwrap();
    let o = common::wmr_within(
        &r.repo(),
        &[
            "golden",
            "spin.toml",
            "--out",
            "goldens",
            "--size",
            "120x120",
            "--plot-size",
            "160x120",
        ],
        Duration::from_secs(120),
    );
    assert!(o.status.success(), "{}", text(&o));

    let o = r.run("plan.sh", &[], Some(bin));
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(r.outputs()["renderer"], "cpu", "a set wmr golden made");

    let o = r.run("install.sh", &[("WMR_INSTALL", "false")], Some(bin));
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));

    let o = r.run("check.sh", &[], Some(bin));
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let out = r.outputs();
    assert_eq!(out["exit-code"], "0");
    let summary = std::fs::read_to_string(r.path("summary.md")).unwrap();
    assert!(summary.contains("match"), "{summary}");
    let comment = std::fs::read_to_string(&out["pr-comment"]).unwrap();
    assert!(!comment.is_empty());

    // The robot turns the other way: every frame differs.
    let before = common::tree(&r.path("repo/goldens"));
    let manifest = std::fs::read(r.path("repo/goldens/spin-test/golden.toml")).unwrap();
    r.write(
        "repo/spin.toml",
        &SCENARIO.replace("[0.5, 0.2]", "[0.2, 0.5]"),
    );
    let o = r.run("check.sh", &[], Some(bin));
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let out = r.outputs();
    assert_eq!(out["exit-code"], "1");
    let dir = PathBuf::from(&out["report-dir"]);
    assert!(dir.join("report.html").is_file());
    assert!(
        !common::tree(&dir.join("diffs")).is_empty(),
        "difference images"
    );
    assert!(
        dir.join("proposal/spin-test/golden.toml").is_file(),
        "{:?}",
        common::tree(&dir)
    );
    let summary = std::fs::read_to_string(r.path("summary.md")).unwrap();
    assert!(
        summary.contains("https://github.example/course/robots/actions/runs/4242"),
        "the summary links the run page: {summary}"
    );
    let comment = std::fs::read_to_string(&out["pr-comment"]).unwrap();
    assert!(comment.contains("spin-test"), "{comment}");
    assert_eq!(common::tree(&r.path("repo/goldens")), before);
    assert_eq!(
        std::fs::read(r.path("repo/goldens/spin-test/golden.toml")).unwrap(),
        manifest,
        "--propose leaves the golden folder untouched"
    );
}

/// action.yml runs each script with the variables it reads, and declares the inputs and
/// outputs the README's workflows use.
#[test]
fn action_yml_passes_what_the_scripts_read() {
    let yml = std::fs::read_to_string(repo_root().join("action.yml")).unwrap();
    for script in ["plan.sh", "install.sh", "check.sh"] {
        assert!(
            yml.contains(&format!(
                "run: bash \"$GITHUB_ACTION_PATH/action/{script}\""
            )),
            "{script}"
        );
        let body = std::fs::read_to_string(repo_root().join("action").join(script)).unwrap();
        let mut rest = body.as_str();
        while let Some(i) = rest.find("WMR_") {
            rest = &rest[i..];
            let end = rest[4..]
                .find(|c: char| !(c.is_ascii_uppercase() || c == '_'))
                .map_or(rest.len(), |e| e + 4);
            let name = &rest[..end];
            rest = &rest[end..];
            if name != "WMR_OUT" && name.len() > 4 {
                assert!(yml.contains(&format!("{name}: ")), "{script} reads {name}");
            }
        }
    }
    for key in [
        "  path:",
        "  version:",
        "  repository:",
        "  renderer:",
        "  args:",
        "  artifact-name:",
        "  exit-code:",
        "  pr-comment:",
        "uses: actions/upload-artifact@v4",
        "uses: actions/cache/restore@v4",
        "uses: actions/cache/save@v4",
    ] {
        assert!(yml.contains(key), "action.yml: {key}");
    }
}
