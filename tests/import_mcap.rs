//! `vts import mcap` on bags written by a third-party writer (the PyPI `mcap-ros2-support`
//! package, zstd chunks; `tests/ros2/write_bag.py`): a simulated Kinect v2 recording goes
//! into a bag and comes back with byte-identical samples, the same intrinsics and stamps,
//! and the same tracks; the 32FC1 copy of it gives the same millimetres; the topics are
//! listed when none is given; bad topics and bags are refused with their names and nothing
//! is written.
//!
//! The writer runs under `$VTS_PYTHON` (`.ci/run` makes a virtual environment with the
//! packages and sets it), else `python3`. Without the packages the test fails under CI and
//! prints a visible skip elsewhere.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use vts::scenario::{Scenario, DEFAULT_SCENARIO};
use vts_camera::recording::Recording;

fn python() -> Option<PathBuf> {
    let py = std::env::var_os("VTS_PYTHON").map_or_else(|| PathBuf::from("python3"), PathBuf::from);
    let ok = Command::new(&py)
        .args(["-c", "import mcap_ros2.writer"])
        .output()
        .is_ok_and(|o| o.status.success());
    if ok {
        return Some(py);
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "CI: {} cannot import mcap_ros2 (pip install mcap mcap-ros2-support, or set VTS_PYTHON)",
        py.display()
    );
    let _ = writeln!(
        std::io::stderr(),
        "SKIPPED: {} cannot import mcap_ros2 (pip install mcap mcap-ros2-support)",
        py.display()
    );
    None
}

/// A 1.2 s default scenario seen by a Kinect v2 (16-bit mm samples).
fn kinect_recording(dir: &Path) -> PathBuf {
    let text = vts::scenario::cut_to(DEFAULT_SCENARIO, 1.2, "default").expect("cut");
    let mut table: toml::Table = toml::from_str(&text).expect("toml");
    table["sensor"]["profile"] = toml::Value::String("kinect-v2".into());
    let text = toml::to_string(&table).expect("toml");
    let sc = Scenario::parse(&text, "kinect").expect("scenario");
    let rec = dir.join("rec");
    vts::generate::generate(&sc, &text, &rec, 0, Default::default(), &mut |_, _| {})
        .expect("generate");
    rec
}

/// The recording's frames as the writer's input: manifest.json and frames.bin.
fn dump(rec: &Recording, dir: &Path) {
    let m = rec.meta();
    let k = m.intrinsics;
    let mut bin = Vec::new();
    let mut ir = Vec::new();
    let mut stamps = Vec::new();
    for i in 0..rec.len() {
        let f = rec.frame(i).expect("frame");
        let vts_camera::DepthSamples::Unit16(v) = f.samples() else {
            panic!("the Kinect v2 writes 16-bit samples");
        };
        bin.extend(v.iter().flat_map(|s| s.to_le_bytes()));
        let a = f.amplitude().expect("the Kinect v2 gives amplitude");
        ir.extend(a.iter().flat_map(|s| s.to_le_bytes()));
        stamps.push(f.timestamp_s);
    }
    let d = k.distortion;
    let manifest = serde_json::json!({
        "width": m.width, "height": m.height,
        "fx": k.fx as f64, "fy": k.fy as f64, "cx": k.cx as f64, "cy": k.cy as f64,
        "distortion": [d.k1 as f64, d.k2 as f64, d.p1 as f64, d.p2 as f64, d.k3 as f64],
        "stamps": stamps,
    });
    std::fs::create_dir_all(dir).expect("dir");
    std::fs::write(dir.join("manifest.json"), manifest.to_string()).expect("manifest");
    std::fs::write(dir.join("frames.bin"), bin).expect("frames");
    std::fs::write(dir.join("ir.bin"), ir).expect("ir");
}

fn vts(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vts"))
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("run vts")
}

/// `vts import mcap BAG --topic TOPIC EXTRA.. --out OUT`.
fn import(bag: &Path, topic: &str, extra: &[&str], out: &Path) -> std::process::Output {
    let (bag, out) = (s(bag), s(out));
    let mut args = vec!["import", "mcap", &bag, "--topic", topic];
    args.extend_from_slice(extra);
    args.extend(["--out", &out]);
    vts(&args)
}

fn s(p: &Path) -> String {
    p.to_str().expect("utf-8").to_owned()
}

