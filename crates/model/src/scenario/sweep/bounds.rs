//! The sizes a sweep file asks for, bounded before anything is made for its variants: the
//! longest variant's scenario text, all variants' text together (each is checked and run from
//! its text) and the longest `sweep.csv` its values could make. Knows the sweep's values, not
//! what the keys mean.

use std::ops::Range;

use super::{
    MAX_FILE_BYTES, MAX_SWEEP_TEXT_BYTES, MAX_TABLE_BYTES, METRIC_CELL_BYTES, Sweep, Vary, cell,
};
use crate::scenario::ScenarioError;
use crate::scenario::error::Located;

/// The sizes a sweep asks for, bounded before anything is allocated for its variants: each
/// variant's scenario text (the base with every key at its longest value) within a scenario
/// file's limit, all variants' text within [`MAX_SWEEP_TEXT_BYTES`] (each is checked and run
/// from its text), and `sweep.csv` at its longest cells within [`MAX_TABLE_BYTES`].
pub(super) fn check_sizes(
    loc: &Located,
    span: Option<Range<usize>>,
    vary: &[Vary],
    count: usize,
    base_len: usize,
    metrics: usize,
) -> Result<(), ScenarioError> {
    let mut text = base_len as u64;
    // `v0000,` then each key's cell and comma, the metrics, an empty error and the newline.
    let mut row = Sweep::variant_name(count.saturating_sub(1)).len() as u64 + 1;
    for v in vary {
        let longest_text = v.values.iter().map(|x| x.to_string().len()).max();
        let longest_cell = v
            .values
            .iter()
            .map(|x| {
                let c = cell(x);
                // CSV doubles quotes and quotes the cell.
                c.len() + c.bytes().filter(|&b| b == b'"').count() + 2
            })
            .max();
        text += longest_text.unwrap_or(0) as u64;
        row += longest_cell.unwrap_or(0) as u64 + 1;
    }
    row += metrics as u64 * (METRIC_CELL_BYTES + 1) + 1;
    if text > MAX_FILE_BYTES {
        return Err(loc.error(span.clone(), Some("vary".into()), format!(
            "a variant's scenario would be {text} bytes (the base's {base_len} and each key's longest value), over a scenario file's limit of {MAX_FILE_BYTES}"
        )));
    }
    let count = count as u64;
    if count.saturating_mul(text) > MAX_SWEEP_TEXT_BYTES {
        return Err(loc.error(span.clone(), Some("vary".into()), format!(
            "{count} variants of a {text}-byte scenario are {} bytes of scenario text to check and run, over the limit of {MAX_SWEEP_TEXT_BYTES}: use fewer values, or a shorter base scenario",
            count.saturating_mul(text)
        )));
    }
    if count.saturating_mul(row) > MAX_TABLE_BYTES {
        return Err(loc.error(span.clone(), Some("vary".into()), format!(
            "{count} rows of up to {row} bytes could make sweep.csv {} bytes, over the limit of {MAX_TABLE_BYTES}: use fewer values or shorter ones",
            count.saturating_mul(row)
        )));
    }
    Ok(())
}
