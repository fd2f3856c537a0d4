//! The camera's orientation in the room.
//!
//! The room, the people and the props are laid out in the *level* frame: the camera's
//! optical centre at the origin, y straight down, z forward along the floor (so the floor is
//! the plane y = `camera_height_m`). A camera that is turned — pitched down at a table, say —
//! sees that world through a rotation; the simulator renders and reports everything in the
//! camera's own frame (x right, y down, z along the optical axis), as a real camera does,
//! by moving every instance through [`CameraPose::level_to_camera`].
//!
//! Angles, degrees: `pitch_deg` > 0 looks down, `yaw_deg` > 0 turns right, `roll_deg` > 0
//! turns the camera clockwise as seen from behind it (the image then turns
//! counter-clockwise). They apply in that order of yaw, pitch, roll, each about the camera's
//! axes as the previous ones left them.

use glam::{Affine3A, Quat, Vec3};
use serde::{Deserialize, Serialize};

use crate::SimError;

/// The camera's orientation; all zero is level.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraPose {
    /// Downward tilt of the optical axis, degrees (−90 to 90).
    #[serde(default)]
    pub pitch_deg: f32,
    /// Turn to the right, degrees (−180 to 180).
    #[serde(default)]
    pub yaw_deg: f32,
    /// Clockwise roll as seen from behind the camera, degrees (−180 to 180).
    #[serde(default)]
    pub roll_deg: f32,
}

impl CameraPose {
    /// Whether the camera is level (no rotation at all).
    pub fn is_level(&self) -> bool {
        *self == Self::default()
    }

    /// The camera's rotation in the level frame: a direction `d` in the camera frame is
    /// `camera_to_level() * d` in the level frame.
    pub fn camera_to_level(&self) -> Quat {
        // Yaw about y (down), then pitch about the camera's x, then roll about its z.
        // Looking down turns the optical axis toward +y: a rotation about x by −pitch.
        Quat::from_rotation_y(self.yaw_deg.to_radians())
            * Quat::from_rotation_x(-self.pitch_deg.to_radians())
            * Quat::from_rotation_z(self.roll_deg.to_radians())
    }

    /// The transform from the level frame into the camera frame (a rotation about the
    /// optical centre).
    pub fn level_to_camera(&self) -> Affine3A {
        Affine3A::from_quat(self.camera_to_level().inverse())
    }

    /// A point of the level frame in the camera frame.
    pub fn point_to_camera(&self, p: Vec3) -> Vec3 {
        self.camera_to_level().inverse() * p
    }

    /// Checks the angles' ranges.
    pub fn validate(&self) -> Result<(), SimError> {
        for (key, v, lim) in [
            ("camera.pitch_deg", self.pitch_deg, 90.0),
            ("camera.yaw_deg", self.yaw_deg, 180.0),
            ("camera.roll_deg", self.roll_deg, 180.0),
        ] {
            if !(v.is_finite() && v.abs() <= lim) {
                return Err(SimError::invalid(
                    key,
                    v,
                    format!("-{lim} to {lim} degrees"),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pitching_down_turns_the_optical_axis_toward_the_floor() {
        let down = CameraPose {
            pitch_deg: 30.0,
            ..Default::default()
        };
        let axis = down.camera_to_level() * Vec3::Z;
        assert!(
            (axis - Vec3::new(0.0, 0.5, 0.75f32.sqrt())).length() < 1e-6,
            "{axis}"
        );
        let right = CameraPose {
            yaw_deg: 90.0,
            ..Default::default()
        };
        assert!((right.camera_to_level() * Vec3::Z - Vec3::X).length() < 1e-6);
        // Rolled clockwise (from behind) by 90°: the camera's right points down.
        let rolled = CameraPose {
            roll_deg: 90.0,
            ..Default::default()
        };
        assert!((rolled.camera_to_level() * Vec3::X - Vec3::Y).length() < 1e-6);
        // And back: a point straight ahead of a pitched camera lies on its axis.
        let p = down.camera_to_level() * Vec3::new(0.0, 0.0, 2.0);
        assert!((down.point_to_camera(p) - Vec3::new(0.0, 0.0, 2.0)).length() < 1e-5);
    }

    #[test]
    fn angles_out_of_range_name_their_key() {
        let bad = CameraPose {
            pitch_deg: 95.0,
            ..Default::default()
        };
        let e = bad.validate().expect_err("range").to_string();
        assert!(e.contains("camera.pitch_deg") && e.contains("95"), "{e}");
    }
}
