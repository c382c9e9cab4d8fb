//! Animated GIF, streamed: one global palette that holds the scene's own colours exactly (the
//! caller knows them before the first frame) and, in the entries left, colours learnt from the
//! first frame for the anti-aliased shades; each later frame stored as just the rectangle that
//! changed, so the file stays small. Which drawn frames the GIF keeps, and for how long each
//! shows, is [`GifTiming`]: GIF delays are whole centiseconds and at least 2 of them.

use std::collections::{BTreeSet, HashMap, HashSet};
use std::io::Write;

/// Entries of a GIF palette.
pub const MAX_COLORS: usize = 256;

/// The shortest frame delay, in centiseconds, that players honour: browsers slow anything
/// shorter down to 10.
pub const MIN_DELAY_CS: u16 = 2;

/// The most pixels a GIF frame may have (4096 x 4096, or e.g. 8192 x 2048). The GIF is made
/// from whole frames in order: the writer keeps the previous frame (for the rectangle that
/// changed) and the frame's palette indices besides the frames in flight, and the renderers
/// keep their own layers. At this size `wmr run --gif` stays within 1 GiB (measured peak in
/// the README); frames of 8192 x 8192 took 2.6 to 3.5 GB, so larger GIF frames are refused before
/// anything is drawn. The PNG frames and the MP4 have limits of their own.
pub const MAX_PIXELS: u64 = 4096 * 4096;

/// Frames too large for a GIF ([`MAX_PIXELS`]).
#[derive(Debug, thiserror::Error)]
#[error(
    "{width} x {height} px is {} pixels, over the GIF limit of {MAX_PIXELS} (4096 x 4096), which keeps a GIF run within 1 GiB of memory; make the frames smaller or leave out --gif (the PNG frames may be up to 8192 x 8192)",
    u64::from(*width) * u64::from(*height)
)]
pub struct TooLarge {
    pub width: u32,
    pub height: u32,
}

/// Whether frames of `width` x `height` may be made into a GIF: at most [`MAX_PIXELS`], and
/// each side within the format's 16 bits.
pub fn check_size(width: u32, height: u32) -> Result<(), TooLarge> {
    let pixels = u64::from(width) * u64::from(height);
    if pixels > MAX_PIXELS || width > u32::from(u16::MAX) || height > u32::from(u16::MAX) {
        return Err(TooLarge { width, height });
    }
    Ok(())
}

/// Which of a run's drawn frames the GIF keeps and how long each kept one shows.
#[derive(Clone, Debug, PartialEq)]
pub struct GifTiming {
    /// Frames drawn (and written as PNG).
    pub drawn: usize,
    /// How long each drawn frame lasts, in seconds.
    pub frame_seconds: f64,
    /// Every `every`-th drawn frame is kept (1: all), and the last one always.
    pub every: usize,
    /// The kept frames' indices among the drawn ones, increasing.
    pub kept: Vec<usize>,
    /// Each kept frame's delay in centiseconds (at least [`MIN_DELAY_CS`]).
    pub delays_cs: Vec<u16>,
}

impl GifTiming {
    /// The schedule for `drawn` frames that each last `frame_seconds` of playback: all of them
    /// when a frame lasts at least 0.02 s; otherwise every m-th (the smallest m with
    /// m * frame_seconds >= 0.02 s) and the last, so the GIF still plays in real time. A kept
    /// frame shows until the next kept one would have been drawn; start times are rounded to
    /// centiseconds as a whole (not delay by delay), so the total stays `drawn * frame_seconds`
    /// however many frames are dropped. The last frame shows for at least 2 cs: when it would
    /// be shorter, it starts earlier and the kept frames it would overlap are left out.
    pub fn new(drawn: usize, frame_seconds: f64) -> Self {
        let frame_cs = if frame_seconds.is_finite() && frame_seconds > 0.0 {
            frame_seconds * 100.0
        } else {
            f64::from(MIN_DELAY_CS)
        };
        // 4 steps of 0.005 s are 2 cs, not 1.9999999999999998.
        let frame_cs = match frame_cs.round() {
            whole if (frame_cs - whole).abs() < 1e-9 * frame_cs => whole,
            _ => frame_cs,
        };
        let min = f64::from(MIN_DELAY_CS);
        let every = (min / frame_cs).ceil().max(1.0) as usize;
        let at = |i: usize| (i as f64 * frame_cs).round() as i64;
        let min = i64::from(MIN_DELAY_CS);
        let Some(last) = drawn.checked_sub(1) else {
            return Self {
                drawn,
                frame_seconds,
                every,
                kept: Vec::new(),
                delays_cs: Vec::new(),
            };
        };
        let end = at(drawn).max(min);
        // The last frame starts where it would be drawn, or 2 cs before the end.
        let last_start = at(last).min(end - min).max(0);
        let mut starts: Vec<(usize, i64)> = (0..last)
            .step_by(every)
            .map(|i| (i, at(i)))
            .filter(|&(i, s)| i == 0 || s + min <= last_start)
            .collect();
        if last > 0 || starts.is_empty() {
            starts.push((last, last_start));
        }
        // Rounding noise (or a run too short for 2 cs a frame) never makes a delay below 2 cs.
        for k in 1..starts.len() {
            starts[k].1 = starts[k].1.max(starts[k - 1].1 + min);
        }
        let ends = starts.iter().skip(1).map(|s| s.1).chain([end]);
        let delays_cs = starts
            .iter()
            .zip(ends)
            .map(|(s, e)| (e - s.1).clamp(min, i64::from(u16::MAX)) as u16)
            .collect();
        Self {
            drawn,
            frame_seconds,
            every,
            kept: starts.into_iter().map(|s| s.0).collect(),
            delays_cs,
        }
    }

