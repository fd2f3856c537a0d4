//! Ground truth per frame: the user's hands and a per-pixel label image.
//!
//! Positions are in the camera frame (metres) and in pixels (OpenCV convention, see
//! `vts_camera`). A [`TouchPlane`] is `n·p = d` with `n` the unit normal pointing away from
//! the camera (toward the user); the signed distance `n·p − d` is positive while the
//! fingertip is on the user's side and negative once it has pushed through.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::body::Side;
use crate::SimError;

/// A virtual plane in the air.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TouchPlane {
    /// Unit normal, pointing away from the camera.
    pub normal: [f32; 3],
    /// Offset `d` of `n·p = d`, metres (the distance from the camera for a plane
    /// perpendicular to the optical axis).
    pub offset_m: f32,
}

impl TouchPlane {
    /// The plane perpendicular to the optical axis at distance `z_m`.
    pub fn at_z(z_m: f32) -> Self {
        Self {
            normal: [0.0, 0.0, 1.0],
            offset_m: z_m,
        }
    }

    /// Checks that the plane is in front of the camera and faces away from it.
    pub fn validate(&self) -> Result<(), SimError> {
        let n = Vec3::from(self.normal);
        if !(n.is_finite() && (n.length() - 1.0).abs() < 1e-3) {
            return Err(SimError::invalid(
                "touch.planes.normal",
                format!("{:?}", self.normal),
                "a unit vector",
            ));
        }
        if n.z <= 0.1 || self.offset_m.is_nan() || self.offset_m <= 0.0 {
            return Err(SimError::invalid(
                "touch.planes.normal",
                format!("{:?} with offset_m {}", self.normal, self.offset_m),
                "a plane in front of the camera facing away from it (normal z > 0.1, offset > 0)",
            ));
        }
        Ok(())
    }

    /// Signed distance of `p` to the plane, metres (negative: pushed through).
    pub fn signed_distance(&self, p: Vec3) -> f32 {
        Vec3::from(self.normal).dot(p) - self.offset_m
    }
}

/// Ground truth for one of the user's hands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HandTruth {
    /// Which hand (the person's own side).
    pub side: Side,
    /// Palm centre, camera frame, m.
    pub palm_m: [f32; 3],
    /// Index fingertip, camera frame, m.
    pub fingertip_m: [f32; 3],
    /// Palm centre in pixels, when in front of the camera.
    pub palm_px: Option<[f32; 2]>,
    /// Index fingertip in pixels, when in front of the camera.
    pub fingertip_px: Option<[f32; 2]>,
    /// Pixels labelled as this hand.
    pub visible_pixels: u32,
    /// Whether the fingertip is inside the image and not hidden behind something else.
    pub fingertip_visible: bool,
    /// Signed distance of the fingertip to each touch plane, m, in the planes' order.
    pub plane_distance_m: Vec<f32>,
    /// Whether the arm could reach its scripted target this frame.
    pub reached: bool,
    /// Whether the hand hangs at rest by the side this frame (its script holds it there;
    /// not while it is raised or lowered). Recordings from before this field read false.
    #[serde(default)]
    pub at_rest: bool,
    /// How far the fingertip is from the nearest visible point of a body other than the
    /// user's own arms and hands (the user's torso, head and legs; anyone else), m, up to
    /// [`CLEARANCE_MAX_M`] (that value when nothing is nearer). A hand passing the hip or
    /// resting on the belly is a few cm clear of the body, one held out in front of it
    /// 10 cm or more. Recordings from before this field read the maximum.
    #[serde(default = "clearance_max")]
    pub body_clearance_m: f32,
}

/// The farthest [`HandTruth::body_clearance_m`] looks, m.
pub const CLEARANCE_MAX_M: f32 = 0.25;

fn clearance_max() -> f32 {
    CLEARANCE_MAX_M
}

/// Ground truth for one frame.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    /// Frame number, from 0.
    pub frame: u64,
    /// Time, seconds.
    pub time_s: f64,
    /// The user's hands (left then right); empty when the scene has no person.
    pub hands: Vec<HandTruth>,
    /// Per-pixel [`crate::Label`] values, row-major; not serialised with the hands (the
    /// recording stores it as a PNG).
    #[serde(skip)]
    pub labels: Vec<u8>,
    /// Per-pixel [`crate::sensor::flags`] (saturated, wrapped, invalid, mixed, outside);
    /// not serialised (the recording stores it as a PNG).
    #[serde(skip)]
    pub flags: Vec<u8>,
    /// Per-pixel predicted depth σ, metres (0 where nothing is reported or for the ideal
    /// sensor); not serialised.
    #[serde(skip)]
    pub sigma_m: Vec<f32>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand from a recording made before `at_rest` and `body_clearance_m` existed reads
    /// as raised and clear of the body, as it was scored then.
    #[test]
    fn a_hand_recorded_before_the_newer_fields_reads_as_scored_then() {
        let line = r#"{"side":"left","palm_m":[0.1,0.0,1.0],"fingertip_m":[0.1,-0.1,0.95],
            "palm_px":[180.0,120.0],"fingertip_px":[180.0,100.0],"visible_pixels":300,
            "fingertip_visible":true,"plane_distance_m":[0.1,0.0],"reached":true}"#;
        let h: HandTruth = serde_json::from_str(line).expect("an old hand");
        assert!(!h.at_rest);
        assert_eq!(h.body_clearance_m, CLEARANCE_MAX_M);
    }
}
