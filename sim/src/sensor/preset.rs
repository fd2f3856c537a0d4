//! Each sensor preset's physics: its radiometry and the invalidation its depth engine does.
//!
//! The table matches on [`Preset`], so a preset added to the camera crate without its
//! physics here does not compile, and a profile that is not a preset is an error rather than
//! another sensor's values. Every value not taken from the named source is marked assumed.

use vts_camera::{MeasurementPrinciple, Preset, SensorProfile};

use super::edge::EdgeFilter;
use super::radiometry::{Illumination, Radiometry};
use crate::SimError;

/// What the simulator needs of a preset besides its profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PresetPhysics {
    /// How much light comes back, and where the emitter shines.
    pub radiometry: Radiometry,
    /// The depth engine's flying-pixel invalidation, if it has one.
    pub edge_filter: Option<EdgeFilter>,
}

/// Reflectance of the dark target data sheets state their range and noise for (15 %:
/// the Azure Kinect's "15 %–95 % reflectivity" operating range).
const DARK_TARGET_ALBEDO: f32 = 0.15;

impl PresetPhysics {
    /// The physics of the preset this profile is named after.
    pub fn for_profile(profile: &SensorProfile) -> Result<Self, SimError> {
        let preset = Preset::from_name(&profile.name).ok_or_else(|| {
            SimError::invalid(
                "sensor.profile",
                profile.name.clone(),
                format!(
                    "a preset ({:?}) or explicit [sensor.radiometry]",
                    Preset::names()
                ),
            )
        })?;
        Ok(Self::of(preset))
    }

    /// The physics of `preset`.
    pub fn of(preset: Preset) -> Self {
        let profile = preset.profile();
        match preset {
            // Values assumed (no data sheet gives electrons), as chosen when the Zcam's
            // behaviour was first matched: saturation of a hand 0.2 m away, dropout of
            // black surfaces at 3 m.
            Preset::Zcam => Self::plain(Radiometry {
                signal_at_1m_e: 24_000.0,
                contrast: 1.0,
                ambient_e: 400.0,
                dark_e: 50.0,
                full_well_e: 120_000.0,
                min_amplitude_e: 300.0,
                falloff_power: 4.0,
                illumination: Illumination::Full,
            }),
            Preset::Cw20 => Self::plain(Radiometry::cw20()),
            // Assumed electrons; the flying-pixel filter is libfreenect2's (its defaults),
            // the open reimplementation of the Kinect v2 depth pipeline.
            Preset::KinectV2 => Self {
                radiometry: Radiometry {
                    signal_at_1m_e: 60_000.0,
                    contrast: 0.5,
                    ambient_e: 500.0,
                    dark_e: 50.0,
                    full_well_e: 600_000.0,
                    min_amplitude_e: 250.0,
                    falloff_power: 4.0,
                    illumination: Illumination::Full,
                },
                edge_filter: Some(EdgeFilter::LIBFREENECT2),
            },
            // σ ≤ 17 mm at the range limit (Azure Kinect DK specification: random error);
            // the hexagon fitted to a real NFOV frame's mask (azure-kinect-mug: corners at
            // x/z = ±0.69, edges at 60°); mixed pixels invalidated as the SDK documents
            // (the filter's thresholds assumed equal to libfreenect2's).
            Preset::AzureKinectNfov => Self::datasheet(
                &profile,
                0.017,
                Illumination::Hexagon { circumradius: 0.69 },
            ),
            // σ 10 mm at the range limit: assumed; no mask (the ADI frame is lit to its
            // corners).
            Preset::Adtf3175 => Self::datasheet(&profile, 0.010, Illumination::Full),
            // σ < 1 mm to 5.5 m (Basler blaze-101 data sheet, temporal noise), taken on an
            // albedo-0.9 target (assumed); below, at the 10 m limit, it is larger.
            Preset::Blaze101 => {
                let mut p = Self::datasheet(&profile, 0.004, Illumination::Full);
                p.radiometry = p.radiometry.solve_signal(fmax(&profile), 5.5, 0.9, 0.001);
                p.radiometry.min_amplitude_e = dark_target_threshold(&p.radiometry, &profile);
                p
            }
        }
    }

    fn plain(radiometry: Radiometry) -> Self {
        Self {
            radiometry,
            edge_filter: None,
        }
    }

    /// A continuous-wave camera from its data sheet: the signal solved so the dark target
    /// at the range limit reads with σ `sigma_at_limit_m` (at the highest frequency), the
    /// amplitude threshold at half that target's amplitude (so it is still reported, and
    /// darker or farther surfaces drop out pixel by pixel), a full well that a white
    /// surface saturates 0.3 m away, the flying-pixel filter on. Background and contrast
    /// assumed as for the Kinect v2.
    fn datasheet(
        profile: &SensorProfile,
        sigma_at_limit_m: f32,
        illumination: Illumination,
    ) -> Self {
        let mut r = Radiometry {
            signal_at_1m_e: 0.0,
            contrast: 0.5,
            ambient_e: 500.0,
            dark_e: 50.0,
            full_well_e: 0.0,
            min_amplitude_e: 0.0,
            falloff_power: 4.0,
            illumination,
        }
        .solve_signal(
            fmax(profile),
            profile.max_range_m,
            DARK_TARGET_ALBEDO,
            sigma_at_limit_m,
        );
        r.min_amplitude_e = dark_target_threshold(&r, profile);
        // Each correlation sample holds about B + a = a·(1/contrast + 1) at the white
        // surface's amplitude.
        r.full_well_e = r.amplitude(0.3, 1.0, 1.0, 1.0) * (1.0 / r.contrast + 1.0);
        Self {
            radiometry: r,
            edge_filter: Some(EdgeFilter::LIBFREENECT2),
        }
    }
}

/// Half the amplitude of the dark target at the range limit, electrons.
fn dark_target_threshold(r: &Radiometry, profile: &SensorProfile) -> f32 {
    0.5 * r.amplitude(profile.max_range_m, DARK_TARGET_ALBEDO, 1.0, 1.0)
}

/// The profile's highest modulation frequency, Hz (20 MHz for a gated profile).
fn fmax(profile: &SensorProfile) -> f64 {
    match &profile.principle {
        MeasurementPrinciple::ContinuousWave { modulation_hz } => {
            modulation_hz.iter().cloned().fold(20.0e6, f64::max)
        }
        MeasurementPrinciple::RangeGated { .. } => 20.0e6,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_has_valid_physics() {
        for p in Preset::ALL {
            let physics = PresetPhysics::of(p);
            let name = p.name();
            physics.radiometry.validate().expect(name);
        }
        let mut own = SensorProfile::zcam();
        own.name = "my-camera".into();
        let err = PresetPhysics::for_profile(&own)
            .expect_err("not a preset")
            .to_string();
        assert!(
            err.contains("my-camera") && err.contains("sensor.profile"),
            "{err}"
        );
    }

    #[test]
    fn the_azure_kinect_preset_meets_its_noise_specification() {
        let p = SensorProfile::azure_kinect_nfov();
        let r = PresetPhysics::of(Preset::AzureKinectNfov).radiometry;
        let a = r.amplitude(3.86, DARK_TARGET_ALBEDO, 1.0, 1.0);
        let sigma = super::super::cw::lange_constant(fmax(&p))
            * r.background(a, DARK_TARGET_ALBEDO).sqrt()
            / a;
        assert!((sigma - 0.017).abs() < 1e-4, "{sigma}");
    }
}
