//! Where rendered frames go: numbered PNG files written by worker threads, an optional GIF and
//! an optional MP4 each streamed by a thread of its own, and a progress bar on a terminal,
//! behind one [`FrameSink`], which any renderer draws into through
//! [`wmr_draw::renderer::FrameSink`]. The renderer hands each frame over in order (or writes
//! its PNG on the thread that drew it) and keeps going while the workers encode; at most a few
//! frames are in memory however long the run, and fewer the larger they are
//! ([`QUEUE_BUDGET_BYTES`]).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, Sender, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use super::png::PngPool;
use super::{AtomicFile, OutputError, WriteError, create_dir};
use wmr_draw::renderer::{self, FrameSinkHere, Refused};

/// Frames queued for the PNG workers, the GIF writer and the video writer, each, at most.
pub const QUEUE: usize = 4;

/// Most PNG worker threads.
pub const MAX_PNG_WORKERS: usize = 4;

/// Bytes of frames each queue holds at most, and the PNG workers encode at once (the same
/// frame goes to every queue, so the queues together hold no more): frames up to 16 MiB get
/// [`QUEUE`] places, larger ones fewer, at least one.
pub const QUEUE_BUDGET_BYTES: u64 = 64 << 20;

/// How many frames of `width` x `height` fit [`QUEUE_BUDGET_BYTES`], from 1 to `most`.
pub fn frames_within_budget(width: u32, height: u32, most: usize) -> usize {
    let frame = (4 * u64::from(width) * u64::from(height)).max(1);
    usize::try_from(QUEUE_BUDGET_BYTES / frame)
        .unwrap_or(usize::MAX)
        .clamp(1, most.max(1))
}

/// File name of frame `i` of `n` (at least four digits, more when needed).
pub fn frame_name(i: usize, n: usize) -> String {
    let digits = n.saturating_sub(1).to_string().len().max(4);
    format!("frame_{i:0digits$}.png")
}

/// What a [`FrameSink`] writes.
#[derive(Clone, Debug)]
pub struct FrameSinkConfig {
    /// Folder of the PNG frames (created).
    pub dir: PathBuf,
    /// How many frames will come (for the file names and the progress bar).
    pub count: usize,
    /// Also stream the frames into a GIF.
    pub gif: Option<GifConfig>,
    /// Also stream the frames into an MP4.
    pub video: Option<VideoConfig>,
    /// Label of a progress bar on stderr, shown only when stderr is a terminal.
    pub progress: Option<String>,
}

/// The GIF a [`FrameSink`] streams the frames into.
#[derive(Clone, Debug)]
pub struct GifConfig {
    pub path: PathBuf,
    /// Which frames it keeps and how long each shows.
    pub timing: super::gif::GifTiming,
    /// Colours the palette must hold exactly (the scene's solid colours, as the frames' bytes
    /// have them).
    pub reserved_colors: Vec<[u8; 3]>,
}

/// The MP4 a [`FrameSink`] streams every frame into.
#[derive(Clone, Debug)]
pub struct VideoConfig {
    pub path: PathBuf,
    /// How long each frame lasts.
    pub timing: super::video::VideoTiming,
    /// The colour an odd-sized frame is padded with to even sides (its background).
    pub pad: [u8; 3],
}

/// A thread that takes every frame in order (the GIF's or the video's), and its queue.
type InOrderWriter = (
    SyncSender<Arc<image::RgbaImage>>,
    JoinHandle<Result<(), WriteError>>,
);

/// Takes rendered frames in order and writes them.
pub struct FrameSink {
    dir: PathBuf,
    /// Images the writers are done with, to be filled again (see [`FrameSink::spare`]).
    spare: Mutex<Receiver<image::RgbaImage>>,
    count: usize,
    pool: PngPool,
    /// Frames written by the renderer's own threads ([`FrameSinkHere::write_here`]), and the first
    /// error one of them met.
    written_here: AtomicUsize,
    error_here: Mutex<Option<WriteError>>,
    gif: Option<InOrderWriter>,
    video: Option<InOrderWriter>,
    bar: Option<indicatif::ProgressBar>,
}

impl FrameSink {
    /// A sink for frames of a size not known in advance: [`QUEUE`] places a queue.
    pub fn new(cfg: &FrameSinkConfig) -> Result<Self, WriteError> {
        Self::with_depth(cfg, QUEUE, MAX_PNG_WORKERS)
    }

