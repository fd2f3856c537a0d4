//! Pinhole intrinsics with optional Brown–Conrady distortion.
//!
//! Pixel `(u, v)` has its centre at image coordinates `(u, v)` (OpenCV convention). The
//! camera frame is x right, y down, z forward, in metres.

use serde::{Deserialize, Serialize};

use crate::DepthKind;

/// Brown–Conrady lens distortion (OpenCV's `k1, k2, p1, p2, k3`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Distortion {
    /// Radial coefficient of r².
    pub k1: f32,
    /// Radial coefficient of r⁴.
    pub k2: f32,
    /// Tangential coefficient p1.
    pub p1: f32,
    /// Tangential coefficient p2.
    pub p2: f32,
    /// Radial coefficient of r⁶.
    pub k3: f32,
}

impl Distortion {
    /// Maps an undistorted normalised image point `(x, y) = (X/Z, Y/Z)` to its distorted position.
    pub fn distort(&self, x: f32, y: f32) -> (f32, f32) {
        let r2 = x * x + y * y;
        let radial = 1.0 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3));
        let xd = x * radial + 2.0 * self.p1 * x * y + self.p2 * (r2 + 2.0 * x * x);
        let yd = y * radial + self.p1 * (r2 + 2.0 * y * y) + 2.0 * self.p2 * x * y;
        (xd, yd)
    }

    /// Inverts [`Distortion::distort`] by fixed-point iteration (20 steps; converges for the
    /// mild distortion of depth cameras).
    pub fn undistort(&self, xd: f32, yd: f32) -> (f32, f32) {
        let (mut x, mut y) = (xd, yd);
        for _ in 0..20 {
            let r2 = x * x + y * y;
            let radial = 1.0 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3));
            let dx = 2.0 * self.p1 * x * y + self.p2 * (r2 + 2.0 * x * x);
            let dy = self.p1 * (r2 + 2.0 * y * y) + 2.0 * self.p2 * x * y;
            x = (xd - dx) / radial;
            y = (yd - dy) / radial;
        }
        (x, y)
    }

    /// True when every coefficient is zero.
    pub fn is_zero(&self) -> bool {
        *self == Self::default()
    }
}

/// Camera intrinsics: focal lengths and principal point in pixels, plus distortion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Intrinsics {
    /// Focal length along x, pixels.
    pub fx: f32,
    /// Focal length along y, pixels.
    pub fy: f32,
    /// Principal point x, pixels.
    pub cx: f32,
    /// Principal point y, pixels.
    pub cy: f32,
    /// Lens distortion; zero for an ideal pinhole.
    #[serde(default, skip_serializing_if = "Distortion::is_zero")]
    pub distortion: Distortion,
}

impl Intrinsics {
    /// An ideal pinhole of the given horizontal field of view (degrees) for a `width × height`
    /// image, square pixels, principal point at the image centre.
    pub fn from_hfov(width: u32, height: u32, hfov_deg: f32) -> Self {
        let fx = (width as f32 / 2.0) / (hfov_deg.to_radians() / 2.0).tan();
        Self {
            fx,
            fy: fx,
            cx: (width as f32 - 1.0) / 2.0,
            cy: (height as f32 - 1.0) / 2.0,
            distortion: Distortion::default(),
        }
    }

    /// Projects a camera-frame point (metres) to pixel coordinates; `None` when the point is
    /// not in front of the camera (z ≤ 0).
    pub fn project(&self, p: [f32; 3]) -> Option<[f32; 2]> {
        if p[2] <= 0.0 || !p.iter().all(|c| c.is_finite()) {
            return None;
        }
        let (x, y) = self.distortion.distort(p[0] / p[2], p[1] / p[2]);
        Some([self.fx * x + self.cx, self.fy * y + self.cy])
    }

    /// The normalised viewing direction `(X/Z, Y/Z, 1)` through pixel coordinates `(u, v)`.
    pub fn ray_xy1(&self, u: f32, v: f32) -> [f32; 3] {
        let (x, y) = self
            .distortion
            .undistort((u - self.cx) / self.fx, (v - self.cy) / self.fy);
        [x, y, 1.0]
    }

