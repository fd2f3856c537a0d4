//! Optical crosstalk: the lens and the sensor spread each point's light over neighbouring
//! pixels (the point-spread function), so a pixel beside an edge sums light from both
//! sides and reads a depth between them, over more than the one pixel a sharp silhouette
//! crosses. Real time-of-flight edges fray over 2–4 px for this reason (the
//! `azure-kinect-mug` and `adi-tof-wave` frames: 2.9–3.5 px, `vts realism`).
//!
//! For a continuous-wave sensor the light is blurred where the sensor sums it: each
//! pixel's phasors (per frequency) and background are replaced by their Gaussian-weighted
//! sum over the neighbourhood (σ = [`super::Radiometry::psf_sigma_px`], radius 3σ, the
//! weights renormalised at the image border), then noise, saturation and demodulation
//! follow as without it (`cw::demodulate`). The noise of each row is drawn from
//! the row's own generator, as elsewhere, so the bytes do not depend on the thread count.

use rayon::prelude::*;

use super::cw::{self, Light, PixelLight};
use super::{amplitude_count, PixelRays, Radiometry, SensorInputs};

/// Whole-frame scratch of the blurred measurement, reused from frame to frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PsfScratch {
    light: Vec<Light>,
    across: Vec<Light>,
    flags: Vec<u8>,
    weights: Vec<f32>,
    /// The σ `weights` was computed for.
    weights_for: f32,
}

fn gaussian(sigma_px: f32) -> Vec<f32> {
    let r = (3.0 * sigma_px).ceil().max(1.0) as i32;
    (-r..=r)
        .map(|i| (-(i * i) as f32 / (2.0 * sigma_px * sigma_px)).exp())
        .collect()
}

/// `Σ_k w_k · at(i + k − r)` over the part of a line of `len` inside it, renormalised by
/// the weights inside (so a flat field stays flat up to the border).
fn spread<'a>(weights: &[f32], len: usize, i: usize, at: impl Fn(usize) -> &'a Light) -> Light {
    let r = weights.len() / 2;
    let mut acc = Light::default();
    let mut total = 0.0;
    for (k, &w) in weights.iter().enumerate() {
        let Some(j) = (i + k).checked_sub(r).filter(|&j| j < len) else {
            continue;
        };
        let l = at(j);
        total += w;
        acc.b += w * l.b;
        acc.any |= l.any;
        for f in 0..cw::MAX_FREQUENCIES {
            acc.ar[f] += w * l.ar[f];
            acc.ai[f] += w * l.ai[f];
        }
    }
    let inv = 1.0 / total;
    acc.b *= inv;
    for f in 0..cw::MAX_FREQUENCIES {
        acc.ar[f] *= inv;
        acc.ai[f] *= inv;
    }
    acc
}

/// Measures a continuous-wave frame with crosstalk into the per-pixel outputs.
#[allow(clippy::too_many_arguments)]
pub(super) fn measure(
    inputs: &SensorInputs,
    rad: &Radiometry,
    freqs: &[f64],
    falloff: &[f32],
    scratch: &mut PsfScratch,
    raw: &mut [u16],
    amp: &mut [u16],
    sigma: &mut [f32],
    fl: &mut [u8],
) {
    let g = inputs.grid;
    let (w, h, spp) = (
        g.width() as usize,
        g.height() as usize,
        g.samples_per_pixel(),
    );
    let n = w * h;
    let PsfScratch {
        light,
        across,
        flags,
        weights,
        weights_for,
    } = scratch;
    light.resize(n, Light::default());
    across.resize(n, Light::default());
    flags.resize(n, 0);
    if weights.is_empty() || *weights_for != rad.psf_sigma_px {
        *weights = gaussian(rad.psf_sigma_px);
        *weights_for = rad.psf_sigma_px;
    }
    // The light each pixel's own rays bring.
    light
        .par_chunks_mut(w)
        .zip(flags.par_chunks_mut(w))
        .enumerate()
        .for_each(|(y, (lrow, frow))| {
            for x in 0..w {
                let pix = y * w + x;
                let rays = PixelRays {
                    hits: &inputs.hits[pix * spp..(pix + 1) * spp],
                    first_ray: pix * spp,
                    grid: g,
                    albedo: inputs.albedo,
                    falloff,
                    phase_hits: None,
                    multipath: inputs.multipath,
                };
                let PixelLight { passes, flags } = cw::pixel_light(rad, freqs, &rays);
                lrow[x] = passes[0];
                frow[x] = flags;
            }
        });
    // Spread along rows, then along columns.
    let weights = &*weights;
    let src = &*light;
    across.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        for (x, out) in row.iter_mut().enumerate() {
            *out = spread(weights, w, x, |j| &src[y * w + j]);
        }
    });
    let (across, flags) = (&*across, &*flags);
    let rows = raw.par_chunks_mut(w).zip(amp.par_chunks_mut(w));
    let rows = rows.zip(sigma.par_chunks_mut(w)).zip(fl.par_chunks_mut(w));
    rows.enumerate().for_each(|(y, (((raw, amp), sigma), fl))| {
        let mut rng = super::row_rng(inputs, y);
        for x in 0..w {
            let pix = y * w + x;
            let light = PixelLight {
                passes: [spread(weights, h, y, |j| &across[j * w + x]); 4],
                flags: flags[pix],
            };
            let r = cw::demodulate(
                inputs.profile,
                rad,
                freqs,
                &light,
                g,
                pix * spp + spp / 2,
                &mut rng,
            );
            raw[x] = r.raw;
            amp[x] = amplitude_count(r.amplitude_e);
            sigma[x] = r.sigma_m;
            fl[x] = r.flags;
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kernel_is_symmetric_and_three_sigma_wide() {
        let k = gaussian(1.0);
        assert_eq!(k.len(), 7);
        assert!((k[0] - k[6]).abs() < 1e-9 && k[3] == 1.0);
    }

    #[test]
    fn a_line_blur_keeps_a_flat_field_and_spreads_a_point() {
        let weights = gaussian(1.0);
        let lit = Light {
            b: 10.0,
            any: true,
            ..Default::default()
        };
        let flat = [lit; 9];
        assert!((0..9).all(|i| (spread(&weights, 9, i, |j| &flat[j]).b - 10.0).abs() < 1e-4));
        let mut point = [Light::default(); 9];
        point[4] = lit;
        let out: Vec<Light> = (0..9)
            .map(|i| spread(&weights, 9, i, |j| &point[j]))
            .collect();
        let total: f32 = weights.iter().sum();
        assert!((out[4].b - 10.0 / total).abs() < 1e-5);
        assert!(out[3].b > 0.0 && out[1].b > 0.0 && out[3].any);
        assert_eq!(out[0].b, 0.0);
        assert!(!out[0].any);
    }
}
