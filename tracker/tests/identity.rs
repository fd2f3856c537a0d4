//! Identity over gaps and crossings: a hand hidden for up to `coast_s` comes back with its
//! id and side, a hand gone longer comes back with a new id (never a reused one), and two
//! hands that cross keep theirs; a hand hidden beside another coasts up to
//! `hidden_coast_s`; a side is settled when a track is confirmed, so a fragment that never
//! is cannot take it from the hand; a fingertip that hops for a frame does not move the
//! pointer.

mod common;

use common::{drawn_frame, DrawnHand};
use std::collections::BTreeSet;
use vts_tracker::{EventKind, Side, Tracker, TrackerConfig};

fn hand(x: f32, y: f32) -> DrawnHand {
    DrawnHand {
        x,
        y,
        r_px: 13.0,
        z_mm: 1000.0,
        dome_mm: 40.0,
    }
}

/// Each frame's measured hands as (id, side, filtered x), and the (frame, kind, id) of
/// every `entered` and `left`.
type Tracked = (Vec<Vec<(u32, Side, f32)>>, Vec<(u64, EventKind, u32)>);

/// A tracker of 320×240 frames with `cfg`.
fn tracker_with(cfg: TrackerConfig) -> Tracker {
    Tracker::new(cfg, common::intrinsics(320, 240), 320, 240).expect("tracker")
}

/// Runs a default tracker over `n` frames of `hands_at(i)`.
fn track(n: u64, hands_at: impl Fn(u64) -> Vec<DrawnHand>) -> Tracked {
    track_with(TrackerConfig::default(), n, hands_at)
}

/// Runs a tracker with `cfg` over `n` frames of `hands_at(i)`.
fn track_with(cfg: TrackerConfig, n: u64, hands_at: impl Fn(u64) -> Vec<DrawnHand>) -> Tracked {
    let mut t = tracker_with(cfg);
    let (mut per_frame, mut events) = (vec![], vec![]);
    for i in 0..n {
        let out = t
            .process(&drawn_frame(320, 240, 1400.0, &hands_at(i), i))
            .expect("process");
        per_frame.push(
            out.hands
                .iter()
                .filter(|h| h.measured.is_some())
                .map(|h| (h.id, h.side, h.filtered_px[0]))
                .collect(),
        );
        events.extend(
            out.events
                .iter()
                .filter(|e| matches!(e.kind, EventKind::Entered | EventKind::Left))
                .map(|e| (i, e.kind, e.hand)),
        );
    }
    (per_frame, events)
}

#[test]
fn a_hand_hidden_briefly_keeps_its_id_and_one_gone_long_gets_a_new_one() {
    // Hidden for 14 frames (0.47 s, under coast_s = 0.5 s) while it moves 30 px, then for
    // 30 frames (1 s).
    let x = |i: u64| 100.0 + i as f32 * 0.5;
    let (frames, events) = track(160, |i| {
        if (40..54).contains(&i) || (100..130).contains(&i) {
            vec![]
        } else {
            vec![hand(x(i), 120.0)]
        }
    });
    let ids = |r: std::ops::Range<usize>| -> BTreeSet<u32> {
        frames[r].iter().flatten().map(|h| h.0).collect()
    };
    let before = ids(5..40);
    assert_eq!(before.len(), 1, "{events:?}");
    assert_eq!(
        ids(54..100),
        before,
        "the same id after 0.47 s hidden: {events:?}"
    );
    let after = ids(132..160);
    assert_eq!(after.len(), 1);
    assert!(
        after.is_disjoint(&before),
        "a new id after 1 s, never a reused one: {events:?}"
    );
    let first = frames[5][0].1;
    assert!(
        frames[5..100].iter().flatten().all(|h| h.1 == first),
        "the side holds while tracked"
    );
    // One `left` (after the long gap), one `entered` each time.
    let kinds: Vec<_> = events.iter().map(|e| e.1).collect();
    assert_eq!(
        kinds,
        [EventKind::Entered, EventKind::Left, EventKind::Entered],
        "{events:?}"
    );
}

