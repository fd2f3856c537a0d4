//! The depth frame: samples as the sensor delivers them, and the one conversion to metres.
//!
//! Two encodings exist, as on real hardware:
//! - [`DepthEncoding::Codes8`]: 8-bit codes over a depth window, Zcam style. Nearer is
//!   brighter: code 255 is the window's near edge, code 1 its far edge, and 0 means no
//!   return or outside the window. Between them the scale is linear in distance, one step
//!   being `(far − near) / 254` (9.06 mm for the Zcam's 0.7–3.0 m).
//! - [`DepthEncoding::Unit16`]: 16-bit integers in a unit (1 mm, 0.125 mm, 1/5000 m as in
//!   the TUM format, …); 0 means invalid.
//!
//! [`DepthEncoding::decode`] is the only place a sample becomes metres; [`DepthEncoding::encode`]
//! is its inverse (rounding to the nearest step).

use serde::{Deserialize, Serialize};

use crate::CameraError;

/// Whether a sample is the radial distance `|P|` or the z coordinate of the point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DepthKind {
    /// Distance from the optical centre along the viewing ray (what TOF measures).
    Radial,
    /// The z coordinate in the camera frame (what most depth images store).
    Z,
}

/// The depth window of 8-bit codes, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepthWindow {
    /// Distance that maps to code 255.
    pub near_m: f32,
    /// Distance that maps to code 1.
    pub far_m: f32,
}

impl DepthWindow {
    /// A window, checked: `0 ≤ near < far`, both finite.
    pub fn new(near_m: f32, far_m: f32) -> Result<Self, CameraError> {
        if !(near_m.is_finite() && far_m.is_finite() && near_m >= 0.0 && near_m < far_m) {
            return Err(CameraError::Invalid {
                what: "depth window",
                message: format!("near {near_m} m, far {far_m} m; expected 0 <= near < far"),
            });
        }
        Ok(Self { near_m, far_m })
    }

    /// One code step, metres.
    pub fn step_m(&self) -> f32 {
        (self.far_m - self.near_m) / 254.0
    }
}

/// How raw samples map to metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum DepthEncoding {
    /// 8-bit codes over a window: 255 = near, 1 = far, 0 = none.
    Codes8 {
        /// The window.
        window: DepthWindow,
    },
    /// 16-bit samples in `unit_m` metres each; 0 = invalid.
    Unit16 {
        /// Metres per count (0.001 for mm, 0.000125, 0.0002 for TUM's 1/5000).
        unit_m: f64,
    },
}

impl DepthEncoding {
    /// The metric value of a raw sample, or `None` for "no measurement" (raw 0).
    #[inline]
    pub fn decode(&self, raw: u16) -> Option<f32> {
        if raw == 0 {
            return None;
        }
        match *self {
            DepthEncoding::Codes8 { window } => {
                let code = raw.min(255) as f32;
                Some(window.near_m + (255.0 - code) * window.step_m())
            }
            DepthEncoding::Unit16 { unit_m } => Some((raw as f64 * unit_m) as f32),
        }
    }

    /// The raw sample for a distance in metres, rounded to the nearest step; 0 when the
    /// distance is not finite or falls outside what the encoding can represent (outside
    /// the window for codes, above 65535 units or non-positive for 16-bit).
    #[inline]
    pub fn encode(&self, metres: f32) -> u16 {
        if !metres.is_finite() {
            return 0;
        }
        match *self {
            DepthEncoding::Codes8 { window } => {
                if metres < window.near_m || metres > window.far_m {
                    return 0;
                }
                // Non-negative here, so adding ½ and truncating rounds to nearest (ties up)
                // without a libm call.
                let steps = ((metres - window.near_m) / window.step_m() + 0.5) as i32;
                (255 - steps).clamp(1, 255) as u16
            }
            DepthEncoding::Unit16 { unit_m } => {
                let x = metres as f64 / unit_m;
                if !(0.5..65535.5).contains(&x) {
                    return 0;
                }
                (x + 0.5) as u16
            }
        }
    }

    /// Half the quantisation step at `metres`: the largest round-trip error.
    pub fn half_step_m(&self) -> f32 {
        match *self {
            DepthEncoding::Codes8 { window } => window.step_m() / 2.0,
            DepthEncoding::Unit16 { unit_m } => (unit_m / 2.0) as f32,
        }
    }

