//! Mis-coded and hostile inputs outside sweeps: identification records with a ragged row, a
//! row of a million cells or more rows than the limit (each a located error, exit 2, read as
//! a stream), `identify DATA --synthesize`, steering angles given wheel by wheel to an
//! Ackermann car, an empty `--integrator` item, and `fps` values no video can play.

use crate::common;

use std::io::Write;
use std::path::Path;
use std::process::Output;
use std::time::Duration;

fn wmr(dir: &Path, args: &[&str]) -> Output {
    common::wmr_within(dir, args, Duration::from_secs(60))
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const HEADER: &str = "t,enc_left,enc_right,pwm_left,pwm_right\n";

/// `n` good rows of a record.
fn record(n: usize) -> String {
    let mut s = String::from(HEADER);
    for k in 0..n {
        s.push_str(&format!("{},{k},{k},50,50\n", k as f64 * 0.03));
    }
    s
}

#[test]
fn a_ragged_or_overlong_row_is_located_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Line 12 (the header is line 1) has three cells.
    let mut text = record(10);
    text.push_str("0.3,1,2\n");
    text.push_str(&record(40)[HEADER.len()..]);
    std::fs::write(d.join("ragged.csv"), text).unwrap();
    let o = wmr(d, &["identify", "ragged.csv", "--out", "o", "--no-render"]);
    common::assert_refused(
        &o,
        &[
            "ragged.csv:12:",
            "a ragged row: 3 cells where the header has 5",
        ],
    );
    assert!(!d.join("o").exists());
    // A row of a million cells: refused at its line once it passes the row limit, without
    // the reader holding it whole.
    let mut f = std::fs::File::create(d.join("wide.csv")).unwrap();
    f.write_all(record(3).as_bytes()).unwrap();
    f.write_all("0,".repeat(1_000_000).as_bytes()).unwrap();
    f.write_all(b"0\n").unwrap();
    drop(f);
    let o = wmr(d, &["identify", "wide.csv", "--out", "o", "--no-render"]);
    common::assert_refused(&o, &["wide.csv:5:", "a row longer than 16384 bytes"]);
    assert!(!d.join("o").exists());
}

#[test]
fn a_record_over_the_row_limit_is_refused_at_the_first_row_past_it() {
    let limit = wmr_app::identify::record::MAX_RECORD_SAMPLES;
    assert_eq!(limit, 2_000_000);
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // One row over the limit, written cheaply: whole-number times.
    let mut f = std::io::BufWriter::new(std::fs::File::create(d.join("long.csv")).unwrap());
    f.write_all(HEADER.as_bytes()).unwrap();
    for k in 0..=limit {
        writeln!(f, "{k},0,0,0,0").unwrap();
    }
    drop(f);
    let o = wmr(d, &["identify", "long.csv", "--out", "o", "--no-render"]);
    common::assert_refused(
        &o,
        &[
            &format!("long.csv:{}:", limit + 2),
            "more than 2000000 samples, the limit for a record",
        ],
    );
    assert!(!d.join("o").exists());
}

#[test]
fn data_with_synthesize_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("data.csv"), record(100)).unwrap();
    let o = wmr(
        d,
        &[
            "identify",
            "data.csv",
            "--synthesize",
            "1,2,3,4,5,6",
            "--out",
            "syn.csv",
        ],
    );
    common::assert_refused(&o, &["--synthesize"]);
    assert!(!d.join("syn.csv").exists());
    assert_eq!(
        std::fs::read_to_string(d.join("data.csv")).unwrap(),
        record(100)
    );
}

