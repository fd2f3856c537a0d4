//! The ideal sensor: the exact distance of the pixel's first ray, quantised.

use vts_camera::SensorProfile;

use super::{encode_distance, flags, PixelRays, PixelResult};

pub(super) fn measure_pixel(profile: &SensorProfile, rays: &PixelRays) -> PixelResult {
    match rays.hits.first().copied().flatten() {
        Some(h) => {
            let (raw, f) = encode_distance(profile, rays.grid, rays.first_ray, h.distance);
            PixelResult {
                raw,
                amplitude_e: 0.0,
                sigma_m: 0.0,
                flags: f,
            }
        }
        None => PixelResult {
            flags: flags::INVALID,
            ..PixelResult::default()
        },
    }
}
