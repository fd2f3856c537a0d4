//! Parting two hands that touch at one depth.
//!
//! Two hands held side by side at about the same depth (crossing during a swipe, both
//! hands near each other for a two-handed gesture) meet in the image with no depth step
//! between them. The region grown from the nearer fingertip then takes in much of the
//! other hand, up to its extent, and the other hand's own fingertip, a nearer point the
//! first region did not reach, grows only a small region that touches the first: it looks
//! like the first hand's arm.
//!
//! Such a fingertip is told from a piece of the first hand's forearm by its depth: a
//! forearm recedes from its hand, so a piece of it beyond the hand's region is farther than
//! the hand's pixels it touches, while a fingertip is nearer than the pixels it touches
//! (the conditions in full are in [`super::depth_step`]). The two hands are then parted
//! along the line of pixels equally far from both fingertips over their joint surface (a
//! two-source breadth-first search, each pixel going to the fingertip fewer 4-connected
//! steps away), the way a geodesic Voronoi partition parts two touching blobs. The parting is kept only when both parts are as
//! large as a hand (`min_area_mm2`).

use super::visits::Visits;
use crate::image::{neighbours4, DepthImage, Image};

/// Scratch of the parting.
#[derive(Debug, Clone, Default)]
pub struct Parting {
    visits: Visits,
    /// Pixels visited, in order, with the mask value they had.
    queue: Vec<(u32, u8)>,
}

/// The two parts' sizes after a parting, mm².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parts {
    /// What stays with the first hand.
    pub first_mm2: f32,
    /// What goes to the second.
    pub second_mm2: f32,
}

impl Parting {
    /// Sizes the buffers for `n` pixels (each frame: a warm tracker never allocates here).
    pub fn prepare(&mut self, n: usize) {
        self.visits.prepare(n);
        self.queue.clear();
        self.queue.reserve(n);
    }

    /// Parts the pixels of `mask` valued `first` together with `second_region` (pixels
    /// with mask 0) between the fingertips `first_seed` and `second_seed`: each pixel goes
    /// to the one fewer 4-connected steps away over those pixels, and is valued `first` or
    /// `second` in `mask`. `mm2_per_px_at_1mm` is a pixel's area at 1 mm depth, mm².
    #[allow(clippy::too_many_arguments)]
    pub fn part(
        &mut self,
        mask: &mut Image<u8>,
        depth: &DepthImage,
        (first, first_seed): (u8, u32),
        (second, second_seed): (u8, u32),
        second_region: &[u32],
        mm2_per_px_at_1mm: f32,
    ) -> Parts {
        self.visits.begin();
        let (w, h) = (mask.width(), mask.height());
        let d = depth.data();
        for &p in second_region {
            mask.data_mut()[p as usize] = second;
        }
        self.queue.clear();
        let mut parts = Parts {
            first_mm2: 0.0,
            second_mm2: 0.0,
        };
        for (seed, value) in [(first_seed, first), (second_seed, second)] {
            let old = mask.data()[seed as usize];
            self.visits.visit(seed as usize);
            self.queue.push((seed, old));
            mask.data_mut()[seed as usize] = value;
        }
        let mut head = 0;
        while head < self.queue.len() {
            let (p, _) = self.queue[head];
            head += 1;
            let owner = mask.data()[p as usize];
            let z = d[p as usize] as f32;
            let a = z * z * mm2_per_px_at_1mm;
            if owner == first {
                parts.first_mm2 += a;
            } else {
                parts.second_mm2 += a;
            }
            for (inside, q) in neighbours4(p as usize, w, h) {
                if !inside || self.visits.visited(q) {
                    continue;
                }
                let old = mask.data()[q];
                if old != first && old != second {
                    continue;
                }
                self.visits.visit(q);
                self.queue.push((q as u32, old));
                mask.data_mut()[q] = owner;
            }
        }
        parts
    }

    /// Undoes the last [`Parting::part`]: the first hand's pixels valued `first` again,
    /// the second region's 0 (`second` marks them).
    pub fn undo(&self, mask: &mut Image<u8>, first: u8, second: u8, second_region: &[u32]) {
        let data = mask.data_mut();
        for &(p, old) in &self.queue {
            data[p as usize] = if old == second { 0 } else { first };
        }
        for &p in second_region {
            data[p as usize] = 0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const W: usize = 14;
    const H: usize = 10;

    /// 4-connected steps from `seed` to every pixel valued 1 or 2, over those pixels
    /// (`u32::MAX`: not reached), by plain breadth-first search.
    fn steps_from(values: &[u8], seed: usize) -> Vec<u32> {
        let mut dist = vec![u32::MAX; W * H];
        let mut queue = std::collections::VecDeque::from([seed]);
        dist[seed] = 0;
        while let Some(p) = queue.pop_front() {
            for (inside, q) in neighbours4(p, W, H) {
                if inside && values[q] != 0 && dist[q] == u32::MAX {
                    dist[q] = dist[p] + 1;
                    queue.push_back(q);
                }
            }
        }
        dist
    }

    proptest! {
        #[test]
        fn each_pixel_goes_to_the_fingertip_fewer_steps_away_and_undo_restores_the_mask(
            cells in prop::collection::vec(0u8..3, W * H),
            a in 0usize..W * H,
            b in 0usize..W * H,
        ) {
            prop_assume!(a != b);
            // 1: the first hand's pixels; 2: the second region (mask 0 before the parting).
            let mut values = cells.clone();
            values[a] = 1;
            values[b] = 2;
            let before: Vec<u8> = values.iter().map(|&v| (v == 1) as u8).collect();
            let second: Vec<u32> = (0..W * H).filter(|&p| values[p] == 2).map(|p| p as u32).collect();
            let mut mask = Image::from_vec(W, H, before.clone()).expect("mask");
            let depth = DepthImage::from_vec(W, H, vec![1000u16; W * H]).expect("depth");
            let mut parting = Parting::default();
            parting.prepare(W * H);
            let parts = parting.part(&mut mask, &depth, (1, a as u32), (7, b as u32), &second, 1e-6);
            let (from_a, from_b) = (steps_from(&values, a), steps_from(&values, b));
            let mut counts = [0u32; 2];
            for p in 0..W * H {
                let reached = from_a[p] != u32::MAX || from_b[p] != u32::MAX;
                match mask.data()[p] {
                    1 if reached => {
                        prop_assert!(from_a[p] <= from_b[p], "pixel {p}");
                        counts[0] += 1;
                    }
                    7 if reached => {
                        prop_assert!(from_b[p] <= from_a[p], "pixel {p}");
                        counts[1] += 1;
                    }
                    // Not reached from either fingertip: as it was (or marked second).
                    v => prop_assert!(!reached && v == [0, 1, 7][values[p] as usize], "pixel {p}: {v}"),
                }
            }
            // Each pixel's area at 1000 mm: 1e-6 · 1000² = 1 mm².
            prop_assert!((parts.first_mm2 - counts[0] as f32).abs() < 1e-3);
            prop_assert!((parts.second_mm2 - counts[1] as f32).abs() < 1e-3);
            parting.undo(&mut mask, 1, 7, &second);
            prop_assert_eq!(mask.data(), &before[..]);
        }
    }
}
