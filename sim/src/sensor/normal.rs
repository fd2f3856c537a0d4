//! Standard normal draws in bulk, for the shot noise of a whole row at once.
//!
//! Box–Muller over eight lanes: from two uniforms `u1 ∈ (0, 1)` and `u2 ∈ [0, 1)`,
//! `r = √(−2·ln u1)` and `z0 = r·cos(2π·u2)`, `z1 = r·sin(2π·u2)` are two independent
//! standard normals. Each 64-bit draw of the generator gives one pair of 24-bit uniforms
//! (`u1 = (k + ½)·2⁻²⁴`), so `|z|` never exceeds 5.9 (a tail of 4·10⁻⁹ left out). The same
//! generator state gives the same values on any number of threads; `ln` and `sin_cos` are
//! `wide`'s polynomial approximations (relative error near 1e-7), so values may differ in
//! the last bits between builds for different target features, never within one build.
//!
//! Per pixel this costs well under a nanosecond, against about 3.5 ns for a ziggurat draw
//! (`rand_distr::StandardNormal`), which the per-row noise of a frame would spend twice a
//! pixel.

use rand::Rng;
use wide::{f32x8, i32x8};

const LANES: usize = 8;
/// 2⁻²⁴: one step of a 24-bit uniform.
const STEP: f32 = 1.0 / (1u32 << 24) as f32;

/// Fills `out` with independent standard normal draws from `rng` (the same values for the
/// same generator state; `⌈len / 16⌉ · 8` 64-bit draws consumed).
pub fn fill_standard_normal<R: Rng>(rng: &mut R, out: &mut [f32]) {
    for group in out.chunks_mut(2 * LANES) {
        let (mut k1, mut k2) = ([0i32; LANES], [0i32; LANES]);
        for l in 0..LANES {
            let bits = rng.next_u64();
            k1[l] = (bits >> 40) as i32;
            k2[l] = ((bits >> 8) & 0xff_ffff) as i32;
        }
        let half = f32x8::splat(0.5);
        let u1 = (f32x8::from_i32x8(i32x8::from(k1)) + half) * f32x8::splat(STEP);
        let u2 = f32x8::from_i32x8(i32x8::from(k2)) * f32x8::splat(STEP);
        let r = (f32x8::splat(-2.0) * u1.ln()).sqrt();
        let (s, c) = (f32x8::splat(std::f32::consts::TAU) * u2).sin_cos();
        let (z0, z1) = ((r * c).to_array(), (r * s).to_array());
        for (o, z) in group.iter_mut().zip(z0.iter().chain(&z1)) {
            *o = *z;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// The standard normal CDF, by the Abramowitz–Stegun 7.1.26 erf (error < 1.5e-7).
    fn phi(x: f64) -> f64 {
        let t = 1.0 / (1.0 + 0.327_591_1 * x.abs() / std::f64::consts::SQRT_2);
        let poly = t
            * (0.254_829_592
                + t * (-0.284_496_736
                    + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
        let erf = 1.0 - poly * (-(x * x) / 2.0).exp();
        0.5 * (1.0 + erf.copysign(x))
    }

    #[test]
    fn draws_are_standard_normal() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
        let mut z = vec![0.0f32; 400_003];
        fill_standard_normal(&mut rng, &mut z);
        let n = z.len() as f64;
        let mean = z.iter().map(|&v| v as f64).sum::<f64>() / n;
        let var = z.iter().map(|&v| (v as f64 - mean).powi(2)).sum::<f64>() / n;
        let kurt = z.iter().map(|&v| (v as f64 - mean).powi(4)).sum::<f64>() / n / (var * var);
        assert!(mean.abs() < 0.006, "mean {mean}");
        assert!((var - 1.0).abs() < 0.01, "variance {var}");
        assert!((kurt - 3.0).abs() < 0.05, "kurtosis {kurt}");
        // Kolmogorov–Smirnov against Φ: the 1% critical value is 1.63/√n.
        let mut sorted: Vec<f64> = z.iter().map(|&v| v as f64).collect();
        sorted.sort_by(f64::total_cmp);
        let d = sorted
            .iter()
            .enumerate()
            .map(|(i, &x)| {
                let f = phi(x);
                (f - i as f64 / n).abs().max(((i + 1) as f64 / n - f).abs())
            })
            .fold(0.0, f64::max);
        assert!(d < 1.63 / n.sqrt(), "KS distance {d}");
        // Neighbours (the two halves of a pair, and successive pairs) are uncorrelated.
        for lag in [1usize, 8, 16] {
            let c = z
                .iter()
                .zip(&z[lag..])
                .map(|(&a, &b)| a as f64 * b as f64)
                .sum::<f64>()
                / n;
            assert!(c.abs() < 0.006, "lag {lag} correlation {c}");
        }
        assert!(z.iter().all(|v| v.is_finite() && v.abs() < 6.0));
    }

    #[test]
    fn same_state_same_values_any_split() {
        let draw = |len: usize| {
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(9);
            let mut z = vec![0.0f32; len];
            fill_standard_normal(&mut rng, &mut z);
            z
        };
        let (a, b) = (draw(64), draw(37));
        assert_eq!(&a[..32], &b[..32]);
        assert_ne!(a[0], a[1]);
    }
}