    /// The GIF's playback time, in centiseconds.
    pub fn total_cs(&self) -> u64 {
        self.delays_cs.iter().map(|&d| u64::from(d)).sum()
    }

    /// The mean delay of a kept frame, in seconds (0 when none is kept).
    pub fn mean_delay_s(&self) -> f64 {
        match self.kept.len() {
            0 => 0.0,
            n => self.total_cs() as f64 / 100.0 / n as f64,
        }
    }

    /// Whether frames are left out.
    pub fn drops_frames(&self) -> bool {
        self.kept.len() < self.drawn
    }

    /// One line for the terminal when frames are left out: how many `file` keeps, and that
    /// `cause` (what set the frame time) asked for frames under 2 cs.
    pub fn note(&self, file: &str, cause: &str) -> Option<String> {
        let suffix = match (self.every % 10, self.every % 100) {
            (_, 11..=13) => "th",
            (1, _) => "st",
            (2, _) => "nd",
            (3, _) => "rd",
            _ => "th",
        };
        self.drops_frames().then(|| {
            format!(
                "note: {file} keeps {} of {} frames (every {}{suffix} and the last): {cause} gives {} s a frame, under the GIF minimum of 0.02 s, so the GIF still plays in real time; the PNG frames are all there",
                self.kept.len(),
                self.drawn,
                self.every,
                self.frame_seconds,
            )
        })
    }
}

/// Most distinct shades a palette is chosen from (an even sample of them when there are more),
/// so choosing stays cheap whatever the frame.
const MAX_CANDIDATES: usize = 4096;

/// Largest channel error a frame's pixels may have in the global palette; a frame with worse
/// carries a colour table of its own.
const GLOBAL_TOLERANCE: u8 = 4;

/// A GIF colour table and the map from pixel colours to its entries.
struct Palette {
    /// RGB of each entry: the reserved colours first, in the order given.
    colors: Vec<[u8; 3]>,
    /// Entry of each colour met so far (the reserved ones from the start), and the largest
    /// channel difference between the two.
    lookup: HashMap<[u8; 3], (u8, u8)>,
}

impl Palette {
    /// `reserved` (at most [`MAX_COLORS`] of them, duplicates dropped) as entries of their own,
    /// then the other colours of `pixels`: all of them when they fit, else as many as fit,
    /// each the one farthest from the entries so far (which keeps the worst error small: the
    /// shades are anti-aliased blends of the reserved colours).
    fn new(reserved: &[[u8; 3]], pixels: impl Iterator<Item = [u8; 3]>) -> Self {
        let mut colors: Vec<[u8; 3]> = Vec::with_capacity(MAX_COLORS);
        let mut seen = HashSet::new();
        for &c in reserved {
            if colors.len() < MAX_COLORS && seen.insert(c) {
                colors.push(c);
            }
        }
        let own_entries = colors.len();
        let shades: BTreeSet<[u8; 3]> = pixels.filter(|c| !seen.contains(c)).collect();
        let free = MAX_COLORS - colors.len();
        if shades.len() <= free {
            colors.extend(shades);
        } else {
            let every = shades.len().div_ceil(MAX_CANDIDATES);
            let candidates: Vec<[u8; 3]> = shades.into_iter().step_by(every).collect();
            farthest_points(&mut colors, &candidates, free);
        }
        if colors.is_empty() {
            colors.push([255, 255, 255]);
        }
        let lookup = colors
            .iter()
            .enumerate()
            .take(own_entries)
            .map(|(i, &c)| (c, (i as u8, 0)))
            .collect();
        Self { colors, lookup }
    }

