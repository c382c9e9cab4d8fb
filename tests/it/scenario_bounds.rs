//! Bounded, exact scenario input, through the built binary: giant and deeply nested formulas,
//! arrays of the wrong length, NaN and infinity in every kind of number, names that cannot name
//! a folder, and counts past their limits all exit 2 with the file, line and key, and write
//! nothing.
#![allow(clippy::result_large_err)]

use std::path::Path;
use std::process::{Command, Output};

use wmr_app::scenario::Scenario;

const ROBOT: &str = "[robot]\nkind = \"differential\"\nwheel_radius = 0.2\nhalf_track = 0.5\n";
const SIM: &str = "[sim]\ndt = 0.1\n";
const SEG: &str = "[[segment]]\nduration = 1.0\nwheel_speeds = [0.5, 0.2]\n";
const MODEL: &str =
    "[dynamics]\nmodel = { p1 = 1.0, p2 = -1.0, p3 = 1.0, p4 = 0.0, p5 = -1.0, p6 = 1.0 }\n";

/// A scenario file that must be refused: its text, the line, the key and a piece of the message.
struct Case {
    text: String,
    line: usize,
    key: String,
    fragment: &'static str,
}

fn case(text: String, line: usize, key: &str, fragment: &'static str) -> Case {
    Case {
        text,
        line,
        key: key.to_string(),
        fragment,
    }
}

/// A segment of one second whose input is `body` (its first line is line 9).
fn seg(body: &str) -> String {
    format!("{ROBOT}{SIM}[[segment]]\nduration = 1.0\n{body}\n")
}

/// A good scenario with `[render]` holding `body` (line 11).
fn render(body: &str) -> String {
    format!("{ROBOT}{SIM}{SEG}[render]\n{body}\n")
}

/// A good scenario with `[dynamics]` holding `body` (line 11).
fn dynamics(body: &str) -> String {
    format!("{ROBOT}{SIM}{SEG}[dynamics]\n{body}\n")
}

fn wmr(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wmr"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the wmr binary runs")
}

/// Runs every case through `wmr run`: exit 2, `file:line:col: key `KEY`:`, the fragment, no
/// panic, and no output folder.
fn refused(cases: &[Case]) {
    assert!(!cases.is_empty());
    let tmp = tempfile::tempdir().unwrap();
    for c in cases {
        std::fs::write(tmp.path().join("bad.toml"), &c.text).unwrap();
        let o = wmr(tmp.path(), &["run", "bad.toml", "--no-render"]);
        let err = String::from_utf8_lossy(&o.stderr);
        let short: String = c.text.chars().rev().take(300).collect::<String>();
        let short: String = short.chars().rev().collect();
        assert_eq!(o.status.code(), Some(2), "...{short}\n{err}");
        assert!(
            err.starts_with(&format!("error: bad.toml:{}:", c.line)),
            "line {} expected:\n...{short}\n{err}",
            c.line
        );
        assert!(
            err.contains(&format!(": key `{}`: ", c.key)),
            "key `{}` expected:\n...{short}\n{err}",
            c.key
        );
        assert!(err.contains(c.fragment), "`{}` not in: {err}", c.fragment);
        assert!(
            !err.contains("panicked") && !err.contains("overflow"),
            "{err}"
        );
        assert!(err.len() < 2000, "a short message, not the input: {err}");
        assert!(!tmp.path().join("out").exists(), "wrote out/ for:\n{short}");
    }
}

#[test]
fn giant_and_deeply_nested_formulas_are_refused_before_evalexpr() {
    let terms = vec!["t"; 40_000].join("+");
    let deep = format!("{}t{}", "(".repeat(50_000), ")".repeat(50_000));
    let nested = format!("{}t{}", "(".repeat(65), ")".repeat(65));
    refused(&[
        case(
            seg(&format!("reference = {{ x = \"{terms}\", y = \"t\" }}")),
            9,
            "segment[0].reference.x",
            "at most 4096",
        ),
        case(
            seg(&format!("reference = {{ x = \"{deep}\", y = \"t\" }}")),
            9,
            "segment[0].reference.x",
            "at most 4096",
        ),
        case(
            seg(&format!("reference = {{ x = \"t\", y = \"{nested}\" }}")),
            9,
            "segment[0].reference.y",
            "nests parentheses 65 deep; a formula may nest at most 64",
        ),
        case(
            seg(&format!(
                "reference = {{ x = \"t\", y = \"t\", psi = \"0\", x_dot = \"1\", y_dot = \"1\", psi_dot = \"{terms}\" }}"
            )),
            9,
            "segment[0].reference.psi_dot",
            "characters long",
        ),
        case(
            seg(&format!(
                "reference = {{ x = \"t\", y = \"t\", psi = \"{}sin(t){}\" }}",
                "sin(".repeat(70),
                ")".repeat(70)
            )),
            9,
            "segment[0].reference.psi",
            "at most 64",
        ),
    ]);
}

