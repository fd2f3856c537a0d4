//! Depth noise by amplitude, measured in the frame itself.
//!
//! A time-of-flight pixel's depth scatters less the more light it returns: σ_z ∝ √(A + B)/A
//! for amplitude A over a background B (Lange 2000), so a dark or grazing surface far away
//! scatters by centimetres where a bright one nearby scatters by millimetres. How σ_z
//! follows A depends on the camera (its background, its read noise, its units), so it is
//! not modelled but measured, every frame: raw neighbouring samples of one surface differ
//! by the noise of both, and the median of |Δz| over the pairs of one amplitude bin is
//! 0.6745·√2·σ_z for Gaussian noise (pairs across a silhouette are a minority of any bin,
//! and pairs more than `MAX_DIFF_MM` apart are left out).
//!
//! Bins are a quarter of an octave of amplitude wide (amplitude units do not matter). A bin
//! with fewer than `MIN_PAIRS` pairs takes the nearest measured bin's σ, or, dimmer than
//! every measured bin, the dimmest one's grown as 1/A (read noise; shot noise alone grows
//! as 1/√A): the dim edge of a head holds few samples a frame. A frame without an
//! amplitude image, or with no measured bin, has no noise figure: σ is 0 and every test
//! that reads it is as without noise.
//!
//! On far-dark-skin's head (the zcam at 2.6 m, skin albedo 0.22) the raw depth scatters by
//! 57–66 mm at its middle (the camera model predicts 53–56 mm there) and up to 100 mm at
//! its dim edges, where the phantom hands' seeds lay; on the real ADI frame in
//! `realdata/` it falls from 15.7 mm at the 5th percentile of amplitude to 3.1 mm at the
//! median and 1.0 mm at the 95th (`tests/realism.rs`).

use crate::image::DepthImage;

/// Sub-bins per octave of amplitude.
const PER_OCTAVE: usize = 4;

/// Bins: 16 octaves of a 16-bit amplitude.
const BINS: usize = 16 * PER_OCTAVE;

/// Pairs further apart than this (mm) are not one surface's noise.
const MAX_DIFF_MM: usize = 255;

/// A bin's σ is measured from at least this many pairs.
const MIN_PAIRS: u32 = 32;

/// Pairs are taken on every `ROW_STEP`-th row, at every `COL_STEP`-th column: 4800 at
/// 320×240, enough for a median in every bin that holds a hand's or a head's samples.
const ROW_STEP: usize = 4;
const COL_STEP: usize = 4;

/// 1 / (0.6745·√2): σ of one sample from the median |difference| of two.
const MEDIAN_DIFF_TO_SIGMA: f32 = 1.048_4;

/// Scratch and result of the measurement.
#[derive(Debug, Clone)]
pub struct DepthNoise {
    /// Per bin, a histogram of |Δz| in mm (`MAX_DIFF_MM + 1` counts).
    counts: Vec<u32>,
    pairs: [u32; BINS],
    /// σ of one raw sample per bin, mm (0: unknown).
    sigma: [f32; BINS],
}

impl Default for DepthNoise {
    fn default() -> Self {
        Self {
            counts: Vec::new(),
            pairs: [0; BINS],
            sigma: [0.0; BINS],
        }
    }
}

/// The middle amplitude of bin `b`.
fn centre(b: usize) -> f32 {
    let (octave, frac) = (b / PER_OCTAVE, b % PER_OCTAVE);
    (1u32 << octave) as f32 * (1.0 + (frac as f32 + 0.5) / PER_OCTAVE as f32)
}

/// The bin of amplitude `a` (> 0).
#[inline]
fn bin(a: u16) -> usize {
    let octave = 15 - a.leading_zeros() as usize;
    // The two bits after the leading one (shifted in from below for small amplitudes).
    let frac = if octave >= 2 {
        (a >> (octave - 2)) as usize & 3
    } else {
        ((a as usize) << (2 - octave)) & 3
    };
    octave * PER_OCTAVE + frac
}

