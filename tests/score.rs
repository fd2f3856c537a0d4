//! Every metric of `vts::score` on small hand-made streams whose answers are known.

use vts::score::{score, ErrorStats, ScoreConfig};
use vts_sim::{HandTruth, Side, Truth};
use vts_tracker::touch::ScreenMap;
use vts_tracker::{Event, EventKind, HandOutput, Measured, Output, TouchState, TrackerConfig};

const FPS: f32 = 30.0;

/// A truth hand with its fingertip at `tip_mm` (camera frame), seen at pixel `px`.
fn th(side: Side, tip_mm: [f32; 3], px: [f32; 2]) -> HandTruth {
    let m = tip_mm.map(|v| v / 1000.0);
    HandTruth {
        side,
        palm_m: [m[0], m[1] + 0.05, m[2] + 0.05],
        fingertip_m: m,
        palm_px: Some(px),
        fingertip_px: Some(px),
        visible_pixels: 500,
        fingertip_visible: true,
        plane_distance_m: vec![m[2] - 1.05, m[2] - 0.95],
        reached: true,
        at_rest: false,
        body_clearance_m: vts_sim::CLEARANCE_MAX_M,
    }
}

fn truth(frame: usize, hands: Vec<HandTruth>) -> Truth {
    Truth {
        frame: frame as u64,
        time_s: frame as f64 / FPS as f64,
        hands,
        ..Truth::default()
    }
}

/// A tracked hand measured at `tip_mm` / `px`, its pointer at `pointer_px`.
fn hand(id: u32, tip_mm: [f32; 3], px: [f32; 2], pointer_px: [f32; 2]) -> HandOutput {
    HandOutput {
        id,
        side: vts_tracker::Side::Right,
        state: TouchState::Hover,
        measured: Some(Measured {
            tip_px: px,
            tip_mm,
            centroid_px: px,
            centroid_mm: tip_mm,
            area_px: 500,
            area_mm2: 6000.0,
            orientation_rad: 0.0,
        }),
        missed: 0,
        predicted_px: pointer_px,
        filtered_px: pointer_px,
        filtered_mm: tip_mm,
        plane_distance_mm: [tip_mm[2] - 1050.0, tip_mm[2] - 950.0],
        plane_mm: [0.0, 0.0],
        screen: [0.5, 0.5],
    }
}

fn output(frame: usize, hands: Vec<HandOutput>, events: Vec<Event>) -> Output {
    Output {
        frame: frame as u64,
        time_s: frame as f64 / FPS as f64,
        body_mm: Some(1400),
        hands,
        events,
    }
}

fn down(frame: usize, plane_mm: [f32; 2]) -> Event {
    Event {
        kind: EventKind::TouchDown,
        frame: frame as u64,
        time_s: frame as f64 / FPS as f64,
        hand: 1,
        side: vts_tracker::Side::Right,
        px: [0.0; 2],
        plane_mm,
        screen: [0.5; 2],
    }
}

fn run(t: &[Truth], o: &[Output]) -> vts::score::Metrics {
    let cfg = TrackerConfig::default();
    let screen = ScreenMap::new(&cfg.touch, [1.0, 0.75]);
    score(t, o, &cfg, &screen, FPS, &ScoreConfig::default())
}

const P: [f32; 3] = [0.0, 0.0, 1000.0];

#[test]
fn perfect_tracking_scores_perfectly() {
    let t: Vec<_> = (0..10)
        .map(|i| truth(i, vec![th(Side::Right, P, [160.0, 120.0])]))
        .collect();
    let o: Vec<_> = (0..10)
        .map(|i| output(i, vec![hand(1, P, [160.0, 120.0], [160.0, 120.0])], vec![]))
        .collect();
    let m = run(&t, &o);
    assert_eq!(
        (m.truth_hands, m.matched, m.misses, m.false_positives),
        (10, 10, 0, 0)
    );
    assert_eq!(
        (m.recall, m.precision, m.mota, m.idf1),
        (Some(1.0), Some(1.0), Some(1.0), Some(1.0))
    );
    assert_eq!(m.motp_mm, Some(0.0));
    assert_eq!(m.tip_raw_mm.rmse, 0.0);
    assert_eq!(m.id_switches, 0);
    assert_eq!(m.jitter_px, Some(0.0));
}

