//! The dual touch screen: a hover plane and a touch plane, with hysteresis and a debounce.
//!
//! A fingertip beyond the hover plane (nearer the camera) hovers and moves the pointer;
//! beyond the touch plane it touches. A plane counts as crossed when the fingertip's signed
//! distance falls below `−hysteresis_mm`, and as left when it rises above
//! `+hysteresis_mm`; a new state must hold for `debounce_frames` consecutive measured frames
//! before it is taken (a touch, `down_debounce_frames`: by default its first frame, as the
//! fingertip-depth filter ahead of this test already holds a single-frame outlier, and a
//! second frame's wait only made touches late), unless a touch begins or ends with the
//! fingertip past the hysteresis by more than `decisive_sd` standard deviations of its
//! filtered depth (the debounce waits out noise; that is not noise). The touch-down
//! position is the pointer's position at the last frame the fingertip was still
//! `pre_push_mm` in front of the touch plane (from a short history), so a click lands
//! where the finger pointed before the push moved it.
//! That holds for a push, which goes mostly along the plane's normal: when the pointer
//! moved farther along the plane than toward it since then (a hand sweeping in through
//! the plane), the touch lands where the fingertip crossed the plane (interpolated between
//! the frames either side).
//!
//! Where a touch lands on the screen is [`crate::screen`]'s job.

use serde::{Deserialize, Serialize};

use crate::geometry::{dot, reject};
use crate::plane::Plane;
pub use crate::screen::{ScreenConfig, ScreenMap};

/// Touch state of one hand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TouchState {
    /// In front of the hover plane.
    #[default]
    Away,
    /// Between the hover and the touch plane.
    Hover,
    /// Through the touch plane.
    Touch,
}

/// Touch settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TouchConfig {
    /// The hover plane (the first the hand meets).
    pub hover: Plane,
    /// The touch plane (beyond the hover plane, seen from the hand).
    pub touch: Plane,
    /// Half-width of the hysteresis band on each plane, mm.
    pub hysteresis_mm: f32,
    /// Consecutive frames a new state must hold.
    pub debounce_frames: u32,
    /// Consecutive frames a touch must hold before it begins (the other changes take
    /// `debounce_frames`). 1: at once, as the depth filter ahead of the touch test holds a
    /// single-frame outlier (with `depth_filter.enabled = false`, 2 waits out such a frame).
    pub down_debounce_frames: u32,
    /// A touch begins or ends at once, without the debounce, when the fingertip is past the
    /// touch plane's hysteresis by this many standard deviations of its filtered depth (the
    /// debounce guards against noise; a crossing that far beyond it is not noise). 0: never.
    pub decisive_sd: f32,
    /// The touch-down position is taken from the last frame this far in front of the
    /// touch plane, mm.
    pub pre_push_mm: f32,
    /// Longest touch that still counts as a click, s.
    pub click_max_s: f32,
    /// The screen rectangle.
    pub screen: ScreenConfig,
}

impl Default for TouchConfig {
    fn default() -> Self {
        Self {
            hover: Plane::at_z(1050.0),
            touch: Plane::at_z(950.0),
            hysteresis_mm: 5.0,
            debounce_frames: 2,
            down_debounce_frames: 1,
            decisive_sd: 3.0,
            pre_push_mm: 30.0,
            click_max_s: 1.0,
            screen: ScreenConfig::default(),
        }
    }
}

const HISTORY: usize = 16;

/// One hand's touch state machine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TouchTracker {
    state: TouchState,
    pending: TouchState,
    pending_frames: u32,
    /// Ring of (signed distance to the touch plane, pointer px, pointer 3D mm).
    history: [(f32, [f32; 2], [f32; 3]); HISTORY],
    len: usize,
    head: usize,
    down_at: Option<(f64, [f32; 2], [f32; 3])>,
}

impl Default for TouchTracker {
    fn default() -> Self {
        Self {
            state: TouchState::Away,
            pending: TouchState::Away,
            pending_frames: 0,
            history: [(0.0, [0.0; 2], [0.0; 3]); HISTORY],
            len: 0,
            head: 0,
            down_at: None,
        }
    }
}

/// What one frame's step decided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TouchStep {
    /// No touch began or ended; the hand is in this state (it may have just moved between
    /// away and hover).
    Move(TouchState),
    /// The fingertip went through the touch plane: the pointer px and 3D point from before
    /// the push.
    Down {
        /// Pointer, pixels.
        px: [f32; 2],
        /// Pointer, camera frame, mm.
        mm: [f32; 3],
    },
    /// The touch ended; a click when it was short enough, at the touch-down's pointer.
    Up {
        /// The click's pointer px and 3D point, if the touch was a click.
        click: Option<([f32; 2], [f32; 3])>,
    },
}

impl TouchTracker {
    /// The current state.
    pub fn state(&self) -> TouchState {
        self.state
    }

    fn target(&self, cfg: &TouchConfig, d_hover: f32, d_touch: f32) -> TouchState {
        let h = cfg.hysteresis_mm;
        let touching = if self.state == TouchState::Touch {
            d_touch < h
        } else {
            d_touch < -h
        };
        let hovering = if self.state == TouchState::Away {
            d_hover < -h
        } else {
            d_hover < h
        };
        if touching {
            TouchState::Touch
        } else if hovering {
            TouchState::Hover
        } else {
            TouchState::Away
        }
    }

