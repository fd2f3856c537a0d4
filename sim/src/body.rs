//! A procedural human: skeleton, rigid triangle-mesh segments, hand poses, two-bone arm IK.
//!
//! ## Frames
//! The body frame has X toward the person's **left**, Y **up**, Z **forward** (the way the
//! person faces), origin at the pelvis centre. In the rest pose (every local rotation the
//! identity) the person stands straight, arms hanging, palms forward (anatomical position).
//! Every segment's mesh is built in its joint's frame.
//!
//! ## Proportions
//! Segment lengths are fractions of body height from Winter, *Biomechanics and Motor Control
//! of Human Movement* (4th ed., table 4.1; after Drillis & Contini): shoulder height 0.818 H,
//! upper arm 0.186 H, forearm 0.146 H, thigh 0.245 H, shank 0.246 H, hand 0.108 H,
//! shoulder width 0.259 H. The hand is split into palm (0.55 of hand length) and fingers,
//! phalanges roughly 0.5 / 0.3 / 0.2 of each finger; girths are typical adult values
//! (assumed) scaled with height. Shoulder width and hand length can be set on their own.

use glam::{Affine3A, Mat3, Quat, Vec3};
use serde::{Deserialize, Serialize};

use crate::hand::{HandPose, INDEX};
use crate::ik::two_bone;
use crate::mesh::Mesh;
use crate::skeleton::Skeleton;
use crate::SimError;

/// A person's own left or right.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The person's left (appears on the image's right when they face the camera).
    Left,
    /// The person's right.
    Right,
}

impl Side {
    /// Both sides, left first.
    pub const BOTH: [Side; 2] = [Side::Left, Side::Right];
    /// `left` or `right`, as a scenario writes it.
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }

    /// 0 for left, 1 for right.
    pub fn index(self) -> usize {
        match self {
            Side::Left => 0,
            Side::Right => 1,
        }
    }
    /// +1 for left, −1 for right: the sign of the body-frame X of this side.
    pub fn sign(self) -> f32 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// Body size parameters, metres. In a scenario any may be left out: the height defaults to
/// 1.75 m and the other sizes to the average proportions of the height
/// ([`BodyParams::for_height`]), so `body = { height_m = 1.6 }` is a whole 1.6 m person.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(from = "BodySpec")]
pub struct BodyParams {
    /// Standing height.
    pub height_m: f32,
    /// Shoulder (biacromial) width.
    pub shoulder_width_m: f32,
    /// Hand length, wrist crease to the tip of the middle finger.
    pub hand_length_m: f32,
}

/// [`BodyParams`] as written, with the sizes left out derived from the height.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BodySpec {
    height_m: Option<f32>,
    shoulder_width_m: Option<f32>,
    hand_length_m: Option<f32>,
}

impl From<BodySpec> for BodyParams {
    fn from(s: BodySpec) -> Self {
        let average = Self::for_height(s.height_m.unwrap_or(1.75));
        Self {
            height_m: average.height_m,
            shoulder_width_m: s.shoulder_width_m.unwrap_or(average.shoulder_width_m),
            hand_length_m: s.hand_length_m.unwrap_or(average.hand_length_m),
        }
    }
}

impl Default for BodyParams {
    fn default() -> Self {
        Self::for_height(1.75)
    }
}

impl BodyParams {
    /// Average proportions for a standing height (Winter's fractions).
    pub fn for_height(height_m: f32) -> Self {
        Self {
            height_m,
            shoulder_width_m: 0.259 * height_m,
            hand_length_m: 0.108 * height_m,
        }
    }

    /// Checks that the sizes are those of a plausible adult or child (0.9–2.3 m tall,
    /// shoulders 0.15–0.35 of height, hand 0.07–0.14 of height).
    pub fn validate(&self) -> Result<(), SimError> {
        let h = self.height_m;
        let bad = |what: &str, v: f32, range: &str| {
            Err(SimError::invalid(
                format!("people.body.{what}"),
                format!("{v} m"),
                range,
            ))
        };
        if !(0.9..=2.3).contains(&h) {
            return bad("height_m", h, "0.9 to 2.3");
        }
        if !(0.15 * h..=0.35 * h).contains(&self.shoulder_width_m) {
            return bad(
                "shoulder_width_m",
                self.shoulder_width_m,
                "0.15 to 0.35 of the height",
            );
        }
        if !(0.07 * h..=0.14 * h).contains(&self.hand_length_m) {
            return bad(
                "hand_length_m",
                self.hand_length_m,
                "0.07 to 0.14 of the height",
            );
        }
        Ok(())
    }
}

