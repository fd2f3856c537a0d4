//! The touch screen on the touch plane: where a pointer lands, in mm and in normalised
//! screen coordinates.
//!
//! The pointer's 3D point is projected onto the touch plane and expressed in
//! the user's axes, in mm from the screen centre (where the optical axis meets the plane,
//! plus `centre_mm`), and normalised by the screen's size. With planes facing away from the
//! camera the user faces the camera: their right is the camera's −x, down is its +y. With
//! planes facing the camera (a surface the camera looks at) the user looks the camera's way
//! and the screen's axes are the image's: right is +x, down is +y.

use serde::{Deserialize, Serialize};

use crate::geometry::{dot, reject, unit};
use crate::plane::Plane;
use crate::touch::TouchConfig;

/// The touch screen's rectangle on the touch plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScreenConfig {
    /// Width, mm; `None`: the camera's view across the touch plane.
    pub width_mm: Option<f32>,
    /// Height, mm; `None`: the camera's view across the touch plane.
    pub height_mm: Option<f32>,
    /// Centre, mm from where the optical axis meets the plane (user's right, down).
    pub centre_mm: [f32; 2],
}

impl Default for ScreenConfig {
    fn default() -> Self {
        Self {
            width_mm: None,
            height_mm: None,
            centre_mm: [0.0, 0.0],
        }
    }
}

/// The touch plane's screen axes, resolved once for a camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScreenMap {
    plane: Plane,
    origin: [f32; 3],
    right: [f32; 3],
    down: [f32; 3],
    size_mm: [f32; 2],
}

impl ScreenMap {
    /// The map for `cfg`'s touch plane, with the default size from the camera's view
    /// (`view_mm_per_mm`: the image's width and height per mm of depth).
    pub fn new(cfg: &TouchConfig, view_mm_per_mm: [f32; 2]) -> Self {
        let plane = cfg.touch;
        let n = plane.normal;
        let t = plane.offset_mm / n[2];
        let right_x = if plane.faces_camera() { 1.0 } else { -1.0 };
        let right = unit(reject([right_x, 0.0, 0.0], n));
        let down0 = reject([0.0, 1.0, 0.0], n);
        let down = unit(reject(down0, right));
        let c = cfg.screen.centre_mm;
        let origin = [
            right[0] * c[0] + down[0] * c[1],
            right[1] * c[0] + down[1] * c[1],
            t + right[2] * c[0] + down[2] * c[1],
        ];
        let size_mm = [
            cfg.screen.width_mm.unwrap_or(view_mm_per_mm[0] * t),
            cfg.screen.height_mm.unwrap_or(view_mm_per_mm[1] * t),
        ];
        Self {
            plane,
            origin,
            right,
            down,
            size_mm,
        }
    }

    /// `p` (camera frame, mm) on the plane: (mm from the centre, normalised screen).
    pub fn map(&self, p: [f32; 3]) -> ([f32; 2], [f32; 2]) {
        let s = self.plane.signed_distance(p);
        let n = self.plane.normal;
        let q = [p[0] - s * n[0], p[1] - s * n[1], p[2] - s * n[2]];
        let d = [
            q[0] - self.origin[0],
            q[1] - self.origin[1],
            q[2] - self.origin[2],
        ];
        let mm = [dot(d, self.right), dot(d, self.down)];
        (
            mm,
            [mm[0] / self.size_mm[0] + 0.5, mm[1] / self.size_mm[1] + 0.5],
        )
    }

    /// The screen's size, mm.
    pub fn size_mm(&self) -> [f32; 2] {
        self.size_mm
    }
}
