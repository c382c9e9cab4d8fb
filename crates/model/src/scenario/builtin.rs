//! Scenarios compiled into the binary, so `wmr run NAME` works from any folder.
//!
//! Only the texts and their names: it must not parse or check them (that is
//! [`super::Scenario::parse`]).

/// One embedded scenario file.
pub struct Builtin {
    pub name: &'static str,
    pub source: &'static str,
}

macro_rules! builtin {
    ($name:literal) => {
        Builtin {
            name: $name,
            source: include_str!(concat!("../../../../scenarios/", $name, ".toml")),
        }
    };
}

/// The scenario `wmr run` uses when given none: the lecture's main animation.
pub const DEFAULT: &str = "lecture10-spiral";

pub const ALL: &[Builtin] = &[
    builtin!("lecture10-spiral"),
    builtin!("lecture10-straight"),
    builtin!("lecture10-one-wheel"),
    builtin!("lecture10-spin"),
    builtin!("lecture10-body-twist"),
    builtin!("firda-two-trajectories"),
    builtin!("mecanum-square"),
    builtin!("omni3-drift"),
    builtin!("lecture10-tracking"),
    builtin!("pucp-profile"),
    builtin!("pucp-pursuit"),
    builtin!("mecanum-figure8"),
    builtin!("diff-waypoints"),
    builtin!("pucp-kinematic-straight"),
    builtin!("pucp-kinematic-circles"),
    builtin!("pucp-greybox"),
    builtin!("car-circle"),
    builtin!("synchro-square"),
    builtin!("swerve-diagonal"),
    builtin!("castor-trailing"),
    builtin!("lecture10-noisy"),
];

pub fn find(name: &str) -> Option<&'static Builtin> {
    ALL.iter().find(|b| b.name == name)
}
