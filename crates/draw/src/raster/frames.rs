//! Renders every frame of a [`FramePlan`] on the CPU, frames in parallel on all cores, handed
//! to the [`FrameSink`] on the workers that draw them or in order (the CPU renderer's
//! [`crate::renderer::Renderer::frames`]).
//!
//! The static layers are drawn once: under the path (axes, grid, reference) alone, and with
//! the layer over it (box, ticks, labels). The path and the robot are clipped to the
//! plot, so outside the plot a frame is the static layers; each frame copies those there and
//! the under layer with the path so far inside the plot (each worker keeps that layer and
//! extends it by each frame's new piece of path), then draws the other runs' paths (runs drawn
//! together), the robot, the other runs' robots (later runs over earlier ones) and the over
//! layer's
//! primitives that reach into the plot, puts the static layers back outside the plot (where
//! those primitives drew a second time), and draws the overlay (title, marks) and last the
//! legend, over every mark. That gives
//! the same pixels as drawing every layer whole ([`render_frame_whole`], which the tests
//! compare it with) without redrawing the tick labels or the whole path every frame. A frame's
//! pixels follow from the plan alone (the same layers, the same pieces of path in the same
//! order) whichever worker takes it, so the bytes do not depend on the number of threads or
//! their timing. At most [`WINDOW_PER_THREAD`] frames per worker are ahead of the sink, so
//! memory stays bounded however long the run, and large frames are drawn by fewer workers
//! ([`workers_within_budget`]), so it stays bounded however large the frames.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::sync_channel;
use std::sync::{Condvar, Mutex};

use super::{Canvas, RasterError, pixel_span};
use crate::draw::Primitive;
use crate::renderer::{FrameError, FrameSink, FrameSinkHere, Refused};
use crate::view::FramePlan;
use wmr_base::color::WHITE;
use wmr_model::kinematics::Trajectory;

/// Frames each worker may have rendered ahead of the one the sink takes next.
pub const WINDOW_PER_THREAD: usize = 2;

/// Bytes the workers' own canvases (two frames each: the frame and the path so far) and the
/// frames they may have ahead of an ordered sink take at most, all workers together: frames
/// of 800 x 800 are drawn on every core, frames of 4096 x 4096 or more by one worker.
pub const WORKER_BUDGET_BYTES: u64 = 384 << 20;

/// How many of `threads` workers draw frames of `width` x `height` (at least one), so that
/// their frames stay within [`WORKER_BUDGET_BYTES`]; `ordered` when the frames are also
/// handed over in order (each worker then has up to [`WINDOW_PER_THREAD`] more).
pub fn workers_within_budget(width: u32, height: u32, threads: usize, ordered: bool) -> usize {
    let frame = 4 * u64::from(width) * u64::from(height);
    let per_worker = frame.max(1) * (2 + if ordered { WINDOW_PER_THREAD as u64 } else { 0 });
    let fit = usize::try_from(WORKER_BUDGET_BYTES / per_worker).unwrap_or(usize::MAX);
    fit.clamp(1, threads.max(1))
}

/// The workers that draw `plan`'s frames: at most `threads`, the frames and the budget allow.
fn worker_count(plan: &FramePlan, threads: usize, ordered: bool) -> usize {
    let fit = workers_within_budget(plan.width, plan.height, threads, ordered);
    fit.clamp(1, plan.rows.len().max(1))
}

/// Which frames are taken and which the sink has had, shared by the workers.
struct Progress {
    next: usize,
    emitted: usize,
    stop: bool,
}

/// Where the finished frames go: to the sink's [`FrameSinkHere::write_here`] on the worker
/// that drew each (in any order, no copy) when it has one, and as images in index order to
/// [`FrameSink::push`] (or, with `here`, [`FrameSinkHere::push_in_order`]) when it needs them.
#[derive(Clone, Copy)]
struct Outputs<'a> {
    sink: &'a dyn FrameSink,
    here: Option<&'a dyn FrameSinkHere>,
}

