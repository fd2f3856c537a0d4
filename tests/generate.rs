//! `vts generate` end to end: the recording reads back, matches its truth, is written
//! atomically, and is byte-identical on one and two threads.

use std::collections::BTreeMap;
use std::path::Path;

use vts::generate::generate;
use vts::scenario::{Scenario, DEFAULT_SCENARIO};
use vts_camera::recording::Recording;
use vts_camera::DepthSource;

fn short_default() -> (Scenario, String) {
    let text = vts::scenario::cut_to(DEFAULT_SCENARIO, 1.2, "default").expect("cut");
    (Scenario::parse(&text, "short").expect("scenario"), text)
}

fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("ls") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).expect("prefix").display().to_string();
                out.insert(rel, std::fs::read(&p).expect("read"));
            }
        }
    }
    out
}

#[test]
fn generated_output_is_byte_identical_on_one_and_two_threads() {
    let tmp = tempfile::tempdir().expect("tmp");
    let (sc, text) = short_default();
    let a = tmp.path().join("one");
    let b = tmp.path().join("two");
    generate(&sc, &text, &a, 1, Default::default(), &mut |_, _| {}).expect("1 thread");
    generate(&sc, &text, &b, 2, Default::default(), &mut |_, _| {}).expect("2 threads");
    let (fa, fb) = (files(&a), files(&b));
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>());
    for (k, v) in &fa {
        assert!(v == &fb[k], "{k} differs between 1 and 2 threads");
    }
    assert!(fa.len() > 70, "{} files", fa.len());
}

#[test]
fn the_recording_reads_back_with_its_truth() {
    let tmp = tempfile::tempdir().expect("tmp");
    let (sc, text) = short_default();
    let out = tmp.path().join("rec");
    let summary =
        generate(&sc, &text, &out, 0, Default::default(), &mut |_, _| {}).expect("generate");
    assert_eq!(summary.frames, 36);
    let rec = Recording::open(&out).expect("open");
    assert_eq!(rec.len(), 36);
    assert_eq!(rec.meta().profile, "zcam");
    let truth: Vec<serde_json::Value> = std::fs::read_to_string(out.join("truth.jsonl"))
        .expect("truth")
        .lines()
        .map(|l| serde_json::from_str(l).expect("json"))
        .collect();
    assert_eq!(truth.len(), 36);
    let mut src = rec.source();
    let mut n = 0;
    while let Some(frame) = src.next_frame().expect("frame") {
        let t = &truth[n];
        assert_eq!(t["frame"].as_u64(), Some(frame.sequence));
        // Every labelled hand pixel has a depth sample; the label PNG has the frame's size.
        let labels = vts_camera::recording::read_png_gray(
            &out.join("labels")
                .join(vts_camera::recording::frame_file_name(frame.timestamp_s)),
            Some((frame.width(), frame.height())),
        )
        .expect("labels");
        let vts_camera::DepthSamples::Codes8(l) = labels.2 else {
            panic!("8-bit labels")
        };
        let hands = l.iter().filter(|&&v| v == 2 || v == 3).count();
        let hand_pixels: u64 = t["hands"]
            .as_array()
            .expect("hands")
            .iter()
            .map(|h| h["visible_pixels"].as_u64().expect("n"))
            .sum();
        assert_eq!(hands as u64, hand_pixels);
        n += 1;
    }
    assert_eq!(n, 36);
    assert!(out.join("scenario.toml").is_file());
    // Nothing but the finished folder is left in the parent.
    let names: Vec<_> = std::fs::read_dir(tmp.path())
        .expect("ls")
        .map(|e| e.expect("e").file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

#[test]
fn a_failed_generation_leaves_the_previous_output_untouched() {
    let tmp = tempfile::tempdir().expect("tmp");
    let (sc, text) = short_default();
    let out = tmp.path().join("rec");
    generate(&sc, &text, &out, 1, Default::default(), &mut |_, _| {}).expect("generate");
    let before = files(&out);
    // A scenario the simulator rejects (a person behind the camera) fails before writing.
    let mut bad = sc.clone();
    bad.people[0].position_m = [0.0, -1.0];
    let err =
        generate(&bad, &text, &out, 1, Default::default(), &mut |_, _| {}).expect_err("bad person");
    assert!(err.to_string().contains("position_m"), "{err}");
    assert!(files(&out) == before, "the old recording changed");
    let names: Vec<_> = std::fs::read_dir(tmp.path())
        .expect("ls")
        .map(|e| e.expect("e").file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}
