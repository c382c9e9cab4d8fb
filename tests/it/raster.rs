//! The embedded CPU renderer: frames composed from cached layers equal frames drawn whole,
//! the bytes do not depend on the thread count, and primitives land where they should (pixel
//! reads against hand-computed expectations).

use wmr_app::draw::{Anchor, HAnchor, Primitive, Rect, Scene, VAnchor};
use wmr_app::kinematics::Trajectory;
use wmr_app::raster::frames::render_frame_whole;
use wmr_app::raster::{Canvas, CpuRenderer, render_scene};
use wmr_app::renderer::{FrameError, FrameSink, FrameSinkHere, PushFn, Refused, Renderer};
use wmr_app::scenario::{Scenario, builtin};
use wmr_app::view::FramePlan;

/// The CPU renderer on `threads` workers, each frame handed in order to `push`.
fn render_frames(
    plan: &FramePlan,
    traj: &Trajectory,
    threads: usize,
    push: impl FnMut(usize, image::RgbaImage) -> Result<(), Refused> + Send,
) -> Result<(), FrameError> {
    CpuRenderer { threads }.frames(plan, traj, &PushFn::new(push))
}

/// A sink that takes each frame on the worker that drew it, only those `wanted` marks.
struct Here<F> {
    each: F,
    wanted: Option<Vec<bool>>,
}

impl<F: Fn(usize, &[u8]) -> Result<(), Refused> + Sync> FrameSink for Here<F> {
    fn wants(&self, i: usize) -> bool {
        self.wanted.as_ref().is_none_or(|w| w[i])
    }
    fn push(&self, _: usize, _: image::RgbaImage) -> Result<(), Refused> {
        unreachable!("frames come to write_here")
    }
    fn here(&self) -> Option<&dyn FrameSinkHere> {
        Some(self)
    }
}

impl<F: Fn(usize, &[u8]) -> Result<(), Refused> + Sync> FrameSinkHere for Here<F> {
    fn write_here(&self, i: usize, _: u32, _: u32, rgba: &[u8]) -> Result<(), Refused> {
        (self.each)(i, rgba)
    }
    fn wants_in_order(&self) -> bool {
        false
    }
    fn push_in_order(&self, _: usize, _: image::RgbaImage) -> Result<(), Refused> {
        unreachable!("not in order")
    }
}

fn frames(name: &str, threads: usize) -> Vec<image::RgbaImage> {
    let s = Scenario::from_path_or_builtin(name).expect("built-in");
    let run = s.simulation.run().expect("runs");
    let plan = FramePlan::new(&s.simulation, &run, &s.render);
    let mut out = Vec::new();
    render_frames(&plan, &run.trajectory, threads, |i, img| {
        assert_eq!(i, out.len(), "frames arrive in order");
        out.push(img);
        Ok(())
    })
    .unwrap_or_else(|_| panic!("{name}: CPU render failed"));
    assert_eq!(out.len(), plan.rows.len());
    out
}

#[test]
fn composed_frames_equal_frames_drawn_whole_for_every_builtin() {
    for name in builtin::ALL.iter().map(|b| b.name) {
        let s = Scenario::from_path_or_builtin(name).expect("built-in");
        let run = s.simulation.run().expect("runs");
        let plan = FramePlan::new(&s.simulation, &run, &s.render);
        let n = plan.rows.len();
        let mut got = Vec::new();
        render_frames(&plan, &run.trajectory, 2, |i, img| {
            if [0, n / 2, n - 1].contains(&i) {
                got.push((i, img));
            }
            Ok(())
        })
        .unwrap_or_else(|_| panic!("{name}"));
        for (i, img) in got {
            let whole = render_frame_whole(&plan, &run.trajectory, i).expect("draws");
            let differing = img
                .pixels()
                .zip(whole.pixels())
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(differing, 0, "{name} frame {i}: {differing} pixels differ");
        }
    }
}

#[test]
fn bytes_do_not_depend_on_the_thread_count() {
    let one = frames("lecture10-spiral", 1);
    let four = frames("lecture10-spiral", 4);
    assert_eq!(one.len(), four.len());
    for (i, (a, b)) in one.iter().zip(&four).enumerate() {
        assert!(
            a.as_raw() == b.as_raw(),
            "frame {i} differs between 1 and 4 threads"
        );
    }
    // And the frames do change: the robot moves.
    assert!(one[0].as_raw() != one[one.len() - 1].as_raw());
}

