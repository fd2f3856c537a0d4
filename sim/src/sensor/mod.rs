//! Sensor models: turn the ray-cast geometry into the samples a camera reports.
//!
//! [`SensorModel`] is chosen once per frame (an enum, so nothing is dispatched per pixel):
//! - [`SensorModel::Ideal`]: the exact distance of each pixel's first sample, radial or z
//!   as the profile says, quantised by the profile's encoding; nothing outside its range.
//! - [`SensorModel::Physical`]: the profile's measuring principle with its noise —
//!   [continuous wave](cw) (four correlation samples, shot noise, saturation, wrapping,
//!   demodulation, multi-frequency unwrapping) or [range-gated](gated) (a pulse and two
//!   gates) — from the [radiometry] of each sample's return. Several rays per pixel are
//!   summed as the sensor sums light (phasors for continuous wave, charges for gates), so
//!   silhouettes grow flying pixels.
//!
//! Besides the frame, a model fills [`SensorOutputs`]: the amplitude image, the predicted
//! depth σ per pixel (from the model's formula, without noise), and per-pixel [`flags`].
//! Noise is drawn from a generator seeded by (seed, frame, row), so a frame's bytes are the
//! same on any number of threads.

pub mod cw;
pub mod gated;
mod ideal;
pub mod multipath;
pub mod radiometry;

use rand::SeedableRng;
use rayon::prelude::*;
use vts_camera::{DepthFrame, DepthSamples, MeasurementPrinciple, SensorProfile};

use crate::raycast::{Hit, RayGrid};
use crate::SimError;
pub use radiometry::Radiometry;

/// Per-pixel flags in [`SensorOutputs::flags`] (and the ground truth's flag image).
pub mod flags {
    /// A correlation sample or gate exceeded the full well; no depth reported.
    pub const SATURATED: u8 = 1;
    /// The true distance is beyond the unambiguous range of the lowest modulation frequency.
    pub const WRAPPED: u8 = 2;
    /// Too little signal (dark surface, far, grazing, or no return); no depth reported.
    pub const INVALID: u8 = 4;
    /// The pixel's rays saw surfaces more than 2 cm apart (or some saw nothing): its depth
    /// mixes them (a flying pixel at a silhouette).
    pub const MIXED: u8 = 8;
    /// The measured distance fell outside the sensor's range or window; not reported.
    pub const OUTSIDE: u8 = 16;
}

/// How samples are measured.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum SensorModel {
    /// Exact distance, quantised.
    #[default]
    Ideal,
    /// The profile's measuring principle with noise, from these radiometric parameters.
    Physical(Radiometry),
}

/// What a measurement reads besides the hits.
#[derive(Debug, Clone, Copy)]
pub struct SensorInputs<'a> {
    /// The sensor.
    pub profile: &'a SensorProfile,
    /// Its rays.
    pub grid: &'a RayGrid,
    /// One entry per ray of `grid`.
    pub hits: &'a [Option<Hit>],
    /// With staggered phase images: the hits of the scene at `t + Δ`, `t + 2Δ`, `t + 3Δ`
    /// (continuous wave only; `hits` is the one at `t`).
    pub phase_hits: Option<[&'a [Option<Hit>]; 3]>,
    /// One-bounce multipath: the bouncing wall and the caster for its visibility rays.
    pub multipath: Option<(&'a multipath::MultipathWall, &'a crate::raycast::Caster)>,
    /// Reflectance by object id.
    pub albedo: &'a [f32],
    /// The scenario's seed.
    pub seed: u64,
    /// Frame number (varies the noise from frame to frame).
    pub frame: u64,
}

/// Per-pixel by-products of a measurement (buffers reused from frame to frame).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SensorOutputs {
    /// Returned signal amplitude in units of [`AMPLITUDE_UNIT_E`] electrons, saturating.
    pub amplitude: Vec<u16>,
    /// Predicted depth standard deviation, metres (0 where nothing is reported).
    pub sigma_m: Vec<f32>,
    /// [`flags`] bits.
    pub flags: Vec<u8>,
    raw: Vec<u16>,
    /// Per ray: cos^n of its angle off the axis, and the n it was computed for.
    falloff: Vec<f32>,
    falloff_power: f32,
}

/// Electrons per count of the amplitude image.
pub const AMPLITUDE_UNIT_E: f32 = 16.0;

/// One pixel's result, before it is written out.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct PixelResult {
    pub raw: u16,
    pub amplitude_e: f32,
    pub sigma_m: f32,
    pub flags: u8,
}

/// The rays of one pixel: hits and directions.
pub(crate) struct PixelRays<'a> {
    pub hits: &'a [Option<Hit>],
    pub first_ray: usize,
    pub grid: &'a RayGrid,
    pub albedo: &'a [f32],
    /// cos^n off-axis falloff per ray (empty for the ideal model).
    pub falloff: &'a [f32],
    /// This pixel's rays in the later phase images, when they are staggered.
    pub phase_hits: Option<[&'a [Option<Hit>]; 3]>,
    /// One-bounce multipath, when on.
    pub multipath: Option<(&'a multipath::MultipathWall, &'a crate::raycast::Caster)>,
}