    /// Checks the encoding's own parameters.
    pub fn validate(&self) -> Result<(), CameraError> {
        match *self {
            DepthEncoding::Codes8 { window } => {
                DepthWindow::new(window.near_m, window.far_m).map(|_| ())
            }
            DepthEncoding::Unit16 { unit_m } => {
                if unit_m.is_finite() && unit_m > 0.0 {
                    Ok(())
                } else {
                    Err(CameraError::Invalid {
                        what: "depth unit",
                        message: format!("{unit_m} m per count; expected a positive number"),
                    })
                }
            }
        }
    }
}

/// The raw sample buffer, row-major, `width × height` long.
#[derive(Debug, Clone, PartialEq)]
pub enum DepthSamples {
    /// 8-bit window codes.
    Codes8(Vec<u8>),
    /// 16-bit unit samples.
    Unit16(Vec<u16>),
}

impl DepthSamples {
    fn len(&self) -> usize {
        match self {
            DepthSamples::Codes8(v) => v.len(),
            DepthSamples::Unit16(v) => v.len(),
        }
    }
}

/// One depth image as the sensor delivers it.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthFrame {
    width: u32,
    height: u32,
    /// Frame number in its stream, from 0.
    pub sequence: u64,
    /// Capture time, seconds from the start of the stream.
    pub timestamp_s: f64,
    kind: DepthKind,
    encoding: DepthEncoding,
    samples: DepthSamples,
    amplitude: Option<Vec<u16>>,
}

impl DepthFrame {
    /// A frame of "no measurement" samples, in the buffer type the encoding needs.
    pub fn new_invalid(
        width: u32,
        height: u32,
        encoding: DepthEncoding,
        kind: DepthKind,
    ) -> Result<Self, CameraError> {
        encoding.validate()?;
        let n = (width as usize) * (height as usize);
        let samples = match encoding {
            DepthEncoding::Codes8 { .. } => DepthSamples::Codes8(vec![0; n]),
            DepthEncoding::Unit16 { .. } => DepthSamples::Unit16(vec![0; n]),
        };
        Self::from_samples(width, height, encoding, kind, samples)
    }

