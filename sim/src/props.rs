//! Props that move: simulated once with rapier3d, then sampled per frame.
//!
//! A prop appears at `start_s` at its position with its velocity and falls, bounces and
//! rolls under gravity (+y is down in the camera frame) against the floor, the walls and
//! the desk top. The whole flight is simulated up front at 240 Hz and stored, so a frame at
//! any time is a lookup (linear in position, spherical in rotation between two steps) and
//! the result does not depend on the order frames are rendered in.

use glam::{Affine3A, Quat, Vec3};
use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use crate::mesh::Mesh;
use crate::room::RoomSpec;
use crate::SimError;

/// Physics step, s.
pub const PHYSICS_DT: f32 = 1.0 / 240.0;

/// The shape of a prop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum PropShape {
    /// A ball.
    Ball {
        /// Radius, m.
        radius_m: f32,
    },
    /// A box.
    Box {
        /// Half extents, m.
        half_extents_m: [f32; 3],
    },
}

/// A moving prop. In a scenario its shape's keys sit beside the others
/// (`shape = "ball"`, `radius_m = 0.1`, `position_m = …`); unknown keys are errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PropFile", into = "PropFile")]
pub struct PropSpec {
    /// Its shape.
    pub shape: PropShape,
    /// Where it appears (camera frame, m).
    pub position_m: [f32; 3],
    /// Its initial velocity, m/s.
    #[serde(default)]
    pub velocity_mps: [f32; 3],
    /// Its initial spin, rad/s.
    #[serde(default)]
    pub spin_radps: [f32; 3],
    /// When it appears, s.
    #[serde(default)]
    pub start_s: f32,
    /// Bounciness, 0–1.
    #[serde(default = "restitution")]
    pub restitution: f32,
}

fn restitution() -> f32 {
    0.6
}

/// A prop as written in a scenario: one flat table (serde's `flatten` cannot be combined
/// with `deny_unknown_fields`, so the shape's keys are read here and checked in `try_from`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PropFile {
    shape: ShapeName,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    radius_m: Option<f32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    half_extents_m: Option<[f32; 3]>,
    position_m: [f32; 3],
    #[serde(default)]
    velocity_mps: [f32; 3],
    #[serde(default)]
    spin_radps: [f32; 3],
    #[serde(default)]
    start_s: f32,
    #[serde(default = "restitution")]
    restitution: f32,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum ShapeName {
    Ball,
    Box,
}

impl TryFrom<PropFile> for PropSpec {
    type Error = String;

    fn try_from(f: PropFile) -> Result<Self, String> {
        let shape = match (f.shape, f.radius_m, f.half_extents_m) {
            (ShapeName::Ball, Some(radius_m), None) => PropShape::Ball { radius_m },
            (ShapeName::Box, None, Some(half_extents_m)) => PropShape::Box { half_extents_m },
            (ShapeName::Ball, _, _) => {
                return Err("shape = \"ball\" takes `radius_m` (and no `half_extents_m`)".into())
            }
            (ShapeName::Box, _, _) => {
                return Err(
                    "shape = \"box\" takes `half_extents_m = [x, y, z]` (and no `radius_m`)".into(),
                )
            }
        };
        Ok(PropSpec {
            shape,
            position_m: f.position_m,
            velocity_mps: f.velocity_mps,
            spin_radps: f.spin_radps,
            start_s: f.start_s,
            restitution: f.restitution,
        })
    }
}

impl From<PropSpec> for PropFile {
    fn from(p: PropSpec) -> Self {
        let (shape, radius_m, half_extents_m) = match p.shape {
            PropShape::Ball { radius_m } => (ShapeName::Ball, Some(radius_m), None),
            PropShape::Box { half_extents_m } => (ShapeName::Box, None, Some(half_extents_m)),
        };
        PropFile {
            shape,
            radius_m,
            half_extents_m,
            position_m: p.position_m,
            velocity_mps: p.velocity_mps,
            spin_radps: p.spin_radps,
            start_s: p.start_s,
            restitution: p.restitution,
        }
    }
}