impl PixelRays<'_> {
    /// Ray `k` of this pixel, which hit `h`: its direction, the surface's albedo, and the
    /// amplitude it returns (its `1 / spp` share of the pixel), electrons.
    #[inline]
    pub fn ray_return(
        &self,
        k: usize,
        h: &Hit,
        spp: usize,
        rad: &Radiometry,
    ) -> (glam::Vec3, f32, f32) {
        let dir = self.grid.dir(self.first_ray + k);
        let albedo = self.albedo.get(h.object as usize).copied().unwrap_or(0.5);
        let a = rad.amplitude(
            h.distance,
            albedo,
            -h.normal.dot(dir),
            self.falloff[self.first_ray + k],
        ) / spp as f32;
        (dir, albedo, a)
    }

    /// Whether the rays saw surfaces more than 2 cm apart, or some saw nothing.
    pub fn mixed(&self) -> bool {
        let mut lo = f32::INFINITY;
        let mut hi = f32::NEG_INFINITY;
        for h in self.hits {
            match h {
                Some(h) => {
                    lo = lo.min(h.distance);
                    hi = hi.max(h.distance);
                }
                None if self.hits.len() > 1 => return self.hits.iter().any(|h| h.is_some()),
                None => {}
            }
        }
        hi - lo > 0.02
    }
}

impl SensorModel {
    /// Fills `frame`'s samples and `out` from the hits. The frame must have the grid's size
    /// and the profile's encoding.
    pub fn measure(
        &self,
        inputs: &SensorInputs,
        frame: &mut DepthFrame,
        out: &mut SensorOutputs,
    ) -> Result<(), SimError> {
        let g = inputs.grid;
        if (frame.width(), frame.height()) != (g.width(), g.height())
            || inputs.hits.len() != g.len()
            || inputs
                .phase_hits
                .is_some_and(|p| p.iter().any(|h| h.len() != g.len()))
        {
            return Err(SimError::Invalid(format!(
                "frame {}x{} with {} hits for a {}x{} ray grid",
                frame.width(),
                frame.height(),
                inputs.hits.len(),
                g.width(),
                g.height()
            )));
        }
        let w = g.width() as usize;
        let n = w * g.height() as usize;
        out.amplitude.resize(n, 0);
        out.sigma_m.resize(n, 0.0);
        out.flags.resize(n, 0);
        out.raw.resize(n, 0);
        if let SensorModel::Physical(rad) = self {
            if out.falloff.len() != g.len() || out.falloff_power != rad.falloff_power {
                out.falloff = (0..g.len())
                    .map(|i| g.dir(i).z.max(0.0).powf(rad.falloff_power))
                    .collect();
                out.falloff_power = rad.falloff_power;
            }
        }
        let falloff = &out.falloff;
        let spp = g.samples_per_pixel();
        let model = *self;
        let rows = out
            .raw
            .par_chunks_mut(w)
            .zip(out.amplitude.par_chunks_mut(w))
            .zip(out.sigma_m.par_chunks_mut(w))
            .zip(out.flags.par_chunks_mut(w))
            .enumerate();
        rows.for_each(|(y, (((raw, amp), sigma), fl))| {
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(
                inputs.seed
                    ^ inputs.frame.wrapping_mul(0x9e37_79b9_7f4a_7c15)
                    ^ (y as u64).wrapping_mul(0xd1b5_4a32_d192_ed03),
            );
            for x in 0..w {
                let pix = y * w + x;
                let rays = PixelRays {
                    hits: &inputs.hits[pix * spp..(pix + 1) * spp],
                    first_ray: pix * spp,
                    grid: g,
                    albedo: inputs.albedo,
                    falloff,
                    phase_hits: inputs
                        .phase_hits
                        .map(|p| p.map(|h| &h[pix * spp..(pix + 1) * spp])),
                    multipath: inputs.multipath,
                };
                let r = match model {
                    SensorModel::Ideal => ideal::measure_pixel(inputs.profile, &rays),
                    SensorModel::Physical(rad) => match &inputs.profile.principle {
                        MeasurementPrinciple::ContinuousWave { modulation_hz } => {
                            cw::measure_pixel(inputs.profile, &rad, modulation_hz, &rays, &mut rng)
                        }
                        MeasurementPrinciple::RangeGated { .. } => {
                            gated::measure_pixel(inputs.profile, &rad, &rays, &mut rng)
                        }
                    },
                };
                raw[x] = r.raw;
                // `as` saturates; +½ rounds the non-negative value without a libm call.
                amp[x] = (r.amplitude_e / AMPLITUDE_UNIT_E + 0.5) as u16;
                sigma[x] = r.sigma_m;
                fl[x] = r.flags;
            }
        });
        match frame.samples_mut() {
            DepthSamples::Codes8(v) => v
                .iter_mut()
                .zip(&out.raw)
                .for_each(|(s, &r)| *s = r.min(255) as u8),
            DepthSamples::Unit16(v) => v.copy_from_slice(&out.raw),
        }
        Ok(())
    }
}

/// Converts a radial distance on ray `ray` to what the profile reports (radial or z) and
/// encodes it; 0 with [`flags::OUTSIDE`] outside the profile's range or encoding.
pub(crate) fn encode_distance(
    profile: &SensorProfile,
    grid: &RayGrid,
    ray: usize,
    radial_m: f32,
) -> (u16, u8) {
    if !(radial_m >= profile.min_range_m && radial_m <= profile.max_range_m) {
        return (0, flags::OUTSIDE);
    }
    let d = match profile.kind {
        vts_camera::DepthKind::Radial => radial_m,
        vts_camera::DepthKind::Z => radial_m * grid.dir(ray).z,
    };
    match profile.encoding.encode(d) {
        0 => (0, flags::OUTSIDE),
        raw => (raw, 0),
    }
}
