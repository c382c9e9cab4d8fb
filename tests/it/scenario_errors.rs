//! Every class of bad scenario input gives a located, named, clear error (never a panic).
#![allow(clippy::result_large_err)]

use wmr_app::scenario::{Scenario, ScenarioError};

const GOOD_ROBOT: &str = "[robot]\nkind = \"differential\"\nwheel_radius = 0.2\nhalf_track = 0.5\n";
const GOOD_SIM: &str = "[sim]\ndt = 0.1\n";
const GOOD_SEG: &str = "[[segment]]\nduration = 1.0\nwheel_speeds = [0.5, 0.2]\n";

fn parse(src: &str) -> Result<Scenario, ScenarioError> {
    Scenario::parse(src, "case.toml", "case")
}

fn err(src: &str) -> ScenarioError {
    match parse(src) {
        Ok(_) => panic!("accepted:\n{src}"),
        Err(e) => e,
    }
}

/// Asserts the error's line, key and a fragment of its message.
fn expect(src: &str, line: Option<usize>, key: &str, fragment: &str) {
    let e = err(src);
    assert_eq!(e.line, line, "line of: {e}");
    assert_eq!(e.key.as_deref(), Some(key), "key of: {e}");
    assert!(e.message.contains(fragment), "`{fragment}` not in: {e}");
    assert!(e.to_string().starts_with("case.toml"), "{e}");
}

#[test]
fn the_good_case_parses() {
    let s = parse(&format!("name = \"ok\"\n{GOOD_ROBOT}{GOOD_SIM}{GOOD_SEG}")).unwrap();
    assert_eq!(s.simulation.total_steps(), 10);
}

#[test]
fn toml_syntax_error_has_line_and_column() {
    let e = err("name = \"x\"\n[robot\nkind = 1\n");
    assert_eq!((e.line, e.column), (Some(2), Some(7)), "{e}");
    let e = err("name = \"x\"\n[robot]\nkind = \"differential\"\nwheel_radius = = 3\n");
    assert_eq!(e.line, Some(4), "{e}");
}

#[test]
fn unknown_key_names_the_closest_valid_one() {
    let src = format!(
        "[robot]\nkind = \"differential\"\nwheel_radus = 0.2\nhalf_track = 0.5\n{GOOD_SIM}{GOOD_SEG}"
    );
    expect(&src, Some(3), "wheel_radus", "did you mean `wheel_radius`");
    let src = format!("{GOOD_ROBOT}[sim]\ndt = 0.1\nintegrater = \"rk4\"\n{GOOD_SEG}");
    expect(&src, Some(7), "integrater", "did you mean `integrator`");
    // An unknown value names the closest one too.
    let e = err(&format!(
        "[robot]\nkind = \"diferential\"\n{GOOD_SIM}{GOOD_SEG}"
    ));
    assert!(e.message.contains("did you mean `differential`"), "{e}");
    assert_eq!(e.line, Some(2));
}

#[test]
fn missing_robot_and_missing_segments() {
    let e = err(&format!("{GOOD_SIM}{GOOD_SEG}"));
    assert_eq!(e.key.as_deref(), Some("robot"), "{e}");
    assert!(e.message.contains("missing"), "{e}");
    expect(
        &format!("{GOOD_ROBOT}{GOOD_SIM}"),
        None,
        "segment",
        "at least one [[segment]]",
    );
    // Every input kind the parser takes, as the "needs one input" error lists them.
    let e = err(&format!("{GOOD_ROBOT}{GOOD_SIM}"));
    for kind in [
        "wheel_speeds",
        "motor_rpm",
        "body_velocity",
        "unicycle",
        "reference",
        "profile",
        "pursuit",
        "goto",
        "pwm",
        "car",
        "synchro",
    ] {
        assert!(e.message.contains(kind), "`{kind}` not in: {e}");
    }
    expect(
        &format!("{GOOD_ROBOT}{GOOD_SIM}[[segment]]\nduration = 1.0\n"),
        Some(7),
        "segment[0]",
        "needs one input",
    );
}

#[test]
fn wrong_wheel_count_for_the_preset() {
    let src = format!(
        "{GOOD_ROBOT}{GOOD_SIM}[[segment]]\nduration = 1.0\nwheel_speeds = [1.0, 2.0, 3.0]\n"
    );
    expect(
        &src,
        Some(9),
        "segment[0].wheel_speeds",
        "has 2 wheels (left, right), but 3",
    );
    let src = format!(
        "[robot]\nkind = \"mecanum\"\nwheel_radius = 0.05\nhalf_track = 0.2\nhalf_wheelbase = 0.2\n{GOOD_SIM}[[segment]]\nduration = 1.0\nmotor_rpm = [1.0, 2.0]\n"
    );
    expect(&src, Some(10), "segment[0].motor_rpm", "has 4 wheels");
}

