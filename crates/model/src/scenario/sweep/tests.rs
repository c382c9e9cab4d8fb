//! Sweep files: variant order, values, and the errors that name the variant and the key.

use std::path::Path;

use super::*;

fn parse(src: &str) -> Result<Sweep, ScenarioError> {
    Sweep::parse(src, "sweep.toml", Path::new("."))
}

const TWO_KEYS: &str = r#"
scenario = "lecture10-spiral"
[[vary]]
key = "segment[0].wheel_speeds[0]"
values = [0.3, 0.4, 0.5]
[[vary]]
key = "sim.dt"
values = [0.1, 0.05]
"#;

#[test]
fn product_order_is_nested_loops_in_file_order() {
    let s = parse(TWO_KEYS).unwrap();
    assert_eq!(s.count, 6);
    let described: Vec<String> = (0..6).map(|i| s.describe(i)).collect();
    assert_eq!(
        described[0],
        "segment[0].wheel_speeds[0] = 0.3, sim.dt = 0.1"
    );
    assert_eq!(
        described[1],
        "segment[0].wheel_speeds[0] = 0.3, sim.dt = 0.05"
    );
    assert_eq!(
        described[5],
        "segment[0].wheel_speeds[0] = 0.5, sim.dt = 0.05"
    );
    let v3 = s.scenario(3).unwrap();
    assert_eq!(v3.simulation.dt, 0.05);
    assert_eq!(v3.simulation.name, "lecture10-spiral-v0003");
    let base = Scenario::from_path_or_builtin("lecture10-spiral").unwrap();
    // Everything not swept is the base scenario's.
    assert_eq!(v3.simulation.initial_pose, base.simulation.initial_pose);
    assert_eq!(v3.render.stride, base.render.stride);
    assert_eq!(s.metrics.len(), 8);
}

#[test]
fn zip_pairs_values_and_range_is_linspace() {
    let s = parse(
        r#"scenario = "lecture10-spiral"
combine = "zip"
[[vary]]
key = "segment[0].wheel_speeds[0]"
range = { start = 0.1, stop = 0.9, count = 9 }
[[vary]]
key = "segment[0].wheel_speeds[1]"
range = { start = 0.9, stop = 0.1, count = 9 }
[output]
metrics = ["path_length_m", "final_pose"]
"#,
    )
    .unwrap();
    assert_eq!(s.count, 9);
    assert_eq!(
        s.metrics,
        ["final_x_m", "final_y_m", "final_psi_rad", "path_length_m"]
    );
    for i in 0..9 {
        let w = s.scenario(i).unwrap();
        let seg = &w.simulation.segments[0];
        let speeds = match &seg.input {
            crate::kinematics::SegmentInput::WheelSpeeds(w) => w.clone(),
            other => panic!("{other:?}"),
        };
        let a = 0.1 + 0.8 * i as f64 / 8.0;
        assert!((speeds[0] - a).abs() < 1e-15 && (speeds[1] - (1.0 - a)).abs() < 1e-15);
    }
    assert_eq!(
        s.describe(8),
        "segment[0].wheel_speeds[0] = 0.9, segment[0].wheel_speeds[1] = 0.1"
    );
}

#[test]
fn a_bad_value_names_the_variant_the_key_and_the_base_line() {
    let s = parse(TWO_KEYS.replace("0.05]", "-1.0]").as_str()).unwrap();
    assert!(s.scenario(0).is_ok());
    let e = s.scenario(1).unwrap_err();
    assert_eq!(e.file, "builtin:lecture10-spiral");
    assert_eq!(e.key.as_deref(), Some("sim.dt"));
    let base = builtin::find("lecture10-spiral").unwrap().source;
    let line = base.lines().position(|l| l.starts_with("dt =")).unwrap() + 1;
    assert_eq!(e.line, Some(line));
    assert!(
        e.message.starts_with(
            "variant v0001 (segment[0].wheel_speeds[0] = 0.3, sim.dt = -1) of sweep sweep.toml: "
        ),
        "{}",
        e.message
    );
    assert!(e.source_line.as_deref().unwrap().contains("-1.0"), "{e}");
}

