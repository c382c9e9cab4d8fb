//! Mutated scenario files never panic the parser: every mutation parses or is refused with a
//! located message (a cheap stand-in for the fuzzing the project plans). Mutations insert
//! pieces, cut text, duplicate lines, grow or shrink arrays by one element, and swap numbers
//! for NaN, infinities or huge values.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use wmr_app::scenario::{Scenario, builtin};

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
    ", 7",
    ", nan",
    "-inf",
    "[]",
];

/// What a number may be swapped for.
const ODD_NUMBERS: &[&str] = &[
    "nan", "inf", "-inf", "+nan", "1e308", "-1e308", "0", "5e-324",
];

/// Grows (`, 0.5`) or shrinks (drops the last element of) the array closed by a random `]`.
fn mutate_array(text: &mut String, rng: &mut StdRng) {
    let closes: Vec<usize> = text.match_indices(']').map(|(i, _)| i).collect();
    if closes.is_empty() {
        return;
    }
    let close = closes[rng.random_range(0..closes.len())];
    if rng.random_bool(0.5) {
        text.insert_str(close, ", 0.5");
    } else if let Some(comma) = text[..close].rfind([',', '['])
        && text.as_bytes()[comma] == b','
    {
        text.replace_range(comma..close, "");
    }
}

/// Replaces a random number (a digit after `= `, `[` or `, `) and its digits with an odd one.
fn mutate_number(text: &mut String, rng: &mut StdRng) {
    let b = text.as_bytes();
    let starts: Vec<usize> = (1..b.len())
        .filter(|&i| {
            (b[i].is_ascii_digit() || b[i] == b'-') && matches!(b[i - 1], b' ' | b'[' | b',')
        })
        .collect();
    if starts.is_empty() {
        return;
    }
    let start = starts[rng.random_range(0..starts.len())];
    let end = (start + 1..b.len())
        .find(|&i| !(b[i].is_ascii_alphanumeric() || matches!(b[i], b'.' | b'-' | b'+')))
        .unwrap_or(b.len());
    let odd = ODD_NUMBERS[rng.random_range(0..ODD_NUMBERS.len())];
    text.replace_range(start..end, odd);
}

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
            match rng.random_range(0..5) {
                3 => mutate_array(&mut text, &mut rng),
                4 => mutate_number(&mut text, &mut rng),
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
                assert!(s.simulation.total_steps() <= wmr_app::scenario::MAX_STEPS);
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
