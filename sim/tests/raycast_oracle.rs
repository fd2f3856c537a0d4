//! The tiled two-level caster against parry3d ray casts (the oracle) and against its own
//! brute-force reference path, over random poses of the reference scene.

use glam::Vec3;
use parry3d::query::{Ray as PRay, RayCast};
use parry3d::shape::TriMesh;
use proptest::prelude::*;
use vts_sim::actor::ActorSpec;
use vts_sim::hand::HandShape;
use vts_sim::props::{PropShape, PropSpec};
use vts_sim::raycast::{BlasMesh, Caster, Hit, Instance, RayGrid};
use vts_sim::room::{DeskSpec, RoomSpec};
use vts_sim::script::Gesture;
use vts_sim::{BodyParams, Scene, SceneSpec, Side};

/// A random but plausible scene: one person somewhere in front of the camera, turned,
/// with both hands at random targets, a ball in flight and a desk.
fn scene_spec(x: f32, z: f32, yaw: f32, l: [f32; 3], r: [f32; 3], height: f32) -> SceneSpec {
    SceneSpec {
        room: RoomSpec {
            wall_distance_m: 2.9,
            desk: Some(DeskSpec {
                distance_m: 1.0,
                height_m: 0.7,
                width_m: 1.0,
                depth_m: 0.5,
            }),
            clutter: 3,
            ..RoomSpec::default()
        },
        people: vec![ActorSpec {
            body: BodyParams::for_height(height),
            position_m: [x, z],
            yaw_deg: yaw,
            sway_m: 0.01,
            walk: None,
            skin_albedo: None,
            clothing: Default::default(),
            gestures: vec![
                Gesture::Hold {
                    hand: Side::Left,
                    at: l,
                    start_s: 0.0,
                    duration_s: 1.0,
                },
                Gesture::Tap {
                    hand: Side::Right,
                    at: r,
                    start_s: 0.0,
                    duration_s: 0.8,
                    hover_m: 0.05,
                    push_m: 0.02,
                },
            ],
        }],
        props: vec![PropSpec {
            shape: PropShape::Ball { radius_m: 0.08 },
            position_m: [-0.6, -0.4, 1.6],
            velocity_mps: [1.5, -1.0, 0.0],
            spin_radps: [0.0; 3],
            start_s: 0.0,
            restitution: 0.6,
        }],
        detail: 0.6,
        camera: Default::default(),
    }
}

struct Oracle {
    meshes: Vec<(u16, TriMesh)>,
}

impl Oracle {
    fn new(scene: &Scene, instances: &[Instance]) -> Self {
        let meshes = instances
            .iter()
            .map(|inst| {
                let m = &scene.meshes()[inst.mesh as usize];
                let verts = m
                    .positions
                    .iter()
                    .map(|&p| {
                        let w = inst.to_world.transform_point3(p);
                        parry3d::math::Vector::new(w.x, w.y, w.z)
                    })
                    .collect();
                (
                    inst.object,
                    TriMesh::new(verts, m.triangles.clone()).expect("valid trimesh"),
                )
            })
            .collect();
        Self { meshes }
    }

    /// (distance, object) of the closest hit, and the distance to `object` alone.
    fn cast(&self, dir: Vec3, object: Option<u16>) -> (Option<(f32, u16)>, Option<f32>) {
        let ray = PRay::new(
            parry3d::math::Vector::ZERO,
            parry3d::math::Vector::new(dir.x, dir.y, dir.z),
        );
        let mut best: Option<(f32, u16)> = None;
        let mut to_object = None;
        for (obj, mesh) in &self.meshes {
            if let Some(t) = mesh.cast_local_ray(&ray, 100.0, true) {
                if Some(*obj) == object {
                    to_object = Some(to_object.map_or(t, |o: f32| o.min(t)));
                }
                if best.is_none_or(|(b, _)| t < b) {
                    best = Some((t, *obj));
                }
            }
        }
        (best, to_object)
    }

    /// Whether a ray turned by 10 µrad (either way, about two axes) gets `ours` from parry:
    /// a ray that grazes a silhouette edge within that much is a tie, not a wrong answer.
    fn agrees_nearby(&self, dir: Vec3, ours: Option<f32>) -> bool {
        let (a, b) = dir.any_orthonormal_pair();
        [a, -a, b, -b].iter().any(|&side| {
            let d = (dir + side * 1e-5).normalize();
            match (self.cast(d, None).0, ours) {
                (None, None) => true,
                (Some((p, _)), Some(o)) => (p - o).abs() < 1e-4,
                _ => false,
            }
        })
    }
}

