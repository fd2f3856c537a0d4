//! Sensor profiles: the presets a scenario names, with where each value comes from.
//!
//! Each preset's [`SensorProfile::provenance`] lists its values and marks each one as
//! taken from a named source or *assumed*. The sensor-physics parameters (emitter power,
//! full well, noise) arrive with the physics model; what is here is what the frame contract
//! needs: geometry, rate, encoding, range and measuring principle.

use serde::{Deserialize, Serialize};

use crate::{CameraError, DepthEncoding, DepthKind, DepthWindow, Intrinsics};

/// How the sensor measures distance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum MeasurementPrinciple {
    /// A light pulse and two gates; depth from the gated / total charge ratio (3DV Zcam).
    RangeGated {
        /// Duration of the light pulse, nanoseconds.
        pulse_ns: f32,
    },
    /// Amplitude-modulated continuous wave, four-phase demodulation.
    ContinuousWave {
        /// Modulation frequencies, Hz (more than one for multi-frequency unwrapping).
        modulation_hz: Vec<f64>,
    },
}

/// Everything about a sensor that the frame contract and the simulator's geometry need.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorProfile {
    /// Preset name (`zcam`, `cw20`, `kinect-v2`) or a user's own.
    pub name: String,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Frame rate, frames per second.
    pub fps: f32,
    /// Lens intrinsics at this resolution.
    pub intrinsics: Intrinsics,
    /// What a sample holds: radial distance or z.
    pub kind: DepthKind,
    /// How samples are encoded.
    pub encoding: DepthEncoding,
    /// Measuring principle.
    pub principle: MeasurementPrinciple,
    /// Nearest distance the sensor reports, metres.
    pub min_range_m: f32,
    /// Farthest distance the sensor reports, metres.
    pub max_range_m: f32,
    /// Where each value comes from; "assumed" where no source gave it.
    pub provenance: Vec<String>,
}

/// Speed of light in vacuum, m/s.
pub const SPEED_OF_LIGHT: f64 = 299_792_458.0;

