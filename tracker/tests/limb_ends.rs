//! One limb, one hand: a forearm raised with the hand held close in front of the shoulder
//! bends the elbow forward, so both ends of the limb stand out toward the camera, parted
//! only by the extent of the region grown first (far-hover). Both ends are found, the
//! second marked as the first's far end; a track holds whichever end it started on, and no
//! second track starts on the other, whichever of the two the depth noise makes nearer.
//! A hand lying against another hand's forearm is not taken for a limb's far end.

mod common;

use vts_camera::DepthFrame;
use vts_tracker::{Plane, Tracker, TrackerConfig};

const W: u32 = 320;
const H: u32 = 240;

/// A body at 2.45 m and, in front of it, one limb 12 rows broad lying across the image:
/// the hand from its fingertip at column 60 (2.20 m) back to the wrist at column 80
/// (2.29 m), the forearm coming forward again to 2.25 m at column 112, and the elbow's
/// end to `elbow_mm` at column 121 (44° across 320 px: 5.6 mm a pixel at 2.25 m, the
/// limb 340 mm long).
fn bent_limb(elbow_mm: f32) -> DepthFrame {
    let mut v = vec![0u16; (W * H) as usize];
    common::ramp(&mut v, W, (30, 290), (40, H), (2450.0, 2450.0));
    let rows = (100, 112);
    common::ramp(&mut v, W, (60, 80), rows, (2200.0, 2290.0));
    common::ramp(&mut v, W, (80, 112), rows, (2290.0, 2250.0));
    common::ramp(&mut v, W, (112, 122), rows, (2250.0, elbow_mm));
    common::mm_frame(W, H, v)
}

/// Two hands at most, the planes `touch_mm` and 100 mm behind it (the key reaching 0.8 m
/// behind the hover plane).
fn tracker(touch_mm: f32) -> Tracker {
    let mut cfg = TrackerConfig {
        max_hands: 2,
        ..TrackerConfig::default()
    };
    cfg.touch.hover = Plane::at_z(touch_mm + 100.0);
    cfg.touch.touch = Plane::at_z(touch_mm);
    Tracker::new(cfg, common::intrinsics(W, H), W, H).expect("tracker")
}

fn at_frame(mut f: DepthFrame, i: u64) -> DepthFrame {
    f.sequence = i;
    f.timestamp_s = i as f64 / 30.0;
    f
}

#[test]
fn both_ends_of_a_bent_limb_are_found_and_the_second_is_the_first_ones_far_end() {
    // The elbow's end nearer than the fingertip, and farther: found first, and second.
    for elbow_mm in [2195.0, 2225.0] {
        let mut t = tracker(2150.0);
        let blobs = t.detect(&bent_limb(elbow_mm)).expect("detect");
        assert_eq!(blobs.len(), 2, "elbow at {elbow_mm} mm: {blobs:?}");
        let (a, b) = (&blobs[0], &blobs[1]);
        let linked = a.far_end_of == Some(b.hand) || b.far_end_of == Some(a.hand);
        assert!(linked, "elbow at {elbow_mm} mm: {blobs:?}");
        assert!(
            a.far_end_of.is_none() || b.far_end_of.is_none(),
            "{blobs:?}"
        );
    }
}

#[test]
fn one_track_holds_a_bent_limb_whichever_end_is_nearer() {
    let mut t = tracker(2150.0);
    // Raised with the elbow still back, then the elbow's end as near as the fingertip,
    // nearer on every other frame.
    let mut ids = Vec::new();
    for i in 0..40u64 {
        let elbow_mm = match i {
            0..=5 => 2260.0,
            _ if i % 2 == 0 => 2195.0,
            _ => 2225.0,
        };
        let out = t
            .process(&at_frame(bent_limb(elbow_mm), i))
            .expect("process");
        // One hand on every frame once confirmed (`confirm_frames` = 2: from the second).
        let expected = usize::from(i >= 1);
        assert_eq!(out.hands.len(), expected, "frame {i}: {:?}", out.hands);
        if let Some(h) = out.hands.first() {
            let tip = h.measured.expect("measured every frame").tip_px;
            assert!(
                (tip[0] - 62.0).abs() < 5.0,
                "frame {i}: the fingertip at {tip:?}"
            );
            ids.push(h.id);
        }
    }
    assert!(ids.iter().all(|&id| id == ids[0]), "{ids:?}");
}