fn check_against_oracle(scene: &mut Scene, t: f32) -> Result<(), TestCaseError> {
    let profile = vts_camera::SensorProfile::zcam();
    let k = profile.intrinsics.scaled(0.5);
    let grid = RayGrid::new(&k, 160, 120, 1);
    let mut caster = Caster::new(
        scene.meshes().iter().map(BlasMesh::new).collect(),
        grid.clone(),
    );
    caster.set_static(scene.static_instances());
    let mut moving = Vec::new();
    scene.pose(t, &mut moving);
    caster.prepare(&moving);
    let mut hits: Vec<Option<Hit>> = vec![None; grid.len()];
    caster.cast_all_serial(&mut hits);
    let mut all = scene.static_instances().to_vec();
    all.extend_from_slice(&moving);
    let oracle = Oracle::new(scene, &all);
    let mut ties = 0;
    for (i, hit) in hits.iter().enumerate() {
        let dir = grid.dir(i);
        // The tiled path equals the simple reference path of the same caster.
        let reference = caster.cast_ray(Vec3::ZERO, dir);
        match (hit, &reference) {
            (Some(a), Some(b)) => prop_assert!(
                (a.distance - b.distance).abs() < 1e-4,
                "ray {i}: {a:?} vs reference {b:?}"
            ),
            (None, None) => {}
            _ => prop_assert!(false, "ray {i}: tiled {hit:?} vs reference {reference:?}"),
        }
        let (best, to_ours) = oracle.cast(dir, hit.map(|h| h.object));
        let same = match (hit, best) {
            (Some(h), Some((d, _))) => (h.distance - d).abs() < 1e-4,
            (None, None) => true,
            _ => false,
        };
        if !same && oracle.agrees_nearby(dir, hit.map(|h| h.distance)) {
            ties += 1;
            continue;
        }
        match (hit, best) {
            (None, None) => {}
            (Some(h), Some((d, obj))) => {
                prop_assert!(
                    (h.distance - d).abs() < 1e-4,
                    "ray {i}: distance {} vs parry {d}",
                    h.distance
                );
                if h.object != obj {
                    // Two surfaces crossing at the hit point: a tie, not a different answer.
                    let ours = to_ours.unwrap_or(f32::INFINITY);
                    prop_assert!(
                        (ours - d).abs() < 1e-4,
                        "ray {i}: object {} vs parry {obj} at {d}",
                        h.object
                    );
                    ties += 1;
                }
                prop_assert!((h.normal.length() - 1.0).abs() < 1e-3 && h.normal.dot(dir) <= 0.0);
            }
            (h, b) => prop_assert!(false, "ray {i}: caster {h:?} vs parry {b:?}"),
        }
    }
    prop_assert!(
        ties < 20,
        "{ties} ties is more than crossing surfaces and grazed silhouettes explain"
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    #[test]
    fn tiled_caster_equals_parry_over_random_poses(
        x in -0.3f32..0.3, z in 1.1f32..2.2, yaw in -40.0f32..40.0, height in 1.5f32..1.95,
        lx in 0.0f32..0.3, ly in -0.3f32..0.2, lz in -0.55f32..-0.2,
        rx in -0.3f32..0.0, ry in -0.3f32..0.2, rz in -0.55f32..-0.2,
        t in 0.0f32..0.8,
    ) {
        let spec = scene_spec(x, z, yaw, [x + lx, ly, z + lz], [x + rx, ry, z + rz], height);
        let mut scene = Scene::build(&spec, 1.0, 7).expect("scene");
        check_against_oracle(&mut scene, t)?;
    }
}

#[test]
fn hand_shapes_and_a_second_person_render_as_parry_says() {
    let mut spec = scene_spec(0.1, 1.3, 10.0, [0.25, -0.1, 0.95], [-0.1, 0.0, 0.9], 1.7);
    // The hold and the tap end where the push and the fist begin (one hand's gestures may
    // not overlap).
    for g in &mut spec.people[0].gestures {
        match g {
            Gesture::Hold { duration_s, .. } => *duration_s = 0.2,
            Gesture::Tap { duration_s, .. } => *duration_s = 0.3,
            _ => {}
        }
    }
    spec.people[0].gestures.push(Gesture::Push {
        hand: Side::Left,
        at: [0.2, -0.15, 0.9],
        start_s: 0.2,
        duration_s: 0.3,
    });
    spec.people[0].gestures.push(Gesture::Shape {
        hand: Side::Right,
        shape: HandShape::Fist,
        start_s: 0.3,
        duration_s: 0.3,
    });
    spec.people.push(ActorSpec {
        body: BodyParams::default(),
        position_m: [-1.5, 2.4],
        yaw_deg: 0.0,
        sway_m: 0.0,
        skin_albedo: None,
        clothing: Default::default(),
        walk: Some(vts_sim::actor::WalkSpec {
            to_m: [1.5, 2.4],
            start_s: 0.0,
            speed_mps: 1.2,
        }),
        gestures: vec![],
    });
    let mut scene = Scene::build(&spec, 1.0, 3).expect("scene");
    for t in [0.1f32, 0.45, 0.9] {
        check_against_oracle(&mut scene, t).expect("matches parry");
    }
}
