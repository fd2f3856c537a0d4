//! What a depth frame shows of its sensor: where it reports no depth, how its edges fray,
//! how noisy its surfaces are. Computed the same way on a real and a simulated frame, from
//! the depth image and (when there is one) the amplitude image alone, so the two can be
//! set side by side.
//!
//! Definitions (distances in metres, widths in pixels):
//! - **invalid fraction**: pixels with no depth, over all pixels.
//! - **by depth band** (0.5 m wide): an invalid pixel's depth is the median of the valid
//!   pixels within [`LOCAL_RADIUS`] px (none: band "no depth near").
//! - **by amplitude band**: amplitude relative to the median amplitude of the valid
//!   pixels, so cameras of different gain compare; only where the frame has amplitude.
//! - **scattered invalid**: invalid pixels with at least half of their
//!   (2·[`LOCAL_RADIUS`]+1)² neighbourhood valid: dropout speckle, not holes or masks.
//! - **edges**: along every row and column, two *settled* pixels (valid, with a valid
//!   line neighbour within [`SETTLED_M`]) at most [`MAX_FRAY_PX`] + 1 apart whose depths
//!   differ by more than [`STEP_M`] are a depth step. Its *fray width* is the number of
//!   pixels between them; within 3 px of its middle (7 pixels) the fractions invalid and
//!   at an intermediate depth (valid, more than [`SETTLED_M`] from both sides) are counted.
//! - **noise**: on a lattice of every [`NOISE_STRIDE`]th pixel, a 5×5 patch all valid
//!   whose depths span less than [`STEP_M`] is fitted with a plane (least squares in
//!   pixel coordinates); its residual standard deviation (22 degrees of freedom) is the
//!   local noise. Reported as the median per depth band and as the slope, mm per m, of a
//!   line through the band medians (bands of ≥ [`MIN_BAND_PATCHES`] patches, weighted by
//!   their count).

use serde::Serialize;
use vts_camera::DepthFrame;

/// Radius of the neighbourhood that gives an invalid pixel its depth, px.
pub const LOCAL_RADIUS: usize = 3;
/// A depth step larger than this is an edge, m.
pub const STEP_M: f32 = 0.100;
/// Neighbours closer than this in depth lie on one surface, m.
pub const SETTLED_M: f32 = 0.030;
/// Widest fray counted as one edge, px (wider gaps are holes).
pub const MAX_FRAY_PX: usize = 8;
/// Lattice step of the noise patches, px.
pub const NOISE_STRIDE: usize = 3;
/// Fewest patches a depth band needs to enter the noise slope.
pub const MIN_BAND_PATCHES: usize = 30;
/// Width of a depth band, m.
pub const BAND_M: f32 = 0.5;
/// Number of depth bands (the last one open-ended).
pub const DEPTH_BANDS: usize = 10;
/// Lower edges of the relative-amplitude bands.
pub const AMPLITUDE_EDGES: [f32; 6] = [0.0, 0.25, 0.5, 1.0, 2.0, 4.0];

/// Invalid pixels among those of a band.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Share {
    /// Pixels in the band.
    pub pixels: usize,
    /// Of them, with no depth.
    pub invalid: usize,
}

impl Share {
    /// `invalid / pixels`, `None` for an empty band.
    pub fn fraction(&self) -> Option<f64> {
        (self.pixels > 0).then(|| self.invalid as f64 / self.pixels as f64)
    }
}

/// How the frame's depth steps fray.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct EdgeStats {
    /// Depth steps found (rows and columns).
    pub steps: usize,
    /// Mean pixels between a step's two settled sides.
    pub fray_width_px: f64,
    /// Within 3 px of a step: the fraction with no depth.
    pub invalid_fraction: f64,
    /// Within 3 px of a step: the fraction at a depth between the two sides.
    pub intermediate_fraction: f64,
}

/// Local noise of a depth band.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct NoiseBand {
    /// Patches whose centre lies in the band.
    pub patches: usize,
    /// Their median residual σ, mm.
    pub median_mm: f64,
}

/// Everything [`frame_stats`] measures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameStats {
    /// Pixels in the frame.
    pub pixels: usize,
    /// Pixels with no depth, over all.
    pub invalid_fraction: f64,
    /// Invalid pixels amid valid ones, over all pixels.
    pub scattered_invalid_fraction: f64,
    /// By depth band (index k: `k·BAND_M ..`), then the band of invalid pixels with no
    /// valid neighbour.
    pub invalid_by_depth: Vec<Share>,
    /// By relative-amplitude band ([`AMPLITUDE_EDGES`]); empty without amplitude.
    pub invalid_by_amplitude: Vec<Share>,
    /// Edges.
    pub edges: EdgeStats,
    /// Local noise by depth band.
    pub noise_by_depth: Vec<NoiseBand>,
    /// Slope of the local noise over depth, mm per m (`None`: fewer than two bands).
    pub noise_slope_mm_per_m: Option<f64>,
}

