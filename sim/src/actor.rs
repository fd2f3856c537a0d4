//! People in the scene: where they stand, how they sway or walk, and their scripted hands.
//!
//! Positions are on the floor in the camera frame: `position_m = [x, z]`. `yaw_deg = 0`
//! faces the camera; positive turns the person to their left.

use glam::{Affine3A, Quat, Vec3};
use serde::{Deserialize, Serialize};

use crate::body::{hand_rotation, BodyModel, BodyParams, Effector, Part, Segment, Side};
use crate::clothing::{hair_shell, Clothing, HAIR_SEGMENT};
use crate::hand::{HandPose, HandShape};
use crate::script::{tracks_from_gestures, Facing, Gesture, HandTrack};
use crate::SimError;

/// A straight walk across the room.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkSpec {
    /// Floor point `[x, z]` walked to, m (from `position_m`).
    pub to_m: [f32; 2],
    /// When the walk starts, s.
    #[serde(default)]
    pub start_s: f32,
    /// Walking speed, m/s.
    #[serde(default = "walk_speed")]
    pub speed_mps: f32,
}

fn walk_speed() -> f32 {
    1.2
}

/// One person.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActorSpec {
    /// Body sizes.
    #[serde(default)]
    pub body: BodyParams,
    /// Floor position `[x, z]` of the pelvis, m.
    pub position_m: [f32; 2],
    /// Heading, degrees (0 faces the camera).
    #[serde(default)]
    pub yaw_deg: f32,
    /// Amplitude of the idle body sway, m (0 for none).
    #[serde(default = "sway")]
    pub sway_m: f32,
    /// Optional walk.
    #[serde(default)]
    pub walk: Option<WalkSpec>,
    /// The hands' gestures.
    #[serde(default)]
    pub gestures: Vec<Gesture>,
    /// Reflectance of the skin at the sensor's wavelength (default 0.55; darker skin
    /// reflects less, down to about 0.2 at 850 nm).
    #[serde(default)]
    pub skin_albedo: Option<f32>,
    /// What the person wears (`[people.clothing]`; default: shirt and trousers, bare arms,
    /// no hair).
    #[serde(default)]
    pub clothing: Clothing,
}

/// How far hair stands off the scalp, m (assumed: short to medium hair).
const HAIR_THICKNESS_M: f32 = 0.012;

fn sway() -> f32 {
    0.01
}

impl ActorSpec {
    /// Where the person stands at time `t` (floor `[x, z]`, m, before sway) and their
    /// heading (rad): the walk moves them and turns them the way they walk.
    pub fn floor_pose_at(&self, t: f32) -> ([f32; 2], f32) {
        let (mut x, mut z) = (self.position_m[0], self.position_m[1]);
        let mut yaw = self.yaw_deg.to_radians();
        if let Some(w) = &self.walk {
            let d = Vec3::new(w.to_m[0] - x, 0.0, w.to_m[1] - z);
            let len = d.length();
            if len > 1e-4 {
                let walked = ((t - w.start_s) * w.speed_mps).clamp(0.0, len);
                let dir = d / len;
                x += dir.x * walked;
                z += dir.z * walked;
                // Face the way of walking: body forward (sin yaw, 0, −cos yaw) = dir.
                yaw = dir.x.atan2(-dir.z);
            }
        }
        ([x, z], yaw)
    }
}

/// Body-to-camera rotation for a person facing the camera (body X → x, Y → −y, Z → −z).
fn facing_camera() -> Quat {
    Quat::from_rotation_x(std::f32::consts::PI)
}

/// A posed person: model, tracks, and this frame's joint frames.
#[derive(Debug, Clone)]
pub struct Actor {
    /// The spec it came from.
    pub spec: ActorSpec,
    /// Skeleton and segments.
    pub model: BodyModel,
    tracks: [HandTrack; 2],
    /// This frame's local joint rotations.
    pub local: Vec<Quat>,
    /// This frame's joint frames in the camera frame.
    pub world: Vec<Affine3A>,
    rest: [RestArm; 2],
    floor_y: f32,
    /// Whether each hand's target was reachable this frame.
    pub reached: [bool; 2],
    /// Whether each hand hangs at rest this frame (no target before or after it).
    pub at_rest: [bool; 2],
}