#[test]
#[rustfmt::skip] // one case a line
fn fixed_length_arrays_must_have_exactly_their_length() {
    let pwm = |v: &str| format!("{}{MODEL}", seg(&format!("pwm = {v}")));
    let circle = |extra: &str| {
        seg(&format!(
            "reference = {{ shape = \"circle\", radius = 1.0, period = 10.0{extra} }}"
        ))
    };
    let line = |extra: &str| seg(&format!("reference = {{ shape = \"line\"{extra} }}"));
    let poly = |pts: &str| {
        seg(&format!(
            "reference = {{ shape = \"polyline\", points = {pts}, speed = 1.0 }}"
        ))
    };
    let pursuit = |wps: &str| {
        seg(&format!(
            "pursuit = {{ waypoints = {wps}, lookahead = 0.5, speed = 0.5, max_angular_speed = 1.0 }}"
        ))
    };
    let r = "segment[0].reference";
    refused(&[
        case(seg("body_velocity = [0.1, 0, 0, 5]"), 9, "segment[0].body_velocity", "expected 3 numbers [u, v, r], got 4"),
        case(seg("body_velocity = [0.1, 0]"), 9, "segment[0].body_velocity", "expected 3 numbers [u, v, r], got 2"),
        case(seg("body_velocity = []"), 9, "segment[0].body_velocity", "got 0"),
        case(seg("unicycle = [0.1, 0, 0]"), 9, "segment[0].unicycle", "expected 2 numbers [v, omega], got 3"),
        case(seg("unicycle = [0.1]"), 9, "segment[0].unicycle", "expected 2 numbers [v, omega], got 1"),
        case(pwm("[50, 50, 50]"), 9, "segment[0].pwm", "expected 2 numbers [left, right] in percent, got 3"),
        case(pwm("[50]"), 9, "segment[0].pwm", "expected 2 numbers [left, right] in percent, got 1"),
        case(seg("wheel_speeds = [1, 1, 1]"), 9, "segment[0].wheel_speeds", "has 2 wheels (left, right), but 3"),
        case(seg("wheel_speeds = [1]"), 9, "segment[0].wheel_speeds", "has 2 wheels (left, right), but 1"),
        case(seg("motor_rpm = [1, 1, 1, 1]"), 9, "segment[0].motor_rpm", "has 2 wheels (left, right), but 4"),
        case(circle(", center = [0, 0, 0]"), 9, &format!("{r}.center"), "expected 2 numbers [x, y], got 3"),
        case(circle(", center = [0]"), 9, &format!("{r}.center"), "expected 2 numbers [x, y], got 1"),
        case(line(", start = [0, 0, 1], velocity = [1, 0]"), 9, &format!("{r}.start"), "expected 2 numbers [x, y], got 3"),
        case(line(", velocity = [1, 0, 0]"), 9, &format!("{r}.velocity"), "expected 2 numbers [vx, vy], got 3"),
        case(line(", velocity = [1]"), 9, &format!("{r}.velocity"), "expected 2 numbers [vx, vy], got 1"),
        case(poly("[[0, 0], [1, 0, 3]]"), 9, &format!("{r}.points[1]"), "expected 2 numbers [x, y], got 3"),
        case(poly("[[0], [1, 0]]"), 9, &format!("{r}.points[0]"), "expected 2 numbers [x, y], got 1"),
        case(pursuit("[[0, 0], [1, 0], [2, 0, 0]]"), 9, "segment[0].pursuit.waypoints[2]", "expected 2 numbers [x, y], got 3"),
        case(pursuit("[[0, 0], []]"), 9, "segment[0].pursuit.waypoints[1]", "got 0"),
        case(format!("{}gain = [1, 1, 1, 1]\n", circle("")), 10, "segment[0].gain", "expected 3 numbers [k_x, k_y, k_psi], got 4"),
        case(format!("{}gain = [1, 1]\n", circle("")), 10, "segment[0].gain", "expected 3 numbers [k_x, k_y, k_psi], got 2"),
        case(render("size = [200, 200, 3]"), 11, "render.size", "expected 2 numbers [width, height] in px, got 3"),
        case(render("size = [200]"), 11, "render.size", "got 1"),
        case(render("plot_size = [200, 200, 3]"), 11, "render.plot_size", "expected 2 numbers"),
        case(render("axis = [0, 1, 0, 1, 5]"), 11, "render.axis", "expected 4 numbers [xmin, xmax, ymin, ymax], got 5"),
        case(render("axis = [0, 1, 0]"), 11, "render.axis", "got 3"),
    ]);
}

