//! Reading what `wmr compare` is given, within bounds: a PNG file is read only if it is a regular
//! file of at most [`MAX_FILE_BYTES`] (and never more than that is read, however the file
//! grows), and decoded only once its header declares at most [`MAX_SIDE`] pixels a side and
//! [`MAX_PIXELS`] in all, and a size its bytes can hold. A folder is listed to at most
//! [`MAX_FOLDER_DEPTH`] levels and [`MAX_FOLDER_FILES`] PNG files. Every refusal is a
//! [`CompareError::BadInput`] naming the path.

use std::io::Read;
use std::path::{Path, PathBuf};

use image::codecs::png::PngDecoder;
use image::{ColorType, ImageDecoder, Limits, RgbaImage};

use super::CompareError;

/// Largest PNG file read, in bytes (256 MiB).
pub const MAX_FILE_BYTES: u64 = 256 << 20;
/// Largest image side accepted, in pixels (a strip of two 8192-pixel renders fits).
pub const MAX_SIDE: u32 = 32_768;
/// Largest image accepted, in pixels (400 MB as 8-bit RGBA).
pub const MAX_PIXELS: u64 = 100_000_000;
/// Most the PNG decoder may allocate at once, in bytes (a 100-Mpx 16-bit RGBA image is 800 MB).
pub const MAX_DECODE_BYTES: u64 = 1 << 30;
/// Deepest folder nesting a folder comparison descends into.
pub const MAX_FOLDER_DEPTH: usize = 32;
/// Most PNG files a compared folder may hold.
pub const MAX_FOLDER_FILES: usize = 100_000;
/// Most folder entries (of any kind) a folder comparison looks at.
pub const MAX_FOLDER_ENTRIES: usize = 1_000_000;

/// The best deflate can do: 258 bytes from 2 bits. A PNG whose file is smaller than its pixel
/// data divided by this is truncated or lying about its size.
const DEFLATE_MAX_RATIO: u64 = 1032;

fn bad(path: &Path, why: impl Into<String>) -> CompareError {
    CompareError::BadInput {
        path: path.to_path_buf(),
        why: why.into(),
    }
}

/// Reads at most `limit` bytes; `None` when there are more.
pub(crate) fn read_at_most(
    r: impl Read,
    limit: u64,
    hint: u64,
) -> std::io::Result<Option<Vec<u8>>> {
    let mut bytes = Vec::with_capacity(hint.min(limit) as usize);
    r.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    Ok((bytes.len() as u64 <= limit).then_some(bytes))
}

/// The bytes of a regular file of at most [`MAX_FILE_BYTES`].
pub(crate) fn read_png_bytes(path: &Path) -> Result<Vec<u8>, CompareError> {
    let meta = std::fs::metadata(path).map_err(|e| bad(path, format!("cannot read: {e}")))?;
    if !meta.is_file() {
        return Err(bad(
            path,
            format!(
                "is {}, not a PNG file; wmr compare reads PNG files only",
                wmr_base::infile::kind_of(&meta.file_type())
            ),
        ));
    }
    let too_big = |size: String| {
        bad(
            path,
            format!(
                "is {size} bytes, over the {} MiB limit for a PNG",
                MAX_FILE_BYTES >> 20
            ),
        )
    };
    if meta.len() > MAX_FILE_BYTES {
        return Err(too_big(meta.len().to_string()));
    }
    let file = std::fs::File::open(path).map_err(|e| bad(path, format!("cannot read: {e}")))?;
    read_at_most(file, MAX_FILE_BYTES, meta.len())
        .map_err(|e| bad(path, format!("cannot read: {e}")))?
        .ok_or_else(|| too_big("more than ".to_string() + &MAX_FILE_BYTES.to_string()))
}

/// Refuses what the IHDR chunk declares before anything is allocated for it: a zero or too
/// large size, or more pixel data than the file's bytes could hold even at deflate's best.
fn check_header(path: &Path, bytes: &[u8]) -> Result<(), CompareError> {
    // Signature (8), chunk length (4), "IHDR", width, height, bit depth, colour type.
    if bytes.len() < 26 || &bytes[12..16] != b"IHDR" {
        return Err(bad(
            path,
            "not a valid PNG: the first chunk is not a complete IHDR (truncated or corrupt)",
        ));
    }
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    let (w, h) = (be(16), be(20));
    if w == 0 || h == 0 {
        return Err(bad(
            path,
            format!("declares a {w}x{h} image: nothing to compare"),
        ));
    }
    if w > MAX_SIDE || h > MAX_SIDE || u64::from(w) * u64::from(h) > MAX_PIXELS {
        return Err(bad(
            path,
            format!(
                "{w}x{h} is larger than the limit ({MAX_SIDE} pixels a side, {MAX_PIXELS} pixels in all)"
            ),
        ));
    }
    let channels: u64 = match bytes[25] {
        2 => 3,
        4 => 2,
        6 => 4,
        _ => 1,
    };
    let bits = u64::from(bytes[24].max(1)) * channels;
    let pixel_bytes = u64::from(h) * (u64::from(w) * bits).div_ceil(8);
    if pixel_bytes > (bytes.len() as u64).saturating_mul(DEFLATE_MAX_RATIO) {
        return Err(bad(
            path,
            format!(
                "declares {w}x{h} pixels, more than its {} bytes can hold (truncated or corrupt PNG)",
                bytes.len()
            ),
        ));
    }
    Ok(())
}