#[test]
fn a_sink_that_refuses_stops_the_workers() {
    let s = Scenario::from_path_or_builtin("lecture10-spiral").expect("built-in");
    let run = s.simulation.run().expect("runs");
    let plan = FramePlan::new(&s.simulation, &run, &s.render);
    let mut seen = 0;
    let r = render_frames(&plan, &run.trajectory, 2, |i, _| {
        seen += 1;
        if i == 3 { Err(Refused) } else { Ok(()) }
    });
    assert!(matches!(r, Err(FrameError::Refused)));
    assert_eq!(seen, 4);
}

fn scene(items: Vec<Primitive>) -> image::RgbaImage {
    render_scene(&Scene {
        width: 40,
        height: 30,
        background: [1.0, 1.0, 1.0, 1.0],
        items,
    })
    .expect("draws")
}

#[test]
fn a_filled_rectangle_covers_exactly_its_pixels() {
    let img = scene(vec![Primitive::rect(
        10.0,
        5.0,
        20.0,
        15.0,
        [1.0, 0.0, 0.0, 1.0],
    )]);
    for (x, y, p) in img.enumerate_pixels() {
        let inside = (10..20).contains(&x) && (5..15).contains(&y);
        let want = if inside {
            [255, 0, 0, 255]
        } else {
            [255, 255, 255, 255]
        };
        assert_eq!(p.0, want, "pixel ({x}, {y})");
    }
}

#[test]
fn a_clip_keeps_the_pixels_whose_centres_it_holds() {
    let clip = Rect::new(12.0, 0.0, 15.5, 30.0);
    let img = scene(vec![
        Primitive::rect(0.0, 0.0, 40.0, 30.0, [0.0, 0.0, 1.0, 1.0]).with_clip(clip),
    ]);
    // Centres 12.5, 13.5, 14.5 lie in [12, 15.5); 15.5 does not.
    for x in 0..40 {
        let blue = (12..15).contains(&x);
        assert_eq!(img.get_pixel(x, 10).0[2], 255);
        assert_eq!(
            img.get_pixel(x, 10).0[0],
            if blue { 0 } else { 255 },
            "x = {x}"
        );
    }
}

#[test]
fn a_thick_line_is_as_wide_as_asked_with_butt_ends() {
    let img = scene(vec![Primitive::line(
        vec![[5.0, 15.0], [35.0, 15.0]],
        4.0,
        [0.0, 0.0, 0.0, 1.0],
    )]);
    // Rows 13..17 are covered fully along the line; rows 12 and 17 not at all.
    for y in 0..30 {
        let want = if (13..17).contains(&y) { 0 } else { 255 };
        assert_eq!(img.get_pixel(20, y).0[0], want, "y = {y}");
    }
    // Butt ends: nothing left of x = 5 or right of x = 35.
    assert_eq!(img.get_pixel(4, 15).0[0], 255);
    assert_eq!(img.get_pixel(35, 15).0[0], 255);
    assert_eq!(img.get_pixel(5, 15).0[0], 0);
}

#[test]
fn dashes_leave_gaps_where_the_pattern_says() {
    let img = scene(vec![Primitive::Polyline {
        points: vec![[0.0, 15.0], [40.0, 15.0]],
        width_px: 2.0,
        color: [0.0, 0.0, 0.0, 1.0],
        dash: Some(vec![5.0, 5.0]),
        closed: false,
        clip: None,
    }]);
    let row: Vec<u8> = (0..40).map(|x| img.get_pixel(x, 15).0[0]).collect();
    for x in [1, 2, 3, 11, 12, 13, 21, 22] {
        assert_eq!(row[x], 0, "dash at x = {x}: {row:?}");
    }
    for x in [6, 7, 8, 16, 17, 18] {
        assert_eq!(row[x], 255, "gap at x = {x}: {row:?}");
    }
}

