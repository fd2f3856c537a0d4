//! How much light comes back: the amplitude and background of each sample.
//!
//! A sample of a surface at radial distance `r` (m) with reflectance `albedo`, seen at
//! incidence angle θ (between the surface normal and the ray) on a ray at angle α off the
//! optical axis, returns
//!
//! ```text
//! a = signal_at_1m_e · albedo · cos θ / r² · cos^n α          (electrons)
//! B = a / contrast + ambient_e · albedo + dark_e               (electrons per sample)
//! ```
//!
//! `a` is the modulated amplitude (continuous wave) or the pulse's charge (gated), `B` the
//! level each correlation sample or gate sits on (the reflected light's unmodulated part,
//! ambient light, dark current); `cos^n α` folds the emitter's falloff and the lens's
//! vignetting together. Shot noise is Poisson, drawn as Gaussian with variance equal to
//! the mean (all levels here are hundreds of electrons or more).
//!
//! The presets' values are assumed (no data sheet gives electrons), chosen so each sensor
//! shows its documented behaviour: the `cw20` profile's 4 mm repeatability at 2 m on a
//! surface of albedo 0.9, saturation of a hand 0.2 m away, dropout of a black surface
//! (albedo 0.02) at 3 m.

use serde::{Deserialize, Serialize};
use vts_camera::SensorProfile;

use crate::SimError;

/// Radiometric parameters of a sensor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Radiometry {
    /// Amplitude returned by an albedo-1 surface facing the camera 1 m away on the axis,
    /// electrons.
    pub signal_at_1m_e: f32,
    /// Modulation contrast of the reflected light (amplitude / unmodulated part), 0–1.
    pub contrast: f32,
    /// Ambient light per sample from an albedo-1 surface, electrons.
    pub ambient_e: f32,
    /// Dark current per sample, electrons.
    pub dark_e: f32,
    /// Full well of a sample, electrons; above it the pixel saturates.
    pub full_well_e: f32,
    /// Below this amplitude the pixel reports nothing, electrons.
    pub min_amplitude_e: f32,
    /// Exponent n of the off-axis falloff cos^n α.
    pub falloff_power: f32,
}

/// The reference conditions of the `cw20` profile's 4 mm repeatability.
pub const CW20_REFERENCE: (f32, f32, f32) = (2.0, 0.9, 0.004); // (distance m, albedo, sigma m)

impl Radiometry {
    /// The radiometry preset for a sensor profile (by its name); unknown names get the
    /// `cw20` values.
    pub fn for_profile(profile: &SensorProfile) -> Self {
        match profile.name.as_str() {
            "zcam" => Self {
                signal_at_1m_e: 24_000.0,
                contrast: 1.0,
                ambient_e: 400.0,
                dark_e: 50.0,
                full_well_e: 120_000.0,
                min_amplitude_e: 300.0,
                falloff_power: 4.0,
            },
            "kinect-v2" => Self {
                signal_at_1m_e: 60_000.0,
                contrast: 0.5,
                ambient_e: 500.0,
                dark_e: 50.0,
                full_well_e: 600_000.0,
                min_amplitude_e: 250.0,
                falloff_power: 4.0,
            },
            _ => Self::cw20(),
        }
    }

    /// The `cw20` preset: the signal is solved from the 4 mm repeatability at 2 m, albedo
    /// 0.9 (σ = c/(4√2·π·f) · √B / a at 20 MHz).
    pub fn cw20() -> Self {
        let mut r = Self {
            signal_at_1m_e: 0.0,
            contrast: 0.5,
            ambient_e: 300.0,
            dark_e: 50.0,
            full_well_e: 1_000_000.0,
            min_amplitude_e: 1_000.0,
            falloff_power: 4.0,
        };
        let (d, albedo, sigma) = CW20_REFERENCE;
        let k = crate::sensor::cw::lange_constant(20.0e6);
        // σ·a = k·√(a/contrast + e) ⇒ σ²a² − (k²/contrast)·a − k²·e = 0.
        let e = r.ambient_e * albedo + r.dark_e;
        let (qa, qb, qc) = (sigma * sigma, -k * k / r.contrast, -k * k * e);
        let a = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        r.signal_at_1m_e = a * d * d / albedo;
        r
    }

    /// Checks that every value is finite and in range.
    pub fn validate(&self) -> Result<(), SimError> {
        let ok = self.signal_at_1m_e > 0.0
            && self.contrast > 0.0
            && self.contrast <= 1.0
            && self.ambient_e >= 0.0
            && self.dark_e >= 0.0
            && self.full_well_e > 0.0
            && self.min_amplitude_e >= 0.0
            && self.falloff_power >= 0.0
            && [
                self.signal_at_1m_e,
                self.ambient_e,
                self.dark_e,
                self.full_well_e,
                self.min_amplitude_e,
                self.falloff_power,
            ]
            .iter()
            .all(|v| v.is_finite());
        if ok {
            Ok(())
        } else {
            Err(SimError::invalid(
                "sensor.radiometry",
                format!("{self:?}"),
                "positive finite values and 0 < contrast <= 1",
            ))
        }
    }

    /// Amplitude `a` (electrons) of a return; `falloff` is `cos^n α` of its ray.
    #[inline]
    pub fn amplitude(&self, distance_m: f32, albedo: f32, cos_incidence: f32, falloff: f32) -> f32 {
        let r2 = (distance_m * distance_m).max(1e-6);
        self.signal_at_1m_e * albedo * cos_incidence.max(0.0) / r2 * falloff
    }

    /// Background level `B` (electrons per sample) under an amplitude `a` from a surface of
    /// reflectance `albedo`.
    #[inline]
    pub fn background(&self, amplitude_e: f32, albedo: f32) -> f32 {
        amplitude_e / self.contrast + self.ambient_e * albedo + self.dark_e
    }
}