/// A body at 1.4 m; hand A pushed to 0.99 m (fingertip to the right), its forearm running
/// left and back to 1.13 m; hand B pointing left, its own forearm going right and back,
/// `drop` rows below A's forearm; at 0 it lies against its underside, as in `crossing.rs`.
/// The region grown from B's fingertip then takes in the piece of A's forearm beyond A's
/// extent, and meets A's region across that forearm without a step: B looks like the far
/// end of A's limb.
fn crossing(drop: u32) -> DepthFrame {
    let mut v = vec![0u16; (W * H) as usize];
    common::ramp(&mut v, W, (60, 260), (50, H), (1400.0, 1400.0));
    common::ramp(&mut v, W, (200, 240), (90, 110), (1030.0, 990.0));
    common::ramp(&mut v, W, (110, 200), (93, 107), (1130.0, 1030.0));
    common::ramp(
        &mut v,
        W,
        (100, 140),
        (107 + drop, 128 + drop),
        (1030.0, 1070.0),
    );
    common::ramp(
        &mut v,
        W,
        (140, 190),
        (116 + drop, 128 + drop),
        (1070.0, 1250.0),
    );
    common::mm_frame(W, H, v)
}

#[test]
fn two_hands_tracked_before_they_meet_keep_both_ids_when_they_look_like_one_limb() {
    let mut t = tracker(950.0);
    let linked = t.detect(&crossing(0)).expect("detect").to_vec();
    assert_eq!(linked.len(), 2, "{linked:?}");
    assert!(linked.iter().any(|b| b.far_end_of.is_some()), "{linked:?}");
    // B seen apart from A first (30 rows lower), then lying against A's forearm.
    let mut ids = Vec::new();
    for i in 0..30u64 {
        let drop = if i < 10 { 30 } else { 0 };
        let out = t.process(&at_frame(crossing(drop), i)).expect("process");
        if i >= 5 {
            ids.push(out.hands.iter().map(|h| h.id).collect::<Vec<_>>());
        }
    }
    assert!(ids.iter().all(|f| *f == ids[0] && f.len() == 2), "{ids:?}");
}

/// A body at 1.39 m and, in front of it, one limb 14 rows broad lying across the image:
/// the hand from its fingertip at column 60 (1.24 m) to column 85 (1.26 m), the wrist
/// bending back to 1.385 m at column 100, against the body, the forearm coming forward
/// again to 1.265 m at column 130 and the elbow's end to 1.28 m at column 140 (run 9 of
/// `sweeps/close-to-body-users.toml` with `runs = 100`: a hand held close in front of the
/// chest, the elbow bent forward below it). Seen with `elbow`, the arm hanging behind the
/// body without.
fn hand_and_elbow(elbow: bool) -> DepthFrame {
    let mut v = vec![0u16; (W * H) as usize];
    common::ramp(&mut v, W, (30, 290), (40, H), (1390.0, 1390.0));
    let rows = (100, 114);
    common::ramp(&mut v, W, (60, 85), rows, (1240.0, 1260.0));
    common::ramp(&mut v, W, (85, 100), rows, (1260.0, 1385.0));
    if elbow {
        common::ramp(&mut v, W, (100, 130), rows, (1385.0, 1265.0));
        common::ramp(&mut v, W, (130, 140), rows, (1265.0, 1280.0));
    }
    common::mm_frame(W, H, v)
}

