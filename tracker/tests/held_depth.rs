//! A fingertip depth measured too near for a frame adds no touch, and the rule that keeps it
//! so (a frame whose depth the filter held as an outlier decides no touch) does not delay a
//! real push.
//!
//! In the default sweep's run 34 a fingertip measured 46 mm too near, just inside the depth
//! filter's gate, gave a 1 m user's filter a speed toward the touch plane; the next, true
//! depth, 60 mm behind the plane, lay outside the gate around that speed's prediction and
//! was held, and the prediction alone crossed the plane: a touch the user never made. So
//! were 21 of the 30 runs of the sweep's 1,000 with a false touch; with the rule, 9 are
//! left. The drawn frames here replay that tap's measured depths; without the sensor's
//! per-frame noise figure and the run's earlier frames the filter holds the outlier itself
//! here, so these tests guard the outcome (one touch for one tap, a push not delayed), and
//! the filter's own test holds `DepthFilter::holding` to what the rule reads.

mod common;

use common::{drawn_frame, intrinsics, DrawnHand};
use vts_tracker::{EventKind, Tracker, TrackerConfig};

const W: u32 = 160;
const H: u32 = 120;

/// The fingertip depths a 1 m user's tap and the hover after it measured (mm, frames 20–59
/// of the default sweep's run 34): through the touch plane (950 mm) and back to 1000–1010 mm,
/// where frame 48 (index 28) is 46 mm too near.
const MEASURED: [f32; 40] = [
    1010.0, 1009.0, 1009.0, 1008.0, 999.0, 989.0, 964.0, 954.0, 951.0, 944.0, 934.0, 918.0, 920.0,
    918.0, 919.0, 919.0, 917.0, 923.0, 926.0, 933.0, 944.0, 935.0, 963.0, 972.0, 987.0, 999.0,
    990.0, 1000.0, 963.0, 1003.0, 1004.0, 999.0, 1012.0, 998.0, 1006.0, 1014.0, 1003.0, 995.0,
    975.0, 971.0,
];

/// The fingertip's depth on frame `i`, mm: 1010 for 20 frames, then [`MEASURED`]; with
/// frame 48's outlier, or without it (the mean of its neighbours).
fn depth(i: usize, outlier: bool) -> f32 {
    match i {
        0..20 => 1010.0,
        48 if !outlier => 0.5 * (MEASURED[27] + MEASURED[29]),
        _ => MEASURED[i - 20],
    }
}

/// Frames with a touch down, over 60 frames.
fn touch_downs(outlier: bool) -> Vec<usize> {
    let cfg = TrackerConfig::default();
    let mut t = Tracker::new(cfg, intrinsics(W, H), W, H).expect("tracker");
    let mut downs = vec![];
    for i in 0..60 {
        let hand = DrawnHand {
            x: 60.0,
            y: 50.0,
            r_px: 9.0,
            z_mm: depth(i, outlier),
            dome_mm: 25.0,
        };
        let out = t
            .process(&drawn_frame(W, H, 1400.0, &[hand], i as u64))
            .expect("frame");
        if i >= 5 {
            assert_eq!(out.hands.len(), 1, "frame {i}: one hand, tracked");
        }
        if out.events.iter().any(|e| e.kind == EventKind::TouchDown) {
            downs.push(i);
        }
    }
    downs
}

#[test]
fn a_near_outlier_and_the_held_frame_after_it_touch_nothing() {
    let clean = touch_downs(false);
    assert_eq!(clean.len(), 1, "the tap touches once: {clean:?}");
    assert_eq!(touch_downs(true), clean, "the outlier adds no touch");
}

/// The rule does not delay a real push: the hand pushed through the plane and held there
/// touches within a frame of its first frame through it.
#[test]
fn a_real_push_still_touches_at_once() {
    let cfg = TrackerConfig::default();
    let mut t = Tracker::new(cfg, intrinsics(W, H), W, H).expect("tracker");
    let mut first_down = None;
    for i in 0..60 {
        // 1010 mm until frame 30, then 25 mm a frame toward the camera, to 930 mm.
        let z = if i < 30 {
            1010.0
        } else {
            (1010.0 - 25.0 * (i - 29) as f32).max(930.0)
        };
        let hand = DrawnHand {
            x: 60.0,
            y: 50.0,
            r_px: 9.0,
            z_mm: z,
            dome_mm: 25.0,
        };
        let out = t
            .process(&drawn_frame(W, H, 1400.0, &[hand], i as u64))
            .expect("frame");
        if first_down.is_none() && out.events.iter().any(|e| e.kind == EventKind::TouchDown) {
            first_down = Some(i);
        }
    }
    // Through the plane (950 mm, 5 mm of hysteresis) on frame 33 (935 mm).
    let down = first_down.expect("a touch");
    assert!((32..=34).contains(&down), "touch down on frame {down}");
}
