//! The room: back wall, floor, side walls, an optional desk and clutter.
//!
//! The camera frame is the world frame (x right, y down, z forward), so the floor is the
//! plane y = `camera_height_m` and the back wall the plane z = `wall_distance_m`.

use glam::{Affine3A, Vec3};
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::mesh::Mesh;
use crate::objects::Material;
use crate::SimError;

/// A desk between the camera and the person.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeskSpec {
    /// Distance of the desk's centre from the camera along z, m.
    pub distance_m: f32,
    /// Height of the top above the floor, m.
    #[serde(default = "desk_height")]
    pub height_m: f32,
    /// Width along x, m.
    #[serde(default = "desk_width")]
    pub width_m: f32,
    /// Depth along z, m.
    #[serde(default = "desk_depth")]
    pub depth_m: f32,
}

fn desk_height() -> f32 {
    0.74
}
fn desk_width() -> f32 {
    1.2
}
fn desk_depth() -> f32 {
    0.6
}

/// The room's geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoomSpec {
    /// Height of the camera's optical centre above the floor, m.
    #[serde(default = "camera_height")]
    pub camera_height_m: f32,
    /// Distance from the camera to the back wall, m.
    #[serde(default = "wall_distance")]
    pub wall_distance_m: f32,
    /// Width of the room (side walls at ±width/2), m.
    #[serde(default = "room_width")]
    pub width_m: f32,
    /// Whether there are side walls.
    #[serde(default = "yes")]
    pub side_walls: bool,
    /// An optional desk.
    #[serde(default)]
    pub desk: Option<DeskSpec>,
    /// Number of boxes placed along the back wall (positions from the scenario's seed).
    #[serde(default)]
    pub clutter: u32,
    /// Reflectance of the back and side walls at the sensor's wavelength (default: white
    /// paint, 0.8).
    #[serde(default)]
    pub wall_albedo: Option<f32>,
    /// Height of the walls (and of the ceiling, when there is one) above the floor, m.
    #[serde(default = "room_height")]
    pub height_m: f32,
    /// Whether the room has a ceiling (white, as the walls).
    #[serde(default)]
    pub ceiling: bool,
}

fn room_height() -> f32 {
    2.6
}

fn camera_height() -> f32 {
    1.3
}
fn wall_distance() -> f32 {
    3.2
}
fn room_width() -> f32 {
    5.0
}
fn yes() -> bool {
    true
}

impl Default for RoomSpec {
    fn default() -> Self {
        Self {
            camera_height_m: camera_height(),
            wall_distance_m: wall_distance(),
            width_m: room_width(),
            side_walls: true,
            desk: None,
            clutter: 0,
            wall_albedo: None,
            height_m: room_height(),
            ceiling: false,
        }
    }
}

/// One static piece of the room.
#[derive(Debug, Clone)]
pub struct RoomPiece {
    /// Name (`"back_wall"`).
    pub name: String,
    /// Geometry in the camera frame.
    pub mesh: Mesh,
    /// Surface material.
    pub material: Material,
}

