//! Extremity seeds: where a hand is when it is not the nearest thing.
//!
//! A hand held out sideways at the body's depth is not nearer than the body, so the
//! depth-step seeds (nearer than the body) miss it. It is, though, the distal end of a
//! limb: the point of its depth-continuous surface farthest from that surface's middle
//! along the surface (a geodesic extremity, as in Plagemann et al. 2010, "Real-time
//! identification and localization of body parts from depth images", ICRA).
//!
//! On a grid of every second pixel each way:
//! 1. Depth-continuous components: 4-neighbours whose depths differ by at most
//!    `2 · step_mm` (twice the pixel step, for twice the spacing).
//! 2. In each component, geodesic distances (mm along the surface) from its middle: the
//!    cell nearest the component's centroid.
//! 3. Up to [`PER_COMPONENT`] extremities: the farthest cell not yet suppressed and not at
//!    the image's edge, on a surface larger than a hand at least [`MIN_JOINED_REACH_MM`]
//!    from the middle (each with its reach, [`Extremities::reach_mm`]); after each, the
//!    cells within [`SUPPRESS_MM`] of it along the surface (its own limb) are suppressed.
//!
//! The seeds go to the depth-step region growing, whose tests (area, thickness, border)
//! decide whether a hand is there: the head, a desk corner or a body cut by the image
//! border are extremities too, and are rejected there.

use crate::geometry::PixelRays;
use crate::image::DepthImage;

/// Extremities taken per component: two hands and the head.
pub const PER_COMPONENT: usize = 3;

/// Along-surface radius suppressed around an extremity, mm: a hand and its forearm
/// (hand length ≤ 21 cm, forearm to the elbow about 27 cm: ANSUR II 95th percentiles).
pub const SUPPRESS_MM: f32 = 400.0;

/// Along-surface distance from the middle of a body-sized surface an extremity must reach
/// to be a hand, mm: a hand at the end of an arm is at least about 0.8 m from the torso's
/// middle (5th-percentile woman, ANSUR II 2012: shoulder to elbow 30 cm, elbow to fingertip
/// 40 cm, plus the half shoulder width 18 cm), an elbow about 0.5 m. Surfaces no larger
/// than a hand (a hand parted from its arm) need no reach.
pub const MIN_REACH_MM: f32 = 650.0;

/// Least reach (as [`MIN_REACH_MM`]) of an extremity tried as a hand that does not reach
/// `MIN_REACH_MM`, mm. It is a hand as the other end of a limb already found (joined to a
/// hand kept before by the forearm's surface and not behind it), and otherwise a weak hand,
/// one only where a track expects it ([`super::depth_step::DepthStep::weak`]). A hand whose
/// surface also touches the body's elsewhere is nearer the middle along it: on elbow-out a
/// hand waving beside the head lies 575–652 mm from the middle through the head, its elbow
/// held out 670–694 mm. An elbow bent below a hand beside the shoulder lies as far
/// (beside-body's users standing to the right), so what reaches less than `MIN_REACH_MM`
/// is never a hand on its own.
pub const MIN_JOINED_REACH_MM: f32 = 550.0;

/// Components smaller than this many cells are skipped (noise, fragments).
const MIN_CELLS: usize = 12;

/// Scratch for finding extremities.
#[derive(Debug, Clone, Default)]
pub struct Extremities {
    /// Half-resolution depth, mm (0: none).
    cells: Vec<u16>,
    /// Component of each cell (0: none, or not visited yet).
    comp: Vec<u32>,
    /// Geodesic distance from the component's middle, mm (negative: suppressed).
    geo: Vec<f32>,
    /// Cells of all components, each component contiguous, in breadth-first order.
    order: Vec<u32>,
    queue: Vec<u32>,
    /// Scratch distances of the suppression walks.
    walk: Vec<f32>,
    /// Extremity seeds found (full-resolution pixel indices), farthest first per component.
    pub seeds: Vec<u32>,
    /// Each seed's reach: its distance along the surface from the component's middle, mm
    /// (infinite on a surface no larger than a hand, which needs none).
    pub reach_mm: Vec<f32>,
}

