//! A second hand held well behind the first and beside its forearm in the image (one hand
//! pushes an object while the other waits 0.3 m behind it, as in interact-kinect) is a
//! hand, not the first hand's forearm; the first hand's own forearm is still not a second hand.

mod common;

use vts_camera::DepthFrame;

const W: u32 = 320;
const H: u32 = 240;

/// A body at 1.4 m; hand A pushed to 0.80 m (fingertip at column 100), its forearm running
/// right and back to 1.2 m; with `with_b`, hand B above it at 1.12 m (fingertip at column
/// 120), its forearm running right and back to 1.35 m. B's nearest point is 320 mm behind
/// A's and 150 mm from it across the image plane (44° across 320 px: 2.8 mm a pixel at
/// 1.12 m).
fn pushing_and_waiting(with_b: bool) -> DepthFrame {
    let mut v = vec![0u16; (W * H) as usize];
    common::ramp(&mut v, W, (60, 260), (50, H), (1400.0, 1400.0));
    if with_b {
        common::ramp(&mut v, W, (120, 150), (66, 90), (1120.0, 1140.0));
        common::ramp(&mut v, W, (150, 220), (72, 84), (1140.0, 1350.0));
    }
    common::ramp(&mut v, W, (100, 130), (120, 140), (800.0, 840.0));
    common::ramp(&mut v, W, (130, 200), (124, 136), (840.0, 1200.0));
    common::mm_frame(W, H, v)
}

#[test]
fn a_hand_behind_the_other_and_beside_its_forearm_is_found() {
    let found = common::tips(&pushing_and_waiting(true), 2);
    assert_eq!(found.len(), 2, "hands A and B: {found:?}");
    // A's fingertip at column 100 and row 130, B's at column 120 and row 78 (the tip is
    // the mean of the pixels within `tip_band_mm` of the farthest: a few pixels in).
    let (a, b) = if found[0][1] > found[1][1] {
        (found[0], found[1])
    } else {
        (found[1], found[0])
    };
    assert!(
        (a[0] - 103.0).abs() < 5.0 && (a[1] - 130.0).abs() < 8.0,
        "{found:?}"
    );
    assert!(
        (b[0] - 123.0).abs() < 5.0 && (b[1] - 78.0).abs() < 8.0,
        "{found:?}"
    );
}

#[test]
fn the_pushing_hand_alone_is_one_hand() {
    // Its forearm, beyond the hand's band, is grown from its own nearest point and meets
    // the hand: its arm, not a second hand.
    let found = common::tips(&pushing_and_waiting(false), 2);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!((found[0][0] - 103.0).abs() < 5.0, "{found:?}");
}
