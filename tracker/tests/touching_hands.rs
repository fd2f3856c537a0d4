//! Two hands side by side at one depth, touching in the image with no depth step between
//! them (crossing during a swipe, or held together for a two-handed gesture): the region
//! grown from the nearer fingertip takes in much of the other hand, whose own fingertip is
//! left a small region touching it. Both hands are found, each with its own fingertip.

mod common;

use vts_camera::DepthFrame;

const W: u32 = 320;
const H: u32 = 240;

/// A body at 1.4 m. Hand A points right and toward the camera: rows 100–119, its
/// fingertip at column 219 (0.985 m), back to 1.085 m at column 150, its forearm on to
/// 1.25 m at column 80. With `with_b`, hand B points left just below it: rows 120–139, its
/// fingertip at column 140 (1.0 m), back to 1.1 m at column 209, its forearm on to 1.3 m
/// at column 289. Where they touch they differ by less than the 40 mm step over columns
/// 161–188, with no step between them. B's fingertip is 200 mm from A's (2.5 mm a pixel
/// at 1 m), beyond the 180 mm a hand's region reaches.
fn side_by_side(with_b: bool) -> DepthFrame {
    let mut v = vec![0u16; (W * H) as usize];
    common::ramp(&mut v, W, (60, 300), (50, H), (1400.0, 1400.0));
    common::ramp(&mut v, W, (150, 220), (100, 120), (1085.0, 985.0));
    common::ramp(&mut v, W, (80, 150), (103, 117), (1250.0, 1086.0));
    if with_b {
        common::ramp(&mut v, W, (140, 210), (120, 140), (1000.0, 1100.0));
        common::ramp(&mut v, W, (210, 290), (123, 137), (1101.0, 1300.0));
    }
    common::mm_frame(W, H, v)
}

#[test]
fn two_hands_touching_at_one_depth_are_two_hands() {
    let found = common::tips(&side_by_side(true), 2);
    assert_eq!(found.len(), 2, "hands A and B: {found:?}");
    // B's fingertip at column 140 and row 130, A's at column 219 and row 110 (the tip is
    // the mean of the pixels within `tip_band_mm` of the best: a few pixels in).
    assert!(
        (found[0][0] - 143.0).abs() < 5.0 && (found[0][1] - 130.0).abs() < 6.0,
        "B: {found:?}"
    );
    assert!(
        (found[1][0] - 216.0).abs() < 5.0 && (found[1][1] - 110.0).abs() < 6.0,
        "A: {found:?}"
    );
}

#[test]
fn a_lone_hand_with_its_forearm_is_still_one_hand() {
    let found = common::tips(&side_by_side(false), 2);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!((found[0][0] - 216.0).abs() < 5.0, "{found:?}");
}