impl Outputs<'_> {
    /// Whether frames go to the sink as images in index order.
    fn ordered(&self) -> bool {
        self.here.is_none_or(|h| h.wants_in_order())
    }

    /// Whether the workers skip the frames the sink does not want: only when nothing waits for
    /// every frame in order.
    fn skips(&self, frame: usize) -> bool {
        !self.ordered() && !self.sink.wants(frame)
    }

    /// Frame `frame` as an image, in order.
    fn push(&self, frame: usize, img: image::RgbaImage) -> Result<(), Refused> {
        match self.here {
            Some(h) => h.push_in_order(frame, img),
            None if self.sink.wants(frame) => self.sink.push(frame, img),
            None => Ok(()),
        }
    }
}

/// Draws the frames of `plan` on `threads` workers (at least one) into `sink`: the
/// [`crate::renderer::Renderer::frames`] of [`super::CpuRenderer`]. With
/// [`FrameSink::here`], each worker hands the frames it drew to the sink's
/// [`FrameSinkHere::write_here`] (only the frames the sink wants, unless it also wants them
/// in order); the frames are copied into images, in index order on the calling thread, only
/// for a sink that takes them so. The path still grows through every frame, so each drawn
/// frame is the one a whole run draws.
pub(super) fn render(
    plan: &FramePlan,
    traj: &Trajectory,
    threads: usize,
    sink: &dyn FrameSink,
) -> Result<(), FrameError> {
    let outputs = Outputs {
        sink,
        here: sink.here(),
    };
    let layers = FrameLayers::new(plan)?;
    let count = plan.rows.len();
    let ordered = outputs.ordered();
    let threads = worker_count(plan, threads, ordered);
    // Without an ordered sink nothing waits for frames in order: no window.
    let window = match ordered {
        true => WINDOW_PER_THREAD * threads,
        false => usize::MAX,
    };
    let progress = Mutex::new(Progress {
        next: 0,
        emitted: 0,
        stop: false,
    });
    let turn = Condvar::new();
    let pool: Mutex<Vec<image::RgbaImage>> = Mutex::new(Vec::new());
    let refused_here = AtomicBool::new(false);
    let (tx, rx) = sync_channel::<(usize, image::RgbaImage)>(WINDOW_PER_THREAD * threads);
    std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                let tx = tx.clone();
                let (progress, turn, pool, layers) = (&progress, &turn, &pool, &layers);
                let refused_here = &refused_here;
                s.spawn(move || {
                    // A worker that panics stops the others, which would wait forever for the
                    // frame it took.
                    let _stop = StopOnPanic { progress, turn };
                    let mut canvas = layers.under.clone();
                    let mut trail = Trail::new(&layers.under);
                    let mut previous = None;
                    while let Some(frame) = take(progress, turn, count, window) {
                        if outputs.skips(frame) {
                            continue;
                        }
                        trail.extend_to(plan, frame);
                        layers.draw(&mut canvas, &trail.canvas, plan, traj, previous, frame);
                        previous = Some(frame);
                        let rgba = canvas.rgba();
                        if let Some(here) = outputs.here
                            && here
                                .write_here(frame, plan.width, plan.height, &rgba)
                                .is_err()
                        {
                            refused_here.store(true, Ordering::Relaxed);
                            lock(progress).stop = true;
                            turn.notify_all();
                            break;
                        }
                        if ordered && tx.send((frame, copied(pool, plan, rgba))).is_err() {
                            break;
                        }
                    }
                })
            })
            .collect();
        drop(tx);
        let mut emitted = 0;
        let mut result = Ok(());
        if ordered {
            let mut ready = BTreeMap::new();
            'receive: for (frame, img) in rx.iter() {
                ready.insert(frame, img);
                while let Some(img) = ready.remove(&emitted) {
                    if outputs.push(emitted, img).is_err() {
                        result = Err(FrameError::Refused);
                        break 'receive;
                    }
                    emitted += 1;
                    if let Some(img) = sink.spare() {
                        lock(&pool).push(img);
                    }
                    lock(&progress).emitted = emitted;
                    turn.notify_all();
                }
            }
            lock(&progress).stop = true;
            turn.notify_all();
        }
        drop(rx);
        let panicked = workers.into_iter().any(|w| w.join().is_err());
        if refused_here.load(Ordering::Relaxed) {
            return Err(FrameError::Refused);
        }
        if panicked {
            return Err(FrameError::Panicked);
        }
        let done = if ordered {
            emitted
        } else {
            lock(&progress).next
        };
        if result.is_ok() && done < count {
            result = Err(FrameError::Panicked);
        }
        result
    })
}

