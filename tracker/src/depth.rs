//! Decoding: raw samples (8-bit window codes or 16-bit units, radial or z) into z in mm.
//!
//! The result is [`DepthImage`]: z along the optical axis in whole millimetres, 0 where the
//! sensor reported nothing, values above [`MAX_DEPTH_MM`] clamped to it. Each sample goes
//! through the same arithmetic as [`vts_camera::DepthEncoding::decode`] (a proptest holds
//! the two together), then times the pixel's `Z/|P|` for radial samples.

use vts_camera::{DepthEncoding, DepthFrame, DepthKind, DepthSamples};

use crate::geometry::PixelRays;
use crate::image::{DepthImage, MAX_DEPTH_MM};

/// Decoder scratch: the 8-bit code table of the current encoding.
#[derive(Debug, Clone, Default)]
pub struct Decoder {
    table_for: Option<DepthEncoding>,
    /// Millimetres per 8-bit code (index 0 unused: no measurement).
    code_mm: Vec<f32>,
}

#[inline]
fn to_mm(v: f32) -> u16 {
    // Non-negative inputs: +0.5 and truncation round to nearest without a libm call.
    (v + 0.5).min(MAX_DEPTH_MM as f32) as u16
}

/// A 16-bit sample's millimetres: 0 stays "no measurement", and a sample under half a
/// millimetre still counts as one (1 mm).
#[inline]
fn unit_mm(raw: u16, mm: f32) -> u16 {
    if raw == 0 {
        0
    } else {
        to_mm(mm).max(1)
    }
}

impl Decoder {
    /// Decodes `frame` into `out` (resized to the frame). `rays` must be prepared for the
    /// frame's size; it is read only for radial samples.
    pub fn decode(&mut self, frame: &DepthFrame, rays: &PixelRays, out: &mut DepthImage) {
        let (w, h) = (frame.width() as usize, frame.height() as usize);
        out.resize(w, h);
        let enc = frame.encoding();
        let radial = frame.kind() == DepthKind::Radial;
        let factors = rays.z_per_radial();
        let factor_ok = factors.len() == w * h;
        let dst = out.data_mut();
        match (frame.samples(), enc) {
            (DepthSamples::Codes8(src), DepthEncoding::Codes8 { .. }) => {
                if self.table_for != Some(enc) {
                    self.code_mm.clear();
                    self.code_mm
                        .extend((0..=255u16).map(|c| enc.decode(c).map_or(0.0, |m| m * 1000.0)));
                    self.table_for = Some(enc);
                }
                let table = &self.code_mm;
                if radial && factor_ok {
                    for ((d, &c), &f) in dst.iter_mut().zip(src).zip(factors) {
                        *d = to_mm(table[c as usize] * f);
                    }
                } else {
                    for (d, &c) in dst.iter_mut().zip(src) {
                        *d = to_mm(table[c as usize]);
                    }
                }
            }
            (DepthSamples::Unit16(src), DepthEncoding::Unit16 { unit_m }) => {
                let k = (unit_m * 1000.0) as f32;
                if radial && factor_ok {
                    for ((d, &r), &f) in dst.iter_mut().zip(src).zip(factors) {
                        *d = unit_mm(r, r as f32 * k * f);
                    }
                } else {
                    for (d, &r) in dst.iter_mut().zip(src) {
                        *d = unit_mm(r, r as f32 * k);
                    }
                }
            }
            // A frame's buffer always matches its encoding (the camera crate checks it).
            _ => dst.fill(0),
        }
    }
}