impl PropSpec {
    /// Checks sizes and times.
    pub fn validate(&self) -> Result<(), SimError> {
        let ok = match self.shape {
            PropShape::Ball { radius_m } => {
                radius_m.is_finite() && radius_m > 0.005 && radius_m < 1.0
            }
            PropShape::Box { half_extents_m } => half_extents_m
                .iter()
                .all(|h| h.is_finite() && *h > 0.005 && *h < 1.0),
        };
        if !ok {
            return Err(SimError::invalid(
                "props.shape",
                format!("{:?}", self.shape),
                "sizes of 5 mm to 1 m",
            ));
        }
        if !(self.start_s.is_finite() && self.start_s >= 0.0) {
            return Err(SimError::invalid("props.start_s", self.start_s, ">= 0"));
        }
        if !(0.0..=1.0).contains(&self.restitution) {
            return Err(SimError::invalid(
                "props.restitution",
                self.restitution,
                "0 to 1",
            ));
        }
        for (name, v, max) in [
            ("position_m", self.position_m, 100.0),
            ("velocity_mps", self.velocity_mps, 100.0),
            ("spin_radps", self.spin_radps, 1000.0),
        ] {
            if !v.iter().all(|c| c.abs() <= max) {
                return Err(SimError::invalid(
                    format!("props.{name}"),
                    format!("{v:?}"),
                    format!("finite values within ±{max}"),
                ));
            }
        }
        Ok(())
    }

    /// The prop's mesh in its own frame.
    pub fn mesh(&self, detail: f32) -> Mesh {
        match self.shape {
            PropShape::Ball { radius_m } => {
                let n = ((32.0 * detail) as usize).max(8);
                Mesh::sphere(radius_m, n, n / 2)
            }
            PropShape::Box { half_extents_m } => Mesh::cuboid(Vec3::from(half_extents_m)),
        }
    }
}

/// A prop's simulated poses, one per physics step from its start.
#[derive(Debug, Clone, Default)]
pub struct PropTrajectory {
    start_s: f32,
    poses: Vec<(Vec3, Quat)>,
}

impl PropTrajectory {
    /// The pose at time `t`, s; `None` before the prop appears.
    pub fn sample(&self, t: f32) -> Option<Affine3A> {
        if t < self.start_s || self.poses.is_empty() {
            return None;
        }
        let x = (t - self.start_s) / PHYSICS_DT;
        let i = (x.floor() as usize).min(self.poses.len() - 1);
        let j = (i + 1).min(self.poses.len() - 1);
        let f = (x - i as f32).clamp(0.0, 1.0);
        let (p0, q0) = self.poses[i];
        let (p1, q1) = self.poses[j];
        Some(Affine3A::from_rotation_translation(
            q0.slerp(q1, f),
            p0.lerp(p1, f),
        ))
    }
}

fn v(a: [f32; 3]) -> Vector {
    Vector::new(a[0], a[1], a[2])
}

