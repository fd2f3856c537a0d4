//! `vts run`, the main job, end to end: every file it promises, readable, and the folder
//! replaced only when complete.

use image::AnimationDecoder;
use vts::scenario::{Scenario, DEFAULT_SCENARIO};

#[test]
fn the_main_job_writes_the_recording_tracks_metrics_plots_and_gif() {
    let tmp = tempfile::tempdir().expect("tmp");
    let text = vts::scenario::cut_to(DEFAULT_SCENARIO, 1.5, "default").expect("cut");
    let sc = Scenario::parse(&text, "short default").expect("scenario");
    let out = tmp.path().join("run");
    std::fs::create_dir_all(&out).expect("user's folder");
    std::fs::write(out.join("thesis.txt"), "mine").expect("user's file");
    let run = |replace| {
        let writing = vts::output::Writing {
            replace,
            ..Default::default()
        };
        vts::run::run(
            &sc,
            &text,
            &out,
            &Default::default(),
            0,
            writing,
            &mut |_, _, _| {},
        )
    };
    // A folder vts did not write is refused before any work, and kept.
    let err = run(vts::output::Replace::Ours).expect_err("not ours");
    assert!(err.to_string().contains("--force"), "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join("thesis.txt")).expect("kept"),
        "mine"
    );
    // --force replaces it whole; a later run replaces vts's own output without --force.
    run(vts::output::Replace::Any).expect("forced run");
    assert!(
        !out.join("thesis.txt").exists(),
        "the old folder is replaced whole"
    );
    let r = run(vts::output::Replace::Ours).expect("run over its own output");
    assert_eq!(r.frames, 45);
    for f in [
        "recording/vts-recording.json",
        "recording/truth.jsonl",
        "tracks.jsonl",
        "metrics.json",
        "overlay.gif",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).expect("read"))
            .expect("json");
    assert_eq!(m["scenario"], "default");
    assert!(
        m["metrics"]["recall"].as_f64().is_some_and(|r| r > 0.8),
        "{}",
        m["metrics"]
    );
    let gif = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(out.join("overlay.gif")).expect("gif"),
    ))
    .expect("decodes");
    assert_eq!(gif.into_frames().count(), 45);
    match r.note {
        Some(note) => eprintln!("SKIPPED plots: {note}"),
        None => {
            for f in ["trajectories.png", "error.png", "touch.png"] {
                let img = image::open(out.join(f)).expect("png decodes");
                assert!(img.width() >= 800, "{f}");
            }
        }
    }
    let names: Vec<String> = std::fs::read_dir(tmp.path())
        .expect("ls")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["run"], "no staging folder left behind");
}

#[test]
fn a_missed_bound_fails_the_command_after_writing_everything() {
    let tmp = tempfile::tempdir().expect("tmp");
    let text = vts::scenario::cut_to(DEFAULT_SCENARIO, 1.0, "default").expect("cut");
    let mut table: toml::Table = toml::from_str(&text).expect("toml");
    // No tracker places a fingertip within a micrometre.
    table["expect"]["tip_error_median_mm_max"] = toml::Value::Float(0.001);
    let scenario = tmp.path().join("strict.toml");
    std::fs::write(&scenario, toml::to_string(&table).expect("toml")).expect("write");
    let out = tmp.path().join("run");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vts"))
        .arg("run")
        .arg(&scenario)
        .args(["--quiet", "--out"])
        .arg(&out)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("run vts");
    let said = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{said}\n{err}");
    assert!(said.contains("missed tip_error_median_mm_max"), "{said}");
    assert!(err.contains("bounds of its [expect]"), "{err}");
    assert!(out.join("metrics.json").is_file() && out.join("tracks.jsonl").is_file());
}
