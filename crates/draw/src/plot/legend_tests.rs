//! Tests of legend placement ([`super::Legend::place`]) and of the legend's box.

use super::*;
use crate::plot::{AxesSpec, Style};

fn axes() -> AxesLayout {
    AxesLayout::new(
        Rect::new(0.0, 0.0, 800.0, 800.0),
        &AxesSpec {
            limits: Some([0.0, 10.0, 0.0, 10.0]),
            equal: true,
            grid: true,
            ..Default::default()
        },
        Style::for_size(800, 800),
    )
}

fn entries() -> Vec<LegendEntry> {
    vec![
        LegendEntry {
            label: "MR".into(),
            swatch: Swatch::Patch {
                fill: [0.0, 1.0, 0.0, 1.0],
            },
        },
        LegendEntry {
            label: "Path".into(),
            swatch: Swatch::Line {
                color: [0.0, 0.0, 1.0, 1.0],
                width_px: 2.0,
                dash: None,
            },
        },
    ]
}

/// The legend's box at a compass place.
fn at(l: &Legend, a: &AxesLayout, place: LegendPlace) -> Rect {
    l.rect_at(a, place).unwrap()
}

/// A cover of the plot with a data line (the style's width) through each of `lines`.
fn with_lines(a: &AxesLayout, lines: &[Vec<[f32; 2]>]) -> Cover {
    let mut c = Cover::new(a.plot);
    for l in lines {
        c.add_line(l, a.style.data_line_px, false);
    }
    c
}

/// A horizontal data line across the whole plot at pixel row `y`.
fn row(a: &AxesLayout, y: f32) -> Vec<[f32; 2]> {
    vec![[a.plot.x0, y], [a.plot.x1, y]]
}

#[test]
fn places_in_matlab_order_of_preference() {
    let names: Vec<_> = LegendPlace::ALL.iter().map(|p| p.name()).collect();
    assert_eq!(
        names,
        [
            "northeast",
            "northwest",
            "southeast",
            "southwest",
            "north",
            "south",
            "east",
            "west"
        ]
    );
    assert_eq!(LegendPlace::Best.name(), "best");
}

#[test]
fn empty_plot_gets_the_matlab_default_corner() {
    let a = axes();
    let l = Legend::new(entries(), &a);
    let (place, r) = l.place(&a, &Cover::new(a.plot));
    assert_eq!(place, LegendPlace::NorthEast);
    assert_eq!(r, at(&l, &a, LegendPlace::NorthEast));
    assert!(r.x1 < a.plot.x1 && r.y0 > a.plot.y0 && r.x0 > 0.5 * (a.plot.x0 + a.plot.x1));
}

#[test]
fn legend_moves_away_from_data() {
    let a = axes();
    let l = Legend::new(entries(), &a);
    // Data filling the upper right quarter and the lower left: the free corner is NW or SE.
    let mut c = Cover::new(a.plot);
    for i in 0..50 {
        for j in 0..50 {
            let (x, y) = (5.0 + 0.1 * i as f64, 5.0 + 0.1 * j as f64);
            c.add_dot(a.to_px(x, y), 1.0);
            c.add_dot(a.to_px(x - 5.0, y - 5.0), 1.0);
        }
    }
    let (place, r) = l.place(&a, &c);
    assert_eq!(place, LegendPlace::NorthWest);
    assert_eq!(c.covered(r.grown(l.clearance)), 0);
}

/// A line across the top of the plot (under the northern corners) and one across the bottom
/// (under the southern ones), `shift` px lower: no corner is free, the band between is.
fn top_and_bottom(a: &AxesLayout, l: &Legend, shift: f32) -> Cover {
    let ne = at(l, a, LegendPlace::NorthEast);
    let se = at(l, a, LegendPlace::SouthEast);
    with_lines(
        a,
        &[
            row(a, 0.5 * (ne.y0 + ne.y1) + shift),
            row(a, 0.5 * (se.y0 + se.y1) + shift),
        ],
    )
}

