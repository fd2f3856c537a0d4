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
    /// Mean of the spans' middle columns, weighted by their widths (the body's middle when
    /// the user fills the key).
    pub mean_x: f32,
    /// The far limit the key applied, mm: a surface cut off by it continues beyond.
    pub far_mm: u16,
}

/// Keeps `z` in `[near, far]` (of `inp`, or of `out` itself when `inp` is `None`);
/// returns the first and last kept offsets.
#[inline(always)]
fn key_row(inp: Option<&[u16]>, out: &mut [u16], near: u16, far: u16) -> Option<(usize, usize)> {
    let keep = |z: u16| if z >= near && z <= far { z } else { 0 };
    match inp {
        Some(inp) => out.iter_mut().zip(inp).for_each(|(o, &z)| *o = keep(z)),
        None => out.iter_mut().for_each(|o| *o = keep(*o)),
    }
    Some((first_kept(out)?, last_kept(out)?))
}

/// Whether a chunk holds a kept sample (an OR over it, vectorised).
#[inline(always)]
fn any_kept(c: &[u16]) -> bool {
    c.iter().fold(0u16, |a, &z| a | z) != 0
}

/// The chunks the ends are looked for in, coarse to fine: a test per block of 64 samples
/// (4 vector registers) costs less than the loop around it, and the block's end is then
/// found 16 samples at a time and last one by one.
const BLOCK: usize = 64;
const CHUNK: usize = 16;

#[inline(always)]
fn first_kept(row: &[u16]) -> Option<usize> {
    let b = row.chunks(BLOCK).position(any_kept)? * BLOCK;
    let c = b + row[b..].chunks(CHUNK).position(any_kept)? * CHUNK;
    Some(c + row[c..].iter().position(|&z| z != 0)?)
}

#[inline(always)]
fn last_kept(row: &[u16]) -> Option<usize> {
    let b = row.len() - row.rchunks(BLOCK).position(any_kept)? * BLOCK;
    let c = b - row[..b].rchunks(CHUNK).position(any_kept)? * CHUNK;
    row[..c].iter().rposition(|&z| z != 0)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn key_row_avx2(
    inp: Option<&[u16]>,
    out: &mut [u16],
    near: u16,
    far: u16,
) -> Option<(usize, usize)> {
    key_row(inp, out, near, far)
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
        self.run(Some(src), dst, stats);
        Ok(())
    }

    /// Keys `img` in place (one image less to stream through the cache) and fills `stats`;
    /// the same result as [`Key::apply`].
    pub fn apply_in_place(&self, img: &mut DepthImage, stats: &mut KeyStats) {
        self.run(None, img, stats)
    }

    fn run(&self, src: Option<&DepthImage>, dst: &mut DepthImage, stats: &mut KeyStats) {
        let (w, h) = (dst.width(), dst.height());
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
        stats.far_mm = self.far_mm;
        let (mut weight, mut sum_mid) = (0.0f64, 0.0f64);
        let (near, far) = (self.near_mm.max(1), self.far_mm);
        #[cfg(target_arch = "x86_64")]
        let avx2 = crate::simd::avx2();
        for y in 0..h {
            let out = dst.row_mut(y);
            if y < y0 || y >= y1 || x0 >= x1 {
                out.fill(0);
                stats.spans.push(None);
                continue;
            }
            let inp = src.map(|s| &s.row(y)[x0..x1]);
            out[..x0].fill(0);
            out[x1..].fill(0);
            let kept = &mut out[x0..x1];
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU supports AVX2 when `avx2` is set (checked at run time).
            let ends = if avx2 {
                unsafe { key_row_avx2(inp, kept, near, far) }
            } else {
                key_row(inp, kept, near, far)
            };
            #[cfg(not(target_arch = "x86_64"))]
            let ends = key_row(inp, kept, near, far);
            let span = ends.map(|(f, l)| ((x0 + f) as u32, (x0 + l) as u32));
            if let Some((f, l)) = span {
                let width = (l - f + 1) as f64;
                weight += width;
                sum_mid += width * (f as f64 + l as f64) / 2.0;
            }
            stats.spans.push(span);
        }
        stats.mean_x = if weight > 0.0 {
            (sum_mid / weight) as f32
        } else {
            w as f32 / 2.0
        };
    }
}
