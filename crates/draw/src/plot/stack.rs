//! Where each axes of a figure goes: equal bands from top to bottom, each band's left edge
//! moved right by what its tick labels need less than the widest's, so stacked axes (not of
//! equal scale) share their left edge (and their right one) and their x axes line up, as
//! MATLAB's `subplot` columns do. Layout only: it knows nothing of what the axes show.

use super::figure::Figure;
use crate::draw::Rect;

/// The areas [`Figure::areas`] gives, in axes order.
pub(super) fn areas(fig: &Figure) -> Vec<Rect> {
    let n = fig.axes.len().max(1) as f32;
    let band = fig.height as f32 / n;
    let bands: Vec<Rect> = (0..fig.axes.len())
        .map(|i| {
            Rect::new(
                0.0,
                i as f32 * band,
                fig.width as f32,
                (i + 1) as f32 * band,
            )
        })
        .collect();
    if fig.axes.len() < 2 {
        return bands;
    }
    let style = fig.style();
    let lefts: Vec<Option<f32>> = fig
        .axes
        .iter()
        .zip(&bands)
        .map(|(ax, &b)| (!ax.equal).then(|| ax.layout(b, style).plot.x0))
        .collect();
    let widest = lefts.iter().flatten().copied().fold(f32::MIN, f32::max);
    bands
        .into_iter()
        .zip(lefts)
        .map(|(b, left)| match left {
            Some(l) => Rect::new(b.x0 + (widest - l), b.y0, b.x1, b.y1),
            None => b,
        })
        .collect()
}