#[test]
fn bad_sweep_files_are_refused_at_their_line() {
    let cases: [(&str, &str, &str); 8] = [
        (
            r#"scenario = "lecture10-spiral""#,
            "vary",
            "at least one [[vary]]",
        ),
        (
            r#"scenario = "lecture10-spirl"
[[vary]]
key = "sim.dt"
values = [0.1]"#,
            "scenario",
            "did you mean `lecture10-spiral`?",
        ),
        (
            r#"scenario = "lecture10-spiral"
[[vary]]
key = "sim.dtt"
values = [0.1]"#,
            "vary[0].key",
            "did you mean `dt`?",
        ),
        (
            r#"scenario = "lecture10-spiral"
[[vary]]
key = "segment[1].duration"
values = [0.1]"#,
            "vary[0].key",
            "has 1 entries, numbered from 0: index 1 is out of range",
        ),
        (
            r#"scenario = "lecture10-spiral"
[[vary]]
key = "sim.dt"
values = []"#,
            "vary[0].values",
            "0 values",
        ),
        (
            r#"scenario = "lecture10-spiral"
[[vary]]
key = "sim.dt"
range = { start = 0.1, stop = 1.0, count = 0 }"#,
            "vary[0].range.count",
            "from 1 to",
        ),
        (
            r#"scenario = "lecture10-spiral"
combine = "zip"
[[vary]]
key = "sim.dt"
values = [0.1, 0.2]
[[vary]]
key = "segment[0].duration"
values = [1.0]"#,
            "combine",
            "one length",
        ),
        (
            r#"scenario = "lecture10-spiral"
[[vary]]
key = "sim.dt"
values = [0.1]
[output]
metrics = ["final_pos"]"#,
            "output.metrics",
            "did you mean `final_pose`?",
        ),
    ];
    for (src, key, needle) in cases {
        let e = parse(src).unwrap_err();
        assert_eq!(e.key.as_deref(), Some(key), "{e}");
        assert!(e.to_string().contains(needle), "{e}");
        assert_eq!(e.file, "sweep.toml");
    }
}

#[test]
fn counts_are_bounded_before_anything_is_made() {
    let mut src = String::from("scenario = \"lecture10-spiral\"\n");
    for key in [
        "sim.dt",
        "segment[0].duration",
        "segment[0].wheel_speeds[0]",
        "segment[0].wheel_speeds[1]",
    ] {
        src.push_str(&format!(
            "[[vary]]\nkey = \"{key}\"\nrange = {{ start = 1.0, stop = 2.0, count = 100 }}\n"
        ));
    }
    let e = parse(&src).unwrap_err();
    assert!(
        e.to_string()
            .contains("100 x 100 x 100 x 100 values make over"),
        "{e}"
    );
    let e = parse(&TWO_KEYS.replace("[output]", "").replace(
        "values = [0.1, 0.05]",
        "range = { start = 0.01, stop = 0.1, count = 5000 }\n[output]\nrender = \"plots\"",
    ))
    .unwrap_err();
    assert_eq!(e.key.as_deref(), Some("output.render"), "{e}");
}

#[test]
fn the_hash_follows_the_sweep_text() {
    let a = parse(TWO_KEYS).unwrap();
    let b = parse(TWO_KEYS).unwrap();
    let c = parse(&TWO_KEYS.replace("0.5]", "0.6]")).unwrap();
    assert_eq!(a.sha256, b.sha256);
    assert_ne!(a.sha256, c.sha256);
    assert_eq!(a.sha256.len(), 64);
}

#[test]
fn a_base_file_is_found_beside_the_sweep_file() {
    // A folder of its own (wmr-model has no tempfile): removed again at the end.
    let dir = std::env::temp_dir().join(format!("wmr-model-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = builtin::find("lecture10-straight").unwrap().source;
    std::fs::write(dir.join("base.toml"), base).unwrap();
    let sweep = dir.join("s.toml");
    std::fs::write(
        &sweep,
        "scenario = \"base.toml\"\n[[vary]]\nkey = \"sim.dt\"\nvalues = [0.1, 0.2]\n",
    )
    .unwrap();
    let s = Sweep::from_path(&sweep).unwrap();
    assert!(s.base_source.ends_with("base.toml"));
    assert_eq!(s.scenario(1).unwrap().simulation.dt, 0.2);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_segment_error_names_one_index_the_sweep_key_s() {
    // Issue 29: the error once read "key `segment[1].duration`: variant v0001
    // (segment[0].duration = 10.05)": the message counted segments from 1, the key from 0.
    let s = parse(
        r#"scenario = "lecture10-spiral"
[[vary]]
key = "segment[0].duration"
values = [10.0, 10.05]"#,
    )
    .unwrap();
    assert!(s.scenario(0).is_ok());
    let e = s.scenario(1).unwrap_err();
    assert_eq!(e.key.as_deref(), Some("segment[0].duration"), "{e}");
    let text = e.to_string();
    assert!(
        text.contains("variant v0001 (segment[0].duration = 10.05)"),
        "{text}"
    );
    assert!(!text.contains("segment[1]"), "two numberings: {text}");
    // A key beyond the list stays refused with its key.
    let e = parse(
        r#"scenario = "lecture10-spiral"
[[vary]]
key = "segment[1].duration"
values = [10.0]"#,
    )
    .unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("`segment` has 1 entries, numbered from 0: index 1 is out of range")
            && text.contains("key = \"segment[1].duration\""),
        "{text}"
    );
}
