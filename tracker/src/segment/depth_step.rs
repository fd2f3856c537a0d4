//! Depth-step segmentation: hands are compact regions grown from the nearest points.
//!
//! 1. The body's depth is the lower median of the keyed samples (one pixel in 16).
//! 2. Seeds are samples at least `seed_margin_mm` nearer than the body, taken nearest first.
//! 3. From a seed a region grows 4-connected while the depth changes by at most `step_mm`
//!    between neighbours, stays within `band_mm` behind the seed, and within `extent_mm`
//!    of it across the image plane (in 3D, mm).
//! 4. The region's border is classified edge by edge: a step down to the background or to
//!    nothing is *clean*; a step toward something nearer is *occluded*; a neighbour within
//!    the step but beyond the band or the extent is *cut*; a neighbour outside the image is
//!    *edge* (so is one within `edge_margin_px` of it, where the median leaves no depth).
//!    A hand is a region bounded mostly by clean edges: it is kept when its area is
//!    a hand's, less than `max_cut` of its border is cut, less than `max_occluded` is
//!    occluded, less than `max_edge` lies on the image's edge, it touches
//!    no region kept before (at any depth step: that would be the hand's own arm), and its
//!    seed is not at the image's edge. A region too large or
//!    too cut is tried once more from the same seed with half the band (a hand held flat
//!    against the body shows a shallower step).
//!
//! A seed more than half a band behind a hand kept before and within its extent is that
//! hand's forearm (a depth step can part the two) and is passed over.
//!
//! Regions kept are written into the mask as 1, 2, … in the order found.

use serde::{Deserialize, Serialize};

use super::{lower_median_in, SegmentStats};
use crate::geometry::PixelRays;
use crate::image::{DepthImage, Image};
use crate::keying::KeyStats;
use crate::TrackerError;

/// Settings of the depth-step segmentation (all lengths mm, areas mm²).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DepthStepConfig {
    /// How much nearer than the body a seed must be.
    pub seed_margin_mm: f32,
    /// Largest depth change between neighbouring samples of one region.
    pub step_mm: f32,
    /// Depth a region may reach behind its seed.
    pub band_mm: f32,
    /// Distance from the seed a region may reach across the image plane.
    pub extent_mm: f32,
    /// Smallest area of a hand.
    pub min_area_mm2: f32,
    /// Largest area of a hand.
    pub max_area_mm2: f32,
    /// Largest fraction of the border cut by the band, the extent or the image border.
    pub max_cut: f32,
    /// Largest cut fraction when retrying close to the body.
    pub max_cut_close: f32,
    /// Largest fraction of the border that steps toward something nearer.
    pub max_occluded: f32,
    /// Largest fraction of the border on the image's edge (more is an arm entering the
    /// view, or a hand half out of it).
    pub max_edge: f32,
    /// Seeds this close to the image border (pixels) are not hands, and a region reaching
    /// this close has reached the edge (at least 1; the default 2 covers the 5×5 median's
    /// border).
    pub edge_margin_px: u32,
}

impl Default for DepthStepConfig {
    fn default() -> Self {
        Self {
            seed_margin_mm: 40.0,
            step_mm: 40.0,
            band_mm: 130.0,
            extent_mm: 180.0,
            min_area_mm2: 2000.0,
            max_area_mm2: 40_000.0,
            max_cut: 0.5,
            max_cut_close: 0.9,
            max_occluded: 0.25,
            max_edge: 0.05,
            edge_margin_px: 2,
        }
    }
}

/// Scratch of the depth-step segmentation.
#[derive(Debug, Clone, Default)]
pub struct DepthStep {
    sample: Vec<u16>,
    hist: Vec<u32>,
    seeds: Vec<u32>,
    /// Stamp per pixel: which region attempt visited it.
    stamp: Vec<u32>,
    next_stamp: u32,
    region: Vec<u32>,
    /// Stamps of the regions kept this frame, in order.
    kept: Vec<u32>,
    /// The kept regions' seeds (their nearest points), camera frame, mm.
    kept_seeds: Vec<[f32; 3]>,
}

/// Why a region was not kept (for the retry rule).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Verdict {
    Hand,
    TooBigOrCut,
    No,
}

impl DepthStep {
    fn fresh_stamp(&mut self) -> u32 {
        if self.next_stamp == u32::MAX {
            self.stamp.fill(0);
            self.kept.clear();
            self.next_stamp = 0;
        }
        self.next_stamp += 1;
        self.next_stamp
    }

