//! The default segmentation is the one that scores best: both methods on the same simulated
//! frames (taps + swipe, a hand close to the body, a hand beside it), scored against the
//! ground truth's fingertips by detection F1 (found fingertips against the raised truth
//! hands and every detection).

use vts::scenario::Scenario;
use vts::settings::with_planes;
use vts_sim::Simulator;
use vts_tracker::segment::SegmentMethod;
use vts_tracker::{Tracker, TrackerConfig};

#[derive(Debug, Default, Clone, Copy)]
struct Score {
    truth: usize,
    found: usize,
    false_hands: usize,
    err_mm_sum: f64,
}

fn score(text: &str, method: SegmentMethod) -> Score {
    let sc = Scenario::parse(text, "scenario").expect("scenario");
    let mut sim = Simulator::new(sc.sim_config(0).expect("config")).expect("sim");
    let p = sim.config().profile.clone();
    let cfg = TrackerConfig {
        segmentation: method,
        ..with_planes(&TrackerConfig::default(), &sc.planes())
    };
    let hover_m = cfg.touch.hover.offset_mm / 1000.0;
    let mut t = Tracker::new(cfg, p.intrinsics, p.width, p.height).expect("tracker");
    let mut s = Score::default();
    for i in 0..sim.frame_count() {
        let (frame, truth) = sim.render(i).expect("render");
        let out = t.process(&frame).expect("process");
        let mut used = vec![false; out.hands.len()];
        // Hands raised toward the screen (within 0.25 m of the hover plane) and visible.
        for h in truth.hands.iter().filter(|h| {
            h.visible_pixels > 30 && h.fingertip_visible && h.fingertip_m[2] < hover_m + 0.25
        }) {
            s.truth += 1;
            let Some(px) = h.fingertip_px else { continue };
            let best = out
                .hands
                .iter()
                .enumerate()
                .filter_map(|(k, o)| o.measured.map(|m| (k, m)))
                .filter(|(k, _)| !used[*k])
                .map(|(k, m)| (k, m, (m.tip_px[0] - px[0]).hypot(m.tip_px[1] - px[1])))
                .min_by(|a, b| a.2.total_cmp(&b.2));
            if let Some((k, m, d)) = best {
                if d < 20.0 {
                    used[k] = true;
                    s.found += 1;
                    let e: f64 = (0..3)
                        .map(|a| (m.tip_mm[a] as f64 - h.fingertip_m[a] as f64 * 1000.0).powi(2))
                        .sum();
                    s.err_mm_sum += e.sqrt();
                }
            }
        }
        s.false_hands += out
            .hands
            .iter()
            .enumerate()
            .filter(|(k, o)| o.measured.is_some() && !used[*k])
            .count();
    }
    s
}

/// Detection F1: found fingertips against the truth and everything detected.
fn f1(s: &Score) -> f64 {
    2.0 * s.found as f64 / (s.truth + s.found + s.false_hands).max(1) as f64
}

#[test]
fn depth_steps_detect_hands_better_than_the_x_depth_threshold() {
    let scenes = [
        ("taps + swipe", vts::scenario::DEFAULT_SCENARIO),
        (
            "hand close to the body",
            include_str!("../scenarios/close-to-body.toml"),
        ),
        (
            "hand beside the body",
            include_str!("../scenarios/beside-body.toml"),
        ),
    ];
    let mut totals = [0.0f64; 2];
    for (name, text) in scenes {
        let a = score(text, SegmentMethod::DepthStep);
        let b = score(text, SegmentMethod::XDepth);
        for (m, s) in [("depth step", a), ("x-depth", b)] {
            eprintln!(
                "| {name} | {m} | {}/{} | {} | {:.3} | {:.1} mm |",
                s.found,
                s.truth,
                s.false_hands,
                f1(&s),
                s.err_mm_sum / s.found.max(1) as f64
            );
        }
        assert!(
            f1(&a) >= f1(&b),
            "{name}: depth step {a:?} vs x-depth {b:?}"
        );
        // Held to four fifths in every scene: close to the body the retry reaches most of
        // the way to the body (0.964 recall over seeds 1-5 and 7).
        assert!(
            a.found * 5 >= a.truth * 4,
            "{name}: depth step finds too few: {a:?}"
        );
        totals[0] += f1(&a);
        totals[1] += f1(&b);
    }
    assert!(totals[0] > totals[1], "{totals:?}");
}
