//! `vts track`: a generated recording tracked into JSON lines, and settings files whose
//! errors name the file, the line, the column and what was expected.

use std::path::Path;

use vts::generate::generate;
use vts::scenario::{Scenario, DEFAULT_SCENARIO};
use vts::track::{apply_settings, config_for_recording, track_recording};
use vts_tracker::TrackerConfig;

#[test]
fn a_recording_is_tracked_into_one_json_line_per_frame() {
    let tmp = tempfile::tempdir().expect("tmp");
    let text = vts::scenario::cut_to(DEFAULT_SCENARIO, 1.2, "default").expect("cut");
    let sc = Scenario::parse(&text, "short").expect("scenario");
    let rec = tmp.path().join("rec");
    generate(&sc, &text, &rec, 0, Default::default(), &mut |_, _| {}).expect("generate");
    // The recording's own scenario gives the planes.
    let cfg = config_for_recording(&rec, None).expect("config");
    assert_eq!(cfg.touch.hover.offset_mm, 1050.0);
    assert_eq!(cfg.touch.touch.offset_mm, 950.0);
    let out = tmp.path().join("tracks.jsonl");
    let s = track_recording(&rec, cfg, &out, Default::default(), &mut |_, _| {}).expect("track");
    assert_eq!(s.frames, 36);
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(&out)
        .expect("read")
        .lines()
        .map(|l| serde_json::from_str(l).expect("json line"))
        .collect();
    assert_eq!(lines.len(), 36);
    assert!(lines
        .iter()
        .all(|l| l["hands"].is_array() && l["events"].is_array()));
    assert!(lines
        .iter()
        .any(|l| !l["hands"].as_array().expect("hands").is_empty()));
    // No temporary or lock file is left beside the output.
    let names: Vec<String> = std::fs::read_dir(tmp.path())
        .expect("ls")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains(".vts-")), "{names:?}");
    // A missing recording is an error naming it, and writes nothing.
    let missing = tmp.path().join("nope");
    let err = track_recording(
        &missing,
        TrackerConfig::default(),
        &tmp.path().join("x.jsonl"),
        Default::default(),
        &mut |_, _| {},
    )
    .expect_err("missing");
    assert!(err.to_string().contains("nope"), "{err}");
    assert!(!Path::new(&tmp.path().join("x.jsonl")).exists());
}

#[test]
fn settings_merge_over_the_base_and_bad_ones_are_located() {
    let base = TrackerConfig::default();
    let cfg = apply_settings(&base, "[touch]\nhysteresis_mm = 8.0\n", "s.toml").expect("merge");
    assert_eq!(cfg.touch.hysteresis_mm, 8.0);
    assert_eq!(
        cfg.touch.hover, base.touch.hover,
        "other keys keep their values"
    );
    let cfg = apply_settings(
        &base,
        "segmentation = \"x_depth\"\n[filter]\nkind = \"kalman\"\n",
        "s.toml",
    )
    .expect("paper");
    assert_eq!(
        cfg.segmentation,
        vts_tracker::segment::SegmentMethod::XDepth
    );
    assert!(matches!(
        cfg.filter,
        vts_tracker::filter::FilterConfig::Kalman(_)
    ));
    let cases: &[(&str, &[&str])] = &[
        ("max_hand = 2\n", &["s.toml:1:1", "max_hand"]),
        (
            "[touch]\nhysteresis_mm = \"big\"\n",
            &["s.toml:2:17", "expected f32"],
        ),
        (
            "[touch]\nhysteresis_mm = -1.0\n",
            &["s.toml:2:1", "touch.hysteresis_mm", "0 to 1e6"],
        ),
        ("max_hands = 0\n", &["s.toml:1:1", "max_hands", "1 to 8"]),
        ("median = \"7x7\"\n", &["s.toml:1:", "7x7", "3x3"]),
        (
            "[filter]\nkind = \"wiener\"\n",
            &["s.toml:", "wiener", "imm"],
        ),
        (
            "[touch.touch]\nnormal = [0.0, 0.0, 1.0]\noffset_mm = 2000.0\n",
            &["touch.touch", "nearer the camera"],
        ),
        (
            "[depth_step]\nmax_cut = 1.5\n",
            &["s.toml:2:1", "depth_step.max_cut", "fraction"],
        ),
    ];
    for (text, needles) in cases {
        let msg = apply_settings(&base, text, "s.toml")
            .expect_err(text)
            .to_string();
        for n in *needles {
            assert!(msg.contains(n), "`{msg}` lacks `{n}` (settings `{text}`)");
        }
    }
}

#[test]
fn the_readme_settings_example_is_a_valid_settings_file() {
    let readme = include_str!("../README.md");
    let start = readme
        .find("```toml\nmax_hands")
        .expect("settings block in the README")
        + 8;
    let end = start + readme[start..].find("```").expect("block end");
    let cfg = apply_settings(&TrackerConfig::default(), &readme[start..end], "README.md")
        .expect("the README's settings parse");
    assert_eq!(
        cfg,
        TrackerConfig::default(),
        "the README shows the defaults"
    );
}
