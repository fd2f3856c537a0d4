//! The paper's segmentation: the x-depth top view, thresholded.
//!
//! For each image column the nearest keyed depth forms the top view ("x-depth"). The body's
//! depth is the lower median over the columns that hold anything, and every pixel nearer
//! than `body − hand_margin_mm` is hand.

use serde::{Deserialize, Serialize};

use super::{lower_median, SegmentStats};
use crate::image::{DepthImage, Image};
use crate::keying::KeyStats;
use crate::TrackerError;

/// Settings of the x-depth threshold.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct XDepthConfig {
    /// How much nearer than the body a hand is, mm.
    pub hand_margin_mm: f32,
}

impl Default for XDepthConfig {
    fn default() -> Self {
        Self {
            hand_margin_mm: 150.0,
        }
    }
}

/// Scratch of the x-depth segmentation.
#[derive(Debug, Clone, Default)]
pub struct XDepth {
    /// Nearest depth per column (0: none).
    nearest: Vec<u16>,
    scratch: Vec<u16>,
}

impl XDepth {
    /// The nearest depth of each column of the last frame (the top view), mm, 0 for none.
    pub fn top_view(&self) -> &[u16] {
        &self.nearest
    }

    /// Segments `depth` (keyed and filtered) into `mask`.
    pub fn segment(
        &mut self,
        cfg: &XDepthConfig,
        depth: &DepthImage,
        key: &KeyStats,
        mask: &mut Image<u8>,
    ) -> Result<SegmentStats, TrackerError> {
        depth.check_same_size(mask, "x-depth segmentation")?;
        let w = depth.width();
        self.nearest.clear();
        self.nearest.resize(w, u16::MAX);
        for (y, span) in key.spans.iter().enumerate() {
            if span.is_some() {
                for (n, &z) in self.nearest.iter_mut().zip(depth.row(y)) {
                    // 0 (missing) counts as u16::MAX so min ignores it.
                    *n = (*n).min(if z == 0 { u16::MAX } else { z });
                }
            }
        }
        for n in &mut self.nearest {
            if *n == u16::MAX {
                *n = 0;
            }
        }
        self.scratch.clear();
        self.scratch
            .extend(self.nearest.iter().copied().filter(|&z| z != 0));
        let body = lower_median(&mut self.scratch);
        mask.fill(0);
        let Some(body) = body else {
            return Ok(SegmentStats::default());
        };
        let limit = (body as f32 - cfg.hand_margin_mm).max(0.0) as u16;
        let mut found = 0u32;
        for (y, span) in key.spans.iter().enumerate() {
            if span.is_none() {
                continue;
            }
            for (m, &z) in mask.row_mut(y).iter_mut().zip(depth.row(y)) {
                let hand = z != 0 && z < limit;
                *m = hand as u8;
                found += hand as u32;
            }
        }
        Ok(SegmentStats {
            body_mm: Some(body),
            found,
        })
    }
}
