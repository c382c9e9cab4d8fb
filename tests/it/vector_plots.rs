//! The vector summary plots (`--svg`, `--pdf`): the SVG rasterized by resvg matches the CPU
//! renderer's PNG of the same figure within a stated FLIP tolerance (and a deliberately wrong
//! SVG does not), holds the plot's strings as `<text>`, the PDF is one page of the plot's size
//! with the font embedded, and both come out the same bytes every time.

use crate::common;

use std::path::Path;
use std::process::Command;

use image::RgbaImage;
use wmr_app::draw::{Primitive, Scene};
use wmr_app::scenario::Scenario;
use wmr_app::view::summary::summary_plots;

/// The tolerance an SVG's raster must meet against the PNG, in FLIP (nv-flip, its default 67
/// pixels per degree): the mean over the image, and the worst mean over any 16 x 16 px tile
/// (tiles on a grid of 8 px steps). Text and thin lines are rasterized by two engines (fontdue's
/// coverage and tiny-skia 0.12 in the PNG, tiny-skia 0.11 paths in resvg), so edges differ by a
/// few levels all along them; a line moved by a pixel or a missing tick label makes a cluster
/// of strong errors that the worst tile catches where the mean over a mostly white plot hardly
/// moves.
const MAX_MEAN: f64 = 0.004;
const TILE: usize = 16;
const MAX_TILE_MEAN: f64 = 0.12;

/// FLIP of `actual` against `expected`: (mean, worst tile mean, max).
fn flip(expected: &RgbaImage, actual: &RgbaImage) -> (f64, f64, f32) {
    assert_eq!(expected.dimensions(), actual.dimensions());
    let (w, h) = (expected.width() as usize, expected.height() as usize);
    let win = wmr_app::compare::flip::Window {
        x0: 0,
        y0: 0,
        x1: w,
        y1: h,
    };
    let map = wmr_app::compare::flip::error_map(expected, actual, win);
    let mean = map.iter().map(|v| f64::from(*v)).sum::<f64>() / map.len() as f64;
    let mut worst_tile = 0.0f64;
    for ty in (0..h.saturating_sub(TILE) + 1).step_by(TILE / 2) {
        for tx in (0..w.saturating_sub(TILE) + 1).step_by(TILE / 2) {
            let sum: f64 = (ty..ty + TILE)
                .flat_map(|y| map[y * w + tx..y * w + tx + TILE].iter())
                .map(|v| f64::from(*v))
                .sum();
            worst_tile = worst_tile.max(sum / (TILE * TILE) as f64);
        }
    }
    let max = map.iter().copied().fold(0.0f32, f32::max);
    (mean, worst_tile, max)
}

fn within_tolerance(stats: (f64, f64, f32)) -> bool {
    stats.0 <= MAX_MEAN && stats.1 <= MAX_TILE_MEAN
}

/// The SVG drawn by resvg at its own size, with the embedded font only.
fn rasterize(svg: &str) -> RgbaImage {
    let tree = wmr_app::vector::pdf::parse(svg).unwrap();
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height()).unwrap();
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    // The plot's background is opaque, so premultiplied bytes are straight ones.
    RgbaImage::from_raw(size.width(), size.height(), pixmap.take()).unwrap()
}

fn png(scene: &Scene) -> RgbaImage {
    wmr_app::raster::render_scene(scene).unwrap()
}

/// The summary plots of a built-in scenario at `font_scale`, as (name, scene).
fn plot_scenes(name: &str, font_scale: f32) -> Vec<(String, Scene)> {
    let mut s = Scenario::from_path_or_builtin(name).unwrap();
    s.render.font_scale = font_scale;
    let run = s.simulation.run().unwrap();
    let (w, h) = (s.render.plot_width, s.render.plot_height);
    summary_plots(&s.simulation, &run, &s.render, w, h)
        .into_iter()
        .map(|p| (format!("{name}/{}", p.name), p.figure.scene()))
        .collect()
}

