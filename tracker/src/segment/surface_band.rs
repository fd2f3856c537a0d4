//! Touch on a surface the camera looks at: the hand is what lies in a band just in front
//! of the touch plane.
//!
//! A camera above a table or in front of a wall or display sees the surface itself, and the
//! hand comes between the camera and the surface, so the hand is neither the nearest thing
//! nor separated from the surface by a depth step once it touches. As in Wilson's "Using a
//! depth camera as a touch sensor" (ITS 2010), a pixel is hand when its point lies within
//! `above_mm` on the hand's side of the touch plane and no more than `below_mm` beyond it
//! (toward the surface): the surface itself (`vts calibrate` puts the touch plane in front
//! of it) and the arm farther from the surface fall outside, so each component is the part
//! of one hand near the surface, and its fingertip (the point nearest the touch plane) is
//! the hand's most distal point. A component larger than a hand and forearm
//! (`max_area_mm2`) is something standing on the surface, not a hand.
//!
//! Per pixel the band is a depth interval on that pixel's ray, computed once per plane and
//! frame size; a frame is one comparison per kept sample.

use serde::{Deserialize, Serialize};

use super::SegmentStats;
use crate::geometry::PixelRays;
use crate::image::{DepthImage, Image};
use crate::keying::KeyStats;
use crate::plane::Plane;
use crate::TrackerError;

/// Settings of the surface band.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SurfaceBandConfig {
    /// How far on the hand's side of the touch plane the band reaches, mm: the hand near
    /// the surface (a hand is about 190 mm long, so 150 mm holds the fingers and the palm).
    pub above_mm: f32,
    /// How far beyond the touch plane (toward the surface) a sample still counts, mm: the
    /// fingertip must pass the plane by the hysteresis to touch, but the surface must stay
    /// out (keep it less than the touch plane's distance to the surface minus the depth
    /// noise).
    pub below_mm: f32,
    /// Largest area of a hand in the band, mm² (seen along the view): an adult hand is
    /// about 190 × 85 mm (16,000 mm²; Pheasant & Haslegrave, *Bodyspace*, 95th-percentile
    /// man 205 × 95 mm), and up to 300 mm of forearm, 80 mm wide, may lie in the band with
    /// it; anything larger is furniture on the surface.
    pub max_area_mm2: f32,
}

impl SurfaceBandConfig {
    /// Whether a component of `area_mm2` can be a hand.
    pub fn could_be_a_hand(&self, area_mm2: f32) -> bool {
        area_mm2 <= self.max_area_mm2
    }
}

impl Default for SurfaceBandConfig {
    fn default() -> Self {
        Self {
            above_mm: 150.0,
            below_mm: 10.0,
            max_area_mm2: 45_000.0,
        }
    }
}

/// Scratch of the surface band: the per-pixel depth interval, mm.
#[derive(Debug, Clone, Default)]
pub struct SurfaceBand {
    /// The plane, band and size the limits were computed for.
    prepared: Option<(Plane, SurfaceBandConfig, usize, usize)>,
    /// Per pixel: nearest and farthest depth in the band (`lo > hi`: none).
    lo: Vec<u16>,
    hi: Vec<u16>,
}

/// The depth interval on the ray `r` (point at depth 1 mm) where the signed distance to
/// `plane` lies in `[-below, above]`; `(1, 0)` when the ray holds none.
pub fn band_on_ray(plane: &Plane, r: [f32; 3], cfg: &SurfaceBandConfig) -> (u16, u16) {
    let n = plane.normal;
    let k = n[0] * r[0] + n[1] * r[1] + n[2] * r[2];
    if k.abs() < 1e-6 {
        return (1, 0);
    }
    // signed distance at depth z: z·k − offset.
    let a = (plane.offset_mm - cfg.below_mm) / k;
    let b = (plane.offset_mm + cfg.above_mm) / k;
    let (near, far) = if a < b { (a, b) } else { (b, a) };
    let near = near.ceil().max(1.0);
    let far = far.floor().min(32_767.0);
    // NaN-safe: an interval that is empty or not a number holds nothing.
    if near.partial_cmp(&far).is_none_or(|o| o.is_gt()) {
        return (1, 0);
    }
    (near as u16, far as u16)
}