/// A decoded PNG as 8-bit RGBA, with a note when it had to be converted.
pub fn load_png(path: &Path) -> Result<(RgbaImage, Option<String>), CompareError> {
    let bytes = read_png_bytes(path)?;
    let (img, from) = decode_png(path, &bytes)?;
    Ok((img, from.map(|c| conversion_note(path, c))))
}

/// The note for a PNG that was not 8-bit RGBA.
pub(crate) fn conversion_note(path: &Path, from: ColorType) -> String {
    format!("{} converted from {from:?} to 8-bit RGBA", path.display())
}

/// Refuses what is not a PNG, naming what it is when it can tell.
fn check_signature(path: &Path, bytes: &[u8]) -> Result<(), CompareError> {
    const PNG: &[u8] = b"\x89PNG\r\n\x1a\n";
    if bytes.starts_with(PNG) {
        return Ok(());
    }
    let what = if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        "a JPEG file"
    } else if bytes.starts_with(b"GIF8") {
        "a GIF file"
    } else if bytes.is_empty() {
        "an empty file"
    } else {
        "not a PNG (no PNG signature)"
    };
    Err(bad(
        path,
        format!("{what}; wmr compare reads PNG files only"),
    ))
}

/// Widens `n` pixels of `channels` bytes each (1 grey, 2 grey + alpha, 3 RGB), packed at the
/// start of `buf`, to RGBA8 in place, from the last pixel back so nothing is read after it is
/// overwritten.
fn widen_to_rgba(buf: &mut [u8], n: usize, channels: usize) {
    for i in (0..n).rev() {
        let s = i * channels;
        let p = match channels {
            1 => [buf[s], buf[s], buf[s], 255],
            2 => [buf[s], buf[s], buf[s], buf[s + 1]],
            _ => [buf[s], buf[s + 1], buf[s + 2], 255],
        };
        buf[4 * i..4 * i + 4].copy_from_slice(&p);
    }
}

/// Decodes the bytes of the PNG at `path` to 8-bit RGBA: 8-bit PNGs straight into the RGBA
/// buffer (no second copy), 16-bit ones through `image`'s conversion. Also returns the PNG's
/// own colour type when it was not 8-bit RGBA.
pub(crate) fn decode_png(
    path: &Path,
    bytes: &[u8],
) -> Result<(RgbaImage, Option<ColorType>), CompareError> {
    check_signature(path, bytes)?;
    check_header(path, bytes)?;
    let mut limits = Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    limits.max_alloc = Some(MAX_DECODE_BYTES);
    let failed = |e: image::ImageError| match e {
        image::ImageError::Limits(e) => bad(path, format!("too large to decode: {e}")),
        e => bad(
            path,
            format!("cannot decode (truncated or corrupt PNG?): {e}"),
        ),
    };
    let mut dec =
        PngDecoder::with_limits(std::io::Cursor::new(bytes), limits.clone()).map_err(failed)?;
    dec.set_limits(limits).map_err(failed)?;
    let ((w, h), color) = (dec.dimensions(), dec.color_type());
    let from = (color != ColorType::Rgba8).then_some(color);
    let channels = match color {
        ColorType::Rgba8 => 4,
        ColorType::Rgb8 => 3,
        ColorType::La8 => 2,
        ColorType::L8 => 1,
        _ => {
            let img = image::DynamicImage::from_decoder(dec).map_err(failed)?;
            return Ok((img.into_rgba8(), from));
        }
    };
    let n = w as usize * h as usize;
    let mut buf = vec![0u8; 4 * n];
    dec.read_image(&mut buf[..channels * n]).map_err(failed)?;
    if channels < 4 {
        widen_to_rgba(&mut buf, n, channels);
    }
    let img = RgbaImage::from_raw(w, h, buf).expect("the buffer holds w x h RGBA pixels");
    Ok((img, from))
}

/// How far [`pngs_under`] may go.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FolderLimits {
    pub depth: usize,
    pub files: usize,
    pub entries: usize,
}

