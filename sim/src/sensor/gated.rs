//! Range-gated measurement (the Zcam's principle): a light pulse and two gates.
//!
//! The window [near, far] of the profile maps onto the pulse's delay. A return from
//! distance d with charge `a` (see [`super::radiometry`]) falls into the two gates as
//!
//! ```text
//! f = (d − near) / (far − near)      Q1 = a·(1 − f),  Q2 = a·f          (0 ≤ f ≤ 1)
//! d < near: all in the first gate (Q1 = a), so it reads as `near` (clipped);
//! d > far:  after both gates (no charge), so the pixel reads nothing.
//! ```
//!
//! Each gate also collects ambient light and dark current `E`, measured in a background
//! frame and subtracted, so a gate's noise variance is `Q + 2E`. Depth is
//! `d = near + (far − near) · Q2 / (Q1 + Q2)`, and its predicted σ from error propagation is
//! `(far − near) · √(Q1²·var Q2 + Q2²·var Q1) / (Q1 + Q2)²`. Several rays per pixel add
//! their charges, so a pixel on a silhouette reads a mixture.

use rand::{Rng, RngExt};
use rand_distr::StandardNormal;
use vts_camera::{DepthEncoding, SensorProfile};

use super::{encode_distance, flags, PixelRays, PixelResult, Radiometry};

pub(super) fn measure_pixel<R: Rng>(
    profile: &SensorProfile,
    rad: &Radiometry,
    rays: &PixelRays,
    rng: &mut R,
) -> PixelResult {
    let (near, far) = match profile.encoding {
        DepthEncoding::Codes8 { window } => (window.near_m, window.far_m),
        DepthEncoding::Unit16 { .. } => (profile.min_range_m, profile.max_range_m),
    };
    let span = far - near;
    let spp = rays.hits.len();
    let (mut q1, mut q2, mut e) = (0.0f32, 0.0f32, 0.0f32);
    let mut any = false;
    let mut beyond = false;
    for (k, h) in rays.hits.iter().enumerate() {
        match h {
            Some(h) => {
                any = true;
                let (_, albedo, a) = rays.ray_return(k, h, spp, rad);
                e += (rad.ambient_e * albedo + rad.dark_e) / spp as f32;
                let f = (h.distance - near) / span;
                if f < 0.0 {
                    q1 += a;
                } else if f <= 1.0 {
                    q1 += a * (1.0 - f);
                    q2 += a * f;
                } else {
                    beyond = true;
                }
            }
            None => e += rad.dark_e / spp as f32,
        }
    }
    let mut out = PixelResult::default();
    if rays.mixed() {
        out.flags |= flags::MIXED;
    }
    if !any {
        out.flags |= flags::INVALID;
        return out;
    }
    if q1 + e > rad.full_well_e || q2 + e > rad.full_well_e {
        out.flags |= flags::SATURATED;
        return out;
    }
    let (v1, v2) = (q1 + 2.0 * e, q2 + 2.0 * e);
    let m1 = q1 + v1.sqrt() * rng.sample::<f32, _>(StandardNormal);
    let m2 = q2 + v2.sqrt() * rng.sample::<f32, _>(StandardNormal);
    let s = m1 + m2;
    out.amplitude_e = s.max(0.0);
    if s < rad.min_amplitude_e {
        out.flags |= if beyond {
            flags::INVALID | flags::OUTSIDE
        } else {
            flags::INVALID
        };
        return out;
    }
    let d = near + span * (m2 / s).clamp(0.0, 1.0);
    let total = q1 + q2;
    out.sigma_m = span * (q1 * q1 * v2 + q2 * q2 * v1).sqrt() / (total * total).max(1e-6);
    let (raw, f) = encode_distance(profile, rays.grid, rays.first_ray + spp / 2, d);
    out.raw = raw;
    out.flags |= f;
    if raw == 0 {
        out.sigma_m = 0.0;
    }
    out
}