/// `n` frames of one hand at `P`, tracked exactly.
fn tracked_perfectly(n: usize) -> (Vec<Truth>, Vec<Output>) {
    let t = (0..n)
        .map(|i| truth(i, vec![th(Side::Right, P, [160.0, 120.0])]))
        .collect();
    let o = (0..n)
        .map(|i| output(i, vec![hand(1, P, [160.0, 120.0], [160.0, 120.0])], vec![]))
        .collect();
    (t, o)
}

#[test]
fn a_miss_and_a_false_positive_cost_mota() {
    let (t, mut o) = tracked_perfectly(4);
    o[1].hands.clear(); // missed
    o[3].hands.push(hand(
        2,
        [300.0, 0.0, 1000.0],
        [250.0, 120.0],
        [250.0, 120.0],
    )); // nothing there
    let m = run(&t, &o);
    assert_eq!((m.matched, m.misses, m.false_positives), (3, 1, 1));
    assert_eq!(m.mota, Some(0.5));
    assert_eq!(m.recall, Some(0.75));
    assert_eq!(m.precision, Some(0.75));
    // IDTP 3 of 4 truth + 4 hypotheses.
    assert_eq!(m.idf1, Some(0.75));
}

#[test]
fn a_false_hand_with_no_hand_there_is_a_phantom_and_a_badly_measured_hand_is_not() {
    let (t, mut o) = tracked_perfectly(4);
    // Frame 1: the real hand, its fingertip measured 80 mm off (beyond the 60 mm gate) but
    // its centroid on the hand.
    let mut off = hand(1, [80.0, 0.0, 1000.0], [180.0, 120.0], [180.0, 120.0]);
    if let Some(m) = off.measured.as_mut() {
        m.centroid_mm = [20.0, 0.0, 1020.0];
    }
    o[1].hands = vec![off];
    // Frame 2: a second hand 300 mm from the real one (an elbow, a leg): a phantom.
    o[2].hands.push(hand(
        2,
        [300.0, 0.0, 1000.0],
        [250.0, 120.0],
        [250.0, 120.0],
    ));
    // Frame 3: one at 140 mm from the fingertip, within 2.5 gates: that hand, not a phantom.
    o[3].hands.push(hand(
        3,
        [0.0, 140.0, 1000.0],
        [160.0, 170.0],
        [160.0, 170.0],
    ));
    let m = run(&t, &o);
    assert_eq!((m.false_positives, m.phantom_hands), (3, 1));
    let minutes = 4.0 / FPS as f64 / 60.0;
    assert!((m.phantom_hands_per_min - 1.0 / minutes).abs() < 1e-9);
    assert!((m.false_hands_per_min - 3.0 / minutes).abs() < 1e-9);
}

#[test]
fn an_id_switch_is_counted_and_costs_idf1() {
    let t: Vec<_> = (0..4)
        .map(|i| truth(i, vec![th(Side::Right, P, [160.0, 120.0])]))
        .collect();
    let o: Vec<_> = (0..4)
        .map(|i| {
            output(
                i,
                vec![hand(
                    if i < 2 { 1 } else { 2 },
                    P,
                    [160.0, 120.0],
                    [160.0, 120.0],
                )],
                vec![],
            )
        })
        .collect();
    let m = run(&t, &o);
    assert_eq!(m.id_switches, 1);
    assert_eq!(m.mota, Some(0.75));
    assert_eq!(m.idf1, Some(0.5));
}

#[test]
fn error_statistics_are_rmse_median_and_p95() {
    let s = ErrorStats::of(&mut [3.0, 1.0, 4.0, 2.0]);
    assert_eq!(s.n, 4);
    assert!((s.rmse - 7.5f64.sqrt()).abs() < 1e-12);
    assert_eq!((s.median, s.p95), (2.0, 4.0));
    // Through the scorer: fingertips 1, 2, 3, 4 mm off in x, 1 px per mm.
    let t: Vec<_> = (0..4)
        .map(|i| truth(i, vec![th(Side::Right, P, [160.0, 120.0])]))
        .collect();
    let o: Vec<_> = (0..4)
        .map(|i| {
            let e = i as f32 + 1.0;
            output(
                i,
                vec![hand(
                    1,
                    [e, 0.0, 1000.0],
                    [160.0 + e, 120.0],
                    [160.0, 120.0],
                )],
                vec![],
            )
        })
        .collect();
    let m = run(&t, &o);
    assert!((m.tip_raw_mm.median - 2.0).abs() < 1e-4 && (m.tip_raw_mm.p95 - 4.0).abs() < 1e-4);
    assert!((m.tip_raw_px.rmse - 7.5f64.sqrt()).abs() < 1e-4);
    assert_eq!(m.tip_filtered_px.rmse, 0.0);
    assert!((m.motp_mm.unwrap_or(0.0) - 2.5).abs() < 1e-4);
}

