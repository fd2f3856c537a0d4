//! Decoding: raw samples (8-bit window codes or 16-bit units, radial or z) into z in mm.
//!
//! The result is [`DepthImage`]: z along the optical axis in whole millimetres, 0 where the
//! sensor reported nothing, values above [`MAX_DEPTH_MM`] clamped to it. Each sample goes
//! through the same arithmetic as [`vts_camera::DepthEncoding::decode`] (a proptest holds
//! the two together), then times the pixel's `Z/|P|` for radial samples.

use vts_camera::{DepthEncoding, DepthFrame, DepthKind, DepthSamples};

use crate::geometry::PixelRays;
use crate::image::{DepthImage, MAX_DEPTH_MM};

/// The decoder (no state: the frame says everything needed).
#[derive(Debug, Clone, Copy, Default)]
pub struct Decoder;

#[inline]
fn to_mm(v: f32) -> u16 {
    // +0.5 and truncation round to nearest without a libm call (inputs are non-negative).
    let c = (v + 0.5).min(MAX_DEPTH_MM as f32).max(0.0);
    // SAFETY: `min` / `max` return a number in 0..=32767 (a NaN input yields 0.0, as f32's
    // min/max return the non-NaN operand), so the truncation is in range; the unchecked
    // cast is what lets the loop vectorise (cvttps2dq instead of saturating scalar code).
    unsafe { c.to_int_unchecked::<i32>() as u16 }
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

/// An 8-bit code's millimetres times `f`: the arithmetic of
/// [`vts_camera::DepthEncoding::decode`], in the same order, so the bits agree.
#[inline(always)]
fn code_mm(code: u8, near_m: f32, step_m: f32, f: f32) -> u16 {
    let m = near_m + (255.0 - code as f32) * step_m;
    let mm = to_mm(m * 1000.0 * f);
    if code == 0 {
        0
    } else {
        mm
    }
}

#[inline(always)]
fn decode_into(frame: &DepthFrame, factors: Option<&[f32]>, dst: &mut [u16]) {
    match (frame.samples(), frame.encoding()) {
        (DepthSamples::Codes8(src), DepthEncoding::Codes8 { window }) => {
            let (near, step) = (window.near_m, window.step_m());
            match factors {
                Some(fs) => {
                    for ((d, &c), &f) in dst.iter_mut().zip(src).zip(fs) {
                        *d = code_mm(c, near, step, f);
                    }
                }
                None => {
                    for (d, &c) in dst.iter_mut().zip(src) {
                        *d = code_mm(c, near, step, 1.0);
                    }
                }
            }
        }
        (DepthSamples::Unit16(src), DepthEncoding::Unit16 { unit_m }) => {
            let k = (unit_m * 1000.0) as f32;
            match factors {
                Some(fs) => {
                    for ((d, &r), &f) in dst.iter_mut().zip(src).zip(fs) {
                        *d = unit_mm(r, r as f32 * k * f);
                    }
                }
                None => {
                    for (d, &r) in dst.iter_mut().zip(src) {
                        *d = unit_mm(r, r as f32 * k);
                    }
                }
            }
        }
        // A frame's buffer always matches its encoding (the camera crate checks it).
        _ => dst.fill(0),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn decode_into_avx2(frame: &DepthFrame, factors: Option<&[f32]>, dst: &mut [u16]) {
    decode_into(frame, factors, dst)
}

impl Decoder {
    /// Decodes `frame` into `out` (resized to the frame). `rays` must be prepared for the
    /// frame's size; it is read only for radial samples.
    pub fn decode(&mut self, frame: &DepthFrame, rays: &PixelRays, out: &mut DepthImage) {
        let (w, h) = (frame.width() as usize, frame.height() as usize);
        out.resize(w, h);
        let factors = rays.z_per_radial();
        let factors =
            (frame.kind() == DepthKind::Radial && factors.len() == w * h).then_some(factors);
        #[cfg(target_arch = "x86_64")]
        if crate::simd::avx2() {
            // SAFETY: the CPU supports AVX2 (checked at run time just above).
            unsafe { decode_into_avx2(frame, factors, out.data_mut()) };
            return;
        }
        decode_into(frame, factors, out.data_mut())
    }
}
