//! What the tracker tells an application, frame by frame.
//!
//! Every event carries the frame, its time, the hand's id and side, its image position
//! (pixels) and its position on the touch plane: millimetres from the screen's centre along
//! the user's right and down, and normalised screen coordinates (0..1, origin top-left as
//! the user sees it).

use serde::{Deserialize, Serialize};

/// Which of the user's hands (the person's own side: the user faces the camera, so their
/// right hand appears on the image's left).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The user's left hand.
    Left,
    /// The user's right hand.
    Right,
}

/// What happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// A new hand is tracked.
    Entered,
    /// A hand was lost for longer than the association keeps it.
    Left,
    /// A hand between the hover and the touch plane moved the pointer (every such frame).
    HoverMove,
    /// A fingertip went through the touch plane; the position is from just before the push.
    TouchDown,
    /// A touching fingertip moved (every frame of a touch after its down).
    TouchMove,
    /// A touching fingertip came back out (or its hand was lost).
    TouchUp,
    /// A touch down and up within the click time; the position is the touch-down's.
    Click,
}

/// One event.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// What happened.
    pub kind: EventKind,
    /// Frame sequence number.
    pub frame: u64,
    /// Frame time, s.
    pub time_s: f64,
    /// The hand's id.
    pub hand: u32,
    /// The hand's side.
    pub side: Side,
    /// Image position, pixels.
    pub px: [f32; 2],
    /// Position on the touch plane, mm from the screen centre (user's right, down).
    pub plane_mm: [f32; 2],
    /// Normalised screen coordinates, 0..1 (may leave the range off-screen).
    pub screen: [f32; 2],
}

/// Where one frame's events go: the output's list, stamped with the frame and its time.
#[derive(Debug)]
pub struct EventSink<'a> {
    /// The frame's events, in order.
    pub events: &'a mut Vec<Event>,
    /// Frame sequence number.
    pub frame: u64,
    /// Frame time, s.
    pub time_s: f64,
}

impl EventSink<'_> {
    /// Appends one event about hand `hand` (`side`) at `px`, `plane_mm`, `screen`.
    pub fn push(
        &mut self,
        kind: EventKind,
        (hand, side): (u32, Side),
        px: [f32; 2],
        (plane_mm, screen): ([f32; 2], [f32; 2]),
    ) {
        self.events.push(Event {
            kind,
            frame: self.frame,
            time_s: self.time_s,
            hand,
            side,
            px,
            plane_mm,
            screen,
        });
    }
}