impl SurfaceBand {
    fn prepare(
        &mut self,
        cfg: &SurfaceBandConfig,
        plane: &Plane,
        rays: &PixelRays,
        w: usize,
        h: usize,
    ) {
        if self.prepared == Some((*plane, *cfg, w, h)) {
            return;
        }
        self.lo.clear();
        self.hi.clear();
        for y in 0..h {
            for x in 0..w {
                let (lo, hi) = band_on_ray(plane, rays.point_mm(x, y, 1.0), cfg);
                self.lo.push(lo);
                self.hi.push(hi);
            }
        }
        self.prepared = Some((*plane, *cfg, w, h));
    }

    /// Segments `depth` (keyed and filtered, z mm) into `mask`: non-zero where the sample
    /// lies in the band in front of `touch`.
    pub fn segment(
        &mut self,
        cfg: &SurfaceBandConfig,
        touch: &Plane,
        depth: &DepthImage,
        key: &KeyStats,
        rays: &PixelRays,
        mask: &mut Image<u8>,
    ) -> Result<SegmentStats, TrackerError> {
        depth.check_same_size(mask, "surface band segmentation")?;
        let (w, h) = (depth.width(), depth.height());
        self.prepare(cfg, touch, rays, w, h);
        mask.fill(0);
        let mut found = 0u32;
        for (y, span) in key.spans.iter().enumerate() {
            let Some((x0, x1)) = *span else { continue };
            let (x0, x1) = (x0 as usize, x1 as usize + 1);
            let row = y * w;
            let d = &depth.row(y)[x0..x1];
            let lo = &self.lo[row + x0..row + x1];
            let hi = &self.hi[row + x0..row + x1];
            for (((m, &z), &lo), &hi) in mask.row_mut(y)[x0..x1].iter_mut().zip(d).zip(lo).zip(hi) {
                let inside = z != 0 && z >= lo && z <= hi;
                *m = inside as u8;
                found += inside as u32;
            }
        }
        Ok(SegmentStats {
            body_mm: None,
            found,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_on_the_axis_of_a_surface_facing_the_camera() {
        // Touch plane 1000 mm away, its normal toward the camera (the hand's side).
        let p = Plane {
            normal: [0.0, 0.0, -1.0],
            offset_mm: -1000.0,
        };
        let cfg = SurfaceBandConfig::default();
        // On the hand's side: nearer than 1000 mm by up to 150, beyond by up to 10.
        assert_eq!(band_on_ray(&p, [0.0, 0.0, 1.0], &cfg), (850, 1010));
    }

    #[test]
    fn band_follows_a_tilted_plane_and_contains_only_points_in_it() {
        let n = [0.0f32, 0.3, -(1.0f32 - 0.09).sqrt()];
        let p = Plane {
            normal: n,
            offset_mm: -900.0,
        };
        let cfg = SurfaceBandConfig::default();
        for r in [[0.0, 0.0, 1.0], [0.4, -0.3, 1.0], [-0.5, 0.35, 1.0]] {
            let (lo, hi) = band_on_ray(&p, r, &cfg);
            assert!(lo < hi, "{r:?}");
            for z in [lo, hi] {
                let s = p.signed_distance(r.map(|c| c * z as f32));
                assert!((-cfg.below_mm..=cfg.above_mm).contains(&s), "{r:?} {z} {s}");
            }
            for z in [lo - 2, hi + 2] {
                let s = p.signed_distance(r.map(|c| c * z as f32));
                assert!(
                    !(-cfg.below_mm..=cfg.above_mm).contains(&s),
                    "{r:?} {z} {s}"
                );
            }
        }
    }
}
