//! Sensor models: turn the ray-cast geometry into the samples a camera reports.
//!
//! [`SensorModel`] is chosen once per frame (an enum, so there is no dynamic dispatch per
//! pixel). The [`SensorModel::Ideal`] model reports the exact distance of each pixel's
//! first sample, as radial distance or z as the profile says, quantised by the profile's
//! encoding, and nothing outside the profile's range. The physical models (continuous
//! wave, range-gated, mixed pixels, noise) fill the same interface.

use vts_camera::{DepthFrame, DepthKind, DepthSamples, SensorProfile};

use crate::raycast::{Hit, RayGrid};
use crate::SimError;

/// How samples are measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SensorModel {
    /// Exact distance, quantised.
    #[default]
    Ideal,
}

impl SensorModel {
    /// Fills `frame`'s samples from `hits` (one per ray of `grid`). The frame must have the
    /// grid's size and the profile's encoding.
    pub fn measure(
        &self,
        profile: &SensorProfile,
        grid: &RayGrid,
        hits: &[Option<Hit>],
        frame: &mut DepthFrame,
    ) -> Result<(), SimError> {
        if (frame.width(), frame.height()) != (grid.width(), grid.height())
            || hits.len() != grid.len()
        {
            return Err(SimError::Invalid(format!(
                "frame {}x{} with {} hits for a {}x{} ray grid",
                frame.width(),
                frame.height(),
                hits.len(),
                grid.width(),
                grid.height()
            )));
        }
        match self {
            SensorModel::Ideal => measure_ideal(profile, grid, hits, frame),
        }
        Ok(())
    }
}

fn measure_ideal(
    profile: &SensorProfile,
    grid: &RayGrid,
    hits: &[Option<Hit>],
    frame: &mut DepthFrame,
) {
    let spp = grid.samples_per_pixel();
    let enc = profile.encoding;
    let (lo, hi) = (profile.min_range_m, profile.max_range_m);
    let value = |i: usize| -> u16 {
        let ray = i * spp;
        match hits[ray] {
            Some(h) if h.distance >= lo && h.distance <= hi => {
                let d = match profile.kind {
                    DepthKind::Radial => h.distance,
                    DepthKind::Z => h.distance * grid.dir(ray).z,
                };
                enc.encode(d)
            }
            _ => 0,
        }
    };
    match frame.samples_mut() {
        DepthSamples::Codes8(v) => v
            .iter_mut()
            .enumerate()
            .for_each(|(i, s)| *s = value(i) as u8),
        DepthSamples::Unit16(v) => v.iter_mut().enumerate().for_each(|(i, s)| *s = value(i)),
    }
}