impl Default for FolderLimits {
    fn default() -> Self {
        Self {
            depth: MAX_FOLDER_DEPTH,
            files: MAX_FOLDER_FILES,
            entries: MAX_FOLDER_ENTRIES,
        }
    }
}

/// The PNG files under `root`, as sorted '/'-separated relative paths. Folders are descended
/// into; symbolic links are listed as files when their name ends in `.png` and never followed
/// as folders, so a link loop cannot make the walk endless.
pub(crate) fn pngs_under(root: &Path, limits: FolderLimits) -> Result<Vec<String>, CompareError> {
    let mut out = Vec::new();
    let mut seen = 0usize;
    let mut stack: Vec<(PathBuf, usize)> = vec![(root.to_path_buf(), 0)];
    while let Some((dir, depth)) = stack.pop() {
        let entries =
            std::fs::read_dir(&dir).map_err(|e| bad(&dir, format!("cannot read folder: {e}")))?;
        for e in entries.flatten() {
            seen += 1;
            if seen > limits.entries {
                return Err(bad(
                    root,
                    format!("holds more than {} entries, the limit", limits.entries),
                ));
            }
            let p = e.path();
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                if depth + 1 > limits.depth {
                    return Err(bad(
                        &p,
                        format!(
                            "is nested more than {} folders deep in {}, the limit",
                            limits.depth,
                            root.display()
                        ),
                    ));
                }
                stack.push((p, depth + 1));
            } else if p.extension().is_some_and(|x| x.eq_ignore_ascii_case("png")) {
                if out.len() == limits.files {
                    return Err(bad(
                        root,
                        format!("holds more than {} PNG files, the limit", limits.files),
                    ));
                }
                let rel = p.strip_prefix(root).unwrap_or(&p);
                out.push(rel.to_string_lossy().replace('\\', "/"));
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Whether `path` is a folder (following links), refusing what does not exist or cannot be
/// looked at (a link loop, say).
pub(crate) fn is_folder(path: &Path) -> Result<bool, CompareError> {
    match std::fs::metadata(path) {
        Ok(m) => Ok(m.is_dir()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            Err(bad(path, "no such file or folder"))
        }
        Err(e) => Err(bad(path, format!("cannot read: {e}"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grey_and_rgb_widen_to_rgba_in_place() {
        let mut grey = vec![10, 20, 0, 0, 0, 0, 0, 0];
        widen_to_rgba(&mut grey, 2, 1);
        assert_eq!(grey, [10, 10, 10, 255, 20, 20, 20, 255]);
        let mut ga = vec![10, 1, 20, 2, 0, 0, 0, 0];
        widen_to_rgba(&mut ga, 2, 2);
        assert_eq!(ga, [10, 10, 10, 1, 20, 20, 20, 2]);
        let mut rgb = vec![1, 2, 3, 4, 5, 6, 0, 0];
        widen_to_rgba(&mut rgb, 2, 3);
        assert_eq!(rgb, [1, 2, 3, 255, 4, 5, 6, 255]);
    }

    #[test]
    fn reads_stop_at_the_limit() {
        // An endless stream (as /dev/zero) is cut off one byte past the limit.
        assert_eq!(
            read_at_most(std::io::repeat(0), 1000, u64::MAX).unwrap(),
            None
        );
        let ok = read_at_most(&[1u8, 2, 3][..], 3, 0).unwrap();
        assert_eq!(ok, Some(vec![1, 2, 3]));
    }

    #[test]
    fn folder_listing_is_bounded() {
        let t = tempfile::tempdir().unwrap();
        for i in 0..5 {
            std::fs::write(t.path().join(format!("{i}.png")), b"").unwrap();
        }
        std::fs::create_dir_all(t.path().join("a/b/c")).unwrap();
        std::fs::write(t.path().join("a/b/c/deep.png"), b"").unwrap();
        let all = pngs_under(t.path(), FolderLimits::default()).unwrap();
        assert_eq!(all.len(), 6);
        assert_eq!(all[5], "a/b/c/deep.png");
        let few = FolderLimits {
            files: 4,
            ..FolderLimits::default()
        };
        let e = pngs_under(t.path(), few).unwrap_err().to_string();
        assert!(e.contains("more than 4 PNG files"), "{e}");
        let shallow = FolderLimits {
            depth: 2,
            ..FolderLimits::default()
        };
        let e = pngs_under(t.path(), shallow).unwrap_err().to_string();
        assert!(
            e.contains("more than 2 folders deep") && e.contains("a/b/c"),
            "{e}"
        );
        let narrow = FolderLimits {
            entries: 3,
            ..FolderLimits::default()
        };
        let e = pngs_under(t.path(), narrow).unwrap_err().to_string();
        assert!(e.contains("more than 3 entries"), "{e}");
    }
}