/// `v` without its `time_s` fields (stamps pass through whole nanoseconds), at any depth.
fn without_times(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(o) => {
            o.remove("time_s");
            o.values_mut().for_each(without_times);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(without_times),
        _ => {}
    }
}

/// Tracks of `rec` under `cfg`, one JSON value per frame, without the times.
fn tracks(rec: &Path, cfg: vts_tracker::TrackerConfig, out: &Path) -> Vec<serde_json::Value> {
    vts::track::track_recording(rec, cfg, out, Default::default(), &mut |_, _| {}).expect("track");
    std::fs::read_to_string(out)
        .expect("tracks")
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).expect("json");
            without_times(&mut v);
            v
        })
        .collect()
}

#[test]
fn a_third_party_bag_imports_to_the_same_frames_and_tracks() {
    let Some(py) = python() else { return };
    let tmp = tempfile::tempdir().expect("tmp");
    let rec_dir = kinect_recording(tmp.path());
    let rec = Recording::open(&rec_dir).expect("open");
    dump(&rec, &tmp.path().join("dump"));
    let bag = tmp.path().join("depth.mcap");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/ros2/write_bag.py");
    let o = Command::new(&py)
        .arg(&script)
        .arg(tmp.path().join("dump"))
        .arg(&bag)
        .output()
        .expect("run the writer");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    // Without --topic: the topics, and a request for one.
    let o = vts(&["import", "mcap", &s(&bag)]);
    let listed = String::from_utf8_lossy(&o.stdout);
    assert!(!o.status.success());
    assert!(
        listed.contains("| /camera/depth/image_raw | sensor_msgs/msg/Image | cdr | 36 | image |")
            && listed.contains("/chatter"),
        "{listed}"
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("--topic"));

    let out = tmp.path().join("imported");
    let o = import(
        &bag,
        "/camera/depth/image_raw",
        &["--amplitude-topic", "/camera/ir/image_raw"],
        &out,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let back = Recording::open(&out).expect("imported");
    assert_eq!(back.len(), rec.len());
    assert_eq!(back.meta().intrinsics, rec.meta().intrinsics);
    assert_eq!(
        (back.meta().width, back.meta().height),
        (rec.meta().width, rec.meta().height)
    );
    assert_eq!(back.meta().encoding, rec.meta().encoding);
    for i in 0..rec.len() {
        let (a, b) = (rec.frame(i).expect("frame"), back.frame(i).expect("frame"));
        assert_eq!(a.samples(), b.samples(), "frame {i}: samples differ");
        assert_eq!(a.amplitude(), b.amplitude(), "frame {i}: amplitude differs");
        assert!(
            (a.timestamp_s - b.timestamp_s).abs() < 2e-9,
            "frame {i}: stamps"
        );
    }
    // The same tracks under the same settings (the recording's own planes).
    let cfg = vts::settings::Settings::default()
        .for_recording(&rec_dir)
        .expect("config")
        .0;
    let a = tracks(&rec_dir, cfg, &tmp.path().join("a.jsonl"));
    let b = tracks(&out, cfg, &tmp.path().join("b.jsonl"));
    assert_eq!(a.len(), b.len());
    for (i, (a, b)) in a.iter().zip(&b).enumerate() {
        assert_eq!(a, b, "frame {i}");
    }
    assert!(a
        .iter()
        .any(|l| !l["hands"].as_array().expect("hands").is_empty()));

    // The 32FC1 copy, in metres, comes back as the same millimetres.
    let out32 = tmp.path().join("imported32");
    let o = import(
        &bag,
        "/camera/depth_float/image",
        &["--info-topic", "/camera/depth/camera_info"],
        &out32,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let back32 = Recording::open(&out32).expect("imported 32FC1");
    for i in [0, rec.len() - 1] {
        assert_eq!(
            rec.frame(i).expect("a").samples(),
            back32.frame(i).expect("b").samples()
        );
    }

    // A topic that is not an image, and a file that is not a bag: named, nothing written.
    let refused = tmp.path().join("refused");
    let o = import(&bag, "/chatter", &[], &refused);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("--topic /chatter")
            && err.contains("/camera/depth/image_raw"),
        "{err}"
    );
    let o = import(
        &bag,
        "/camera/depth/image_raw",
        &["--amplitude-topic", "/camera/ir"],
        &refused,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("--amplitude-topic /camera/ir"),
        "{err}"
    );
    let o = import(&script, "/x", &[], &refused);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("write_bag.py") && err.contains("MCAP"),
        "{err}"
    );
    assert!(!refused.exists());
}
