//! The truth's `fingertip_visible` says whether anything is in front of the fingertip. An
//! open palm waving toward the camera shows its fingertips side on: a ray aimed at the
//! exact tip grazes past the finger onto the wall behind, and that tip is in plain view.
//! (The truth used to call such tips hidden on 36 of `wave-hello`'s 86 waving frames.)

use vts::scenario::Scenario;
use vts_sim::Simulator;

#[test]
fn a_waving_open_palm_shows_its_fingertip_on_every_frame() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/wave-hello.toml");
    let text = std::fs::read_to_string(path).expect("scenarios/wave-hello.toml");
    let s = Scenario::parse(&text, path).expect("scenario");
    let mut sim = Simulator::new(s.sim_config(1).expect("config")).expect("simulator");
    let (mut raised, mut hidden) = (0, vec![]);
    for i in 0..sim.frame_count() {
        let (_, truth) = sim.render(i).expect("render");
        // The wave beside the head: the fingertip above the camera's axis (on the way up
        // the palm can hide it, rightly).
        let waving = |h: &&vts_sim::HandTruth| !h.at_rest && h.fingertip_m[1] < 0.0;
        for h in truth.hands.iter().filter(waving) {
            raised += 1;
            if !h.fingertip_visible {
                hidden.push(i);
            }
        }
    }
    assert!(raised > 60, "the hand waves on {raised} frames");
    assert!(
        hidden.is_empty(),
        "fingertip hidden on frames {hidden:?} of {raised}"
    );
}