#[test]
fn a_line_through_the_top_right_corner_sends_the_legend_to_the_free_space_below_it() {
    let a = axes();
    let l = Legend::new(entries(), &a);
    let c = top_and_bottom(&a, &l, 0.0);
    for p in LegendPlace::ALL[..4].iter() {
        assert!(c.covered(at(&l, &a, *p)) > 0, "{p:?} is covered");
    }
    let (place, r) = l.place(&a, &c);
    let ne = at(&l, &a, LegendPlace::NorthEast);
    // The free place nearest the preferred corner: on the right, just below the line.
    assert_eq!(place, LegendPlace::Best);
    assert_eq!(c.covered(r.grown(l.clearance)), 0, "{r:?} hides a line");
    assert_eq!(r.x1, ne.x1, "right-aligned as the corner");
    let line = 0.5 * (ne.y0 + ne.y1);
    assert!(
        r.y0 > line && r.y0 < line + 0.5 * l.size.1 + 2.0 * l.clearance + GRID_FONT * 17.0,
        "just below the line: {r:?}, line at {line}"
    );
}

#[test]
fn near_identical_data_keep_the_same_place() {
    let a = axes();
    let l = Legend::new(entries(), &a);
    // The free-band case: lines moved a fraction of a pixel (another integrator, a sweep's
    // neighbouring variant) keep the legend where it was.
    let first = l.place(&a, &top_and_bottom(&a, &l, 0.0));
    for shift in [-0.4, -0.2, 0.2, 0.4] {
        assert_eq!(
            l.place(&a, &top_and_bottom(&a, &l, shift)),
            first,
            "{shift}"
        );
    }
    // The crowded case: lines every 9 px, moved a little, keep the preferred corner.
    for shift in [0.0, 0.3, 1.0, 2.5] {
        let rows: Vec<_> = (0..80)
            .map(|k| row(&a, a.plot.y0 + 3.0 + shift + 9.0 * k as f32))
            .collect();
        let (place, _) = l.place(&a, &with_lines(&a, &rows));
        assert_eq!(place, LegendPlace::NorthEast, "{shift}");
    }
}

#[test]
fn dense_data_everywhere_keep_the_preferred_corner() {
    let a = axes();
    let l = Legend::new(entries(), &a);
    // A zig-zag over the whole plot: every place hides some of it and none clearly less than
    // the corner.
    let p = a.plot;
    let zig: Vec<[f32; 2]> = (0..=140)
        .map(|i| {
            let x = p.x0 + p.width() * i as f32 / 140.0;
            [x, if i % 2 == 0 { p.y0 } else { p.y1 }]
        })
        .collect();
    let c = with_lines(&a, &[zig]);
    assert!(
        LegendPlace::ALL
            .iter()
            .all(|&q| c.covered(at(&l, &a, q)) > 0)
    );
    assert_eq!(l.place(&a, &c).0, LegendPlace::NorthEast);
}

#[test]
fn a_curve_grazing_the_preferred_box_does_not_move_it_when_no_place_is_free() {
    let a = axes();
    let l = Legend::new(entries(), &a);
    let r = at(&l, &a, LegendPlace::NorthEast);
    // Data everywhere but the corner's box and a band below it, and a line from just
    // outside to a few pixels inside the box's lower edge: every shift keeps the legend in
    // the corner.
    let p = a.plot;
    let (w, h) = (p.x1 - r.x0 + 40.0, r.y1 - p.y0 + 40.0);
    for dy in [-3.0, -1.0, -0.5, 0.0, 0.5, 1.0, 3.0] {
        let mut c = with_lines(&a, &[row(&a, r.y1 - dy)]);
        let (mut x, mut y) = (p.x0 + 2.0, p.y0 + 2.0);
        while y < p.y1 {
            while x < p.x1 {
                if !(x > p.x1 - w && y < p.y0 + h) {
                    c.add_dot([x, y], 1.0);
                }
                x += 4.0;
            }
            (x, y) = (p.x0 + 2.0, y + 4.0);
        }
        assert_eq!(l.place(&a, &c).0, LegendPlace::NorthEast, "{dy} px inside");
    }
}

#[test]
fn a_line_under_the_preferred_corner_sends_the_legend_to_a_free_corner() {
    let a = axes();
    let l = Legend::new(entries(), &a);
    let ne = at(&l, &a, LegendPlace::NorthEast);
    // A diagonal from the plot's middle through the northeast corner's box: only grazing
    // it or deep inside, the legend leaves for the next free corner, northwest.
    let p = a.plot;
    let mid = [0.5 * (p.x0 + p.x1), 0.5 * (p.y0 + p.y1)];
    for target in [[ne.x0 + 1.0, ne.y1 - 1.0], [0.5 * (ne.x0 + ne.x1), ne.y0]] {
        let c = with_lines(&a, &[vec![mid, target]]);
        assert!(c.covered(ne) > 0);
        let (place, r) = l.place(&a, &c);
        assert_eq!(place, LegendPlace::NorthWest, "line to {target:?}");
        assert_eq!(c.covered(r), 0);
    }
}

