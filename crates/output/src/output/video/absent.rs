//! The stand-in for the encoder in a build without the `video` feature: the same API, and
//! every stream refused with [`VideoError::NotBuilt`] before anything is written, so a
//! library caller gets a clear error where the command line refuses `--video` up front.

use std::io::{Seek, Write};
use std::marker::PhantomData;

use super::{VideoError, VideoTiming};

/// No MP4 can be written by this build: [`Mp4Stream::new`] always refuses.
pub struct Mp4Stream<W: Write + Seek> {
    out: PhantomData<W>,
}

impl<W: Write + Seek> Mp4Stream<W> {
    pub fn new(
        _out: W,
        _width: u32,
        _height: u32,
        _timing: VideoTiming,
        _pad: [u8; 3],
    ) -> Result<Self, VideoError> {
        Err(VideoError::NotBuilt)
    }

    pub fn push(&mut self, _frame: &image::RgbaImage) -> Result<(), VideoError> {
        Err(VideoError::NotBuilt)
    }

    pub fn finish(self) -> Result<(W, usize), VideoError> {
        Err(VideoError::NotBuilt)
    }
}
