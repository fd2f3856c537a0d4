//! Standard normal draws in bulk, for the shot noise of a whole row at once.
//!
//! The ziggurat of Marsaglia and Tsang (2000) in f32 with 128 layers: a layer `i` is picked
//! at random, `x = u·x_i` with `u` uniform in [0, 1), and `x` is taken at once when it lies
//! under the next layer's edge `x_{i+1}` (98.8 % of draws); otherwise the wedge is tested
//! against the density `f(x) = e^{−x²/2}`, or (layer 0) a draw is made from the tail beyond
//! `R = 3.4426` by Marsaglia's method. Each draw takes 32 bits: 1 for the sign, 7 for the
//! layer and 24 for `u`, so the layer and the value never share bits (the flaw Doornik
//! (2005) found in the original, which took both from one word). Two draws come from one
//! 64-bit output of the generator; the rare slow path draws more.
//!
//! `rand_distr::StandardNormal` is the same algorithm in f64 with one 64-bit draw per value
//! (its f32 impl samples f64 and casts); this one spends half the generator output on the
//! two draws a pixel needs, and about 29 instructions a draw (cachegrind, the reference
//! frame; a Box–Muller over `wide` lanes took 48). The same generator state gives the same
//! values, whatever the thread count.

use std::sync::OnceLock;

use rand::Rng;

/// Layers of the ziggurat.
const LAYERS: usize = 128;
/// Right edge of the base layer's rectangle part: the tail starts here.
const R: f64 = 3.442_619_855_899;
/// Area of each layer (rectangle plus its wedge; the base layer's includes the tail).
const V: f64 = 9.912_563_035_262_17e-3;
/// 2⁻²⁴: one step of a 24-bit uniform.
const STEP: f32 = 1.0 / (1u32 << 24) as f32;

struct Tables {
    /// Layer edges `x_0 > x_1 = R > … > x_128 = 0` (x_0 = V / f(R), the base layer's width).
    x: [f32; LAYERS + 1],
    /// `f(x_i)`.
    f: [f32; LAYERS + 1],
    /// `⌊x_{i+1} / x_i · 2²⁴⌋`: below it, `u·x_i` lies under the next layer (fast path).
    k: [u32; LAYERS],
}

fn density(x: f64) -> f64 {
    (-0.5 * x * x).exp()
}

fn tables() -> &'static Tables {
    static TABLES: OnceLock<Tables> = OnceLock::new();
    TABLES.get_or_init(|| {
        let mut x = [0.0f64; LAYERS + 1];
        x[0] = V / density(R);
        x[1] = R;
        for i in 1..LAYERS {
            // Each layer has area V: x_i · (f(x_{i+1}) − f(x_i)) = V.
            let fy = V / x[i] + density(x[i]);
            x[i + 1] = if fy >= 1.0 {
                0.0
            } else {
                (-2.0 * fy.ln()).sqrt()
            };
        }
        x[LAYERS] = 0.0;
        let mut t = Tables {
            x: [0.0; LAYERS + 1],
            f: [0.0; LAYERS + 1],
            k: [0; LAYERS],
        };
        for ((tx, tf), &x) in t.x.iter_mut().zip(&mut t.f).zip(&x) {
            (*tx, *tf) = (x as f32, density(x) as f32);
        }
        for i in 0..LAYERS {
            t.k[i] = (x[i + 1] / x[i] * (1u64 << 24) as f64) as u32;
        }
        t
    })
}

/// One draw from 32 random bits, more from `rng` on the slow path.
#[inline(always)]
fn draw<R: Rng>(t: &Tables, bits: u32, rng: &mut R) -> f32 {
    let layer = ((bits >> 24) & 0x7f) as usize;
    let j = bits & 0xff_ffff;
    let sign = if bits >> 31 == 0 { 1.0 } else { -1.0 };
    if j < t.k[layer] {
        return sign * j as f32 * STEP * t.x[layer];
    }
    sign * slow(t, layer, j, rng)
}

/// The wedge or the tail, retrying with fresh bits until a draw is taken: |z|.
#[cold]
fn slow<R: Rng>(t: &Tables, mut layer: usize, mut j: u32, rng: &mut R) -> f32 {
    loop {
        let x = j as f32 * STEP * t.x[layer];
        if layer == 0 {
            // Tail beyond R: x = −ln(u1)/R, y = −ln(u2), taken when 2y > x².
            loop {
                let u1 = 1.0 - uniform(rng);
                let u2 = 1.0 - uniform(rng);
                let x = -u1.ln() / R;
                let y = -u2.ln();
                if 2.0 * y > x * x {
                    return (R + x) as f32;
                }
            }
        }
        let v = uniform(rng) as f32;
        if t.f[layer] + v * (t.f[layer + 1] - t.f[layer]) < (-0.5 * x * x).exp() {
            return x;
        }
        let bits = (rng.next_u64() >> 32) as u32;
        layer = ((bits >> 24) & 0x7f) as usize;
        j = bits & 0xff_ffff;
        if j < t.k[layer] {
            return j as f32 * STEP * t.x[layer];
        }
    }
}

/// Uniform in [0, 1) with 53 bits.
fn uniform<R: Rng>(rng: &mut R) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Fills `out` with independent standard normal draws from `rng` (the same values for the
/// same generator state; one 64-bit draw per two values, more on the rare slow path).
pub fn fill_standard_normal<R: Rng>(rng: &mut R, out: &mut [f32]) {
    let t = tables();
    let mut pairs = out.chunks_exact_mut(2);
    for pair in &mut pairs {
        let bits = rng.next_u64();
        pair[0] = draw(t, bits as u32, rng);
        pair[1] = draw(t, (bits >> 32) as u32, rng);
    }
    if let [last] = pairs.into_remainder() {
        *last = draw(t, rng.next_u64() as u32, rng);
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
        assert!(z.iter().all(|v| v.is_finite()));
        // The tails (wedges of the outer layers and the tail beyond R): expected counts of
        // |z| > 3 and |z| > 4 are 1080 and 25.3, within 4 standard deviations.
        for (cut, p) in [(3.0f32, 2.699_796e-3f64), (4.0, 6.334e-5)] {
            let count = z.iter().filter(|v| v.abs() > cut).count() as f64;
            let expected = p * n;
            assert!(
                (count - expected).abs() < 4.0 * expected.sqrt() + 1.0,
                "|z| > {cut}: {count} against {expected}"
            );
        }
    }

    /// Draws from the tail follow the normal beyond R: their mean excess over R is
    /// φ(R)/Q(R) − R (0.254, where an untested exponential tail would give 1/R = 0.290).
    #[test]
    fn the_tail_is_the_normal_tail() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
        let t = tables();
        let n = 20_000;
        let excess = (0..n)
            .map(|_| slow(t, 0, 0xff_ffff, &mut rng) as f64 - R)
            .sum::<f64>()
            / n as f64;
        let pdf = (-0.5 * R * R).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let expected = pdf / (1.0 - phi(R)) - R;
        assert!(
            (excess - expected).abs() < 0.01,
            "mean excess {excess} against {expected}"
        );
    }

    #[test]
    fn same_state_same_values_any_split() {
        let fill = |len: usize| {
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(9);
            let mut z = vec![0.0f32; len];
            fill_standard_normal(&mut rng, &mut z);
            z
        };
        let (a, b) = (fill(64), fill(37));
        assert_eq!(&a[..36], &b[..36]);
        assert_ne!(a[0], a[1]);
    }
}