#[test]
fn an_ackermann_car_takes_no_steering_angle_per_wheel() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let car = |input: &str| {
        format!(
            "[robot]\nkind = \"ackermann\"\nwheel_radius = 0.3\nwheelbase = 1.2\ntrack_width = 0.8\n\
             [sim]\ndt = 0.1\n[[segment]]\nduration = 1.0\n{input}\n"
        )
    };
    for (input, key, line) in [
        (
            "wheel_speeds = [1.0, 1.0]\nsteering_deg = [10, 40]",
            "steering_deg",
            11,
        ),
        ("steering_rate_deg_s = [5, 5]", "steering_rate_deg_s", 10),
    ] {
        std::fs::write(d.join("car.toml"), car(input)).unwrap();
        let o = wmr(d, &["run", "car.toml", "--no-render", "--out", "o"]);
        common::assert_refused(
            &o,
            &[
                &format!("car.toml:{line}:"),
                &format!("key `segment[0].{key}`"),
                "robot kind `ackermann` steers its 2 steerable wheels together",
                "car = [v, steer_deg]",
            ],
        );
        assert!(!d.join("o").exists());
    }
    // Its own input runs.
    std::fs::write(d.join("car.toml"), car("car = [1.0, 10.0]")).unwrap();
    let o = wmr(d, &["run", "car.toml", "--no-render", "--out", "o"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn an_empty_or_unknown_integrator_item_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = |list: &str| {
        wmr(
            d,
            &["run", "--integrator", list, "--no-render", "--out", "o"],
        )
    };
    common::assert_refused(
        &run("euler,,rk4"),
        &["--integrator: item 2 of `euler,,rk4` is empty; give euler, rk4 or exact"],
    );
    common::assert_refused(&run("rk4,"), &["--integrator: item 2 of `rk4,` is empty"]);
    common::assert_refused(
        &run("euler,rk5"),
        &["--integrator: item 2 of `euler,rk5` is `rk5`, not an integrator"],
    );
    common::assert_refused(&run(""), &["--integrator is empty"]);
    assert!(!d.join("o").exists());
    // A good list still runs, one run per integrator.
    let o = wmr(
        d,
        &[
            "run",
            "lecture10-straight",
            "--integrator",
            "euler,rk4",
            "--no-render",
            "--out",
            "o",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn fps_out_of_range_is_a_located_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for fps in ["5e-324", "0.001", "0", "1001", "1e308"] {
        std::fs::write(
            d.join("s.toml"),
            format!(
                "[robot]\nkind = \"differential\"\nwheel_radius = 0.1\nhalf_track = 0.2\n[sim]\ndt = 0.1\n\
                 [[segment]]\nduration = 1.0\nwheel_speeds = [1.0, 1.0]\n[render]\nfps = {fps}\n"
            ),
        )
        .unwrap();
        let o = wmr(d, &["run", "s.toml", "--no-render", "--out", "o"]);
        common::assert_refused(
            &o,
            &[
                "s.toml:11:",
                "key `render.fps`",
                "must be a number of frames per second from 0.01 to 1000",
            ],
        );
        assert!(!d.join("o").exists());
    }
}

#[test]
fn every_accepted_fps_and_speed_give_an_exact_frame_duration() {
    use wmr_app::output::video::VideoTiming;
    // `[render] fps` and `speed` ranges, as the README gives them.
    const FPS_RANGE: (f64, f64) = (0.01, 1000.0);
    const SPEED_RANGE: (f64, f64) = (0.01, 100.0);
    let fps = [
        FPS_RANGE.0,
        0.03,
        0.7,
        1.0,
        23.976,
        24.0,
        25.0,
        29.97,
        30.0,
        59.94,
        60.0,
        333.3,
        999.999,
        FPS_RANGE.1,
    ];
    let speeds = [SPEED_RANGE.0, 0.3, 1.0, 2.5, SPEED_RANGE.1];
    for f in fps {
        for s in speeds {
            let want = 1.0 / f / s;
            let t = VideoTiming::new(want);
            assert!(t.frame_ticks >= 1, "fps {f}, speed {s}: {t:?}");
            let got = t.frame_seconds();
            // Exact where a simple fraction gives it, else to the microsecond.
            assert!(
                (got - want).abs() <= 1e-9 * want || (got - want).abs() <= 0.5e-6,
                "fps {f}, speed {s}: {got} s against {want} s"
            );
        }
    }
}
