//! The MP4 writer against closed forms: exact frame timing, BT.601 planes with their padding,
//! and a stream that the `mp4` crate's reader parses and openh264's decoder decodes back to
//! within a stated tolerance of the frames it was made from.

use std::io::Cursor;

use super::*;

#[test]
fn frame_durations_are_whole_ticks_of_an_exact_timescale() {
    // stride * dt: 5 * 0.01 s = 1/20 s; 1 / fps = 1/30 s; 0.1 s at half speed is 0.2 s.
    let cases = [
        (5.0 * 0.01, 1000, 50),
        (1.0 / 30.0, 1020, 34),
        (0.1 / 0.5, 1000, 200),
        (0.3, 1000, 300),
        (1.0 / 24.0 / 2.5, 1020, 17),
        (2.5, 1000, 2500),
        (1e-5, 100_000, 1),
        (1.0 / 7.0, 1001, 143),
    ];
    for (seconds, timescale, frame_ticks) in cases {
        let t = VideoTiming::new(seconds);
        assert_eq!(
            t,
            VideoTiming {
                timescale,
                frame_ticks
            },
            "{seconds} s"
        );
        assert!((t.frame_seconds() - seconds).abs() <= 1e-12 * seconds);
        assert_eq!(t.start_ticks(3), 3 * u64::from(frame_ticks));
    }
    // 1/30 s: frame 30 starts at exactly one second.
    let t = VideoTiming::new(1.0 / 30.0);
    assert_eq!(t.start_ticks(30), u64::from(t.timescale));
    assert_eq!(t.fps(), 30.0);
}

#[test]
fn a_duration_that_is_no_small_fraction_is_rounded_to_microseconds() {
    let d = std::f64::consts::SQRT_2 * 0.01;
    let t = VideoTiming::new(d);
    assert_eq!(t.timescale, 1_000_000);
    assert_eq!(t.frame_ticks, 14_142);
    // Unusable durations: 25 frames a second.
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(VideoTiming::new(bad).fps(), 25.0, "{bad}");
    }
    // Longer than a u32 of milliseconds: whole seconds.
    let t = VideoTiming::new(5e6 + 0.25);
    assert_eq!((t.timescale, t.frame_ticks), (1, 5_000_000));
}

#[test]
fn planes_are_bt601_limited_range_with_odd_sides_padded() {
    // 3 x 1: red, green, blue; padded to 4 x 2 with white.
    let mut img = image::RgbaImage::new(3, 1);
    img.put_pixel(0, 0, image::Rgba([255, 0, 0, 255]));
    img.put_pixel(1, 0, image::Rgba([0, 255, 0, 255]));
    img.put_pixel(2, 0, image::Rgba([0, 0, 255, 255]));
    let mut yuv = Vec::new();
    i420_into(&img, [255, 255, 255], &mut yuv);
    assert_eq!(coded_size(3, 1), (4, 2));
    assert_eq!(yuv.len(), 4 * 2 * 3 / 2);
    // Y = 16 + 219 * (0.299 R + 0.587 G + 0.114 B) / 255, to within the 8-bit coefficients'
    // rounding: red 81.5, green 144.6, blue 41.0, white 235.
    let want_y = [81.5, 144.6, 41.0, 235.0, 235.0, 235.0, 235.0, 235.0];
    for (got, want) in yuv[..8].iter().zip(want_y) {
        assert!((f64::from(*got) - want).abs() <= 1.0, "Y {got} vs {want}");
    }
    // Block 0 is red, green and two white: mean (191.25, 191.25, 127.5); block 1 blue and
    // three white: (191.25, 191.25, 255).
    let chroma = |[r, g, b]: [f64; 3]| {
        let y = 0.299 * r + 0.587 * g + 0.114 * b;
        (
            128.0 + 224.0 * (b - y) / (1.772 * 255.0),
            128.0 + 224.0 * (r - y) / (1.402 * 255.0),
        )
    };
    let blocks = [[191.25, 191.25, 127.5], [191.25, 191.25, 255.0]];
    for (k, mean) in blocks.into_iter().enumerate() {
        let (u, v) = chroma(mean);
        assert!((f64::from(yuv[8 + k]) - u).abs() <= 1.0, "U{k}");
        assert!((f64::from(yuv[10 + k]) - v).abs() <= 1.0, "V{k}");
    }
}