#[test]
fn a_curve_under_the_preferred_box_moves_it() {
    let a = axes();
    let l = Legend::new(entries(), &a);
    let ne = at(&l, &a, LegendPlace::NorthEast);
    // A line through the box's middle (the northwest box covers it too): the legend goes
    // to the first corner that leaves it visible.
    let c = with_lines(&a, &[row(&a, 0.5 * (ne.y0 + ne.y1))]);
    let (place, r) = l.place(&a, &c);
    assert_eq!(place, LegendPlace::SouthEast);
    assert_eq!(c.covered(r), 0);
    // So does a patch of data deep inside the corner's box (a third of its width), though
    // the rest of the plot is empty.
    let (cx, cy) = (0.5 * (ne.x0 + ne.x1), 0.5 * (ne.y0 + ne.y1));
    let mut blob = Cover::new(a.plot);
    blob.add_fill(&[
        [cx - ne.width() / 6.0, cy - 4.0],
        [cx + ne.width() / 6.0, cy - 4.0],
        [cx + ne.width() / 6.0, cy + 4.0],
        [cx - ne.width() / 6.0, cy + 4.0],
    ]);
    assert_ne!(l.place(&a, &blob).0, LegendPlace::NorthEast);
}

#[test]
fn a_legend_that_only_just_fits_between_two_lines_finds_the_gap() {
    let a = axes();
    // Nine entries, as the integrators' twist plot has: a band between two lines only a few
    // pixels taller than the box, with lines above and below filling the rest.
    let many: Vec<LegendEntry> = (0..9)
        .map(|i| LegendEntry {
            label: format!("series {i}"),
            swatch: Swatch::Line {
                color: [0.0, 0.0, 1.0, 1.0],
                width_px: 2.0,
                dash: None,
            },
        })
        .collect();
    let l = Legend::new(many, &a);
    let p = a.plot;
    let top = p.y0 + 40.0;
    let bottom = top + l.size.1 + 2.0 * (0.5 * a.style.data_line_px + cover::AA_PX) + 3.0;
    let mut lines = vec![row(&a, top), row(&a, bottom)];
    let mut y = bottom + 20.0;
    while y < p.y1 {
        lines.push(row(&a, y));
        y += 20.0;
    }
    let c = with_lines(&a, &lines);
    let (_, r) = l.place(&a, &c);
    assert_eq!(c.covered(r), 0, "{r:?} hides a line");
    assert!(
        r.y0 > top && r.y1 < bottom,
        "{r:?} between {top} and {bottom}"
    );
}

#[test]
fn coverage_follows_the_line_not_its_sampling() {
    let a = axes();
    let l = Legend::new(entries(), &a);
    let r = at(&l, &a, LegendPlace::NorthEast);
    let y = 0.5 * (r.y0 + r.y1);
    let (sparse, dense) = (
        with_lines(&a, &[row(&a, y)]),
        with_lines(
            &a,
            &[(0..8000).map(|i| [a.plot.x0 + 0.1 * i as f32, y]).collect()],
        ),
    );
    let ramp = 0.5 * l.size.1.min(l.size.0);
    let (cs, cd) = (sparse.weighted(r, ramp, 8), dense.weighted(r, ramp, 8));
    assert!(cs > 0.0 && (cs - cd).abs() <= 0.02 * cd, "{cs} vs {cd}");
}

#[test]
fn legend_box_fits_its_labels() {
    let a = axes();
    let l = Legend::new(entries(), &a);
    let r = at(&l, &a, LegendPlace::NorthEast);
    let prims = l.primitives(r, &a);
    for p in &prims {
        if let Primitive::Text {
            pos, text, size_px, ..
        } = p
        {
            assert!(pos[0] + measure_label(text, *size_px) <= r.x1, "{text}");
            assert!(pos[1] > r.y0 && pos[1] < r.y1);
        }
    }
    assert_eq!(
        prims
            .iter()
            .filter(|p| matches!(p, Primitive::Text { .. }))
            .count(),
        2
    );
}
