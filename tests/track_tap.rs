//! The whole chain on a scripted tap: the physical Zcam simulation, the tracker (which sees
//! only the frames), and its events against the ground truth's plane crossings.

use vts::scenario::Scenario;
use vts::settings::with_planes;
use vts_sim::Simulator;
use vts_tracker::{EventKind, Tracker, TrackerConfig};

const TAP: &str = include_str!("../scenarios/tap.toml");

#[test]
fn a_scripted_tap_gives_one_down_one_up_one_click_on_time() {
    let sc = Scenario::parse(TAP, "tap.toml").expect("scenario");
    let mut sim = Simulator::new(sc.sim_config(0).expect("config")).expect("sim");
    let p = sim.config().profile.clone();
    let cfg = with_planes(&TrackerConfig::default(), &sc.planes());
    let mut tracker = Tracker::new(cfg, p.intrinsics, p.width, p.height).expect("tracker");
    let (mut truth_downs, mut truth_ups) = (vec![], vec![]);
    let mut events = vec![];
    let mut prev = f32::INFINITY;
    for i in 0..sim.frame_count() {
        let (frame, truth) = sim.render(i).expect("render");
        let right = truth
            .hands
            .iter()
            .find(|h| h.side == vts_sim::body::Side::Right)
            .expect("right hand");
        let d = right.plane_distance_m[1];
        if prev >= 0.0 && d < 0.0 {
            truth_downs.push(i);
        }
        if prev < 0.0 && d >= 0.0 {
            truth_ups.push(i);
        }
        prev = d;
        for e in &tracker.process(&frame).expect("process").events {
            if matches!(
                e.kind,
                EventKind::TouchDown | EventKind::TouchUp | EventKind::Click
            ) {
                events.push((e.kind, e.frame, e.side));
            }
        }
    }
    eprintln!("truth: downs {truth_downs:?}, ups {truth_ups:?}; tracker: {events:?}");
    assert_eq!(
        (truth_downs.len(), truth_ups.len()),
        (1, 1),
        "the script taps once"
    );
    let (down, up) = (truth_downs[0], truth_ups[0]);
    let kinds: Vec<EventKind> = events.iter().map(|e| e.0).collect();
    assert_eq!(
        kinds,
        [EventKind::TouchDown, EventKind::TouchUp, EventKind::Click]
    );
    assert!(
        events[0].1.abs_diff(down) <= 2,
        "down at {} vs truth {down}",
        events[0].1
    );
    assert!(
        events[1].1.abs_diff(up) <= 2,
        "up at {} vs truth {up}",
        events[1].1
    );
    assert_eq!(events[2].1, events[1].1, "the click comes with the up");
    assert!(
        events.iter().all(|e| e.2 == vts_tracker::Side::Right),
        "{events:?}"
    );
}
