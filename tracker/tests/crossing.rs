//! Two hands whose regions meet: a hand lying against the forearm of a hand pushed nearer
//! the camera (crossing arms) is found as well, because its region meets the other hand's
//! far from its own fingertip; the rest of that forearm is not taken for a third hand.

mod common;

use vts_camera::DepthFrame;

const W: u32 = 320;
const H: u32 = 240;

/// A body at 1.4 m; hand A pushed to 0.99 m (fingertip to the right), its forearm running
/// left and back to 1.13 m; hand B 4 cm behind A's fingertip, pointing left, lying against
/// the underside of A's forearm, its own forearm going right and back.
fn crossing(with_b: bool) -> DepthFrame {
    let mut v = vec![0u16; (W * H) as usize];
    common::ramp(&mut v, W, (60, 260), (50, H), (1400.0, 1400.0));
    common::ramp(&mut v, W, (200, 240), (90, 110), (1030.0, 990.0));
    common::ramp(&mut v, W, (110, 200), (93, 107), (1130.0, 1030.0));
    if with_b {
        common::ramp(&mut v, W, (100, 140), (107, 128), (1030.0, 1070.0));
        common::ramp(&mut v, W, (140, 190), (116, 128), (1070.0, 1250.0));
    }
    common::mm_frame(W, H, v)
}

#[test]
fn a_hand_against_the_other_hands_forearm_is_found() {
    let found = common::tips(&crossing(true), 3);
    assert_eq!(found.len(), 2, "hands A and B, not A's forearm: {found:?}");
    // B's fingertip at column 100, A's at 239 (the drawn boxes' ends farthest from their
    // forearms; the tip is the mean of the pixels within `tip_band_mm` of the farthest,
    // 15 mm along the hand: 3 px in).
    assert!((found[0][0] - 103.0).abs() < 4.0, "{found:?}");
    assert!((found[1][0] - 236.0).abs() < 4.0, "{found:?}");
}

#[test]
fn a_lone_hand_with_its_forearm_is_one_hand() {
    let found = common::tips(&crossing(false), 3);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!((found[0][0] - 236.0).abs() < 4.0, "{found:?}");
}

/// Hand A as in [`crossing`], its forearm held sideways: nearest midway along it (1.03 m,
/// column 100), back to the shoulder on the left (1.3 m at column 20) and to 1.04 m at
/// the wrist.
fn sideways_forearm() -> DepthFrame {
    let mut v = vec![0u16; (W * H) as usize];
    common::ramp(&mut v, W, (0, 280), (50, H), (1400.0, 1400.0));
    common::ramp(&mut v, W, (200, 240), (90, 110), (1030.0, 990.0));
    common::ramp(&mut v, W, (20, 100), (93, 107), (1300.0, 1030.0));
    common::ramp(&mut v, W, (100, 200), (93, 107), (1030.0, 1040.0));
    common::mm_frame(W, H, v)
}

#[test]
fn a_forearm_that_meets_the_hand_far_from_its_nearest_point_is_not_a_hand() {
    // Grown from its nearest point, the forearm meets hand A's region 170 mm away, but it
    // goes on on both sides of that point (to the shoulder and to the hand): a limb, not
    // a distal end.
    let found = common::tips(&sideways_forearm(), 3);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!((found[0][0] - 236.0).abs() < 4.0, "{found:?}");
}