/// What a segment belongs to (for the ground-truth label image).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// Torso, head, legs.
    Body,
    /// Upper arm or forearm of one side.
    Arm(Side),
    /// Palm or finger of one hand.
    Hand(Side),
}

/// A rigid piece of the body, its mesh in its joint's frame.
#[derive(Debug, Clone)]
pub struct Segment {
    /// Name (`"l_index_2"`).
    pub name: String,
    /// The joint it moves with.
    pub joint: usize,
    /// Geometry in the joint frame.
    pub mesh: Mesh,
    /// Body, arm or hand.
    pub part: Part,
}

/// Joint indices of the named joints, per side where there are two (left first).
#[derive(Debug, Clone, Default)]
#[allow(missing_docs)]
pub struct JointIds {
    pub pelvis: usize,
    pub spine: usize,
    pub neck: usize,
    pub head: usize,
    pub shoulder: [usize; 2],
    pub elbow: [usize; 2],
    pub wrist: [usize; 2],
    /// Per side, finger (thumb first) and joint (proximal first).
    pub finger: [[[usize; 3]; 5]; 2],
    pub hip: [usize; 2],
    pub knee: [usize; 2],
    pub ankle: [usize; 2],
}

/// Which point of the hand a reach places at the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Effector {
    /// The centre of the palm.
    Palm,
    /// The tip of the index finger.
    IndexTip,
}

/// Derived dimensions the posing code needs.
#[derive(Debug, Clone, Copy, Default)]
pub struct Dims {
    /// Upper arm, shoulder to elbow, m.
    pub upper_arm: f32,
    /// Forearm, elbow to wrist, m.
    pub forearm: f32,
    /// Palm length, wrist to the middle finger's knuckle, m.
    pub palm_length: f32,
    /// Pelvis centre above the floor, m.
    pub pelvis_height: f32,
    /// Index fingertip: length of the distal bone plus its end radius, m.
    pub index_tip: f32,
}

/// The procedural human.
#[derive(Debug, Clone)]
pub struct BodyModel {
    /// Sizes it was built for.
    pub params: BodyParams,
    /// The joint tree.
    pub skeleton: Skeleton,
    /// The rigid segments.
    pub segments: Vec<Segment>,
    /// Named joints.
    pub joints: JointIds,
    /// Derived dimensions.
    pub dims: Dims,
}

/// Finger proportions: (length as a fraction of hand length, radius as a fraction of hand
/// length), thumb first.
const FINGERS: [(f32, f32); 5] = [
    (0.36, 0.056),
    (0.40, 0.047),
    (0.45, 0.048),
    (0.42, 0.045),
    (0.33, 0.040),
];
/// Bone split of each finger, proximal to distal.
const PHALANX_SPLIT: [f32; 3] = [0.48, 0.30, 0.22];

/// A capsule hanging from its joint along −Y.
fn limb(length: f32, r0: f32, r1: f32, segments: usize, rings: usize) -> Mesh {
    Mesh::capsule(length, r0, r1, segments, rings)
        .transformed(Affine3A::from_rotation_z(std::f32::consts::PI))
}

/// Body tessellation `detail` must lie within 0.1–4 (1.0 ≈ 22 000 triangles a person).
pub fn check_detail(detail: f32) -> Result<(), SimError> {
    if (0.1..=4.0).contains(&detail) {
        Ok(())
    } else {
        Err(SimError::invalid("detail", detail, "0.1 to 4"))
    }
}

