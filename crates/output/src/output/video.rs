//! `animation.mp4`: the frames as H.264 video (openh264, built from its bundled source) in an
//! MP4 file (the `mp4` crate's muxer), streamed one frame at a time, so a lecture's slides
//! can play it where a GIF's 256 colours and centisecond delays fall short.
//!
//! The stream is what every player takes: constrained baseline H.264, 4:2:0 chroma (yuv420p),
//! BT.601 limited range, which the SPS says (VUI), as openh264's own decoder assumes. H.264
//! codes whole 2 x 2 chroma blocks, so a frame with an odd side is padded by one row or column
//! of the colour the caller names (the frame's background). Each sample is the frame's NAL
//! units, each prefixed by its length in 4 bytes (AVCC), with the parameter sets in the
//! `avcC` box rather than in the stream (`avc1`). Every frame is one sample of the same
//! duration, a whole number of ticks of a timescale chosen so that it is exact
//! ([`VideoTiming`]). This module formats data; it knows nothing of commands, drawing or GPUs.

/// The longest side openh264 encodes, and the other side's limit (H.264 level 5.2).
pub const MAX_LONG_SIDE: u32 = 3840;
pub const MAX_SHORT_SIDE: u32 = 2160;

/// The quantizer (0 finest, 51 coarsest), the same for every frame. Measured on the lecture's
/// 201 frames of 800 x 800: at 18 the decoded frames are 42.2 dB PSNR from their PNGs, as close
/// as 4:2:0 chroma allows (the planes alone, uncoded, give 41.4 dB with another rounding), with
/// no stray pixels around lines and text; at 26, 40.5 dB with dots beside edges, at 30 blotches;
/// openh264's default rate control leaves dots in white areas. Smaller quantizers only grow
/// the file (14: 22 % larger, no visible change).
const QP: u8 = 18;

/// Key frames (where a player can seek to) come every this many seconds or this many frames,
/// whichever is longer: a key frame costs several times a frame that only changes where the
/// robot moved (at the lecture's 2 frames a second, one every 2 s made the file 2.5 x larger).
const KEY_FRAME_SECONDS: f64 = 2.0;
const KEY_FRAME_MIN_FRAMES: f64 = 60.0;

/// A timescale is at least this many ticks a second, so the ticks stay readable in tools.
const MIN_TIMESCALE: u32 = 1000;

/// The largest timescale tried for an exact frame duration.
const MAX_DENOMINATOR: u64 = 1_000_000;

/// How long each frame lasts in the MP4: `frame_ticks` ticks of `1 / timescale` s, so frame
/// `i` starts at exactly `i * frame_ticks` ticks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VideoTiming {
    pub timescale: u32,
    pub frame_ticks: u32,
}

impl VideoTiming {
    /// The timing for frames of `frame_seconds` each: the simplest fraction p / q equal to it
    /// within 1e-12 of its value with q up to a million (0.05 s is 1/20, 1/30 s is 1/30), scaled
    /// to a timescale of at least [`MIN_TIMESCALE`] (50 of 1000 ticks, 34 of 1020 ticks). A
    /// duration that is no such fraction is rounded to microseconds (or coarser ticks when a
    /// frame lasts over an hour). Not finite or not positive: 1/25 s.
    pub fn new(frame_seconds: f64) -> Self {
        let d = if frame_seconds.is_finite() && frame_seconds > 0.0 {
            frame_seconds
        } else {
            0.04
        };
        if let Some((p, q)) = simple_fraction(d) {
            let scale = u64::from(MIN_TIMESCALE).div_ceil(q);
            if let (Ok(timescale), Ok(frame_ticks)) =
                (u32::try_from(q * scale), u32::try_from(p * scale))
            {
                return Self {
                    timescale,
                    frame_ticks,
                };
            }
        }
        for timescale in [1_000_000u32, 1000, 1] {
            let ticks = (d * f64::from(timescale)).round();
            if (1.0..=f64::from(u32::MAX)).contains(&ticks) {
                return Self {
                    timescale,
                    frame_ticks: ticks as u32,
                };
            }
        }
        Self {
            timescale: 1,
            frame_ticks: u32::MAX,
        }
    }

    /// Frames a second.
    pub fn fps(&self) -> f64 {
        f64::from(self.timescale) / f64::from(self.frame_ticks)
    }

    /// Seconds a frame lasts.
    pub fn frame_seconds(&self) -> f64 {
        f64::from(self.frame_ticks) / f64::from(self.timescale)
    }

    /// When frame `i` starts, in ticks.
    pub fn start_ticks(&self, i: usize) -> u64 {
        i as u64 * u64::from(self.frame_ticks)
    }
}

