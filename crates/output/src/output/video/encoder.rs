//! The H.264 encoder and MP4 muxer behind [`Mp4Stream`] (the `video` feature): openh264 codes
//! each frame's I420 planes, the `mp4` crate writes the samples and the index.

use std::io::{Seek, Write};

use openh264::OpenH264API;
use openh264::encoder::{
    Encoder, EncoderConfig, FrameRate, FrameType, IntraFramePeriod, QpRange, RateControlMode,
    UsageType, VuiConfig,
};
use openh264::formats::YUVSlices;

use super::{
    KEY_FRAME_MIN_FRAMES, KEY_FRAME_SECONDS, QP, VideoError, VideoTiming, check_size, coded_size,
    i420_into,
};

/// An MP4 being written: frames go in with [`Mp4Stream::push`], in order, and
/// [`Mp4Stream::finish`] writes the index (`moov`). Memory holds one frame and the index.
pub struct Mp4Stream<W: Write + Seek> {
    encoder: Encoder,
    muxer: mp4::Mp4Writer<W>,
    timing: VideoTiming,
    size: (u32, u32),
    pad: [u8; 3],
    /// The parameter sets, once the first frame gave them (the track is added then).
    track: Option<(Vec<u8>, Vec<u8>)>,
    frames: usize,
    /// The coded frame, reused.
    yuv: Vec<u8>,
    sample: Vec<u8>,
}

impl<W: Write + Seek> Mp4Stream<W> {
    /// A stream of `width` x `height` frames lasting `timing` each, odd sides padded with `pad`.
    pub fn new(
        out: W,
        width: u32,
        height: u32,
        timing: VideoTiming,
        pad: [u8; 3],
    ) -> Result<Self, VideoError> {
        Self::with_config(
            out,
            width,
            height,
            timing,
            pad,
            encoder_config(timing.fps()),
        )
    }

    fn with_config(
        out: W,
        width: u32,
        height: u32,
        timing: VideoTiming,
        pad: [u8; 3],
        config: EncoderConfig,
    ) -> Result<Self, VideoError> {
        check_size(width, height)?;
        let encoder = Encoder::with_api_config(OpenH264API::from_source(), config)?;
        let muxer = mp4::Mp4Writer::write_start(
            out,
            &mp4::Mp4Config {
                major_brand: brand(b"isom"),
                minor_version: 512,
                compatible_brands: [b"isom", b"iso2", b"avc1", b"mp41"].map(brand).into(),
                timescale: timing.timescale,
            },
        )?;
        Ok(Self {
            encoder,
            muxer,
            timing,
            size: (width, height),
            pad,
            track: None,
            frames: 0,
            yuv: Vec::new(),
            sample: Vec::new(),
        })
    }

    /// Encodes the next frame (straight RGBA, the stream's size) as one sample.
    pub fn push(&mut self, frame: &image::RgbaImage) -> Result<(), VideoError> {
        let index = self.frames;
        if frame.dimensions() != self.size {
            return Err(VideoError::SizeChanged {
                index,
                got: frame.dimensions(),
                want: self.size,
            });
        }
        let (cw, ch) = coded_size(self.size.0, self.size.1);
        i420_into(frame, self.pad, &mut self.yuv);
        let (cw, ch) = (cw as usize, ch as usize);
        let (luma, chroma) = self.yuv.split_at(cw * ch);
        let (u, v) = chroma.split_at(cw * ch / 4);
        let yuv = YUVSlices::new((luma, u, v), (cw, ch), (cw, cw / 2, cw / 2));
        let encoded = self.encoder.encode(&yuv)?;
        let is_sync = encoded.frame_type() == FrameType::IDR;
        let (mut sps, mut pps) = (None, None);
        self.sample.clear();
        for l in 0..encoded.num_layers() {
            let Some(layer) = encoded.layer(l) else {
                continue;
            };
            for n in 0..layer.nal_count() {
                let Some(nal) = layer.nal_unit(n).map(strip_start_code) else {
                    continue;
                };
                match nal.first().map(|b| b & 0x1f) {
                    None => {}
                    Some(7) => sps = Some(nal.to_vec()),
                    Some(8) => pps = Some(nal.to_vec()),
                    Some(_) => {
                        let len = u32::try_from(nal.len())
                            .map_err(|_| openh264::Error::msg("a NAL unit over 4 GB"))?;
                        self.sample.extend_from_slice(&len.to_be_bytes());
                        self.sample.extend_from_slice(nal);
                    }
                }
            }
        }
        if self.sample.is_empty() {
            return Err(VideoError::NoPicture(index));
        }
        if self.track.is_none() {
            let (Some(sps), Some(pps)) = (sps, pps) else {
                return Err(VideoError::NoPicture(index));
            };
            self.muxer.add_track(&mp4::TrackConfig {
                track_type: mp4::TrackType::Video,
                timescale: self.timing.timescale,
                language: "und".into(),
                media_conf: mp4::MediaConfig::AvcConfig(mp4::AvcConfig {
                    width: cw as u16,
                    height: ch as u16,
                    seq_param_set: sps.clone(),
                    pic_param_set: pps.clone(),
                }),
            })?;
            self.track = Some((sps, pps));
        }
        self.muxer.write_sample(
            1,
            &mp4::Mp4Sample {
                start_time: self.timing.start_ticks(index),
                duration: self.timing.frame_ticks,
                rendering_offset: 0,
                is_sync,
                bytes: self.sample.clone().into(),
            },
        )?;
        self.frames += 1;
        Ok(())
    }

    /// Writes the index after the samples; returns the writer and how many frames it holds.
    pub fn finish(mut self) -> Result<(W, usize), VideoError> {
        self.muxer.write_end()?;
        Ok((self.muxer.into_writer(), self.frames))
    }
}

/// How frames of `fps` a second are coded: a fine fixed quantizer for line art, every frame
/// kept, key frames [`KEY_FRAME_SECONDS`] or [`KEY_FRAME_MIN_FRAMES`] apart.
fn encoder_config(fps: f64) -> EncoderConfig {
    let key_frames = (KEY_FRAME_SECONDS * fps)
        .round()
        .clamp(KEY_FRAME_MIN_FRAMES, 1000.0) as u32;
    EncoderConfig::new()
        .usage_type(UsageType::CameraVideoRealTime)
        // No bit rate target: the buffer-based mode keeps the quantizer within the range.
        .rate_control_mode(RateControlMode::Bufferbased)
        .qp(QpRange::new(QP, QP))
        // Every frame is one sample: none may be dropped.
        .skip_frames(false)
        // Motion and background analysis are for camera noise; line art has none.
        .adaptive_quantization(false)
        .background_detection(false)
        // A rate hint only (openh264 takes 1 to 60).
        .max_frame_rate(FrameRate::from_hz(fps.clamp(1.0, 60.0) as f32))
        .intra_frame_period(IntraFramePeriod::from_num_frames(key_frames))
        // The PNG workers have the other cores; one thread also keeps the bytes the same.
        .num_threads(1)
        .vui(VuiConfig::bt601())
}

fn brand(b: &[u8; 4]) -> mp4::FourCC {
    mp4::FourCC::from(*b)
}

/// A NAL unit without the Annex B start code (00 00 01 or 00 00 00 01) openh264 puts before it.
fn strip_start_code(nal: &[u8]) -> &[u8] {
    match nal {
        [0, 0, 0, 1, rest @ ..] | [0, 0, 1, rest @ ..] => rest,
        _ => nal,
    }
}