#[test]
#[rustfmt::skip] // one case a line
fn nan_and_infinity_are_refused_with_their_key() {
    let robot = |body: &str| format!("[robot]\n{body}\n{SIM}{SEG}");
    let custom = |w: &str| {
        robot(&format!(
            "kind = \"custom\"\n[[robot.wheel]]\nradius = 0.1\nx = 0.0\ny = 0.2\n[[robot.wheel]]\nradius = 0.1\nx = 0.0\ny = -0.2\n{w}"
        ))
    };
    let sim = |body: &str| format!("{ROBOT}[sim]\ndt = 0.1\n{body}\n{SEG}");
    refused(&[
        case(robot("kind = \"differential\"\nwheel_radius = nan\nhalf_track = 0.5"), 3, "robot.wheel_radius", "positive, finite"),
        case(robot("kind = \"differential\"\nwheel_radius = 0.2\nhalf_track = inf"), 4, "robot.half_track", "positive, finite"),
        case(robot("kind = \"differential\"\nwheel_radius = 0.2\ntrack_width = -inf"), 4, "robot.track_width", "positive, finite"),
        case(robot("kind = \"differential\"\nwheel_radius = 0.2\nhalf_track = 0.5\ngear_ratio = nan"), 5, "robot.gear_ratio", "positive, finite"),
        case(robot("kind = \"omni3\"\nwheel_radius = 0.1\ncenter_distance = 0.2\nfirst_wheel_angle_deg = inf"), 5, "robot.first_wheel_angle_deg", "finite"),
        case(custom("mount_angle_deg = nan"), 11, "robot.wheel[1].mount_angle_deg", "finite"),
        case(custom("roller_angle_deg = inf"), 11, "robot.wheel[1].roller_angle_deg", "finite"),
        case(robot("kind = \"custom\"\n[[robot.wheel]]\nradius = 0.1\nx = nan\ny = 0.0"), 5, "robot.wheel[0].x", "finite"),
        case(format!("{ROBOT}[sim]\ndt = inf\n{SEG}"), 6, "sim.dt", "positive, finite"),
        case(sim("initial_pose = { x = nan }"), 7, "sim.initial_pose.x", "finite"),
        case(sim("initial_pose = { x = 0.0, y = -inf }"), 7, "sim.initial_pose.y", "finite"),
        case(sim("initial_pose = { psi_deg = inf }"), 7, "sim.initial_pose.psi_deg", "finite"),
        case(format!("{ROBOT}{SIM}[[segment]]\nduration = nan\nwheel_speeds = [1, 1]\n"), 8, "segment[0].duration", "positive, finite"),
        case(format!("{ROBOT}{SIM}[[segment]]\nduration = inf\nwheel_speeds = [1, 1]\n"), 8, "segment[0].duration", "positive, finite"),
        case(seg("wheel_speeds = [nan, 1]"), 9, "segment[0].wheel_speeds", "finite (got NaN)"),
        case(seg("motor_rpm = [1, inf]"), 9, "segment[0].motor_rpm", "finite (got inf)"),
        case(seg("body_velocity = [0.1, 0, nan]"), 9, "segment[0].body_velocity", "finite (got NaN)"),
        case(seg("unicycle = [inf, 0]"), 9, "segment[0].unicycle", "finite (got inf)"),
        case(format!("{}{MODEL}", seg("pwm = [nan, 0]")), 9, "segment[0].pwm", "finite (got NaN)"),
        case(format!("{}{MODEL}", seg("pwm = [150, 0]")), 9, "segment[0].pwm", "-100 to 100"),
        case(render("axis = [nan, 1, 0, 1]"), 11, "render.axis", "must be finite"),
        case(render("body = { length = inf, width = 0.2 }"), 11, "render.body.length", "positive, finite"),
        case(render("body = { length = 0.4, width = nan }"), 11, "render.body.width", "positive, finite"),
    ]);
}

