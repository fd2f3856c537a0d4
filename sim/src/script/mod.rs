//! Motion scripts: keyframed hand targets with easing, and the named gestures built on them.
//!
//! Positions are in the camera frame (x right, y down, z forward, metres). A [`HandTrack`]
//! is a time-ordered list of [`HandKey`]s; between two keys the target moves along a
//! straight line with the later key's [`Ease`], the hand shape blends and the hand turns.
//! Before its first key and after its last a track holds still. A key without a target
//! means "arm at rest, hanging by the side".
//!
//! [`Gesture`]s expand into keys: a tap pushes the fingertip through a point and back, a
//! flick moves faster than 2 m/s, and so on. Each gesture starts from wherever the hand was.

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};

use crate::body::{hand_rotation, Effector, Side};
use crate::hand::HandShape;
use crate::SimError;

mod gesture;
pub use gesture::{Gesture, MAX_TURNS};

/// How a move between two keys speeds up and slows down.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Ease {
    /// Constant speed.
    Linear,
    /// Smooth start and stop (cubic smoothstep).
    #[default]
    InOut,
    /// Smooth start, abrupt stop.
    In,
    /// Abrupt start, smooth stop.
    Out,
}

impl Ease {
    /// Maps progress `s ∈ [0, 1]` to eased progress.
    pub fn apply(self, s: f32) -> f32 {
        let s = s.clamp(0.0, 1.0);
        match self {
            Ease::Linear => s,
            Ease::InOut => s * s * (3.0 - 2.0 * s),
            Ease::In => s * s,
            Ease::Out => 1.0 - (1.0 - s) * (1.0 - s),
        }
    }

    /// The eased curve's steepest slope (peak speed over mean speed), or `None` for a
    /// linear move.
    pub fn peak_rate(self) -> Option<f32> {
        match self {
            Ease::Linear => None,
            // d/ds of s²(3 − 2s) is 6s(1 − s): 1.5 at s = ½.
            Ease::InOut => Some(1.5),
            Ease::In | Ease::Out => Some(2.0),
        }
    }
}

/// Which way the hand is turned, in the person's own frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Facing {
    /// Fingers toward the target direction (roughly forward), palm down: pointing.
    #[default]
    Forward,
    /// Fingers up, palm toward the front: a "stop" or push.
    PalmForward,
    /// Hanging by the side: fingers down, palm toward the thigh, as the resting arm holds
    /// it.
    Rest,
    /// Fingers along the arm's reach (from the shoulder to the target), palm down: reaching
    /// out for something.
    Along,
}

impl Facing {
    /// The hand's rotation for this facing in the person's own frame (x to their left, y
    /// up, z forward), with the reach taken straight ahead: what the speed limit measures
    /// a turn of the hand by.
    pub fn nominal(self, side: Side) -> Quat {
        let (fingers, palm) = match self {
            Facing::Forward => (Vec3::Z, Vec3::NEG_Y),
            Facing::PalmForward => (Vec3::Y, Vec3::Z),
            Facing::Rest => (Vec3::NEG_Y, Vec3::new(-side.sign(), 0.0, 0.0)),
            Facing::Along => (Vec3::new(side.sign(), 0.0, 1.0).normalize(), Vec3::NEG_Y),
        };
        hand_rotation(fingers, palm)
    }
}

/// One keyframe of a hand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandKey {
    /// Time, seconds from the start of the scenario.
    pub t: f32,
    /// Where the effector should be (camera frame); `None` for the arm at rest.
    pub target: Option<Vec3>,
    /// Which point of the hand goes to the target.
    pub effector: Effector,
    /// Hand shape at this key.
    pub shape: HandShape,
    /// Hand orientation at this key.
    pub facing: Facing,
    /// Easing of the move that arrives at this key.
    pub ease: Ease,
}

/// The state of a hand at one instant, sampled from a track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandSample {
    /// Previous key's target, next key's target and the eased progress between them.
    pub from: Option<Vec3>,
    /// Target being moved to.
    pub to: Option<Vec3>,
    /// Eased progress from `from` to `to`, 0–1.
    pub s: f32,
    /// Effectors of the key moved from and the key moved to: the point of the hand each
    /// key's target places.
    pub effectors: (Effector, Effector),
    /// Shapes to blend by `s`.
    pub shapes: (HandShape, HandShape),
    /// Facings to blend by `s`.
    pub facings: (Facing, Facing),
}

/// The keyframes of one hand.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HandTrack {
    keys: Vec<HandKey>,
}

impl HandTrack {
    /// The keys, in time order.
    pub fn keys(&self) -> &[HandKey] {
        &self.keys
    }