/// Line art as wmr draws it: white, a black box, thin blue and green lines that move with `i`.
fn line_art(w: u32, h: u32, i: u32) -> image::RgbaImage {
    let mut img = image::RgbaImage::from_pixel(w, h, image::Rgba([255, 255, 255, 255]));
    for x in 4..w - 4 {
        img.put_pixel(x, 4, image::Rgba([0, 0, 0, 255]));
        img.put_pixel(x, h - 5, image::Rgba([0, 0, 0, 255]));
        let y = (x / 2 + i) % (h - 10) + 5;
        img.put_pixel(x, y, image::Rgba([0, 0, 255, 255]));
    }
    for y in 4..h - 4 {
        img.put_pixel(4, y, image::Rgba([0, 0, 0, 255]));
        img.put_pixel(w - 5, y, image::Rgba([0, 0, 0, 255]));
        img.put_pixel((w / 3 + i) % w, y, image::Rgba([0, 160, 0, 255]));
    }
    img
}

/// The decoded first sample of track 1 (parameter sets from `avcC`, NAL units re-framed with
/// start codes as the decoder takes them), as RGB and its luma plane at the coded size.
fn decode_first(mp4_bytes: &[u8]) -> (u32, u32, Vec<u8>, Vec<u8>) {
    let mut reader =
        mp4::Mp4Reader::read_header(Cursor::new(mp4_bytes), mp4_bytes.len() as u64).unwrap();
    let track = &reader.tracks()[&1];
    let (sps, pps) = (
        track.sequence_parameter_set().unwrap().to_vec(),
        track.picture_parameter_set().unwrap().to_vec(),
    );
    let sample = reader.read_sample(1, 1).unwrap().unwrap();
    let mut annex_b = Vec::new();
    for nal in [&sps[..], &pps[..]] {
        annex_b.extend_from_slice(&[0, 0, 0, 1]);
        annex_b.extend_from_slice(nal);
    }
    let mut rest = &sample.bytes[..];
    while rest.len() >= 4 {
        let len = u32::from_be_bytes([rest[0], rest[1], rest[2], rest[3]]) as usize;
        annex_b.extend_from_slice(&[0, 0, 0, 1]);
        annex_b.extend_from_slice(&rest[4..4 + len]);
        rest = &rest[4 + len..];
    }
    assert!(
        rest.is_empty(),
        "samples are whole length-prefixed NAL units"
    );
    let mut dec = openh264::decoder::Decoder::new().unwrap();
    let yuv = dec.decode(&annex_b).unwrap().expect("a picture");
    use openh264::formats::YUVSource;
    let (w, h) = yuv.dimensions();
    let mut rgb = vec![0; w * h * 3];
    yuv.write_rgb8(&mut rgb);
    let stride = yuv.strides().0;
    let luma = (0..h)
        .flat_map(|y| yuv.y()[y * stride..y * stride + w].to_vec())
        .collect();
    (w as u32, h as u32, rgb, luma)
}

/// PSNR in dB of `rgb` (w x h) against `img`'s RGB, over `img`'s pixels.
fn psnr(img: &image::RgbaImage, w: u32, rgb: &[u8]) -> f64 {
    let mut se = 0.0;
    for (x, y, p) in img.enumerate_pixels() {
        let i = 3 * (y * w + x) as usize;
        for c in 0..3 {
            se += (f64::from(p[c]) - f64::from(rgb[i + c])).powi(2);
        }
    }
    let mse = se / (3.0 * f64::from(img.width() * img.height()));
    10.0 * (255.0 * 255.0 / mse).log10()
}