fn texts(scene: &Scene) -> Vec<String> {
    scene
        .items
        .iter()
        .filter_map(|p| match p {
            Primitive::Text { text, .. } if !text.is_empty() => Some(text.clone()),
            _ => None,
        })
        .collect()
}

/// Every string usvg laid out as text, in document order.
fn svg_texts(group: &usvg::Group, out: &mut Vec<String>) {
    for node in group.children() {
        match node {
            usvg::Node::Group(g) => svg_texts(g, out),
            usvg::Node::Text(t) => out.push(t.chunks().iter().map(|c| c.text()).collect()),
            _ => {}
        }
    }
}

#[test]
fn svg_plots_rasterize_to_the_png_plots() {
    let cases = [
        ("lecture10-spiral", 1.0),
        ("mecanum-square", 1.0),
        ("pucp-profile", 1.0),
        ("lecture10-tracking", 1.0),
        ("car-circle", 1.5),
    ];
    let mut worst = (0.0f64, 0.0f64, 0.0f32);
    let mut failed = Vec::new();
    for (name, scale) in cases {
        for (plot, scene) in plot_scenes(name, scale) {
            let svg = wmr_app::vector::to_svg(&scene);
            let stats = flip(&png(&scene), &rasterize(&svg));
            eprintln!(
                "{plot} (font_scale {scale}): FLIP mean {:.5}, worst tile {:.4}, max {:.3}",
                stats.0, stats.1, stats.2
            );
            if !within_tolerance(stats) {
                failed.push(format!("{plot} at font_scale {scale}: {stats:?}"));
            }
            worst = (
                worst.0.max(stats.0),
                worst.1.max(stats.1),
                worst.2.max(stats.2),
            );
        }
    }
    eprintln!("worst: {worst:?}");
    // What writing a run's vector plots costs (printed; the test profile builds wmr at -O1).
    let scenes = plot_scenes("lecture10-spiral", 1.0);
    let start = std::time::Instant::now();
    let svgs: Vec<String> = scenes
        .iter()
        .map(|(_, s)| wmr_app::vector::to_svg(s))
        .collect();
    let svg_time = start.elapsed();
    let pdf_bytes: usize = svgs
        .iter()
        .map(|s| wmr_app::vector::svg_to_pdf(s).unwrap().len())
        .sum();
    let svg_bytes: usize = svgs.iter().map(String::len).sum();
    eprintln!(
        "lecture10-spiral, {} plots: SVG {svg_time:?} ({svg_bytes} bytes), PDF {:?} more ({pdf_bytes} bytes)",
        scenes.len(),
        start.elapsed() - svg_time
    );
    // WMR_VECTOR_LOOK=DIR keeps one run's PNG, SVG, SVG raster and PDF plots to look at.
    if let Ok(dir) = std::env::var("WMR_VECTOR_LOOK") {
        for (plot, scene) in plot_scenes(
            &std::env::var("WMR_VECTOR_LOOK_SCENARIO").unwrap_or("lecture10-spiral".into()),
            1.0,
        ) {
            let base = Path::new(&dir).join(plot.replace('/', "-"));
            let svg = wmr_app::vector::to_svg(&scene);
            png(&scene).save(base.with_extension("png")).unwrap();
            rasterize(&svg)
                .save(base.with_extension("svg.png"))
                .unwrap();
            std::fs::write(base.with_extension("svg"), &svg).unwrap();
            let pdf = wmr_app::vector::svg_to_pdf(&svg).unwrap();
            std::fs::write(base.with_extension("pdf"), pdf).unwrap();
        }
    }
    assert!(failed.is_empty(), "over the tolerance: {failed:#?}");
}

