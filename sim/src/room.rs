//! The room: back wall, floor, side walls, ceiling, an optional desk, clutter and furniture
//! (by preset or placed, [`crate::furniture`]).
//!
//! The camera frame is the world frame (x right, y down, z forward), so the floor is the
//! plane y = `camera_height_m` and the back wall the plane z = `wall_distance_m`.

use glam::{Affine3A, Vec3};
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::furniture::{FurnitureKind, FurnitureSpec};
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
    /// Furniture laid out by a preset ([`RoomPreset`]), before `furniture`.
    #[serde(default)]
    pub preset: RoomPreset,
    /// Furniture placed freely.
    #[serde(default)]
    pub furniture: Vec<FurnitureSpec>,
}

/// A furnished room: furniture laid out along the back wall, clear of where a user stands
/// (in front of the camera's axis, up to 1.2 m before the back wall).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RoomPreset {
    /// Walls and floor only (and the desk and clutter, when asked for).
    #[default]
    Empty,
    /// A desk with a monitor and a chair on the left, a shelf of books and a door on the
    /// right, a waste box by the desk.
    Office,
    /// A sofa and a low table on the left, a TV on a cabinet on the right, a shelf by the
    /// left wall, a partition wall on the right.
    LivingRoom,
}

impl RoomPreset {
    /// The preset's furniture for a room `width_m` wide with its back wall at `wall_m`.
    pub fn furniture(self, width_m: f32, wall_m: f32) -> Vec<FurnitureSpec> {
        use FurnitureKind as K;
        let hw = width_m / 2.0;
        // Keeps a piece `w` wide inside the side walls.
        let x_in = |x: f32, w: f32| x.clamp(-hw + w / 2.0, (hw - w / 2.0).max(-hw + w / 2.0));
        let piece = |kind: K, x: f32, z: f32| {
            let w = kind.default_size()[0];
            FurnitureSpec::at(kind, x_in(x, w), z)
        };
        let sized = |kind: K, x: f32, z: f32, size: [f32; 3]| FurnitureSpec {
            size_m: Some(size),
            ..FurnitureSpec::at(kind, x_in(x, size[0]), z)
        };
        match self {
            RoomPreset::Empty => Vec::new(),
            RoomPreset::Office => {
                let desk = sized(K::Table, -1.3, wall_m - 0.4, [1.4, 0.74, 0.7]);
                let [dx, _] = desk.position_m;
                vec![
                    desk,
                    FurnitureSpec {
                        elevation_m: 0.74,
                        ..FurnitureSpec::at(K::Monitor, dx + 0.1, wall_m - 0.55)
                    },
                    FurnitureSpec {
                        yaw_deg: 200.0,
                        ..FurnitureSpec::at(K::Chair, dx + 0.25, wall_m - 1.0)
                    },
                    sized(K::Box, dx - 0.55, wall_m - 1.0, [0.3, 0.35, 0.3]),
                    piece(K::Shelf, 1.4, wall_m - 0.18),
                    piece(K::Door, 0.35, wall_m - 0.02),
                ]
            }
            RoomPreset::LivingRoom => {
                let right = x_in(1.4, 1.2);
                vec![
                    piece(K::Sofa, -0.9, wall_m - 0.46),
                    sized(K::Table, -1.2, wall_m - 1.35, [1.0, 0.42, 0.55]),
                    FurnitureSpec {
                        albedo: Some(0.35),
                        ..sized(K::Box, right, wall_m - 0.23, [1.2, 0.5, 0.45])
                    },
                    FurnitureSpec {
                        elevation_m: 0.5,
                        ..sized(K::Monitor, right, wall_m - 0.3, [1.0, 0.65, 0.25])
                    },
                    piece(K::Shelf, -hw + 0.45, wall_m - 1.3),
                    FurnitureSpec {
                        yaw_deg: 90.0,
                        ..sized(K::Wall, hw - 0.4, wall_m - 1.6, [1.4, 2.3, 0.1])
                    },
                ]
            }
        }
    }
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
            preset: RoomPreset::Empty,
            furniture: Vec::new(),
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
    /// Its reflectance, when not the material's (or the walls') default.
    pub albedo: Option<f32>,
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
        if self.furniture.len() > 256 {
            return Err(SimError::invalid(
                "room.furniture",
                self.furniture.len(),
                "at most 256 pieces",
            ));
        }
        for (i, f) in self.furniture.iter().enumerate() {
            f.validate(i)?;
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
                albedo: None,
            },
            RoomPiece {
                name: "floor".into(),
                mesh: Mesh::quad(
                    Vec3::new(-hw, floor_y, -0.5),
                    Vec3::new(0.0, 0.0, zw + 0.5),
                    Vec3::new(2.0 * hw, 0.0, 0.0),
                ),
                material: Material::Floor,
                albedo: None,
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
                albedo: None,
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
                    albedo: None,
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
                albedo: None,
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
                albedo: None,
            });
        }
        let preset = self.preset.furniture(self.width_m, self.wall_distance_m);
        for (i, f) in preset.iter().chain(&self.furniture).enumerate() {
            let (material, albedo) = f.surface();
            out.push(RoomPiece {
                name: format!("{}{i}", f.kind.name()),
                mesh: f.mesh(floor_y),
                material,
                albedo: Some(albedo),
            });
        }
        out
    }
}