impl BodyModel {
    /// Builds the body. `detail` scales the tessellation (1.0 gives about 22 000 triangles
    /// for one person, 1.2 about 31 000; 0.5 about a quarter of 1.0).
    pub fn new(params: BodyParams, detail: f32) -> Result<Self, SimError> {
        params.validate()?;
        check_detail(detail)?;
        let n = |base: usize| ((base as f32 * detail).round() as usize).max(4);
        let h = params.height_m;
        let hl = params.hand_length_m;
        let sw = params.shoulder_width_m;
        let pelvis_height = 0.56 * h;
        let shoulder_y = 0.818 * h - pelvis_height;
        let spine_y = 0.04 * h;
        let upper_arm = 0.186 * h;
        let forearm = 0.146 * h;
        let palm_length = 0.55 * hl;
        let palm_width = 0.45 * hl;
        let palm_thick = 0.14 * hl;

        let mut sk = Skeleton::default();
        let mut segs = Vec::new();
        let mut j = JointIds::default();
        let id = Quat::IDENTITY;
        let mut seg = |name: String, joint: usize, mesh: Mesh, part: Part| {
            segs.push(Segment {
                name,
                joint,
                mesh,
                part,
            })
        };

        j.pelvis = sk.add("pelvis", None, Vec3::ZERO, id);
        seg(
            "pelvis".into(),
            j.pelvis,
            Mesh::superellipsoid(
                Vec3::new(0.095 * h, 0.065 * h, 0.058 * h),
                0.6,
                0.7,
                n(40),
                n(20),
            )
            .transformed(Affine3A::from_translation(Vec3::new(0.0, -0.005 * h, 0.0))),
            Part::Body,
        );
        j.spine = sk.add("spine", Some(j.pelvis), Vec3::new(0.0, spine_y, 0.0), id);
        let torso_len = shoulder_y - spine_y + 0.02 * h;
        seg(
            "torso".into(),
            j.spine,
            Mesh::superellipsoid(
                Vec3::new(0.44 * sw, torso_len / 2.0, 0.062 * h),
                0.55,
                0.65,
                n(56),
                n(30),
            )
            .transformed(Affine3A::from_translation(Vec3::new(
                0.0,
                torso_len / 2.0,
                0.0,
            ))),
            Part::Body,
        );
        j.neck = sk.add(
            "neck",
            Some(j.spine),
            Vec3::new(0.0, shoulder_y - spine_y, -0.005 * h),
            id,
        );
        seg(
            "neck".into(),
            j.neck,
            Mesh::capsule(0.045 * h, 0.03 * h, 0.028 * h, n(24), n(5)),
            Part::Body,
        );
        j.head = sk.add("head", Some(j.neck), Vec3::new(0.0, 0.055 * h, 0.0), id);
        seg(
            "head".into(),
            j.head,
            Mesh::superellipsoid(
                Vec3::new(0.045 * h, 0.066 * h, 0.056 * h),
                0.9,
                0.9,
                n(40),
                n(24),
            )
            .transformed(Affine3A::from_translation(Vec3::new(
                0.0,
                0.055 * h,
                0.008 * h,
            ))),
            Part::Body,
        );

        for side in Side::BOTH {
            let s = side.sign();
            let si = side.index();
            let pre = if si == 0 { "l" } else { "r" };
            let sh = sk.add(
                &format!("{pre}_shoulder"),
                Some(j.spine),
                Vec3::new(
                    s * (sw / 2.0 - 0.022 * h),
                    shoulder_y - spine_y - 0.012 * h,
                    0.0,
                ),
                id,
            );
            j.shoulder[si] = sh;
            seg(
                format!("{pre}_upper_arm"),
                sh,
                limb(upper_arm, 0.027 * h, 0.021 * h, n(28), n(7)),
                Part::Arm(side),
            );
            let el = sk.add(
                &format!("{pre}_elbow"),
                Some(sh),
                Vec3::new(0.0, -upper_arm, 0.0),
                id,
            );
            j.elbow[si] = el;
            seg(
                format!("{pre}_forearm"),
                el,
                limb(forearm, 0.02 * h, 0.0145 * h, n(28), n(7)),
                Part::Arm(side),
            );
            let wr = sk.add(
                &format!("{pre}_wrist"),
                Some(el),
                Vec3::new(0.0, -forearm, 0.0),
                id,
            );
            j.wrist[si] = wr;
            seg(
                format!("{pre}_palm"),
                wr,
                Mesh::superellipsoid(
                    Vec3::new(palm_width / 2.0, palm_length / 2.0, palm_thick / 2.0),
                    0.45,
                    0.35,
                    n(32),
                    n(16),
                )
                .transformed(Affine3A::from_translation(Vec3::new(
                    0.0,
                    -palm_length / 2.0,
                    0.0,
                ))),
                Part::Hand(side),
            );
            for (f, &(len_frac, r_frac)) in FINGERS.iter().enumerate() {
                let (base, rest) = if f == 0 {
                    (
                        Vec3::new(
                            s * 0.36 * palm_width,
                            -0.22 * palm_length,
                            0.25 * palm_thick,
                        ),
                        Quat::from_rotation_z(s * 0.55) * Quat::from_rotation_y(-s * 0.9),
                    )
                } else {
                    let x = [0.0, 0.37, 0.12, -0.13, -0.37][f] * palm_width;
                    let y = [0.0, 0.97, 1.0, 0.96, 0.88][f] * palm_length;
                    (Vec3::new(s * x, -y, 0.0), id)
                };
                let len = len_frac * hl;
                let r = r_frac * hl;
                let mut parent = wr;
                let mut offset = base;
                for (k, split) in PHALANX_SPLIT.iter().enumerate() {
                    let bone = split * len;
                    let r0 = r * (1.0 - 0.08 * k as f32);
                    let r1 = r * (1.0 - 0.08 * (k + 1) as f32);
                    // The distal bone ends in its cap, so its joint-to-tip length is bone.
                    let mesh_len = if k == 2 {
                        (bone - r1).max(0.2 * bone)
                    } else {
                        bone
                    };
                    let jt = sk.add(
                        &format!("{pre}_finger{f}_{k}"),
                        Some(parent),
                        offset,
                        if k == 0 { rest } else { id },
                    );
                    j.finger[si][f][k] = jt;
                    seg(
                        format!("{pre}_finger{f}_{k}"),
                        jt,
                        limb(mesh_len, r0, r1, n(14), n(4)),
                        Part::Hand(side),
                    );
                    parent = jt;
                    offset = Vec3::new(0.0, -bone, 0.0);
                }
            }
            let hip = sk.add(
                &format!("{pre}_hip"),
                Some(j.pelvis),
                Vec3::new(s * 0.05 * h, -0.03 * h, 0.0),
                id,
            );
            j.hip[si] = hip;
            let thigh = 0.245 * h;
            let shank = 0.246 * h;
            seg(
                format!("{pre}_thigh"),
                hip,
                limb(thigh, 0.045 * h, 0.03 * h, n(28), n(6)),
                Part::Body,
            );
            let knee = sk.add(
                &format!("{pre}_knee"),
                Some(hip),
                Vec3::new(0.0, -thigh, 0.0),
                id,
            );
            j.knee[si] = knee;
            seg(
                format!("{pre}_shank"),
                knee,
                limb(shank, 0.029 * h, 0.02 * h, n(24), n(6)),
                Part::Body,
            );
            let ankle = sk.add(
                &format!("{pre}_ankle"),
                Some(knee),
                Vec3::new(0.0, -shank, 0.0),
                id,
            );
            j.ankle[si] = ankle;
            seg(
                format!("{pre}_foot"),
                ankle,
                Mesh::superellipsoid(
                    Vec3::new(0.03 * h, 0.02 * h, 0.07 * h),
                    0.5,
                    0.8,
                    n(20),
                    n(10),
                )
                .transformed(Affine3A::from_translation(Vec3::new(
                    0.0,
                    -0.019 * h,
                    0.04 * h,
                ))),
                Part::Body,
            );
        }
        let index_tip = PHALANX_SPLIT[2] * FINGERS[INDEX].0 * hl;
        Ok(Self {
            params,
            skeleton: sk,
            segments: segs,
            joints: j,
            dims: Dims {
                upper_arm,
                forearm,
                palm_length,
                pelvis_height,
                index_tip,
            },
        })
    }