    /// The unit viewing direction through pixel coordinates `(u, v)`.
    pub fn ray_unit(&self, u: f32, v: f32) -> [f32; 3] {
        let [x, y, z] = self.ray_xy1(u, v);
        let n = (x * x + y * y + z * z).sqrt();
        [x / n, y / n, z / n]
    }

    /// Back-projects a depth sample (metres) at pixel coordinates `(u, v)` to a camera-frame
    /// point. `kind` says whether `depth_m` is the radial distance or the z coordinate.
    pub fn point_from_depth(&self, u: f32, v: f32, depth_m: f32, kind: DepthKind) -> [f32; 3] {
        match kind {
            DepthKind::Z => {
                let [x, y, _] = self.ray_xy1(u, v);
                [x * depth_m, y * depth_m, depth_m]
            }
            DepthKind::Radial => {
                let [x, y, z] = self.ray_unit(u, v);
                [x * depth_m, y * depth_m, z * depth_m]
            }
        }
    }

    /// Converts a radial distance at pixel `(u, v)` to the z coordinate of the same point.
    pub fn radial_to_z(&self, u: f32, v: f32, radial_m: f32) -> f32 {
        radial_m * self.ray_unit(u, v)[2]
    }

    /// Converts a z coordinate at pixel `(u, v)` to the radial distance of the same point.
    pub fn z_to_radial(&self, u: f32, v: f32, z_m: f32) -> f32 {
        z_m / self.ray_unit(u, v)[2]
    }

    /// These intrinsics for the image scaled by `s` (e.g. 0.5 to halve the resolution).
    pub fn scaled(&self, s: f32) -> Self {
        Self {
            fx: self.fx * s,
            fy: self.fy * s,
            cx: (self.cx + 0.5) * s - 0.5,
            cy: (self.cy + 0.5) * s - 0.5,
            distortion: self.distortion,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn sample() -> Intrinsics {
        Intrinsics {
            fx: 365.0,
            fy: 364.0,
            cx: 255.5,
            cy: 207.0,
            distortion: Distortion {
                k1: 0.09,
                k2: -0.27,
                p1: 0.001,
                p2: -0.0005,
                k3: 0.09,
            },
        }
    }

    proptest! {
        #[test]
        fn project_inverts_back_projection(u in 0.0f32..511.0, v in 0.0f32..423.0, d in 0.3f32..6.0, radial: bool) {
            let k = sample();
            let kind = if radial { DepthKind::Radial } else { DepthKind::Z };
            let p = k.point_from_depth(u, v, d, kind);
            let [pu, pv] = k.project(p).expect("in front");
            prop_assert!((pu - u).abs() < 0.05 && (pv - v).abs() < 0.05, "{pu},{pv} vs {u},{v}");
            let measured = if radial { (p[0]*p[0]+p[1]*p[1]+p[2]*p[2]).sqrt() } else { p[2] };
            prop_assert!((measured - d).abs() < 1e-4 * d);
        }

        #[test]
        fn radial_and_z_convert_both_ways(u in 0.0f32..511.0, v in 0.0f32..423.0, d in 0.3f32..6.0) {
            let k = sample();
            let z = k.radial_to_z(u, v, d);
            prop_assert!(z <= d + 1e-6);
            prop_assert!((k.z_to_radial(u, v, z) - d).abs() < 1e-5 * d);
        }
    }

    #[test]
    fn hfov_gives_the_right_edge_angle() {
        let k = Intrinsics::from_hfov(320, 240, 60.0);
        let [x, _, z] = k.ray_xy1(-0.5, k.cy);
        assert!(((x / z).atan().to_degrees() + 30.0).abs() < 1e-3);
    }

    #[test]
    fn behind_the_camera_does_not_project() {
        assert!(sample().project([0.0, 0.0, -1.0]).is_none());
        assert!(sample().project([0.0, 0.0, 0.0]).is_none());
    }
}