/// A frame's bytes in an image, one of `pool`'s when it has one of the frame's size.
fn copied(
    pool: &Mutex<Vec<image::RgbaImage>>,
    plan: &FramePlan,
    rgba: std::borrow::Cow<'_, [u8]>,
) -> image::RgbaImage {
    let mut img = lock(pool).pop().unwrap_or_default();
    if img.dimensions() == (plan.width, plan.height) {
        img.copy_from_slice(&rgba);
        img
    } else {
        image::RgbaImage::from_raw(plan.width, plan.height, rgba.into_owned())
            .expect("the canvas has the plan's size")
    }
}

/// The static layers of a run's frames, drawn once.
struct FrameLayers {
    /// White, then the under layer.
    under: Canvas,
    /// The under layer, then the over layer.
    both: Canvas,
    /// The pixels of the plot, where the path and robot are drawn.
    plot: (u32, u32, u32, u32),
    /// The over layer's primitives that reach into the plot (drawn whole: a clip would round
    /// their edges differently from the whole frame's).
    over_in_plot: Vec<Primitive>,
    /// The pixels those primitives may touch.
    over_reach: (u32, u32, u32, u32),
    /// The pixels the legend (drawn last, whole, over the overlay) may touch.
    legend_reach: (u32, u32, u32, u32),
}

impl FrameLayers {
    fn new(plan: &FramePlan) -> Result<Self, RasterError> {
        let mut under = Canvas::new(plan.width, plan.height, WHITE)?;
        under.draw(&plan.under);
        let mut both = under.clone();
        both.draw(&plan.over);
        let plot = plan.axes.plot;
        let over_in_plot: Vec<Primitive> = plan
            .over
            .iter()
            .filter(|p| p.bounds().is_none_or(|b| b.meets(&plot)))
            .cloned()
            .collect();
        let (w, h) = (plan.width, plan.height);
        let over_reach = reach(&over_in_plot, w, h);
        Ok(Self {
            plot: pixel_span(plot, w, h),
            over_reach,
            legend_reach: reach(&plan.legend_layer, w, h),
            under,
            both,
            over_in_plot,
        })
    }

    /// Frame `frame` into `canvas`, from `trail` (the under layer with the path up to it).
    /// `canvas` holds frame `previous` when there is one: then outside the plot it differs
    /// from the static layers only where that frame's overlay (the title) drew, which is
    /// put back; otherwise it is composed whole.
    fn draw(
        &self,
        canvas: &mut Canvas,
        trail: &Canvas,
        plan: &FramePlan,
        traj: &Trajectory,
        previous: Option<usize>,
        frame: usize,
    ) {
        let (w, h) = (plan.width, plan.height);
        match previous {
            None => canvas.compose(&self.both, trail, self.plot),
            Some(p) => {
                canvas.copy_inside(trail, self.plot);
                for item in plan.overlay(traj, p) {
                    canvas.copy_outside(&self.both, reach(&[item], w, h), self.plot);
                }
                // Where the legend reaches past the plot (a legend taller than a small plot).
                canvas.copy_outside(&self.both, self.legend_reach, self.plot);
            }
        }
        canvas.draw(&plan.companion_paths(frame));
        canvas.draw(&plan.robot_primitives(frame));
        canvas.draw(&plan.companion_robots(frame));
        canvas.draw(&self.over_in_plot);
        canvas.copy_outside(&self.both, self.over_reach, self.plot);
        canvas.draw(&plan.overlay(traj, frame));
        canvas.draw(&plan.legend_layer);
    }
}