impl DepthNoise {
    /// Measures the frame's σ per amplitude bin from `raw` (decoded depth, 0 where nothing
    /// was measured) and `amplitude` (`None`, or not the depth's size: no figure), over the
    /// whole image: every surface at a given amplitude tells the noise at that amplitude,
    /// the room's as well as the user's (the head's dim edges share their amplitude with
    /// the far walls).
    pub fn prepare(&mut self, raw: &DepthImage, amplitude: Option<&[u16]>) {
        self.sigma = [0.0; BINS];
        let (w, h) = (raw.width(), raw.height());
        let Some(amp) = amplitude.filter(|a| a.len() == w * h) else {
            return;
        };
        self.counts.clear();
        self.counts.resize(BINS * (MAX_DIFF_MM + 1), 0);
        self.pairs = [0; BINS];
        for y in (0..h).step_by(ROW_STEP) {
            let (z, a) = (raw.row(y), &amp[y * w..(y + 1) * w]);
            for x in (0..w.saturating_sub(1)).step_by(COL_STEP) {
                let (z0, z1) = (z[x], z[x + 1]);
                let lo = a[x].min(a[x + 1]);
                if z0 == 0 || z1 == 0 || lo == 0 {
                    continue;
                }
                let d = z0.abs_diff(z1) as usize;
                if d <= MAX_DIFF_MM {
                    let b = bin(lo);
                    self.counts[b * (MAX_DIFF_MM + 1) + d] += 1;
                    self.pairs[b] += 1;
                }
            }
        }
        for b in 0..BINS {
            if self.pairs[b] >= MIN_PAIRS {
                self.sigma[b] = MEDIAN_DIFF_TO_SIGMA * self.median_diff(b);
            }
        }
        self.fill_unmeasured();
    }

    /// The lower median of bin `b`'s |Δz|, mm.
    fn median_diff(&self, b: usize) -> f32 {
        let hist = &self.counts[b * (MAX_DIFF_MM + 1)..(b + 1) * (MAX_DIFF_MM + 1)];
        let half = self.pairs[b].div_ceil(2);
        let mut seen = 0;
        for (d, &n) in hist.iter().enumerate() {
            seen += n;
            if seen >= half {
                return d as f32;
            }
        }
        MAX_DIFF_MM as f32
    }

    /// Gives each unmeasured bin the σ of the nearest measured one (the dimmer on a tie);
    /// one dimmer than every measured bin, the dimmest one's grown as 1/A.
    fn fill_unmeasured(&mut self) {
        let measured: [bool; BINS] = std::array::from_fn(|b| self.pairs[b] >= MIN_PAIRS);
        if !measured.iter().any(|&m| m) {
            return;
        }
        let own = self.sigma;
        let dimmest = (0..BINS).find(|&b| measured[b]).unwrap_or(0);
        for b in 0..BINS {
            if measured[b] {
                continue;
            }
            if b < dimmest {
                // Dimmer than any measured sample: the noise grows as 1/A at most (read
                // noise; shot noise alone grows as 1/√A).
                self.sigma[b] = own[dimmest] * centre(dimmest) / centre(b);
                continue;
            }
            let nearest = (1..BINS).find_map(|k| {
                let below = b.checked_sub(k).filter(|&i| measured[i]);
                let above = Some(b + k).filter(|&i| i < BINS && measured[i]);
                below.or(above)
            });
            self.sigma[b] = nearest.map_or(0.0, |i| own[i]);
        }
    }

    /// σ of one raw sample of amplitude `a` this frame, mm (0: unknown, or no light).
    #[inline]
    pub fn sigma_mm(&self, a: u16) -> f32 {
        if a == 0 {
            return 0.0;
        }
        self.sigma[bin(a)]
    }

    /// σ of one raw sample at pixel `px` (rounded) of an image `width` wide with
    /// `amplitude`, mm (0: unknown, no amplitude, or outside the image).
    pub fn sigma_at(&self, amplitude: Option<&[u16]>, width: usize, px: [f32; 2]) -> f32 {
        let (x, y) = (px[0].round(), px[1].round());
        if !(x >= 0.0 && y >= 0.0 && (x as usize) < width) {
            return 0.0;
        }
        let i = y as usize * width + x as usize;
        amplitude
            .and_then(|a| a.get(i))
            .map_or(0.0, |&a| self.sigma_mm(a))
    }
}

/// The per-sample form, for seeds: how far in front of the body a sample must stand to be
/// more than its own noise.
#[derive(Debug, Clone, Copy)]
pub struct SeedNoise<'a> {
    amplitude: &'a [u16],
    noise: &'a DepthNoise,
    sigmas: f32,
}