    /// A frame from existing samples; checks that their type matches the encoding and that
    /// there are exactly `width × height` of them.
    pub fn from_samples(
        width: u32,
        height: u32,
        encoding: DepthEncoding,
        kind: DepthKind,
        samples: DepthSamples,
    ) -> Result<Self, CameraError> {
        encoding.validate()?;
        let n = (width as usize) * (height as usize);
        if width == 0 || height == 0 {
            return Err(CameraError::Samples {
                context: "DepthFrame".into(),
                message: format!("size {width}x{height}; expected both dimensions > 0"),
            });
        }
        if samples.len() != n {
            return Err(CameraError::Samples {
                context: "DepthFrame".into(),
                message: format!(
                    "{} samples for {width}x{height}; expected {n}",
                    samples.len()
                ),
            });
        }
        let matches = matches!(
            (&encoding, &samples),
            (DepthEncoding::Codes8 { .. }, DepthSamples::Codes8(_))
                | (DepthEncoding::Unit16 { .. }, DepthSamples::Unit16(_))
        );
        if !matches {
            return Err(CameraError::Samples {
                context: "DepthFrame".into(),
                message: format!("sample buffer type does not match encoding {encoding:?}"),
            });
        }
        Ok(Self {
            width,
            height,
            sequence: 0,
            timestamp_s: 0.0,
            kind,
            encoding,
            samples,
            amplitude: None,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }
    /// Radial distance or z.
    pub fn kind(&self) -> DepthKind {
        self.kind
    }
    /// How raw samples map to metres.
    pub fn encoding(&self) -> DepthEncoding {
        self.encoding
    }
    /// The raw samples, row-major.
    pub fn samples(&self) -> &DepthSamples {
        &self.samples
    }
    /// The raw samples for in-place writing (the length and type stay fixed).
    pub fn samples_mut(&mut self) -> &mut DepthSamples {
        &mut self.samples
    }
    /// The raw sample at `(x, y)` widened to u16; `None` outside the frame.
    #[inline]
    pub fn raw(&self, x: u32, y: u32) -> Option<u16> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = y as usize * self.width as usize + x as usize;
        Some(match &self.samples {
            DepthSamples::Codes8(v) => v[i] as u16,
            DepthSamples::Unit16(v) => v[i],
        })
    }
    /// The sample at `(x, y)` in metres (radial or z as [`DepthFrame::kind`] says); `None`
    /// for no measurement or outside the frame.
    #[inline]
    pub fn metres(&self, x: u32, y: u32) -> Option<f32> {
        self.raw(x, y).and_then(|r| self.encoding.decode(r))
    }
    /// The amplitude (IR) image, if the source provides one (arbitrary linear units).
    pub fn amplitude(&self) -> Option<&[u16]> {
        self.amplitude.as_deref()
    }
    /// Attaches an amplitude image; it must have `width × height` samples.
    pub fn set_amplitude(&mut self, amplitude: Option<Vec<u16>>) -> Result<(), CameraError> {
        if let Some(a) = &amplitude {
            let n = self.width as usize * self.height as usize;
            if a.len() != n {
                return Err(CameraError::Samples {
                    context: "DepthFrame::set_amplitude".into(),
                    message: format!("{} samples; expected {n}", a.len()),
                });
            }
        }
        self.amplitude = amplitude;
        Ok(())
    }
    /// Copies `src` into the frame's amplitude image, reusing its buffer when it has one;
    /// `src` must have `width × height` samples.
    pub fn fill_amplitude(&mut self, src: &[u16]) -> Result<(), CameraError> {
        let n = self.width as usize * self.height as usize;
        if src.len() != n {
            return Err(CameraError::Samples {
                context: "DepthFrame::fill_amplitude".into(),
                message: format!("{} samples; expected {n}", src.len()),
            });
        }
        match &mut self.amplitude {
            Some(a) => a.copy_from_slice(src),
            None => self.amplitude = Some(src.to_vec()),
        }
        Ok(())
    }

    /// Number of samples that hold a measurement.
    pub fn valid_count(&self) -> usize {
        match &self.samples {
            DepthSamples::Codes8(v) => v.iter().filter(|&&c| c != 0).count(),
            DepthSamples::Unit16(v) => v.iter().filter(|&&c| c != 0).count(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const ZCAM: DepthEncoding = DepthEncoding::Codes8 {
        window: DepthWindow {
            near_m: 0.7,
            far_m: 3.0,
        },
    };

    #[test]
    fn codes_are_nearer_brighter() {
        assert_eq!(ZCAM.encode(0.7), 255);
        assert_eq!(ZCAM.encode(3.0), 1);
        assert_eq!(ZCAM.encode(0.69), 0);
        assert_eq!(ZCAM.encode(3.01), 0);
        assert_eq!(ZCAM.decode(0), None);
        assert!(ZCAM.encode(1.0) > ZCAM.encode(2.0));
        assert!((ZCAM.half_step_m() - 0.004_527_6).abs() < 1e-6);
    }

    proptest! {
        #[test]
        fn codes_round_trip_within_half_a_step(d in 0.7f32..=3.0) {
            let c = ZCAM.encode(d);
            prop_assert!(c >= 1);
            let back = ZCAM.decode(c).expect("valid");
            prop_assert!((back - d).abs() <= ZCAM.half_step_m() + 1e-6, "{d} -> {c} -> {back}");
        }

        #[test]
        fn unit16_round_trips_within_half_a_unit(d in 0.01f32..8.0, unit in prop_oneof![Just(0.001f64), Just(0.000125), Just(0.0002)]) {
            let e = DepthEncoding::Unit16 { unit_m: unit };
            let r = e.encode(d);
            if (d as f64 / unit) <= 65535.0 {
                let back = e.decode(r).expect("valid");
                prop_assert!(((back - d).abs() as f64) <= unit / 2.0 + 1e-6);
            } else {
                prop_assert_eq!(r, 0);
            }
        }
    }

    #[test]
    fn mismatched_buffers_are_errors() {
        assert!(DepthFrame::from_samples(
            2,
            2,
            ZCAM,
            DepthKind::Radial,
            DepthSamples::Unit16(vec![0; 4])
        )
        .is_err());
        assert!(DepthFrame::from_samples(
            2,
            2,
            ZCAM,
            DepthKind::Radial,
            DepthSamples::Codes8(vec![0; 5])
        )
        .is_err());
        assert!(DepthWindow::new(3.0, 0.7).is_err());
        let f = DepthFrame::from_samples(
            2,
            1,
            ZCAM,
            DepthKind::Radial,
            DepthSamples::Codes8(vec![255, 0]),
        )
        .expect("ok");
        assert_eq!(f.metres(0, 0), Some(0.7));
        assert_eq!(f.metres(1, 0), None);
        assert_eq!(f.metres(2, 0), None);
        assert_eq!(f.valid_count(), 1);
    }
}
