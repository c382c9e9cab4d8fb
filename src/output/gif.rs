//! Animated GIF, streamed: one global palette learnt from the first frame (which already holds
//! every colour of the plot: the legend shows the robot's and the path's), and each later frame
//! stored as just the rectangle that changed, so the file stays small.

use std::collections::HashMap;
use std::io::Write;

/// Colours in the palette. A plot has a handful of colours plus their anti-aliased blends.
pub const PALETTE_COLORS: usize = 64;

pub struct GifStream<W: Write> {
    encoder: gif::Encoder<W>,
    quant: color_quant::NeuQuant,
    lookup: HashMap<[u8; 4], u8>,
    previous: Option<Vec<u8>>,
    width: u16,
    height: u16,
    delay_cs: u16,
}

/// GIF frame delay in centiseconds for `seconds` of animation time per frame (at least 2:
/// browsers slow anything shorter down to 10).
pub fn delay_cs(seconds: f64) -> u16 {
    (seconds * 100.0).round().clamp(2.0, 65535.0) as u16
}

impl<W: Write> GifStream<W> {
    pub fn new(
        out: W,
        first: &image::RgbaImage,
        delay_cs: u16,
    ) -> Result<Self, gif::EncodingError> {
        let (width, height) = (first.width() as u16, first.height() as u16);
        let quant = color_quant::NeuQuant::new(10, PALETTE_COLORS, first.as_raw());
        let mut encoder = gif::Encoder::new(out, width, height, &quant.color_map_rgb())?;
        encoder.set_repeat(gif::Repeat::Infinite)?;
        Ok(Self {
            encoder,
            quant,
            lookup: HashMap::new(),
            previous: None,
            width,
            height,
            delay_cs,
        })
    }

    pub fn push(&mut self, img: &image::RgbaImage) -> Result<(), gif::EncodingError> {
        let (w, h) = (self.width as usize, self.height as usize);
        let index: Vec<u8> = img
            .as_raw()
            .chunks_exact(4)
            .map(|p| {
                let key = [p[0], p[1], p[2], p[3]];
                *self
                    .lookup
                    .entry(key)
                    .or_insert_with(|| self.quant.index_of(p) as u8)
            })
            .collect();
        // The bounding box of what changed since the last frame (the whole frame at first).
        let (mut x0, mut y0, mut x1, mut y1) = (0, 0, w, h);
        if let Some(prev) = &self.previous {
            let (mut a, mut b, mut c, mut d) = (w, h, 0, 0);
            for y in 0..h {
                let row = &index[y * w..(y + 1) * w];
                let prow = &prev[y * w..(y + 1) * w];
                if row == prow {
                    continue;
                }
                let first = row.iter().zip(prow).position(|(p, q)| p != q).unwrap_or(0);
                let last = w - row
                    .iter()
                    .rev()
                    .zip(prow.iter().rev())
                    .position(|(p, q)| p != q)
                    .unwrap_or(0);
                a = a.min(first);
                c = c.max(last);
                b = b.min(y);
                d = d.max(y + 1);
            }
            if c <= a {
                // Nothing changed: one pixel keeps the frame's delay.
                (a, b, c, d) = (0, 0, 1, 1);
            }
            (x0, y0, x1, y1) = (a, b, c, d);
        }
        let mut sub = Vec::with_capacity((x1 - x0) * (y1 - y0));
        for y in y0..y1 {
            sub.extend_from_slice(&index[y * w + x0..y * w + x1]);
        }
        let mut frame =
            gif::Frame::from_indexed_pixels((x1 - x0) as u16, (y1 - y0) as u16, sub, None);
        frame.left = x0 as u16;
        frame.top = y0 as u16;
        frame.delay = self.delay_cs;
        frame.dispose = gif::DisposalMethod::Keep;
        self.encoder.write_frame(&frame)?;
        self.previous = Some(index);
        Ok(())
    }
}
