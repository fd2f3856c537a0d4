//! One-bounce multipath from a diffuse wall (continuous wave; off by default).
//!
//! Besides the direct return, the emitter lights the back wall, and the wall, a Lambertian
//! reflector of albedo ρ_W, lights every surface point P that sees it. The wall is split
//! into patches j (centre W_j, unit normal n_W facing the camera, area A_j); with the
//! emitter's intensity normalised as in [`super::radiometry`] (1 at 1 m), the irradiance
//! that reaches P by way of patch j is
//!
//! ```text
//! E_j = ρ_W · (cos θ_in / |W_j|²) · F_j,     F_j = A_j · cos θ_out · cos θ_P / (π·|P − W_j|² + A_j)
//! ```
//!
//! (F_j is the disk approximation of the patch-to-point form factor, bounded near the patch)
//!
//! (θ_in between n_W and the emitter, θ_out between n_W and P, θ_P between P's normal and the
//! patch), when the emitter sees the patch and the patch sees P (two ray casts). P returns
//! it like direct light, with amplitude `signal_at_1m · ρ_P · E_j · falloff`, over the longer
//! path `|W_j| + |P − W_j| + |P|`, so its phasor adds to the pixel's at another phase and
//! biases the measured distance long, most near corners. The pixel's own off-axis falloff
//! stands in for the emitter's toward W_j (an approximation).

use glam::Vec3;

use crate::raycast::Caster;
use crate::room::RoomSpec;

/// A patch of the bouncing wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallPatch {
    /// Centre, camera frame, m.
    pub centre: Vec3,
    /// Unit normal, facing the camera.
    pub normal: Vec3,
    /// Area, m².
    pub area: f32,
}

/// The diffuse wall that bounces light once.
#[derive(Debug, Clone, PartialEq)]
pub struct MultipathWall {
    /// Its patches.
    pub patches: Vec<WallPatch>,
    /// Its reflectance.
    pub albedo: f32,
}

impl MultipathWall {
    /// The room's back wall split into `nx × ny` patches.
    pub fn back_wall(room: &RoomSpec, nx: u32, ny: u32) -> Self {
        let (w, h) = (room.width_m, 2.6f32);
        let (top, z) = (room.camera_height_m - h, room.wall_distance_m);
        let (pw, ph) = (w / nx as f32, h / ny as f32);
        let patches = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| (i, j)))
            .map(|(i, j)| WallPatch {
                centre: Vec3::new(
                    -w / 2.0 + (i as f32 + 0.5) * pw,
                    top + (j as f32 + 0.5) * ph,
                    z,
                ),
                normal: Vec3::NEG_Z,
                area: pw * ph,
            })
            .collect();
        Self {
            patches,
            albedo: room.wall_albedo.unwrap_or(crate::Material::Wall.albedo()),
        }
    }

    /// Irradiance reaching `p` (normal `n`) by way of each visible patch, with the extra
    /// path length: calls `f(E_j, |W_j| + |P − W_j|)` per patch that contributes.
    pub fn bounce(&self, caster: &Caster, p: Vec3, n: Vec3, mut f: impl FnMut(f32, f32)) {
        for patch in &self.patches {
            let to_w = patch.centre - p;
            let d_pw = to_w.length();
            if d_pw < 1e-3 {
                continue;
            }
            let u = to_w / d_pw;
            let cos_p = n.dot(u);
            let cos_out = -patch.normal.dot(u);
            let d_w = patch.centre.length();
            let cos_in = -patch.normal.dot(patch.centre / d_w);
            if cos_p <= 0.0 || cos_out <= 0.0 || cos_in <= 0.0 {
                continue;
            }
            // The patch must see P, and the emitter the patch (1 cm of slack for the wall itself).
            let blocked = |o: Vec3, dir: Vec3, len: f32| {
                caster
                    .cast_ray(o, dir)
                    .is_some_and(|h| h.distance < len - 0.01)
            };
            if blocked(p + n * 1e-3, u, d_pw) || blocked(Vec3::ZERO, patch.centre / d_w, d_w) {
                continue;
            }
            // The disk approximation of the patch-to-point form factor, A·cos·cos / (π·d² + A),
            // stays bounded where P is as near the patch as its size.
            let form =
                patch.area * cos_out * cos_p / (std::f32::consts::PI * d_pw * d_pw + patch.area);
            let e = self.albedo * (cos_in / (d_w * d_w)) * form;
            f(e, d_w + d_pw);
        }
    }
}
