//! An SVG of [`super::svg`] as a one-page PDF: parsed by usvg with a font database holding only
//! the font wmr embeds (never the system's fonts, so every machine gives the same bytes),
//! converted by svg2pdf, which embeds the subset of the font the text uses, text kept as text.
//!
//! Page size: the SVG's pixels are CSS pixels, 96 to the inch, so a pixel is 0.75 pt and an
//! 800 x 600 px plot is a 600 x 450 pt page (8.33 x 6.25 in).

use std::sync::{Arc, OnceLock};

use usvg::fontdb;

/// Dots per inch of the SVG's pixels (CSS): 1 px = 72 / 96 pt = 0.75 pt.
pub const PX_PER_INCH: f32 = 96.0;

/// Why an SVG could not be made a PDF (for wmr's own SVGs, a bug in wmr).
#[derive(Debug, thiserror::Error)]
pub enum VectorError {
    #[error("the SVG does not parse: {0}")]
    Parse(#[from] usvg::Error),
    #[error("the SVG cannot be converted to PDF: {0}")]
    Convert(svg2pdf::ConversionError),
}

/// A font database holding the embedded font alone (built once, shared).
pub fn font_database() -> Arc<fontdb::Database> {
    static DB: OnceLock<Arc<fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = fontdb::Database::new();
        db.load_font_data(crate::draw::text::FONT_BYTES.to_vec());
        Arc::new(db)
    })
    .clone()
}

/// usvg's options for wmr's SVGs: the embedded font only, and it as the default family.
pub fn usvg_options() -> usvg::Options<'static> {
    usvg::Options {
        font_family: super::FONT_FAMILY.to_string(),
        fontdb: font_database(),
        ..usvg::Options::default()
    }
}

/// The SVG as a usvg tree, its text laid out in the embedded font.
pub fn parse(svg: &str) -> Result<usvg::Tree, VectorError> {
    Ok(usvg::Tree::from_str(svg, &usvg_options())?)
}

/// The SVG as a PDF: one page of the SVG's size at [`PX_PER_INCH`], the font subset embedded.
pub fn svg_to_pdf(svg: &str) -> Result<Vec<u8>, VectorError> {
    let tree = parse(svg)?;
    let page = svg2pdf::PageOptions { dpi: PX_PER_INCH };
    let pdf = svg2pdf::to_pdf(&tree, svg2pdf::ConversionOptions::default(), page)
        .map_err(VectorError::Convert)?;
    Ok(sort_reference_dicts(pdf))
}

/// svg2pdf lists a page's or group's resources (`/XObject`, `/ExtGState`, ... names to object
/// references) in a `HashMap`'s order, which changes from run to run; sorting each such
/// dictionary's lines gives the same bytes every time. pdf-writer writes one `/Name N G R` pair
/// a line, so sorting permutes lines of an object without changing its length, and the
/// cross-reference offsets stay right. Stream data is left alone.
fn sort_reference_dicts(pdf: Vec<u8>) -> Vec<u8> {
    let lines: Vec<&[u8]> = pdf.split(|b| *b == b'\n').collect();
    let mut out: Vec<&[u8]> = Vec::with_capacity(lines.len());
    let (mut i, mut in_stream) = (0, false);
    while i < lines.len() {
        let line = lines[i];
        out.push(line);
        i += 1;
        if in_stream || line == b"stream" {
            in_stream = line != b"endstream";
            continue;
        }
        if !line.ends_with(b" <<") {
            continue;
        }
        let indent = line.iter().take_while(|b| **b == b' ').count() + 2;
        let end = (i..lines.len())
            .find(|&k| !is_reference_pair(lines[k], indent))
            .unwrap_or(lines.len());
        let closes = lines.get(end).is_some_and(|l| {
            l.len() == indent && l.starts_with(&vec![b' '; indent - 2]) && l.ends_with(b">>")
        });
        if closes && end > i + 1 {
            let mut pairs = lines[i..end].to_vec();
            pairs.sort_unstable();
            out.extend(pairs);
            i = end;
        }
    }
    out.join(&b'\n')
}

/// Whether `line` is `indent` spaces and one `/Name N G R` pair.
fn is_reference_pair(line: &[u8], indent: usize) -> bool {
    let Some(rest) = line.strip_prefix(vec![b' '; indent].as_slice()) else {
        return false;
    };
    let words: Vec<&[u8]> = rest.split(|b| *b == b' ').collect();
    let digits = |w: &[u8]| !w.is_empty() && w.iter().all(u8::is_ascii_digit);
    words.len() == 4
        && words[0].len() > 1
        && words[0][0] == b'/'
        && words[0][1..].iter().all(u8::is_ascii_alphanumeric)
        && digits(words[1])
        && digits(words[2])
        && words[3] == b"R"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_dicts_are_sorted_in_place_and_nothing_else_moves() {
        let pdf = b"1 0 obj\n<<\n  /XObject <<\n    /xo2 9 0 R\n    /xo10 7 0 R\n    /xo1 8 0 R\n  >>\n  /B 2\n  /A 1\n>>\nstream\n  /b 1 0 R\n  /a 2 0 R\nendstream\n";
        let sorted = sort_reference_dicts(pdf.to_vec());
        assert_eq!(sorted.len(), pdf.len());
        let text = String::from_utf8(sorted).unwrap();
        assert!(
            text.contains("<<\n    /xo1 8 0 R\n    /xo10 7 0 R\n    /xo2 9 0 R\n  >>"),
            "{text}"
        );
        // Other pairs and stream data keep their order.
        assert!(
            text.contains("/B 2\n  /A 1") && text.contains("/b 1 0 R\n  /a 2 0 R"),
            "{text}"
        );
    }

    #[test]
    fn the_database_holds_the_embedded_font_under_its_declared_family() {
        let db = font_database();
        let families: Vec<&str> = db
            .faces()
            .flat_map(|f| f.families.iter().map(|(name, _)| name.as_str()))
            .collect();
        assert_eq!(db.len(), 1);
        assert!(
            families.contains(&super::super::FONT_FAMILY),
            "{families:?}"
        );
    }
}