impl RoomSpec {
    /// Checks the dimensions.
    pub fn validate(&self) -> Result<(), SimError> {
        let chk = |name: &str, v: f32, lo: f32, hi: f32| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(SimError::invalid(
                    format!("room.{name}"),
                    v,
                    format!("{lo} to {hi}"),
                ))
            }
        };
        chk("camera_height_m", self.camera_height_m, 0.1, 3.0)?;
        chk("wall_distance_m", self.wall_distance_m, 0.5, 20.0)?;
        chk("width_m", self.width_m, 0.5, 30.0)?;
        chk("height_m", self.height_m, self.camera_height_m + 0.05, 10.0)?;
        if let Some(d) = &self.desk {
            chk("desk.distance_m", d.distance_m, 0.2, self.wall_distance_m)?;
            chk("desk.height_m", d.height_m, 0.2, self.camera_height_m + 1.0)?;
            chk("desk.width_m", d.width_m, 0.1, self.width_m)?;
            chk("desk.depth_m", d.depth_m, 0.1, 3.0)?;
        }
        if let Some(a) = self.wall_albedo {
            chk("wall_albedo", a, 0.0, 1.0)?;
        }
        if self.clutter > 64 {
            return Err(SimError::invalid(
                "room.clutter",
                self.clutter,
                "at most 64",
            ));
        }
        Ok(())
    }

    /// The room's pieces, clutter placed by `seed`.
    pub fn build(&self, seed: u64) -> Vec<RoomPiece> {
        let floor_y = self.camera_height_m;
        let ceiling_y = floor_y - self.height_m;
        let hw = self.width_m / 2.0;
        let zw = self.wall_distance_m;
        let mut out = vec![
            RoomPiece {
                name: "back_wall".into(),
                mesh: Mesh::quad(
                    Vec3::new(-hw, ceiling_y, zw),
                    Vec3::new(2.0 * hw, 0.0, 0.0),
                    Vec3::new(0.0, self.height_m, 0.0),
                ),
                material: Material::Wall,
            },
            RoomPiece {
                name: "floor".into(),
                mesh: Mesh::quad(
                    Vec3::new(-hw, floor_y, -0.5),
                    Vec3::new(0.0, 0.0, zw + 0.5),
                    Vec3::new(2.0 * hw, 0.0, 0.0),
                ),
                material: Material::Floor,
            },
        ];
        if self.ceiling {
            out.push(RoomPiece {
                name: "ceiling".into(),
                // Facing down (its normal toward the camera's side of the room).
                mesh: Mesh::quad(
                    Vec3::new(-hw, ceiling_y, -0.5),
                    Vec3::new(2.0 * hw, 0.0, 0.0),
                    Vec3::new(0.0, 0.0, zw + 0.5),
                ),
                material: Material::Wall,
            });
        }
        if self.side_walls {
            for (name, x) in [("left_wall", -hw), ("right_wall", hw)] {
                out.push(RoomPiece {
                    name: name.into(),
                    mesh: Mesh::quad(
                        Vec3::new(x, ceiling_y, -0.5),
                        Vec3::new(0.0, self.height_m, 0.0),
                        Vec3::new(0.0, 0.0, zw + 0.5),
                    ),
                    material: Material::Wall,
                });
            }
        }
        if let Some(d) = &self.desk {
            let top = 0.03;
            let mut m = Mesh::cuboid(Vec3::new(d.width_m / 2.0, top / 2.0, d.depth_m / 2.0))
                .transformed(Affine3A::from_translation(Vec3::new(
                    0.0,
                    floor_y - d.height_m + top / 2.0,
                    d.distance_m,
                )));
            let leg_h = d.height_m - top;
            for (sx, sz) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
                let leg = Mesh::cuboid(Vec3::new(0.025, leg_h / 2.0, 0.025)).transformed(
                    Affine3A::from_translation(Vec3::new(
                        sx * (d.width_m / 2.0 - 0.05),
                        floor_y - leg_h / 2.0,
                        d.distance_m + sz * (d.depth_m / 2.0 - 0.05),
                    )),
                );
                m.append(&leg);
            }
            out.push(RoomPiece {
                name: "desk".into(),
                mesh: m,
                material: Material::Wood,
            });
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x726f_6f6d);
        for i in 0..self.clutter {
            let half = Vec3::new(
                rng.random_range(0.1..0.35),
                rng.random_range(0.1..0.6),
                rng.random_range(0.1..0.3),
            );
            let x = if hw > half.x + 0.01 {
                rng.random_range(-hw + half.x..hw - half.x)
            } else {
                0.0
            };
            let z = zw - half.z - rng.random_range(0.0..0.4);
            let yaw = rng.random_range(-0.4..0.4);
            let m = Mesh::cuboid(half).transformed(
                Affine3A::from_translation(Vec3::new(x, floor_y - half.y, z))
                    * Affine3A::from_rotation_y(yaw),
            );
            out.push(RoomPiece {
                name: format!("clutter{i}"),
                mesh: m,
                material: Material::Plastic,
            });
        }
        out
    }
}