impl SensorProfile {
    /// The preset names [`SensorProfile::preset`] knows.
    pub const PRESETS: [&'static str; 3] = ["zcam", "cw20", "kinect-v2"];

    /// A preset by name; the error lists the names that exist.
    pub fn preset(name: &str) -> Result<Self, CameraError> {
        match name {
            "zcam" => Ok(Self::zcam()),
            "cw20" => Ok(Self::cw20()),
            "kinect-v2" => Ok(Self::kinect_v2()),
            other => Err(CameraError::Invalid {
                what: "sensor profile",
                message: format!(
                    "unknown preset `{other}`; expected one of {:?}",
                    Self::PRESETS
                ),
            }),
        }
    }

    /// The 3DV Systems Zcam of Ahn et al. (2009): 320×240, 30 Hz, range-gated, 8-bit depth
    /// over a 0.7–3.0 m window, nearer brighter.
    pub fn zcam() -> Self {
        Self {
            name: "zcam".into(),
            width: 320,
            height: 240,
            fps: 30.0,
            intrinsics: Intrinsics::from_hfov(320, 240, 44.0),
            kind: DepthKind::Radial,
            encoding: DepthEncoding::Codes8 {
                window: DepthWindow {
                    near_m: 0.7,
                    far_m: 3.0,
                },
            },
            principle: MeasurementPrinciple::RangeGated { pulse_ns: 20.0 },
            min_range_m: 0.7,
            max_range_m: 3.0,
            provenance: vec![
                "320x240, 30 Hz, 8-bit depth, 0.7-3.0 m window: Ahn et al. 2009, sec. 2 (3DV Zcam)"
                    .into(),
                "range-gated (shuttered pulse) principle: Iddan & Yahav 2001, 3DV Systems".into(),
                "horizontal field of view 44 deg, centred principal point, no distortion: assumed"
                    .into(),
                "samples are radial distance: assumed (time of flight measures path length)".into(),
                "pulse 20 ns: assumed (covers the 3 m window: 2 x 3 m / c = 20 ns)".into(),
            ],
        }
    }

    /// A 20 MHz continuous-wave camera modelled on the MESA SwissRanger SR4000 geometry:
    /// 176×144, unambiguous range c/2f = 7.49 m, 16-bit samples in 0.125 mm (65 535 counts reach 8.19 m, past the 7.49 m wrap).
    pub fn cw20() -> Self {
        let f = 20.0e6;
        Self {
            name: "cw20".into(),
            width: 176,
            height: 144,
            fps: 30.0,
            intrinsics: Intrinsics::from_hfov(176, 144, 43.6),
            kind: DepthKind::Radial,
            encoding: DepthEncoding::Unit16 { unit_m: 0.000125 },
            principle: MeasurementPrinciple::ContinuousWave {
                modulation_hz: vec![f],
            },
            min_range_m: 0.1,
            max_range_m: (SPEED_OF_LIGHT / (2.0 * f)) as f32,
            provenance: vec![
                "176x144 pixels, 43.6 deg horizontal field of view, 4 mm repeatability (1 sigma) at its reference conditions: MESA Imaging SR4000 data sheet".into(),
                "20 MHz modulation (unambiguous range 7.49 m): as for the SR3000 and the SR4000's long-range variants; chosen for this profile".into(),
                "30 Hz, 0.125 mm unit, radial samples, 0.1 m minimum range, square pixels, no distortion: assumed".into(),
            ],
        }
    }

    /// Microsoft Kinect v2 (Kinect for Xbox One): 512×424 z depth in millimetres,
    /// 0.5–4.5 m, multi-frequency continuous wave.
    pub fn kinect_v2() -> Self {
        Self {
            name: "kinect-v2".into(),
            width: 512,
            height: 424,
            fps: 30.0,
            intrinsics: Intrinsics {
                fx: 365.5,
                fy: 365.5,
                cx: 255.5,
                cy: 211.5,
                distortion: Default::default(),
            },
            kind: DepthKind::Z,
            encoding: DepthEncoding::Unit16 { unit_m: 0.001 },
            principle: MeasurementPrinciple::ContinuousWave {
                modulation_hz: vec![16.0e6, 80.0e6, 120.0e6],
            },
            min_range_m: 0.5,
            max_range_m: 4.5,
            provenance: vec![
                "512x424, 30 Hz, 0.5-4.5 m, 16-bit mm z depth: Microsoft Kinect for Windows v2 specifications".into(),
                "modulation 16 / 80 / 120 MHz: Sell & O'Connor 2014, IEEE Micro 34(2)".into(),
                "fx = fy = 365.5 px: typical factory calibration as reported by libfreenect2 users; assumed".into(),
                "centred principal point, no distortion: assumed".into(),
            ],
        }
    }

    /// Unambiguous range of the lowest modulation frequency (c / 2f), metres; `None` for
    /// range-gated sensors.
    pub fn unambiguous_range_m(&self) -> Option<f32> {
        match &self.principle {
            MeasurementPrinciple::ContinuousWave { modulation_hz } => modulation_hz
                .iter()
                .cloned()
                .fold(None, |m: Option<f64>, f| Some(m.map_or(f, |m| m.min(f))))
                .map(|f| (SPEED_OF_LIGHT / (2.0 * f)) as f32),
            MeasurementPrinciple::RangeGated { .. } => None,
        }
    }

    /// Checks the profile's values: positive size and rate, valid encoding and intrinsics,
    /// `0 ≤ min_range < max_range`.
    pub fn validate(&self) -> Result<(), CameraError> {
        let bad = |message: String| {
            Err(CameraError::Invalid {
                what: "sensor profile",
                message,
            })
        };
        if self.width == 0 || self.height == 0 {
            return bad(format!(
                "{}: size {}x{}; expected both > 0",
                self.name, self.width, self.height
            ));
        }
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return bad(format!("{}: fps {}; expected > 0", self.name, self.fps));
        }
        let k = &self.intrinsics;
        if !(k.fx > 0.0 && k.fy > 0.0 && k.cx.is_finite() && k.cy.is_finite()) {
            return bad(format!(
                "{}: intrinsics {k:?}; expected fx, fy > 0",
                self.name
            ));
        }
        if !(self.min_range_m >= 0.0 && self.min_range_m < self.max_range_m) {
            return bad(format!(
                "{}: range {}-{} m; expected 0 <= min < max",
                self.name, self.min_range_m, self.max_range_m
            ));
        }
        self.encoding.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid_and_named() {
        for name in SensorProfile::PRESETS {
            let p = SensorProfile::preset(name).expect("preset");
            assert_eq!(p.name, name);
            p.validate().expect("valid");
            assert!(!p.provenance.is_empty());
        }
        let err = SensorProfile::preset("zcom")
            .expect_err("unknown")
            .to_string();
        assert!(err.contains("zcom") && err.contains("kinect-v2"), "{err}");
    }

    #[test]
    fn cw20_wraps_at_c_over_2f() {
        let r = SensorProfile::cw20().unambiguous_range_m().expect("cw");
        assert!((r - 7.4948).abs() < 1e-3, "{r}");
        assert!(SensorProfile::zcam().unambiguous_range_m().is_none());
    }
}
