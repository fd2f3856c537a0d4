//! An arm that points at the camera looks like one: over a grid of reachable targets in front
//! of the shoulder, no part of the arm (upper arm, forearm, palm) is nearer the camera than
//! the fingertip it points with, for a person at 1.0 m and at 2.0 m, either hand.
//!
//! The fingertip is the end of the index finger's mesh; the arm's surface may come up to
//! [`SURFACE_MARGIN_M`] nearer (the finger is thinner than the forearm, so a forearm seen
//! end-on behind the fingertip bulges past the tip's z by up to the difference of radii).

use glam::Vec3;
use vts_sim::actor::{Actor, ActorSpec};
use vts_sim::script::Gesture;
use vts_sim::Side;

/// How much nearer than the fingertip the arm's surface may come, m.
const SURFACE_MARGIN_M: f32 = 0.01;

/// The camera's height above the floor, m (the room's default).
const FLOOR_Y: f32 = 1.3;

fn pointing_person(distance_m: f32, side: Side, offset: Vec3) -> (Actor, Vec3) {
    let probe = ActorSpec {
        position_m: [0.0, distance_m],
        sway_m: 0.0,
        ..serde_json::from_str(r#"{"position_m": [0, 1]}"#).expect("spec")
    };
    let mut actor = Actor::new(probe.clone(), 1.0, FLOOR_Y).expect("actor");
    actor.pose(0.0);
    let shoulder = Vec3::from(actor.world[actor.model.joints.shoulder[side.index()]].translation);
    let target = shoulder + offset;
    let spec = ActorSpec {
        gestures: vec![Gesture::Hold {
            hand: side,
            at: target.to_array(),
            start_s: 0.6,
            duration_s: 1.0,
        }],
        ..probe
    };
    let mut actor = Actor::new(spec, 1.0, FLOOR_Y).expect("actor");
    actor.pose(1.2);
    (actor, target)
}

/// The nearest z (toward the camera) of the `side` arm's surface that is not a finger.
fn nearest_arm_z(actor: &Actor, side: Side) -> (f32, String) {
    let prefix = if side == Side::Left { "l_" } else { "r_" };
    let mut best = (f32::INFINITY, String::new());
    for s in &actor.model.segments {
        let is_arm = ["upper_arm", "forearm", "palm"]
            .iter()
            .any(|n| s.name == format!("{prefix}{n}"));
        if !is_arm {
            continue;
        }
        let to_world = actor.world[s.joint];
        for p in &s.mesh.positions {
            let z = to_world.transform_point3(*p).z;
            if z < best.0 {
                best = (z, s.name.clone());
            }
        }
    }
    best
}

#[test]
fn no_part_of_a_pointing_arm_is_nearer_the_camera_than_its_fingertip() {
    let mut worst = (f32::NEG_INFINITY, String::new());
    let mut checked = 0;
    for distance in [1.0f32, 2.0] {
        for side in Side::BOTH {
            // In front of the shoulder (toward the camera, −z), within the arm's reach.
            for dx in [-0.25f32, -0.1, 0.05, 0.2] {
                for dy in [-0.15f32, 0.0, 0.15, 0.3] {
                    for dz in [-0.5f32, -0.4, -0.3, -0.2] {
                        let offset = Vec3::new(dx * -side.sign(), dy, dz);
                        let (actor, target) = pointing_person(distance, side, offset);
                        if !actor.reached[side.index()] {
                            continue;
                        }
                        let tip = actor.model.index_tip_world(&actor.world, side);
                        assert!(
                            tip.distance(target) < 0.01,
                            "the fingertip reached {target}"
                        );
                        let (z, part) = nearest_arm_z(&actor, side);
                        let ahead = tip.z - z;
                        if ahead > worst.0 {
                            worst = (
                                ahead,
                                format!("{side:?} at {distance} m, offset {offset}: {part}"),
                            );
                        }
                        checked += 1;
                    }
                }
            }
        }
    }
    eprintln!(
        "{checked} reachable targets: the arm nearer than the fingertip by at most {:.1} mm ({})",
        worst.0 * 1e3,
        worst.1
    );
    assert!(checked >= 200, "only {checked} reachable targets");
    assert!(
        worst.0 <= SURFACE_MARGIN_M,
        "the arm is {:.0} mm nearer the camera than the fingertip: {}",
        worst.0 * 1e3,
        worst.1
    );
}