#[test]
#[rustfmt::skip] // one case a line
fn nan_and_infinity_in_navigation_inputs() {
    let r = "segment[0].reference";
    let refr = |body: &str| seg(&format!("reference = {{ {body} }}"));
    let prof = |body: &str| seg(&format!("profile = {{ {body} }}"));
    let pur = |body: &str| seg(&format!("pursuit = {{ waypoints = [[0, 0], [2, 0]], {body} }}"));
    let goto = |body: &str| seg(&format!("goto = {{ lookahead = 0.5, speed = 0.5, accel = 1.0, decel = 1.0, max_angular_speed = 1.0, {body} }}"));
    let pp = "lookahead = 0.5, speed = 0.5, max_angular_speed = 1.0";
    let k = |f: &str| format!("{r}.{f}");
    refused(&[
        case(refr("shape = \"circle\", center = [nan, 0], radius = 1, period = 10"), 9, &k("center"), "finite (got NaN)"),
        case(refr("shape = \"circle\", radius = inf, period = 10"), 9, &k("radius"), "positive and finite"),
        case(refr("shape = \"circle\", radius = 1, period = nan"), 9, &k("period"), "positive and finite"),
        case(refr("shape = \"circle\", radius = 1, period = 10, start_angle_deg = inf"), 9, &k("start_angle_deg"), "finite"),
        case(refr("shape = \"line\", start = [inf, 0], velocity = [1, 0]"), 9, &k("start"), "finite (got inf)"),
        case(refr("shape = \"line\", velocity = [0, nan]"), 9, &k("velocity"), "finite (got NaN)"),
        case(refr("shape = \"line\", start = [1e308, 0], velocity = [1e308, 0]"), 9, r, "not finite"),
        case(refr("shape = \"figure8\", center = [0, -inf], size = 1, period = 10"), 9, &k("center"), "finite"),
        case(refr("shape = \"figure8\", size = nan, period = 10"), 9, &k("size"), "positive and finite"),
        case(refr("shape = \"figure8\", size = 1, period = inf"), 9, &k("period"), "positive and finite"),
        case(refr("shape = \"polyline\", points = [[0, 0], [1, nan]], speed = 1"), 9, &k("points[1]"), "finite (got NaN)"),
        case(refr("shape = \"polyline\", points = [[0, 0], [1, 1]], speed = inf"), 9, &k("speed"), "positive and finite"),
        case(refr("shape = \"circle\", radius = 1, period = 10, velocity = [nan, 0]"), 9, &k("velocity"), "does not apply to shape `circle`"),
        case(refr("x = \"t\", y = \"t\", radius = nan"), 9, &k("radius"), "applies only with a `shape`"),
        case(format!("{}gain = [nan, 0, 0]\n", refr("x = \"t\", y = \"t\"")), 10, "segment[0].gain", "finite (got NaN)"),
        case(format!("{}max_wheel_speed = inf\n", refr("x = \"t\", y = \"t\"")), 10, "segment[0].max_wheel_speed", "positive and finite"),
        case(prof("distance = nan, accel = 1, decel = 1, max_speed = 1"), 9, "segment[0].profile.distance", "finite"),
        case(prof("rotation_deg = inf, accel = 1, decel = 1, max_speed = 1"), 9, "segment[0].profile.rotation_deg", "finite"),
        case(prof("rotation_rad = -inf, accel = 1, decel = 1, max_speed = 1"), 9, "segment[0].profile.rotation_rad", "finite"),
        case(prof("distance = 1, accel = nan, decel = 1, max_speed = 1"), 9, "segment[0].profile.accel", "positive and finite"),
        case(prof("distance = 1, accel = 1, decel = inf, max_speed = 1"), 9, "segment[0].profile.decel", "positive and finite"),
        case(prof("distance = 1, accel = 1, decel = 1, max_speed = nan"), 9, "segment[0].profile.max_speed", "positive and finite"),
        case(seg(&format!("pursuit = {{ waypoints = [[0, 0], [inf, 0]], {pp} }}")), 9, "segment[0].pursuit.waypoints[1]", "finite (got inf)"),
        case(pur("lookahead = nan, speed = 0.5, max_angular_speed = 1.0"), 9, "segment[0].pursuit.lookahead", "lookahead"),
        case(pur("lookahead = 0.5, speed = inf, max_angular_speed = 1.0"), 9, "segment[0].pursuit.speed", "speed"),
        case(pur("lookahead = 0.5, speed = 0.5, max_angular_speed = nan"), 9, "segment[0].pursuit.max_angular_speed", "angular"),
        case(pur(&format!("{pp}, goal_radius = inf")), 9, "segment[0].pursuit.goal_radius", "finite"),
        case(pur(&format!("{pp}, accel = nan, decel = 1")), 9, "segment[0].pursuit.accel", "positive and finite"),
        case(pur(&format!("{pp}, accel = 1, decel = inf")), 9, "segment[0].pursuit.decel", "positive and finite"),
        case(goto("x = inf, y = 0, psi_deg = 0"), 9, "segment[0].goto.x", "finite (got inf)"),
        case(goto("x = 0, y = nan, psi_deg = 0"), 9, "segment[0].goto.y", "finite (got NaN)"),
        case(goto("x = 0, y = 0, psi_deg = -inf"), 9, "segment[0].goto.psi_deg", "finite"),
        case(goto("x = 1, y = 0, psi_deg = 0, goal_radius = nan"), 9, "segment[0].goto.goal_radius", "finite"),
        case(seg("goto = { x = 1, y = 0, psi_deg = 0, lookahead = inf, speed = 0.5, accel = 1.0, decel = 1.0, max_angular_speed = 1.0 }"), 9, "segment[0].goto.lookahead", "positive and finite"),
    ]);
}