    /// Total triangles over all segments.
    pub fn triangle_count(&self) -> usize {
        self.segments.iter().map(|s| s.mesh.triangle_count()).sum()
    }

    /// Local rotations of the rest pose (all identity).
    pub fn rest_pose(&self) -> Vec<Quat> {
        vec![Quat::IDENTITY; self.skeleton.len()]
    }

    /// Writes the finger angles of `hand` into the pose's local rotations.
    pub fn set_hand(&self, local: &mut [Quat], side: Side, hand: &HandPose) {
        let s = side.sign();
        for f in 0..5 {
            for k in 0..3 {
                let flex = Quat::from_rotation_x(-hand.flex[f][k]);
                local[self.joints.finger[side.index()][f][k]] = if k == 0 {
                    Quat::from_rotation_z(s * hand.spread[f]) * flex
                } else {
                    flex
                };
            }
        }
    }

    /// The effector point in the wrist's frame for the pose's current finger angles.
    pub fn effector_in_wrist(&self, local: &[Quat], side: Side, effector: Effector) -> Vec3 {
        match effector {
            Effector::Palm => Vec3::new(0.0, -self.dims.palm_length / 2.0, 0.0),
            Effector::IndexTip => {
                let chain = self.joints.finger[side.index()][INDEX];
                let mut m = Affine3A::IDENTITY;
                for &jt in &chain {
                    let joint = &self.skeleton.joints[jt];
                    m *= Affine3A::from_rotation_translation(joint.rest * local[jt], joint.offset);
                }
                m.transform_point3(Vec3::new(0.0, -self.dims.index_tip, 0.0))
            }
        }
    }

