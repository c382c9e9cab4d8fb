//! Mutation testing of `wmr identify` and `wmr compare` through the real binary: mutated
//! encoder records (lines deleted, duplicated, swapped; numbers made huge, NaN, negative or
//! garbage; truncation, reordered and extra columns, binary junk) and random values for every
//! numeric flag (huge, negative, NaN, empty). The property: the process never panics or aborts
//! (exit 0, 1 or 2, never 101, 134 or a signal), a refusal is one `error:` line, a refusal
//! writes nothing, and every run finishes within a time bound. `WMR_FUZZ_ROUNDS` sets the
//! rounds (200 by default, a few seconds).

use crate::common;

use std::path::Path;
use std::process::Output;
use std::time::Duration;

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Longest any one run may take.
const TIME_BOUND: Duration = Duration::from_secs(30);

const STABLE: &str = "0.01,-3.0,0.004,-0.5,-4.0,0.06";

/// 200 rounds by default; `WMR_FUZZ_ROUNDS` for a longer search.
fn rounds() -> usize {
    std::env::var("WMR_FUZZ_ROUNDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(200)
}

fn wmr(dir: &Path, args: &[String]) -> Output {
    common::wmr_within(dir, args, TIME_BOUND)
}

/// The property every run must have; returns the exit code.
fn check(args: &[String], o: &Output, what: &str) -> i32 {
    let err = String::from_utf8_lossy(&o.stderr);
    let Some(code) = o.status.code() else {
        panic!(
            "{what}: wmr {args:?} was killed by a signal: {:?}\n{err}",
            o.status
        );
    };
    assert!(
        matches!(code, 0..=2),
        "{what}: wmr {args:?} exited {code}\n{err}"
    );
    assert!(!err.contains("panicked"), "{what}: wmr {args:?}\n{err}");
    // A refusal (2) or a failure (1) says why; a comparison that differs (1) only reports.
    if code == 2 || (code == 1 && !err.is_empty()) {
        // clap adds its usage hints after a blank line; the message itself is one line.
        let message = err.split("\n\n").next().unwrap_or("");
        // clap's own usage errors may list the possible values on a second line.
        let from_clap = err.contains("For more information, try '--help'");
        assert!(
            message.starts_with("error: ")
                && (from_clap || message.trim_end().lines().count() == 1),
            "{what}: wmr {args:?} exited {code} without one error line:\n{err}"
        );
    }
    code
}

fn args(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

fn pick<'a>(rng: &mut StdRng, from: &[&'a str]) -> &'a str {
    from[rng.random_range(0..from.len())]
}

const NUMBERS: &[&str] = &[
    "1e308",
    "-1e308",
    "1e400",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "-0",
    "1e-320",
    "",
    "x",
    "0x10",
    "  7 ",
    "\"3\"",
    "9007199254740993",
    "18446744073709551616",
    "1e15",
    "-5e9",
    "0.030000001",
];

/// One mutation of a record's bytes.
fn mutate(rng: &mut StdRng, text: &mut Vec<u8>) {
    let mut lines: Vec<Vec<u8>> = text.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
    let n = lines.len();
    let line = rng.random_range(0..n);
    match rng.random_range(0..10) {
        0 => {
            lines.remove(line);
        }
        1 => lines.insert(line, lines[line].clone()),
        2 => lines.swap(line, rng.random_range(0..n)),
        3 | 4 => {
            // A field made huge, NaN, negative, garbage or empty.
            let mut cells: Vec<Vec<u8>> = lines[line]
                .split(|&b| b == b',')
                .map(<[u8]>::to_vec)
                .collect();
            let c = rng.random_range(0..cells.len());
            cells[c] = pick(rng, NUMBERS).as_bytes().to_vec();
            lines[line] = cells.join(&b","[..]);
        }
        5 => {
            // Columns reordered consistently (still a valid record).
            let (a, b) = (rng.random_range(0..5), rng.random_range(0..5));
            for l in &mut lines {
                let mut cells: Vec<Vec<u8>> = l.split(|&x| x == b',').map(<[u8]>::to_vec).collect();
                if cells.len() == 5 {
                    cells.swap(a, b);
                    *l = cells.join(&b","[..]);
                }
            }
        }
        6 => {
            // An extra column, everywhere or on one line only.
            let everywhere = rng.random_bool(0.5);
            for (i, l) in lines.iter_mut().enumerate() {
                if everywhere || i == line {
                    l.extend_from_slice(if i == 0 { b",extra" } else { b",1" });
                }
            }
        }
        7 => {
            // Binary junk.
            let junk: Vec<u8> = (0..rng.random_range(1..24)).map(|_| rng.random()).collect();
            let at = rng.random_range(0..=lines[line].len());
            lines[line].splice(at..at, junk);
        }
        8 => lines[line] = lines[line].iter().flat_map(|&b| [b, b'\r']).collect(),
        _ => {
            let joined = lines.join(&b"\n"[..]);
            *text = joined[..rng.random_range(0..=joined.len())].to_vec();
            return;
        }
    }
    *text = lines.join(&b"\n"[..]);
}