#[test]
fn a_wrong_svg_fails_the_tolerance() {
    let (_, scene) = plot_scenes("lecture10-spiral", 1.0)
        .into_iter()
        .find(|(n, _)| n.ends_with("/path"))
        .unwrap();
    let expected = png(&scene);
    // The longest polyline (the path) moved one pixel to the right.
    let mut shifted = scene.clone();
    let longest = (0..shifted.items.len())
        .max_by_key(|&i| match &shifted.items[i] {
            Primitive::Polyline { points, .. } => points.len(),
            _ => 0,
        })
        .unwrap();
    if let Primitive::Polyline { points, .. } = &mut shifted.items[longest] {
        points.iter_mut().for_each(|p| p[0] += 1.0);
    }
    // The shortest piece of text (a tick label) left out.
    let mut missing = scene.clone();
    let shortest = (0..missing.items.len())
        .filter(|&i| matches!(&missing.items[i], Primitive::Text { text, .. } if !text.trim().is_empty()))
        .min_by_key(|&i| match &missing.items[i] {
            Primitive::Text { text, .. } => text.chars().count(),
            _ => usize::MAX,
        })
        .unwrap();
    missing.items.remove(shortest);
    // Text one pixel low.
    let mut low = scene.clone();
    for p in &mut low.items {
        if let Primitive::Text { pos, .. } = p {
            pos[1] += 1.0;
        }
    }
    for (what, wrong) in [
        ("shifted path", shifted),
        ("missing tick label", missing),
        ("low text", low),
    ] {
        let stats = flip(&expected, &rasterize(&wmr_app::vector::to_svg(&wrong)));
        eprintln!("{what}: {stats:?}");
        assert!(!within_tolerance(stats), "{what} passed: {stats:?}");
    }
}

#[test]
fn svg_holds_the_plot_strings_as_text_in_the_embedded_font() {
    for (plot, scene) in plot_scenes("mecanum-square", 1.0) {
        let svg = wmr_app::vector::to_svg(&scene);
        assert!(
            svg.contains("font-family=\"DejaVu Sans, sans-serif\""),
            "{plot}"
        );
        // Paths are the dashed lines' strokes only: text is not outlines.
        let filled_paths = svg
            .lines()
            .filter(|l| l.starts_with("<path") && l.contains(" fill="));
        assert_eq!(filled_paths.count(), 0, "{plot}");
        let tree = wmr_app::vector::pdf::parse(&svg).unwrap();
        let mut found = Vec::new();
        svg_texts(tree.root(), &mut found);
        assert_eq!(found, texts(&scene), "{plot}");
        // And as the raw document says it, escaped.
        for t in texts(&scene) {
            assert!(
                svg.contains(&format!(">{}</text>", wmr_app::vector::svg::escape(&t))),
                "{plot}: {t}"
            );
        }
    }
}

/// Whether poppler's tool `name` is installed; with `CI` set it must be (`.ci/run` installs
/// poppler-utils), so a missing one fails rather than skips there.
fn tool(name: &str) -> bool {
    let found = Command::new(name).arg("-v").output().is_ok();
    assert!(
        found || std::env::var_os("CI").is_none(),
        "CI is set but {name} is not installed (.ci/run installs poppler-utils)"
    );
    found
}

