//! Depth keying: keep only samples inside a depth window and, optionally, an image region.
//!
//! A kept sample is copied; everything else becomes 0 (no measurement), so later stages see
//! the key as missing data. Per row the stage records the span of kept samples, so the
//! median filter and the segmenters visit only rows and columns that can hold anything.

use serde::{Deserialize, Serialize};

use crate::image::DepthImage;
use crate::TrackerError;

/// A rectangle of the image, pixels: columns `x .. x + width`, rows `y .. y + height`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Roi {
    /// First column.
    pub x: u32,
    /// First row.
    pub y: u32,
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
}

/// The depth window (mm, inclusive) and the optional region of interest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Key {
    /// Nearest kept depth, mm.
    pub near_mm: u16,
    /// Farthest kept depth, mm.
    pub far_mm: u16,
    /// Image region; the whole image when `None`.
    pub roi: Option<Roi>,
}

/// Per-row spans of kept samples and a few totals.
#[derive(Debug, Clone, Default)]
pub struct KeyStats {
    /// Per row: `Some((first, last))` kept column (inclusive), `None` for an empty row.
    pub spans: Vec<Option<(u32, u32)>>,
    /// Kept samples.
    pub count: usize,
    /// Mean column of the kept samples (the body's middle when the user fills the key).
    pub mean_x: f32,
}

impl Key {
    /// Keys `src` into `dst` (same size) and fills `stats`.
    pub fn apply(
        &self,
        src: &DepthImage,
        dst: &mut DepthImage,
        stats: &mut KeyStats,
    ) -> Result<(), TrackerError> {
        src.check_same_size(dst, "keying")?;
        let (w, h) = (src.width(), src.height());
        let (x0, x1, y0, y1) = match self.roi {
            Some(r) => (
                (r.x as usize).min(w),
                (r.x as usize + r.width as usize).min(w),
                (r.y as usize).min(h),
                (r.y as usize + r.height as usize).min(h),
            ),
            None => (0, w, 0, h),
        };
        stats.spans.clear();
        stats.count = 0;
        let mut sum_x = 0u64;
        let (near, far) = (self.near_mm.max(1), self.far_mm);
        for y in 0..h {
            let out = dst.row_mut(y);
            if y < y0 || y >= y1 {
                out.fill(0);
                stats.spans.push(None);
                continue;
            }
            let inp = src.row(y);
            out[..x0].fill(0);
            out[x1..].fill(0);
            for (o, &z) in out[x0..x1].iter_mut().zip(&inp[x0..x1]) {
                *o = if z >= near && z <= far { z } else { 0 };
            }
            let row = &out[x0..x1];
            let first = row.iter().position(|&z| z != 0);
            let span = first.map(|f| {
                let l = row.iter().rposition(|&z| z != 0).unwrap_or(f);
                ((x0 + f) as u32, (x0 + l) as u32)
            });
            if span.is_some() {
                for (i, &z) in row.iter().enumerate() {
                    let k = (z != 0) as u64;
                    stats.count += k as usize;
                    sum_x += k * (x0 + i) as u64;
                }
            }
            stats.spans.push(span);
        }
        stats.mean_x = if stats.count > 0 {
            sum_x as f32 / stats.count as f32
        } else {
            w as f32 / 2.0
        };
        Ok(())
    }
}