    /// A sink for frames of `width` x `height`: the queues and the PNG workers hold at most
    /// [`QUEUE_BUDGET_BYTES`] of frames each (one frame each when frames are larger).
    pub fn for_frames(cfg: &FrameSinkConfig, width: u32, height: u32) -> Result<Self, WriteError> {
        let depth = frames_within_budget(width, height, QUEUE);
        let workers = frames_within_budget(width, height, MAX_PNG_WORKERS);
        Self::with_depth(cfg, depth, workers)
    }

    fn with_depth(
        cfg: &FrameSinkConfig,
        depth: usize,
        most_workers: usize,
    ) -> Result<Self, WriteError> {
        create_dir(&cfg.dir)?;
        let workers = std::thread::available_parallelism()
            .map_or(2, |n| n.get())
            .clamp(1, most_workers.max(1));
        let bar = cfg
            .progress
            .as_ref()
            .filter(|_| std::io::stderr().is_terminal())
            .map(|label| progress_bar(label, cfg.count));
        let (spare_tx, spare) = std::sync::mpsc::channel();
        Ok(Self {
            dir: cfg.dir.clone(),
            spare: Mutex::new(spare),
            count: cfg.count,
            pool: PngPool::recycling(workers, depth, Some(spare_tx.clone())),
            written_here: AtomicUsize::new(0),
            error_here: Mutex::new(None),
            gif: cfg
                .gif
                .as_ref()
                .map(|g| gif_writer(g.clone(), depth, spare_tx.clone())),
            video: cfg
                .video
                .as_ref()
                .map(|v| video_writer(v.clone(), depth, spare_tx)),
            bar,
        })
    }

    fn failed_here(&self) -> bool {
        self.error_here.lock().map_or(true, |e| e.is_some())
    }

    /// Waits for the writers; returns how many PNG frames were written.
    pub fn finish(self) -> Result<usize, OutputError> {
        let Self {
            pool,
            gif,
            video,
            bar,
            written_here,
            error_here,
            ..
        } = self;
        let join = |w: Option<InOrderWriter>, what: &'static str| match w {
            None => Ok(()),
            Some((tx, handle)) => {
                drop(tx);
                match handle.join() {
                    Ok(result) => result.map_err(OutputError::from),
                    Err(_) => Err(OutputError::Panicked(what)),
                }
            }
        };
        let gif = join(gif, "GIF writer");
        let video = join(video, "video writer");
        let written = pool.finish();
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        let written = written? + written_here.into_inner();
        if let Some(e) = error_here.into_inner().ok().flatten() {
            return Err(e.into());
        }
        gif.and(video).map(|()| written)
    }
}

/// How a renderer hands frames over: whole frames in order to the PNG workers and the GIF and
/// video writers ([`renderer::FrameSink::push`], the GPU's way), or each frame's PNG written
/// on the thread that drew it and only the GIF and the video fed in order
/// ([`FrameSinkHere`], the CPU renderer's way). A refused frame means a writer stopped on an
/// error (which [`FrameSink::finish`] reports) or the process was interrupted.
impl renderer::FrameSink for FrameSink {
    /// An image a writer is done with, if any: the next frame can be drawn into it instead of
    /// a new one. At most the frames in flight exist at once, however long the run.
    fn spare(&self) -> Option<image::RgbaImage> {
        self.spare.lock().ok()?.try_recv().ok()
    }

    /// Hands frame `i` over; blocks while the queues are full.
    fn push(&self, i: usize, img: image::RgbaImage) -> Result<(), Refused> {
        if super::transaction::interrupted().is_some() {
            return Err(Refused);
        }
        let img = Arc::new(img);
        for (tx, _) in [&self.gif, &self.video].into_iter().flatten() {
            // A writer that stopped reports why from `finish`.
            let _ = tx.send(img.clone());
        }
        if let Some(b) = &self.bar {
            b.inc(1);
        }
        match self
            .pool
            .submit(self.dir.join(frame_name(i, self.count)), img)
        {
            true => Ok(()),
            false => Err(Refused),
        }
    }

    fn here(&self) -> Option<&dyn FrameSinkHere> {
        Some(self)
    }
}

