//! Scenario errors that point at a file, a line and a key: `located`'s error, built from TOML
//! and serde errors with the closest valid key or value named when the file used an unknown
//! one. It must not know what any table or key means.

/// An invalid scenario: the located error every TOML file of wmr's gives.
pub use wmr_base::located::LocatedError as ScenarioError;
/// Builds errors against one scenario's text.
pub use wmr_base::located::Source as Located;

pub use wmr_base::located::closest;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unknown_field_is_named_with_the_closest_valid_one() {
        let src = "kind = \"differential\"\nwheel_radus = 0.1\n";
        let l = Located {
            file: "f.toml",
            src,
        };
        let e = toml::from_str::<super::super::file::RobotFile>(src).unwrap_err();
        let e = l.from_toml(&e);
        assert_eq!(e.key.as_deref(), Some("wheel_radus"));
        assert!(
            e.message
                .starts_with("unknown field `wheel_radus`; did you mean `wheel_radius`? (valid: kind, wheel_radius, "),
            "{e}"
        );
        let exp = ["kind".to_string(), "wheel_radius".to_string()];
        assert_eq!(
            closest("wheel_radus", &exp).as_deref(),
            Some("wheel_radius")
        );
        assert_eq!(closest("zzz", &exp), None);
    }

    #[test]
    fn at_names_the_key() {
        let l = Located {
            file: "f.toml",
            src: "a = 1\nbb = 2\n",
        };
        assert_eq!(
            l.at(11..12, "bb", "bad").to_string(),
            "f.toml:2:6: key `bb`: bad\n    2 | bb = 2"
        );
    }
}