#[test]
fn an_odd_sized_stream_parses_and_decodes_close_to_its_frames() {
    let (w, h) = (81, 61);
    let timing = VideoTiming::new(0.05);
    let mut stream =
        Mp4Stream::new(Cursor::new(Vec::new()), w, h, timing, [255, 255, 255]).unwrap();
    let frames: Vec<_> = (0..12).map(|i| line_art(w, h, i)).collect();
    for f in &frames {
        stream.push(f).unwrap();
    }
    let (out, n) = stream.finish().unwrap();
    assert_eq!(n, 12);
    let bytes = out.into_inner();
    let mut reader =
        mp4::Mp4Reader::read_header(Cursor::new(&bytes[..]), bytes.len() as u64).unwrap();
    assert_eq!(reader.ftyp.major_brand.to_string(), "isom");
    assert_eq!(reader.moov.mvhd.timescale, 1000);
    assert_eq!(reader.moov.mvhd.duration, 600);
    let track = &reader.tracks()[&1];
    assert_eq!(track.media_type().unwrap(), mp4::MediaType::H264);
    assert_eq!((track.width(), track.height()), (82, 62));
    assert_eq!(track.timescale(), 1000);
    assert_eq!(track.sample_count(), 12);
    for i in 1..=12u32 {
        let s = reader.read_sample(1, i).unwrap().unwrap();
        assert_eq!(s.start_time, u64::from(i - 1) * 50, "sample {i}");
        assert_eq!(s.duration, 50);
        assert_eq!(s.rendering_offset, 0);
        assert!(s.is_sync || i > 1, "the first sample is a key frame");
        assert!(!s.bytes.starts_with(&[0, 0, 0, 1]), "AVCC, not Annex B");
    }
    let (dw, dh, rgb, luma) = decode_first(&bytes);
    assert_eq!((dw, dh), (82, 62));
    // What the codec loses: its luma against the planes it was given. This frame is nearly all
    // one-pixel lines, the hardest case for a block transform: over 30 dB (8 grey levels RMS;
    // measured 33.2 at the quantizer of 18).
    let mut planes = Vec::new();
    i420_into(&frames[0], [255; 3], &mut planes);
    let se: f64 = luma
        .iter()
        .zip(&planes)
        .map(|(&a, &b)| (f64::from(a) - f64::from(b)).powi(2))
        .sum();
    let luma_db = 10.0 * (255.0f64.powi(2) / (se / luma.len() as f64)).log10();
    assert!(luma_db > 30.0, "luma PSNR {luma_db:.1} dB");
    // Against the RGB frame, one-pixel lines of saturated colour also share their 2 x 2
    // chroma with white neighbours (4:2:0), which no quantizer restores: over 24 dB here
    // (measured 26.3), where a frame that is mostly background gives over 40 (tests/it/video.rs).
    let db = psnr(&frames[0], dw, &rgb);
    assert!(db > 24.0, "PSNR {db:.1} dB");
    // The padding column and row are the pad colour (white, within the codec's error).
    for y in 0..dh {
        let i = 3 * (y * dw + dw - 1) as usize;
        assert!(rgb[i..i + 3].iter().all(|&c| c >= 230), "pad at row {y}");
    }
}

#[test]
fn a_frame_of_another_size_or_too_large_a_video_is_refused() {
    let timing = VideoTiming::new(0.1);
    let mut s = Mp4Stream::new(Cursor::new(Vec::new()), 32, 32, timing, [255; 3]).unwrap();
    let e = s.push(&image::RgbaImage::new(16, 32)).unwrap_err();
    assert!(e.to_string().contains("frame 0 is (16, 32) px"), "{e}");
    let e = Mp4Stream::new(Cursor::new(Vec::new()), 4000, 16, timing, [255; 3])
        .err()
        .unwrap();
    assert!(e.to_string().contains("too large"), "{e}");
}