impl FrameSinkHere for FrameSink {
    /// Writes frame `i` (straight RGBA bytes) as its PNG on the calling thread, with no copy
    /// of the pixels.
    fn write_here(&self, i: usize, width: u32, height: u32, rgba: &[u8]) -> Result<(), Refused> {
        if super::transaction::interrupted().is_some() || self.failed_here() {
            return Err(Refused);
        }
        let path = self.dir.join(frame_name(i, self.count));
        match super::png::write_rgba_in_staging(&path, width, height, rgba) {
            Ok(()) => {
                self.written_here.fetch_add(1, Ordering::Relaxed);
                if let Some(b) = &self.bar {
                    b.inc(1);
                }
                Ok(())
            }
            Err(e) => {
                if let Ok(mut slot) = self.error_here.lock() {
                    slot.get_or_insert(e);
                }
                Err(Refused)
            }
        }
    }

    /// When a GIF or a video is written.
    fn wants_in_order(&self) -> bool {
        self.gif.is_some() || self.video.is_some()
    }

    /// Hands frame `i` to the GIF and video writers only (its PNG was written by
    /// [`FrameSinkHere::write_here`]).
    fn push_in_order(&self, _i: usize, img: image::RgbaImage) -> Result<(), Refused> {
        if super::transaction::interrupted().is_some() {
            return Err(Refused);
        }
        let img = Arc::new(img);
        match [&self.gif, &self.video]
            .into_iter()
            .flatten()
            .all(|(tx, _)| tx.send(img.clone()).is_ok())
        {
            true => Ok(()),
            false => Err(Refused),
        }
    }
}

fn progress_bar(label: &str, n: usize) -> indicatif::ProgressBar {
    let b = indicatif::ProgressBar::new(n as u64);
    b.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} frames ({eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    b.set_message(label.to_string());
    b
}

/// A thread that streams the frames it is handed (all drawn frames, in order) into the GIF,
/// keeping those its timing keeps, and renames the GIF into place at the end.
fn gif_writer(cfg: GifConfig, depth: usize, spare: Sender<image::RgbaImage>) -> InOrderWriter {
    let (tx, rx) = std::sync::mpsc::sync_channel::<Arc<image::RgbaImage>>(depth);
    let handle = std::thread::spawn(move || -> Result<(), WriteError> {
        let GifConfig {
            path,
            timing,
            reserved_colors,
        } = cfg;
        let mut frames = rx.into_iter().enumerate();
        let Some((_, first)) = frames.next() else {
            return Ok(());
        };
        let gif_err = |e: ::gif::EncodingError| WriteError::new(&path, std::io::Error::other(e));
        let mut file = AtomicFile::create(&path)?;
        {
            let mut stream =
                super::gif::GifStream::new(&mut file, &first, &reserved_colors).map_err(gif_err)?;
            let mut kept = timing.kept.iter().zip(&timing.delays_cs).peekable();
            for (i, img) in std::iter::once((0, first)).chain(frames) {
                if let Some((_, &delay)) = kept.next_if(|(k, _)| **k == i) {
                    stream.push(&img, delay).map_err(gif_err)?;
                }
                super::png::give_back(Some(&spare), img);
            }
        } // dropping the stream writes the GIF trailer
        file.commit()
    });
    (tx, handle)
}

/// A thread that encodes every frame it is handed, in order, into the MP4 and renames it into
/// place at the end; the video's size is the first frame's.
fn video_writer(cfg: VideoConfig, depth: usize, spare: Sender<image::RgbaImage>) -> InOrderWriter {
    let (tx, rx) = std::sync::mpsc::sync_channel::<Arc<image::RgbaImage>>(depth);
    let handle = std::thread::spawn(move || -> Result<(), WriteError> {
        let VideoConfig { path, timing, pad } = cfg;
        let mut frames = rx.into_iter();
        let Some(first) = frames.next() else {
            return Ok(());
        };
        let video_err =
            |e: super::video::VideoError| WriteError::new(&path, std::io::Error::other(e));
        let mut file = AtomicFile::create(&path)?;
        let (w, h) = first.dimensions();
        let mut stream =
            super::video::Mp4Stream::new(file.writer(), w, h, timing, pad).map_err(video_err)?;
        for img in std::iter::once(first).chain(frames) {
            stream.push(&img).map_err(video_err)?;
            super::png::give_back(Some(&spare), img);
        }
        stream.finish().map_err(video_err)?;
        file.commit()
    });
    (tx, handle)
}
