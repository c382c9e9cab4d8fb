//! PNG frames written by worker threads: the renderer hands frames to a bounded queue and keeps
//! going while the workers encode, so at most `capacity + workers` frames are in memory however
//! long the run. The pool's files are not synced one by one: it writes into a transaction's
//! staging folder, whose commit syncs them all at once.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, Sender, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use image::ImageEncoder;

use super::{OutputError, WriteError};

/// Encodes an RGBA image as PNG (fast deflate, Paeth filter). The same pixels always give the
/// same bytes.
pub fn encode(img: &image::RgbaImage, out: &mut dyn std::io::Write) -> std::io::Result<()> {
    encode_rgba(img.width(), img.height(), img.as_raw(), out)
}

/// [`encode`] for straight RGBA bytes, `width * height * 4` of them.
pub fn encode_rgba(
    width: u32,
    height: u32,
    rgba: &[u8],
    out: &mut dyn std::io::Write,
) -> std::io::Result<()> {
    let enc = image::codecs::png::PngEncoder::new_with_quality(
        out,
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Paeth,
    );
    enc.write_image(rgba, width, height, image::ExtendedColorType::Rgba8)
        .map_err(std::io::Error::other)
}

/// Writes one PNG atomically.
pub fn write(path: &Path, img: &image::RgbaImage) -> Result<(), WriteError> {
    super::write_atomically(path, |w| encode(img, w))
}

/// [`write`] for a PNG inside a transaction's staging folder, which the commit syncs.
pub fn write_in_staging(path: &Path, img: &image::RgbaImage) -> Result<(), WriteError> {
    write_rgba_in_staging(path, img.width(), img.height(), img.as_raw())
}

/// [`write_in_staging`] for straight RGBA bytes.
pub fn write_rgba_in_staging(
    path: &Path,
    width: u32,
    height: u32,
    rgba: &[u8],
) -> Result<(), WriteError> {
    let mut f = super::AtomicFile::create_in_staging(path)?;
    encode_rgba(width, height, rgba, f.writer()).map_err(|e| WriteError::new(path, e))?;
    f.commit()
}

type Job = (PathBuf, Arc<image::RgbaImage>);

pub struct PngPool {
    tx: Option<SyncSender<Job>>,
    workers: Vec<JoinHandle<Result<usize, OutputError>>>,
}

impl PngPool {
    pub fn new(workers: usize, capacity: usize) -> Self {
        Self::recycling(workers, capacity, None)
    }

    /// [`PngPool::new`] whose workers send each image they were the last to hold to `spare`,
    /// for the renderer to fill again.
    pub fn recycling(
        workers: usize,
        capacity: usize,
        spare: Option<Sender<image::RgbaImage>>,
    ) -> Self {
        let (tx, rx) = sync_channel::<Job>(capacity);
        let rx: Arc<Mutex<Receiver<Job>>> = Arc::new(Mutex::new(rx));
        let workers = (0..workers.max(1))
            .map(|i| {
                let rx = rx.clone();
                let spare = spare.clone();
                std::thread::Builder::new()
                    .name(format!("png-{i}"))
                    .spawn(move || {
                        let mut written = 0;
                        loop {
                            let job = rx
                                .lock()
                                .map_err(|_| OutputError::Panicked("PNG queue"))?
                                .recv();
                            let Ok((path, img)) = job else {
                                return Ok(written);
                            };
                            write_in_staging(&path, &img)?;
                            written += 1;
                            give_back(spare.as_ref(), img);
                        }
                    })
                    .expect("spawning a PNG worker thread")
            })
            .collect();
        Self {
            tx: Some(tx),
            workers,
        }
    }

    /// Queues a frame; blocks while the queue is full. Returns false once the workers have
    /// stopped on an error, which [`PngPool::finish`] then reports.
    pub fn submit(&self, path: PathBuf, img: Arc<image::RgbaImage>) -> bool {
        self.tx
            .as_ref()
            .expect("pool is open")
            .send((path, img))
            .is_ok()
    }

    /// Closes the queue, waits for the workers and returns how many frames they wrote.
    pub fn finish(mut self) -> Result<usize, OutputError> {
        drop(self.tx.take());
        let mut total = 0;
        let mut first_err = None;
        for w in self.workers.drain(..) {
            match w.join() {
                Ok(Ok(n)) => total += n,
                Ok(Err(e)) => first_err = first_err.or(Some(e)),
                Err(_) => first_err = first_err.or(Some(OutputError::Panicked("PNG worker"))),
            }
        }
        first_err.map_or(Ok(total), Err)
    }
}

/// Sends `img` to `spare` when no one else holds it any more.
pub fn give_back(spare: Option<&Sender<image::RgbaImage>>, img: Arc<image::RgbaImage>) {
    if let (Some(tx), Some(img)) = (spare, Arc::into_inner(img)) {
        // A renderer that has finished no longer takes images back.
        let _ = tx.send(img);
    }
}