#[test]
fn a_hand_and_its_elbow_parted_by_the_band_are_joined_by_the_forearm() {
    let mut t = tracker(1150.0);
    let blobs = t.detect(&hand_and_elbow(true)).expect("detect").to_vec();
    assert_eq!(blobs.len(), 2, "{blobs:?}");
    let (hand, elbow) = (&blobs[0], &blobs[1]);
    assert!(hand.tip_px[0] < 66.0, "the hand first: {blobs:?}");
    assert_eq!(elbow.arm_of, Some(hand.hand), "{blobs:?}");
    assert_eq!(
        (hand.arm_of, hand.far_end_of, elbow.far_end_of),
        (None, None, None)
    );
}

#[test]
fn a_tracked_hand_keeps_its_one_track_when_its_elbow_comes_forward() {
    let mut t = tracker(1150.0);
    for i in 0..30u64 {
        let out = t
            .process(&at_frame(hand_and_elbow(i >= 10), i))
            .expect("process");
        let expected = usize::from(i >= 1);
        assert_eq!(out.hands.len(), expected, "frame {i}: {:?}", out.hands);
        if let Some(h) = out.hands.first() {
            assert_eq!(h.id, 1, "frame {i}");
            let tip = h.measured.expect("measured every frame").tip_px;
            assert!(tip[0] < 66.0, "frame {i}: the fingertip at {tip:?}");
        }
    }
}

/// A body at 1.5 m on the right and an arm held out to the left with the elbow bent: the
/// upper arm 18 rows broad from the body's side at column 160 out to the elbow's outer
/// corner at column 50, at the body's depth, the forearm 16 columns broad up from it to the
/// wrist at row 66 and the hand up to its fingertip at row 30 (3.8 mm a pixel at 1.5 m:
/// the forearm 61 mm broad, the hand 137 mm long), its depth rising evenly from the
/// elbow's to `tip_mm` at the fingertip. At the body's depth, both the fingertip and the
/// elbow's corner are found as extremities of its surface (elbow-out: a tall user waving
/// with the elbow held out). Without `elbow` the upper arm is hidden.
fn arm_out(tip_mm: f32, elbow: bool) -> DepthFrame {
    let mut v = vec![0u16; (W * H) as usize];
    common::ramp(&mut v, W, (160, 300), (80, H), (1500.0, 1500.0));
    if elbow {
        common::ramp(&mut v, W, (50, 160), (124, 142), (1500.0, 1500.0));
    }
    for y in 30..124u32 {
        let z = tip_mm + (1500.0 - tip_mm) * (y - 30) as f32 / 94.0;
        let cols = if y < 66 { (48, 68) } else { (50, 66) };
        common::ramp(&mut v, W, cols, (y, y + 1), (z, z));
    }
    common::mm_frame(W, H, v)
}

#[test]
fn an_elbow_found_at_an_extremity_is_joined_to_its_hand_by_the_forearm() {
    let mut t = tracker(1150.0);
    let blobs = t.detect(&arm_out(1500.0, true)).expect("detect").to_vec();
    assert_eq!(blobs.len(), 2, "the hand and the elbow's corner: {blobs:?}");
    let hand = blobs.iter().find(|b| b.tip_px[1] < 42.0).expect("the hand");
    let elbow = blobs
        .iter()
        .find(|b| b.tip_px[1] > 110.0)
        .expect("the elbow");
    assert!(
        elbow.arm_of == Some(hand.hand) || hand.arm_of == Some(elbow.hand),
        "{blobs:?}"
    );
}

#[test]
fn a_tracked_hand_keeps_its_one_track_when_its_elbow_comes_out_beside_it() {
    // The hand 60 mm in front of the body, its upper arm hidden, then the elbow held out.
    let mut t = tracker(1150.0);
    for i in 0..30u64 {
        let out = t
            .process(&at_frame(arm_out(1440.0, i >= 10), i))
            .expect("process");
        let expected = usize::from(i >= 2);
        assert_eq!(out.hands.len(), expected, "frame {i}: {:?}", out.hands);
        if let Some(h) = out.hands.first() {
            assert_eq!(h.id, 1, "frame {i}");
            let tip = h.measured.expect("measured every frame").tip_px;
            assert!(tip[1] < 42.0, "frame {i}: the fingertip at {tip:?}");
        }
    }
}