impl Actor {
    /// Builds the person; `floor_y` is the floor's y in the camera frame.
    pub fn new(spec: ActorSpec, detail: f32, floor_y: f32) -> Result<Self, SimError> {
        if !spec.position_m.iter().all(|c| c.is_finite()) || spec.position_m[1] <= 0.2 {
            return Err(SimError::invalid(
                "people.position_m",
                format!("{:?}", spec.position_m),
                "[x, z] with z > 0.2 m (in front of the camera)",
            ));
        }
        if !(spec.yaw_deg.is_finite() && spec.yaw_deg.abs() <= 360.0) {
            return Err(SimError::invalid(
                "people.yaw_deg",
                spec.yaw_deg,
                "-360 to 360 degrees",
            ));
        }
        if spec.skin_albedo.is_some_and(|a| !(0.0..=1.0).contains(&a)) {
            return Err(SimError::invalid(
                "people.skin_albedo",
                format!("{:?}", spec.skin_albedo),
                "0 to 1",
            ));
        }
        if !(0.0..=0.2).contains(&spec.sway_m) {
            return Err(SimError::invalid("people.sway_m", spec.sway_m, "0 to 0.2"));
        }
        if let Some(w) = &spec.walk {
            if !(w.speed_mps.is_finite() && w.speed_mps > 0.05 && w.speed_mps < 4.0) {
                return Err(SimError::invalid(
                    "people.walk.speed_mps",
                    w.speed_mps,
                    "0.05 to 4",
                ));
            }
            if !w.to_m.iter().all(|c| c.is_finite())
                || w.to_m[1] <= 0.2
                || !w.start_s.is_finite()
                || w.start_s < 0.0
            {
                return Err(SimError::invalid(
                    "people.walk.to_m",
                    format!("{:?} with start_s {}", w.to_m, w.start_s),
                    "z > 0.2, start >= 0",
                ));
            }
        }
        spec.clothing.validate()?;
        let mut model = BodyModel::new(spec.body, detail)?;
        if spec.clothing.hair_albedo.is_some() {
            let head = model
                .segments
                .iter()
                .find(|s| s.joint == model.joints.head)
                .map(|s| hair_shell(&s.mesh, HAIR_THICKNESS_M));
            if let Some(mesh) = head {
                model.segments.push(Segment {
                    name: HAIR_SEGMENT.into(),
                    joint: model.joints.head,
                    mesh,
                    part: Part::Body,
                });
            }
        }
        let tracks = tracks_from_gestures(&spec.gestures)?;
        let n = model.skeleton.len();
        let mut local = model.rest_pose();
        let mut world = vec![Affine3A::IDENTITY; n];
        let open = HandPose::from_shape(HandShape::Open);
        for side in Side::BOTH {
            model.set_hand(&mut local, side, &open);
            let si = side.index();
            let (sh, el) = (model.joints.shoulder[si], model.joints.elbow[si]);
            let wr = model.joints.wrist[si];
            (local[sh], local[el], local[wr]) = resting_arm(local[sh], side);
        }
        model
            .skeleton
            .forward(Affine3A::IDENTITY, &local, &mut world);
        let rest = Side::BOTH.map(|side| RestArm::measure(&model, &world, side));
        let mut actor = Self {
            spec,
            model,
            tracks,
            local,
            world,
            rest,
            floor_y,
            reached: [true; 2],
            at_rest: [true; 2],
        };
        let mut tracks = std::mem::take(&mut actor.tracks);
        for side in Side::BOTH {
            let rest = actor.rest[side.index()];
            let tip_radius = rest.tip.distance(rest.palm);
            tracks[side.index()]
                .limit_speed(side, tip_radius, |t, e| actor.rest_effector_at(side, e, t));
        }
        actor.tracks = tracks;
        Ok(actor)
    }

    /// Where `effector` of the `side` hand is at rest at time `t` (camera frame, m).
    fn rest_effector_at(&self, side: Side, effector: Effector, t: f32) -> Vec3 {
        self.root_at(t)
            .transform_point3(self.rest[side.index()].effector(effector))
    }

