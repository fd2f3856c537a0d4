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
pub mod normal;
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

/// Per-pixel by-products of a measurement (buffers reused from frame to frame, for one ray
/// grid: its per-ray caches are rebuilt only when the grid's size changes).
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
    /// Row scratch of the range-gated fast path ([`gated::ROW_RUNS`] runs per row).
    row_scratch: Vec<f32>,
    /// Per pixel: z of its centre ray's unit direction, for `centre_spp` rays a pixel.
    centre_z: Vec<f32>,
    centre_spp: usize,
}

/// Electrons per count of the amplitude image.
pub const AMPLITUDE_UNIT_E: f32 = 16.0;

/// An amplitude in electrons as a count of the amplitude image (saturating; +½ rounds the
/// non-negative value without a libm call).
#[inline]
pub(crate) fn amplitude_count(amplitude_e: f32) -> u16 {
    (amplitude_e / AMPLITUDE_UNIT_E + 0.5) as u16
}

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
        self.measure_with(inputs, frame, out, Path::Fast)
    }

    /// [`SensorModel::measure`] one pixel at a time through each model's plain per-pixel
    /// definition: the reference the fast path is checked and benchmarked against. Gives
    /// the same bytes.
    pub fn measure_reference(
        &self,
        inputs: &SensorInputs,
        frame: &mut DepthFrame,
        out: &mut SensorOutputs,
    ) -> Result<(), SimError> {
        self.measure_with(inputs, frame, out, Path::PerPixel)
    }

    fn measure_with(
        &self,
        inputs: &SensorInputs,
        frame: &mut DepthFrame,
        out: &mut SensorOutputs,
        path: Path,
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
        let gated = matches!(self, SensorModel::Physical(_))
            && matches!(
                inputs.profile.principle,
                MeasurementPrinciple::RangeGated { .. }
            );
        // Row scratch only where the row path runs (chunking needs a non-zero length).
        let runs = if gated { gated::ROW_RUNS } else { 1 };
        out.row_scratch.resize(n * runs, 0.0);
        if let SensorModel::Physical(rad) = self {
            if out.falloff.len() != g.len() || out.falloff_power != rad.falloff_power {
                out.falloff = (0..g.len())
                    .map(|i| g.dir(i).z.max(0.0).powf(rad.falloff_power))
                    .collect();
                out.falloff_power = rad.falloff_power;
            }
        }
        let spp = g.samples_per_pixel();
        if out.centre_z.len() != n || out.centre_spp != spp {
            out.centre_z = (0..n).map(|p| g.dir(p * spp + spp / 2).z).collect();
            out.centre_spp = spp;
        }
        let (falloff, centre_z) = (&out.falloff, &out.centre_z);
        let model = *self;
        let rows = out
            .raw
            .par_chunks_mut(w)
            .zip(out.amplitude.par_chunks_mut(w))
            .zip(out.sigma_m.par_chunks_mut(w))
            .zip(out.flags.par_chunks_mut(w))
            .zip(out.row_scratch.par_chunks_mut(w * runs))
            .enumerate();
        rows.for_each(|(y, ((((raw, amp), sigma), fl), scratch))| {
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(
                inputs.seed
                    ^ inputs.frame.wrapping_mul(0x9e37_79b9_7f4a_7c15)
                    ^ (y as u64).wrapping_mul(0xd1b5_4a32_d192_ed03),
            );
            let pixel = |x: usize| {
                let pix = y * w + x;
                PixelRays {
                    hits: &inputs.hits[pix * spp..(pix + 1) * spp],
                    first_ray: pix * spp,
                    grid: g,
                    albedo: inputs.albedo,
                    falloff,
                    phase_hits: inputs
                        .phase_hits
                        .map(|p| p.map(|h| &h[pix * spp..(pix + 1) * spp])),
                    multipath: inputs.multipath,
                }
            };
            if let (true, SensorModel::Physical(rad)) = (gated, model) {
                let (noise, _) = scratch.split_at_mut(2 * w);
                normal::fill_standard_normal(&mut rng, noise);
                if path == Path::PerPixel {
                    for x in 0..w {
                        let r = gated::measure_pixel(
                            inputs.profile,
                            &rad,
                            &pixel(x),
                            [scratch[x], scratch[w + x]],
                        );
                        (raw[x], amp[x], sigma[x], fl[x]) =
                            (r.raw, amplitude_count(r.amplitude_e), r.sigma_m, r.flags);
                    }
                    return;
                }
                let row = gated::RowInputs {
                    hits: &inputs.hits[y * w * spp..(y + 1) * w * spp],
                    first_ray: y * w * spp,
                    spp,
                    grid: g,
                    albedo: inputs.albedo,
                    falloff,
                    centre_z: &centre_z[y * w..(y + 1) * w],
                };
                gated::measure_row(inputs.profile, &rad, &row, scratch, raw, amp, sigma, fl);
                return;
            }
            for x in 0..w {
                let rays = pixel(x);
                let r = match model {
                    SensorModel::Ideal => ideal::measure_pixel(inputs.profile, &rays),
                    SensorModel::Physical(rad) => match &inputs.profile.principle {
                        MeasurementPrinciple::ContinuousWave { modulation_hz } => {
                            cw::measure_pixel(inputs.profile, &rad, modulation_hz, &rays, &mut rng)
                        }
                        // Measured by rows above.
                        MeasurementPrinciple::RangeGated { .. } => PixelResult::default(),
                    },
                };
                raw[x] = r.raw;
                amp[x] = amplitude_count(r.amplitude_e);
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

/// Which implementation [`SensorModel::measure_with`] runs.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Path {
    /// Row passes where a model has them.
    Fast,
    /// Every model's per-pixel definition.
    PerPixel,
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

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use proptest::prelude::*;
    use vts_camera::{DepthEncoding, DepthKind};

    const W: u32 = 21;
    const H: u32 = 3;

    fn hit() -> impl Strategy<Value = Option<Hit>> {
        prop_oneof![
            1 => Just(None),
            6 => (0.1f32..4.5, 0u16..4, -1.0f32..1.0, -1.0f32..1.0).prop_map(|(d, o, nx, ny)| {
                Some(Hit {
                    distance: d,
                    object: o,
                    normal: Vec3::new(nx, ny, -1.0).normalize(),
                })
            }),
        ]
    }

    proptest! {
        /// The range-gated row passes give exactly the per-pixel definition's bytes, flags,
        /// σ and amplitude: any mix of returns, dark, saturated, beyond the window, mixed,
        /// radial or z, 8-bit codes or 16-bit units, one or four rays a pixel.
        #[test]
        fn gated_rows_equal_the_per_pixel_definition(
            sub in 1u32..3,
            hits in prop::collection::vec(hit(), (W * H * 4) as usize),
            signal_scale in prop_oneof![Just(1.0f32), Just(0.02), Just(20.0)],
            unit16 in any::<bool>(),
            z in any::<bool>(),
            seed in any::<u64>(),
        ) {
            let mut profile = SensorProfile::zcam();
            if unit16 {
                profile.encoding = DepthEncoding::Unit16 { unit_m: 0.001 };
            }
            profile.kind = if z { DepthKind::Z } else { DepthKind::Radial };
            let k = profile.intrinsics.scaled(W as f32 / profile.width as f32);
            let grid = RayGrid::new(&k, W, H, sub);
            let hits = &hits[..grid.len()];
            let mut rad = Radiometry::for_profile(&profile);
            rad.signal_at_1m_e *= signal_scale;
            let model = SensorModel::Physical(rad);
            let inputs = SensorInputs {
                profile: &profile,
                grid: &grid,
                hits,
                phase_hits: None,
                multipath: None,
                albedo: &[0.9, 0.02, 0.5, 1.0],
                seed,
                frame: 7,
            };
            let blank = || DepthFrame::new_invalid(W, H, profile.encoding, profile.kind);
            let (mut fast, mut slow) = (blank().expect("frame"), blank().expect("frame"));
            let (mut fo, mut so) = (SensorOutputs::default(), SensorOutputs::default());
            model.measure(&inputs, &mut fast, &mut fo).expect("fast");
            model.measure_reference(&inputs, &mut slow, &mut so).expect("reference");
            prop_assert_eq!(fast, slow);
            prop_assert_eq!(&fo.flags, &so.flags);
            prop_assert_eq!(&fo.amplitude, &so.amplitude);
            prop_assert_eq!(&fo.raw, &so.raw);
            prop_assert!(fo.sigma_m.iter().zip(&so.sigma_m).all(|(a, b)| a.to_bits() == b.to_bits()));
        }
    }
}
