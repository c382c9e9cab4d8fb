//! A manifest rewritten in place: the new manifest's values written into the old text with
//! `toml_edit`, changing only the values that changed (the image hashes, the frame count, the
//! frames, the stride, the adapter, the wmr version, the image list), so comments, key order,
//! hand-edited tolerances and formatting stay and `git diff` shows the real changes only.
//!
//! Knows the manifest's keys, nothing of how the images were drawn.

use toml_edit::{Array, ArrayOfTables, DocumentMut, Item, Table, Value};

use crate::Error;
use wmr_output::compare::manifest::{ImageRecord, Manifest};

/// `old_text` (which reads as `old`) with the values where `new` differs from `old` written
/// in; the result reads as `new` (checked, else an internal error).
pub fn rewrite(
    old_text: &str,
    old: &Manifest,
    new: &Manifest,
    file: &str,
) -> Result<String, Error> {
    let internal = |why: String| Error::Internal(format!("{file}: rewriting the manifest: {why}"));
    let mut doc: DocumentMut = old_text
        .parse()
        .map_err(|e| internal(format!("it no longer parses: {e}")))?;
    if new.wmr_version != old.wmr_version {
        set(
            doc.as_table_mut(),
            "wmr_version",
            Value::from(new.wmr_version.as_str()),
        );
    }
    let render = doc
        .get_mut("render")
        .and_then(Item::as_table_like_mut)
        .ok_or_else(|| internal("no [render] table".into()))?;
    let (o, n) = (&old.render, &new.render);
    if n.adapter != o.adapter {
        set(render, "adapter", Value::from(n.adapter.as_str()));
    }
    if n.stride != o.stride {
        set(render, "stride", Value::from(n.stride as i64));
    }
    if n.frame_count != o.frame_count {
        set(render, "frame_count", Value::from(n.frame_count as i64));
    }
    if n.frames != o.frames {
        let frames: Array = n.frames.iter().map(|&f| f as i64).collect();
        set(render, "frames", Value::Array(frames));
    }
    if new.images != old.images {
        images(&mut doc, &old.images, &new.images);
    }
    let text = doc.to_string();
    match Manifest::parse(&text, file) {
        Ok(m) if &m == new => Ok(text),
        Ok(_) => Err(internal(
            "the edited text does not read as the new manifest".into(),
        )),
        Err(e) => Err(internal(format!("the edited text does not read: {e}"))),
    }
}

/// Sets `key` of `t` to `v`, keeping the old value's spacing and trailing comment.
fn set(t: &mut dyn toml_edit::TableLike, key: &str, mut v: Value) {
    match t.get_mut(key).and_then(Item::as_value_mut) {
        Some(old) => {
            *v.decor_mut() = old.decor().clone();
            *old = v;
        }
        None => {
            t.insert(key, Item::Value(v));
        }
    }
}

/// The `[[image]]` tables: only hashes changed, each is set in place; otherwise the list is
/// built again in the new order from the old tables (comments and extra spacing kept) and new
/// ones for new images, all at the place the old list had in the file.
fn images(doc: &mut DocumentMut, old: &[ImageRecord], new: &[ImageRecord]) {
    let same_paths = old.len() == new.len() && old.iter().zip(new).all(|(a, b)| a.path == b.path);
    let Some(aot) = doc.get_mut("image").and_then(Item::as_array_of_tables_mut) else {
        doc.insert(
            "image",
            Item::ArrayOfTables(new_list(new, None, &ArrayOfTables::new())),
        );
        return;
    };
    if same_paths {
        for (t, rec) in aot.iter_mut().zip(new) {
            let unchanged = t.get("sha256").and_then(Item::as_str) == Some(rec.sha256.as_str());
            if !unchanged {
                set(t, "sha256", Value::from(rec.sha256.as_str()));
            }
        }
        return;
    }
    let at = aot.iter().filter_map(Table::position).min();
    let rebuilt = new_list(new, at, aot);
    *aot = rebuilt;
}

/// The `[[image]]` list of `new`, reusing `old`'s table of each path still listed; every
/// table placed at `at` (so the list prints where the old one was, in this order).
fn new_list(new: &[ImageRecord], at: Option<isize>, old: &ArrayOfTables) -> ArrayOfTables {
    let mut out = ArrayOfTables::new();
    for rec in new {
        let found = old
            .iter()
            .find(|t| t.get("path").and_then(Item::as_str) == Some(rec.path.as_str()));
        let mut t = match found {
            Some(t) => {
                let mut t = t.clone();
                if t.get("sha256").and_then(Item::as_str) != Some(rec.sha256.as_str()) {
                    set(&mut t, "sha256", Value::from(rec.sha256.as_str()));
                }
                t
            }
            None => {
                let mut t = Table::new();
                t.insert("path", toml_edit::value(rec.path.as_str()));
                t.insert("sha256", toml_edit::value(rec.sha256.as_str()));
                t
            }
        };
        t.set_position(at);
        out.push(t);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const OLD: &str = r#"# hand-written header
wmr_version = "0.1.0"
scenario = "../../s.toml"   # the student's file

[render]
renderer = "cpu"
adapter = "cpu"
size = [400, 400]
plot_size = [400, 300]
stride = 5
frame_count = 56   # as drawn
frames = [0, 10, 20, 55]

[tolerances]
exact = false
max_diff_ratio = 0.001   # loosened by hand

[[image]]
path = "frames/frame_0000.png"
sha256 = "0000000000000000000000000000000000000000000000000000000000000000"

[[image]]
path = "frames/frame_0055.png"   # the last
sha256 = "1111111111111111111111111111111111111111111111111111111111111111"

[[image]]
path = "plots/path.png"
sha256 = "2222222222222222222222222222222222222222222222222222222222222222"
"#;

    fn old() -> Manifest {
        Manifest::parse(OLD, "g.toml").unwrap()
    }

    #[test]
    fn a_changed_hash_changes_that_line_only() {
        let mut new = old();
        new.images[1].sha256 = "3".repeat(64);
        let text = rewrite(OLD, &old(), &new, "g.toml").unwrap();
        let want = OLD.replace(&"1".repeat(64), &"3".repeat(64));
        assert_eq!(text, want);
    }

    #[test]
    fn new_frames_keep_comments_tolerances_and_order() {
        let mut new = old();
        new.render.frame_count = 41;
        new.render.stride = 7;
        new.render.frames = vec![0, 10, 20, 40];
        new.images = vec![
            new.images[0].clone(),
            ImageRecord {
                path: "frames/frame_0040.png".into(),
                sha256: "4".repeat(64),
            },
            new.images[2].clone(),
        ];
        let text = rewrite(OLD, &old(), &new, "g.toml").unwrap();
        assert!(text.starts_with("# hand-written header\n"), "{text}");
        assert!(text.contains("scenario = \"../../s.toml\"   # the student's file\n"));
        assert!(text.contains("frame_count = 41   # as drawn\n"), "{text}");
        assert!(text.contains("stride = 7\n") && text.contains("frames = [0, 10, 20, 40]\n"));
        assert!(text.contains("max_diff_ratio = 0.001   # loosened by hand\n"));
        assert!(!text.contains("frame_0055"), "{text}");
        let (a, b, c) = (
            text.find("frame_0000").unwrap(),
            text.find("frame_0040").unwrap(),
            text.find("plots/path").unwrap(),
        );
        assert!(a < b && b < c, "{text}");
        assert_eq!(Manifest::parse(&text, "g.toml").unwrap(), new);
    }
}
