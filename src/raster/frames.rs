//! Renders every frame of a [`FramePlan`] on the CPU, frames in parallel on all cores, handed
//! to the sink in order.
//!
//! The static layers are drawn once: under the path (axes, grid, reference) alone, and with
//! the layer over it (box, ticks, labels, legend). The path and the robot are clipped to the
//! plot, so outside the plot a frame is the static layers; each frame copies those there and
//! the under layer with the path so far inside the plot (each worker keeps that layer and
//! extends it by each frame's new piece of path), then draws the robot and the over layer's
//! primitives that reach into the plot, puts the static layers back outside the plot (where
//! those primitives drew a second time), and draws the overlay (title, marker). That gives
//! the same pixels as drawing every layer whole ([`render_frame_whole`], which the tests
//! compare it with) without redrawing the tick labels or the whole path every frame. A frame's
//! pixels follow from the plan alone (the same layers, the same pieces of path in the same
//! order) whichever worker takes it, so the bytes do not depend on the number of threads or
//! their timing. At most [`WINDOW_PER_THREAD`] frames per worker are ahead of the sink, so
//! memory stays bounded however long the run.

use std::collections::BTreeMap;
use std::sync::mpsc::sync_channel;
use std::sync::{Condvar, Mutex};

use super::{Canvas, RasterError, pixel_span};
use crate::draw::Primitive;
use crate::draw::color::WHITE;
use crate::kinematics::Trajectory;
use crate::view::FramePlan;

/// Frames each worker may have rendered ahead of the one the sink takes next.
pub const WINDOW_PER_THREAD: usize = 2;

/// A failure while rendering frames: the rasterizer's, a worker's panic, or the sink's.
#[derive(Debug)]
pub enum FrameError<E> {
    Raster(RasterError),
    Panicked,
    Sink(E),
}

/// Which frames are taken and which the sink has had, shared by the workers.
struct Progress {
    next: usize,
    emitted: usize,
    stop: bool,
}

/// Draws the frames of `plan` on `threads` workers (at least one) and passes each (index,
/// image) to `sink` in index order; `spare` hands back images the sink is done with, to be
/// filled again.
pub fn render_frames<E>(
    plan: &FramePlan,
    traj: &Trajectory,
    threads: usize,
    mut spare: impl FnMut() -> Option<image::RgbaImage>,
    mut sink: impl FnMut(usize, image::RgbaImage) -> Result<(), E>,
) -> Result<(), FrameError<E>> {
    let layers = FrameLayers::new(plan).map_err(FrameError::Raster)?;
    let count = plan.rows.len();
    let threads = threads.clamp(1, count.max(1));
    let window = WINDOW_PER_THREAD * threads;
    let progress = Mutex::new(Progress {
        next: 0,
        emitted: 0,
        stop: false,
    });
    let turn = Condvar::new();
    let pool: Mutex<Vec<image::RgbaImage>> = Mutex::new(Vec::new());
    let (tx, rx) = sync_channel::<(usize, image::RgbaImage)>(window);
    std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                let tx = tx.clone();
                let (progress, turn, pool, layers) = (&progress, &turn, &pool, &layers);
                s.spawn(move || {
                    // A worker that panics stops the others, which would wait forever for the
                    // frame it took.
                    let _stop = StopOnPanic { progress, turn };
                    let mut canvas = layers.under.clone();
                    let mut trail = Trail::new(&layers.under);
                    while let Some(frame) = take(progress, turn, count, window) {
                        trail.extend_to(plan, frame);
                        layers.draw(&mut canvas, &trail.canvas, plan, traj, frame);
                        // The next frame is drawn into an image the sink is done with.
                        let next = lock(pool).pop().unwrap_or_default();
                        let img = canvas.swap_out(next);
                        if tx.send((frame, img)).is_err() {
                            break;
                        }
                    }
                })
            })
            .collect();
        drop(tx);
        let mut ready = BTreeMap::new();
        let mut emitted = 0;
        let mut result = Ok(());
        'receive: for (frame, img) in rx.iter() {
            ready.insert(frame, img);
            while let Some(img) = ready.remove(&emitted) {
                if let Err(e) = sink(emitted, img) {
                    result = Err(FrameError::Sink(e));
                    break 'receive;
                }
                emitted += 1;
                if let Some(img) = spare() {
                    lock(&pool).push(img);
                }
                lock(&progress).emitted = emitted;
                turn.notify_all();
            }
        }
        lock(&progress).stop = true;
        turn.notify_all();
        drop(rx);
        let panicked = workers.into_iter().any(|w| w.join().is_err());
        if panicked && result.is_ok() {
            result = Err(FrameError::Panicked);
        }
        if result.is_ok() && emitted < count {
            result = Err(FrameError::Panicked);
        }
        result
    })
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
}

impl FrameLayers {
    fn new(plan: &FramePlan) -> Result<Self, RasterError> {
        let mut under = Canvas::new(plan.width, plan.height, WHITE)?;
        under.draw(&plan.under);
        let mut both = under.clone();
        both.draw(&plan.over);
        let plot = plan.axes.plot;
        let over_in_plot = plan
            .over
            .iter()
            .filter(|p| p.bounds().is_none_or(|b| b.meets(&plot)))
            .cloned()
            .collect();
        Ok(Self {
            plot: pixel_span(plot, plan.width, plan.height),
            under,
            both,
            over_in_plot,
        })
    }

    /// Frame `frame` into `canvas`, from `trail`: the under layer with the path up to it.
    fn draw(
        &self,
        canvas: &mut Canvas,
        trail: &Canvas,
        plan: &FramePlan,
        traj: &Trajectory,
        frame: usize,
    ) {
        canvas.compose(&self.both, trail, self.plot);
        canvas.draw(&plan.robot_primitives(frame));
        canvas.draw(&self.over_in_plot);
        canvas.restore_outside(&self.both, self.plot);
        canvas.draw(&plan.overlay(traj, frame));
    }
}

/// Frame `frame` drawn layer by layer over the whole image, as the GPU path draws a frame:
/// the reference the composed frames of [`render_frames`] are tested against.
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
    canvas.draw(&plan.robot_primitives(frame));
    canvas.draw(&plan.over);
    canvas.draw(&plan.overlay(traj, frame));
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
