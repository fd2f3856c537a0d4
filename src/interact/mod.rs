//! The paper's 3D mode (its section 5): the tracked hand moves virtual objects.
//!
//! The hand's 3D fingertip, from the depth frame and the camera's intrinsics, is mapped from
//! the interaction volume in front of the camera into a rapier3d [`world`] where a sphere
//! follows it and turns a phone on a hinge or pushes a box, through contacts only. The same
//! world runs twice, once driven by the tracker and once by the ground-truth fingertips;
//! the score is how far apart the objects end up over time (phone angle in degrees, box
//! position in mm) and whether each run did what the scenario intended (the phone turned
//! past 90°, the box pushed off the table).
//!
//! The mapping ([`InteractionSpec::to_world`]): the camera-frame point `centre_m` becomes
//! the centre of the table top; the user's right (camera −x, the user facing the camera) is
//! world +x, up (camera −y) is +y, and away from the camera (+z) is +z, toward the user;
//! metres are metres.

pub mod view;
pub mod world;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use vts_sim::{Side, Truth};
use vts_tracker::{Output, Side as TrackSide};

pub use world::{Layout, World, WorldState};

/// A scenario's `[interaction]` section.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InteractionSpec {
    /// The camera-frame point (m) that maps to the centre of the table top.
    pub centre_m: [f32; 3],
    /// The objects.
    #[serde(default, flatten)]
    pub layout: Layout,
}

impl InteractionSpec {
    /// A camera-frame point (m) in the world frame.
    pub fn to_world(&self, p: [f32; 3]) -> Vec3 {
        let c = self.centre_m;
        Vec3::new(-(p[0] - c[0]), -(p[1] - c[1]), p[2] - c[2])
    }

    /// A world point in the camera frame (m).
    pub fn to_camera(&self, w: Vec3) -> [f32; 3] {
        let c = self.centre_m;
        [c[0] - w.x, c[1] - w.y, c[2] + w.z]
    }

    /// Checks the centre and the layout.
    pub fn validate(&self) -> Result<(), String> {
        if !self.centre_m.iter().all(|v| v.is_finite()) || self.centre_m[2] <= 0.1 {
            return Err(format!(
                "centre_m {:?}; expected a point in front of the camera (z > 0.1 m)",
                self.centre_m
            ));
        }
        self.layout.validate()
    }
}

/// One run of the world: its state after every frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Run {
    /// Per frame, after the frame's physics steps.
    pub states: Vec<WorldState>,
    /// The largest turn of the phone, degrees (absolute).
    pub phone_turn_deg: f32,
    /// How far the box's centre ended below where it started, m.
    pub box_drop_m: f32,
}

impl Run {
    /// Whether the phone turned past 90°.
    pub fn phone_turned(&self) -> bool {
        self.phone_turn_deg > 90.0
    }

    /// Whether the box left the table (its centre ended more than 10 cm below its start).
    pub fn box_pushed_off(&self) -> bool {
        self.box_drop_m > 0.1
    }
}

/// The two runs compared.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InteractionScore {
    /// Driven by the ground-truth fingertips.
    pub truth: Run,
    /// Driven by the tracker's.
    pub tracked: Run,
    /// RMS over frames of |phone angle, tracked − truth|, degrees.
    pub phone_angle_error_rms_deg: f32,
    /// Its largest value, degrees.
    pub phone_angle_error_max_deg: f32,
    /// RMS over frames of the distance between the two runs' box centres, mm.
    pub box_position_error_rms_mm: f32,
    /// Its largest value, mm.
    pub box_position_error_max_mm: f32,
    /// Both runs turned the phone past 90° or neither did, and likewise for the box.
    pub outcomes_agree: bool,
}

/// Runs `hands(frame)` (camera-frame fingertips, m, left and right) through a world.
fn run(
    spec: &InteractionSpec,
    fps: f32,
    frames: usize,
    hands: impl Fn(usize) -> [Option<[f32; 3]>; 2],
) -> Run {
    let mut w = World::new(&spec.layout, fps);
    let start = w.state();
    let states: Vec<WorldState> = (0..frames)
        .map(|i| w.step_frame(hands(i).map(|h| h.map(|p| spec.to_world(p)))))
        .collect();
    let phone_turn_deg = states.iter().map(|s| s.phone_deg.abs()).fold(0.0, f32::max);
    let box_drop_m = states.last().map_or(0.0, |s| start.box_m[1] - s.box_m[1]);
    Run {
        states,
        phone_turn_deg,
        box_drop_m,
    }
}