#[test]
#[rustfmt::skip] // one case a line
fn nan_and_infinity_in_dynamics() {
    let sizing = |v: &str, key: &str| {
        let keys = ["body_mass", "wheel_mass", "rolling_coefficient", "speed_to_reach", "time_to_reach"];
        let body: Vec<String> = keys
            .iter()
            .map(|k| format!("{k} = {}", if *k == key { v } else { "1.0" }))
            .collect();
        dynamics(&body.join("\n"))
    };
    let model = |p5: &str, w0: &str| {
        dynamics(&format!(
            "model = {{ p1 = 1.0, p2 = -1.0, p3 = 1.0, p4 = 0.0, p5 = {p5}, p6 = 1.0, w0 = {w0} }}"
        ))
    };
    refused(&[
        case(sizing("nan", "body_mass"), 11, "dynamics.body_mass", "positive, finite"),
        case(sizing("inf", "wheel_mass"), 12, "dynamics.wheel_mass", "positive, finite"),
        case(sizing("nan", "rolling_coefficient"), 13, "dynamics.rolling_coefficient", "finite"),
        case(sizing("inf", "speed_to_reach"), 14, "dynamics.speed_to_reach", "positive, finite"),
        case(sizing("nan", "time_to_reach"), 15, "dynamics.time_to_reach", "positive, finite"),
        case(format!("{}wheel_radius = inf", sizing("1.0", "")), 16, "dynamics.wheel_radius", "positive, finite"),
        case(model("inf", "0.0"), 11, "dynamics.model.p5", "finite (got inf)"),
        case(model("-1.0", "nan"), 11, "dynamics.model.w0", "finite (got NaN)"),
    ]);
}

