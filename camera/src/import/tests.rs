use super::*;
use crate::recording::{write_png_gray, Recording};
use crate::Distortion;

fn spec(unit_m: f64) -> PngImport {
    PngImport {
        profile: "test-camera".into(),
        intrinsics: Intrinsics {
            fx: 100.0,
            fy: 100.0,
            cx: 15.5,
            cy: 11.5,
            distortion: Distortion::default(),
        },
        unit_m,
        kind: DepthKind::Z,
        fps: 30.0,
    }
}

fn png16(path: &Path, w: u32, h: u32, value: u16) {
    let n = (w * h) as usize;
    let v: Vec<u16> = (0..n)
        .map(|i| {
            if i % 5 == 0 {
                0
            } else {
                value + (i % 9) as u16
            }
        })
        .collect();
    write_png_gray(path, w, h, &DepthSamples::Unit16(v)).expect("png");
}

fn frame(dir: &Path, name: &str) -> PngFrame {
    PngFrame {
        depth: dir.join(name),
        amplitude: None,
    }
}

#[test]
fn files_are_ordered_by_the_number_in_their_names() {
    let tmp = tempfile::tempdir().expect("tmp");
    for n in [
        "frame_10.png",
        "frame_9.png",
        "b.png",
        "frame_100.PNG",
        "notes.txt",
    ] {
        std::fs::write(tmp.path().join(n), b"x").expect("write");
    }
    let names: Vec<String> = png_files(tmp.path())
        .expect("ls")
        .iter()
        .map(|p| p.file_name().expect("name").to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        ["frame_9.png", "frame_10.png", "frame_100.PNG", "b.png"]
    );
}

#[test]
fn a_folder_of_pngs_with_amplitude_becomes_a_recording_that_reads_back() {
    let tmp = tempfile::tempdir().expect("tmp");
    let frames: Vec<PngFrame> = (0..3)
        .map(|i| {
            png16(&tmp.path().join(format!("d{i}.png")), 32, 24, 1000 + i);
            png16(&tmp.path().join(format!("a{i}.png")), 32, 24, 50 + i);
            PngFrame {
                depth: tmp.path().join(format!("d{i}.png")),
                amplitude: Some(tmp.path().join(format!("a{i}.png"))),
            }
        })
        .collect();
    let out = tmp.path().join("rec");
    import_png(&frames, &spec(0.001), &out, Replace::Ours).expect("import");
    let rec = Recording::open(&out).expect("open");
    assert_eq!(rec.len(), 3);
    assert!(rec.meta().amplitude);
    for (i, f) in frames.iter().enumerate() {
        let want = read_png_frame(f, &spec(0.001), None).expect("read");
        let got = rec.frame(i).expect("frame");
        assert_eq!(got.samples(), want.samples(), "frame {i}");
        assert_eq!(got.amplitude(), want.amplitude(), "frame {i}'s amplitude");
        assert!((got.timestamp_s - i as f64 / 30.0).abs() < 1e-6);
    }
}

#[test]
fn bad_inputs_name_the_file_and_write_nothing() {
    let tmp = tempfile::tempdir().expect("tmp");
    let d = tmp.path();
    png16(&d.join("ok.png"), 32, 24, 1000);
    png16(&d.join("small.png"), 16, 12, 1000);
    write_png_gray(
        &d.join("eight.png"),
        32,
        24,
        &DepthSamples::Codes8(vec![9; 32 * 24]),
    )
    .expect("png");
    let out = d.join("rec");
    let cases: [(Vec<PngFrame>, f64, &[&str]); 4] = [
        (
            vec![frame(d, "ok.png"), frame(d, "small.png")],
            0.001,
            &["small.png", "16", "32"],
        ),
        (
            vec![frame(d, "eight.png")],
            0.001,
            &["eight.png", "L8", "16-bit"],
        ),
        // mm read as 0.1 mm: the scene would be at 0.1 m... and as metres at 1 km.
        (vec![frame(d, "ok.png")], 1.0, &["ok.png", "unit", "1004"]),
        (vec![], 0.001, &["no PNG frames"]),
    ];
    for (frames, unit, words) in cases {
        let e = import_png(&frames, &spec(unit), &out, Replace::Ours)
            .expect_err("bad input")
            .to_string();
        for w in words {
            assert!(e.contains(w), "`{e}` lacks `{w}`");
        }
        assert!(!out.exists(), "nothing written for `{e}`");
    }
}

proptest::proptest! {
    /// The histogram's median is the sorted samples' (index len / 2 of the non-zero ones,
    /// every 7th pixel), over several frames.
    #[test]
    fn the_unit_check_median_is_the_sorted_median(
        frames in proptest::collection::vec(proptest::collection::vec(0u16..2000, 1..60), 1..4)
    ) {
        let mut check = UnitCheck::default();
        let mut naive: Vec<u16> = Vec::new();
        for v in &frames {
            let f = DepthFrame::from_samples(
                v.len() as u32,
                1,
                DepthEncoding::Unit16 { unit_m: 0.001 },
                DepthKind::Z,
                DepthSamples::Unit16(v.clone()),
            )
            .expect("frame");
            check.add(&f);
            naive.extend(v.iter().step_by(7).copied().filter(|&s| s != 0));
        }
        naive.sort_unstable();
        proptest::prop_assert_eq!(check.median(), naive.get(naive.len() / 2).copied());
    }
}