    /// The index fingertip in world coordinates, for world joint frames `world`.
    pub fn index_tip_world(&self, world: &[Affine3A], side: Side) -> Vec3 {
        let distal = self.joints.finger[side.index()][INDEX][2];
        world[distal].transform_point3(Vec3::new(0.0, -self.dims.index_tip, 0.0))
    }

    /// The palm centre in world coordinates.
    pub fn palm_world(&self, world: &[Affine3A], side: Side) -> Vec3 {
        world[self.joints.wrist[side.index()]].transform_point3(Vec3::new(
            0.0,
            -self.dims.palm_length / 2.0,
            0.0,
        ))
    }

    /// Inverse kinematics for one arm: sets the shoulder, elbow and wrist rotations in
    /// `local` so that the hand has world rotation `hand_world` and its `effector` lies at
    /// `target` (world). `world` must hold the frames of the current pose (at least the
    /// spine's); `pole` is a world direction the elbow bends toward. Returns false when the
    /// target is out of reach (the arm then stretches toward it).
    #[allow(clippy::too_many_arguments)]
    pub fn reach(
        &self,
        local: &mut [Quat],
        world: &[Affine3A],
        side: Side,
        target: Vec3,
        effector: Effector,
        hand_world: Quat,
        pole: Vec3,
    ) -> bool {
        let si = side.index();
        let (sh, el, wr) = (
            self.joints.shoulder[si],
            self.joints.elbow[si],
            self.joints.wrist[si],
        );
        let spine = world[self.joints.spine];
        let spine_rot = Quat::from_mat3(&Mat3::from(spine.matrix3));
        let shoulder_pos = spine.transform_point3(self.skeleton.joints[sh].offset);
        let wrist_target = target - hand_world * self.effector_in_wrist(local, side, effector);
        let pole = elbow_behind(pole, wrist_target - shoulder_pos, spine_rot * Vec3::Z);
        let sol = two_bone(
            shoulder_pos,
            wrist_target,
            self.dims.upper_arm,
            self.dims.forearm,
            pole,
        );
        let down = Vec3::NEG_Y;
        let upper_dir = (sol.elbow - shoulder_pos).normalize_or(spine_rot * down);
        let fore_dir = (sol.wrist - sol.elbow).normalize_or(upper_dir);
        let q_sh = Quat::from_rotation_arc(spine_rot * down, upper_dir) * spine_rot;
        let q_el = Quat::from_rotation_arc(q_sh * down, fore_dir) * q_sh;
        local[sh] = self.skeleton.local_for_world(sh, spine_rot, q_sh);
        local[el] = self.skeleton.local_for_world(el, q_sh, q_el);
        local[wr] = self.skeleton.local_for_world(wr, q_el, hand_world);
        sol.reached
    }
}

/// The direction the elbow bends toward, from the wished-for `pole`, so that the elbow
/// never comes out in front of the line from the shoulder to the wrist (`reach`, world) as
/// seen along the body's `forward` (world): a person reaching forward and up drops the
/// elbow under the arm, while "down" taken perpendicular to an upward reach would point
/// forward and put the elbow in front of the hand. Returns a direction perpendicular to
/// `reach` (what [`two_bone`] uses of its pole).
fn elbow_behind(pole: Vec3, reach: Vec3, forward: Vec3) -> Vec3 {
    let u = reach.normalize_or(Vec3::NEG_Y);
    let perp = |d: Vec3| d - u * d.dot(u);
    let v = perp(pole);
    let ahead = v.dot(forward);
    let back = perp(-forward);
    let back_len = back.dot(-forward);
    if ahead <= 0.0 || back_len < 1e-4 {
        return v;
    }
    // Add as much of "backward" (perpendicular to the reach) as cancels the forward part.
    v + back * (ahead / back_len)
}

