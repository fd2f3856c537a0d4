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