#[test]
fn a_hand_at_rest_is_neither_scored_nor_a_false_positive() {
    // The fingertip 0.35 m behind the hover plane: not raised.
    let rest = [0.0, 300.0, 1400.0];
    let t: Vec<_> = (0..3)
        .map(|i| truth(i, vec![th(Side::Left, rest, [160.0, 200.0])]))
        .collect();
    let o: Vec<_> = (0..3)
        .map(|i| {
            output(
                i,
                vec![hand(
                    1,
                    [20.0, 340.0, 1430.0],
                    [162.0, 205.0],
                    [162.0, 205.0],
                )],
                vec![],
            )
        })
        .collect();
    let m = run(&t, &o);
    assert_eq!((m.truth_hands, m.false_positives, m.mota), (0, 0, None));
}

#[test]
fn a_hand_passing_the_hip_is_scored_only_once_it_is_clear_of_the_body() {
    // In the interaction zone (0.05 m behind the hover plane), found on every frame; its
    // fingertip 4, 9, 10 and 30 cm clear of the torso.
    let tip = [0.0, 100.0, 1100.0];
    let clear = [0.04, 0.09, 0.10, 0.30];
    let t: Vec<_> = clear
        .iter()
        .enumerate()
        .map(|(i, &c)| {
            let mut h = th(Side::Left, tip, [160.0, 140.0]);
            h.body_clearance_m = c;
            truth(i, vec![h])
        })
        .collect();
    let o: Vec<_> = (0..clear.len())
        .map(|i| {
            output(
                i,
                vec![hand(1, tip, [160.0, 140.0], [160.0, 140.0])],
                vec![],
            )
        })
        .collect();
    let m = run(&t, &o);
    // The first two frames count neither way: not misses, and the detection no false hand.
    assert_eq!((m.truth_hands, m.matched, m.false_positives), (2, 2, 0));
    // Not found while still on the body: no miss either.
    let o: Vec<_> = (0..clear.len())
        .map(|i| {
            let hands = if i < 2 {
                vec![]
            } else {
                vec![hand(1, tip, [160.0, 140.0], [160.0, 140.0])]
            };
            output(i, hands, vec![])
        })
        .collect();
    let m = run(&t, &o);
    assert_eq!((m.truth_hands, m.misses), (2, 0));
}

/// A truth fingertip that pushes through the touch plane (950 mm) at frame 5 and comes
/// back at frame 9.
fn touching_truth(n: usize) -> Vec<Truth> {
    (0..n)
        .map(|i| {
            let z = if (5..9).contains(&i) { 940.0 } else { 1000.0 };
            truth(i, vec![th(Side::Right, [-100.0, 20.0, z], [200.0, 130.0])])
        })
        .collect()
}

#[test]
fn touch_downs_match_within_two_frames_with_latency_and_position_error() {
    let t = touching_truth(60);
    let mut o: Vec<_> = (0..60).map(|i| output(i, vec![], vec![])).collect();
    // The truth point (−100, 20) mm on the plane is (100, 20) mm in the user's axes.
    o[6].events.push(down(6, [103.0, 24.0]));
    let m = run(&t, &o);
    assert_eq!(
        (m.truth_touch_downs, m.touch_downs, m.touch_matched),
        (1, 1, 1)
    );
    assert_eq!(
        (m.touch_precision, m.touch_recall, m.touch_f1),
        (Some(1.0), Some(1.0), Some(1.0))
    );
    assert_eq!(m.touch_latency_frames, Some(1.0));
    assert!(
        (m.touch_position_error_mm.unwrap_or(0.0) - 5.0).abs() < 1e-3,
        "{:?}",
        m.touch_position_error_mm
    );
    assert_eq!(m.false_touches_per_min, 0.0);
    // Three frames late is a miss and a false touch: 1 in 60 frames = 2 s → 30 per minute.
    let mut o: Vec<_> = (0..60).map(|i| output(i, vec![], vec![])).collect();
    o[8].events.push(down(8, [100.0, 20.0]));
    let m = run(&t, &o);
    assert_eq!((m.touch_matched, m.touch_f1), (0, Some(0.0)));
    assert!((m.false_touches_per_min - 30.0).abs() < 1e-9);
}

