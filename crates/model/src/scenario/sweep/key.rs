//! Scenario keys as a sweep names them (`segment[0].wheel_speeds[0]`, `sim.dt`,
//! `sim.initial_pose.x`), and setting one in a parsed scenario document.
//!
//! The document is edited in place with `toml_edit`, so every other line of the scenario keeps
//! its text and its line number, and an error in a variant points at the base file's own line.
//! Knows TOML's shapes (tables, arrays of tables, inline tables, arrays), not what any key means.

use std::fmt;

use toml_edit::{DocumentMut, Item, Table, Value};

/// The most parts a key may have (`a.b[0].c` has three names and one index).
pub const MAX_PARTS: usize = 16;
/// The longest key accepted, in bytes.
pub const MAX_KEY_BYTES: usize = 256;

/// One part of a key: a name in a table, or an index into an array.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Part {
    Name(String),
    Index(usize),
}

/// A parsed key path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KeyPath {
    text: String,
    parts: Vec<Part>,
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

/// Why a key cannot be used.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum KeyError {
    #[error(
        "`{0}` is not a key path: write names joined by '.', each perhaps followed by [INDEX], as `segment[0].wheel_speeds[1]` or `sim.dt`"
    )]
    Syntax(String),
    #[error("`{0}` has more than {MAX_PARTS} parts")]
    TooLong(String),
    #[error("a key of {0} bytes: at most {MAX_KEY_BYTES}")]
    TooManyBytes(usize),
    #[error(
        "the base scenario has no key `{missing}`{hint} (a swept key must be in the base scenario, with any value)"
    )]
    Missing { missing: String, hint: String },
    #[error("`{at}` has {len} entries, numbered from 0: index {index} is out of range")]
    OutOfRange {
        at: String,
        len: usize,
        index: usize,
    },
    #[error("`{at}` is {what}, so `{next}` cannot follow it")]
    Shape {
        at: String,
        what: &'static str,
        next: String,
    },
    #[error("`{0}` is a table, not a value: name a key inside it")]
    Table(String),
}

impl KeyPath {
    pub fn parse(text: &str) -> Result<Self, KeyError> {
        if text.len() > MAX_KEY_BYTES {
            return Err(KeyError::TooManyBytes(text.len()));
        }
        let syntax = || KeyError::Syntax(text.to_string());
        let mut parts = Vec::new();
        for piece in text.split('.') {
            let (name, mut rest) = match piece.find('[') {
                Some(i) => piece.split_at(i),
                None => (piece, ""),
            };
            let plain = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
            if name.is_empty() || !name.chars().all(plain) {
                return Err(syntax());
            }
            parts.push(Part::Name(name.to_string()));
            while !rest.is_empty() {
                let inner = rest.strip_prefix('[').ok_or_else(syntax)?;
                let close = inner.find(']').ok_or_else(syntax)?;
                let digits = &inner[..close];
                if digits.is_empty() || !digits.chars().all(|c| c.is_ascii_digit()) {
                    return Err(syntax());
                }
                parts.push(Part::Index(digits.parse().map_err(|_| syntax())?));
                rest = &inner[close + 1..];
            }
            if parts.len() > MAX_PARTS {
                return Err(KeyError::TooLong(text.to_string()));
            }
        }
        Ok(Self {
            text: text.to_string(),
            parts,
        })
    }

    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// Sets the value at this key to `value`, keeping the old value's surrounding spaces and
    /// comment; the key must be in `doc` already.
    pub fn set(&self, doc: &mut DocumentMut, value: &Value) -> Result<(), KeyError> {
        let slot = self.locate(doc)?;
        let decor = slot.decor().clone();
        *slot = value.clone();
        *slot.decor_mut() = decor;
        Ok(())
    }

    /// Checks that the key names a value in `doc`.
    pub fn check(&self, doc: &DocumentMut) -> Result<(), KeyError> {
        let mut scratch = doc.clone();
        self.locate(&mut scratch).map(|_| ())
    }

    fn locate<'a>(&self, doc: &'a mut DocumentMut) -> Result<&'a mut Value, KeyError> {
        let mut node = Node::Table(doc.as_table_mut());
        let mut at = String::new();
        for part in &self.parts {
            let shown = match part {
                Part::Name(n) if at.is_empty() => n.clone(),
                Part::Name(n) => format!("{at}.{n}"),
                Part::Index(i) => format!("{at}[{i}]"),
            };
            node = node.step(part, &at, &shown)?;
            at = shown;
        }
        match node {
            Node::Value(v) => Ok(v),
            Node::Item(Item::Value(v)) => Ok(v),
            _ => Err(KeyError::Table(at)),
        }
    }
}