fn depth_band(d: f32) -> usize {
    ((d / BAND_M) as usize).min(DEPTH_BANDS - 1)
}

/// The statistics of a frame (depth in metres via the frame's encoding, its amplitude
/// when attached).
pub fn frame_stats(frame: &DepthFrame) -> FrameStats {
    let (w, h) = (frame.width() as usize, frame.height() as usize);
    let depth: Vec<f32> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| frame.metres(x as u32, y as u32).unwrap_or(f32::NAN))
        .collect();
    let invalid = depth.iter().filter(|d| d.is_nan()).count();
    let (by_depth, scattered) = invalid_by_depth(&depth, w, h);
    let (noise_by_depth, noise_slope_mm_per_m) = noise(&depth, w, h);
    FrameStats {
        pixels: w * h,
        invalid_fraction: invalid as f64 / (w * h).max(1) as f64,
        scattered_invalid_fraction: scattered as f64 / (w * h).max(1) as f64,
        invalid_by_depth: by_depth,
        invalid_by_amplitude: frame
            .amplitude()
            .map(|a| invalid_by_amplitude(&depth, a))
            .unwrap_or_default(),
        edges: edges(&depth, w, h),
        noise_by_depth,
        noise_slope_mm_per_m,
    }
}

/// Shares by depth band, and the count of scattered invalid pixels.
fn invalid_by_depth(depth: &[f32], w: usize, h: usize) -> (Vec<Share>, usize) {
    let mut bands = vec![Share::default(); DEPTH_BANDS + 1];
    let mut scattered = 0;
    let mut near = Vec::with_capacity((2 * LOCAL_RADIUS + 1).pow(2));
    for y in 0..h {
        for x in 0..w {
            let d = depth[y * w + x];
            if !d.is_nan() {
                bands[depth_band(d)].pixels += 1;
                continue;
            }
            near.clear();
            let mut window = 0;
            for ny in y.saturating_sub(LOCAL_RADIUS)..(y + LOCAL_RADIUS + 1).min(h) {
                for nx in x.saturating_sub(LOCAL_RADIUS)..(x + LOCAL_RADIUS + 1).min(w) {
                    window += 1;
                    let n = depth[ny * w + nx];
                    if !n.is_nan() {
                        near.push(n);
                    }
                }
            }
            if 2 * near.len() >= window {
                scattered += 1;
            }
            let band = if near.is_empty() {
                DEPTH_BANDS
            } else {
                let mid = near.len() / 2;
                let (_, m, _) = near.select_nth_unstable_by(mid, f32::total_cmp);
                depth_band(*m)
            };
            bands[band].pixels += 1;
            bands[band].invalid += 1;
        }
    }
    (bands, scattered)
}

fn invalid_by_amplitude(depth: &[f32], amplitude: &[u16]) -> Vec<Share> {
    let mut valid: Vec<u16> = depth
        .iter()
        .zip(amplitude)
        .filter(|(d, _)| !d.is_nan())
        .map(|(_, &a)| a)
        .collect();
    let mut bands = vec![Share::default(); AMPLITUDE_EDGES.len()];
    if valid.is_empty() {
        return bands;
    }
    let mid = valid.len() / 2;
    let median = f32::from(*valid.select_nth_unstable(mid).1).max(1.0);
    for (d, &a) in depth.iter().zip(amplitude) {
        let rel = f32::from(a) / median;
        let k = AMPLITUDE_EDGES.iter().rposition(|&e| rel >= e).unwrap_or(0);
        bands[k].pixels += 1;
        bands[k].invalid += usize::from(d.is_nan());
    }
    bands
}

/// Edges along every row and every column.
fn edges(depth: &[f32], w: usize, h: usize) -> EdgeStats {
    let mut acc = EdgeAcc::default();
    let mut line = Vec::with_capacity(w.max(h));
    for y in 0..h {
        line.clear();
        line.extend_from_slice(&depth[y * w..(y + 1) * w]);
        acc.line(&line);
    }
    for x in 0..w {
        line.clear();
        line.extend((0..h).map(|y| depth[y * w + x]));
        acc.line(&line);
    }
    acc.finish()
}

#[derive(Default)]
struct EdgeAcc {
    steps: usize,
    fray: usize,
    near: usize,
    invalid: usize,
    intermediate: usize,
}