    /// The entry of a colour: its own when it has one, the nearest (in RGB, first of equals)
    /// otherwise; and the largest channel difference between them.
    fn index_of(&mut self, rgb: [u8; 3]) -> (u8, u8) {
        let colors = &self.colors;
        *self.lookup.entry(rgb).or_insert_with(|| {
            let mut best = (u32::MAX, 0);
            for (i, c) in colors.iter().enumerate() {
                let d = distance2(*c, rgb);
                if d < best.0 {
                    best = (d, i);
                }
            }
            let c = colors[best.1];
            let err = (0..3).map(|k| c[k].abs_diff(rgb[k])).max().unwrap_or(0);
            (best.1 as u8, err)
        })
    }

    fn rgb_table(&self) -> Vec<u8> {
        self.colors.iter().flatten().copied().collect()
    }
}

fn distance2(a: [u8; 3], b: [u8; 3]) -> u32 {
    (0..3).map(|k| u32::from(a[k].abs_diff(b[k])).pow(2)).sum()
}

/// Adds up to `n` of `candidates` to `colors`, each time the one farthest from all of
/// `colors` (the first of equals), until every candidate has an entry or `n` were added.
fn farthest_points(colors: &mut Vec<[u8; 3]>, candidates: &[[u8; 3]], n: usize) {
    let mut nearest: Vec<u32> = candidates
        .iter()
        .map(|&c| {
            colors
                .iter()
                .map(|&e| distance2(e, c))
                .min()
                .unwrap_or(u32::MAX)
        })
        .collect();
    for _ in 0..n {
        let Some((far, &d)) = nearest
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(&a.0)))
        else {
            return;
        };
        if d == 0 {
            return;
        }
        let pick = candidates[far];
        colors.push(pick);
        for (m, &c) in nearest.iter_mut().zip(candidates) {
            *m = (*m).min(distance2(pick, c));
        }
    }
}

/// An animated GIF written frame by frame.
pub struct GifStream<W: Write> {
    encoder: gif::Encoder<W>,
    reserved: Vec<[u8; 3]>,
    global: Palette,
    previous: Option<image::RgbaImage>,
    width: u16,
    height: u16,
}

impl<W: Write> GifStream<W> {
    /// A GIF of `first`'s size whose colour tables hold each of `reserved` exactly, the
    /// global one filled up with shades of `first`, which is not written (push it).
    pub fn new(
        out: W,
        first: &image::RgbaImage,
        reserved: &[[u8; 3]],
    ) -> Result<Self, gif::EncodingError> {
        let (width, height) = (first.width() as u16, first.height() as u16);
        let colors: HashSet<[u8; 3]> = first.pixels().map(|p| [p[0], p[1], p[2]]).collect();
        let global = Palette::new(reserved, colors.into_iter());
        let mut encoder = gif::Encoder::new(out, width, height, &global.rgb_table())?;
        encoder.set_repeat(gif::Repeat::Infinite)?;
        Ok(Self {
            encoder,
            reserved: reserved.to_vec(),
            global,
            previous: None,
            width,
            height,
        })
    }

    /// Appends a frame shown for `delay_cs` centiseconds: the rectangle that changed since the
    /// previous one, in the global palette when that holds the rectangle's colours to within
    /// a few steps, else in a colour table of its own.
    pub fn push(
        &mut self,
        img: &image::RgbaImage,
        delay_cs: u16,
    ) -> Result<(), gif::EncodingError> {
        let (w, h) = (usize::from(self.width), usize::from(self.height));
        let (x0, y0, x1, y1) = match &self.previous {
            Some(prev) => changed_box(img.as_raw(), prev.as_raw(), w, h),
            None => (0, 0, w, h),
        };
        // The rectangle's pixels, read in place (no copy of them: a frame can be 64 MiB).
        let raw = img.as_raw();
        let rect = || {
            (y0..y1)
                .flat_map(move |y| raw[4 * (y * w + x0)..4 * (y * w + x1)].chunks_exact(4))
                .map(|p| [p[0], p[1], p[2]])
        };
        // Neighbouring pixels are mostly the same colour: each run is looked up once.
        let mut distinct = HashSet::new();
        let mut last = None;
        for c in rect() {
            if last != Some(c) {
                distinct.insert(c);
                last = Some(c);
            }
        }
        let global = &mut self.global;
        let worst = distinct.iter().map(|&c| global.index_of(c).1).max();
        let mut local = None;
        if worst.unwrap_or(0) > GLOBAL_TOLERANCE {
            local = Some(Palette::new(&self.reserved, distinct.into_iter()));
        }
        let palette = local.as_mut().unwrap_or(&mut self.global);
        let mut last = None;
        let mut sub = Vec::with_capacity((x1 - x0) * (y1 - y0));
        sub.extend(rect().map(|c| match last {
            Some((l, i)) if l == c => i,
            _ => {
                let i = palette.index_of(c).0;
                last = Some((c, i));
                i
            }
        }));
        let local_table = local.map(|p| p.rgb_table());
        let mut frame =
            gif::Frame::from_indexed_pixels((x1 - x0) as u16, (y1 - y0) as u16, sub, None);
        frame.palette = local_table;
        frame.left = x0 as u16;
        frame.top = y0 as u16;
        frame.delay = delay_cs;
        frame.dispose = gif::DisposalMethod::Keep;
        self.encoder.write_frame(&frame)?;
        match &mut self.previous {
            Some(prev) => prev.copy_from_slice(img.as_raw()),
            None => self.previous = Some(img.clone()),
        }
        Ok(())
    }
}

