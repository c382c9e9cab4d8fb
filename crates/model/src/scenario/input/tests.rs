//! Each input key maps to its own variant and back, two keys give the located error naming
//! both in a fixed order, and each variant is classified (closed loop, duration, gain, wheel
//! limit) as the segment checks expect.

use super::*;
use crate::scenario::Scenario;

const FILE: &str = "case.toml";

/// A valid value for each key: lists hold the kind's position in [`InputKind::ALL`], so a
/// field read into another kind's variant shows.
fn value(kind: InputKind, i: usize) -> String {
    match kind {
        InputKind::Reference => "{ shape = \"circle\", radius = 1, period = 10 }".into(),
        InputKind::Profile => "{ distance = 1, accel = 1, decel = 1, max_speed = 1 }".into(),
        InputKind::Pursuit => {
            "{ waypoints = [[0, 0], [1, 0]], lookahead = 0.3, speed = 0.2, max_angular_speed = 2 }"
                .into()
        }
        InputKind::GoTo => "{ x = 1, y = 1, psi_deg = 90, lookahead = 0.3, speed = 0.2, accel = 0.2, decel = 0.2, max_angular_speed = 2 }".into(),
        InputKind::WheelSpeeds
        | InputKind::MotorRpm
        | InputKind::BodyVelocity
        | InputKind::Unicycle
        | InputKind::Pwm
        | InputKind::Car
        | InputKind::Synchro => format!("[{i}.0, {i}.0]"),
    }
}

/// The variant `kind` must read into, written out without [`Input::kind`].
fn is_variant(kind: InputKind, input: &Input) -> bool {
    use ClosedLoop as C;
    use OpenLoop as O;
    match kind {
        InputKind::WheelSpeeds => matches!(input, Input::Open(O::WheelSpeeds(_))),
        InputKind::MotorRpm => matches!(input, Input::Open(O::MotorRpm(_))),
        InputKind::BodyVelocity => matches!(input, Input::Open(O::BodyVelocity(_))),
        InputKind::Unicycle => matches!(input, Input::Open(O::Unicycle(_))),
        InputKind::Reference => matches!(input, Input::Closed(C::Reference(_))),
        InputKind::Profile => matches!(input, Input::Closed(C::Profile(_))),
        InputKind::Pursuit => matches!(input, Input::Closed(C::Pursuit(_))),
        InputKind::GoTo => matches!(input, Input::Closed(C::GoTo(_))),
        InputKind::Pwm => matches!(input, Input::Open(O::Pwm(_))),
        InputKind::Car => matches!(input, Input::Open(O::Car(_))),
        InputKind::Synchro => matches!(input, Input::Open(O::Synchro(_))),
    }
}

fn table(src: &str) -> SegmentFile {
    toml::from_str(src).unwrap_or_else(|e| panic!("{e}\n{src}"))
}

fn input_of(src: &str, s: &SegmentFile) -> Result<Option<String>, String> {
    let loc = Located { file: FILE, src };
    Input::of(&loc, s, 2, 0..src.len(), false)
        .map(|i| i.map(|i| i.key().to_string()))
        .map_err(|e| e.to_string())
}

#[test]
fn each_key_reads_into_its_own_variant_and_back() {
    for (i, kind) in InputKind::ALL.into_iter().enumerate() {
        let v = value(kind, i);
        let src = format!("duration = 1.0\n{} = {v}\n", kind.key());
        let s = table(&src);
        let loc = Located {
            file: FILE,
            src: &src,
        };
        let input = Input::of(&loc, &s, 1, 0..src.len(), false)
            .unwrap()
            .unwrap_or_else(|| panic!("no input read from {src}"));
        assert!(is_variant(kind, &input), "{src} read as {input:?}");
        assert_eq!(input.kind(), kind);
        assert_eq!(input.key(), kind.key());
        assert_eq!(&src[input.span()], v, "span of {}", kind.key());
        if let Input::Open(o) = input {
            assert_eq!(o.values().get_ref(), &[i as f64; 2], "{}", kind.key());
        }
    }
}

