//! Whether a candidate hand is the arm of a hand kept before.
//!
//! Behind a hand pushed toward the camera, its elbow can stand out of the body as well (a
//! raised forearm points back at the body), and it is parted from the hand by the extent
//! of the hand's region, not by a depth step. The elbow is then connected to the hand by a
//! depth-continuous surface, the forearm, within an arm's length; another hand of the same
//! person only through both arms and the shoulders (more than 1.5 m along the body).
//!
//! The walk is a breadth-first search from every pixel of the candidate region over
//! 4-neighbours whose depths differ by at most the step, summing each hop's length on the
//! image plane (mm per pixel at the pixel's depth). The sum over 4-connected hops is at
//! least the Euclidean length and at most √2 times it, so the walk is allowed `√2 ·
//! reach_mm`: it finds every path of `reach_mm` and none of much more.
//!
//! A patch the camera measured nothing at does not end the walk: it crosses up to
//! [`GAP_MM`] of such pixels, at the depth of the last sample measured. Saturated fingers
//! or dropout at the wrist part a hand from its own forearm that way, and a surface seen
//! on both sides of a hole goes on behind it.
//!
//! The walk also gives up once it has covered more surface than an arm has: an upper arm
//! and a forearm, each at most [`LIMB_BREADTH_MM`] broad, along `reach_mm`. Beyond that the
//! candidate is joined to the hand by something broad (a table both hands rest on, the
//! torso), not by its forearm.

use super::visits::Visits;
use crate::geometry::PixelRays;
use crate::image::{neighbours4, DepthImage};

/// Breadth of a limb, mm: the upper arm at the biceps is under 12 cm across even for large
/// men (arm circumference 95th percentile about 38 cm, ANSUR II 2012), the forearm less.
pub const LIMB_BREADTH_MM: f32 = 120.0;

/// Longest run of pixels with no depth the walk crosses, mm on the image plane at the depth
/// it crosses at: half the breadth of a hand (8–10 cm, ANSUR II 2012), so a hole within a
/// hand or a limb joins, and a longer stretch the camera measured nothing at (background
/// beyond its range between two limbs) does not. The saturated fingers of the saturation
/// scenario part the hand from its wrist by 30–45 mm.
pub const GAP_MM: f32 = 50.0;

/// Scratch of the arm walk.
#[derive(Debug, Clone, Default)]
pub struct ArmWalk {
    /// Walk number per pixel: which walk visited it.
    visits: Visits,
    /// Pixels reached, in order.
    queue: Vec<Reached>,
}

/// A pixel the walk reached.
#[derive(Debug, Clone, Copy)]
struct Reached {
    pixel: u32,
    /// Path length to it, mm.
    len_mm: f32,
    /// Its depth, or for a pixel with none the depth of the last sample measured, mm.
    z_mm: f32,
    /// How far the path has gone over pixels with no depth since the last sample, mm.
    gap_mm: f32,
}

impl ArmWalk {
    /// Sizes the buffers for `n` pixels (each frame: a warm tracker never allocates here).
    pub fn prepare(&mut self, n: usize) {
        self.visits.prepare(n);
        self.queue.clear();
        self.queue.reserve(n);
    }

