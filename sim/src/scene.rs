//! A whole scene: room, people and props, their meshes and object table, posed per frame.

use glam::Affine3A;
use serde::{Deserialize, Serialize};

use crate::actor::{Actor, ActorSpec};
use crate::body::Part;
use crate::mesh::Mesh;
use crate::objects::{Label, Material, ObjectInfo};
use crate::pose::CameraPose;
use crate::props::{simulate, PropSpec, PropTrajectory};
use crate::raycast::Instance;
use crate::room::RoomSpec;
use crate::SimError;

/// Everything needed to build a [`Scene`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// The room.
    #[serde(default)]
    pub room: RoomSpec,
    /// The people; the first is the user, whose hands the ground truth reports.
    #[serde(default)]
    pub people: Vec<ActorSpec>,
    /// Moving props.
    #[serde(default)]
    pub props: Vec<PropSpec>,
    /// Tessellation scale of the bodies (1.0: about 22 000 triangles a person, 1.2: 31 000).
    #[serde(default = "detail")]
    pub detail: f32,
    /// The camera's orientation in the room (level by default).
    #[serde(default)]
    pub camera: CameraPose,
}

fn detail() -> f32 {
    1.0
}

impl Default for SceneSpec {
    fn default() -> Self {
        Self {
            room: RoomSpec::default(),
            people: Vec::new(),
            props: Vec::new(),
            detail: 1.0,
            camera: CameraPose::default(),
        }
    }
}

#[derive(Debug, Clone)]
struct PlacedActor {
    actor: Actor,
    /// Mesh and object index of the actor's first segment (segments follow in order).
    first_mesh: u32,
    first_object: u16,
}

#[derive(Debug, Clone)]
struct PlacedProp {
    mesh: u32,
    object: u16,
    trajectory: PropTrajectory,
}

/// The built scene.
#[derive(Debug, Clone)]
pub struct Scene {
    meshes: Vec<Mesh>,
    objects: Vec<ObjectInfo>,
    static_instances: Vec<Instance>,
    actors: Vec<PlacedActor>,
    props: Vec<PlacedProp>,
    /// Level frame to camera frame ([`CameraPose::level_to_camera`]).
    to_camera: Affine3A,
}

impl Scene {
    /// Builds the scene; `duration_s` bounds the props' simulation, `seed` places clutter.
    pub fn build(spec: &SceneSpec, duration_s: f32, seed: u64) -> Result<Self, SimError> {
        spec.room.validate()?;
        spec.camera.validate()?;
        let to_camera = spec.camera.level_to_camera();
        let mut meshes = Vec::new();
        let mut objects = Vec::new();
        let mut static_instances = Vec::new();
        let add = |mesh: Mesh,
                   info: ObjectInfo,
                   meshes: &mut Vec<Mesh>,
                   objects: &mut Vec<ObjectInfo>| {
            meshes.push(mesh);
            objects.push(info);
            ((meshes.len() - 1) as u32, (objects.len() - 1) as u16)
        };
        for piece in spec.room.build(seed) {
            let (mesh, object) = add(
                piece.mesh,
                ObjectInfo {
                    name: piece.name,
                    label: Label::Background,
                    material: piece.material,
                    albedo: match (piece.albedo, piece.material) {
                        (Some(a), _) => a,
                        (None, Material::Wall) => {
                            spec.room.wall_albedo.unwrap_or(Material::Wall.albedo())
                        }
                        (None, m) => m.albedo(),
                    },
                    person: None,
                },
                &mut meshes,
                &mut objects,
            );
            static_instances.push(Instance {
                mesh,
                to_world: to_camera,
                object,
            });
        }
        let mut actors = Vec::new();
        for (i, a) in spec.people.iter().enumerate() {
            let actor = Actor::new(a.clone(), spec.detail, spec.room.camera_height_m)?;
            let (first_mesh, first_object) = (meshes.len() as u32, objects.len() as u16);
            for s in &actor.model.segments {
                let label = match (i, s.part) {
                    (0, Part::Hand(side)) => match side {
                        crate::Side::Left => Label::LeftHand,
                        crate::Side::Right => Label::RightHand,
                    },
                    _ => Label::Body,
                };
                let skin = a.skin_albedo.unwrap_or(Material::Skin.albedo());
                let (material, albedo) = a.clothing.dress(&s.name, skin);
                add(
                    s.mesh.clone(),
                    ObjectInfo {
                        name: format!("person{i}/{}", s.name),
                        label,
                        material,
                        albedo,
                        person: Some((i, s.part)),
                    },
                    &mut meshes,
                    &mut objects,
                );
            }
            actors.push(PlacedActor {
                actor,
                first_mesh,
                first_object,
            });
        }
        for p in &spec.props {
            p.validate()?;
        }
        let trajectories = simulate(&spec.props, &spec.room, duration_s);
        let mut props = Vec::new();
        for (i, (p, trajectory)) in spec.props.iter().zip(trajectories).enumerate() {
            let (mesh, object) = add(
                p.mesh(spec.detail),
                ObjectInfo {
                    name: format!("prop{i}"),
                    label: Label::Prop,
                    material: Material::Plastic,
                    albedo: Material::Plastic.albedo(),
                    person: None,
                },
                &mut meshes,
                &mut objects,
            );
            props.push(PlacedProp {
                mesh,
                object,
                trajectory,
            });
        }
        if objects.len() > u16::MAX as usize {
            return Err(SimError::invalid(
                "objects",
                objects.len(),
                format!("at most {} (the object ids)", u16::MAX),
            ));
        }
        Ok(Self {
            meshes,
            objects,
            static_instances,
            actors,
            props,
            to_camera,
        })
    }

    /// The transform from the level frame the room and people are laid out in to the
    /// camera frame everything is rendered and reported in ([`CameraPose`]).
    pub fn to_camera(&self) -> Affine3A {
        self.to_camera
    }

    /// Every mesh, indexed by [`Instance::mesh`].
    pub fn meshes(&self) -> &[Mesh] {
        &self.meshes
    }

    /// Every object, indexed by object id.
    pub fn objects(&self) -> &[ObjectInfo] {
        &self.objects
    }

    /// The people, posed for the last time given to [`Scene::pose`].
    pub fn actors(&self) -> impl Iterator<Item = &Actor> {
        self.actors.iter().map(|a| &a.actor)
    }

    /// The user (the first person), if any.
    pub fn user(&self) -> Option<&Actor> {
        self.actors.first().map(|a| &a.actor)
    }

    /// Total triangles in the scene's meshes.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.triangle_count()).sum()
    }

    /// The instances that never move (the room).
    pub fn static_instances(&self) -> &[Instance] {
        &self.static_instances
    }

    /// Poses everything for time `t` (s) and writes this frame's moving instances (people
    /// and props present at `t`) into `out`.
    pub fn pose(&mut self, t: f32, out: &mut Vec<Instance>) {
        out.clear();
        for pa in &mut self.actors {
            pa.actor.pose(t);
            for (k, s) in pa.actor.model.segments.iter().enumerate() {
                out.push(Instance {
                    mesh: pa.first_mesh + k as u32,
                    to_world: self.to_camera * pa.actor.world[s.joint],
                    object: pa.first_object + k as u16,
                });
            }
        }
        for p in &self.props {
            if let Some(pose) = p.trajectory.sample(t) {
                out.push(Instance {
                    mesh: p.mesh,
                    to_world: self.to_camera * pose,
                    object: p.object,
                });
            }
        }
    }
}
