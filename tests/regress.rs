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
        let r = evaluate(&sc, &Default::default()).expect("evaluate");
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
    let r = evaluate(&sc, &Default::default()).expect("evaluate");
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
    let streamed = evaluate(&sc, &Default::default()).expect("evaluate");
    let sim = vts::evaluate::simulate(&sc).expect("simulate");
    let cfg = sc.tracker_config(&base).expect("config");
    let outputs = vts::evaluate::track_frames(&sim.frames, &sim.profile, cfg).expect("track");
    let whole = vts::evaluate::result_of(&sc, &sim, &outputs, &cfg);
    assert!(streamed.metrics.truth_hands > 0);
    assert_eq!(streamed.metrics, whole.metrics);
    assert_eq!(streamed.checks, whole.checks);
}

/// `vts regress` in a folder holding a 1.5 s tap scenario, on 3 seeds.
fn regress_in(dir: &std::path::Path, extra: &[&str]) -> (bool, String) {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vts"))
        .args([
            "regress",
            "--dir",
            dir.to_str().expect("utf-8"),
            "--seeds",
            "3",
        ])
        .args(extra)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("vts runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    (o.status.success(), text)
}

#[test]
fn the_gate_fails_on_a_significant_drop_from_the_baseline_and_names_it() {
    let tmp = tempfile::tempdir().expect("tmp");
    let (text, _) = scenario("tap");
    let short = vts::scenario::cut_to(&text, 1.5, "tap").expect("cut");
    std::fs::write(tmp.path().join("tap.toml"), short).expect("scenario");
    let (ok, said) = regress_in(tmp.path(), &["--update-baseline"]);
    assert!(ok, "{said}");
    let path = tmp.path().join("baseline.json");
    let b = vts::gate::Baseline::load(&path).expect("written");
    assert_eq!(b.seeds, 3);
    assert_eq!(b.scenarios["tap"]["recall"].n, 3);
    // The same code on the same seeds: the same means, no regression.
    let (ok, said) = regress_in(tmp.path(), &[]);
    assert!(ok && said.contains("0 regressions"), "{said}");
    // A baseline that remembers a better tracker: a 1 mm median fingertip error on every
    // seed (today's is several mm).
    let mut better = b.clone();
    let tip = better
        .scenarios
        .get_mut("tap")
        .and_then(|m| m.get_mut("tip_error_median_mm"))
        .expect("tip error");
    assert!(tip.mean > 2.0, "today's error {} mm", tip.mean);
    *tip = vts::gate::Stat {
        n: 5,
        mean: 1.0,
        sd: 0.0,
    };
    std::fs::write(&path, better.to_json()).expect("doctor");
    let (ok, said) = regress_in(tmp.path(), &[]);
    assert!(!ok, "{said}");
    assert!(
        said.contains("| tap | tip_error_median_mm_max | 1.000 (0.000, 5) |"),
        "{said}"
    );
    assert!(said.contains("1 regressions"), "{said}");
    // Not a baseline: refused, naming the file.
    std::fs::write(&path, "{\"seeds\": 3}").expect("spoil");
    let (ok, said) = regress_in(tmp.path(), &[]);
    assert!(!ok && said.contains("baseline.json"), "{said}");
    // Neither the spoilt file nor a user's file of that name is overwritten.
    let (ok, said) = regress_in(tmp.path(), &["--update-baseline"]);
    assert!(!ok && said.contains("baseline.json"), "{said}");
    assert_eq!(
        std::fs::read_to_string(&path).expect("kept"),
        "{\"seeds\": 3}"
    );
}

#[test]
fn the_baseline_holds_every_bound_of_the_library() {
    // The baseline holds every metric defined on some seed of each scenario, bounded or
    // not: a bounded metric absent from a scenario's entry was undefined on every seed
    // then (no touch matched: no latency), which the gate takes as short. So the test is
    // that every scenario is there and every bounded metric is known to the baseline.
    let dir = format!("{}/scenarios", env!("CARGO_MANIFEST_DIR"));
    let b = vts::gate::Baseline::load(&std::path::Path::new(&dir).join("baseline.json"))
        .expect("scenarios/baseline.json (vts regress --update-baseline)");
    assert!(b.seeds >= 3, "the gate runs on at least 3 seeds");
    let known: std::collections::BTreeSet<&str> = b
        .scenarios
        .values()
        .flat_map(|m| m.keys().map(String::as_str))
        .collect();
    for (path, sc) in vts::evaluate::library(std::path::Path::new(&dir)).expect("library") {
        assert!(
            b.scenarios.contains_key(&sc.name),
            "{}: not in the baseline; run vts regress --update-baseline",
            path.display()
        );
        for (k, _) in sc.expect.bounds() {
            assert!(
                known.contains(k.metric()),
                "{}: {} ({}) is in no scenario of the baseline; run vts regress \
                 --update-baseline",
                path.display(),
                k.metric(),
                k.key
            );
        }
    }
}

#[test]
fn a_run_on_a_noise_seed_scores_what_regress_scores_on_it() {
    // `vts run --noise-seed 2` reproduces the run `vts regress` counts as seed 2.
    let (text, _) = scenario("tap");
    let text = vts::scenario::cut_to(&text, 1.5, "tap").expect("cut");
    let sc = Scenario::parse(&text, "short tap").expect("scenario");
    let seeds: Vec<u64> = (0..3).map(|j| vts::gate::seed(sc.seed, j)).collect();
    let by_regress =
        vts::evaluate::evaluate_noise_seeds(&sc, &Default::default(), &seeds).expect("evaluate");
    let tmp = tempfile::tempdir().expect("tmp");
    let path = tmp.path().join("tap.toml");
    std::fs::write(&path, &text).expect("scenario");
    let out = tmp.path().join("run");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vts"))
        .args([
            "run",
            path.to_str().expect("utf-8"),
            "--quiet",
            "--noise-seed",
            "2",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .expect("vts runs");
    assert!(o.status.code().is_some_and(|c| c <= 2), "{o:?}");
    let file: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("metrics.json")).expect("metrics"))
            .expect("json");
    let want = |k: usize| serde_json::to_value(&by_regress[k].metrics).expect("json");
    assert_ne!(want(0), want(2), "the seeds differ");
    // The same frames; the run scores tracks read back from its file (f32 in text), so a
    // filtered figure may differ in its sixth digit.
    assert!(
        same_within(&file["metrics"], &want(2), 1e-4),
        "{}\nagainst\n{}",
        file["metrics"],
        want(2)
    );
}

/// Whether `a` and `b` hold the same keys and values, numbers within `rel` of each other.
fn same_within(a: &serde_json::Value, b: &serde_json::Value, rel: f64) -> bool {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| same_within(v, w, rel)))
        }
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (
                x.as_f64().unwrap_or(f64::NAN),
                y.as_f64().unwrap_or(f64::NAN),
            );
            (x - y).abs() <= rel * x.abs().max(y.abs()).max(1.0)
        }
        _ => a == b,
    }
}
