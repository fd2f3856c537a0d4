//! The dual touch screen: a hover plane and a touch plane, with hysteresis and a debounce.
//!
//! A fingertip beyond the hover plane (nearer the camera) hovers and moves the pointer;
//! beyond the touch plane it touches. A plane counts as crossed when the fingertip's signed
//! distance falls below `−hysteresis_mm`, and as left when it rises above
//! `+hysteresis_mm`; a new state must hold for `debounce_frames` consecutive measured frames
//! before it is taken. The touch-down position is the pointer's position at the last frame
//! the fingertip was still `pre_push_mm` in front of the touch plane (from a short history),
//! so a click lands where the finger pointed before the push moved it.
//!
//! Screen mapping: the pointer's 3D point is projected onto the touch plane and expressed in
//! the user's axes, in mm from the screen centre (where the optical axis meets the plane,
//! plus `centre_mm`), and normalised by the screen's size. With planes facing away from the
//! camera the user faces the camera: their right is the camera's −x, down is its +y. With
//! planes facing the camera (a surface the camera looks at) the user looks the camera's way
//! and the screen's axes are the image's: right is +x, down is +y.

use serde::{Deserialize, Serialize};

use crate::events::EventKind;
use crate::plane::Plane;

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

/// The touch screen's rectangle on the touch plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScreenConfig {
    /// Width, mm; `None`: the camera's view across the touch plane.
    pub width_mm: Option<f32>,
    /// Height, mm; `None`: the camera's view across the touch plane.
    pub height_mm: Option<f32>,
    /// Centre, mm from where the optical axis meets the plane (user's right, down).
    pub centre_mm: [f32; 2],
}

impl Default for ScreenConfig {
    fn default() -> Self {
        Self {
            width_mm: None,
            height_mm: None,
            centre_mm: [0.0, 0.0],
        }
    }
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
            pre_push_mm: 30.0,
            click_max_s: 1.0,
            screen: ScreenConfig::default(),
        }
    }
}

/// The touch plane's screen axes, resolved once for a camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScreenMap {
    plane: Plane,
    origin: [f32; 3],
    right: [f32; 3],
    down: [f32; 3],
    size_mm: [f32; 2],
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn reject(v: [f32; 3], n: [f32; 3]) -> [f32; 3] {
    let d = dot(v, n);
    [v[0] - d * n[0], v[1] - d * n[1], v[2] - d * n[2]]
}

fn unit(v: [f32; 3]) -> [f32; 3] {
    let l = dot(v, v).sqrt().max(1e-12);
    [v[0] / l, v[1] / l, v[2] / l]
}

impl ScreenMap {
    /// The map for `cfg`'s touch plane, with the default size from the camera's view
    /// (`view_mm_per_mm`: the image's width and height per mm of depth).
    pub fn new(cfg: &TouchConfig, view_mm_per_mm: [f32; 2]) -> Self {
        let plane = cfg.touch;
        let n = plane.normal;
        let t = plane.offset_mm / n[2];
        let right_x = if plane.faces_camera() { 1.0 } else { -1.0 };
        let right = unit(reject([right_x, 0.0, 0.0], n));
        let down0 = reject([0.0, 1.0, 0.0], n);
        let down = unit(reject(down0, right));
        let c = cfg.screen.centre_mm;
        let origin = [
            right[0] * c[0] + down[0] * c[1],
            right[1] * c[0] + down[1] * c[1],
            t + right[2] * c[0] + down[2] * c[1],
        ];
        let size_mm = [
            cfg.screen.width_mm.unwrap_or(view_mm_per_mm[0] * t),
            cfg.screen.height_mm.unwrap_or(view_mm_per_mm[1] * t),
        ];
        Self {
            plane,
            origin,
            right,
            down,
            size_mm,
        }
    }

    /// `p` (camera frame, mm) on the plane: (mm from the centre, normalised screen).
    pub fn map(&self, p: [f32; 3]) -> ([f32; 2], [f32; 2]) {
        let s = self.plane.signed_distance(p);
        let n = self.plane.normal;
        let q = [p[0] - s * n[0], p[1] - s * n[1], p[2] - s * n[2]];
        let d = [
            q[0] - self.origin[0],
            q[1] - self.origin[1],
            q[2] - self.origin[2],
        ];
        let mm = [dot(d, self.right), dot(d, self.down)];
        (
            mm,
            [mm[0] / self.size_mm[0] + 0.5, mm[1] / self.size_mm[1] + 0.5],
        )
    }

    /// The screen's size, mm.
    pub fn size_mm(&self) -> [f32; 2] {
        self.size_mm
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
pub struct TouchStep {
    /// The transition event (touch down / up), if any.
    pub transition: Option<EventKind>,
    /// A click at touch up: the touch-down's pointer px and 3D point.
    pub click: Option<([f32; 2], [f32; 3])>,
    /// For a touch down: the pointer px and 3D point from before the push.
    pub down_at: Option<([f32; 2], [f32; 3])>,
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

    /// One measured frame at time `t`: the fingertip `tip_mm` decides the state, the
    /// pointer (`pointer_px`, `pointer_mm`) is what touch positions report.
    pub fn step(
        &mut self,
        cfg: &TouchConfig,
        t: f64,
        tip_mm: [f32; 3],
        pointer_px: [f32; 2],
        pointer_mm: [f32; 3],
    ) -> TouchStep {
        let d_hover = cfg.hover.signed_distance(tip_mm);
        let d_touch = cfg.touch.signed_distance(tip_mm);
        let target = self.target(cfg, d_hover, d_touch);
        let mut out = TouchStep {
            transition: None,
            click: None,
            down_at: None,
        };
        if target == self.state {
            self.pending_frames = 0;
        } else {
            if target == self.pending {
                self.pending_frames += 1;
            } else {
                self.pending = target;
                self.pending_frames = 1;
            }
            if self.pending_frames >= cfg.debounce_frames.max(1) {
                let was = self.state;
                self.state = target;
                self.pending_frames = 0;
                if target == TouchState::Touch {
                    let before = self.before_push(cfg).unwrap_or((pointer_px, pointer_mm));
                    self.down_at = Some((t, before.0, before.1));
                    out.transition = Some(EventKind::TouchDown);
                    out.down_at = Some(before);
                } else if was == TouchState::Touch {
                    out.transition = Some(EventKind::TouchUp);
                    if let Some((t0, px, mm)) = self.down_at.take() {
                        if (t - t0) as f32 <= cfg.click_max_s {
                            out.click = Some((px, mm));
                        }
                    }
                }
            }
        }
        self.history[self.head] = (d_touch, pointer_px, pointer_mm);
        self.head = (self.head + 1) % HISTORY;
        self.len = (self.len + 1).min(HISTORY);
        out
    }

    /// The newest history entry still `pre_push_mm` in front of the touch plane, else the
    /// oldest.
    fn before_push(&self, cfg: &TouchConfig) -> Option<([f32; 2], [f32; 3])> {
        let mut oldest = None;
        for k in 1..=self.len {
            let (d, px, mm) = self.history[(self.head + HISTORY - k) % HISTORY];
            if d >= cfg.pre_push_mm {
                return Some((px, mm));
            }
            oldest = Some((px, mm));
        }
        oldest
    }

    /// The hand was lost: a touch ends without a click.
    pub fn lost(&mut self) -> Option<EventKind> {
        let was = self.state;
        *self = Self::default();
        (was == TouchState::Touch).then_some(EventKind::TouchUp)
    }
}