#[test]
fn two_input_keys_name_both_in_a_fixed_order_at_the_second() {
    let kinds = InputKind::ALL;
    for (i, &first) in kinds.iter().enumerate() {
        for (j, &second) in kinds.iter().enumerate().skip(i + 1) {
            // Written in the other order: the message still follows ALL's.
            let src = format!(
                "duration = 1.0\n{} = {}\n{} = {}\n",
                second.key(),
                value(second, j),
                first.key(),
                value(first, i)
            );
            let (a, b) = (first.key(), second.key());
            assert_eq!(
                input_of(&src, &table(&src)).unwrap_err(),
                format!(
                    "{FILE}:2:{}: key `segment[2].{b}`: a segment takes one input, but it has both `{a}` and `{b}`\n    2 | {b} = {}",
                    b.len() + 4,
                    value(second, j)
                )
            );
        }
    }
}

#[test]
fn a_table_without_an_input_is_refused_unless_it_only_steers() {
    let src = "duration = 1.0\nsteering_deg = [10.0]\n";
    let s = table(src);
    assert_eq!(
        input_of(src, &s).unwrap_err(),
        "case.toml:1:1: key `segment[2]`: needs one input: wheel_speeds, motor_rpm, body_velocity, unicycle, reference, profile, pursuit, goto, pwm, car or synchro\n    1 | duration = 1.0"
    );
    let loc = Located { file: FILE, src };
    assert!(
        Input::of(&loc, &s, 2, 0..src.len(), true)
            .unwrap()
            .is_none()
    );
}

#[test]
fn each_variant_is_classified() {
    // (kind, closed loop, needs a duration, takes gain, takes max_wheel_speed)
    let expected = [
        (InputKind::WheelSpeeds, false, true, false, false),
        (InputKind::MotorRpm, false, true, false, false),
        (InputKind::BodyVelocity, false, true, false, false),
        (InputKind::Unicycle, false, true, false, false),
        (InputKind::Reference, true, true, true, true),
        (InputKind::Profile, true, false, false, false),
        (InputKind::Pursuit, true, true, false, true),
        (InputKind::GoTo, true, true, false, true),
        (InputKind::Pwm, false, true, false, false),
        (InputKind::Car, false, true, false, false),
        (InputKind::Synchro, false, true, false, false),
    ];
    assert_eq!(expected.map(|e| e.0), InputKind::ALL);
    for (i, (kind, closed, duration, gain, limit)) in expected.into_iter().enumerate() {
        let src = format!("{} = {}\n", kind.key(), value(kind, i));
        let s = table(&src);
        let loc = Located {
            file: FILE,
            src: &src,
        };
        let input = Input::of(&loc, &s, 1, 0..src.len(), false)
            .unwrap()
            .unwrap();
        let got = (
            input.is_closed_loop(),
            input.needs_duration(),
            input.takes_gain(),
            input.takes_max_wheel_speed(),
        );
        assert_eq!(got, (closed, duration, gain, limit), "{}", kind.key());
    }
}

/// Each key, through the whole scenario check, gives a plan of its own kind.
#[test]
fn each_key_plans_a_segment_of_its_kind() {
    let differential = "kind = \"differential\"\nwheel_radius = 0.1\nhalf_track = 0.25";
    let model =
        "[dynamics.model]\np1 = 0.01\np2 = -3.0\np3 = 0.004\np4 = -0.5\np5 = -4.0\np6 = 0.06\n";
    for kind in InputKind::ALL {
        let (robot, value) = match kind {
            InputKind::Car => (
                "kind = \"ackermann\"\nwheel_radius = 0.3\nwheelbase = 2.5\ntrack_width = 1.5",
                "[1.0, 10.0]".to_string(),
            ),
            InputKind::Synchro => (
                "kind = \"synchro\"\nwheel_radius = 0.05\nwheels = 3\ncenter_distance = 0.18",
                "[0.5, 90.0]".to_string(),
            ),
            InputKind::BodyVelocity => (differential, "[0.1, 0.0, 0.2]".to_string()),
            InputKind::Pwm => (differential, "[50.0, 40.0]".to_string()),
            _ => (differential, value(kind, 1)),
        };
        let src = format!(
            "[robot]\n{robot}\n[sim]\ndt = 0.1\n{model}[[segment]]\nduration = 10.0\n{} = {value}\n",
            kind.key()
        );
        let s = Scenario::parse(&src, FILE, "case").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.simulation.segments[0].input.kind(), kind, "{src}");
    }
}