impl EdgeAcc {
    fn line(&mut self, d: &[f32]) {
        let settled = |i: usize| {
            let v = d[i];
            !v.is_nan()
                && [i.wrapping_sub(1), i + 1]
                    .iter()
                    .any(|&j| d.get(j).is_some_and(|n| (n - v).abs() < SETTLED_M))
        };
        let mut last: Option<usize> = None;
        for b in 0..d.len() {
            if !settled(b) {
                continue;
            }
            if let Some(a) = last {
                if b - a <= MAX_FRAY_PX + 1 && (d[b] - d[a]).abs() > STEP_M {
                    self.step(d, a, b);
                }
            }
            last = Some(b);
        }
    }

    fn step(&mut self, d: &[f32], a: usize, b: usize) {
        let (lo, hi) = (d[a].min(d[b]), d[a].max(d[b]));
        self.steps += 1;
        self.fray += b - a - 1;
        let mid = (a + b) / 2;
        for v in &d[mid.saturating_sub(3)..(mid + 4).min(d.len())] {
            self.near += 1;
            if v.is_nan() {
                self.invalid += 1;
            } else if *v > lo + SETTLED_M && *v < hi - SETTLED_M {
                self.intermediate += 1;
            }
        }
    }

    fn finish(self) -> EdgeStats {
        let per = |n: usize, of: usize| if of == 0 { 0.0 } else { n as f64 / of as f64 };
        EdgeStats {
            steps: self.steps,
            fray_width_px: per(self.fray, self.steps),
            invalid_fraction: per(self.invalid, self.near),
            intermediate_fraction: per(self.intermediate, self.near),
        }
    }
}

/// Residual σ of a plane fitted to the 5×5 patch centred at (x, y), m; `None` unless the
/// patch is whole and spans less than a step.
fn patch_sigma(depth: &[f32], w: usize, x: usize, y: usize) -> Option<f32> {
    let (mut s, mut sx, mut sy) = (0.0f32, 0.0f32, 0.0f32);
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for dy in -2i32..=2 {
        for dx in -2i32..=2 {
            let v = depth[(y as i32 + dy) as usize * w + (x as i32 + dx) as usize];
            if v.is_nan() {
                return None;
            }
            (lo, hi) = (lo.min(v), hi.max(v));
            s += v;
            sx += dx as f32 * v;
            sy += dy as f32 * v;
        }
    }
    if hi - lo >= STEP_M {
        return None;
    }
    // The lattice is symmetric, so the least-squares plane is mean + slopes along x, y.
    let (mean, bx, by) = (s / 25.0, sx / 50.0, sy / 50.0);
    let mut ssr = 0.0f32;
    for dy in -2i32..=2 {
        for dx in -2i32..=2 {
            let v = depth[(y as i32 + dy) as usize * w + (x as i32 + dx) as usize];
            let r = v - mean - bx * dx as f32 - by * dy as f32;
            ssr += r * r;
        }
    }
    Some((ssr / 22.0).sqrt())
}

fn noise(depth: &[f32], w: usize, h: usize) -> (Vec<NoiseBand>, Option<f64>) {
    let mut per_band: Vec<Vec<f32>> = vec![Vec::new(); DEPTH_BANDS];
    for y in (2..h.saturating_sub(2)).step_by(NOISE_STRIDE) {
        for x in (2..w.saturating_sub(2)).step_by(NOISE_STRIDE) {
            if let Some(s) = patch_sigma(depth, w, x, y) {
                per_band[depth_band(depth[y * w + x])].push(s * 1000.0);
            }
        }
    }
    let bands: Vec<NoiseBand> = per_band
        .iter_mut()
        .map(|v| {
            let patches = v.len();
            let median_mm = if patches == 0 {
                0.0
            } else {
                let mid = patches / 2;
                f64::from(*v.select_nth_unstable_by(mid, f32::total_cmp).1)
            };
            NoiseBand { patches, median_mm }
        })
        .collect();
    let points: Vec<(f64, f64, f64)> = bands
        .iter()
        .enumerate()
        .filter(|(_, b)| b.patches >= MIN_BAND_PATCHES)
        .map(|(k, b)| {
            (
                (k as f64 + 0.5) * BAND_M as f64,
                b.median_mm,
                b.patches as f64,
            )
        })
        .collect();
    (bands, weighted_slope(&points))
}

/// Slope of the weighted least-squares line through `(x, y, weight)`.
fn weighted_slope(points: &[(f64, f64, f64)]) -> Option<f64> {
    if points.len() < 2 {
        return None;
    }
    let sw: f64 = points.iter().map(|p| p.2).sum();
    let mx = points.iter().map(|p| p.0 * p.2).sum::<f64>() / sw;
    let my = points.iter().map(|p| p.1 * p.2).sum::<f64>() / sw;
    let sxx: f64 = points.iter().map(|p| p.2 * (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| p.2 * (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}
