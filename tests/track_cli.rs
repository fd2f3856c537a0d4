//! `vts track`: a generated recording tracked into JSON lines, and settings files whose
//! errors name the file, the line, the column and what was expected.

use std::path::Path;

use vts::generate::generate;
use vts::scenario::{Scenario, DEFAULT_SCENARIO};
use vts::settings::{apply_settings, Settings};
use vts::track::track_recording;
use vts_tracker::TrackerConfig;

/// The default scenario's first `seconds`, generated into `dir/rec`.
fn short_recording(dir: &Path, seconds: f32) -> std::path::PathBuf {
    let text = vts::scenario::cut_to(DEFAULT_SCENARIO, seconds, "default").expect("cut");
    let sc = Scenario::parse(&text, "short").expect("scenario");
    let rec = dir.join("rec");
    generate(&sc, &text, &rec, 0, Default::default(), &mut |_, _| {}).expect("generate");
    rec
}

#[test]
fn a_recording_is_tracked_into_one_json_line_per_frame() {
    let tmp = tempfile::tempdir().expect("tmp");
    let rec = short_recording(tmp.path(), 1.2);
    // The recording's own scenario gives the planes.
    let (cfg, _) = Settings::default().for_recording(&rec).expect("config");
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
        (
            "[touch]\ndecisive_sd = -3.0\n",
            &["s.toml:2:1", "touch.decisive_sd", "0: always debounce"],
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

#[test]
fn tracking_says_which_planes_it_uses_and_warns_on_the_defaults() {
    use vts::settings::{describe_planes, PlanesFrom};
    let tmp = tempfile::tempdir().expect("tmp");
    let rec = short_recording(tmp.path(), 0.3);

    // The recording's scenario gives the planes, and the line says so.
    let (cfg, from) = Settings::default().for_recording(&rec).expect("config");
    assert_eq!(from, PlanesFrom::Scenario(rec.join("scenario.toml")));
    let line = describe_planes(&cfg, &from);
    assert!(
        line.contains("hover at 1.050 m, touch at 0.950 m"),
        "{line}"
    );
    assert!(line.contains("scenario.toml"), "{line}");

    // A settings file that moves the planes is named instead.
    let settings = tmp.path().join("planes.toml");
    std::fs::write(
        &settings,
        "[touch.hover]\nnormal = [0.0, 0.0, 1.0]\noffset_mm = 700.0\n\
         [touch.touch]\nnormal = [0.0, 0.0, 1.0]\noffset_mm = 600.0\n",
    )
    .expect("write settings");
    let (cfg, from) = Settings::from_opt(Some(&settings))
        .expect("settings")
        .for_recording(&rec)
        .expect("config");
    assert_eq!(from, PlanesFrom::Settings(settings.clone()));
    assert!(describe_planes(&cfg, &from).contains("hover at 0.700 m, touch at 0.600 m"));
    // One that leaves them alone does not claim them.
    std::fs::write(&settings, "[touch]\nhysteresis_mm = 8.0\n").expect("write settings");
    let (_, from) = Settings::from_opt(Some(&settings))
        .expect("settings")
        .for_recording(&rec)
        .expect("config");
    assert_eq!(from, PlanesFrom::Scenario(rec.join("scenario.toml")));

    // Without a scenario and planes, `vts track` warns that the planes are the defaults.
    std::fs::remove_file(rec.join("scenario.toml")).expect("remove our own scenario.toml");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vts"))
        .args(["track", "--quiet", "--out"])
        .arg(tmp.path().join("t.jsonl"))
        .arg(&rec)
        .output()
        .expect("run vts");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("warning:") && err.contains("the tracker's defaults"),
        "{err}"
    );
    assert!(err.contains("--config"), "{err}");
}

#[test]
fn track_lays_the_recordings_tracker_section_over_default_or_paper() {
    let tmp = tempfile::tempdir().expect("tmp");
    let rec = tmp.path().join("rec");
    std::fs::create_dir_all(&rec).expect("rec");
    let text = vts::scenario::DEFAULT_SCENARIO
        .replace("[sensor]", "[tracker]\nmin_area_px = 77\n\n[sensor]");
    std::fs::write(rec.join("scenario.toml"), &text).expect("scenario");
    let sc = vts::scenario::Scenario::parse(&text, "with [tracker]").expect("scenario");
    // As `vts run` tracks the scenario: its [tracker] over the base, its planes.
    let (cfg, _) = Settings::default().for_recording(&rec).expect("config");
    assert_eq!(
        cfg,
        sc.tracker_config(&vts_tracker::TrackerConfig::default())
            .expect("run's")
    );
    assert_eq!(cfg.min_area_px, 77);
    let paper = std::path::Path::new("paper");
    let (cfg, _) = Settings::from_opt(Some(paper))
        .expect("paper")
        .for_recording(&rec)
        .expect("paper");
    assert_eq!(
        cfg,
        sc.tracker_config(&vts_tracker::TrackerConfig::paper())
            .expect("paper's")
    );
    assert_eq!(
        cfg.min_area_px, 77,
        "the recording's [tracker] is laid over paper"
    );
    assert_eq!(
        cfg.segmentation,
        vts_tracker::TrackerConfig::paper().segmentation
    );
}