#[test]
fn mutated_records_are_fitted_or_refused_cleanly() {
    let t = tempfile::tempdir().unwrap();
    let p = t.path();
    let o = wmr(
        p,
        &args(&[
            "identify",
            "--synthesize",
            STABLE,
            "--out",
            "base.csv",
            "--samples",
            "120",
        ]),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let base = std::fs::read(p.join("base.csv")).unwrap();
    let mut rng = StdRng::seed_from_u64(11);
    let (mut fitted, mut refused) = (0, 0);
    for round in 0..rounds() {
        let mut text = base.clone();
        for _ in 0..rng.random_range(1..4) {
            mutate(&mut rng, &mut text);
        }
        std::fs::write(p.join("m.csv"), &text).unwrap();
        let a = args(&["identify", "m.csv", "--no-render", "--out", "o"]);
        let o = wmr(p, &a);
        let what = format!("round {round}, record {:?}", String::from_utf8_lossy(&text));
        match check(&a, &o, &what) {
            0 => {
                fitted += 1;
                assert!(p.join("o/model.toml").exists(), "{what}");
                std::fs::remove_dir_all(p.join("o")).unwrap();
            }
            _ => {
                refused += 1;
                assert!(!p.join("o").exists(), "{what}: a refusal wrote o/");
            }
        }
    }
    // Both outcomes occur, or the mutations would be vacuous (or the base record broken).
    assert!(
        refused > 0 && fitted > 0,
        "{fitted} fitted, {refused} refused"
    );
}

const FLOATS: &[&str] = &[
    "",
    "-1",
    "0",
    "-0",
    "1e-300",
    "5e-324",
    "1e300",
    "1.7976931348623157e308",
    "1e400",
    "NaN",
    "inf",
    "-inf",
    "x",
    "0.5",
    "2",
    "540",
    "0.05",
    "+3",
    " 1",
    "1e3",
    "0.999",
];
const WHOLE: &[&str] = &[
    "",
    "-1",
    "0",
    "1",
    "2",
    "3",
    "19",
    "20",
    "99",
    "119",
    "120",
    "121",
    "1000",
    "10000",
    "10001",
    "18446744073709551615",
    "18446744073709551616",
    "1e3",
    "x",
    "NaN",
    "3.5",
    "+5",
];
const PERCENTILES: &[&str] = &[
    "0.99:0.3",
    "99:0.1",
    "NaN:0.1",
    "0.5:NaN",
    "1e400:1",
    ":",
    "",
    "50",
    "-1:0.5",
    "101:0.5",
    "100:1",
    "0:0",
    "x:y",
    "0.5:0.5:0.5",
    "inf:0",
];

/// `--flag=value` or `--flag value` (which clap may read as another flag when it starts with -).
fn push_flag(rng: &mut StdRng, a: &mut Vec<String>, flag: &str, value: &str) {
    if rng.random_bool(0.8) {
        a.push(format!("{flag}={value}"));
    } else {
        a.push(flag.to_string());
        a.push(value.to_string());
    }
}

/// Runs one command with 1 to 3 random numeric flags from `flags` (name, value pool).
fn flag_round(
    rng: &mut StdRng,
    dir: &Path,
    base: &[&str],
    flags: &[(&str, &[&str])],
) -> (Vec<String>, i32) {
    let mut a = args(base);
    for _ in 0..rng.random_range(1..4) {
        let (flag, pool) = flags[rng.random_range(0..flags.len())];
        let value = pick(rng, pool);
        push_flag(rng, &mut a, flag, value);
    }
    let o = wmr(dir, &a);
    let code = check(&a, &o, "flags");
    (a, code)
}

#[test]
fn random_flag_values_never_panic_identify_or_compare() {
    let t = tempfile::tempdir().unwrap();
    let p = t.path();
    let o = wmr(
        p,
        &args(&[
            "identify",
            "--synthesize",
            STABLE,
            "--out",
            "base.csv",
            "--samples",
            "120",
        ]),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = image::RgbaImage::from_pixel(8, 8, image::Rgba([10, 20, 30, 255]));
    let mut b = a.clone();
    b.put_pixel(3, 3, image::Rgba([200, 20, 30, 255]));
    a.save(p.join("a.png")).unwrap();
    b.save(p.join("b.png")).unwrap();
    let geometry: [(&str, &[&str]); 3] = [
        ("--ticks-per-rev", FLOATS),
        ("--wheel-radius", FLOATS),
        ("--wheel-distance", FLOATS),
    ];
    let mut fit_flags = vec![("--median", WHOLE), ("--average", WHOLE)];
    fit_flags.extend(geometry);
    let mut synth_flags = vec![
        ("--samples", WHOLE),
        ("--sample-time", FLOATS),
        ("--noise", FLOATS),
        ("--seed", WHOLE),
    ];
    synth_flags.extend(geometry);
    let compare_flags: [(&str, &[&str]); 5] = [
        ("--threshold", FLOATS),
        ("--max-diff-pixels", WHOLE),
        ("--max-diff-ratio", FLOATS),
        ("--flip-mean", FLOATS),
        ("--flip-percentile", PERCENTILES),
    ];
    let mut rng = StdRng::seed_from_u64(23);
    let mut codes = [0usize; 3];
    for round in 0..rounds() {
        let (a, code) = match round % 3 {
            0 => {
                let base = ["identify", "base.csv", "--no-render", "--out", "o"];
                flag_round(&mut rng, p, &base, &fit_flags)
            }
            1 => {
                let base = ["identify", "--synthesize", STABLE, "--out", "s.csv"];
                flag_round(&mut rng, p, &base, &synth_flags)
            }
            _ => flag_round(&mut rng, p, &["compare", "a.png", "b.png"], &compare_flags),
        };
        codes[code as usize] += 1;
        let wrote = ["o", "s.csv"].map(|f| p.join(f).exists());
        if code == 2 {
            assert_eq!(wrote, [false, false], "{a:?}: a refusal wrote something");
        }
        for (f, w) in ["o", "s.csv"].iter().zip(wrote) {
            if w {
                let path = p.join(f);
                if path.is_dir() {
                    std::fs::remove_dir_all(path).unwrap();
                } else {
                    std::fs::remove_file(path).unwrap();
                }
            }
        }
    }
    assert!(
        codes[0] > 0 && codes[2] > 0,
        "exit codes 0, 1, 2: {codes:?}"
    );
}

/// `wmr run` with random combinations of its flags (valueless ones included, so contradictory
/// pairs such as `--no-render --gif` come up) and random values: never a panic, one error line
/// on refusal, nothing left beside the output folder, and a refused run writes nothing.
#[test]
fn random_run_flags_never_panic_or_leave_files() {
    let t = tempfile::tempdir().unwrap();
    let p = t.path();
    std::fs::create_dir(p.join("golden")).unwrap();
    let switches = [
        "--no-render",
        "--plots-only",
        "--gif",
        "-q",
        "-v",
        "--exact",
        "--json",
        "--include-aa",
    ];
    let valued: [(&str, &[&str]); 6] = [
        (
            "--integrator",
            &["euler", "rk4", "exact", "verlet", "", "EULER"],
        ),
        ("--threshold", FLOATS),
        ("--max-diff-pixels", WHOLE),
        ("--flip-mean", FLOATS),
        ("--check", &["golden", "missing", "", "/dev/null"]),
        ("--out", &["o", "o/sub", "", ".", "/dev/null/x"]),
    ];
    let scenarios = [
        "lecture10-straight",
        "lecture10-spin",
        "no-such-scenario",
        "",
    ];
    let mut rng = StdRng::seed_from_u64(29);
    let mut codes = [0usize; 3];
    // Numbers only (--no-render is added to every run), so rounds stay cheap.
    for _ in 0..rounds().div_ceil(10) {
        let mut a = args(&["run", pick(&mut rng, &scenarios)]);
        for _ in 0..rng.random_range(0..3) {
            a.push(pick(&mut rng, &switches).to_string());
        }
        for _ in 0..rng.random_range(0..3) {
            let (flag, pool) = valued[rng.random_range(0..valued.len())];
            let value = pick(&mut rng, pool);
            push_flag(&mut rng, &mut a, flag, value);
        }
        if !a.iter().any(|x| x.starts_with("--out")) {
            a.extend(args(&["--out", "o"]));
        }
        a.push("--no-render".into());
        let o = wmr(p, &a);
        let code = check(&a, &o, "run flags");
        codes[code as usize] += 1;
        let mut left: Vec<String> = std::fs::read_dir(p)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n != "golden")
            .collect();
        left.sort();
        if code == 2 {
            assert!(left.is_empty(), "{a:?}: a refusal wrote {left:?}");
        }
        assert!(
            left.iter().all(|n| n == "o"),
            "{a:?}: left {left:?} beside the output"
        );
        let _ = std::fs::remove_dir_all(p.join("o"));
    }
    assert!(
        codes[0] > 0 && codes[2] > 0,
        "both runs and refusals: {codes:?}"
    );
}