#[test]
fn non_positive_or_non_finite_numbers() {
    let with_radius = |v: &str| {
        format!(
            "[robot]\nkind = \"differential\"\nwheel_radius = {v}\nhalf_track = 0.5\n{GOOD_SIM}{GOOD_SEG}"
        )
    };
    for v in ["0.0", "-0.2", "nan", "inf"] {
        expect(
            &with_radius(v),
            Some(3),
            "robot.wheel_radius",
            "positive, finite",
        );
    }
    for v in ["0.0", "-0.1", "nan"] {
        expect(
            &format!("{GOOD_ROBOT}[sim]\ndt = {v}\n{GOOD_SEG}"),
            Some(6),
            "sim.dt",
            "positive, finite",
        );
    }
    expect(
        &format!("{GOOD_ROBOT}{GOOD_SIM}[[segment]]\nduration = -1.0\nwheel_speeds = [1.0, 1.0]\n"),
        Some(8),
        "segment[0].duration",
        "positive",
    );
    expect(
        &format!("{GOOD_ROBOT}{GOOD_SIM}[[segment]]\nduration = 1.0\nwheel_speeds = [nan, 1.0]\n"),
        Some(9),
        "segment[0].wheel_speeds",
        "finite",
    );
}

#[test]
fn duration_that_is_not_whole_steps_names_the_nearest_valid_value() {
    let src =
        format!("{GOOD_ROBOT}{GOOD_SIM}[[segment]]\nduration = 10.04\nwheel_speeds = [1.0, 1.0]\n");
    expect(
        &src,
        Some(8),
        "segment[0].duration",
        "nearest valid duration is 10 s",
    );
    let src =
        format!("{GOOD_ROBOT}{GOOD_SIM}[[segment]]\nduration = 0.26\nwheel_speeds = [1.0, 1.0]\n");
    expect(
        &src,
        Some(8),
        "segment[0].duration",
        "nearest valid duration is 0.3 s",
    );
    // Shorter than one step.
    let src =
        format!("{GOOD_ROBOT}{GOOD_SIM}[[segment]]\nduration = 0.01\nwheel_speeds = [1.0, 1.0]\n");
    expect(
        &src,
        Some(8),
        "segment[0].duration",
        "nearest valid duration is 0.1 s",
    );
}

#[test]
fn custom_robot_with_no_wheels_has_rank_zero() {
    let src = format!("[robot]\nkind = \"custom\"\nwheel = []\n{GOOD_SIM}{GOOD_SEG}");
    expect(&src, Some(3), "robot.wheel", "rank 0");
    let src = format!("[robot]\nkind = \"custom\"\n{GOOD_SIM}{GOOD_SEG}");
    expect(&src, Some(1), "robot.wheel", "rank 0");
    let src = format!(
        "[robot]\nkind = \"custom\"\n[[robot.wheel]]\nradius = 0.1\nx = 0.0\ny = 0.0\nroller_angle_deg = 90.0\n{GOOD_SIM}{GOOD_SEG}"
    );
    expect(
        &src,
        Some(7),
        "robot.wheel[0].roller_angle_deg",
        "tan(phi) infinite",
    );
}

#[test]
fn too_many_steps_is_refused() {
    let src = format!(
        "{GOOD_ROBOT}[sim]\ndt = 1e-6\n[[segment]]\nduration = 100.0\nwheel_speeds = [1.0, 1.0]\n"
    );
    expect(
        &src,
        Some(8),
        "segment[0].duration",
        "over the limit of 5000000",
    );
}

#[test]
fn keys_that_do_not_apply_and_conflicting_keys() {
    let src = format!(
        "[robot]\nkind = \"omni3\"\nwheel_radius = 0.05\ncenter_distance = 0.2\nhalf_track = 0.1\n{GOOD_SIM}[[segment]]\nduration = 1.0\nwheel_speeds = [1.0, 1.0, 1.0]\n"
    );
    expect(
        &src,
        Some(5),
        "robot.half_track",
        "does not apply to robot kind `omni3`",
    );
    let src = format!(
        "[robot]\nkind = \"differential\"\nwheel_radius = 0.2\nhalf_track = 0.5\ntrack_width = 1.0\n{GOOD_SIM}{GOOD_SEG}"
    );
    expect(
        &src,
        Some(5),
        "robot.track_width",
        "either `half_track` or `track_width`",
    );
    let src = format!("[robot]\nkind = \"differential\"\nwheel_radius = 0.2\n{GOOD_SIM}{GOOD_SEG}");
    expect(&src, Some(1), "robot.half_track", "needs `half_track`");
    let src = format!(
        "{GOOD_ROBOT}{GOOD_SIM}[[segment]]\nduration = 1.0\nwheel_speeds = [1.0, 1.0]\nunicycle = [1.0, 0.0]\n"
    );
    expect(&src, Some(10), "segment[0].unicycle", "takes one input");
}

