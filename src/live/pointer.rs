//! The paper's mouse emulation, as pure logic: hover moves the pointer, touch presses the
//! button. [`PointerMapper`] turns each frame's tracker output into [`PointerAction`]s on an
//! absolute pointer whose axes span `0..=ABS_MAX` over the touch screen; the `uinput`
//! feature sends them to a Linux virtual device.
//!
//! One hand owns the pointer at a time: the one that already owns it while it hovers or
//! touches, else the touching hand with the lowest id, else the hovering one. A press starts
//! at the touch-down position (from before the push), so a click lands where the finger
//! pointed. A press always ends in a release: at touch-up, when the owner leaves the planes
//! or is lost, and when ownership passes to another hand.

use vts_tracker::{EventKind, HandOutput, Output, TouchState};

/// The largest absolute axis value (both axes run `0..=ABS_MAX`).
pub const ABS_MAX: i32 = 32767;

/// What the pointer does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointerAction {
    /// Move to an absolute position, `0..=ABS_MAX` on both axes from the top-left.
    Move {
        /// Horizontal.
        x: i32,
        /// Vertical.
        y: i32,
    },
    /// Press the (left) button.
    Press,
    /// Release it.
    Release,
}

/// The state of the emulated mouse between frames.
#[derive(Debug, Clone, Default)]
pub struct PointerMapper {
    owner: Option<u32>,
    pressed: bool,
    last: Option<(i32, i32)>,
}

fn to_abs(screen: [f32; 2]) -> (i32, i32) {
    let a = |v: f32| (v.clamp(0.0, 1.0) * ABS_MAX as f32).round() as i32;
    (a(screen[0]), a(screen[1]))
}

fn active(h: &HandOutput) -> bool {
    matches!(h.state, TouchState::Hover | TouchState::Touch)
}

impl PointerMapper {
    /// Whether the button is held now.
    pub fn pressed(&self) -> bool {
        self.pressed
    }

    /// Appends this frame's actions to `out` (cleared first).
    pub fn map(&mut self, o: &Output, out: &mut Vec<PointerAction>) {
        out.clear();
        let keep = self
            .owner
            .and_then(|id| o.hands.iter().find(|h| h.id == id && active(h)));
        let owner = keep
            .or_else(|| {
                o.hands
                    .iter()
                    .filter(|h| h.state == TouchState::Touch)
                    .min_by_key(|h| h.id)
            })
            .or_else(|| o.hands.iter().filter(|h| active(h)).min_by_key(|h| h.id));
        let owner_id = owner.map(|h| h.id);
        if self.pressed && owner_id != self.owner {
            out.push(PointerAction::Release);
            self.pressed = false;
        }
        self.owner = owner_id;
        let Some(h) = owner else {
            return;
        };
        let down = o
            .events
            .iter()
            .find(|e| e.hand == h.id && e.kind == EventKind::TouchDown);
        let at = to_abs(down.map_or(h.screen, |e| e.screen));
        if self.last != Some(at) {
            out.push(PointerAction::Move { x: at.0, y: at.1 });
            self.last = Some(at);
        }
        let touching = h.state == TouchState::Touch;
        if touching && !self.pressed {
            out.push(PointerAction::Press);
            self.pressed = true;
        } else if !touching && self.pressed {
            out.push(PointerAction::Release);
            self.pressed = false;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::live::fixtures::{hand, touch_down};
    use vts_tracker::Event;
    use PointerAction::*;

    fn out(hands: Vec<HandOutput>, events: Vec<Event>) -> Output {
        Output {
            hands,
            events,
            ..Output::default()
        }
    }

    fn run(frames: &[Output]) -> Vec<Vec<PointerAction>> {
        let mut m = PointerMapper::default();
        frames
            .iter()
            .map(|f| {
                let mut a = vec![];
                m.map(f, &mut a);
                a
            })
            .collect()
    }

    #[test]
    fn hover_moves_touch_presses_at_the_down_position_and_up_releases() {
        let a = run(&[
            out(vec![hand(1, TouchState::Away, [0.1, 0.1])], vec![]),
            out(vec![hand(1, TouchState::Hover, [0.5, 0.25])], vec![]),
            out(vec![hand(1, TouchState::Hover, [0.5, 0.25])], vec![]),
            out(
                vec![hand(1, TouchState::Touch, [0.6, 0.25])],
                vec![touch_down(1, [0.5, 0.25])],
            ),
            out(vec![hand(1, TouchState::Touch, [0.75, 1.5])], vec![]),
            out(vec![hand(1, TouchState::Hover, [0.75, 0.5])], vec![]),
        ]);
        assert_eq!(a[0], []); // away: the pointer is left alone
        assert_eq!(a[1], [Move { x: 16384, y: 8192 }]);
        assert_eq!(a[2], []); // unchanged: nothing sent
        assert_eq!(a[3], [Press]); // at the down position, where the pointer already is
        assert_eq!(
            a[4],
            [Move {
                x: 24575,
                y: ABS_MAX
            },]
        ); // drag, clamped
        assert_eq!(a[5], [Move { x: 24575, y: 16384 }, Release]);
    }

    #[test]
    fn a_press_is_released_when_its_hand_goes_or_another_takes_over() {
        let a = run(&[
            out(vec![hand(2, TouchState::Touch, [0.5, 0.5])], vec![]),
            out(vec![], vec![]),
        ]);
        assert_eq!(a[1], [Release]);
        let a = run(&[
            out(
                vec![
                    hand(3, TouchState::Hover, [0.2, 0.2]),
                    hand(5, TouchState::Touch, [0.8, 0.8]),
                ],
                vec![],
            ),
            out(
                vec![
                    hand(3, TouchState::Touch, [0.2, 0.2]),
                    hand(5, TouchState::Away, [0.8, 0.8]),
                ],
                vec![],
            ),
        ]);
        // The touching hand owns the pointer over the hovering one.
        assert_eq!(a[0], [Move { x: 26214, y: 26214 }, Press]);
        assert_eq!(a[1], [Release, Move { x: 6553, y: 6553 }, Press]);
    }
}