/// Where a walk down a key has got to.
enum Node<'a> {
    Table(&'a mut Table),
    Item(&'a mut Item),
    Value(&'a mut Value),
}

impl<'a> Node<'a> {
    fn step(self, part: &Part, at: &str, shown: &str) -> Result<Node<'a>, KeyError> {
        let node = match self {
            Node::Item(Item::Table(t)) => Node::Table(t),
            Node::Item(Item::Value(v)) => Node::Value(v),
            other => other,
        };
        let shape = |what| KeyError::Shape {
            at: at.to_string(),
            what,
            next: shown.to_string(),
        };
        match (node, part) {
            (Node::Table(t), Part::Name(n)) => {
                let keys: Vec<String> = t.iter().map(|(k, _)| k.to_string()).collect();
                t.get_mut(n)
                    .map(Node::Item)
                    .ok_or_else(|| missing(shown, &keys))
            }
            (Node::Value(Value::InlineTable(t)), Part::Name(n)) => {
                let keys: Vec<String> = t.iter().map(|(k, _)| k.to_string()).collect();
                t.get_mut(n)
                    .map(Node::Value)
                    .ok_or_else(|| missing(shown, &keys))
            }
            (Node::Item(Item::ArrayOfTables(a)), Part::Index(i)) => {
                let len = a.len();
                a.get_mut(*i).map(Node::Table).ok_or(KeyError::OutOfRange {
                    at: at.to_string(),
                    len,
                    index: *i,
                })
            }
            (Node::Value(Value::Array(a)), Part::Index(i)) => {
                let len = a.len();
                a.get_mut(*i).map(Node::Value).ok_or(KeyError::OutOfRange {
                    at: at.to_string(),
                    len,
                    index: *i,
                })
            }
            (Node::Table(_) | Node::Value(Value::InlineTable(_)), Part::Index(_)) => {
                Err(shape("a table"))
            }
            (Node::Item(Item::ArrayOfTables(_)) | Node::Value(Value::Array(_)), Part::Name(_)) => {
                Err(shape("an array"))
            }
            _ => Err(shape("a single value")),
        }
    }
}

fn missing(shown: &str, keys: &[String]) -> KeyError {
    let last = shown.rsplit('.').next().unwrap_or(shown);
    let hint = match crate::scenario::error::closest(last, keys) {
        Some(best) => format!("; did you mean `{best}`?"),
        None if keys.is_empty() => String::new(),
        None => format!(" (there: {})", keys.join(", ")),
    };
    KeyError::Missing {
        missing: shown.to_string(),
        hint,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = "[sim]\ndt = 0.1 # step\ninitial_pose = { x = 0.5, y = 0.5 }\n\n[[segment]]\nduration = 10.0\nwheel_speeds = [0.5, 0.2]\n\n[[segment]]\nduration = 5.0\nwheel_speeds = [1.0, 1.0]\n";

    fn set(key: &str, v: Value) -> Result<String, KeyError> {
        let mut doc: DocumentMut = BASE.parse().unwrap();
        KeyPath::parse(key)?.set(&mut doc, &v)?;
        Ok(doc.to_string())
    }

    #[test]
    fn sets_values_in_place_keeping_every_other_line() {
        let out = set("segment[1].wheel_speeds[0]", 0.25.into()).unwrap();
        assert_eq!(out, BASE.replace("[1.0, 1.0]", "[0.25, 1.0]"));
        let out = set("sim.dt", 0.05.into()).unwrap();
        assert_eq!(out, BASE.replace("dt = 0.1 # step", "dt = 0.05 # step"));
        let out = set("sim.initial_pose.y", 2.into()).unwrap();
        assert_eq!(out, BASE.replace("y = 0.5 }", "y = 2 }"));
        assert_eq!(out.lines().count(), BASE.lines().count());
    }

    #[test]
    fn refuses_keys_that_are_not_there_naming_why() {
        let e = set("sim.dtt", 1.into()).unwrap_err();
        assert!(
            e.to_string()
                .contains("no key `sim.dtt`; did you mean `dt`?"),
            "{e}"
        );
        let e = set("segment[2].duration", 1.into()).unwrap_err();
        assert_eq!(
            e,
            KeyError::OutOfRange {
                at: "segment".into(),
                len: 2,
                index: 2
            }
        );
        let e = set("segment[0].wheel_speeds[5]", 1.into()).unwrap_err();
        assert!(
            e.to_string()
                .contains("has 2 entries, numbered from 0: index 5"),
            "{e}"
        );
        assert!(matches!(set("sim", 1.into()), Err(KeyError::Table(_))));
        assert!(matches!(
            set("segment.duration", 1.into()),
            Err(KeyError::Shape { .. })
        ));
        assert!(matches!(
            set("sim.dt[0]", 1.into()),
            Err(KeyError::Shape { .. })
        ));
    }

    #[test]
    fn parses_only_plain_key_paths() {
        for bad in [
            "", "a..b", "a[", "a[x]", "a[1", "[0]", "a b", "a.\"b\"", "a[]", "a[0]x",
        ] {
            assert!(
                matches!(KeyPath::parse(bad), Err(KeyError::Syntax(_))),
                "{bad}"
            );
        }
        let long = vec!["a"; MAX_PARTS + 1].join(".");
        assert!(matches!(KeyPath::parse(&long), Err(KeyError::TooLong(_))));
        assert_eq!(
            KeyPath::parse("a[1][2].b").unwrap().parts,
            vec![
                Part::Name("a".into()),
                Part::Index(1),
                Part::Index(2),
                Part::Name("b".into())
            ]
        );
    }
}