#[test]
fn text_is_drawn_inside_its_measured_box_and_rotated_text_runs_upwards() {
    let text = |rotate_90| Primitive::Text {
        pos: [20.0, 15.0],
        size_px: 12.0,
        text: "Hi".into(),
        tex: false,
        color: [0.0, 0.0, 0.0, 1.0],
        anchor: Anchor::new(HAnchor::Center, VAnchor::Middle),
        rotate_90,
        clip: None,
    };
    for rotate in [false, true] {
        let p = text(rotate);
        let b = p.bounds().expect("has a box");
        let img = scene(vec![p]);
        let inked: Vec<(u32, u32)> = img
            .enumerate_pixels()
            .filter(|(_, _, p)| p.0[0] < 128)
            .map(|(x, y, _)| (x, y))
            .collect();
        assert!(
            inked.len() > 20,
            "rotate {rotate}: {} inked pixels",
            inked.len()
        );
        let (xs, ys): (Vec<u32>, Vec<u32>) = inked.iter().copied().unzip();
        let (w, h) = (
            xs.iter().max().unwrap() - xs.iter().min().unwrap(),
            ys.iter().max().unwrap() - ys.iter().min().unwrap(),
        );
        // "Hi" is wider than tall; turned, taller than wide.
        assert_eq!(w > h, !rotate, "rotate {rotate}: ink is {w} x {h}");
        for (x, y) in inked {
            assert!(
                b.contains([x as f32 + 0.5, y as f32 + 0.5]),
                "({x}, {y}) outside {b:?}"
            );
        }
    }
}

#[test]
fn bad_sizes_are_refused_not_allocated() {
    assert!(Canvas::new(0, 10, [1.0; 4]).is_err());
    assert!(Canvas::new(100_000, 100_000, [1.0; 4]).is_err());
}

#[test]
fn frames_handed_over_in_place_are_the_frames_in_order() {
    use std::collections::BTreeMap;
    use std::sync::Mutex;
    let s = Scenario::from_path_or_builtin("pucp-pursuit").expect("built-in");
    let run = s.simulation.run().expect("runs");
    let plan = FramePlan::new(&s.simulation, &run, &s.render);
    let seen: Mutex<BTreeMap<usize, Vec<u8>>> = Mutex::new(BTreeMap::new());
    let each = |i: usize, rgba: &[u8]| -> Result<(), Refused> {
        assert!(
            seen.lock().unwrap().insert(i, rgba.to_vec()).is_none(),
            "frame {i} twice"
        );
        Ok(())
    };
    let sink = Here { each, wanted: None };
    CpuRenderer { threads: 3 }
        .frames(&plan, &run.trajectory, &sink)
        .unwrap_or_else(|_| panic!("in place"));
    let in_place = seen.into_inner().unwrap();
    assert_eq!(in_place.len(), plan.rows.len());
    let mut ordered = Vec::new();
    render_frames(&plan, &run.trajectory, 1, |_, img| {
        ordered.push(img.into_raw());
        Ok(())
    })
    .unwrap_or_else(|_| panic!("ordered"));
    for (i, bytes) in &in_place {
        assert!(*bytes == ordered[*i], "frame {i} differs");
    }
    // Drawing only some frames gives those frames exactly (the path still grows through all).
    let n = plan.rows.len();
    let mut wanted = vec![false; n];
    for i in [0, n / 3, n - 1] {
        wanted[i] = true;
    }
    let some: Mutex<BTreeMap<usize, Vec<u8>>> = Mutex::new(BTreeMap::new());
    let each_some = |i: usize, rgba: &[u8]| -> Result<(), Refused> {
        some.lock().unwrap().insert(i, rgba.to_vec());
        Ok(())
    };
    let sink = Here {
        each: each_some,
        wanted: Some(wanted),
    };
    CpuRenderer { threads: 2 }
        .frames(&plan, &run.trajectory, &sink)
        .unwrap_or_else(|_| panic!("some frames"));
    let some = some.into_inner().unwrap();
    assert_eq!(some.keys().copied().collect::<Vec<_>>(), [0, n / 3, n - 1]);
    for (i, bytes) in &some {
        assert!(*bytes == ordered[*i], "frame {i} of a partial run differs");
    }
    // A refusal stops the run and is reported as the sink's.
    let refuse = |i: usize, _: &[u8]| if i == 5 { Err(Refused) } else { Ok(()) };
    let sink = Here {
        each: refuse,
        wanted: None,
    };
    let r = CpuRenderer { threads: 2 }.frames(&plan, &run.trajectory, &sink);
    assert!(matches!(r, Err(FrameError::Refused)));
}
