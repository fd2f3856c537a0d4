//! Segmentation: which keyed pixels belong to a hand.
//!
//! Three methods, chosen by [`SegmentMethod`]:
//! - [`x_depth`]: the paper's. Per image column the nearest depth (its "x-depth" top view);
//!   the body is the median of those; a pixel is hand when it is `hand_margin_mm` nearer
//!   than the body. It needs the hand well in front of the body.
//! - [`depth_step`] (the default): hands are compact regions, bounded by depth steps, that
//!   grow from the nearest points; it finds a hand only slightly in front of the body.
//! - [`surface_band`]: for a touch surface the camera looks at (a wall, a display, a table
//!   top), the samples in a band just in front of the touch plane.
//!
//! Both write a mask (`0` = not hand, non-zero = hand) for the labeller.

pub mod arm;
pub mod depth_step;
pub mod extremity;
pub mod seed_order;
pub mod split;
pub mod surface_band;
pub mod visits;
pub mod x_depth;

use serde::{Deserialize, Serialize};

pub use depth_step::{DepthStep, DepthStepConfig};
pub use surface_band::{SurfaceBand, SurfaceBandConfig};
pub use x_depth::{XDepth, XDepthConfig};

/// Which segmentation runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentMethod {
    /// Regions grown from the nearest points, bounded by depth steps (the default).
    #[default]
    DepthStep,
    /// The paper's x-depth threshold.
    XDepth,
    /// The band in front of a touch surface the camera looks at (required when the touch
    /// planes face the camera).
    SurfaceBand,
}

/// What a segmentation found besides the mask.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct SegmentStats {
    /// The body's depth (median of the keyed samples or of the columns' nearest), mm;
    /// `None` when the key held nothing.
    pub body_mm: Option<u16>,
    /// Regions accepted as hands (depth step) or mask pixels (x-depth).
    pub found: u32,
}

/// The lower median of `v` (reordered), `None` when empty.
pub(crate) fn lower_median(v: &mut [u16]) -> Option<u16> {
    if v.is_empty() {
        return None;
    }
    let k = (v.len() - 1) / 2;
    let (_, m, _) = v.select_nth_unstable(k);
    Some(*m)
}

/// The lower median of the samples in `v` that lie in `lo..=hi`, by a histogram of whole
/// millimetres (`hist` is scratch); `None` when there is none.
pub(crate) fn lower_median_in(v: &[u16], lo: u16, hi: u16, hist: &mut Vec<u32>) -> Option<u16> {
    if hi < lo {
        return None;
    }
    hist.clear();
    hist.resize((hi - lo) as usize + 1, 0);
    let mut n = 0u32;
    for &z in v {
        if z >= lo && z <= hi {
            hist[(z - lo) as usize] += 1;
            n += 1;
        }
    }
    if n == 0 {
        return None;
    }
    let k = (n - 1) / 2; // rank of the lower median, from 0
    let mut seen = 0u32;
    for (i, &c) in hist.iter().enumerate() {
        seen += c;
        if seen > k {
            return Some(lo + i as u16);
        }
    }
    None
}