/// The bounding box (x0, y0, x1, y1) of the pixels that differ between two `w` x `h` RGBA
/// images; one pixel when none does, so the frame keeps its delay.
fn changed_box(img: &[u8], prev: &[u8], w: usize, h: usize) -> (usize, usize, usize, usize) {
    let (mut a, mut b, mut c, mut d) = (w, h, 0, 0);
    for y in 0..h {
        let row = &img[4 * y * w..4 * (y + 1) * w];
        let prow = &prev[4 * y * w..4 * (y + 1) * w];
        if row == prow {
            continue;
        }
        let differs = |(p, q): (&[u8], &[u8])| p != q;
        let pixels = || row.chunks_exact(4).zip(prow.chunks_exact(4));
        let first = pixels().position(differs).unwrap_or(0);
        let last = w - pixels().rev().position(differs).unwrap_or(0);
        a = a.min(first);
        c = c.max(last);
        b = b.min(y);
        d = d.max(y + 1);
    }
    if c <= a { (0, 0, 1, 1) } else { (a, b, c, d) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Independent check of a schedule: kept frames, their delays, the rules they must keep.
    fn check_rules(t: &GifTiming, frame_s: f64) {
        assert_eq!(t.kept.len(), t.delays_cs.len());
        assert_eq!(t.kept.first(), Some(&0));
        assert_eq!(t.kept.last(), Some(&(t.drawn - 1)));
        assert!(t.kept.windows(2).all(|w| w[0] < w[1]));
        assert!(t.delays_cs.iter().all(|&d| d >= 2), "{:?}", t.delays_cs);
        let total = t.drawn as f64 * frame_s * 100.0;
        if total >= 4.0 {
            let off = (t.total_cs() as f64 - total).abs();
            assert!(off <= 0.5 + 1e-9 * total, "{} vs {total}", t.total_cs());
        }
    }

    #[test]
    fn frames_of_two_cs_or_more_are_all_kept_at_their_own_delay() {
        let t = GifTiming::new(63, 0.5);
        assert_eq!(t.every, 1);
        assert_eq!(t.kept, (0..63).collect::<Vec<_>>());
        assert!(t.delays_cs.iter().all(|&d| d == 50));
        // 4 steps of 0.005 s are 0.02 s, whatever the float product says.
        let t = GifTiming::new(11, 4.0 * 0.005);
        assert_eq!((t.every, t.kept.len(), t.total_cs()), (1, 11, 22));
        check_rules(&t, 0.02);
    }

    #[test]
    fn frames_of_one_cs_keep_every_second_and_real_time() {
        // 101 frames of 0.01 s: 101 cs in all. Every 2nd is kept while at least 2 cs remain
        // for the last one, which starts at 99 cs: frames 0, 2, ..., 96, then 100.
        let t = GifTiming::new(101, 0.01);
        assert_eq!(t.every, 2);
        let mut want: Vec<usize> = (0..=96).step_by(2).collect();
        want.push(100);
        assert_eq!(t.kept, want);
        assert_eq!(t.total_cs(), 101);
        assert_eq!(&t.delays_cs[t.delays_cs.len() - 2..], &[3, 2]);
        check_rules(&t, 0.01);
    }

    #[test]
    fn every_schedule_keeps_the_rules() {
        for &frame_s in &[
            0.001, 0.003, 0.0066, 0.01, 0.015, 0.019, 0.02, 0.025, 0.1, 1.0,
        ] {
            for drawn in [1, 2, 3, 5, 17, 100, 1001] {
                let t = GifTiming::new(drawn, frame_s);
                let m = (1..).find(|m| *m as f64 * frame_s >= 0.02 - 1e-12).unwrap();
                assert_eq!(t.every, m, "{frame_s} s");
                // Kept frames other than the last are multiples of m.
                assert!(t.kept[..t.kept.len() - 1].iter().all(|i| i % m == 0));
                check_rules(&t, frame_s);
            }
        }
    }

    #[test]
    fn reserved_colours_are_their_own_entries_and_others_the_nearest() {
        let mut img = image::RgbaImage::from_pixel(8, 8, image::Rgba([255, 255, 255, 255]));
        img.put_pixel(0, 0, image::Rgba([0, 0, 255, 255]));
        img.put_pixel(1, 0, image::Rgba([128, 128, 255, 255]));
        let reserved = [[255, 255, 255], [0, 0, 255], [255, 0, 0], [0, 0, 255]];
        let mut p = Palette::new(&reserved, img.pixels().map(|p| [p[0], p[1], p[2]]));
        // Duplicates dropped; the one shade of the frame gets an entry of its own.
        assert_eq!(
            p.colors,
            vec![[255, 255, 255], [0, 0, 255], [255, 0, 0], [128, 128, 255]]
        );
        assert_eq!(p.index_of([0, 0, 255]), (1, 0));
        assert_eq!(p.index_of([255, 0, 0]), (2, 0));
        assert_eq!(p.index_of([250, 10, 10]), (2, 10));
        assert_eq!(p.index_of([120, 120, 250]), (3, 8));
    }

    #[test]
    fn many_shades_share_the_entries_left_with_a_small_worst_error() {
        // 4096 shades: a 64 x 64 grid of red and green steps of 4 (blue 255).
        let shades: Vec<[u8; 3]> = (0..64 * 64)
            .map(|i| [(i % 64 * 4) as u8, (i / 64 * 4) as u8, 255])
            .collect();
        let reserved = [[0, 0, 255], [255, 0, 0]];
        let mut p = Palette::new(&reserved, shades.iter().copied());
        assert_eq!(p.colors.len(), MAX_COLORS);
        assert_eq!(&p.colors[..2], &reserved);
        assert_eq!(p.index_of([0, 0, 255]), (0, 0));
        assert_eq!(p.index_of([255, 0, 0]), (1, 0));
        // 254 points cover the 252 x 252 square to within about 252 / sqrt(254) / sqrt(2) per
        // axis, so every shade is within 16 of its entry.
        let worst = shades.iter().map(|&c| p.index_of(c).1).max().unwrap();
        assert!(worst <= 16, "worst channel error {worst}");
    }

    #[test]
    fn a_frame_whose_shades_the_global_palette_lacks_brings_its_own() {
        let white = image::Rgba([255, 255, 255, 255]);
        let first = image::RgbaImage::from_pixel(4, 4, white);
        let mut second = first.clone();
        second.put_pixel(1, 2, image::Rgba([128, 128, 255, 255]));
        let mut bytes = Vec::new();
        {
            let mut gif =
                GifStream::new(&mut bytes, &first, &[[255, 255, 255], [0, 0, 255]]).unwrap();
            gif.push(&first, 7).unwrap();
            gif.push(&second, 9).unwrap();
            gif.push(&second, 11).unwrap();
        }
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::Indexed);
        let mut dec = opts.read_info(bytes.as_slice()).unwrap();
        assert_eq!(dec.global_palette().unwrap(), &[255, 255, 255, 0, 0, 255]);
        let f = dec.read_next_frame().unwrap().unwrap();
        assert_eq!(
            (f.width, f.height, f.delay, f.palette.is_none()),
            (4, 4, 7, true)
        );
        // Only the changed pixel, in a table of its own holding it exactly.
        let f = dec.read_next_frame().unwrap().unwrap().clone();
        assert_eq!((f.left, f.top, f.width, f.height, f.delay), (1, 2, 1, 1, 9));
        let table = f.palette.unwrap();
        let i = usize::from(f.buffer[0]);
        assert_eq!(&table[3 * i..3 * i + 3], &[128, 128, 255]);
        // Nothing changed: one pixel keeps the delay.
        let f = dec.read_next_frame().unwrap().unwrap();
        assert_eq!((f.width, f.height, f.delay), (1, 1, 11));
    }
}