    /// Root (pelvis) frame at time `t`: position, heading, sway, walk.
    pub fn root_at(&self, t: f32) -> Affine3A {
        let s = &self.spec;
        let ([x, z], yaw) = s.floor_pose_at(t);
        // Idle sway: two slow incommensurate sines, so it never repeats exactly.
        let sx = s.sway_m * (0.7 * t * std::f32::consts::TAU * 0.23).sin();
        let sz = s.sway_m * 0.6 * (t * std::f32::consts::TAU * 0.17 + 1.0).sin();
        let y = self.floor_y - self.model.dims.pelvis_height;
        Affine3A::from_rotation_translation(
            facing_camera() * Quat::from_rotation_y(yaw),
            Vec3::new(x + sx, y, z + sz),
        )
    }

    fn walk_phase(&self, t: f32) -> Option<f32> {
        let w = self.spec.walk.as_ref()?;
        let len = Vec3::new(
            w.to_m[0] - self.spec.position_m[0],
            0.0,
            w.to_m[1] - self.spec.position_m[1],
        )
        .length();
        let walked = (t - w.start_s) * w.speed_mps;
        (walked > 0.0 && walked < len).then(|| walked / 1.4 * std::f32::consts::TAU)
    }

    /// Poses the person for time `t` (seconds): root, sway, walk cycle, fingers, arm IK.
    pub fn pose(&mut self, t: f32) {
        let root = self.root_at(t);
        let root_rot = Quat::from_mat3a(&root.matrix3);
        let m = &self.model;
        let j = &m.joints;
        self.local.iter_mut().for_each(|q| *q = Quat::IDENTITY);
        // A slight lean with the sway, and a walk cycle when walking.
        let lean = 0.02 * (t * std::f32::consts::TAU * 0.17).sin();
        self.local[j.spine] = Quat::from_rotation_x(lean);
        if let Some(phase) = self.walk_phase(t) {
            for side in Side::BOTH {
                let sgn = if side == Side::Left { 1.0 } else { -1.0 };
                let swing = 0.35 * (phase).sin() * sgn;
                self.local[j.hip[side.index()]] = Quat::from_rotation_x(-swing);
                self.local[j.knee[side.index()]] =
                    Quat::from_rotation_x(0.4 * (0.5 + 0.5 * (phase + sgn * 1.2).sin()));
                self.local[j.shoulder[side.index()]] = Quat::from_rotation_x(0.25 * swing);
            }
        }
        // Fingers from the tracks first (the fingertip IK depends on them).
        let samples = [self.tracks[0].sample(t), self.tracks[1].sample(t)];
        for side in Side::BOTH {
            let s = &samples[side.index()];
            let a = HandPose::from_shape(s.shapes.0);
            let b = HandPose::from_shape(s.shapes.1);
            m.set_hand(&mut self.local, side, &a.lerp(&b, s.s));
        }
        m.skeleton.forward(root, &self.local, &mut self.world);
        for side in Side::BOTH {
            let si = side.index();
            let s = samples[si];
            self.at_rest[si] = s.from.is_none() && s.to.is_none();
            if self.at_rest[si] {
                let (shoulder, elbow, wrist) = resting_arm(self.local[j.shoulder[si]], side);
                self.local[j.shoulder[si]] = shoulder;
                self.local[j.elbow[si]] = elbow;
                self.local[j.wrist[si]] = wrist;
                self.reached[si] = true;
                continue;
            }
            let rest = self.rest[si];
            let rest_target = |e: Effector| root.transform_point3(rest.effector(e));
            let (from_effector, effector) = s.effectors;
            let from = s.from.unwrap_or(rest_target(from_effector));
            let to = s.to.unwrap_or(rest_target(effector));
            let target = from.lerp(to, s.s);
            let shoulder = Vec3::from(self.world[j.shoulder[si]].translation);
            let reach_dir = (target - shoulder).normalize_or(root_rot * Vec3::Z);
            let facing = |f: Facing| -> Quat {
                let (fingers, palm) = match f {
                    Facing::Forward => (
                        (root_rot * Vec3::Z + reach_dir).normalize_or(reach_dir),
                        root_rot * Vec3::NEG_Y,
                    ),
                    Facing::PalmForward => (root_rot * Vec3::Y, root_rot * Vec3::Z),
                    Facing::Along => (reach_dir, root_rot * Vec3::NEG_Y),
                    Facing::Rest => return root_rot * rest.hand,
                };
                hand_rotation(fingers, palm)
            };
            let (q_from, q_to) = (facing(s.facings.0), facing(s.facings.1));
            let q = q_from.slerp(q_to, s.s);
            // A move that changes the placed point (fingertip to palm, going to rest) blends
            // the wrist, so the hand starts where the last key left it instead of putting the
            // palm where the fingertip was.
            let target = if from_effector == effector {
                target
            } else {
                let offset = |e| m.effector_in_wrist(&self.local, side, e);
                let wrist_from = from - q_from * offset(from_effector);
                let wrist_to = to - q_to * offset(effector);
                wrist_from.lerp(wrist_to, s.s) + q * offset(effector)
            };
            // The elbow bends down, out and back; raising a hand from rest starts from the
            // resting arm's own bend (and lowering one ends in it), so the arm does not jump
            // on the first frame of a raise.
            let pole = Vec3::new(side.sign() * 0.6, -1.0, -0.4);
            let pole = root_rot
                * match (s.from, s.to) {
                    (None, Some(_)) => rest.elbow_bend.lerp(pole, s.s),
                    (Some(_), None) => pole.lerp(rest.elbow_bend, s.s),
                    _ => pole,
                };
            self.reached[si] = m.reach(
                &mut self.local,
                &self.world,
                side,
                target,
                effector,
                q,
                pole,
            );
        }
        m.skeleton.forward(root, &self.local, &mut self.world);
    }