/// The simplest p / q (smallest q, by continued fractions) within 1e-12 of `x` relative, with
/// q <= [`MAX_DENOMINATOR`] and p >= 1; `None` when there is none.
fn simple_fraction(x: f64) -> Option<(u64, u64)> {
    let (mut p0, mut q0, mut p1, mut q1) = (0u64, 1u64, 1u64, 0u64);
    let mut rest = x;
    for _ in 0..64 {
        let a = rest.floor();
        if !(0.0..=1e12).contains(&a) {
            return None;
        }
        let a = a as u64;
        let (p2, q2) = (a.checked_mul(p1)? + p0, a.checked_mul(q1)? + q0);
        if q2 > MAX_DENOMINATOR {
            return None;
        }
        if p2 >= 1 && (p2 as f64 / q2 as f64 - x).abs() <= 1e-12 * x {
            return Some((p2, q2));
        }
        (p0, q0, p1, q1) = (p1, q1, p2, q2);
        let frac = rest - a as f64;
        if frac <= 0.0 {
            return None;
        }
        rest = 1.0 / frac;
    }
    None
}

/// The even size a `width` x `height` frame is coded at (one more row or column when odd).
pub fn coded_size(width: u32, height: u32) -> (u32, u32) {
    (width + width % 2, height + height % 2)
}

/// Whether frames of `width` x `height` fit H.264 as openh264 codes it (after padding).
pub fn check_size(width: u32, height: u32) -> Result<(), VideoError> {
    let (cw, ch) = coded_size(width, height);
    if cw.max(ch) > MAX_LONG_SIDE || cw.min(ch) > MAX_SHORT_SIDE {
        return Err(VideoError::TooLarge { width, height });
    }
    Ok(())
}

/// Why a frame could not be put in the video.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    #[cfg(feature = "video")]
    #[error("H.264 encoder: {0}")]
    Encoder(#[from] openh264::Error),
    #[cfg(feature = "video")]
    #[error("MP4 muxer: {0}")]
    Muxer(#[from] mp4::Error),
    #[error(
        "this build of wmr has no video encoder: it was built without the `video` feature \
         (openh264); a default build has it"
    )]
    NotBuilt,
    #[error(
        "{width} x {height} px is too large for H.264 video here (at most {MAX_LONG_SIDE} x {MAX_SHORT_SIDE})"
    )]
    TooLarge { width: u32, height: u32 },
    #[error("frame {index} is {got:?} px, the video's frames are {want:?}")]
    SizeChanged {
        index: usize,
        got: (u32, u32),
        want: (u32, u32),
    },
    #[error("the encoder gave no picture for frame {0}")]
    NoPicture(usize),
}

/// `frame` as I420 planes (Y, then U and V at half size), BT.601 limited range, with odd sides
/// padded by one row or column of `pad`. The chroma of each 2 x 2 block is that of the
/// block's mean colour. Integer arithmetic (the usual 8-bit coefficients), so the same bytes
/// on every machine.
pub fn i420_into(frame: &image::RgbaImage, pad: [u8; 3], yuv: &mut Vec<u8>) {
    let (w, h) = frame.dimensions();
    let (cw, ch) = coded_size(w, h);
    let (cw, ch) = (cw as usize, ch as usize);
    let pixel = |x: usize, y: usize| -> [i32; 3] {
        if x < w as usize && y < h as usize {
            let p = frame.get_pixel(x as u32, y as u32).0;
            [p[0], p[1], p[2]].map(i32::from)
        } else {
            pad.map(i32::from)
        }
    };
    yuv.clear();
    yuv.resize(cw * ch * 3 / 2, 0);
    let (luma, chroma) = yuv.split_at_mut(cw * ch);
    let (u_plane, v_plane) = chroma.split_at_mut(cw * ch / 4);
    for by in 0..ch / 2 {
        for bx in 0..cw / 2 {
            let mut sum = [0i32; 3];
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let (x, y) = (2 * bx + dx, 2 * by + dy);
                let [r, g, b] = pixel(x, y);
                luma[y * cw + x] = (((66 * r + 129 * g + 25 * b + 128) >> 8) + 16) as u8;
                sum = [sum[0] + r, sum[1] + g, sum[2] + b];
            }
            let [r, g, b] = sum;
            let i = by * (cw / 2) + bx;
            u_plane[i] = (((-38 * r - 74 * g + 112 * b + 512) >> 10) + 128).clamp(0, 255) as u8;
            v_plane[i] = (((112 * r - 94 * g - 18 * b + 512) >> 10) + 128).clamp(0, 255) as u8;
        }
    }
}

// The encoder and muxer need the `video` feature (openh264's bundled C++ and the mp4 crate);
// without it a stand-in with the same API refuses every stream with `VideoError::NotBuilt`.
#[cfg(feature = "video")]
mod encoder;
#[cfg(not(feature = "video"))]
#[path = "video/absent.rs"]
mod encoder;
pub use encoder::Mp4Stream;

/// Whether this build can write `animation.mp4` (the `video` feature).
pub const AVAILABLE: bool = cfg!(feature = "video");

#[cfg(all(test, feature = "video"))]
mod tests;
