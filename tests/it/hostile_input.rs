//! Hostile input to `wmr run`: scenario files that are not files (a FIFO, a device, a file of
//! `/proc`), that are huge, and names and keys built to steer a terminal or a CI log. Each must
//! be refused at once with exit 2 and a message that names the file, without reading it, and
//! no line wmr prints may begin with a CI runner's command syntax or hold a raw control
//! character.

use crate::common;

use std::path::Path;
use std::process::Output;
use std::time::Duration;

fn wmr(dir: &Path, args: &[&str]) -> Output {
    common::wmr_within(dir, args, Duration::from_secs(20))
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Every line of both streams: none starts (after white space) with `::` or `##`, none holds
/// an ESC, BEL or carriage return.
fn assert_log_safe(o: &Output) {
    for stream in [&o.stdout, &o.stderr] {
        let text = String::from_utf8_lossy(stream);
        for line in text.lines() {
            let t = line.trim_start();
            assert!(
                !t.starts_with("::") && !t.starts_with("##"),
                "a line a CI runner would act on: {line:?}"
            );
            assert!(
                !line.contains(['\u{1b}', '\u{7}', '\r']),
                "a raw control character: {line:?}"
            );
        }
    }
}

fn refused(o: &Output, file: &str, why: &str) {
    assert_eq!(o.status.code(), Some(2), "{}", stderr(o));
    let e = stderr(o);
    assert!(e.contains(file) && e.contains(why), "{e}");
    assert_log_safe(o);
}

#[cfg(unix)]
#[test]
fn a_fifo_scenario_is_refused_without_waiting_for_a_writer() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe.toml");
    rustix::fs::mkfifoat(
        rustix::fs::CWD,
        &fifo,
        rustix::fs::Mode::from_raw_mode(0o600),
    )
    .unwrap();
    let o = wmr(dir.path(), &["run", "pipe.toml", "--out", "o"]);
    refused(&o, "pipe.toml", "FIFO");
    assert!(!dir.path().join("o").exists());
}

#[cfg(unix)]
#[test]
fn devices_are_refused_before_reading() {
    let dir = tempfile::tempdir().unwrap();
    for dev in ["/dev/zero", "/dev/urandom"] {
        let o = wmr(dir.path(), &["run", dev, "--out", "o"]);
        refused(&o, dev, "character device");
    }
}

#[cfg(target_os = "linux")]
#[test]
fn proc_files_are_refused_and_never_quoted() {
    let dir = tempfile::tempdir().unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(["run", "/proc/self/environ", "--out", "o"])
        .current_dir(dir.path())
        .env("HOSTILE_CANARY", "canary-secret-42")
        .output()
        .unwrap();
    refused(&o, "/proc/self/environ", "proc file system");
    let all = format!("{}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
    assert!(!all.contains("canary-secret-42"), "{all}");
}

#[test]
fn a_huge_scenario_is_refused_from_its_size() {
    let dir = tempfile::tempdir().unwrap();
    // Sparse: 3 GB on paper, nothing on disk.
    let f = std::fs::File::create(dir.path().join("big.toml")).unwrap();
    f.set_len(3 << 30).unwrap();
    let o = wmr(dir.path(), &["run", "big.toml", "--out", "o"]);
    refused(&o, "big.toml", "over the limit of 1048576 bytes");
    // Just over the limit, as real bytes: read at most limit + 1 of them, and refused.
    std::fs::write(dir.path().join("over.toml"), vec![b'#'; (1 << 20) + 1]).unwrap();
    let o = wmr(dir.path(), &["run", "over.toml", "--out", "o"]);
    refused(&o, "over.toml", "over the limit");
}

#[test]
fn escape_sequences_in_a_key_are_shown_as_escapes() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("esc.toml"),
        "\"\\u001b]0;pwned\\u0007\\u001b[2J\" = 1\n",
    )
    .unwrap();
    let o = wmr(dir.path(), &["run", "esc.toml", "--out", "o"]);
    refused(&o, "esc.toml:1:1", "key `\\x1b]0;pwned\\x07\\x1b[2J`");
}

#[cfg(unix)]
#[test]
fn a_file_name_cannot_inject_a_workflow_command() {
    let dir = tempfile::tempdir().unwrap();
    let name = "x\n::error title=pwned::y.toml";
    std::fs::write(dir.path().join(name), "robot = 3\n").unwrap();
    let o = wmr(dir.path(), &["run", name, "--out", "o"]);
    refused(&o, "x\\n::error title=pwned::y.toml:1:", "robot");
    // A missing file given by such a name is named, escaped, too.
    let o = wmr(
        dir.path(),
        &["run", "missing\n::add-mask::secret", "--out", "o"],
    );
    refused(&o, "missing\\n::add-mask::secret", "no such file");
}

#[cfg(unix)]
#[test]
fn a_valid_scenario_named_by_a_hostile_file_name_runs_and_prints_safely() {
    let dir = tempfile::tempdir().unwrap();
    // No `name` key: the output is named after the file's stem, which keeps only the
    // characters a name may hold.
    let text = wmr_app::scenario::builtin::find("lecture10-spiral")
        .unwrap()
        .source
        .lines()
        .filter(|l| !l.starts_with("name"))
        .collect::<Vec<_>>()
        .join("\n");
    let name = "r\n::error::\u{1b}[2J.toml";
    std::fs::write(dir.path().join(name), text).unwrap();
    let o = wmr(
        dir.path(),
        &[
            "run",
            name,
            "--out",
            "o",
            "--plots-only",
            "--renderer",
            "cpu",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_log_safe(&o);
    let summary = std::fs::read_to_string(dir.path().join("o/summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
    assert_eq!(v["scenario"], "r___error____2J");
}