#[test]
fn names_that_cannot_name_a_folder() {
    let named = |n: &str| format!("name = \"{n}\"\n{ROBOT}{SIM}{SEG}");
    let long = "a".repeat(101);
    let cases: Vec<Case> = [
        "a\\nb",
        "a\\u0000b",
        "a/b",
        "a\\\\b",
        "",
        &long,
        ".hidden",
        "..",
        "with space",
        "tab\\there",
        "bell\\u0007",
        "caf\\u00e9",
    ]
    .iter()
    .map(|n| case(named(n), 1, "name", "cannot name the output folder"))
    .collect();
    refused(&cases);
}

#[test]
#[rustfmt::skip] // one case a line
fn counts_past_their_limits() {
    let steps = |dt: &str, d: &str| {
        format!("{ROBOT}[sim]\ndt = {dt}\n[[segment]]\nduration = {d}\nwheel_speeds = [1, 1]\n")
    };
    let wheels: String = (0..17)
        .map(|i| format!("[[robot.wheel]]\nradius = 0.1\nx = {i}.0\ny = 0.0\n"))
        .collect();
    refused(&[
        case(steps("1e-9", "1e6"), 8, "segment[0].duration", "over the limit of 5000000"),
        case(steps("1e-320", "1.0"), 8, "segment[0].duration", "over the limit of 5000000"),
        case(steps("0.1", "1e300"), 8, "segment[0].duration", "over the limit of 5000000"),
        case(
            format!("{}[[segment]]\nduration = 3000.0\nwheel_speeds = [1, 1]\n", steps("0.001", "3000.0")),
            11,
            "segment[1].duration",
            "over the limit of 5000000",
        ),
        case(render("stride = 0"), 11, "render.stride", "at least 1 and at most 5000000"),
        case(render("stride = 5000001"), 11, "render.stride", "at least 1 and at most 5000000"),
        case(render("stride = 9223372036854775807"), 11, "render.stride", "at least 1 and at most 5000000"),
        case(render("size = [8193, 800]"), 11, "render.size", "16 to 8192 px"),
        case(render("plot_size = [0, 0]"), 11, "render.plot_size", "16 to 8192 px"),
        case(render("title = \"two\\nlines\""), 11, "render.title", "one line"),
        case(render(&format!("title = \"{}\"", "t".repeat(201))), 11, "render.title", "at most 200"),
        case(format!("[robot]\nkind = \"custom\"\n{wheels}{SIM}{SEG}"), 3, "robot.wheel", "at most 16 wheels, but 17"),
        case(
            format!("[robot]\nkind = \"custom\"\n[[robot.wheel]]\nname = \"a\\nb\"\nradius = 0.1\nx = 0.0\ny = 0.0\n{SIM}{SEG}"),
            4,
            "robot.wheel[0].name",
            "without control characters",
        ),
    ]);
}

/// The limits themselves are accepted.
#[test]
fn values_at_the_limits_are_accepted() {
    let parse = |src: String| {
        Scenario::parse(&src, "ok.toml", "ok").unwrap_or_else(|e| panic!("refused: {e}"))
    };
    let long = format!("{}1", "1+".repeat(2047));
    assert_eq!(long.len(), 4095);
    let nested = format!("{}t{}", "(".repeat(64), ")".repeat(64));
    parse(seg(&format!(
        "reference = {{ x = \"{long}\", y = \"{nested}\" }}"
    )));
    parse(format!("name = \"{}\"\n{ROBOT}{SIM}{SEG}", "a".repeat(100)));
    parse(format!("name = \"run-1_b.v2\"\n{ROBOT}{SIM}{SEG}"));
    parse(render(&format!(
        "stride = 5000000\nsize = [16, 8192]\ntitle = \"{}\"",
        "t".repeat(200)
    )));
    parse(format!("{}{MODEL}", seg("pwm = [-100, 100]")));
    let wheels: String = (0..16)
        .map(|i| format!("[[robot.wheel]]\nradius = 0.1\nx = {i}.0\ny = 0.0\n"))
        .collect();
    let s = parse(format!(
        "[robot]\nkind = \"custom\"\n{wheels}{SIM}[[segment]]\nduration = 1.0\nbody_velocity = [0.1, 0, 0]\n"
    ));
    assert_eq!(s.simulation.robot.wheel_count(), 16);
}
