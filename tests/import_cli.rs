//! `vts import png`: a folder of 16-bit depth PNGs becomes a recording that reads back and
//! tracks; bad folders, units and intrinsics are errors that name what is wrong and write
//! nothing; a real SR305 folder imports with its own intrinsics.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use vts_camera::recording::{write_png_gray, Recording};
use vts_camera::{DepthKind, DepthSamples};

const W: u32 = 64;
const H: u32 = 48;

fn vts(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vts"))
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("run vts")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// A flat scene at `mm` millimetres, 16-bit in millimetres, written as `dir/name`.
fn depth_png(dir: &Path, name: &str, mm: u16) -> PathBuf {
    std::fs::create_dir_all(dir).expect("dir");
    let p = dir.join(name);
    let s = DepthSamples::Unit16(vec![mm; (W * H) as usize]);
    write_png_gray(&p, W, H, &s).expect("png");
    p
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

const PINHOLE: [&str; 8] = ["--fx", "60", "--fy", "60", "--cx", "31.5", "--cy", "23.5"];

#[test]
fn a_folder_of_pngs_becomes_a_recording_in_the_order_of_its_numbers() {
    let tmp = tempfile::tempdir().expect("tmp");
    let (depth, amp) = (tmp.path().join("depth"), tmp.path().join("ir"));
    // Named so that sorting by name would put frame_10 before frame_2.
    for (name, mm) in [
        ("frame_10.png", 1300),
        ("frame_2.png", 1200),
        ("frame_1.png", 1100),
    ] {
        depth_png(&depth, name, mm);
        depth_png(&amp, name, 500);
    }
    let out = tmp.path().join("rec");
    let mut args = vec![
        "import",
        "png",
        s(&depth),
        "--out",
        s(&out),
        "--unit-mm",
        "1",
    ];
    args.extend(PINHOLE);
    args.extend([
        "--fps",
        "15",
        "--amplitude",
        s(&amp),
        "--profile",
        "test-cam",
    ]);
    let o = vts(&args);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("median depth is 1.100 m"), "{}", text(&o));

    let rec = Recording::open(&out).expect("open");
    let m = rec.meta();
    assert_eq!((m.width, m.height, m.frame_count), (W, H, 3));
    assert_eq!(
        (m.profile.as_str(), m.kind, m.fps),
        ("test-cam", DepthKind::Z, 15.0)
    );
    assert!(m.amplitude);
    for (i, mm) in [1100u16, 1200, 1300].into_iter().enumerate() {
        let f = rec.frame(i).expect("frame");
        assert!((f.timestamp_s - i as f64 / 15.0).abs() < 1e-6);
        assert_eq!(f.encoding().decode(mm), Some(mm as f32 / 1000.0));
        match f.samples() {
            DepthSamples::Unit16(v) => assert!(v.iter().all(|&x| x == mm), "frame {i}"),
            other => panic!("frame {i}: {other:?}"),
        }
        assert!(f.amplitude().is_some_and(|a| a.iter().all(|&x| x == 500)));
    }
    // It tracks (no hand in a flat scene), saying the planes are the defaults.
    let tracks = tmp.path().join("t.jsonl");
    let o = vts(&["track", s(&out), "--out", s(&tracks), "--quiet"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("the tracker's defaults"), "{}", text(&o));
}

#[test]
fn bad_folders_units_and_intrinsics_are_errors_that_write_nothing() {
    let tmp = tempfile::tempdir().expect("tmp");
    let good = tmp.path().join("good");
    depth_png(&good, "0.png", 1500);
    depth_png(&good, "1.png", 1500);
    let out = tmp.path().join("rec");
    let import = |dir: &Path, extra: &[&str]| {
        let mut a = vec!["import", "png", s(dir), "--out", s(&out)];
        a.extend(extra);
        vts(&a)
    };
    let with_pinhole = |unit: &'static str| {
        let mut a = vec!["--unit-mm", unit];
        a.extend(PINHOLE);
        a
    };
    std::fs::create_dir_all(tmp.path().join("empty")).expect("dir");
    std::fs::create_dir_all(tmp.path().join("ir")).expect("dir");
    let not_intrinsics = tmp.path().join("k.json");
    std::fs::write(&not_intrinsics, r#"{"focal": 60}"#).expect("write");
    let cases: Vec<(&str, Output, Vec<&str>)> = vec![
        (
            "a unit that puts the scene at 1.5 mm",
            import(&good, &with_pinhole("0.001")),
            vec!["unit"],
        ),
        ("no unit", import(&good, &PINHOLE), vec!["--unit-mm"]),
        (
            "half the intrinsics",
            import(&good, &["--unit-mm", "1", "--fx", "60"]),
            vec!["--cx"],
        ),
        (
            "a negative focal length",
            import(
                &good,
                &[
                    "--unit-mm",
                    "1",
                    "--fx=-60",
                    "--fy",
                    "60",
                    "--cx",
                    "31",
                    "--cy",
                    "23",
                ],
            ),
            vec!["fx", "-60"],
        ),
        (
            "an empty folder",
            import(tmp.path().join("empty").as_path(), &with_pinhole("1")),
            vec!["empty", "no *.png"],
        ),
        (
            "an intrinsics file that is not one",
            import(
                &good,
                &["--unit-mm", "1", "--intrinsics", s(&not_intrinsics)],
            ),
            vec!["--intrinsics", "k.json", "focal", "fx, fy, cx, cy"],
        ),
        (
            "a missing amplitude image",
            import(
                &good,
                &[
                    &with_pinhole("1")[..],
                    &["--amplitude", s(&tmp.path().join("ir"))],
                ]
                .concat(),
            ),
            vec!["0.png", "amplitude"],
        ),
    ];
    for (what, o, needles) in cases {
        assert!(!o.status.success(), "{what}: accepted\n{}", text(&o));
        for n in needles {
            assert!(text(&o).contains(n), "{what}: no `{n}` in\n{}", text(&o));
        }
        assert!(!out.exists(), "{what}: wrote {}", out.display());
    }
    // An 8-bit image among the frames is named.
    let mixed = tmp.path().join("mixed");
    depth_png(&mixed, "0.png", 1500);
    write_png_gray(
        &mixed.join("1.png"),
        W,
        H,
        &DepthSamples::Codes8(vec![9; (W * H) as usize]),
    )
    .expect("png");
    let o = import(&mixed, &with_pinhole("1"));
    assert!(
        !o.status.success() && text(&o).contains("1.png") && text(&o).contains("8-bit"),
        "{}",
        text(&o)
    );
    // A folder vts did not write is not replaced, and what is in it stays.
    std::fs::create_dir_all(&out).expect("dir");
    std::fs::write(out.join("mine.txt"), "keep").expect("write");
    let o = import(&good, &with_pinhole("1"));
    assert!(
        !o.status.success() && text(&o).contains("--force"),
        "{}",
        text(&o)
    );
    assert_eq!(
        std::fs::read_to_string(out.join("mine.txt")).expect("kept"),
        "keep"
    );
}

#[test]
fn the_real_sr305_folder_imports_with_its_own_intrinsics() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/realdata/sr305-palm");
    if !dir.is_dir() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI: {} is absent",
            dir.display()
        );
        let _ = writeln!(std::io::stderr(), "SKIPPED: {} is absent", dir.display());
        return;
    }
    let tmp = tempfile::tempdir().expect("tmp");
    let out = tmp.path().join("rec");
    let annotations = dir.join("annotations.json");
    let o = vts(&[
        "import",
        "png",
        s(&dir),
        "--out",
        s(&out),
        "--unit-mm",
        "0.125",
        "--intrinsics",
        s(&annotations),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    // The person stands 0.5–1 m from the camera.
    assert!(text(&o).contains("median depth is 0.7"), "{}", text(&o));
    let rec = Recording::open(&out).expect("open");
    assert_eq!(
        (rec.len(), rec.meta().width, rec.meta().intrinsics.fx),
        (8, 640, 476.007)
    );
}