    /// Adds a key, keeping time order (a key at the same time as another goes after it;
    /// times within [`SAME_TIME_S`] count as the same, so `0.3 + 0.6` is not after `0.9`).
    pub fn push(&mut self, key: HandKey) {
        let at = self.keys.partition_point(|k| k.t <= key.t + SAME_TIME_S);
        self.keys.insert(at, key);
    }

    /// Slows every eased move between two targets down to at most
    /// [`MAX_FINGERTIP_SPEED_MPS`] at its peak, delaying the keys after it by what it
    /// lacked: a script that asks a hand to cross the screen between two taps gets the time
    /// a person needs. Linear moves (a flick, a circle's steps) keep their speed: they are
    /// the gesture itself.
    ///
    /// `rest_at(t, effector)` is where the hand's `effector` is at rest at time `t` (camera
    /// frame, m), so raising a hand from rest and lowering it are held to the same speed.
    ///
    /// A move that turns the hand while it places the palm swings the fingertip round the
    /// palm too: the way counted is the placed point's plus the turn's angle (between the
    /// facings' nominal rotations, [`Facing::nominal`]) times `tip_radius_m`, the distance
    /// from the palm's centre to the fingertip. A fingertip placed by the IK does not swing.
    pub fn limit_speed(
        &mut self,
        side: Side,
        tip_radius_m: f32,
        rest_at: impl Fn(f32, Effector) -> Vec3,
    ) {
        let mut delay = 0.0;
        for i in 1..self.keys.len() {
            let (a, b) = (self.keys[i - 1], self.keys[i]);
            self.keys[i].t += delay;
            let (from, to) = match (a.target, b.target) {
                (Some(from), Some(to)) => (from, to),
                (None, Some(to)) => (rest_at(a.t, b.effector), to),
                (Some(from), None) => (from, rest_at(b.t, a.effector)),
                (None, None) => continue,
            };
            let Some(peak) = b.ease.peak_rate() else {
                continue;
            };
            let palm_placed = a.effector == Effector::Palm && b.effector == Effector::Palm;
            let swing = if palm_placed {
                let turn = a.facing.nominal(side).angle_between(b.facing.nominal(side));
                turn * tip_radius_m
            } else {
                0.0
            };
            let needed = (from.distance(to) + swing) * peak / MAX_FINGERTIP_SPEED_MPS;
            let span = self.keys[i].t - self.keys[i - 1].t;
            if span < needed {
                self.keys[i].t += needed - span;
                delay += needed - span;
            }
        }
    }

    /// The last key at or before `t`, if any.
    pub fn last_before(&self, t: f32) -> Option<&HandKey> {
        self.keys.iter().rev().find(|k| k.t <= t)
    }

    /// Samples the track at time `t` (seconds).
    pub fn sample(&self, t: f32) -> HandSample {
        let rest = HandSample {
            from: None,
            to: None,
            s: 1.0,
            effectors: (Effector::Palm, Effector::Palm),
            shapes: (HandShape::Open, HandShape::Open),
            facings: (Facing::Rest, Facing::Rest),
        };
        let hold = |k: &HandKey| HandSample {
            from: k.target,
            to: k.target,
            s: 1.0,
            effectors: (k.effector, k.effector),
            shapes: (k.shape, k.shape),
            facings: (k.facing, k.facing),
        };
        let next = self.keys.partition_point(|k| k.t <= t);
        match (
            next.checked_sub(1).map(|i| &self.keys[i]),
            self.keys.get(next),
        ) {
            (None, None) => rest,
            (None, Some(first)) => hold(first),
            (Some(last), None) => hold(last),
            (Some(a), Some(b)) => {
                let span = (b.t - a.t).max(1e-6);
                let s = b.ease.apply((t - a.t) / span);
                HandSample {
                    from: a.target,
                    to: b.target,
                    s,
                    effectors: (a.effector, b.effector),
                    shapes: (a.shape, b.shape),
                    facings: (a.facing, b.facing),
                }
            }
        }
    }
}

/// Time a hand takes to come up from rest to a gesture's first point, s.
pub const RAISE_S: f32 = 0.5;

/// Peak fingertip speed of a move between gestures, m/s. Fast aimed arm movements peak
/// at 1–2 m/s (e.g. Flash & Hogan 1985, reaching; Fitts-task pointing), so 2 m/s is a
/// quick but human transition. A scripted [`Gesture::Flick`] may go faster: it is a
/// deliberately sudden move.
pub const MAX_FINGERTIP_SPEED_MPS: f32 = 2.0;