    /// Segments `depth` (keyed, filtered) into `mask`, finding at most `max_hands` hands.
    pub fn segment(
        &mut self,
        cfg: &DepthStepConfig,
        depth: &DepthImage,
        key: &KeyStats,
        rays: &PixelRays,
        max_hands: usize,
        mask: &mut Image<u8>,
    ) -> Result<SegmentStats, TrackerError> {
        depth.check_same_size(mask, "depth-step segmentation")?;
        let (w, h) = (depth.width(), depth.height());
        mask.fill(0);
        if self.stamp.len() != w * h {
            self.stamp.clear();
            self.stamp.resize(w * h, 0);
            self.next_stamp = 0;
        }
        self.kept.clear();
        self.kept_seeds.clear();
        let frame_first_stamp = self.next_stamp + 1;

        self.sample.clear();
        for (y, span) in key.spans.iter().enumerate().step_by(4) {
            if let Some((a, b)) = *span {
                let row = depth.row(y);
                self.sample.extend(
                    row[a as usize..=b as usize]
                        .iter()
                        .step_by(4)
                        .copied()
                        .filter(|&z| z != 0),
                );
            }
        }
        let (lo, hi) = (
            self.sample.iter().copied().min().unwrap_or(1),
            self.sample.iter().copied().max().unwrap_or(0),
        );
        let Some(body) = lower_median_in(&self.sample, lo, hi, &mut self.hist) else {
            return Ok(SegmentStats::default());
        };
        // Seeds: 1 <= z <= limit, i.e. z − 1 < limit in wrapping arithmetic (0 wraps high).
        let limit = (body as f32 - cfg.seed_margin_mm).max(0.0) as u16;
        self.seeds.clear();
        for (y, span) in key.spans.iter().enumerate() {
            let Some((a, b)) = *span else { continue };
            let row = &depth.row(y)[a as usize..=b as usize];
            for (ci, chunk) in row.chunks(16).enumerate() {
                // Most chunks hold no seed: test the whole chunk at once (vectorised) first.
                if !chunk
                    .iter()
                    .fold(false, |any, &z| any | (z.wrapping_sub(1) < limit))
                {
                    continue;
                }
                let x0 = a as usize + ci * 16;
                for (i, &z) in chunk.iter().enumerate() {
                    if z.wrapping_sub(1) < limit {
                        self.seeds.push((y * w + x0 + i) as u32);
                    }
                }
            }
        }

        let attempts = 4 * max_hands + 4;
        let mut found = 0u32;
        for _ in 0..attempts {
            if found as usize >= max_hands {
                break;
            }
            // The nearest seed no region of this frame has visited.
            let mut best: Option<(u16, u32)> = None;
            for &s in &self.seeds {
                if self.stamp[s as usize] >= frame_first_stamp {
                    continue;
                }
                let z = depth.data()[s as usize];
                if best.is_none_or(|(bz, _)| z < bz) {
                    best = Some((z, s));
                }
            }
            let Some((seed_z, seed)) = best else { break };
            // Just behind a hand kept before and next to it: that hand's forearm, seen past
            // the hand's band (a depth step can part the two).
            let sp = rays.point_mm(seed as usize % w, seed as usize / w, seed_z as f32);
            let arm = self.kept_seeds.iter().any(|k| {
                let d2 = (sp[0] - k[0]).powi(2) + (sp[1] - k[1]).powi(2);
                sp[2] - k[2] > 0.5 * cfg.band_mm && d2 < cfg.extent_mm * cfg.extent_mm
            });
            if arm {
                // Mark the seed visited so the next attempt moves on.
                let stamp = self.fresh_stamp();
                self.stamp[seed as usize] = stamp;
                continue;
            }
            let mut verdict = self.grow(cfg, depth, rays, seed, cfg.band_mm, cfg.max_cut);
            if verdict == Verdict::TooBigOrCut {
                // Close to the body: keep to the part well in front of it, and expect the
                // band to cut much of the border (the hand goes on behind it).
                let gap = body as f32 - depth.data()[seed as usize] as f32;
                let band = (0.6 * gap).min(0.5 * cfg.band_mm).max(cfg.step_mm);
                verdict = self.grow(cfg, depth, rays, seed, band, cfg.max_cut_close);
            }
            if verdict == Verdict::Hand {
                found += 1;
                self.kept.push(self.next_stamp);
                self.kept_seeds.push(sp);
                let data = mask.data_mut();
                for &p in &self.region {
                    data[p as usize] = found as u8;
                }
            }
        }
        Ok(SegmentStats {
            body_mm: Some(body),
            found,
        })
    }

