//! Reflectivity: a hand must return the light its depth implies.
//!
//! An active camera's amplitude falls with the square of the distance the light really
//! travelled: A ∝ ρ / r², ρ the surface's reflectance. A continuous-wave camera reports a
//! surface beyond its unambiguous range U at r − kU (wrapping) while its amplitude still
//! comes from r, so the surface's *apparent reflectance* A·r̂², with r̂ the reported
//! distance, is ρ·r̂²/r²: a wall at 8 m seen by a 20 MHz camera (U = 7.49 m) at 0.51 m looks
//! 250 times darker than it is.
//!
//! Each blob's apparent reflectance (the median of A·r̂² over its pixels) is compared with
//! the frame's: the 90th percentile of A·r̂² over a grid of one valid sample in 144 — real
//! surfaces at their true distance, unless nearly all the view has wrapped. A blob below
//! `min_reflectivity` of it is not a hand. Skin reflects about 0.2–0.6 in the near infrared
//! (darker to lighter skin; the simulator's `skin_albedo`), walls and clothing up to about
//! 0.9, and the image's corners lose up to half their light to the lens's falloff: 0.1
//! keeps the darkest hand off-axis and still rejects a surface wrapped from three times its
//! reported distance.
//!
//! Samples below a quarter of that threshold are removed from the keyed depth before it is
//! filtered ([`Reflectivity::remove_unlit`]): a wall wrapped to half a metre would stand in
//! front of the hand and hide its outline. Seeds must pass the full threshold
//! ([`Light`]), blobs too ([`Reflectivity::passes`]).
//!
//! Frames without an amplitude image skip the test, as does `min_reflectivity = 0`.
//! Amplitude units do not matter (the test is a ratio within one frame).

use crate::geometry::PixelRays;
use crate::image::{DepthImage, Image};
use crate::label::Component;

/// The percentile of the frame's apparent reflectance a blob is compared with.
const FRAME_PERCENTILE: f32 = 0.9;

/// One sample in `GRID × GRID` enters the frame's reference (533 at 320×240).
const GRID: usize = 12;

/// A blob's median is taken over one pixel in `BLOB_STEP × BLOB_STEP`.
const BLOB_STEP: usize = 2;

/// Samples below this part of the threshold are removed before segmentation.
const REMOVE_PART: f32 = 0.25;

/// Scratch of the reflectivity test.
#[derive(Debug, Clone, Default)]
pub struct Reflectivity {
    values: Vec<f32>,
    /// The least apparent reflectance of a hand this frame (amplitude units × mm²), when
    /// the test is on and the frame has a reference.
    threshold: Option<f32>,
    /// Whether any sample of the reference grid fell below the removal level.
    dark: bool,
}

/// The per-pixel form of the test, for seeds: whether a sample is lit enough to be part
/// of a hand (a seed on a wrapped surface would spend the segmenter's attempts).
#[derive(Debug, Clone, Copy)]
pub struct Light<'a> {
    amplitude: &'a [u16],
    depth: &'a DepthImage,
    rays: &'a PixelRays,
    threshold: f32,
}

impl Light<'_> {
    /// Whether pixel `(x, y)` returns at least the frame's threshold.
    #[inline]
    pub fn lit(&self, x: usize, y: usize) -> bool {
        apparent(self.amplitude, self.depth, self.rays, x, y).is_some_and(|v| v >= self.threshold)
    }
}

/// Amplitude × squared reported distance (mm²) of pixel `(x, y)`, if it has both.
#[inline]
fn apparent(
    amplitude: &[u16],
    depth: &DepthImage,
    rays: &PixelRays,
    x: usize,
    y: usize,
) -> Option<f32> {
    let i = y * depth.width() + x;
    let (a, z) = (amplitude[i], depth.data()[i]);
    if a == 0 || z == 0 {
        return None;
    }
    let [px, py, pz] = rays.point_mm(x, y, z as f32);
    Some(a as f32 * (px * px + py * py + pz * pz))
}

/// The value at `fraction` (0–1) of `v` once sorted (reorders `v`).
fn quantile(v: &mut [f32], fraction: f32) -> Option<f32> {
    if v.is_empty() {
        return None;
    }
    let k = ((v.len() - 1) as f32 * fraction).round() as usize;
    let (_, q, _) = v.select_nth_unstable_by(k, f32::total_cmp);
    Some(*q)
}