/// Simulates every prop from its start until `end_s` in one rapier world with the room.
pub fn simulate(props: &[PropSpec], room: &RoomSpec, end_s: f32) -> Vec<PropTrajectory> {
    if props.is_empty() {
        return Vec::new();
    }
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 9.81, 0.0);
    world.integration_parameters.dt = PHYSICS_DT;
    let floor_y = room.camera_height_m;
    let big = 50.0;
    // Floor: a slab below y = floor_y; back wall: a slab behind z = wall.
    world.insert(
        RigidBodyBuilder::fixed().translation(Vector::new(0.0, floor_y + 0.5, 0.0)),
        ColliderBuilder::cuboid(big, 0.5, big).restitution(0.5),
    );
    world.insert(
        RigidBodyBuilder::fixed().translation(Vector::new(0.0, 0.0, room.wall_distance_m + 0.5)),
        ColliderBuilder::cuboid(big, big, 0.5).restitution(0.5),
    );
    if room.side_walls {
        for x in [-room.width_m / 2.0 - 0.5, room.width_m / 2.0 + 0.5] {
            world.insert(
                RigidBodyBuilder::fixed().translation(Vector::new(x, 0.0, 0.0)),
                ColliderBuilder::cuboid(0.5, big, big).restitution(0.5),
            );
        }
    }
    if let Some(d) = &room.desk {
        world.insert(
            RigidBodyBuilder::fixed().translation(Vector::new(
                0.0,
                floor_y - d.height_m + 0.015,
                d.distance_m,
            )),
            ColliderBuilder::cuboid(d.width_m / 2.0, 0.015, d.depth_m / 2.0),
        );
    }
    let mut trajectories: Vec<PropTrajectory> = props
        .iter()
        .map(|p| PropTrajectory {
            start_s: p.start_s,
            poses: Vec::new(),
        })
        .collect();
    let mut handles: Vec<Option<RigidBodyHandle>> = vec![None; props.len()];
    let steps = ((end_s / PHYSICS_DT).ceil() as usize) + 2;
    for step in 0..steps {
        let t = step as f32 * PHYSICS_DT;
        for (i, p) in props.iter().enumerate() {
            if handles[i].is_none() && t + 0.5 * PHYSICS_DT >= p.start_s {
                let collider = match p.shape {
                    PropShape::Ball { radius_m } => ColliderBuilder::ball(radius_m),
                    PropShape::Box { half_extents_m: h } => {
                        ColliderBuilder::cuboid(h[0], h[1], h[2])
                    }
                }
                .restitution(p.restitution)
                .density(300.0);
                let (h, _) = world.insert(
                    RigidBodyBuilder::dynamic()
                        .translation(v(p.position_m))
                        .linvel(v(p.velocity_mps))
                        .angvel(v(p.spin_radps))
                        .ccd_enabled(true),
                    collider,
                );
                handles[i] = Some(h);
            }
        }
        for (i, h) in handles.iter().enumerate() {
            if let Some(h) = h {
                let b = &world.bodies[*h];
                let p = b.translation();
                let q = b.rotation();
                trajectories[i].poses.push((
                    Vec3::new(p.x, p.y, p.z),
                    Quat::from_xyzw(q.x, q.y, q.z, q.w).normalize(),
                ));
            }
        }
        world.step();
    }
    trajectories
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dropped_ball_falls_as_gravity_says_then_rests_on_the_floor() {
        let room = RoomSpec::default();
        let ball = PropSpec {
            shape: PropShape::Ball { radius_m: 0.1 },
            position_m: [0.0, -0.5, 2.0],
            velocity_mps: [0.0; 3],
            spin_radps: [0.0; 3],
            start_s: 0.5,
            restitution: 0.0,
        };
        let tr = simulate(&[ball], &room, 4.0);
        assert!(tr[0].sample(0.4).is_none());
        let y = |t: f32| tr[0].sample(t).expect("pose").translation.y;
        // Free fall for 0.3 s: 0.5·g·t² = 0.441 m (a few per cent for the step size).
        let fallen = y(0.8) - y(0.5);
        assert!((fallen - 0.441).abs() < 0.02, "{fallen}");
        // At rest on the floor: centre one radius above it.
        assert!(
            (y(4.0) - (room.camera_height_m - 0.1)).abs() < 0.01,
            "{}",
            y(4.0)
        );
        // Deterministic.
        let again = simulate(&[tr_spec()], &room, 1.0);
        let again2 = simulate(&[tr_spec()], &room, 1.0);
        assert_eq!(again[0].poses, again2[0].poses);
    }

    fn tr_spec() -> PropSpec {
        PropSpec {
            shape: PropShape::Box {
                half_extents_m: [0.1, 0.05, 0.08],
            },
            position_m: [-1.0, -0.5, 2.0],
            velocity_mps: [2.0, -1.0, 0.0],
            spin_radps: [1.0, 2.0, 0.0],
            start_s: 0.0,
            restitution: 0.5,
        }
    }
}