#[test]
fn two_hands_that_cross_keep_their_ids() {
    // They swap sides in 0.4 s (12 frames), one passing 60 mm behind the other.
    let (frames, _) = track(60, |i| {
        let s = ((i as f32 - 20.0) / 12.0).clamp(0.0, 1.0);
        let mut a = hand(110.0 + 100.0 * s, 110.0);
        let mut b = hand(210.0 - 100.0 * s, 130.0);
        a.z_mm = 960.0;
        b.z_mm = 1020.0;
        vec![a, b]
    });
    let at = |f: usize| -> Vec<(u32, f32)> {
        let mut v: Vec<_> = frames[f].iter().map(|h| (h.0, h.2)).collect();
        v.sort_by(|p, q| p.1.total_cmp(&q.1));
        v
    };
    let (start, end) = (at(15), at(55));
    assert_eq!(start.len(), 2, "{start:?}");
    assert_eq!(end.len(), 2, "{end:?}");
    // The id on the image's left at the start is on its right at the end.
    assert_eq!(start[0].0, end[1].0, "{start:?} → {end:?}");
    assert_eq!(start[1].0, end[0].0, "{start:?} → {end:?}");
}

#[test]
fn a_hand_hidden_beside_another_coasts_longer_than_one_gone_alone() {
    // Hand b is out of sight for 1 s (30 frames, over coast_s = 0.5 s, under
    // hidden_coast_s = 2 s): beside hand a (within gate_mm of a's box: behind it, or
    // merged into its region) it keeps its id; far from any hand it gets a new one.
    let run = |bx: f32| {
        track(100, |i| {
            let mut v = vec![hand(100.0, 120.0)];
            if !(30..60).contains(&i) {
                v.push(hand(bx, 120.0));
            }
            v
        })
    };
    let ids_of_b = |frames: &[Vec<(u32, Side, f32)>], r: std::ops::Range<usize>| {
        frames[r]
            .iter()
            .flatten()
            .filter(|h| h.2 > 125.0)
            .map(|h| h.0)
            .collect::<BTreeSet<u32>>()
    };
    let (beside, events) = run(150.0);
    let before = ids_of_b(&beside, 10..30);
    assert_eq!(before.len(), 1, "{events:?}");
    assert_eq!(ids_of_b(&beside, 62..100), before, "{events:?}");
    assert!(
        !events.iter().any(|e| e.1 == EventKind::Left),
        "no hand left: {events:?}"
    );
    let (apart, events) = run(260.0);
    let before = ids_of_b(&apart, 10..30);
    let after = ids_of_b(&apart, 62..100);
    assert_eq!((before.len(), after.len()), (1, 1), "{events:?}");
    assert!(before.is_disjoint(&after), "a new id: {events:?}");
}

#[test]
fn a_fragment_seen_for_one_frame_beside_a_new_hand_does_not_take_its_side() {
    // Frame 0 shows a new hand on the image's left (the user's right) and, on the same
    // side, above it, a fragment that is never seen again (an elbow as the arm rises),
    // drawn nearer and farther than the hand. The hand is confirmed as the right hand
    // (under the old spawn rule, as the left).
    for fragment_z in [900.0, 1100.0] {
        let (frames, events) = track(20, |i| {
            let mut hands = vec![hand(110.0, 160.0)];
            if i == 0 {
                hands.push(DrawnHand {
                    z_mm: fragment_z,
                    ..hand(135.0, 75.0)
                });
            }
            hands
        });
        let sides: Vec<Side> = frames[2..].iter().flatten().map(|h| h.1).collect();
        assert_eq!(sides.len(), 18, "the hand on every frame: {events:?}");
        assert!(
            sides.iter().all(|&s| s == Side::Right),
            "fragment at {fragment_z} mm: {events:?} {frames:?}"
        );
    }
}

#[test]
fn a_hand_that_leaves_the_view_is_gone_as_soon_as_it_is_predicted_outside() {
    // Moving right at 6 px a frame, the hand is last drawn at x = 296 (frame 36); its
    // prediction passes the image's edge (x = 320) 4 frames later. It leaves then, not
    // after coast_s (15 frames), and is not reported coasting outside the image meanwhile.
    let x = |i: u64| 80.0 + i as f32 * 6.0;
    let mut t = tracker_with(TrackerConfig::default());
    let mut left_at = None;
    for i in 0..60u64 {
        let hands = if x(i) <= 296.0 {
            vec![hand(x(i), 120.0)]
        } else {
            vec![]
        };
        let out = t
            .process(&drawn_frame(320, 240, 1400.0, &hands, i))
            .expect("process");
        for h in &out.hands {
            assert!(
                (0.0..320.0).contains(&h.filtered_px[0]),
                "frame {i}: a hand reported at x = {}",
                h.filtered_px[0]
            );
        }
        if out.events.iter().any(|e| e.kind == EventKind::Left) {
            left_at.get_or_insert(i);
        }
    }
    let left_at = left_at.expect("the hand left");
    assert!(
        (37..=42).contains(&left_at),
        "left at frame {left_at}, last seen at frame 36"
    );
}