/// Key times closer than this are the same time, s.
pub const SAME_TIME_S: f32 = 1e-4;

/// Builds one track per hand (left, right) from gestures, in start order (as written: the
/// person building them holds the moves to a person's speed, [`HandTrack::limit_speed`]).
///
/// A hand's gestures may follow each other without a gap but not overlap: a gesture that
/// starts before the hand's previous one has ended is refused (their keys would interleave,
/// the hand jumping between the two: scaling a tap grid's durations by 1.1 moved its
/// touches 30 mm).
pub fn tracks_from_gestures(gestures: &[Gesture]) -> Result<[HandTrack; 2], SimError> {
    let mut order: Vec<&Gesture> = gestures.iter().collect();
    order.sort_by(|a, b| a.start_s().total_cmp(&b.start_s()));
    let mut tracks = [HandTrack::default(), HandTrack::default()];
    let mut last: [Option<(&Gesture, f32)>; 2] = [None, None];
    for g in order {
        g.validate()?;
        let hand = g.hand().index();
        if let Some((prev, end)) = last[hand].filter(|&(_, end)| g.start_s() < end - SAME_TIME_S) {
            return Err(SimError::invalid(
                "people.gestures.start_s",
                format!(
                    "{} (a {} of the {} hand)",
                    g.start_s(),
                    g.kind(),
                    g.hand().name()
                ),
                format!(
                    "at least {end:.3} s: the {} hand's {} starting at {} s ends then; one \
                     hand's gestures may not overlap",
                    prev.hand().name(),
                    prev.kind(),
                    prev.start_s()
                ),
            ));
        }
        last[hand] = Some((g, g.end_s()));
        g.add_to(&mut tracks[hand]);
    }
    Ok(tracks)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gesture_that_starts_before_the_same_hands_last_one_ends_is_refused() {
        let tap = |hand, start_s| Gesture::Tap {
            hand,
            at: [0.0, 0.0, 1.0],
            start_s,
            duration_s: 0.6,
            hover_m: 0.06,
            push_m: 0.025,
        };
        // Abutting (0.3 + 0.6 = 0.9), and the other hand overlapping: both fine.
        let ok = [
            tap(Side::Right, 0.3),
            tap(Side::Right, 0.9),
            tap(Side::Left, 0.5),
        ];
        assert!(tracks_from_gestures(&ok).is_ok());
        let e = tracks_from_gestures(&[tap(Side::Right, 0.3), tap(Side::Right, 0.85)])
            .expect_err("overlap");
        let text = e.to_string();
        for part in ["start_s", "0.85", "right", "0.900", "0.3 s", "overlap"] {
            assert!(text.contains(part), "{part:?} in {text}");
        }
        let flick = Gesture::Flick {
            hand: Side::Left,
            from: [0.0, 0.0, 1.0],
            to: [0.5, 0.0, 1.0],
            start_s: 1.0,
            speed_mps: 2.5,
        };
        assert!((flick.end_s() - 1.2).abs() < 1e-3, "0.5 m at 2.5 m/s");
        assert!(tracks_from_gestures(&[flick, tap(Side::Left, 1.1)]).is_err());
    }

    /// `kind()` names each gesture as a scenario writes it (its serde tag).
    #[test]
    fn each_gesture_kind_is_named_as_written() {
        let at = r#""at": [0.0, 0.0, 1.0], "duration_s": 0.5"#;
        let ends = r#""from": [0.0, 0.0, 1.0], "to": [0.2, 0.0, 1.0]"#;
        let fields = [
            ("tap", at.to_string()),
            ("swipe", format!(r#"{ends}, "duration_s": 0.5"#)),
            (
                "circle",
                r#""center": [0.0, 0.0, 1.0], "radius_m": 0.1, "duration_s": 1.0"#.into(),
            ),
            ("hold", at.into()),
            ("hover", at.into()),
            ("flick", ends.into()),
            ("push", at.into()),
            ("shape", r#""shape": "fist""#.into()),
            ("rest", r#""duration_s": 0.5"#.into()),
            ("wave", at.into()),
            ("reach", at.into()),
            ("open_palm", at.into()),
        ];
        for (kind, rest) in fields {
            let json = format!(r#"{{"kind": "{kind}", "hand": "left", "start_s": 0.0, {rest}}}"#);
            let g: Gesture = serde_json::from_str(&json).expect(&json);
            assert_eq!(g.kind(), kind);
            assert_eq!(g.duration_s().is_none(), kind == "flick", "{kind}");
        }
    }

    #[test]
    fn easing_is_monotone_and_pinned_at_the_ends() {
        for e in [Ease::Linear, Ease::InOut, Ease::In, Ease::Out] {
            assert_eq!(e.apply(0.0), 0.0);
            assert_eq!(e.apply(1.0), 1.0);
            let mut last = 0.0;
            for i in 1..=100 {
                let v = e.apply(i as f32 / 100.0);
                assert!(v >= last);
                last = v;
            }
        }
    }

    #[test]
    fn abutting_gestures_keep_their_order_and_moves_keep_a_persons_speed() {
        // 0.3 + 0.6 is 0.90000004 in f32: the hover's end must still come before the hold.
        let hover = Gesture::Hover {
            hand: Side::Right,
            at: [-0.25, 0.0, 1.0],
            start_s: 0.3,
            duration_s: 0.6,
        };
        let hold = Gesture::Hold {
            hand: Side::Right,
            at: [0.25, 0.0, 0.92],
            start_s: 0.9,
            duration_s: 0.5,
        };
        let [_, mut right] = tracks_from_gestures(&[hover, hold]).expect("valid");
        let zs: Vec<f32> = right
            .keys()
            .iter()
            .filter_map(|k| k.target.map(|p| p.z))
            .collect();
        assert_eq!(zs, [1.0, 1.0, 0.92, 0.92]);
        // 0.5 m from the hover's end to the hold, asked in no time: slowed to 2 m/s at the
        // peak of the eased move, the hold kept as long as it was.
        right.limit_speed(Side::Right, 0.1, |_, _| Vec3::ZERO);
        let t: Vec<f32> = right.keys().iter().map(|k| k.t).collect();
        let needed = 0.5f32.hypot(0.08) * 1.5 / MAX_FINGERTIP_SPEED_MPS;
        assert!((t[3] - t[2] - needed).abs() < 1e-4, "{t:?}");
        assert!((t[4] - t[3] - 0.5).abs() < 1e-4, "{t:?}");
    }

    #[test]
    fn a_tap_pushes_through_its_point_and_comes_back() {
        let g = Gesture::Tap {
            hand: Side::Right,
            at: [0.0, 0.0, 0.8],
            start_s: 1.0,
            duration_s: 1.0,
            hover_m: 0.05,
            push_m: 0.02,
        };
        let [_, right] = tracks_from_gestures(&[g]).expect("valid");
        let z = |t: f32| {
            let s = right.sample(t);
            let (a, b) = (s.from.expect("target"), s.to.expect("target"));
            a.lerp(b, s.s).z
        };
        assert!((z(1.0) - 0.85).abs() < 1e-6);
        assert!((z(1.45) - 0.78).abs() < 1e-6);
        assert!((z(2.0) - 0.85).abs() < 1e-6);
        // Before the raise the arm is at rest.
        assert!(right.sample(0.2).to.is_none());
    }

    #[test]
    fn a_shape_change_blends_in_place() {
        let hold = Gesture::Hold {
            hand: Side::Left,
            at: [0.1, 0.0, 0.9],
            start_s: 0.0,
            duration_s: 1.0,
        };
        let fist = Gesture::Shape {
            hand: Side::Left,
            shape: HandShape::Fist,
            start_s: 1.0,
            duration_s: 0.4,
        };
        let [left, _] = tracks_from_gestures(&[hold, fist]).expect("valid");
        let mid = left.sample(1.2);
        assert_eq!(mid.shapes, (HandShape::Point, HandShape::Fist));
        assert!(mid.s > 0.0 && mid.s < 1.0);
        assert_eq!(mid.to, Some(Vec3::new(0.1, 0.0, 0.9)));
        assert_eq!(left.sample(2.0).shapes.1, HandShape::Fist);
    }

    #[test]
    fn a_flick_is_faster_than_two_metres_per_second() {
        let g = Gesture::Flick {
            hand: Side::Left,
            from: [0.0, 0.0, 0.9],
            to: [0.3, 0.0, 0.9],
            start_s: 0.0,
            speed_mps: 3.0,
        };
        let [left, _] = tracks_from_gestures(&[g]).expect("valid");
        let keys = left.keys();
        let (a, b) = (keys[keys.len() - 2], keys[keys.len() - 1]);
        let speed = a.target.expect("t").distance(b.target.expect("t")) / (b.t - a.t);
        assert!(speed >= 2.0 - 1e-4, "{speed}");
        let slow = Gesture::Flick {
            hand: Side::Left,
            from: [0.0, 0.0, 0.9],
            to: [0.3, 0.0, 0.9],
            start_s: 0.0,
            speed_mps: 1.0,
        };
        assert!(slow.validate().is_err());
    }
}
