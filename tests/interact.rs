//! The 3D interaction mode end to end: the built-in scenario's world, driven by the tracker
//! and by the truth, turns the phone and drops the box in both; the tracker-driven run
//! reads nothing of the truth; the same scenario gives the same trajectories; and bad
//! `[interaction]` sections are errors that name the line.

use vts::evaluate::{simulate, track_frames};
use vts::interact::score;
use vts::scenario::{Scenario, INTERACT_SCENARIO};
use vts_tracker::TrackerConfig;

#[test]
fn the_tracked_hands_turn_the_phone_and_push_the_box_off_as_the_true_ones_do() {
    let sc = Scenario::parse(INTERACT_SCENARIO, "interact").expect("scenario");
    let spec = sc.interaction.expect("[interaction]");
    let sim = simulate(&sc).expect("simulate");
    let cfg = sc
        .tracker_config(&TrackerConfig::default())
        .expect("config");
    let outputs = track_frames(&sim.frames, &sim.profile, cfg).expect("track");
    let s = score(&spec, &sim.truth, &outputs, sim.profile.fps);
    assert!(
        s.truth.phone_turned() && s.tracked.phone_turned(),
        "{} / {}",
        s.truth.phone_turn_deg,
        s.tracked.phone_turn_deg
    );
    assert!(s.truth.box_pushed_off() && s.tracked.box_pushed_off());
    assert!(s.outcomes_agree);
    assert_eq!(s.truth.states.len(), sim.frames.len());
    // The phone does not move before the sweep (1.2 s) in either run.
    assert!(s.truth.states[30].phone_deg.abs() < 0.5 && s.tracked.states[30].phone_deg.abs() < 0.5);

    // The tracker-driven run reads only the tracker: without the true hands it is the same.
    let mut blind = sim.truth.clone();
    blind.iter_mut().for_each(|t| t.hands.clear());
    let again = score(&spec, &blind, &outputs, sim.profile.fps);
    assert_eq!(again.tracked, s.tracked);
    assert!(!again.truth.phone_turned());
    // Deterministic.
    assert_eq!(score(&spec, &sim.truth, &outputs, sim.profile.fps), s);
}

#[test]
fn bad_interaction_sections_are_located_errors() {
    let cases = [
        (
            INTERACT_SCENARIO.replace(
                "centre_m = [0.0, 0.05, 1.1]",
                "centre_m = [0.0, 0.05, -1.0]",
            ),
            "[interaction]: centre_m [0.0, 0.05, -1.0]; expected a point in front of the camera",
        ),
        (
            INTERACT_SCENARIO.replace(
                "centre_m = [0.0, 0.05, 1.1]",
                "centre_m = [0.0, 0.05, 1.1]\nbox_at_m = [0.9, 0.0]",
            ),
            "box_at_m [0.9, 0.0] is not on the table",
        ),
        (
            INTERACT_SCENARIO.replace(
                "centre_m = [0.0, 0.05, 1.1]",
                "centre_m = [0.0, 0.05, 1.1]\nphone_size = 3",
            ),
            "unknown field `phone_size`",
        ),
        (
            INTERACT_SCENARIO.replace("[interaction]\ncentre_m = [0.0, 0.05, 1.1]\n", ""),
            "phone_turn_deg_min bounds the interaction run; expected an [interaction] section",
        ),
    ];
    for (text, expected) in cases {
        let err = Scenario::parse(&text, "bad.toml")
            .expect_err("bad")
            .to_string();
        assert!(
            err.starts_with("bad.toml:") && err.contains(expected),
            "{err}\n(expected {expected})"
        );
    }
}