impl SeedNoise<'_> {
    /// The least depth (mm) sample `i` (row-major) must stand in front of the body.
    #[inline]
    pub fn least_gap_mm(&self, i: usize) -> f32 {
        self.sigmas * self.noise.sigma_mm(self.amplitude[i])
    }
}

impl DepthNoise {
    /// The per-sample test at `sigmas` σ for this frame (`amplitude` as given to
    /// [`Self::prepare`]), if it is on.
    pub fn seeds<'a>(&'a self, amplitude: Option<&'a [u16]>, sigmas: f32) -> Option<SeedNoise<'a>> {
        let measured = self.sigma.iter().any(|&s| s > 0.0);
        (sigmas > 0.0 && measured).then_some(SeedNoise {
            amplitude: amplitude?,
            noise: self,
            sigmas,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};

    /// A 320×240 frame of a flat surface at 2 m: the left half dim (amplitude 40) with
    /// depth noise `dim_mm`, the right half bright (amplitude 2000) with `bright_mm`.
    fn two_halves(dim_mm: f32, bright_mm: f32) -> (DepthImage, Vec<u16>) {
        let (w, h) = (320, 240);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5eed);
        let mut normal = move || -> f32 { StandardNormal.sample(&mut rng) };
        let mut z = DepthImage::new(w, h);
        let mut amp = vec![0u16; w * h];
        for y in 0..h {
            for x in 0..w {
                let (a, sd) = if x < w / 2 {
                    (40, dim_mm)
                } else {
                    (2000, bright_mm)
                };
                z.row_mut(y)[x] = (2000.0 + sd * normal()).round() as u16;
                amp[y * w + x] = a;
            }
        }
        (z, amp)
    }

    #[test]
    fn measures_gaussian_noise_per_amplitude_within_a_tenth() {
        let (z, amp) = two_halves(40.0, 5.0);
        let mut n = DepthNoise::default();
        n.prepare(&z, Some(&amp));
        let (dim, bright) = (n.sigma_mm(40), n.sigma_mm(2000));
        assert!((dim - 40.0).abs() < 4.0, "dim σ {dim} mm, drawn 40");
        assert!((bright - 5.0).abs() < 0.75, "bright σ {bright} mm, drawn 5");
        // Unmeasured amplitudes take the nearest measured bin's figure, and dimmer than
        // any measured one it grows as 1/A.
        assert_eq!(n.sigma_mm(60_000), bright);
        assert_eq!(n.sigma_mm(300), dim);
        let dimmer = n.sigma_mm(10);
        let expected = dim * centre(bin(40)) / centre(bin(10));
        assert!(
            (dimmer - expected).abs() < 1e-3,
            "σ {dimmer} mm at 10, {expected} expected"
        );
        assert!(dimmer > 3.0 * dim);
        assert_eq!(n.sigma_mm(0), 0.0, "no light: unknown");
    }

    #[test]
    fn without_amplitude_there_is_no_figure_and_no_seed_test() {
        let (z, amp) = two_halves(40.0, 5.0);
        let mut n = DepthNoise::default();
        n.prepare(&z, Some(&amp));
        n.prepare(&z, None);
        assert_eq!(n.sigma_mm(40), 0.0);
        assert!(n.seeds(None, 2.2).is_none());
        n.prepare(&z, Some(&amp[..10]));
        assert!(
            n.seeds(Some(&amp), 2.2).is_none(),
            "an amplitude of another size"
        );
        n.prepare(&z, Some(&amp));
        assert!(n.seeds(Some(&amp), 0.0).is_none(), "0 σ: off");
        let s = n.seeds(Some(&amp), 2.0).expect("on");
        assert_eq!(s.least_gap_mm(0), 2.0 * n.sigma_mm(40));
    }

    #[test]
    fn bins_are_quarter_octaves_in_order() {
        assert_eq!(bin(1), 0);
        assert_eq!(bin(4), 8);
        assert_eq!(bin(5), 9);
        assert_eq!(bin(7), 11);
        assert_eq!(bin(8), 12);
        assert_eq!(bin(u16::MAX), BINS - 1);
        let mut last = 0;
        for a in 1..=u16::MAX {
            let b = bin(a);
            assert!(b >= last && b < BINS, "amplitude {a}: bin {b} after {last}");
            last = b;
        }
    }
}
