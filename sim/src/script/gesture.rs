//! Gestures: the named movements a scenario scripts (tap, swipe, circle, hold, hover,
//! flick, push, shape, rest, wave, reach, open palm), each expanded into a hand's
//! keyframes ([`Gesture::add_to`]) after its values are checked ([`Gesture::validate`]).

use glam::Vec3;
use serde::{Deserialize, Serialize};

use super::{Ease, Facing, HandKey, HandTrack, RAISE_S};
use crate::body::{Effector, Side};
use crate::hand::HandShape;
use crate::SimError;

/// A named movement of one hand, expanded into keys by [`Gesture::add_to`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Gesture {
    /// Move the index fingertip to `hover_m` in front of `at`, push through `at` by
    /// `push_m` (toward the camera, −z) and come back.
    Tap {
        /// Which hand.
        hand: Side,
        /// The point the fingertip pushes through (camera frame, m).
        at: [f32; 3],
        /// Start time, s.
        start_s: f32,
        /// Whole tap, s.
        #[serde(default = "default_tap_s")]
        duration_s: f32,
        /// Distance behind `at` (away from the camera) where the push starts, m.
        #[serde(default = "default_hover_m")]
        hover_m: f32,
        /// How far past `at` the fingertip goes, m.
        #[serde(default = "default_push_m")]
        push_m: f32,
    },
    /// Move the index fingertip from `from` to `to`.
    Swipe {
        /// Which hand.
        hand: Side,
        /// Start point (m).
        from: [f32; 3],
        /// End point (m).
        to: [f32; 3],
        /// Start time, s.
        start_s: f32,
        /// Duration of the stroke, s.
        duration_s: f32,
    },
    /// Trace a circle in the plane z = `center.z` with the index fingertip.
    Circle {
        /// Which hand.
        hand: Side,
        /// Centre (m).
        center: [f32; 3],
        /// Radius (m).
        radius_m: f32,
        /// Start time, s.
        start_s: f32,
        /// Duration, s.
        duration_s: f32,
        /// Number of turns.
        #[serde(default = "one")]
        turns: f32,
    },
    /// Keep the fingertip at `at`.
    Hold {
        /// Which hand.
        hand: Side,
        /// Where (m).
        at: [f32; 3],
        /// Start time, s.
        start_s: f32,
        /// Duration, s.
        duration_s: f32,
    },
    /// Bring the fingertip to `at` and stay there, never pushing further (the scenario puts
    /// `at` between the planes).
    Hover {
        /// Which hand.
        hand: Side,
        /// Where (m).
        at: [f32; 3],
        /// Start time, s.
        start_s: f32,
        /// Duration, s.
        duration_s: f32,
    },
    /// A sudden jump of the fingertip from `from` to `to` at `speed_mps` (at least 2 m/s).
    Flick {
        /// Which hand.
        hand: Side,
        /// Start point (m).
        from: [f32; 3],
        /// End point (m).
        to: [f32; 3],
        /// Start time, s.
        start_s: f32,
        /// Speed, m/s.
        #[serde(default = "default_flick")]
        speed_mps: f32,
    },
    /// Push the open palm toward `at` (palm forward), as to stop something.
    Push {
        /// Which hand.
        hand: Side,
        /// Palm centre target (m).
        at: [f32; 3],
        /// Start time, s.
        start_s: f32,
        /// Duration, s.
        duration_s: f32,
    },
    /// Change the hand's shape (open, point, fist) where it is, blending over `duration_s`.
    Shape {
        /// Which hand.
        hand: Side,
        /// The shape to take.
        shape: HandShape,
        /// Start time, s.
        start_s: f32,
        /// Blend time, s.
        #[serde(default = "default_shape_s")]
        duration_s: f32,
    },
    /// Lower the arm to rest.
    Rest {
        /// Which hand.
        hand: Side,
        /// Start time, s.
        start_s: f32,
        /// Time to get there, s.
        #[serde(default = "default_rest_s")]
        duration_s: f32,
    },
    /// Wave: the open palm, facing the camera, at `at` (the palm's centre), swung from side to
    /// side by `amplitude_m` either way, `waves` times (out and back is one).
    Wave {
        /// Which hand.
        hand: Side,
        /// Where the palm waves about (camera frame, m).
        at: [f32; 3],
        /// Start time, s.
        start_s: f32,
        /// How long the waving lasts, s.
        duration_s: f32,
        /// How many times the hand swings out and back.
        #[serde(default = "default_waves")]
        waves: f32,
        /// How far the palm swings to either side, m.
        #[serde(default = "default_wave_amplitude")]
        amplitude_m: f32,
    },
    /// Reach: the palm out to `at`, the fingers along the arm (a hand reaching sideways for
    /// something), held there for `duration_s`.
    Reach {
        /// Which hand.
        hand: Side,
        /// Where the palm's centre goes (camera frame, m).
        at: [f32; 3],
        /// Start time, s.
        start_s: f32,
        /// How long it stays, s.
        duration_s: f32,
    },
    /// Open palm: the open hand held up at `at` (the palm's centre), its palm toward the
    /// camera, still ("stop", or showing the hand).
    OpenPalm {
        /// Which hand.
        hand: Side,
        /// Where the palm's centre is (camera frame, m).
        at: [f32; 3],
        /// Start time, s.
        start_s: f32,
        /// How long it stays, s.
        duration_s: f32,
    },
}