/// The whole pixels `items` may touch, as a span (x0, y0, x1, y1) within a `w` x `h` image;
/// the whole image for an item without finite bounds.
fn reach(items: &[Primitive], w: u32, h: u32) -> (u32, u32, u32, u32) {
    let mut span: Option<(u32, u32, u32, u32)> = None;
    for item in items {
        let b = match item.bounds() {
            Some(b) => b,
            None => return (0, 0, w, h),
        };
        let x0 = b.x0.floor().clamp(0.0, w as f32) as u32;
        let y0 = b.y0.floor().clamp(0.0, h as f32) as u32;
        let x1 = (b.x1.ceil().clamp(0.0, w as f32) as u32).max(x0);
        let y1 = (b.y1.ceil().clamp(0.0, h as f32) as u32).max(y0);
        span = Some(match span {
            None => (x0, y0, x1, y1),
            Some(s) => (s.0.min(x0), s.1.min(y0), s.2.max(x1), s.3.max(y1)),
        });
    }
    span.unwrap_or((0, 0, 0, 0))
}

/// Frame `frame` drawn layer by layer over the whole image, as the GPU path draws a frame:
/// the reference the composed frames of [`super::CpuRenderer`] are tested against.
pub fn render_frame_whole(
    plan: &FramePlan,
    traj: &Trajectory,
    frame: usize,
) -> Result<image::RgbaImage, RasterError> {
    let mut canvas = Canvas::new(plan.width, plan.height, WHITE)?;
    canvas.draw(&plan.under);
    for f in 0..=frame {
        canvas.draw(&plan.path_piece(f));
    }
    canvas.draw(&plan.companion_paths(frame));
    canvas.draw(&plan.robot_primitives(frame));
    canvas.draw(&plan.companion_robots(frame));
    canvas.draw(&plan.over);
    canvas.draw(&plan.overlay(traj, frame));
    canvas.draw(&plan.legend_layer);
    Ok(canvas.to_image())
}

/// A worker's under layer with the path drawn so far: extended piece by piece as the worker
/// takes later frames (each worker takes frames in increasing order), so no frame strokes the
/// whole path again. The pieces are those of every frame up to the current one, in order, so
/// the pixels are the same whichever frames a worker took before.
struct Trail {
    canvas: Canvas,
    /// Pieces of frames before this one are drawn.
    next: usize,
}

impl Trail {
    fn new(under: &Canvas) -> Self {
        Self {
            canvas: under.clone(),
            next: 0,
        }
    }

    fn extend_to(&mut self, plan: &FramePlan, frame: usize) {
        while self.next <= frame {
            self.canvas.draw(&plan.path_piece(self.next));
            self.next += 1;
        }
    }
}

struct StopOnPanic<'a> {
    progress: &'a Mutex<Progress>,
    turn: &'a Condvar,
}

impl Drop for StopOnPanic<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            lock(self.progress).stop = true;
            self.turn.notify_all();
        }
    }
}

/// The next frame for a worker, once it is within the window of the sink; `None` when all are
/// taken or the run stopped.
fn take(progress: &Mutex<Progress>, turn: &Condvar, count: usize, window: usize) -> Option<usize> {
    let mut p = lock(progress);
    loop {
        if p.stop || p.next >= count {
            return None;
        }
        if p.next < p.emitted + window {
            p.next += 1;
            return Some(p.next - 1);
        }
        p = turn.wait(p).unwrap_or_else(|e| e.into_inner());
    }
}

/// Locks a mutex; a worker that panicked while holding it left nothing half-written that
/// matters here (its frame is simply missing, which the caller reports).
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}
