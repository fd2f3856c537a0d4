//! Connected components: 8-connected, from run lengths, with their moments in closed form.
//!
//! Two mask pixels belong to one component when they are 8-neighbours and hold the same
//! non-zero mask value (the depth-step segmenter numbers its regions, so two hands that
//! touch at a corner stay apart). Components are numbered 1, 2, … in raster order of their
//! first pixel; 0 is background. Each component's pixel count and raw moments (Σx, Σy, Σx²,
//! Σy², Σxy) are summed per run in closed form, never per pixel. [`label_bfs`] is the
//! plain GrassFire definition the proptest compares with.

use crate::image::Image;

/// One component's size, bounding box and raw moments (pixel coordinates).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Component {
    /// Pixels.
    pub area: u32,
    /// Bounding box, inclusive: first column, first row, last column, last row.
    pub bbox: [u32; 4],
    /// Σx over the pixels.
    pub sx: f64,
    /// Σy.
    pub sy: f64,
    /// Σx².
    pub sxx: f64,
    /// Σy².
    pub syy: f64,
    /// Σxy.
    pub sxy: f64,
    /// The mask value its pixels hold (the depth-step segmenter's region number).
    pub value: u8,
}

#[derive(Debug, Clone, Copy)]
struct Run {
    y: u32,
    start: u32,
    end: u32, // exclusive
    value: u8,
}

/// The labeller: its label image and scratch.
///
/// The label image is its own, so that each call clears only the runs the previous call
/// wrote instead of the whole image.
#[derive(Debug, Clone, Default)]
pub struct Labeller {
    labels: Image<u32>,
    runs: Vec<Run>,
    parent: Vec<u32>,
    label_of_root: Vec<u32>,
    components: Vec<Component>,
}

fn find(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        let p = parent[i as usize];
        parent[i as usize] = parent[p as usize];
        i = p;
    }
    i
}

/// Σ_{x=0}^{k-1} x² as f64.
fn sum_sq_below(k: u64) -> f64 {
    if k == 0 {
        return 0.0;
    }
    let k1 = k - 1;
    (k1 * (k1 + 1) * (2 * k1 + 1)) as f64 / 6.0
}

impl Labeller {
    /// The components of the last call, in label order (component `i` has label `i + 1`).
    pub fn components(&self) -> &[Component] {
        &self.components
    }

    /// The label image of the last call: 0 background, component `i` as `i + 1`.
    pub fn labels(&self) -> &Image<u32> {
        &self.labels
    }

    /// Labels `mask`; the label image is then [`Labeller::labels`].
    pub fn label(&mut self, mask: &Image<u8>) -> &[Component] {
        let (w, h) = (mask.width(), mask.height());
        if self.labels.width() != w || self.labels.height() != h {
            self.labels.resize(w, h);
            self.labels.fill(0);
        } else {
            for r in &self.runs {
                self.labels.row_mut(r.y as usize)[r.start as usize..r.end as usize].fill(0);
            }
        }
        let labels = &mut self.labels;
        self.runs.clear();
        self.parent.clear();
        let mut prev_row = 0..0; // runs of the previous row
        for y in 0..h {
            let row = mask.row(y);
            let first = self.runs.len();
            let mut x = 0;
            while x < w {
                // Skip background 32, then eight pixels at a time (a mask is mostly 0).
                if x + 32 <= w && row[x..x + 32] == [0u8; 32] {
                    x += 32;
                    continue;
                }
                if x + 8 <= w && row[x..x + 8] == [0u8; 8] {
                    x += 8;
                    continue;
                }
                let v = row[x];
                if v == 0 {
                    x += 1;
                    continue;
                }
                let start = x;
                while x < w && row[x] == v {
                    x += 1;
                }
                let id = self.runs.len() as u32;
                self.runs.push(Run {
                    y: y as u32,
                    start: start as u32,
                    end: x as u32,
                    value: v,
                });
                self.parent.push(id);
                // 8-connectivity: previous-row runs overlapping [start - 1, x].
                for j in prev_row.clone() {
                    let p = self.runs[j];
                    if p.end < start as u32 {
                        continue;
                    }
                    if p.start > x as u32 {
                        break;
                    }
                    if p.value == v {
                        let (a, b) = (find(&mut self.parent, id), find(&mut self.parent, j as u32));
                        if a != b {
                            let (lo, hi) = (a.min(b), a.max(b));
                            self.parent[hi as usize] = lo;
                        }
                    }
                }
            }
            prev_row = first..self.runs.len();
        }
        self.label_of_root.clear();
        self.label_of_root.resize(self.runs.len(), 0);
        self.components.clear();
        for i in 0..self.runs.len() {
            let root = find(&mut self.parent, i as u32) as usize;
            if self.label_of_root[root] == 0 {
                self.components.push(Component {
                    bbox: [u32::MAX, u32::MAX, 0, 0],
                    value: self.runs[i].value,
                    ..Component::default()
                });
                self.label_of_root[root] = self.components.len() as u32;
            }
            let label = self.label_of_root[root];
            let r = self.runs[i];
            let c = &mut self.components[label as usize - 1];
            let n = (r.end - r.start) as f64;
            let sx = n * (r.start as f64 + r.end as f64 - 1.0) / 2.0;
            let y = r.y as f64;
            c.area += r.end - r.start;
            c.sx += sx;
            c.sy += n * y;
            c.sxx += sum_sq_below(r.end as u64) - sum_sq_below(r.start as u64);
            c.syy += n * y * y;
            c.sxy += y * sx;
            c.bbox[0] = c.bbox[0].min(r.start);
            c.bbox[1] = c.bbox[1].min(r.y);
            c.bbox[2] = c.bbox[2].max(r.end - 1);
            c.bbox[3] = c.bbox[3].max(r.y);
            labels.row_mut(r.y as usize)[r.start as usize..r.end as usize].fill(label);
        }
        &self.components
    }
}

/// The definition: GrassFire (breadth-first) labelling, 8-connected, same value, numbered
/// in raster order of the first pixel. Returns the label image and the component count.
pub fn label_bfs(mask: &Image<u8>) -> (Image<u32>, usize) {
    let (w, h) = (mask.width(), mask.height());
    let mut labels = Image::<u32>::new(w, h);
    let mut next = 0u32;
    let mut queue = std::collections::VecDeque::new();
    for y in 0..h {
        for x in 0..w {
            let v = mask.row(y)[x];
            if v == 0 || labels.row(y)[x] != 0 {
                continue;
            }
            next += 1;
            labels.row_mut(y)[x] = next;
            queue.push_back((x, y));
            while let Some((px, py)) = queue.pop_front() {
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let (qx, qy) = (px as i64 + dx, py as i64 + dy);
                        if qx < 0 || qy < 0 || qx >= w as i64 || qy >= h as i64 {
                            continue;
                        }
                        let (qx, qy) = (qx as usize, qy as usize);
                        if mask.row(qy)[qx] == v && labels.row(qy)[qx] == 0 {
                            labels.row_mut(qy)[qx] = next;
                            queue.push_back((qx, qy));
                        }
                    }
                }
            }
        }
    }
    (labels, next as usize)
}