impl Extremities {
    /// Sizes every buffer for `w × h` frames (called each frame, whether or not
    /// [`Extremities::find`] runs, so a warm tracker never allocates here).
    pub fn prepare(&mut self, w: usize, h: usize) {
        let n = (w / 2) * (h / 2);
        for v in [&mut self.order, &mut self.queue, &mut self.comp] {
            v.clear();
            v.reserve(n);
        }
        for v in [&mut self.geo, &mut self.walk] {
            v.clear();
            v.reserve(n);
        }
        self.cells.clear();
        self.cells.reserve(n);
        self.seeds.clear();
        self.seeds.reserve((n / MIN_CELLS + 1) * PER_COMPONENT);
        self.reach_mm.clear();
        self.reach_mm.reserve((n / MIN_CELLS + 1) * PER_COMPONENT);
    }

    /// Finds extremity seeds in `depth` (filtered, keyed: 0 is no depth), leaving them in
    /// [`Extremities::seeds`]. `edge_margin` pixels at the image border hold no seed.
    pub fn find(
        &mut self,
        depth: &DepthImage,
        rays: &PixelRays,
        step_mm: f32,
        edge_margin: usize,
        hand_area_mm2: f32,
    ) {
        let (w, h) = (depth.width(), depth.height());
        let (cw, ch) = (w / 2, h / 2);
        let n = cw * ch;
        self.seeds.clear();
        self.reach_mm.clear();
        if n == 0 {
            return;
        }
        self.prepare(w, h);
        self.cells.clear();
        self.cells
            .extend((0..ch).flat_map(|j| depth.row(2 * j).iter().step_by(2).take(cw).copied()));
        self.comp.clear();
        self.comp.resize(n, 0);
        self.geo.clear();
        self.geo.resize(n, f32::INFINITY);
        self.walk.clear();
        self.walk.resize(n, f32::INFINITY);
        self.order.clear();
        let step = 2.0 * step_mm;
        let mm_per_cell = 2.0 * rays.mm_per_px(1.0);
        let mut label = 0u32;
        for start in 0..n {
            if self.cells[start] == 0 || self.comp[start] != 0 {
                continue;
            }
            label += 1;
            let first = self.order.len();
            self.flood(start, label, cw, ch, step);
            let cells = &self.order[first..];
            if cells.len() < MIN_CELLS {
                continue;
            }
            let area: f32 = cells
                .iter()
                .map(|&c| (mm_per_cell * self.cells[c as usize] as f32).powi(2))
                .sum();
            let reach = if area <= hand_area_mm2 {
                0.0
            } else {
                MIN_JOINED_REACH_MM
            };
            let centre = nearest_to_centroid(cells, cw);
            self.geodesic(centre, label, cw, ch, step, mm_per_cell);
            for _ in 0..PER_COMPONENT {
                let m = edge_margin.div_ceil(2) + 1;
                let far = self.order[first..]
                    .iter()
                    .copied()
                    .filter(|&c| {
                        let (x, y) = (c as usize % cw, c as usize / cw);
                        self.geo[c as usize].is_finite()
                            && self.geo[c as usize] >= reach
                            && x >= m
                            && y >= m
                            && x + m < cw
                            && y + m < ch
                    })
                    .max_by(|&a, &b| self.geo[a as usize].total_cmp(&self.geo[b as usize]));
                let Some(far) = far else { break };
                let (x, y) = (far as usize % cw, far as usize / cw);
                self.seeds.push((2 * y * w + 2 * x) as u32);
                self.reach_mm.push(if reach > 0.0 {
                    self.geo[far as usize]
                } else {
                    f32::INFINITY
                });
                self.suppress(far as usize, label, cw, ch, step, mm_per_cell);
            }
        }
    }

