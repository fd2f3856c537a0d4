//! The fingertip the median erased: a far hand's fingertip read again on the raw depth.
//!
//! An n×n median passes a patch whole only when it fills more than half its window. Where
//! n pixels are broader than a fingertip (16 mm: with the zcam at 320×240 and the default
//! 3×3 median beyond 2.1 m), the fingertip's last 2×2 pixels are replaced by the palm or
//! the room behind them, and the region ends short of them: a hand hovering at 2.2 m with
//! its finger pointing sideways had its fingertip read on the palm's corner, 50–80 mm off
//! (far-hover), and its depth read 12 mm behind the truth on the median.
//!
//! [`refine`] looks again on the raw (decoded) depth, only for such a hand, and only
//! within a finger's length (`FINGER_MM`) of the fingertip the median left: at every 2×2
//! block of raw samples on one surface (their range within a depth step and the sample
//! noise), touching the region or its outline, no nearer than a finger's length before the
//! region's nearest point and no farther than a step behind the fingertip. The block whose
//! mean is best by the fingertip's own criterion is the fingertip when it beats the one the
//! median left by the block's own noise (half a raw sample's σ): the best of many noisy
//! blocks is better by chance, and a margin of its noise keeps most of those out.
//!
//! The block's depth is the fingertip's only when the block reaches outside the region,
//! onto what the median erased: on the 42 frames of the four far scenarios (3 seeds each)
//! where such a block moved the fingertip, the median's depth lay 26 mm behind the truth
//! and the block's 12 mm before it (medians). A block wholly inside the region is the
//! least of the hand's own noisy means, biased toward the camera by as much as the
//! median's is behind (28 frames: 13 mm behind, 15 mm before): it moves the position
//! only. Its depth as well fired tall-user-far's touches 3 frames early and a second one
//! on the way out (seed 2, measured 2026-12-25). Frames without amplitude (no noise
//! measured) are not refined.

use crate::geometry::{distance2, PixelRays};
use crate::image::{DepthImage, Image};
use crate::moments::{Blob, TipCriterion};
use crate::plane::Plane;

/// A fingertip's breadth, mm: 16–20 mm across the distal phalanx seen end on (ANSUR II
/// 2012, the index finger's 5th percentile of women to the 95th of men).
const FINGERTIP_MM: f32 = 16.0;

/// How far from the fingertip the median left the erased one may lie, mm: a finger's
/// length (8 cm for the median middle finger, ANSUR II 2012; 10 cm for long hands).
const FINGER_MM: f32 = 100.0;

/// What [`refine`] reads: the region (labels and its label), the raw depth, the rays and
/// the touch plane.
#[derive(Debug)]
pub struct RawImages<'a> {
    /// The label image and the blob's label in it.
    pub labels: (&'a Image<u32>, u32),
    /// The decoded depth before the median, mm (0: none).
    pub raw: &'a DepthImage,
    /// Back-projection.
    pub rays: &'a PixelRays,
    /// The touch plane the criterion may read.
    pub touch: &'a Plane,
}

/// Whether the median (of `median_px` pixels across) erases a fingertip at `z_mm`.
pub fn median_erases_fingertip(rays: &PixelRays, median_px: usize, z_mm: f32) -> bool {
    median_px > 1 && median_px as f32 * rays.mm_per_px(z_mm) > FINGERTIP_MM
}

/// The four pixels of the 2×2 block whose top left is `(x, y)`.
fn block_pixels(x: usize, y: usize) -> [(usize, usize); 4] {
    [(x, y), (x + 1, y), (x, y + 1), (x + 1, y + 1)]
}

/// Whether the 2×2 block at `(x, y)` has a pixel in region `label` or 4-adjacent to it.
fn touches_region(labels: &Image<u32>, label: u32, x: usize, y: usize) -> bool {
    let near = [(0, 0), (-1, 0), (1, 0), (0, -1), (0, 1)];
    block_pixels(x, y).iter().any(|&(bx, by)| {
        near.iter().any(|&(dx, dy)| {
            let (nx, ny) = (bx.checked_add_signed(dx), by.checked_add_signed(dy));
            nx.zip(ny)
                .is_some_and(|(nx, ny)| labels.get(nx, ny) == Some(&label))
        })
    })
}