/// Most turns a circle gesture makes, and most waves a wave makes.
pub const MAX_TURNS: f32 = 100.0;

fn default_tap_s() -> f32 {
    0.8
}
fn default_hover_m() -> f32 {
    0.06
}
fn default_push_m() -> f32 {
    0.025
}
fn one() -> f32 {
    1.0
}
fn default_flick() -> f32 {
    2.5
}
fn default_rest_s() -> f32 {
    0.6
}
fn default_shape_s() -> f32 {
    0.3
}
fn default_waves() -> f32 {
    3.0
}
fn default_wave_amplitude() -> f32 {
    0.1
}

impl Gesture {
    /// The hand the gesture moves.
    pub fn hand(&self) -> Side {
        match self {
            Gesture::Tap { hand, .. }
            | Gesture::Swipe { hand, .. }
            | Gesture::Circle { hand, .. }
            | Gesture::Hold { hand, .. }
            | Gesture::Hover { hand, .. }
            | Gesture::Flick { hand, .. }
            | Gesture::Push { hand, .. }
            | Gesture::Shape { hand, .. }
            | Gesture::Rest { hand, .. }
            | Gesture::Wave { hand, .. }
            | Gesture::Reach { hand, .. }
            | Gesture::OpenPalm { hand, .. } => *hand,
        }
    }

    /// When the gesture starts, s.
    pub fn start_s(&self) -> f32 {
        match self {
            Gesture::Tap { start_s, .. }
            | Gesture::Swipe { start_s, .. }
            | Gesture::Circle { start_s, .. }
            | Gesture::Hold { start_s, .. }
            | Gesture::Hover { start_s, .. }
            | Gesture::Flick { start_s, .. }
            | Gesture::Push { start_s, .. }
            | Gesture::Shape { start_s, .. }
            | Gesture::Rest { start_s, .. }
            | Gesture::Wave { start_s, .. }
            | Gesture::Reach { start_s, .. }
            | Gesture::OpenPalm { start_s, .. } => *start_s,
        }
    }

