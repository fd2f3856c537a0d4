//! `vts run`, the main job, end to end: every file it promises, readable, and the folder
//! replaced only when complete.

use image::AnimationDecoder;
use vts::scenario::{Scenario, DEFAULT_SCENARIO};
use vts_tracker::TrackerConfig;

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
            &TrackerConfig::default(),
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