    /// One measured frame at time `t`: the fingertip `tip_mm` (its depth's standard
    /// deviation `sd_mm`; infinite: unknown) decides the state, the pointer (`pointer_px`,
    /// `pointer_mm`) is what touch positions report.
    pub fn step(
        &mut self,
        cfg: &TouchConfig,
        t: f64,
        (tip_mm, sd_mm): ([f32; 3], f32),
        pointer_px: [f32; 2],
        pointer_mm: [f32; 3],
    ) -> TouchStep {
        let d_hover = cfg.hover.signed_distance(tip_mm);
        let d_touch = cfg.touch.signed_distance(tip_mm);
        let target = self.target(cfg, d_hover, d_touch);
        // How far past the touch plane's hysteresis the change goes, mm.
        let beyond = match (self.state, target) {
            (TouchState::Touch, _) => d_touch - cfg.hysteresis_mm,
            (_, TouchState::Touch) => -d_touch - cfg.hysteresis_mm,
            _ => f32::NEG_INFINITY,
        };
        let decisive = cfg.decisive_sd > 0.0 && beyond > cfg.decisive_sd * sd_mm;
        self.remember(d_touch, pointer_px, pointer_mm);
        let mut out = TouchStep::Move(self.state);
        if target == self.state {
            self.pending_frames = 0;
        } else {
            if target == self.pending {
                self.pending_frames += 1;
            } else {
                self.pending = target;
                self.pending_frames = 1;
            }
            let frames = if target == TouchState::Touch {
                cfg.down_debounce_frames
            } else {
                cfg.debounce_frames
            };
            if self.pending_frames >= frames.max(1) || decisive {
                let was = self.state;
                self.state = target;
                self.pending_frames = 0;
                out = if target == TouchState::Touch {
                    let (px, mm) = self.down_position(cfg);
                    self.down_at = Some((t, px, mm));
                    TouchStep::Down { px, mm }
                } else if was == TouchState::Touch {
                    let click = self
                        .down_at
                        .take()
                        .filter(|(t0, ..)| (t - t0) as f32 <= cfg.click_max_s)
                        .map(|(_, px, mm)| (px, mm));
                    TouchStep::Up { click }
                } else {
                    TouchStep::Move(target)
                };
            }
        }
        out
    }

    /// One measured frame of a hand not yet confirmed: only remembered, so that a touch it
    /// makes as soon as it is confirmed lands where the finger pointed before the push (or
    /// crossed the plane), not where the first confirmed frame found it. Decides nothing.
    pub fn observe(&mut self, cfg: &TouchConfig, tip_mm: [f32; 3], px: [f32; 2], mm: [f32; 3]) {
        self.remember(cfg.touch.signed_distance(tip_mm), px, mm);
    }

    fn remember(&mut self, d_touch: f32, px: [f32; 2], mm: [f32; 3]) {
        self.history[self.head] = (d_touch, px, mm);
        self.head = (self.head + 1) % HISTORY;
        self.len = (self.len + 1).min(HISTORY);
    }

    /// Where the touch that begins now lands (the history holds this frame): the pointer
    /// before the push, or where the fingertip crossed the plane when the hand came in
    /// along it (see the module's documentation); the oldest frame held when the history
    /// holds no crossing (the hand was found beyond the plane).
    fn down_position(&self, cfg: &TouchConfig) -> ([f32; 2], [f32; 3]) {
        let entry = |k: usize| self.history[(self.head + HISTORY - k) % HISTORY];
        let mut crossing = None;
        let mut before = None;
        for k in 1..=self.len {
            let (d, px, mm) = entry(k);
            if crossing.is_none() && d >= 0.0 && k > 1 {
                // Linear between this frame and the next (the first beyond the plane).
                let (dn, pxn, mmn) = entry(k - 1);
                let f = d / (d - dn).max(f32::MIN_POSITIVE);
                crossing = Some((
                    [0, 1].map(|a| px[a] + f * (pxn[a] - px[a])),
                    [0, 1, 2].map(|a| mm[a] + f * (mmn[a] - mm[a])),
                ));
            }
            if d >= cfg.pre_push_mm {
                before = Some((d, px, mm));
                break;
            }
        }
        let Some(cross) = crossing else {
            let (_, px, mm) = entry(self.len);
            return (px, mm);
        };
        let Some((d, px, mm)) = before else {
            return cross;
        };
        // How far the pointer went along the plane from before the push to the crossing.
        let moved = [0, 1, 2].map(|a| cross.1[a] - mm[a]);
        let lateral = reject(moved, cfg.touch.normal);
        if dot(lateral, lateral).sqrt() <= d {
            (px, mm)
        } else {
            cross
        }
    }

    /// The hand was lost: true when a touch ended with it (without a click).
    pub fn lost(&mut self) -> bool {
        let was = self.state;
        *self = Self::default();
        was == TouchState::Touch
    }
}