    /// The gesture's `kind`, as a scenario writes it.
    pub fn kind(&self) -> &'static str {
        match self {
            Gesture::Tap { .. } => "tap",
            Gesture::Swipe { .. } => "swipe",
            Gesture::Circle { .. } => "circle",
            Gesture::Hold { .. } => "hold",
            Gesture::Hover { .. } => "hover",
            Gesture::Flick { .. } => "flick",
            Gesture::Push { .. } => "push",
            Gesture::Shape { .. } => "shape",
            Gesture::Rest { .. } => "rest",
            Gesture::Wave { .. } => "wave",
            Gesture::Reach { .. } => "reach",
            Gesture::OpenPalm { .. } => "open_palm",
        }
    }

    /// Its `duration_s`, as given or by default (`None`: a flick, timed by its speed).
    pub fn duration_s(&self) -> Option<f32> {
        match self {
            Gesture::Tap { duration_s, .. }
            | Gesture::Swipe { duration_s, .. }
            | Gesture::Circle { duration_s, .. }
            | Gesture::Hold { duration_s, .. }
            | Gesture::Hover { duration_s, .. }
            | Gesture::Push { duration_s, .. }
            | Gesture::Shape { duration_s, .. }
            | Gesture::Rest { duration_s, .. }
            | Gesture::Wave { duration_s, .. }
            | Gesture::Reach { duration_s, .. }
            | Gesture::OpenPalm { duration_s, .. } => Some(*duration_s),
            Gesture::Flick { .. } => None,
        }
    }

    /// When the gesture ends, s: its last key's time (its start plus its duration; a flick's
    /// from its length and speed).
    pub fn end_s(&self) -> f32 {
        let mut alone = HandTrack::default();
        self.add_to(&mut alone);
        alone.keys().last().map_or(self.start_s(), |k| k.t)
    }

    /// The points the gesture names (targets, ends, centre), camera frame, m.
    pub fn points(&self) -> Vec<[f32; 3]> {
        match self {
            Gesture::Tap { at, .. }
            | Gesture::Hold { at, .. }
            | Gesture::Hover { at, .. }
            | Gesture::Push { at, .. }
            | Gesture::Wave { at, .. }
            | Gesture::Reach { at, .. }
            | Gesture::OpenPalm { at, .. } => vec![*at],
            Gesture::Swipe { from, to, .. } | Gesture::Flick { from, to, .. } => vec![*from, *to],
            Gesture::Circle { center, .. } => vec![*center],
            Gesture::Shape { .. } | Gesture::Rest { .. } => vec![],
        }
    }

    /// Checks times, points, durations, distances and speeds.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |key: &str, value: String, expected: String| {
            Err(SimError::invalid(
                format!("people.gestures.{key}"),
                value,
                expected,
            ))
        };
        let pos = |name: &str, v: f32| -> Result<(), SimError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                bad(name, v.to_string(), "a positive number".into())
            }
        };
        if !(self.start_s().is_finite() && self.start_s() >= 0.0) {
            return bad("start_s", self.start_s().to_string(), ">= 0".into());
        }
        if let Some(p) = self
            .points()
            .iter()
            .find(|p| !p.iter().all(|c| c.is_finite()))
        {
            return bad(
                "target_m",
                format!("{p:?}"),
                "three finite coordinates (m)".into(),
            );
        }
        match self {
            Gesture::Tap {
                duration_s,
                hover_m,
                push_m,
                ..
            } => {
                pos("duration_s", *duration_s)?;
                pos("hover_m", *hover_m)?;
                pos("push_m", *push_m)
            }
            Gesture::Swipe { duration_s, .. }
            | Gesture::Hold { duration_s, .. }
            | Gesture::Hover { duration_s, .. }
            | Gesture::Push { duration_s, .. }
            | Gesture::Shape { duration_s, .. }
            | Gesture::Rest { duration_s, .. }
            | Gesture::Reach { duration_s, .. }
            | Gesture::OpenPalm { duration_s, .. } => pos("duration_s", *duration_s),
            Gesture::Wave {
                duration_s,
                waves,
                amplitude_m,
                ..
            } => {
                pos("duration_s", *duration_s)?;
                pos("waves", *waves)?;
                pos("amplitude_m", *amplitude_m)?;
                if *waves > MAX_TURNS {
                    return bad("waves", waves.to_string(), format!("at most {MAX_TURNS}"));
                }
                if *amplitude_m > 0.5 {
                    return bad(
                        "amplitude_m",
                        amplitude_m.to_string(),
                        "at most 0.5 m (a wave, not a walk)".into(),
                    );
                }
                Ok(())
            }
            Gesture::Circle {
                duration_s,
                radius_m,
                turns,
                ..
            } => {
                pos("duration_s", *duration_s)?;
                pos("radius_m", *radius_m)?;
                pos("turns", *turns)?;
                // Each turn is 24 keys: a bound keeps a typo from filling memory.
                if *turns > MAX_TURNS {
                    return bad("turns", turns.to_string(), format!("at most {MAX_TURNS}"));
                }
                Ok(())
            }
            Gesture::Flick {
                speed_mps,
                from,
                to,
                ..
            } => {
                if !(speed_mps.is_finite() && *speed_mps >= 2.0) {
                    return bad(
                        "speed_mps",
                        speed_mps.to_string(),
                        "at least 2 m/s (a sudden jump)".into(),
                    );
                }
                if Vec3::from(*from).distance(Vec3::from(*to)) < 0.02 {
                    return bad(
                        "to",
                        format!(
                            "{to:?}, {:.3} m from from = {from:?}",
                            Vec3::from(*from).distance(Vec3::from(*to))
                        ),
                        "a jump of at least 2 cm".into(),
                    );
                }
                Ok(())
            }
        }
    }

    /// Appends the gesture's keys to `track`. The first key is reached from the previous
    /// position (or from rest, in [`RAISE_S`]).
    pub fn add_to(&self, track: &mut HandTrack) {
        let key = |t: f32, target: Vec3, shape: HandShape, ease: Ease| HandKey {
            t,
            target: Some(target),
            effector: Effector::IndexTip,
            shape,
            facing: Facing::Forward,
            ease,
        };
        // The open palm placed at a point, turned as `facing` says.
        let palm = |t: f32, target: Vec3, facing: Facing| HandKey {
            t,
            target: Some(target),
            effector: Effector::Palm,
            shape: HandShape::Open,
            facing,
            ease: Ease::InOut,
        };
        let t0 = self.start_s();
        // Coming up from rest: add a rest key before the first point.
        let from_rest = track.last_before(t0).is_none_or(|k| k.target.is_none());
        let lead_in = |track: &mut HandTrack, first: HandKey| {
            if from_rest && !matches!(self, Gesture::Rest { .. } | Gesture::Shape { .. }) {
                if let Some(prev) = track.last_before(t0) {
                    // At rest since `prev`: stay until the raise begins.
                    let rest_until = (t0 - RAISE_S).max(prev.t);
                    track.push(HandKey {
                        t: rest_until,
                        ..*prev
                    });
                } else if t0 > 0.0 {
                    track.push(HandKey {
                        t: (t0 - RAISE_S).max(0.0),
                        target: None,
                        effector: Effector::Palm,
                        shape: HandShape::Open,
                        facing: Facing::Rest,
                        ease: Ease::InOut,
                    });
                }
            }
            track.push(first);
        };
        let v = Vec3::from;
        match *self {
            Gesture::Tap {
                at,
                duration_s: d,
                hover_m,
                push_m,
                ..
            } => {
                let at = v(at);
                let above = at + Vec3::Z * hover_m;
                let through = at - Vec3::Z * push_m;
                lead_in(track, key(t0, above, HandShape::Point, Ease::InOut));
                track.push(key(t0 + 0.4 * d, through, HandShape::Point, Ease::InOut));
                track.push(key(t0 + 0.55 * d, through, HandShape::Point, Ease::Linear));
                track.push(key(t0 + d, above, HandShape::Point, Ease::InOut));
            }
            Gesture::Swipe {
                from,
                to,
                duration_s,
                ..
            } => {
                lead_in(track, key(t0, v(from), HandShape::Point, Ease::InOut));
                track.push(key(t0 + duration_s, v(to), HandShape::Point, Ease::InOut));
            }
            Gesture::Circle {
                center,
                radius_m,
                duration_s,
                turns,
                ..
            } => {
                let c = v(center);
                let steps = ((24.0 * turns).ceil() as usize).max(8);
                let at = |i: usize| {
                    let a = std::f32::consts::TAU * turns * i as f32 / steps as f32;
                    c + Vec3::new(radius_m * a.cos(), radius_m * a.sin(), 0.0)
                };
                lead_in(track, key(t0, at(0), HandShape::Point, Ease::InOut));
                for i in 1..=steps {
                    track.push(key(
                        t0 + duration_s * i as f32 / steps as f32,
                        at(i),
                        HandShape::Point,
                        Ease::Linear,
                    ));
                }
            }
            Gesture::Hold { at, duration_s, .. } | Gesture::Hover { at, duration_s, .. } => {
                lead_in(track, key(t0, v(at), HandShape::Point, Ease::InOut));
                track.push(key(t0 + duration_s, v(at), HandShape::Point, Ease::Linear));
            }
            Gesture::Flick {
                from,
                to,
                speed_mps,
                ..
            } => {
                let d = v(from).distance(v(to)) / speed_mps;
                lead_in(track, key(t0, v(from), HandShape::Point, Ease::InOut));
                track.push(key(t0 + d, v(to), HandShape::Point, Ease::Linear));
            }
            Gesture::Push { at, duration_s, .. } => {
                let k = HandKey {
                    effector: Effector::Palm,
                    facing: Facing::PalmForward,
                    ..key(t0 + duration_s, v(at), HandShape::Open, Ease::InOut)
                };
                lead_in(
                    track,
                    HandKey {
                        t: t0,
                        target: Some(v(at) + Vec3::Z * 0.15),
                        ..k
                    },
                );
                track.push(k);
            }
            Gesture::Shape {
                shape, duration_s, ..
            } => {
                let prev = track.last_before(t0).copied().unwrap_or(HandKey {
                    t: 0.0,
                    target: None,
                    effector: Effector::Palm,
                    shape: HandShape::Open,
                    facing: Facing::Rest,
                    ease: Ease::InOut,
                });
                track.push(HandKey { t: t0, ..prev });
                track.push(HandKey {
                    t: t0 + duration_s,
                    shape,
                    ease: Ease::InOut,
                    ..prev
                });
            }
            Gesture::Wave {
                at,
                duration_s,
                waves,
                amplitude_m,
                ..
            } => {
                let c = v(at);
                lead_in(track, palm(t0, c, Facing::PalmForward));
                // Out to one side and to the other per wave, then back to the middle.
                let swings = (2.0 * waves).round().max(1.0) as usize;
                for k in 1..=swings {
                    let side = if k % 2 == 1 { 1.0 } else { -1.0 };
                    let t = t0 + duration_s * k as f32 / (swings + 1) as f32;
                    track.push(palm(
                        t,
                        c + Vec3::X * side * amplitude_m,
                        Facing::PalmForward,
                    ));
                }
                track.push(palm(t0 + duration_s, c, Facing::PalmForward));
            }
            Gesture::Reach { at, duration_s, .. } | Gesture::OpenPalm { at, duration_s, .. } => {
                let facing = if matches!(self, Gesture::Reach { .. }) {
                    Facing::Along
                } else {
                    Facing::PalmForward
                };
                lead_in(track, palm(t0, v(at), facing));
                track.push(HandKey {
                    ease: Ease::Linear,
                    ..palm(t0 + duration_s, v(at), facing)
                });
            }
            Gesture::Rest { duration_s, .. } => {
                if let Some(prev) = track.last_before(t0).copied() {
                    track.push(HandKey { t: t0, ..prev });
                }
                track.push(HandKey {
                    t: t0 + duration_s,
                    target: None,
                    effector: Effector::Palm,
                    shape: HandShape::Open,
                    facing: Facing::Rest,
                    ease: Ease::InOut,
                });
            }
        }
    }
}