#[test]
fn infeasible_twists_and_wheel_inputs_on_wheelless_robots() {
    let src = format!(
        "{GOOD_ROBOT}{GOOD_SIM}[[segment]]\nduration = 1.0\nbody_velocity = [0.1, 0.2, 0.0]\n"
    );
    expect(
        &src,
        Some(9),
        "segment[0].body_velocity",
        "cannot move sideways",
    );
    let src = format!(
        "[robot]\nkind = \"unicycle\"\n{GOOD_SIM}[[segment]]\nduration = 1.0\nwheel_speeds = [1.0, 1.0]\n"
    );
    expect(
        &src,
        Some(7),
        "segment[0].wheel_speeds",
        "has no wheels; drive it with `unicycle",
    );
    // A mecanum robot can strafe.
    let src = format!(
        "[robot]\nkind = \"mecanum\"\nwheel_radius = 0.05\ntrack_width = 0.3\nwheelbase = 0.4\n{GOOD_SIM}[[segment]]\nduration = 1.0\nbody_velocity = [0.0, 0.2, 0.1]\n"
    );
    assert!(parse(&src).is_ok());
}

#[test]
fn output_name_must_be_a_plain_folder_name() {
    for bad in [
        "../up",
        "a/b",
        "",
        ".hidden",
        "a\\nb",
        "a b",
        "a\\u0000b",
        "x\\\\y",
    ] {
        let src = format!("name = \"{bad}\"\n{GOOD_ROBOT}{GOOD_SIM}{GOOD_SEG}");
        expect(&src, Some(1), "name", "cannot name the output folder");
    }
}

#[test]
fn wrong_types_name_the_key() {
    let src = format!(
        "[robot]\nkind = \"differential\"\nwheel_radius = \"big\"\nhalf_track = 0.5\n{GOOD_SIM}{GOOD_SEG}"
    );
    expect(&src, Some(3), "wheel_radius", "invalid type");
}

#[test]
fn render_table_is_checked() {
    let with = |render: &str| format!("{GOOD_ROBOT}{GOOD_SIM}{GOOD_SEG}[render]\n{render}\n");
    expect(
        &with("size = [8, 800]"),
        Some(11),
        "render.size",
        "16 to 8192 px",
    );
    expect(&with("stride = 0"), Some(11), "render.stride", "at least 1");
    expect(
        &with("axis = [3.0, -1.0, -1.0, 3.0]"),
        Some(11),
        "render.axis",
        "xmin < xmax",
    );
    expect(
        &with("body_color = \"chartreuse\""),
        Some(11),
        "render.body_color",
        "not a MATLAB colour",
    );
    expect(
        &with("body = { length = 0.0, width = 0.2 }"),
        Some(11),
        "render.body.length",
        "positive",
    );
    let e = err(&with("strid = 5"));
    assert!(e.message.contains("did you mean `stride`"), "{e}");
    let s = parse(&with(
        "size = [801, 600]\nstride = 5\nbody_color = \"m\"\ntitle = \"t = {t} s\"",
    ))
    .unwrap();
    assert_eq!(
        (s.render.width, s.render.height, s.render.stride),
        (801, 600, 5)
    );
    assert_eq!(s.render.body_color, [1.0, 0.0, 1.0, 1.0]);
}

#[test]
fn the_renderer_key_takes_auto_gpu_or_cpu_and_names_a_bad_value() {
    use wmr_app::scenario::RendererChoice;
    for (v, want) in [
        ("auto", RendererChoice::Auto),
        ("gpu", RendererChoice::Gpu),
        ("cpu", RendererChoice::Cpu),
    ] {
        let s = parse(&format!(
            "{GOOD_ROBOT}{GOOD_SIM}{GOOD_SEG}[render]\nrenderer = \"{v}\"\n"
        ))
        .unwrap();
        assert_eq!(s.render.renderer, want);
    }
    let s = parse(&format!("{GOOD_ROBOT}{GOOD_SIM}{GOOD_SEG}")).unwrap();
    assert_eq!(s.render.renderer, RendererChoice::Auto);
    let e = err(&format!(
        "{GOOD_ROBOT}{GOOD_SIM}{GOOD_SEG}[render]\nrenderer = \"vulkan\"\n"
    ));
    assert_eq!(e.line, Some(11), "{e}");
    assert!(e.to_string().contains("vulkan"), "{e}");
    assert!(e.to_string().contains("renderer"), "{e}");
}

/// The robot kinds the parser names when it refuses one (`(valid: a, b, ...)`).
fn parser_kinds() -> Vec<String> {
    let e = err(&format!(
        "[robot]\nkind = \"zzzzzzzzzzzz\"\n{GOOD_SIM}{GOOD_SEG}"
    ));
    let list = e
        .message
        .split("(valid: ")
        .nth(1)
        .and_then(|l| l.split(')').next())
        .unwrap_or_else(|| panic!("no list of kinds in: {e}"));
    list.split(',').map(|k| k.trim().to_string()).collect()
}

#[test]
fn the_readme_example_lists_every_robot_kind_the_parser_takes() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let line = readme
        .lines()
        .find(|l| l.starts_with("kind = \"differential\"") && l.contains('#'))
        .expect("the Scenario files example's kind line");
    let comment = line.split('#').nth(1).unwrap();
    let mut listed: Vec<String> = comment.split('|').map(|k| k.trim().to_string()).collect();
    let mut parsed = parser_kinds();
    assert!(parsed.len() >= 11, "{parsed:?}");
    listed.sort();
    parsed.sort();
    assert_eq!(listed, parsed, "README: {line}");
}
