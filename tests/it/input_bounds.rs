//! Bounded input: what `wmr compare` and `wmr identify` refuse before reading or allocating too
//! much (special files, huge files, lying PNG headers, windows and sample counts out of
//! range, a diverging synthetic model). Each refusal exits 2, names the path or flag on one
//! `error:` line, finishes fast and writes nothing.

use crate::common;

use std::path::Path;
use std::process::Command;

use common::wmr_within;
use std::time::{Duration, Instant};

/// Asserts `args` exit 2 within a few seconds with one `error:` line holding every fragment.
fn refused(dir: &Path, args: &[&str], fragments: &[&str]) {
    let o = wmr_within(dir, args, Duration::from_secs(20));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    let message = err.split("\n\n").next().unwrap_or("");
    assert!(
        message.starts_with("error: ") && message.trim_end().lines().count() == 1,
        "{args:?}: not one error line: {err}"
    );
    for f in fragments {
        assert!(message.contains(f), "{args:?}: `{f}` not in {err}");
    }
    assert!(o.stdout.is_empty(), "{args:?} printed {:?}", o.stdout);
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn good_png(dir: &Path) {
    image::RgbaImage::from_pixel(8, 8, image::Rgba([10, 20, 30, 255]))
        .save(dir.join("good.png"))
        .unwrap();
}

/// A PNG of a 1 x 1 image whose IHDR claims `w` x `h` (CRC fixed up, so only the size lies).
fn lying_png(w: u32, h: u32) -> Vec<u8> {
    let mut bytes = Vec::new();
    let img = image::RgbaImage::from_pixel(1, 1, image::Rgba([0, 0, 0, 255]));
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .unwrap();
    // Signature (8), IHDR length (4), "IHDR" (4), width, height; the CRC covers type + data.
    assert_eq!(&bytes[12..16], b"IHDR");
    bytes[16..20].copy_from_slice(&w.to_be_bytes());
    bytes[20..24].copy_from_slice(&h.to_be_bytes());
    let crc = crc32fast::hash(&bytes[12..29]);
    bytes[29..33].copy_from_slice(&crc.to_be_bytes());
    bytes
}

#[test]
fn compare_refuses_dev_zero_without_reading_it() {
    let t = tempfile::tempdir().unwrap();
    good_png(t.path());
    let start = Instant::now();
    refused(
        t.path(),
        &["compare", "/dev/zero", "good.png"],
        &["/dev/zero", "character device", "not a PNG file"],
    );
    refused(
        t.path(),
        &["compare", "good.png", "/dev/zero"],
        &["/dev/zero"],
    );
    assert!(start.elapsed() < Duration::from_secs(10));
    assert_eq!(names(t.path()), ["good.png"]);
}

/// Makes a FIFO at `path`, or says why not (then the test is skipped).
fn mkfifo(path: &Path) -> bool {
    let made = Command::new("mkfifo")
        .arg(path)
        .status()
        .is_ok_and(|s| s.success());
    if !made {
        eprintln!("skipping: mkfifo is not available");
    }
    made
}

#[test]
fn a_fifo_is_refused_without_blocking() {
    let t = tempfile::tempdir().unwrap();
    if !mkfifo(&t.path().join("pipe.png")) {
        return;
    }
    good_png(t.path());
    refused(
        t.path(),
        &["compare", "pipe.png", "good.png"],
        &["pipe.png", "FIFO"],
    );
    std::fs::rename(t.path().join("pipe.png"), t.path().join("pipe.csv")).unwrap();
    refused(
        t.path(),
        &["identify", "pipe.csv", "--no-render", "--out", "o"],
        &["pipe.csv", "FIFO"],
    );
    refused(
        t.path(),
        &["identify", "--synthesize", "pipe.csv", "--out", "s.csv"],
        &["pipe.csv", "FIFO"],
    );
    assert_eq!(names(t.path()), ["good.png", "pipe.csv"]);
}

#[test]
fn lying_and_broken_pngs_are_refused_before_decoding() {
    let t = tempfile::tempdir().unwrap();
    good_png(t.path());
    let p = t.path();
    // Over the pixel count, over a side, and within both but far more than 70 bytes can hold
    // (100 Mpx would be a 400 MB buffer).
    std::fs::write(p.join("huge.png"), lying_png(20_000, 20_000)).unwrap();
    std::fs::write(p.join("wide.png"), lying_png(40_000, 1)).unwrap();
    std::fs::write(p.join("tiny.png"), lying_png(10_000, 10_000)).unwrap();
    std::fs::write(p.join("zero.png"), lying_png(0, 8)).unwrap();
    let good = std::fs::read(p.join("good.png")).unwrap();
    std::fs::write(p.join("truncated.png"), &good[..good.len() - 20]).unwrap();
    std::fs::write(p.join("header-only.png"), &good[..20]).unwrap();
    let mut crc = good.clone();
    crc[30] ^= 0xFF; // IHDR's CRC
    std::fs::write(p.join("crc.png"), crc).unwrap();
    std::fs::write(p.join("empty.png"), b"").unwrap();
    std::fs::create_dir(p.join("folder.png")).unwrap();
    // Sparse: one byte over the limit.
    let f = std::fs::File::create(p.join("big.png")).unwrap();
    f.set_len(wmr_app::compare::MAX_FILE_BYTES + 1).unwrap();
    for (file, fragment) in [
        ("huge.png", "20000x20000 is larger than the limit"),
        ("wide.png", "40000x1 is larger than the limit"),
        ("tiny.png", "more than its"),
        ("zero.png", "0x8"),
        ("truncated.png", "truncated"),
        ("header-only.png", "truncated"),
        ("crc.png", "cannot decode"),
        ("empty.png", "an empty file"),
        ("big.png", "268435457 bytes, over the 256 MiB limit"),
    ] {
        refused(p, &["compare", "good.png", file], &[file, fragment]);
        refused(p, &["compare", file, "good.png"], &[file, fragment]);
    }
    // A folder where a file is expected.
    refused(
        p,
        &["compare", "good.png", "folder.png"],
        &["good.png", "compare two files or two folders"],
    );
    let mut left = names(p);
    left.retain(|n| !n.ends_with(".png"));
    assert!(left.is_empty(), "wrote {left:?}");
}

#[cfg(unix)]
#[test]
fn link_loops_and_deep_folders_are_refused() {
    let t = tempfile::tempdir().unwrap();
    let p = t.path();
    good_png(p);
    std::os::unix::fs::symlink("loop.png", p.join("loop.png")).unwrap();
    refused(
        p,
        &["compare", "loop.png", "good.png"],
        &["loop.png", "cannot read"],
    );
    // In folders, links to folders are not followed: a link to the folder itself is harmless.
    for side in ["a", "b"] {
        std::fs::create_dir(p.join(side)).unwrap();
        std::fs::copy(p.join("good.png"), p.join(side).join("x.png")).unwrap();
        std::os::unix::fs::symlink(".", p.join(side).join("self")).unwrap();
    }
    let o = wmr_within(p, &["compare", "a", "b"], Duration::from_secs(20));
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // A folder nested deeper than the limit.
    let mut deep = p.join("a");
    for i in 0..=wmr_app::compare::MAX_FOLDER_DEPTH {
        deep.push(format!("d{i}"));
    }
    std::fs::create_dir_all(&deep).unwrap();
    refused(p, &["compare", "a", "b"], &["d31/d32", "folders deep in a"]);
}

#[test]
fn identify_refuses_windows_not_shorter_than_the_record() {
    let t = tempfile::tempdir().unwrap();
    let p = t.path();
    let params = "0.01,-3.0,0.004,-0.5,-4.0,0.06";
    let o = wmr_within(
        p,
        &[
            "identify",
            "--synthesize",
            params,
            "--out",
            "d.csv",
            "--samples",
            "100",
        ],
        Duration::from_secs(20),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (flag, n) in [
        ("--median", "100"),
        ("--average", "100"),
        ("--average", "5000"),
    ] {
        refused(
            p,
            &["identify", "d.csv", "--no-render", "--out", "o", flag, n],
            &[
                &format!("{flag} {n} is not shorter than the record"),
                "d.csv has 100 samples",
            ],
        );
    }
    // The clap parsers bound them first: huge values never reach an allocation.
    for (flag, n) in [
        ("--median", "18446744073709551615"),
        ("--average", "10001"),
        ("--median", "99999999999999999999999"),
    ] {
        refused(
            p,
            &["identify", "d.csv", "--no-render", "--out", "o", flag, n],
            &[flag, n],
        );
    }
    assert_eq!(names(p), ["d.csv"]);
    let o = wmr_within(
        p,
        &[
            "identify",
            "d.csv",
            "--no-render",
            "--out",
            "o",
            "--average",
            "99",
        ],
        Duration::from_secs(60),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn synthesize_refuses_huge_sample_counts_and_diverging_models() {
    let t = tempfile::tempdir().unwrap();
    let p = t.path();
    let stable = "0.01,-3.0,0.004,-0.5,-4.0,0.06";
    for n in ["100000000000", "10000001", "18446744073709551616"] {
        refused(
            p,
            &[
                "identify",
                "--synthesize",
                stable,
                "--out",
                "d.csv",
                "--samples",
                n,
            ],
            &["--samples", n],
        );
    }
    // p2 = +50: v grows as e^(50 t).
    refused(
        p,
        &[
            "identify",
            "--synthesize",
            "0.01,50,0.004,-0.5,-4.0,0.06",
            "--out",
            "d.csv",
        ],
        &[
            "--synthesize",
            "the model diverges: v reaches",
            "m/s at t = ",
            "d.csv not written",
        ],
    );
    refused(
        p,
        &[
            "identify",
            "--synthesize",
            stable,
            "--out",
            "d.csv",
            "--noise",
            "1e300",
        ],
        &["--synthesize", "encoder counts overflow", "--noise"],
    );
    refused(
        p,
        &[
            "identify",
            "--synthesize",
            stable,
            "--out",
            "d.csv",
            "--sample-time",
            "1e306",
        ],
        &["--synthesize", "sample times overflow", "--sample-time"],
    );
    assert!(names(p).is_empty(), "wrote {:?}", names(p));
}

#[test]
fn records_and_parameter_files_over_the_size_limits_are_refused_unread() {
    let t = tempfile::tempdir().unwrap();
    let p = t.path();
    // Sparse files: one byte over each limit, no disk or time spent.
    let f = std::fs::File::create(p.join("big.csv")).unwrap();
    f.set_len((256 << 20) + 1).unwrap();
    let f = std::fs::File::create(p.join("big.toml")).unwrap();
    f.set_len((1 << 20) + 1).unwrap();
    refused(
        p,
        &["identify", "big.csv", "--no-render", "--out", "o"],
        &[
            "big.csv",
            "268435457 bytes, over the limit of 268435456 bytes",
        ],
    );
    refused(
        p,
        &["identify", "--synthesize", "big.toml", "--out", "s.csv"],
        &["big.toml", "1048577 bytes, over the limit of 1048576 bytes"],
    );
    refused(
        p,
        &["identify", "/dev/zero", "--no-render", "--out", "o"],
        &["/dev/zero", "character device"],
    );
    std::fs::create_dir(p.join("dir.csv")).unwrap();
    refused(
        p,
        &["identify", "dir.csv", "--no-render", "--out", "o"],
        &["dir.csv", "is a folder"],
    );
    assert_eq!(names(p), ["big.csv", "big.toml", "dir.csv"]);
}
