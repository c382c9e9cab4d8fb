//! Accepting changes into golden sets through the binary: `wmr check --update` rewrites
//! exactly what fails (every other file keeps its bytes and modification time, the manifest
//! its hand edits), `--only` narrows it to named images, a stride change leaves no stale frame,
//! `--update=missing` only restores what is gone, `--propose OUT` leaves the sets untouched and
//! `--apply OUT` puts the proposal in place, a hostile proposal is refused with nothing
//! written, and `wmr golden` again keeps a set's settings.

use crate::common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::Output;
use std::time::{Duration, SystemTime};

fn wmr(dir: &Path, args: &[&str]) -> Output {
    common::wmr_within(dir, args, Duration::from_secs(120))
}

fn out(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn all(o: &Output) -> String {
    format!("{}{}", out(o), String::from_utf8_lossy(&o.stderr))
}

const SCENARIO: &str = "name = \"spin-test\"\n[robot]\nkind = \"differential\"\nwheel_radius = 0.2\nhalf_track = 0.5\n[sim]\ndt = 0.1\n[[segment]]\nduration = 10.0\nwheel_speeds = [0.5, 0.2]\n[render]\nstride = 5\n";

/// A repository with `spin.toml`, and golden sets of it and of `lecture10-spin` in `g`
/// (small images; three frames and four plots each).
fn golden_set() -> tempfile::TempDir {
    let t = tempfile::tempdir().unwrap();
    std::fs::create_dir(t.path().join(".git")).unwrap();
    std::fs::write(t.path().join("spin.toml"), SCENARIO).unwrap();
    let o = wmr(
        t.path(),
        &[
            "golden",
            "spin.toml",
            "lecture10-spin",
            "--out",
            "g",
            "--size",
            "120x120",
            "--plot-size",
            "160x120",
            "-q",
        ],
    );
    assert!(o.status.success(), "{}", all(&o));
    t
}

/// Every file below `dir` (relative): its bytes and modification time.
fn snapshot(dir: &Path) -> BTreeMap<String, (Vec<u8>, SystemTime)> {
    common::tree(dir)
        .into_iter()
        .filter(|r| dir.join(r).is_file())
        .map(|r| {
            let p = dir.join(&r);
            let m = std::fs::metadata(&p).unwrap().modified().unwrap();
            (r, (std::fs::read(&p).unwrap(), m))
        })
        .collect()
}

/// The image names a check printed as failing (`FAIL NAME: ...`).
fn failing(o: &Output) -> BTreeSet<String> {
    out(o)
        .lines()
        .filter_map(|l| l.strip_prefix("FAIL "))
        .filter_map(|l| l.split_once(": ").map(|(n, _)| n.to_string()))
        .collect()
}

/// A 1 % larger wheel: the spin-test set's frames and some plots differ.
fn change_wheel(t: &Path) {
    let s = SCENARIO.replace("wheel_radius = 0.2", "wheel_radius = 0.202");
    std::fs::write(t.join("spin.toml"), s).unwrap();
}

fn check_passes(t: &Path) {
    let o = wmr(t, &["check", "g"]);
    assert!(o.status.success(), "{}", all(&o));
}

#[test]
fn update_rewrites_exactly_the_failing_images_and_keeps_hand_edits() {
    let t = golden_set();
    let m = t.path().join("g/spin-test/golden.toml");
    let hand = std::fs::read_to_string(&m)
        .unwrap()
        .replacen("[tolerances]\n", "[tolerances]   # reviewed by hand\n", 1)
        .replacen("scenario = ", "# the student's scenario\nscenario = ", 1);
    std::fs::write(&m, &hand).unwrap();
    check_passes(t.path());
    change_wheel(t.path());
    let o = wmr(t.path(), &["check", "g"]);
    assert_eq!(o.status.code(), Some(1), "{}", all(&o));
    let failed = failing(&o);
    assert!(
        failed.contains("spin-test/frames/frame_0000.png"),
        "{failed:?}"
    );
    assert!(
        failed.iter().all(|n| n.starts_with("spin-test/")),
        "{failed:?}"
    );
    let before = snapshot(&t.path().join("g"));
    std::thread::sleep(Duration::from_millis(20));
    let o = wmr(t.path(), &["check", "g", "--update"]);
    assert_eq!(o.status.code(), Some(0), "{}", all(&o));
    let line = format!("updated {} images in 1 set", failed.len());
    assert!(out(&o).contains(&line), "{line}: {}", all(&o));
    assert!(!out(&o).contains("FAIL"), "all in place: {}", out(&o));
    let after = snapshot(&t.path().join("g"));
    let names = |m: &BTreeMap<String, _>| m.keys().cloned().collect::<BTreeSet<_>>();
    assert_eq!(names(&before), names(&after), "no file added or removed");
    for (name, (bytes, time)) in &before {
        let (new_bytes, new_time) = &after[name];
        let image = name.ends_with(".png");
        if image && failed.contains(name) {
            assert_ne!(bytes, new_bytes, "{name} is rewritten");
        } else if image || !name.starts_with("spin-test/") {
            assert_eq!(bytes, new_bytes, "{name} keeps its bytes");
            assert_eq!(time, new_time, "{name} is not touched");
        }
    }
    // The manifest: the hand edits kept, and only the failing images' hash lines changed.
    let new = std::fs::read_to_string(&m).unwrap();
    let (old_lines, new_lines): (Vec<&str>, Vec<&str>) =
        (hand.lines().collect(), new.lines().collect());
    assert_eq!(old_lines.len(), new_lines.len(), "{new}");
    let changed: Vec<(&str, &str)> = old_lines
        .iter()
        .zip(&new_lines)
        .filter(|(a, b)| a != b)
        .map(|(a, b)| (*a, *b))
        .collect();
    assert_eq!(changed.len(), failed.len(), "{changed:?}");
    assert!(
        changed
            .iter()
            .all(|(a, b)| a.starts_with("sha256 = ") && b.starts_with("sha256 = "))
    );
    assert!(new.contains("[tolerances]   # reviewed by hand\n") && new.contains("# the student's"));
    check_passes(t.path());
    // Nothing fails any more: nothing to update, nothing touched; -q prints nothing.
    let o = wmr(t.path(), &["check", "g", "--update", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", all(&o));
    assert!(out(&o).is_empty(), "{}", out(&o));
    assert_eq!(snapshot(&t.path().join("g")), after);
}

#[test]
fn only_accepts_the_named_images_and_leaves_the_others_failing() {
    let t = golden_set();
    change_wheel(t.path());
    let g = t.path().join("g");
    let before = snapshot(&g);
    // A pattern that names nothing is a usage error naming it, before anything is written.
    let o = wmr(
        t.path(),
        &[
            "check",
            "g",
            "--update",
            "--only",
            "spin-test/frames/frame_0000.png,nope*",
        ],
    );
    common::assert_refused(&o, &["--only", "`nope*`"]);
    assert_eq!(snapshot(&g), before);
    let o = wmr(t.path(), &["check", "g", "--only", "spin-test"]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "--only needs --update: {}",
        all(&o)
    );
    let o = wmr(
        t.path(),
        &[
            "check",
            "g",
            "--update",
            "--only",
            "spin-test/frames/frame_0000.png",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "others still fail: {}", all(&o));
    assert!(out(&o).contains("updated 1 image in 1 set"), "{}", out(&o));
    assert!(
        out(&o).contains("FAIL spin-test/frames/frame_0010.png"),
        "{}",
        out(&o)
    );
    let after = snapshot(&g);
    let f0 = "spin-test/frames/frame_0000.png";
    assert_ne!(before[f0].0, after[f0].0, "the named image is rewritten");
    for (name, v) in &before {
        if name != f0 && name.ends_with(".png") {
            assert_eq!(v, &after[name], "{name} untouched");
        }
    }
    let o = wmr(t.path(), &["check", "g"]);
    let failed = failing(&o);
    assert!(!failed.contains(f0), "{failed:?}");
    assert!(
        failed.contains("spin-test/frames/frame_0010.png"),
        "{failed:?}"
    );
    // A glob over the plots, then the set by its label: everything passes.
    let o = wmr(
        t.path(),
        &["check", "g", "--update", "--only", "spin-test/plots/*"],
    );
    assert_eq!(o.status.code(), Some(1), "{}", all(&o));
    let failed = failing(&wmr(t.path(), &["check", "g"]));
    assert!(failed.iter().all(|n| n.contains("/frames/")), "{failed:?}");
    let o = wmr(t.path(), &["check", "g", "--update", "--only", "spin-*"]);
    assert_eq!(o.status.code(), Some(0), "{}", all(&o));
    check_passes(t.path());
}

/// Sets the spin-test scenario's stride.
fn change_stride(t: &Path, stride: usize) {
    let s = SCENARIO.replace("stride = 5", &format!("stride = {stride}"));
    std::fs::write(t.join("spin.toml"), s).unwrap();
}

fn manifest(t: &Path) -> toml::Value {
    toml::from_str(&std::fs::read_to_string(t.join("g/spin-test/golden.toml")).unwrap()).unwrap()
}

fn ints(v: &toml::Value) -> Vec<i64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_integer().unwrap())
        .collect()
}

fn frames_in(t: &Path) -> Vec<String> {
    let mut f: Vec<String> = std::fs::read_dir(t.join("g/spin-test/frames"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    f.sort();
    f
}

#[test]
fn a_stride_change_selects_the_frames_again_and_leaves_no_stale_file() {
    let t = golden_set();
    assert_eq!(
        manifest(t.path())["render"]["select"].as_str(),
        Some("first,middle,last")
    );
    change_stride(t.path(), 4);
    let o = wmr(t.path(), &["check", "g"]);
    assert!(out(&o).contains("the run draws 26 frames"), "{}", all(&o));
    let o = wmr(t.path(), &["check", "g", "--update"]);
    assert_eq!(o.status.code(), Some(0), "{}", all(&o));
    assert!(out(&o).contains("; removed 2 files"), "{}", out(&o));
    let m = manifest(t.path());
    assert_eq!(m["render"]["frame_count"].as_integer(), Some(26));
    assert_eq!(m["render"]["stride"].as_integer(), Some(4));
    assert_eq!(
        ints(&m["render"]["frames"]),
        [0, 13, 25],
        "first, middle, last again"
    );
    assert_eq!(
        frames_in(t.path()),
        ["frame_0000.png", "frame_0013.png", "frame_0025.png"]
    );
    common::whole(&t.path().join("g/spin-test"));
    check_passes(t.path());
    // A set without a recorded selection keeps its frames that still exist, plus the last.
    let p = t.path().join("g/spin-test/golden.toml");
    let text = std::fs::read_to_string(&p).unwrap();
    std::fs::write(&p, text.replace("select = \"first,middle,last\"\n", "")).unwrap();
    change_stride(t.path(), 5);
    let o = wmr(t.path(), &["check", "g", "--update"]);
    assert_eq!(o.status.code(), Some(0), "{}", all(&o));
    assert_eq!(ints(&manifest(t.path())["render"]["frames"]), [0, 13, 20]);
    assert_eq!(
        frames_in(t.path()),
        ["frame_0000.png", "frame_0013.png", "frame_0020.png"]
    );
    check_passes(t.path());
}

#[test]
fn update_missing_restores_a_deleted_image_only() {
    let t = golden_set();
    let g = t.path().join("g");
    let gone = "lecture10-spin/frames/frame_0031.png";
    let original = std::fs::read(g.join(gone)).unwrap();
    std::fs::remove_file(g.join(gone)).unwrap();
    change_wheel(t.path());
    let before = snapshot(&g);
    let o = wmr(t.path(), &["check", "g", "--update=missing"]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "the changed set still fails: {}",
        all(&o)
    );
    assert!(out(&o).contains("updated 1 image in 1 set"), "{}", out(&o));
    assert!(
        out(&o).contains("FAIL spin-test/frames/frame_0000.png"),
        "{}",
        out(&o)
    );
    assert_eq!(
        std::fs::read(g.join(gone)).unwrap(),
        original,
        "drawn again, same bytes"
    );
    let after = snapshot(&g);
    for (name, v) in &before {
        if name.ends_with(".png") || name.ends_with("golden.toml") {
            assert_eq!(v, &after[name], "{name} untouched");
        }
    }
    let o = wmr(t.path(), &["check", "g"]);
    assert!(
        failing(&o).iter().all(|n| n.starts_with("spin-test/")),
        "{}",
        out(&o)
    );
}

#[test]
fn a_proposal_leaves_the_sets_untouched_and_applies_into_a_passing_check() {
    let t = golden_set();
    change_wheel(t.path());
    let g = t.path().join("g");
    let before = snapshot(&g);
    let failed = failing(&wmr(t.path(), &["check", "g"]));
    let o = wmr(
        t.path(),
        &["check", "g", "--update", "--propose", "g/inside"],
    );
    common::assert_refused(&o, &["--propose", "inside the checked folder"]);
    let o = wmr(t.path(), &["check", "g", "--update", "--propose", "p"]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "the sets still differ: {}",
        all(&o)
    );
    assert_eq!(
        failing(&o),
        failed,
        "the check's failures, as the check prints them"
    );
    assert!(out(&o).contains(&format!("proposed {} images in 1 set in p", failed.len())));
    assert_eq!(snapshot(&g), before, "the sets are untouched");
    let proposed: BTreeSet<String> = snapshot(&t.path().join("p"))
        .into_keys()
        .filter(|n| n != ".wmr-run")
        .collect();
    let mut want: BTreeSet<String> = failed.clone();
    want.insert("spin-test/golden.toml".into());
    assert_eq!(proposed, want, "the changed images and their manifest only");
    let o = wmr(t.path(), &["check", "g", "--apply", "p", "--update"]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "--apply conflicts with --update: {}",
        all(&o)
    );
    let o = wmr(t.path(), &["check", "g", "--apply", "p"]);
    assert_eq!(o.status.code(), Some(0), "{}", all(&o));
    assert!(out(&o).contains(&format!("applied {} images in 1 set", failed.len())));
    check_passes(t.path());
    let after = snapshot(&g);
    for (name, v) in &before {
        if name.starts_with("lecture10-spin/") || name.ends_with("wheels.png") {
            assert_eq!(v, &after[name], "{name} untouched");
        }
    }
}

/// Copies folder `from` to `to` (files and folders only).
fn copy_tree(from: &Path, to: &Path) {
    for rel in common::tree(from) {
        let (a, b) = (from.join(&rel), to.join(&rel));
        if a.is_dir() {
            std::fs::create_dir_all(&b).unwrap();
        } else {
            std::fs::create_dir_all(b.parent().unwrap()).unwrap();
            std::fs::copy(&a, &b).unwrap();
        }
    }
}

#[cfg(unix)]
#[test]
fn a_hostile_proposal_is_refused_and_nothing_is_written() {
    let t = golden_set();
    change_wheel(t.path());
    let o = wmr(t.path(), &["check", "g", "--update", "--propose", "p"]);
    assert_eq!(o.status.code(), Some(1), "{}", all(&o));
    let g = t.path().join("g");
    let before = snapshot(&g);
    let frame = "spin-test/frames/frame_0000.png";
    type Edit = fn(&Path, &Path);
    let cases: [(&str, Edit, &[&str]); 5] = [
        (
            "an image path out of the set",
            |p, _| {
                let m = p.join("spin-test/golden.toml");
                let s = std::fs::read_to_string(&m).unwrap();
                std::fs::write(&m, s.replacen("frames/frame_0000.png", "../../x.png", 1)).unwrap();
            },
            &["image[0].path", "../../x.png"],
        ),
        (
            "an image linked from outside the proposal",
            |p, t| {
                let f = p.join("spin-test/frames/frame_0000.png");
                std::fs::copy(&f, t.join("outside.png")).unwrap();
                std::fs::remove_file(&f).unwrap();
                std::os::unix::fs::symlink(t.join("outside.png"), &f).unwrap();
            },
            &["image[0].path", "outside the set's folder"],
        ),
        (
            "a manifest linked from outside the proposal",
            |p, t| {
                let m = p.join("spin-test/golden.toml");
                std::fs::copy(&m, t.join("outside.toml")).unwrap();
                std::fs::remove_file(&m).unwrap();
                std::os::unix::fs::symlink(t.join("outside.toml"), &m).unwrap();
            },
            &["golden.toml", "outside.toml", "outside"],
        ),
        (
            "pixels that are not the listed ones",
            |p, _| {
                let f = p.join("spin-test/frames/frame_0000.png");
                std::fs::copy(p.join("spin-test/frames/frame_0010.png"), f).unwrap();
            },
            &["image[0].sha256", "does not have the pixels"],
        ),
        (
            "loosened tolerances",
            |p, _| {
                let m = p.join("spin-test/golden.toml");
                let s = std::fs::read_to_string(&m).unwrap();
                let s = s.replacen("max_diff_ratio = 0.0", "max_diff_ratio = 1.0", 1);
                std::fs::write(&m, s).unwrap();
            },
            &["tolerances", "not its settings"],
        ),
    ];
    for (k, (what, edit, needles)) in cases.iter().enumerate() {
        let bad = t.path().join(format!("bad{k}"));
        copy_tree(&t.path().join("p"), &bad);
        edit(&bad, t.path());
        let o = wmr(t.path(), &["check", "g", "--apply", &format!("bad{k}")]);
        common::assert_refused(&o, needles);
        assert_eq!(snapshot(&g), before, "{what}: nothing written");
    }
    assert!(g.join(frame).is_file());
    // The intact proposal still applies.
    let o = wmr(t.path(), &["check", "g", "--apply", "p", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", all(&o));
    assert!(out(&o).is_empty(), "{}", out(&o));
    check_passes(t.path());
}

#[test]
fn golden_again_keeps_the_sets_settings_unless_flags_override_them() {
    let t = tempfile::tempdir().unwrap();
    std::fs::create_dir(t.path().join(".git")).unwrap();
    // 56 frames (110 steps, every second one).
    let s = SCENARIO
        .replace("duration = 10.0", "duration = 11.0")
        .replace("stride = 5", "stride = 2");
    std::fs::write(t.path().join("s.toml"), s).unwrap();
    let golden = |extra: &[&str]| {
        let mut args = vec!["golden", "s.toml", "--out", "g", "-q"];
        args.extend_from_slice(extra);
        let o = wmr(t.path(), &args);
        assert!(o.status.success(), "{}", all(&o));
    };
    golden(&[
        "--size",
        "400x400",
        "--plot-size",
        "160x120",
        "--frames",
        "0,10,20,55",
    ]);
    let p = t.path().join("g/spin-test/golden.toml");
    let text = std::fs::read_to_string(&p).unwrap();
    let text = text.replacen("exact = true", "exact = false", 1).replacen(
        "max_diff_ratio = 0.0",
        "max_diff_ratio = 0.001",
        1,
    );
    std::fs::write(&p, text).unwrap();
    golden(&[]);
    let m = manifest(t.path());
    assert_eq!(ints(&m["render"]["size"]), [400, 400]);
    assert_eq!(ints(&m["render"]["plot_size"]), [160, 120]);
    assert_eq!(ints(&m["render"]["frames"]), [0, 10, 20, 55]);
    assert_eq!(m["render"]["renderer"].as_str(), Some("cpu"));
    assert_eq!(m["tolerances"]["exact"].as_bool(), Some(false));
    assert_eq!(m["tolerances"]["max_diff_ratio"].as_float(), Some(0.001));
    let f = image::open(t.path().join("g/spin-test/frames/frame_0055.png")).unwrap();
    assert_eq!((f.width(), f.height()), (400, 400));
    // A flag overrides its setting only.
    golden(&["--size", "200x200", "--frames", "first,last"]);
    let m = manifest(t.path());
    assert_eq!(ints(&m["render"]["size"]), [200, 200]);
    assert_eq!(ints(&m["render"]["frames"]), [0, 55]);
    assert_eq!(m["render"]["select"].as_str(), Some("first,last"));
    assert_eq!(m["tolerances"]["max_diff_ratio"].as_float(), Some(0.001));
    assert_eq!(frames_in(t.path()), ["frame_0000.png", "frame_0055.png"]);
    let o = wmr(t.path(), &["check", "g"]);
    assert!(o.status.success(), "{}", all(&o));
}

#[test]
fn missing_adds_a_set_per_uncovered_scenario_and_invalid_sets_are_left_with_exit_2() {
    let t = golden_set();
    let other = SCENARIO.replace("spin-test", "spin-other");
    std::fs::write(t.path().join("other.toml"), other).unwrap();
    let o = wmr(t.path(), &["check", "g", "--scenarios", "*.toml"]);
    assert_eq!(o.status.code(), Some(1), "{}", all(&o));
    let o = wmr(
        t.path(),
        &["check", "g", "--scenarios", "*.toml", "--update=missing"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", all(&o));
    assert!(out(&o).contains("; 1 new set"), "{}", out(&o));
    let m: toml::Value = toml::from_str(
        &std::fs::read_to_string(t.path().join("g/spin-other/golden.toml")).unwrap(),
    )
    .unwrap();
    assert_eq!(m["scenario"].as_str(), Some("../../other.toml"));
    let o = wmr(t.path(), &["check", "g", "--scenarios", "*.toml"]);
    assert!(o.status.success(), "{}", all(&o));
    // One broken scenario: its set is left (exit 2), the other failing set is updated.
    let broken = SCENARIO.replace("half_track", "half_trak");
    std::fs::write(t.path().join("other.toml"), broken).unwrap();
    change_wheel(t.path());
    let o = wmr(t.path(), &["check", "g", "--update"]);
    assert_eq!(o.status.code(), Some(2), "{}", all(&o));
    assert!(out(&o).contains("FAIL spin-other: "), "{}", out(&o));
    assert!(out(&o).contains("updated "), "{}", out(&o));
    let failed = failing(&wmr(t.path(), &["check", "g"]));
    let want = BTreeSet::from(["spin-other".to_string()]);
    assert_eq!(failed, want, "no image fails any more, the broken set does");
}

#[cfg(unix)]
#[test]
fn a_proposal_cannot_write_through_a_linked_set_out_of_the_golden_folder() {
    let t = golden_set();
    change_wheel(t.path());
    let o = wmr(t.path(), &["check", "g", "--update", "--propose", "p"]);
    assert_eq!(o.status.code(), Some(1), "{}", all(&o));
    // The proposal names a set `evil`, and `g/evil` leads out of `g`.
    copy_tree(&t.path().join("p/spin-test"), &t.path().join("p/evil"));
    let outside = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(outside.path(), t.path().join("g/evil")).unwrap();
    let before = snapshot(&t.path().join("g"));
    let o = wmr(t.path(), &["check", "g", "--apply", "p"]);
    common::assert_refused(&o, &["p/evil/golden.toml", "is not inside"]);
    assert_eq!(snapshot(&t.path().join("g")), before);
    assert_eq!(
        std::fs::read_dir(outside.path()).unwrap().count(),
        0,
        "nothing outside"
    );
}