/// A hand rotation (world) from the direction its fingers point and the direction its palm
/// faces (both world; the palm direction is made perpendicular to the fingers).
pub fn hand_rotation(fingers: Vec3, palm_facing: Vec3) -> Quat {
    let y = -fingers.normalize_or(Vec3::NEG_Y);
    let mut z = palm_facing - y * palm_facing.dot(y);
    if z.length_squared() < 1e-8 {
        z = y.any_orthonormal_vector();
    }
    let z = z.normalize();
    let x = y.cross(z);
    Quat::from_mat3(&Mat3::from_cols(x, y, z)).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::HandShape;

    #[test]
    fn sizes_left_out_follow_the_height() {
        let parse = |json: &str| serde_json::from_str::<BodyParams>(json);
        assert_eq!(
            parse(r#"{"height_m": 1.6}"#).expect("height"),
            BodyParams::for_height(1.6)
        );
        let b = parse(r#"{"height_m": 1.6, "hand_length_m": 0.25}"#).expect("hand");
        assert_eq!((b.hand_length_m, b.shoulder_width_m), (0.25, 0.259 * 1.6));
        assert!(b.validate().is_err(), "an impossible hand is still refused");
        assert_eq!(parse("{}").expect("empty"), BodyParams::default());
        assert!(
            parse(r#"{"height": 1.6}"#).is_err(),
            "unknown keys are refused"
        );
    }

    #[test]
    fn proportions_follow_the_parameters() {
        let b = BodyModel::new(BodyParams::default(), 1.0).expect("body");
        let tris = b.triangle_count();
        assert!((18_000..26_000).contains(&tris), "{tris} triangles");
        let mut world = vec![Affine3A::IDENTITY; b.skeleton.len()];
        let root = Affine3A::from_translation(Vec3::new(0.0, b.dims.pelvis_height, 0.0));
        b.skeleton.forward(root, &b.rest_pose(), &mut world);
        // Head top near the standing height, feet near the floor.
        let (mut lo, mut hi) = (f32::MAX, f32::MIN);
        for s in &b.segments {
            for &p in &s.mesh.positions {
                let y = world[s.joint].transform_point3(p).y;
                lo = lo.min(y);
                hi = hi.max(y);
            }
        }
        assert!((hi - 1.75).abs() < 0.05, "top {hi}");
        assert!(lo.abs() < 0.05, "bottom {lo}");
        // Hand length: wrist to the middle fingertip in the rest pose (straight fingers).
        let hand = BodyModel::new(
            BodyParams {
                hand_length_m: 0.21,
                ..BodyParams::default()
            },
            0.5,
        )
        .expect("body");
        let mut local = hand.rest_pose();
        let straight = HandPose {
            flex: [[0.0; 3]; 5],
            spread: [0.0; 5],
        };
        hand.set_hand(&mut local, Side::Left, &straight);
        let mut w = vec![Affine3A::IDENTITY; hand.skeleton.len()];
        hand.skeleton.forward(Affine3A::IDENTITY, &local, &mut w);
        let wrist = Vec3::from(w[hand.joints.wrist[0]].translation);
        let mid_distal = w[hand.joints.finger[0][2][2]];
        let tip = mid_distal.transform_point3(Vec3::new(
            0.0,
            -PHALANX_SPLIT[2] * FINGERS[2].0 * 0.21,
            0.0,
        ));
        assert!(
            ((wrist - tip).length() - 0.21).abs() < 0.01,
            "{}",
            (wrist - tip).length()
        );
    }

    #[test]
    fn reach_puts_the_fingertip_on_the_target() {
        let b = BodyModel::new(BodyParams::default(), 0.5).expect("body");
        let mut local = b.rest_pose();
        b.set_hand(
            &mut local,
            Side::Right,
            &HandPose::from_shape(HandShape::Point),
        );
        let mut world = vec![Affine3A::IDENTITY; b.skeleton.len()];
        let root = Affine3A::IDENTITY;
        b.skeleton.forward(root, &local, &mut world);
        let target = Vec3::new(-0.15, 0.25, 0.45);
        let q = hand_rotation(Vec3::Z, Vec3::NEG_Y);
        assert!(b.reach(
            &mut local,
            &world,
            Side::Right,
            target,
            Effector::IndexTip,
            q,
            Vec3::new(-1.0, -1.0, 0.0)
        ));
        b.skeleton.forward(root, &local, &mut world);
        let tip = b.index_tip_world(&world, Side::Right);
        assert!((tip - target).length() < 1e-4, "{tip} vs {target}");
        // Out of reach: reported, and the arm points at the target.
        assert!(!b.reach(
            &mut local,
            &world,
            Side::Right,
            Vec3::new(0.0, 0.3, 3.0),
            Effector::Palm,
            q,
            Vec3::NEG_Y
        ));
    }
}