    /// Labels the depth-continuous component of `start`, appending its cells to `order`.
    fn flood(&mut self, start: usize, label: u32, cw: usize, ch: usize, step: f32) {
        self.comp[start] = label;
        let mut head = self.order.len();
        self.order.push(start as u32);
        while head < self.order.len() {
            let p = self.order[head] as usize;
            head += 1;
            let zp = self.cells[p] as f32;
            for q in neighbours(p, cw, ch).into_iter().flatten() {
                if self.comp[q] == 0
                    && self.cells[q] != 0
                    && (self.cells[q] as f32 - zp).abs() <= step
                {
                    self.comp[q] = label;
                    self.order.push(q as u32);
                }
            }
        }
    }

    /// Breadth-first distances along the surface from `from`, into `dist` (`geo` or
    /// `walk`), within `label`, up to `limit` mm; returns the cells reached in `queue`.
    #[allow(clippy::too_many_arguments)]
    fn walk_from(
        cells: &[u16],
        comp: &[u32],
        dist: &mut [f32],
        queue: &mut Vec<u32>,
        from: usize,
        label: u32,
        (cw, ch): (usize, usize),
        step: f32,
        mm_per_cell: f32,
        limit: f32,
    ) {
        queue.clear();
        dist[from] = 0.0;
        queue.push(from as u32);
        let mut head = 0;
        while head < queue.len() {
            let p = queue[head] as usize;
            head += 1;
            let zp = cells[p] as f32;
            for q in neighbours(p, cw, ch).into_iter().flatten() {
                let zq = cells[q] as f32;
                if comp[q] != label || (zq - zp).abs() > step {
                    continue;
                }
                let d = dist[p] + mm_per_cell * zq;
                if d < dist[q] && d <= limit {
                    if !dist[q].is_finite() {
                        queue.push(q as u32);
                    }
                    dist[q] = d;
                }
            }
        }
    }

    fn geodesic(&mut self, centre: usize, label: u32, cw: usize, ch: usize, step: f32, k: f32) {
        Self::walk_from(
            &self.cells,
            &self.comp,
            &mut self.geo,
            &mut self.queue,
            centre,
            label,
            (cw, ch),
            step,
            k,
            f32::INFINITY,
        );
    }

    /// Marks the cells within [`SUPPRESS_MM`] of `far` as taken (no geodesic distance).
    fn suppress(&mut self, far: usize, label: u32, cw: usize, ch: usize, step: f32, k: f32) {
        Self::walk_from(
            &self.cells,
            &self.comp,
            &mut self.walk,
            &mut self.queue,
            far,
            label,
            (cw, ch),
            step,
            k,
            SUPPRESS_MM,
        );
        for &c in &self.queue {
            self.geo[c as usize] = f32::NEG_INFINITY;
            self.walk[c as usize] = f32::INFINITY;
        }
    }
}

fn neighbours(p: usize, w: usize, h: usize) -> [Option<usize>; 4] {
    let (x, y) = (p % w, p / w);
    [
        (x > 0).then(|| p - 1),
        (x + 1 < w).then(|| p + 1),
        (y > 0).then(|| p - w),
        (y + 1 < h).then(|| p + w),
    ]
}

/// The cell of `cells` nearest their centroid (pixels).
fn nearest_to_centroid(cells: &[u32], w: usize) -> usize {
    let n = cells.len() as f32;
    let (sx, sy) = cells.iter().fold((0.0f32, 0.0f32), |(sx, sy), &c| {
        (sx + (c as usize % w) as f32, sy + (c as usize / w) as f32)
    });
    let (mx, my) = (sx / n, sy / n);
    cells
        .iter()
        .copied()
        .min_by(|&a, &b| {
            let d = |c: u32| {
                let (x, y) = ((c as usize % w) as f32, (c as usize / w) as f32);
                (x - mx).powi(2) + (y - my).powi(2)
            };
            d(a).total_cmp(&d(b))
        })
        .map_or(0, |c| c as usize)
}