    /// The stamp (one of `kept`) of the pixel a depth-continuous path no longer than about
    /// `reach_mm` (crossing at most [`GAP_MM`] of pixels with no depth at a time) leads to
    /// from a pixel of `region`, the first one found; `None` when there is none.
    #[allow(clippy::too_many_arguments)]
    pub fn reaches(
        &mut self,
        depth: &DepthImage,
        rays: &PixelRays,
        region: &[u32],
        stamps: &[u32],
        kept: &[u32],
        step_mm: f32,
        reach_mm: f32,
    ) -> Option<u32> {
        self.visits.begin();
        let (w, h) = (depth.width(), depth.height());
        let d = depth.data();
        let limit = std::f32::consts::SQRT_2 * reach_mm;
        let mut budget_mm2 = 2.0 * reach_mm * LIMB_BREADTH_MM;
        self.queue.clear();
        for &p in region {
            self.visits.visit(p as usize);
            self.queue.push(Reached {
                pixel: p,
                len_mm: 0.0,
                z_mm: d[p as usize] as f32,
                gap_mm: 0.0,
            });
        }
        let mut head = 0;
        while head < self.queue.len() {
            let at = self.queue[head];
            head += 1;
            let hop = rays.mm_per_px(at.z_mm);
            if at.len_mm + hop > limit {
                continue;
            }
            budget_mm2 -= hop * hop;
            if budget_mm2 < 0.0 {
                return None;
            }
            for (inside, q) in neighbours4(at.pixel as usize, w, h) {
                if !inside || self.visits.visited(q) {
                    continue;
                }
                let (z_mm, gap_mm) = if d[q] == 0 {
                    if at.gap_mm + hop > GAP_MM {
                        continue;
                    }
                    (at.z_mm, at.gap_mm + hop)
                } else {
                    if (d[q] as f32 - at.z_mm).abs() > step_mm {
                        continue;
                    }
                    if kept.contains(&stamps[q]) {
                        return Some(stamps[q]);
                    }
                    (d[q] as f32, 0.0)
                };
                self.visits.visit(q);
                self.queue.push(Reached {
                    pixel: q as u32,
                    len_mm: at.len_mm + hop,
                    z_mm,
                    gap_mm,
                });
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const W: usize = 160;
    const H: usize = 120;
    const STEP_MM: f32 = 40.0;
    const ARM_MM: f32 = 480.0;

    /// A Kinect v2 at 160 px across: about 8.8 mm a pixel at 1 m.
    fn rays() -> PixelRays {
        let k = vts_camera::SensorProfile::kinect_v2()
            .intrinsics
            .scaled(W as f32 / 512.0);
        let mut r = PixelRays::default();
        r.prepare(&k, W, H);
        r
    }

    /// Pixels spanning `mm` at 1 m.
    fn px(mm: f32) -> usize {
        (mm / rays().mm_per_px(1000.0)).round() as usize
    }

    fn fill(depth: &mut DepthImage, (x0, y0): (usize, usize), (w, h): (usize, usize), z: u16) {
        for y in y0..y0 + h {
            for x in x0..x0 + w {
                depth.data_mut()[y * W + x] = z;
            }
        }
    }

    fn pixels((x0, y0): (usize, usize), (w, h): (usize, usize)) -> Vec<u32> {
        (y0..y0 + h)
            .flat_map(|y| (x0..x0 + w).map(move |x| (y * W + x) as u32))
            .collect()
    }

    /// Walks from `candidate` toward the kept `hand` (its pixels stamped 1).
    fn walk(depth: &DepthImage, hand: &[u32], candidate: &[u32]) -> bool {
        let mut stamps = vec![0u32; W * H];
        for &p in hand {
            stamps[p as usize] = 1;
        }
        let mut a = ArmWalk::default();
        a.prepare(W * H);
        a.reaches(depth, &rays(), candidate, &stamps, &[1], STEP_MM, ARM_MM)
            .is_some()
    }

    /// A hand (80 mm square) at 0.9 m and an elbow at 1.0 m, `gap_mm` apart; with a forearm
    /// 60 mm broad between them, its depth rising evenly.
    fn arm_scene(gap_mm: f32, forearm: bool) -> (DepthImage, Vec<u32>, Vec<u32>) {
        let mut depth = DepthImage::new(W, H);
        let (s, g, b) = (px(80.0), px(gap_mm), px(60.0));
        let (x0, y0) = (10, 40);
        fill(&mut depth, (x0, y0), (s, s), 900);
        fill(&mut depth, (x0 + s + g, y0), (s, s), 1000);
        if forearm {
            for i in 0..g {
                let z = 900 + (100 * i / g) as u16;
                fill(&mut depth, (x0 + s + i, y0 + (s - b) / 2), (1, b), z);
            }
        }
        let hand = pixels((x0, y0), (s, s));
        let elbow = pixels((x0 + s + g, y0), (s, s));
        (depth, hand, elbow)
    }

    #[test]
    fn an_elbow_joined_by_its_forearm_is_the_arm() {
        let (depth, hand, elbow) = arm_scene(250.0, true);
        assert!(walk(&depth, &hand, &elbow));
    }

    /// [`arm_scene`] with the forearm's middle `hole_mm` measured nothing at, across its
    /// whole breadth (saturated, or dropped out).
    fn arm_with_hole(hole_mm: f32) -> (DepthImage, Vec<u32>, Vec<u32>) {
        let (mut depth, hand, elbow) = arm_scene(250.0, true);
        let (s, g, hole) = (px(80.0), px(250.0), px(hole_mm));
        let x0 = 10 + s + (g - hole) / 2;
        fill(&mut depth, (x0, 40), (hole, s), 0);
        (depth, hand, elbow)
    }

    #[test]
    fn a_forearm_parted_by_a_short_patch_with_no_depth_is_still_the_arm() {
        let (depth, hand, elbow) = arm_with_hole(GAP_MM - 15.0);
        assert!(walk(&depth, &hand, &elbow));
    }

    #[test]
    fn a_gap_with_no_depth_broader_than_a_hole_in_a_limb_is_not_crossed() {
        let (depth, hand, elbow) = arm_with_hole(2.0 * GAP_MM);
        assert!(!walk(&depth, &hand, &elbow));
    }

    #[test]
    fn a_region_with_no_surface_to_the_hand_is_not_its_arm() {
        let (depth, hand, elbow) = arm_scene(250.0, false);
        assert!(!walk(&depth, &hand, &elbow));
    }

    #[test]
    fn a_forearm_longer_than_an_arm_does_not_join() {
        let (depth, hand, elbow) = arm_scene(750.0, true);
        assert!(!walk(&depth, &hand, &elbow));
    }

    #[test]
    fn a_region_joined_by_a_broad_surface_is_not_the_arm() {
        // Two hands resting on a table at 1 m, 40 cm apart: joined, but by a surface far
        // broader than a limb.
        let mut depth = DepthImage::new(W, H);
        fill(&mut depth, (0, 20), (W, H - 20), 1000);
        let s = px(80.0);
        fill(&mut depth, (20, 20), (s, s), 980);
        fill(&mut depth, (20 + s + px(400.0), 20), (s, s), 990);
        let a = pixels((20, 20), (s, s));
        let b = pixels((20 + s + px(400.0), 20), (s, s));
        assert!(!walk(&depth, &a, &b));
    }
}
