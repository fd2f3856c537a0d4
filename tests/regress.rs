//! The regression gate: a fast subset of the library meets its `[expect]` bounds here (CI
//! runs `vts regress` on the whole library in release mode), and a bound the tracker cannot
//! meet is reported as missed.

use vts::evaluate::evaluate;
use vts::scenario::Scenario;
use vts_tracker::TrackerConfig;

fn scenario(name: &str) -> (String, Scenario) {
    let path = format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("scenario file");
    let sc = Scenario::parse(&text, &path).expect("scenario");
    (text, sc)
}

#[test]
fn a_fast_subset_of_the_library_meets_its_expectations() {
    for name in ["tap", "hover", "near-miss", "hold-still"] {
        let (_, sc) = scenario(name);
        assert!(
            !sc.expect.bounds().is_empty(),
            "{name} states no expectations"
        );
        let r = evaluate(&sc, &TrackerConfig::default()).expect("evaluate");
        for c in &r.checks {
            assert!(
                c.pass,
                "{name}: {} bound {} measured {:?}",
                c.key, c.bound, c.measured
            );
        }
    }
}

#[test]
fn an_impossible_expectation_is_missed() {
    let (text, _) = scenario("tap");
    let strict = text
        .replace("jitter_px_max = ", "jitter_px_max = 0.0001\n# was ")
        .replace("touch_f1_min = ", "touch_downs_min = 5\ntouch_f1_min = ");
    let sc = Scenario::parse(&strict, "strict tap").expect("scenario");
    let r = evaluate(&sc, &TrackerConfig::default()).expect("evaluate");
    let missed: Vec<&str> = r.checks.iter().filter(|c| !c.pass).map(|c| c.key).collect();
    assert_eq!(missed, ["touch_downs_min", "jitter_px_max"]);
    assert!(!r.passed());
}

#[test]
fn every_library_scenario_states_its_expectations() {
    let lib =
        vts::evaluate::library(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios"))
            .expect("library");
    assert!(lib.len() >= 15, "{} scenarios", lib.len());
    for (path, sc) in &lib {
        assert!(
            sc.expect.bounds().len() >= 2,
            "{} has too few [expect] bounds",
            path.display()
        );
    }
}

#[test]
fn the_streaming_evaluation_scores_what_simulate_then_track_scores() {
    let (text, _) = scenario("two-hands-crossing");
    let text = vts::scenario::cut_to(&text, 2.0, "two-hands-crossing").expect("cut");
    let sc = Scenario::parse(&text, "short crossing").expect("scenario");
    let base = TrackerConfig::default();
    let streamed = evaluate(&sc, &base).expect("evaluate");
    let sim = vts::evaluate::simulate(&sc).expect("simulate");
    let cfg = sc.tracker_config(&base).expect("config");
    let outputs = vts::evaluate::track_frames(&sim.frames, &sim.profile, cfg).expect("track");
    let whole = vts::evaluate::result_of(&sc, &sim, &outputs, &cfg);
    assert!(streamed.metrics.truth_hands > 0);
    assert_eq!(streamed.metrics, whole.metrics);
    assert_eq!(streamed.checks, whole.checks);
}