impl Reflectivity {
    /// Takes the frame's threshold, `min_relative` of its reference, from `depth`
    /// (decoded, 0 where nothing was measured) and `amplitude` (`None`, or
    /// `min_relative = 0`: the test is off for this frame). Reserves once what the frame
    /// can need, so a warm tracker does not allocate.
    pub fn prepare(
        &mut self,
        min_relative: f32,
        depth: &DepthImage,
        amplitude: Option<&[u16]>,
        rays: &PixelRays,
    ) {
        let (w, h) = (depth.width(), depth.height());
        self.threshold = None;
        self.values.clear();
        self.values.reserve(w * h);
        let Some(amp) = amplitude.filter(|a| a.len() == w * h && min_relative > 0.0) else {
            return;
        };
        for y in (GRID / 2..h).step_by(GRID) {
            for x in (GRID / 2..w).step_by(GRID) {
                self.values.extend(apparent(amp, depth, rays, x, y));
            }
        }
        self.threshold = quantile(&mut self.values, FRAME_PERCENTILE).map(|r| min_relative * r);
        self.dark = self
            .threshold
            .is_some_and(|t| self.values.iter().any(|&v| v < REMOVE_PART * t));
    }

    /// Removes (sets to 0) the samples of `keyed` within the key's `spans` that return
    /// less than a quarter of the threshold: wrapped surfaces, which would otherwise stand
    /// in front of the hand (a surface wrapped from D to d is (d/D)² darker; a quarter
    /// spares black cloth). Skipped when no sample of the reference grid is that dark.
    pub fn remove_unlit(
        &self,
        keyed: &mut DepthImage,
        spans: &[Option<(u32, u32)>],
        amplitude: Option<&[u16]>,
        rays: &PixelRays,
    ) {
        let (Some(t), Some(amp), true) = (self.threshold, amplitude, self.dark) else {
            return;
        };
        let level = REMOVE_PART * t;
        let w = keyed.width();
        if amp.len() != w * keyed.height() {
            return;
        }
        for (y, span) in spans.iter().enumerate() {
            let Some((a, b)) = *span else { continue };
            for x in a as usize..=b as usize {
                // No light at all (or no depth: already 0) is below any level.
                if apparent(amp, keyed, rays, x, y).is_none_or(|v| v < level) {
                    keyed.row_mut(y)[x] = 0;
                }
            }
        }
    }

    /// The per-pixel test for this frame (`amplitude` as given to [`Self::prepare`]), if
    /// it is on.
    pub fn light<'a>(
        &self,
        depth: &'a DepthImage,
        amplitude: Option<&'a [u16]>,
        rays: &'a PixelRays,
    ) -> Option<Light<'a>> {
        Some(Light {
            amplitude: amplitude?,
            depth,
            rays,
            threshold: self.threshold?,
        })
    }

    /// Whether component `label` (statistics `c`) returns at least the frame's threshold
    /// for its depth; true when the test is off.
    pub fn passes(
        &mut self,
        label: u32,
        c: &Component,
        labels: &Image<u32>,
        depth: &DepthImage,
        amplitude: Option<&[u16]>,
        rays: &PixelRays,
    ) -> bool {
        let (Some(threshold), Some(amp)) = (self.threshold, amplitude) else {
            return true;
        };
        let [x0, y0, x1, y1] = c.bbox.map(|v| v as usize);
        // Every other row and column: a median of a quarter of the pixels is as good; a
        // blob too thin to have any on that grid is taken whole.
        for step in [BLOB_STEP, 1] {
            self.values.clear();
            for y in (y0..=y1).step_by(step) {
                let row = labels.row(y);
                for x in (x0..=x1).step_by(step) {
                    if row[x] == label {
                        self.values.extend(apparent(amp, depth, rays, x, y));
                    }
                }
            }
            if !self.values.is_empty() {
                break;
            }
        }
        // A blob with no amplitude at all (every pixel dark) returned no light.
        quantile(&mut self.values, 0.5).unwrap_or(0.0) >= threshold
    }
}

#[cfg(test)]
mod tests;
