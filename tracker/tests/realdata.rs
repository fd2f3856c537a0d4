//! Real frames: `../shared/realdata/sr305-palm` (Intel RealSense SR305, 640×480, 16-bit in
//! 0.125 mm), replayed with the intrinsics and unit of its annotations. The tracker must
//! report exactly one hand in every frame, its centre inside the annotated box. Skipped,
//! saying so, when the folder is absent.

use std::path::PathBuf;

use vts_camera::recording::read_png_gray;
use vts_camera::{DepthEncoding, DepthFrame, DepthKind, Distortion, Intrinsics};
use vts_tracker::{Plane, Tracker, TrackerConfig};

fn realdata() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/realdata/sr305-palm");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "SKIPPED: {} is absent; the real-frame tracker test did not run",
            dir.display()
        );
        None
    }
}

#[test]
fn one_hand_in_every_real_frame_with_its_centre_in_the_box() {
    let Some(dir) = realdata() else { return };
    let text = std::fs::read_to_string(dir.join("annotations.json")).expect("annotations");
    let a: serde_json::Value = serde_json::from_str(&text).expect("json");
    let k = &a["intrinsics"];
    let f = |v: &serde_json::Value| v.as_f64().expect("number") as f32;
    let intrinsics = Intrinsics {
        fx: f(&k["fx"]),
        fy: f(&k["fy"]),
        cx: f(&k["cx"]),
        cy: f(&k["cy"]),
        distortion: Distortion::default(),
    };
    let unit = a["depth_unit_m"].as_f64().expect("unit");
    let (w, h) = (
        a["width"].as_u64().expect("w") as u32,
        a["height"].as_u64().expect("h") as u32,
    );
    // A touch screen in front of this user: hover at 0.7 m, touch at 0.45 m (not reached).
    let mut cfg = TrackerConfig::default();
    cfg.touch.hover = Plane::at_z(700.0);
    cfg.touch.touch = Plane::at_z(450.0);
    let mut tracker = Tracker::new(cfg, intrinsics, w, h).expect("tracker");
    let mut frames: Vec<(u64, String, [f32; 4])> = a["frames"]
        .as_object()
        .expect("frames")
        .iter()
        .map(|(name, v)| {
            let b: Vec<f32> = v["box"].as_array().expect("box").iter().map(f).collect();
            let n: u64 = name.trim_end_matches(".png").parse().expect("frame number");
            (n, name.clone(), [b[0], b[1], b[2], b[3]])
        })
        .collect();
    frames.sort_by_key(|f| f.0);
    assert_eq!(frames.len(), 8);
    for (n, name, b) in &frames {
        let path = dir.join(name);
        let (fw, fh, samples) = read_png_gray(&path, Some((w, h))).expect("png");
        let mut frame = DepthFrame::from_samples(
            fw,
            fh,
            DepthEncoding::Unit16 { unit_m: unit },
            DepthKind::Z,
            samples,
        )
        .expect("frame");
        frame.sequence = *n;
        frame.timestamp_s = *n as f64 / 30.0;
        let out = tracker.process(&frame).expect("process");
        let measured: Vec<_> = out.hands.iter().filter_map(|h| h.measured).collect();
        assert_eq!(
            measured.len(),
            1,
            "{name}: {} hands measured",
            measured.len()
        );
        let c = measured[0].centroid_px;
        let inside = c[0] >= b[0] && c[0] <= b[0] + b[2] && c[1] >= b[1] && c[1] <= b[1] + b[3];
        assert!(inside, "{name}: centre {c:?} outside the box {b:?}");
        eprintln!(
            "{name}: centre ({:.0}, {:.0}) in box {b:?}, tip ({:.0}, {:.0}), {:.0} mm away",
            c[0], c[1], measured[0].tip_px[0], measured[0].tip_px[1], measured[0].tip_mm[2]
        );
    }
}