/// How far apart two turns of the phone leave it, degrees in [0, 180]: the turn angle
/// counts whole turns, and a phone turned once more looks the same.
fn orientation_difference_deg(a: f32, b: f32) -> f32 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

/// The ground-truth fingertip of `side` in `t` (camera frame, m).
fn truth_tip(t: &Truth, side: Side) -> Option<[f32; 3]> {
    t.hands
        .iter()
        .find(|h| h.side == side)
        .map(|h| h.fingertip_m)
}

/// The tracker's fingertip of `side` in `o` (camera frame, m): the filtered position of the
/// hand on that side, while it is tracked.
fn tracked_tip(o: &Output, side: TrackSide) -> Option<[f32; 3]> {
    o.hands
        .iter()
        .find(|h| h.side == side)
        .map(|h| h.filtered_mm.map(|v| v / 1000.0))
}

/// Runs the world driven by the truth and by the tracker, and compares them.
pub fn score(
    spec: &InteractionSpec,
    truth: &[Truth],
    outputs: &[Output],
    fps: f32,
) -> InteractionScore {
    let n = truth.len().min(outputs.len());
    let by_truth = run(spec, fps, n, |i| {
        [
            truth_tip(&truth[i], Side::Left),
            truth_tip(&truth[i], Side::Right),
        ]
    });
    let by_tracker = run(spec, fps, n, |i| {
        [
            tracked_tip(&outputs[i], TrackSide::Left),
            tracked_tip(&outputs[i], TrackSide::Right),
        ]
    });
    let pairs = || by_truth.states.iter().zip(&by_tracker.states);
    let angle: Vec<f32> = pairs()
        .map(|(a, b)| orientation_difference_deg(a.phone_deg, b.phone_deg))
        .collect();
    let boxd: Vec<f32> = pairs()
        .map(|(a, b)| Vec3::from(a.box_m).distance(Vec3::from(b.box_m)) * 1000.0)
        .collect();
    let rms = |v: &[f32]| (v.iter().map(|x| x * x).sum::<f32>() / v.len().max(1) as f32).sqrt();
    let max = |v: &[f32]| v.iter().copied().fold(0.0, f32::max);
    InteractionScore {
        phone_angle_error_rms_deg: rms(&angle),
        phone_angle_error_max_deg: max(&angle),
        box_position_error_rms_mm: rms(&boxd),
        box_position_error_max_mm: max(&boxd),
        outcomes_agree: by_truth.phone_turned() == by_tracker.phone_turned()
            && by_truth.box_pushed_off() == by_tracker.box_pushed_off(),
        truth: by_truth,
        tracked: by_tracker,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_phone_a_whole_turn_ahead_looks_the_same() {
        assert!((orientation_difference_deg(370.0, 10.0)).abs() < 1e-3);
        assert!((orientation_difference_deg(-170.0, 170.0) - 20.0).abs() < 1e-3);
        assert!((orientation_difference_deg(90.0, -90.0) - 180.0).abs() < 1e-3);
        assert!((orientation_difference_deg(5.0, 35.0) - 30.0).abs() < 1e-3);
    }

    #[test]
    fn the_mapping_is_the_users_frame_and_round_trips() {
        let spec = InteractionSpec {
            centre_m: [0.0, 0.05, 1.1],
            layout: Layout::default(),
        };
        assert_eq!(spec.to_world([0.0, 0.05, 1.1]), Vec3::ZERO);
        // Camera −x is the user's right; camera −y is up; nearer the camera is −z.
        let w = spec.to_world([-0.1, -0.05, 1.0]);
        assert!((w - Vec3::new(0.1, 0.1, -0.1)).length() < 1e-6);
        let back = spec.to_camera(w);
        assert!((Vec3::from(back) - Vec3::new(-0.1, -0.05, 1.0)).length() < 1e-6);
    }
}