/// The mean depth of the 2×2 raw block at `(x, y)` when all four are measured and their
/// range is within `coherent_mm`.
fn block_mean(raw: &DepthImage, x: usize, y: usize, coherent_mm: f32) -> Option<f32> {
    let (r0, r1) = (raw.row(y), raw.row(y + 1));
    let z = [r0[x], r0[x + 1], r1[x], r1[x + 1]];
    if z.contains(&0) {
        return None;
    }
    let (lo, hi) = (*z.iter().min()?, *z.iter().max()?);
    let mean = z.iter().map(|&v| v as f32).sum::<f32>() / 4.0;
    ((hi - lo) as f32 <= coherent_mm).then_some(mean)
}

/// Reads blob `b`'s fingertip (by `tip`) again on the raw depth when the median erases a
/// fingertip at its depth (`median_px` across): see the module doc. `sigma_mm` is one raw
/// sample's noise at the fingertip (0: unknown, nothing done), `step_mm` the
/// segmentation's depth step. Returns whether the fingertip moved: `b.tip_px` is then the
/// block's centre and `b.tip_mm` its point, at the block's mean depth when the block
/// reaches outside the region and at the depth `b` had when it lies inside.
pub fn refine(
    b: &mut Blob,
    tip: TipCriterion,
    images: &RawImages,
    median_px: usize,
    (sigma_mm, step_mm): (f32, f32),
) -> bool {
    let RawImages {
        labels: (labels, label),
        raw,
        rays,
        touch,
    } = *images;
    if sigma_mm <= 0.0 || !median_erases_fingertip(rays, median_px, b.tip_mm[2]) {
        return false;
    }
    let reach_px = (FINGER_MM / rays.mm_per_px(b.tip_mm[2])).ceil() as i64;
    let (w, h) = (raw.width() as i64, raw.height() as i64);
    let (cx, cy) = (b.tip_px[0].round() as i64, b.tip_px[1].round() as i64);
    // Blocks touching the region lie within its box grown by 2 pixels (a block is 2 wide).
    let [bx0, by0, bx1, by1] = b.bbox_px.map(i64::from);
    let x0 = (cx - reach_px).max(bx0 - 2).max(0);
    let x1 = (cx + reach_px).min(bx1 + 1).min(w - 2);
    let y0 = (cy - reach_px).max(by0 - 2).max(0);
    let y1 = (cy + reach_px).min(by1 + 1).min(h - 2);
    let unrestricted = tip.unrestricted();
    let mut best = unrestricted.value(touch, b.tip_mm) - 0.5 * sigma_mm;
    let (nearest, farthest) = (b.nearest_mm as f32 - FINGER_MM, b.tip_mm[2] + step_mm);
    let mut found = None;
    for y in y0..=y1 {
        for x in x0..=x1 {
            let (x, y) = (x as usize, y as usize);
            let Some(z) = block_mean(raw, x, y, step_mm + sigma_mm) else {
                continue;
            };
            if z < nearest || z > farthest || !touches_region(labels, label, x, y) {
                continue;
            }
            let (u, v) = (x as f32 + 0.5, y as f32 + 0.5);
            let p = rays.point_at_mm(u, v, z);
            if distance2(p, b.tip_mm) > FINGER_MM * FINGER_MM {
                continue;
            }
            let value = tip.value(touch, p);
            if value < best {
                let inside = block_pixels(x, y)
                    .iter()
                    .all(|&(bx, by)| labels.get(bx, by) == Some(&label));
                (best, found) = (value, Some(([u, v], z, inside)));
            }
        }
    }
    let Some((px, z, inside)) = found else {
        return false;
    };
    // A block wholly inside the region is the best of the hand's own noisy samples, its
    // depth biased toward the camera; one reaching outside is what the median erased.
    let z = if inside { b.tip_mm[2] } else { z };
    b.tip_px = px;
    b.tip_mm = rays.point_at_mm(px[0], px[1], z);
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use vts_camera::Intrinsics;

    /// The zcam's image (320×240, 44° across): a palm, label 1, of columns 120–130 and rows
    /// 95–110 at `z` mm in the raw depth, the room 200 mm behind it around; what the test
    /// adds is written into the raw depth with [`Scene::raw_at`].
    struct Scene {
        labels: Image<u32>,
        raw: DepthImage,
        rays: PixelRays,
        touch: Plane,
        z: u16,
    }

    impl Scene {
        fn new(z: u16) -> Self {
            let (w, h) = (320, 240);
            let mut rays = PixelRays::default();
            rays.prepare(&Intrinsics::from_hfov(w as u32, h as u32, 44.0), w, h);
            let (mut labels, mut raw) = (Image::<u32>::new(w, h), DepthImage::new(w, h));
            for y in 80..=125 {
                raw.row_mut(y)[100..=150].fill(z + 200);
            }
            for y in 95..=110 {
                labels.row_mut(y)[120..=130].fill(1);
                raw.row_mut(y)[120..=130].fill(z);
            }
            let touch = Plane::at_z(z as f32 - 100.0);
            Self {
                labels,
                raw,
                rays,
                touch,
                z,
            }
        }

        /// Writes `z` mm into the raw depth at columns `xs`, rows `ys`.
        fn raw_at(mut self, xs: std::ops::RangeInclusive<usize>, ys: [usize; 2], z: u16) -> Self {
            for y in ys[0]..=ys[1] {
                self.raw.row_mut(y)[xs.clone()].fill(z);
            }
            self
        }

        /// The palm's blob as the median read it: its fingertip at its right edge, nearest
        /// the plane; refined with a raw sample's `sigma_mm` and a 40 mm step.
        fn refined(&self, sigma_mm: f32) -> (bool, Blob) {
            let tip_px = [130.0, 102.0];
            let mut b = Blob {
                label: 1,
                tip_px,
                tip_mm: self.rays.point_at_mm(tip_px[0], tip_px[1], self.z as f32),
                nearest_mm: self.z,
                bbox_px: [120, 95, 130, 110],
                ..Blob::default()
            };
            let images = RawImages {
                labels: (&self.labels, 1),
                raw: &self.raw,
                rays: &self.rays,
                touch: &self.touch,
            };
            let moved = refine(
                &mut b,
                TipCriterion::NearestPlane,
                &images,
                3,
                (sigma_mm, 40.0),
            );
            (moved, b)
        }
    }

    #[test]
    fn a_fingertip_the_median_erased_is_read_on_the_raw_depth() {
        // 2×2 pixels 80 mm before the palm, beside it: 5.6 mm a pixel at 2.2 m.
        let scene = Scene::new(2250).raw_at(131..=132, [100, 101], 2170);
        let (moved, b) = scene.refined(10.0);
        assert!(moved);
        assert_eq!(b.tip_px, [131.5, 100.5]);
        assert_eq!(b.tip_mm, scene.rays.point_at_mm(131.5, 100.5, 2170.0));
    }

    #[test]
    fn a_block_inside_the_region_moves_the_fingertip_but_not_its_depth() {
        // The least of the hand's own noisy blocks is biased toward the camera.
        let scene = Scene::new(2250).raw_at(127..=128, [100, 101], 2200);
        let (moved, b) = scene.refined(10.0);
        assert!(moved);
        assert_eq!(b.tip_px, [127.5, 100.5]);
        assert_eq!(b.tip_mm, scene.rays.point_at_mm(127.5, 100.5, 2250.0));
    }

    #[test]
    fn a_near_hand_is_left_as_the_median_read_it() {
        // At 1 m a pixel is 2.5 mm: the median passes a fingertip 16 mm across whole.
        let scene = Scene::new(1000).raw_at(131..=132, [100, 101], 920);
        assert!(!scene.refined(3.0).0);
        assert!(median_erases_fingertip(&scene.rays, 3, 2200.0));
        assert!(!median_erases_fingertip(&scene.rays, 3, 2000.0));
        assert!(!median_erases_fingertip(&scene.rays, 1, 5000.0));
    }

    #[test]
    fn one_sample_standing_out_or_a_block_within_its_noise_is_not_a_fingertip() {
        let speck = Scene::new(2250).raw_at(131..=131, [100, 100], 2100);
        assert!(!speck.refined(10.0).0);
        // 4 mm nearer than the palm: within half a 10 mm σ, the best of many blocks by chance.
        let shallow = Scene::new(2250).raw_at(131..=132, [100, 101], 2246);
        assert!(!shallow.refined(10.0).0);
        assert!(shallow.refined(6.0).0);
    }

    #[test]
    fn without_the_noise_measured_nothing_moves() {
        let scene = Scene::new(2250).raw_at(131..=132, [100, 101], 2170);
        assert!(!scene.refined(0.0).0);
    }

    #[test]
    fn a_block_apart_from_the_region_or_beyond_a_finger_is_not_taken() {
        // Two columns clear of the palm: not its outline.
        let apart = Scene::new(2250).raw_at(133..=134, [100, 101], 2170);
        assert!(!apart.refined(10.0).0);
        // On the palm's far side, 64 mm from the fingertip across and 90 mm nearer: more
        // than a finger's length in 3D.
        let far = Scene::new(2250).raw_at(118..=119, [100, 101], 2160);
        assert!(!far.refined(10.0).0);
    }
}
