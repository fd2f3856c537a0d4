//! The gestures that show a whole hand do what they say, read off the posed body: a wave
//! swings the open palm from side to side facing the camera, a reach puts the palm out with
//! the fingers along the arm, an open palm faces the camera and stays still.

use glam::Vec3;
use vts_sim::actor::{Actor, ActorSpec};
use vts_sim::script::Gesture;
use vts_sim::Side;

fn person(gestures: Vec<Gesture>) -> Actor {
    let spec = ActorSpec {
        gestures,
        sway_m: 0.0,
        ..serde_json::from_str(r#"{"position_m": [0, 1.6]}"#).expect("spec")
    };
    Actor::new(spec, 1.0, 1.3).expect("actor")
}

/// The `side` palm's centre, the direction it faces and the direction its fingers point.
fn palm(actor: &Actor, side: Side) -> (Vec3, Vec3, Vec3) {
    let wrist = actor.world[actor.model.joints.wrist[side.index()]];
    (
        actor.model.palm_world(&actor.world, side),
        Vec3::from(wrist.matrix3.z_axis).normalize(),
        -Vec3::from(wrist.matrix3.y_axis).normalize(),
    )
}

#[test]
fn a_wave_swings_the_open_palm_from_side_to_side_facing_the_camera() {
    // Out beside the body at shoulder height, as one waves to someone.
    let at = Vec3::new(-0.45, -0.35, 1.5);
    let mut a = person(vec![Gesture::Wave {
        hand: Side::Right,
        at: at.to_array(),
        start_s: 0.6,
        duration_s: 2.1,
        waves: 3.0,
        amplitude_m: 0.1,
    }]);
    let (mut lo, mut hi, mut turns, mut last_dx) = (f32::MAX, f32::MIN, 0, 0.0f32);
    let mut last_x = None;
    // From the first key at the wave's middle (the raise may have been slowed to a
    // person's speed) to the last.
    let keys = a.tracks()[1].keys();
    let first = keys.iter().find(|k| k.target.is_some()).expect("keys").t;
    let last = keys.last().expect("keys").t;
    let steps = ((last - first) / 0.01) as usize;
    for i in 0..=steps {
        let t = first + i as f32 * 0.01;
        a.pose(t);
        let (p, facing, _) = palm(&a, Side::Right);
        assert!(a.reached[1], "the wave's palm is within reach at {t} s");
        assert!(
            facing.dot(Vec3::NEG_Z) > 0.9,
            "the palm faces the camera at {t} s: {facing}"
        );
        assert!(
            (p.y - at.y).abs() < 0.02 && (p.z - at.z).abs() < 0.02,
            "the palm stays at the wave's height and depth at {t} s: {p}"
        );
        lo = lo.min(p.x - at.x);
        hi = hi.max(p.x - at.x);
        if let Some(x) = last_x {
            let dx: f32 = p.x - x;
            if dx.abs() > 1e-4 {
                if dx.signum() != last_dx.signum() && last_dx != 0.0 {
                    turns += 1;
                }
                last_dx = dx;
            }
        }
        last_x = Some(p.x);
    }
    assert!(
        (lo + 0.1).abs() < 0.01 && (hi - 0.1).abs() < 0.01,
        "swings ±0.1 m: {lo:.3} to {hi:.3}"
    );
    // Three waves are six swings from one side to the other, each ending in a turn.
    assert_eq!(turns, 6, "turns of direction");
}

#[test]
fn a_reach_puts_the_palm_out_with_the_fingers_along_the_arm() {
    // Sideways, at the body's depth.
    let at = Vec3::new(-0.75, -0.25, 1.6);
    let mut a = person(vec![Gesture::Reach {
        hand: Side::Right,
        at: at.to_array(),
        start_s: 0.6,
        duration_s: 1.0,
    }]);
    a.pose(1.2);
    let (p, _, fingers) = palm(&a, Side::Right);
    let shoulder = Vec3::from(a.world[a.model.joints.shoulder[1]].translation);
    assert!(a.reached[1], "reachable");
    assert!(p.distance(at) < 0.01, "the palm is at {at}: {p}");
    let along = (at - shoulder).normalize();
    assert!(
        fingers.dot(along) > 0.95,
        "the fingers point along the arm ({along}): {fingers}"
    );
    let elbow = Vec3::from(a.world[a.model.joints.elbow[1]].translation);
    assert!(elbow.x < shoulder.x - 0.2, "the arm is out sideways");
}

#[test]
fn an_open_palm_faces_the_camera_and_stays_still() {
    let at = Vec3::new(-0.2, -0.1, 1.25);
    let mut a = person(vec![Gesture::OpenPalm {
        hand: Side::Right,
        at: at.to_array(),
        start_s: 0.6,
        duration_s: 1.0,
    }]);
    // From the first key at the palm's place (the raise may have been slowed to a person's
    // speed) to the last.
    let keys = a.tracks()[1].keys();
    let first = keys.iter().find(|k| k.target.is_some()).expect("keys").t;
    let last = keys.last().expect("keys").t;
    assert!(last - first > 0.99, "held for its duration");
    for t in [first, (first + last) / 2.0, last] {
        a.pose(t);
        let (p, facing, fingers) = palm(&a, Side::Right);
        assert!(p.distance(at) < 0.005, "the palm is at {at} at {t} s: {p}");
        assert!(facing.dot(Vec3::NEG_Z) > 0.95, "faces the camera: {facing}");
        assert!(fingers.dot(Vec3::NEG_Y) > 0.95, "fingers up: {fingers}");
    }
}