    /// The scripted hand tracks (left, right).
    pub fn tracks(&self) -> &[HandTrack; 2] {
        &self.tracks
    }
}

/// Where a resting arm is, in the root's frame (the person at the origin, facing +z):
/// what a raise starts from and a lowering ends in.
#[derive(Debug, Clone, Copy)]
struct RestArm {
    palm: Vec3,
    tip: Vec3,
    /// The hand's rotation.
    hand: Quat,
    /// The direction from the shoulder–wrist line to the elbow (the bend's pole).
    elbow_bend: Vec3,
}

impl RestArm {
    /// Reads the resting arm off `world`, the frames of the resting pose at the origin.
    fn measure(model: &BodyModel, world: &[Affine3A], side: Side) -> Self {
        let j = &model.joints;
        let at = |joint: usize| Vec3::from(world[joint].translation);
        let (shoulder, elbow, wrist) = (
            at(j.shoulder[side.index()]),
            at(j.elbow[side.index()]),
            at(j.wrist[side.index()]),
        );
        let line = (wrist - shoulder).normalize_or(Vec3::NEG_Y);
        let off_line = (elbow - shoulder) - line * (elbow - shoulder).dot(line);
        Self {
            palm: model.palm_world(world, side),
            tip: model.index_tip_world(world, side),
            hand: Quat::from_mat3a(&world[j.wrist[side.index()]].matrix3).normalize(),
            elbow_bend: off_line.normalize_or(Vec3::new(side.sign(), -1.0, -0.4)),
        }
    }

    fn effector(&self, e: Effector) -> Vec3 {
        match e {
            Effector::Palm => self.palm,
            Effector::IndexTip => self.tip,
        }
    }
}

/// A resting arm's shoulder, elbow and wrist rotations (a slight natural bend, the palm
/// turned in toward the thigh; no IK), from the shoulder's rotation without it. The hand's
/// rotation here is what [`Facing::Rest`] means ([`RestArm`]).
fn resting_arm(shoulder: Quat, side: Side) -> (Quat, Quat, Quat) {
    (
        shoulder * Quat::from_rotation_z(-side.sign() * 0.06),
        Quat::from_rotation_x(-0.15),
        Quat::from_rotation_y(-side.sign() * std::f32::consts::FRAC_PI_2),
    )
}