    /// Grows one region from `seed` with a fresh stamp; the region's pixels are left in
    /// `self.region`.
    fn grow(
        &mut self,
        cfg: &DepthStepConfig,
        depth: &DepthImage,
        rays: &PixelRays,
        seed: u32,
        band_mm: f32,
        max_cut: f32,
    ) -> Verdict {
        let stamp = self.fresh_stamp();
        let (w, h) = (depth.width(), depth.height());
        let d = depth.data();
        let seed_z = d[seed as usize];
        let (sx, sy) = (seed as usize % w, seed as usize / w);
        // The extent test uses the pinhole without distortion: a bound, not a measurement,
        // and no table look-up per pixel (the table misses the cache at 640×480).
        let (fx, fy, cx, cy) = rays
            .intrinsics()
            .map_or((1.0, 1.0, 0.0, 0.0), |k| (k.fx, k.fy, k.cx, k.cy));
        let pinhole =
            |x: usize, y: usize, z: f32| [(x as f32 - cx) / fx * z, (y as f32 - cy) / fy * z];
        let sp = pinhole(sx, sy, seed_z as f32);
        let far = seed_z as f32 + band_mm;
        let extent2 = cfg.extent_mm * cfg.extent_mm;
        let step = cfg.step_mm;
        let (mut clean, mut cut, mut occluded, mut edge) = (0u32, 0u32, 0u32, 0u32);
        let mut joins = false;
        let mut area = 0.0f32;
        let mm_per_px2 = {
            let k = rays.mm_per_px(1.0);
            k * k
        };
        self.region.clear();
        self.region.push(seed);
        self.stamp[seed as usize] = stamp;
        let m = (cfg.edge_margin_px as usize).max(1);
        let mut head = 0;
        while head < self.region.len() {
            let p = self.region[head] as usize;
            head += 1;
            let zp = d[p] as f32;
            area += zp * zp * mm_per_px2;
            let (x, y) = (p % w, p / w);
            let neighbours = [
                (x > 0).then(|| p - 1),
                (x + 1 < w).then(|| p + 1),
                (y > 0).then(|| p - w),
                (y + 1 < h).then(|| p + w),
            ];
            for q in neighbours {
                let Some(q) = q else {
                    edge += 1;
                    continue;
                };
                let sq = self.stamp[q];
                if sq == stamp {
                    continue;
                }
                // The outermost rows and columns hold no filtered depth (the median's
                // border): reaching them is reaching the edge.
                let (qx, qy) = (q % w, q / w);
                if qx < m || qy < m || qx + m >= w || qy + m >= h {
                    edge += 1;
                    continue;
                }
                // Touching a hand kept before, at any depth step: this is its arm or the
                // body behind it.
                if self.kept.contains(&sq) {
                    joins = true;
                    continue;
                }
                let zq = d[q] as f32;
                if d[q] == 0 || zq > zp + step {
                    clean += 1;
                    continue;
                }
                if zq < zp - step {
                    occluded += 1;
                    continue;
                }
                let qp = pinhole(qx, qy, zq);
                let (dx, dy) = (qp[0] - sp[0], qp[1] - sp[1]);
                if zq > far || dx * dx + dy * dy > extent2 {
                    cut += 1;
                    continue;
                }
                self.stamp[q] = stamp;
                self.region.push(q as u32);
            }
            if area > cfg.max_area_mm2 * 1.5 {
                return Verdict::TooBigOrCut;
            }
        }
        let border = (clean + cut + occluded + edge).max(1) as f32;
        let at_edge = sx < m || sy < m || sx + m >= w || sy + m >= h;
        if area > cfg.max_area_mm2 || cut as f32 > max_cut * border {
            return Verdict::TooBigOrCut;
        }
        if joins
            || at_edge
            || edge as f32 > cfg.max_edge * border
            || area < cfg.min_area_mm2
            || occluded as f32 > cfg.max_occluded * border
        {
            return Verdict::No;
        }
        Verdict::Hand
    }
}
