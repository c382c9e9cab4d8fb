//! Mutated scenario files never panic the parser: every mutation parses or is refused with a
//! located message (a cheap stand-in for the fuzzing the project plans).

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use wmr::scenario::{Scenario, builtin};

const PIECES: &[&str] = &[
    "=",
    "[",
    "]",
    "\"",
    "0",
    "-1",
    "1e400",
    "nan",
    "inf",
    "[[segment]]",
    "\n",
    ",",
    "{",
    "}",
    "kind = \"custom\"",
    "duration = 0.3",
    "pwm = [1, 2]",
    "x = \"t/0\"",
];

#[test]
fn mutated_scenarios_parse_or_fail_cleanly() {
    let mut rng = StdRng::seed_from_u64(7);
    let mut refused = 0;
    for round in 0..rounds() {
        let b = &builtin::ALL[round % builtin::ALL.len()];
        let mut text = b.source.to_string();
        for _ in 0..rng.random_range(1..4) {
            let at = rng.random_range(0..=text.len());
            let at = (0..=at)
                .rev()
                .find(|&i| text.is_char_boundary(i))
                .unwrap_or(0);
            match rng.random_range(0..3) {
                0 => text.insert_str(at, PIECES[rng.random_range(0..PIECES.len())]),
                1 => {
                    let end = (at + rng.random_range(1..12)).min(text.len());
                    let end = (end..=text.len())
                        .find(|&i| text.is_char_boundary(i))
                        .unwrap_or(text.len());
                    text.replace_range(at..end, "");
                }
                _ => {
                    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
                    let line_end = text[at..].find('\n').map_or(text.len(), |i| at + i);
                    let line = text[line_start..line_end].to_string();
                    text.insert_str(line_end, &format!("\n{line}"));
                }
            }
        }
        match Scenario::parse(&text, "m.toml", "m") {
            Ok(s) => {
                assert!(s.simulation.total_steps() <= wmr::scenario::MAX_STEPS);
                // What parses also runs (or stops with a run-time error), without panicking.
                if s.simulation.total_steps() <= 20_000 {
                    let _ = s.simulation.run();
                }
            }
            Err(e) => {
                refused += 1;
                assert!(e.to_string().starts_with("m.toml"), "{e}");
                assert!(!e.message.is_empty());
            }
        }
    }
    // Most mutations break something; the test would be vacuous if none did.
    assert!(refused > 1000, "{refused}");
}

/// 3000 mutations by default; `WMR_FUZZ_ROUNDS` for a longer search.
fn rounds() -> usize {
    std::env::var("WMR_FUZZ_ROUNDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3000)
}