#[test]
fn a_new_hand_at_the_bodys_depth_is_confirmed_a_frame_later_than_one_in_front_of_it() {
    // The body slab is at 1400 mm. A hand 440 mm in front of it (its nearest point) is
    // reported on its second frame; one held against it, its nearest point 90 mm nearer
    // (less than `close_gap_mm`: at the body's depth, where an elbow or a leg can pass a
    // hand's tests for a moment), on its third.
    let cfg = TrackerConfig::default();
    let a = cfg.association;
    assert!(a.confirm_frames_at_body > a.confirm_frames);
    assert_eq!(cfg.depth_step.close_gap_mm, 100.0);
    for (z_mm, frames) in [
        (970.0, a.confirm_frames),
        (1320.0, a.confirm_frames_at_body),
    ] {
        let (per_frame, events) = track(6, |_| {
            vec![DrawnHand {
                z_mm,
                dome_mm: 10.0,
                ..hand(160.0, 120.0)
            }]
        });
        let entered = events.iter().find(|e| e.1 == EventKind::Entered);
        assert_eq!(
            entered.map(|e| e.0),
            Some(frames as u64 - 1),
            "hand at {z_mm} mm: {events:?}"
        );
        assert!(per_frame[frames as usize - 2].is_empty());
        assert_eq!(per_frame[5].len(), 1, "hand at {z_mm} mm: {per_frame:?}");
    }
    // A count at the body smaller than `confirm_frames` counts as `confirm_frames`.
    let mut cfg = TrackerConfig::default();
    (
        cfg.association.confirm_frames,
        cfg.association.confirm_frames_at_body,
    ) = (4, 2);
    let (_, events) = track_with(cfg, 6, |_| {
        vec![DrawnHand {
            z_mm: 1320.0,
            dome_mm: 10.0,
            ..hand(160.0, 120.0)
        }]
    });
    assert_eq!(
        events.first().map(|e| (e.0, e.1)),
        Some((3, EventKind::Entered))
    );
}

/// A hand at rest, and on frame 30 a small bump 20 px out at its edge, 30 mm nearer: the
/// fingertip finder lands on it (50 mm from the fingertip at 1 m).
fn hand_with_bump(
    bump: impl Fn(u64) -> bool,
    x: impl Fn(u64) -> f32,
) -> impl Fn(u64) -> Vec<DrawnHand> {
    move |i| {
        let mut hands = vec![DrawnHand {
            r_px: 16.0,
            ..hand(x(i), 120.0)
        }];
        if bump(i) {
            hands.push(DrawnHand {
                x: x(i) + 20.0,
                y: 120.0,
                r_px: 5.0,
                z_mm: 970.0,
                dome_mm: 10.0,
            });
        }
        hands
    }
}

#[test]
fn a_fingertip_that_hops_for_a_frame_does_not_move_the_pointer_and_one_that_stays_does() {
    let mut off = TrackerConfig::default();
    off.association.tip_hop_mm = 0.0;
    let x_at = |f: &[Vec<(u32, Side, f32)>], i: usize| f[i][0].2;
    // One frame: held with the guard, followed without it.
    let once = hand_with_bump(|i| i == 30, |_| 160.0);
    let (g, _) = track(40, &once);
    let (u, _) = track_with(off, 40, &once);
    assert!((x_at(&g, 30) - x_at(&g, 29)).abs() < 1.0, "{g:?}");
    assert!(x_at(&u, 30) - x_at(&u, 29) > 3.0, "{u:?}");
    // From frame 30 on: taken on its second frame.
    let (s, _) = track(40, hand_with_bump(|i| i >= 30, |_| 160.0));
    assert!((x_at(&s, 30) - x_at(&s, 29)).abs() < 1.0, "{s:?}");
    assert!(x_at(&s, 31) - x_at(&s, 29) > 3.0, "{s:?}");
    // The whole hand jumping 20 px keeps its offset: followed at once, as without the guard.
    let jump = |i: u64| if i < 30 { 140.0 } else { 160.0 };
    let (moved, _) = track(40, hand_with_bump(|_| false, jump));
    let (moved_off, _) = track_with(off, 40, hand_with_bump(|_| false, jump));
    assert_eq!(moved[30], moved_off[30]);
    assert!(x_at(&moved, 30) - x_at(&moved, 29) > 3.0, "{moved:?}");
}