#[test]
fn pdf_is_one_page_of_the_plot_size_with_the_font_embedded() {
    let (plot, scene) = plot_scenes("lecture10-spiral", 1.0).remove(0);
    let svg = wmr_app::vector::to_svg(&scene);
    let pdf = wmr_app::vector::svg_to_pdf(&svg).unwrap();
    assert!(pdf.starts_with(b"%PDF-"), "{plot}");
    assert_eq!(
        pdf,
        wmr_app::vector::svg_to_pdf(&svg).unwrap(),
        "same bytes twice"
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plot.pdf");
    std::fs::write(&path, &pdf).unwrap();
    // 800 x 600 px at 96 px to the inch: 600 x 450 pt.
    let (pw, ph) = (scene.width as f32 * 0.75, scene.height as f32 * 0.75);
    if tool("pdfinfo") {
        let out = Command::new("pdfinfo").arg(&path).output().unwrap();
        let info = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{info}");
        assert!(
            info.lines()
                .any(|l| l.starts_with("Pages:") && l.ends_with(" 1")),
            "{info}"
        );
        let size = info
            .lines()
            .find(|l| l.starts_with("Page size:"))
            .expect(&info);
        let size: Vec<&str> = size.split_whitespace().collect();
        assert_eq!(
            size[2..],
            [pw.to_string().as_str(), "x", ph.to_string().as_str(), "pts"],
            "{info}"
        );
    } else {
        eprintln!("pdfinfo not installed: page count and size not checked");
    }
    if tool("pdffonts") {
        let out = Command::new("pdffonts").arg(&path).output().unwrap();
        let fonts = String::from_utf8_lossy(&out.stdout);
        let dejavu = fonts
            .lines()
            .find(|l| l.contains("DejaVuSans"))
            .expect(&fonts);
        // name, type, encoding, emb, sub, uni, object ID: embedded and subset.
        assert!(dejavu.contains(" yes yes "), "{fonts}");
    } else {
        eprintln!("pdffonts not installed: font embedding not checked");
    }
    if tool("pdftoppm") {
        let prefix = dir.path().join("page");
        let st = Command::new("pdftoppm")
            .args(["-r", "96", "-png", "-singlefile"])
            .arg(&path)
            .arg(&prefix)
            .status()
            .unwrap();
        assert!(st.success());
        let page = image::open(dir.path().join("page.png")).unwrap().to_rgba8();
        let stats = flip(&png(&scene), &page);
        eprintln!("{plot}: PDF by pdftoppm against the PNG: {stats:?}");
        // Poppler strokes thin lines wider (stroke adjustment) and anti-aliases its own way, so
        // only the mean is held, and looser (0.018 measured).
        assert!(stats.0 <= 0.03, "{plot}: {stats:?}");
    } else {
        eprintln!("pdftoppm not installed: the PDF's pixels not compared");
    }
}

fn read_all(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir.join("plots"))
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

#[test]
fn wmr_run_writes_every_plot_as_svg_and_pdf_the_same_bytes_each_time() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for out in [&a, &b] {
        let args = [
            "run",
            "pucp-profile",
            "--plots-only",
            "--svg",
            "--pdf",
            "--renderer",
            "cpu",
        ];
        let o = common::wmr_within(
            dir.path(),
            &[&args[..], &["-q", "--out", out.to_str().unwrap()]].concat(),
            std::time::Duration::from_secs(120),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let files = read_all(&a);
    assert_eq!(files, read_all(&b), "two processes, the same bytes");
    let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    let pngs: Vec<&str> = names
        .iter()
        .filter_map(|n| n.strip_suffix(".png"))
        .collect();
    assert!(pngs.len() >= 3, "{names:?}");
    for p in &pngs {
        assert!(
            names.contains(&format!("{p}.svg").as_str())
                && names.contains(&format!("{p}.pdf").as_str()),
            "{names:?}"
        );
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    let listed: Vec<&str> = summary["plots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let want: Vec<String> = pngs
        .iter()
        .flat_map(|p| ["png", "svg", "pdf"].map(|e| format!("plots/{p}.{e}")))
        .collect::<Vec<_>>();
    let mut sorted = listed.clone();
    sorted.sort();
    let mut want_sorted = want.clone();
    want_sorted.sort();
    assert_eq!(sorted, want_sorted);
    // Each plot's files together: png, svg, pdf.
    assert!(
        listed
            .chunks(3)
            .all(|c| c[0].ends_with(".png") && c[1].ends_with(".svg") && c[2].ends_with(".pdf")),
        "{listed:?}"
    );
}

#[test]
fn vector_plots_need_plots_to_draw() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    for flag in ["--svg", "--pdf"] {
        let args = [
            "run",
            "lecture10-straight",
            "--no-render",
            flag,
            "--out",
            out.to_str().unwrap(),
        ];
        let o = common::wmr_within(dir.path(), &args, std::time::Duration::from_secs(60));
        assert_eq!(o.status.code(), Some(2), "{flag}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("--no-render"),
            "{flag}"
        );
        assert!(!out.exists());
    }
}
