//! Real frames (`../shared/realdata`): every case of `scenarios/real` meets the gate with
//! the default tracker (exactly the annotated hands, no false hand, no touch-down), and
//! every folder imports into a recording that reads back sample for sample, and imported
//! with `vts import png` as a user would (folder, unit and intrinsics on the command line)
//! tracks exactly as the case's own recording. Under CI a
//! missing folder fails; elsewhere the test says on the terminal that it skipped.

mod common;

use std::path::{Path, PathBuf};

use vts::real::{self, LoadedCase};
use vts_camera::output::Replace;
use vts_camera::recording::Recording;
use vts_tracker::TrackerConfig;

#[test]
fn every_real_case_finds_exactly_the_annotated_hands_with_the_default_tracker() {
    for c in common::real_cases() {
        let cfg = c
            .case
            .tracker_config(&TrackerConfig::default())
            .expect("cfg");
        let score = c.score(cfg).expect("score");
        for f in &score.frames {
            eprintln!(
                "{} {}: {} annotated, {} found, {} false, centroids {:?}",
                score.name, f.frame, f.annotated, f.found, f.false_hands, f.centroids
            );
        }
        assert!(score.passed(), "{}: {score:?}", score.name);
    }
}

#[test]
fn every_real_folder_imports_into_a_recording_that_reads_back() {
    let tmp = tempfile::tempdir().expect("tmp");
    for c in common::real_cases() {
        let files: Vec<_> = c.frames.iter().map(|f| f.files.clone()).collect();
        let out: PathBuf = tmp.path().join(c.case.name.replace('/', "-"));
        vts_camera::import::import_png(&files, &c.import, &out, Replace::Ours).expect("import");
        let rec = Recording::open(&out).expect("open");
        let direct = c.read_frames().expect("frames");
        assert_eq!(rec.len(), direct.len());
        assert_eq!(rec.meta().amplitude, files[0].amplitude.is_some());
        for (i, d) in direct.iter().enumerate() {
            let r = rec.frame(i).expect("frame");
            assert_eq!(r.samples(), d.samples(), "{} frame {i}", c.case.name);
            assert_eq!(r.amplitude(), d.amplitude(), "{} frame {i}", c.case.name);
            assert!(
                d.valid_count() > 10_000,
                "{} frame {i}: too few samples",
                c.case.name
            );
        }
    }
}

#[test]
fn a_missing_real_folder_fails_under_ci_and_is_a_skip_elsewhere() {
    let absent = Path::new("/nonexistent/vts-realdata");
    // `locate` reads CI itself; both answers are checked against what it says.
    match real::locate(absent) {
        Ok(None) => assert!(!real::in_ci()),
        Err(e) => {
            assert!(real::in_ci());
            assert!(e.to_string().contains("vts-realdata"), "{e}");
        }
        Ok(Some(_)) => panic!("an absent folder was found"),
    }
}

/// `vts import png` of a case's folder, as a user would run it: the annotated depth PNGs
/// (and amplitude PNGs, renamed as their depth frames) copied to their own folders, the
/// case's unit and intrinsics on the command line.
fn import_with_the_cli(c: &LoadedCase, dir: &Path) -> PathBuf {
    let (depth, amp) = (dir.join("depth"), dir.join("amplitude"));
    std::fs::create_dir_all(&depth).expect("dir");
    for f in &c.frames {
        let name = f.files.depth.file_name().expect("name");
        std::fs::copy(&f.files.depth, depth.join(name)).expect("copy depth");
        if let Some(a) = &f.files.amplitude {
            std::fs::create_dir_all(&amp).expect("dir");
            std::fs::copy(a, amp.join(name)).expect("copy amplitude");
        }
    }
    let k = c.import.intrinsics;
    let out = dir.join("rec");
    let arg = |v: f64| v.to_string();
    let mut args: Vec<String> = ["import", "png"].map(String::from).to_vec();
    args.push(depth.display().to_string());
    for (key, v) in [
        ("--unit-mm", c.import.unit_m * 1000.0),
        ("--fx", k.fx as f64),
        ("--fy", k.fy as f64),
        ("--cx", k.cx as f64),
        ("--cy", k.cy as f64),
        ("--fps", c.import.fps as f64),
    ] {
        args.extend([key.to_owned(), arg(v)]);
    }
    if amp.is_dir() {
        args.extend(["--amplitude".to_owned(), amp.display().to_string()]);
    }
    args.extend(["--out".to_owned(), out.display().to_string()]);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vts"))
        .args(&args)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("run vts");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

#[test]
fn every_real_folder_imported_with_the_cli_tracks_as_the_case_recording() {
    let tmp = tempfile::tempdir().expect("tmp");
    for c in common::real_cases() {
        let dir = tmp.path().join(c.case.name.replace('/', "-"));
        let by_hand = dir.join("case");
        let files: Vec<_> = c.frames.iter().map(|f| f.files.clone()).collect();
        vts_camera::import::import_png(&files, &c.import, &by_hand, Replace::Ours).expect("import");
        let cli = import_with_the_cli(&c, &dir);
        let mut cfg = c
            .case
            .tracker_config(&TrackerConfig::default())
            .expect("cfg");
        // Hands are reported from their first frame, so a one-frame case shows them too.
        cfg.association.confirm_frames = 1;
        cfg.association.confirm_frames_at_body = 1;
        let track = |rec: &Path, name: &str| {
            let out = dir.join(name);
            vts::track::track_recording(rec, cfg, &out, Default::default(), &mut |_, _| {})
                .expect("track");
            std::fs::read_to_string(out).expect("tracks")
        };
        let (a, b) = (track(&by_hand, "a.jsonl"), track(&cli, "b.jsonl"));
        assert_eq!(a, b, "{}", c.case.name);
        let annotated = c.frames.iter().any(|f| !f.boxes.is_empty());
        assert_eq!(
            a.contains("\"measured\""),
            annotated,
            "{}: hands tracked",
            c.case.name
        );
    }
}
