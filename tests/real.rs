//! Real frames (`../shared/realdata`): every case of `scenarios/real` meets the gate with
//! the default tracker (exactly the annotated hands, no false hand, no touch-down), and
//! every folder imports into a recording that reads back sample for sample. Under CI a
//! missing folder fails; elsewhere the test says on the terminal that it skipped.

use std::io::Write;
use std::path::{Path, PathBuf};

use vts::real::{self, LoadedCase};
use vts_camera::output::Replace;
use vts_camera::recording::Recording;
use vts_tracker::TrackerConfig;

fn cases() -> Vec<LoadedCase> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/real");
    let lib = real::library(&dir).expect("case files");
    assert!(lib.len() >= 3, "the real cases of {}", dir.display());
    let mut out = Vec::new();
    for (path, case) in &lib {
        match real::load(path, case).expect("load (under CI a missing folder fails here)") {
            Some(c) => out.push(c),
            // Written past the test harness's capture, so a skip is seen.
            None => {
                let _ = writeln!(
                    std::io::stderr(),
                    "SKIPPED: {}: {} is absent",
                    case.name,
                    case.folder.display()
                );
            }
        }
    }
    out
}

#[test]
fn every_real_case_finds_exactly_the_annotated_hands_with_the_default_tracker() {
    for c in cases() {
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
    for c in cases() {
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
