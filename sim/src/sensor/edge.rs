//! The flying-pixel filter of a continuous-wave depth engine.
//!
//! A pixel that sees a foreground edge and the background behind it sums both returns and
//! reports a depth between them: a flying pixel. Depth engines invalidate such pixels after
//! demodulation. This is libfreenect2's test (its `filterPixelStage2`, the open
//! reimplementation of the Kinect v2 pipeline): over the valid pixels of the 3×3
//! neighbourhood, with `d` the pixel's depth and `lo`, `hi` the nearest and farthest,
//!
//! ```text
//! invalid  ⇔  d − lo > close  ∧  hi − d > far  ∧  max(d − lo, hi − d) > max
//! ```
//!
//! so a pixel that lies well behind one neighbour and well in front of another goes, while
//! both sides of a clean step stay. (libfreenect2 also requires the neighbourhood's
//! brightness to vary by 5 %, which an edge with a depth step of 10 cm always does here;
//! that test is left out.)

use serde::{Deserialize, Serialize};
use vts_camera::DepthEncoding;

use super::flags;

/// Thresholds of the flying-pixel test, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EdgeFilter {
    /// How far behind its nearest neighbour a pixel must lie, m.
    pub close_m: f32,
    /// How far in front of its farthest neighbour it must lie, m.
    pub far_m: f32,
    /// How large the larger of the two must be, m.
    pub max_m: f32,
}

impl EdgeFilter {
    /// libfreenect2's defaults (`edge_close_delta_threshold` 50 mm,
    /// `edge_far_delta_threshold` 30 mm, `edge_max_delta_threshold` 100 mm).
    pub const LIBFREENECT2: Self = Self {
        close_m: 0.050,
        far_m: 0.030,
        max_m: 0.100,
    };

    /// Invalidates the flying pixels of a `width`-wide image of raw codes: their code
    /// becomes 0, their σ 0, and [`flags::FLYING`] is set. `depth` is scratch (one metre
    /// value per pixel, reused).
    pub fn apply(
        &self,
        encoding: DepthEncoding,
        width: usize,
        raw: &mut [u16],
        sigma_m: &mut [f32],
        pixel_flags: &mut [u8],
        depth: &mut Vec<f32>,
    ) {
        if width == 0 {
            return;
        }
        depth.clear();
        depth.extend(raw.iter().map(|&r| encoding.decode(r).unwrap_or(f32::NAN)));
        let height = raw.len() / width;
        for y in 0..height {
            let rows = y.saturating_sub(1)..(y + 2).min(height);
            for x in 0..width {
                let d = depth[y * width + x];
                if d.is_nan() {
                    continue;
                }
                let (mut lo, mut hi) = (d, d);
                for ny in rows.clone() {
                    let row = &depth[ny * width..(ny + 1) * width];
                    for &n in &row[x.saturating_sub(1)..(x + 2).min(width)] {
                        // NaN (no depth) compares false and is skipped.
                        if n < lo {
                            lo = n;
                        }
                        if n > hi {
                            hi = n;
                        }
                    }
                }
                let (behind, before) = (d - lo, hi - d);
                if behind > self.close_m && before > self.far_m && behind.max(before) > self.max_m {
                    let i = y * width + x;
                    raw[i] = 0;
                    sigma_m[i] = 0.0;
                    pixel_flags[i] |= flags::FLYING;
                }
            }
        }
    }

    /// Checks the thresholds: finite and ≥ 0.
    pub fn validate(&self) -> Result<(), crate::SimError> {
        if [self.close_m, self.far_m, self.max_m]
            .iter()
            .all(|v| v.is_finite() && *v >= 0.0)
        {
            Ok(())
        } else {
            Err(crate::SimError::invalid(
                "sensor.edge_filter",
                format!("{self:?}"),
                "finite thresholds >= 0 m",
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MM: DepthEncoding = DepthEncoding::Unit16 { unit_m: 0.001 };

    fn run(rows: &[[u16; 5]]) -> (Vec<u16>, Vec<u8>) {
        let mut raw: Vec<u16> = rows.iter().flatten().copied().collect();
        let mut sigma = vec![0.01; raw.len()];
        let mut fl = vec![0; raw.len()];
        EdgeFilter::LIBFREENECT2.apply(MM, 5, &mut raw, &mut sigma, &mut fl, &mut Vec::new());
        (raw, fl)
    }

    #[test]
    fn a_pixel_between_foreground_and_background_goes() {
        // Hand at 1.0 m, wall at 2.0 m, one mixed pixel at 1.5 m between them.
        let (raw, fl) = run(&[[1000, 1000, 1500, 2000, 2000]; 3]);
        assert_eq!(raw[7], 0, "{raw:?}");
        assert_eq!(fl[7], flags::FLYING);
        assert_eq!(
            raw.iter().filter(|&&r| r == 0).count(),
            3,
            "only the mixed column"
        );
    }

    #[test]
    fn both_sides_of_a_clean_step_and_a_slope_stay() {
        let (raw, _) = run(&[[1000, 1000, 1000, 2000, 2000]; 3]);
        assert!(raw.iter().all(|&r| r != 0), "{raw:?}");
        // A floor seen at a grazing angle: 40 mm a pixel.
        let (raw, _) = run(&[[1000, 1040, 1080, 1120, 1160]; 3]);
        assert!(raw.iter().all(|&r| r != 0), "{raw:?}");
        // No depth beside a pixel is not a neighbour.
        let (raw, _) = run(&[[1000, 0, 1500, 0, 2000]; 3]);
        assert!(raw.iter().filter(|&&r| r != 0).count() == 9, "{raw:?}");
    }
}