#[test]
fn jitter_is_the_rms_pointer_motion_while_the_truth_is_still() {
    let t: Vec<_> = (0..11)
        .map(|i| truth(i, vec![th(Side::Right, P, [160.0, 120.0])]))
        .collect();
    let o: Vec<_> = (0..11)
        .map(|i| {
            let x = if i % 2 == 0 { 159.5 } else { 160.5 };
            output(i, vec![hand(1, P, [160.0, 120.0], [x, 120.0])], vec![])
        })
        .collect();
    let m = run(&t, &o);
    assert_eq!(m.jitter_samples, 10);
    assert!((m.jitter_px.unwrap_or(0.0) - 1.0).abs() < 1e-9);
}

/// Truth moving 30 mm (10 px) a frame (0.9 m/s); the pointer `delay` frames behind.
fn lagging(delay: f32) -> vts::score::Metrics {
    let x_px = |f: f32| 60.0 + 10.0 * f;
    let t: Vec<_> = (0..30)
        .map(|i| {
            truth(
                i,
                vec![th(
                    Side::Right,
                    [30.0 * i as f32 - 300.0, 0.0, 1000.0],
                    [x_px(i as f32), 120.0],
                )],
            )
        })
        .collect();
    let o: Vec<_> = (0..30)
        .map(|i| {
            let tip = [30.0 * i as f32 - 300.0, 0.0, 1000.0];
            output(
                i,
                vec![hand(
                    1,
                    tip,
                    [x_px(i as f32), 120.0],
                    [x_px(i as f32 - delay), 120.0],
                )],
                vec![],
            )
        })
        .collect();
    run(&t, &o)
}

#[test]
fn lag_is_the_shift_that_best_aligns_the_pointer_with_the_truth() {
    assert_eq!(lagging(0.0).lag_frames, Some(0.0));
    let two = lagging(2.0);
    assert!(two.lag_samples > 20);
    assert!(
        (two.lag_frames.unwrap_or(0.0) - 2.0).abs() < 1e-6,
        "{:?}",
        two.lag_frames
    );
    let half = lagging(1.5).lag_frames.unwrap_or(0.0);
    assert!((half - 1.5).abs() < 0.05, "{half}");
}

#[test]
fn a_hand_with_its_fingertip_hidden_is_neither_scored_nor_a_false_positive() {
    // Raised (1.0 m, in front of the hover plane), its pixels in view, its fingertip hidden
    // (its own palm in front of it, say): the tracker's hand on it counts neither way.
    let tip = [0.0, 20.0, 1000.0];
    let mut hidden = th(Side::Left, tip, [160.0, 120.0]);
    hidden.fingertip_visible = false;
    let t: Vec<_> = (0..3).map(|i| truth(i, vec![hidden.clone()])).collect();
    let o: Vec<_> = (0..3)
        .map(|i| {
            let h = hand(1, [10.0, 40.0, 1010.0], [162.0, 124.0], [162.0, 124.0]);
            output(i, vec![h], vec![])
        })
        .collect();
    let m = run(&t, &o);
    assert_eq!((m.truth_hands, m.false_positives, m.misses), (0, 0, 0));
    // With its fingertip in view the same hand is a true positive.
    let t: Vec<_> = (0..3)
        .map(|i| truth(i, vec![th(Side::Left, tip, [160.0, 120.0])]))
        .collect();
    let m = run(&t, &o);
    assert_eq!((m.truth_hands, m.matched, m.false_positives), (3, 3, 0));
}

#[test]
fn a_touch_down_is_where_the_truth_fingertip_crossed_the_plane() {
    // Sweeping in: 60 mm a frame along x and 20 mm toward the camera; the touch plane
    // (950 mm) is crossed a quarter of the way from frame 4 (955 mm) to frame 5 (935 mm),
    // at x = 4·60 + 15 = 255 mm (the user's x: −255).
    let t: Vec<_> = (0..20)
        .map(|i| {
            let tip = [60.0 * i as f32, 20.0, 1035.0 - 20.0 * i as f32];
            truth(i, vec![th(Side::Right, tip, [200.0, 130.0])])
        })
        .collect();
    let mut o: Vec<_> = (0..20).map(|i| output(i, vec![], vec![])).collect();
    o[5].events.push(down(5, [-255.0, 20.0]));
    let m = run(&t, &o);
    assert_eq!(m.touch_matched, 1);
    let err = m.touch_position_error_mm.unwrap_or(f64::NAN);
    assert!(err < 1e-3, "position error {err} mm");
}
