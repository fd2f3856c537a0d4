//! `vts calibrate`: the surface of a simulated tilted wall is found to its known plane under
//! noise and clutter, a scene with no dominant plane is refused and writes nothing, and the
//! real Azure Kinect frame's sill region gives planes a tracker reads; the planes face the
//! camera and, with them, the tracker finds no hand in the bare noisy wall.

use std::io::Write;
use std::path::Path;

use vts::calibrate::{calibrate, CalibrateOptions};
use vts::output::Replace;
use vts_camera::recording::{Recording, RecordingMeta, RecordingWriter};
use vts_camera::{DepthEncoding, DepthFrame, DepthKind, DepthSamples, Intrinsics};

const W: u32 = 160;
const H: u32 = 120;

/// A wall `n·p = d_mm` seen through `k`, 16-bit mm samples of `kind`, with deterministic
/// noise of about ±`noise_mm` and a box 300 mm in front of it over a sixth of the image.
fn wall(
    k: &Intrinsics,
    n: [f32; 3],
    d_mm: f32,
    kind: DepthKind,
    seed: u64,
    noise_mm: f32,
) -> Vec<u16> {
    let mut s = seed | 1;
    let mut out = Vec::with_capacity((W * H) as usize);
    for y in 0..H {
        for x in 0..W {
            let r = match kind {
                DepthKind::Z => k.ray_xy1(x as f32, y as f32),
                DepthKind::Radial => k.ray_unit(x as f32, y as f32),
            };
            let t = d_mm / (n[0] * r[0] + n[1] * r[1] + n[2] * r[2]);
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let e = ((s % 1000) as f32 / 1000.0 - 0.5) * 2.0 * noise_mm;
            let clutter = x < W / 3 && y > H / 2;
            out.push((t + e - if clutter { 300.0 } else { 0.0 }).round() as u16);
        }
    }
    out
}

fn recording(dir: &Path, k: Intrinsics, kind: DepthKind, frames: &[Vec<u16>]) -> Recording {
    let enc = DepthEncoding::Unit16 { unit_m: 0.001 };
    let meta = RecordingMeta::new("test-wall", W, H, 30.0, k, kind, enc);
    let mut w = RecordingWriter::create(dir, meta, Replace::Ours).expect("create");
    for (i, v) in frames.iter().enumerate() {
        let mut f = DepthFrame::from_samples(W, H, enc, kind, DepthSamples::Unit16(v.clone()))
            .expect("frame");
        f.sequence = i as u64;
        f.timestamp_s = i as f64 / 30.0;
        w.write(&f).expect("write");
    }
    Recording::open(&w.finish().expect("finish")).expect("open")
}

#[test]
fn a_tilted_wall_is_found_at_its_known_plane() {
    let tmp = tempfile::tempdir().expect("tmp");
    let k = Intrinsics::from_hfov(W, H, 70.0);
    for (i, (tilt_deg, kind)) in [
        (0.0f32, DepthKind::Z),
        (20.0, DepthKind::Radial),
        (35.0, DepthKind::Z),
    ]
    .into_iter()
    .enumerate()
    {
        let a = tilt_deg.to_radians();
        let n = [a.sin(), -0.1 * a.sin(), a.cos()];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let n = n.map(|c| c / len);
        let frames: Vec<Vec<u16>> = (0..5)
            .map(|s| wall(&k, n, 1200.0, kind, s + 7, 4.0))
            .collect();
        let rec = recording(&tmp.path().join(format!("r{i}")), k, kind, &frames);
        let opts = CalibrateOptions::default();
        let c = calibrate(&mut rec.clone().source(), &opts).expect("calibrate");
        // The planes face the camera: the hand comes from the camera's side.
        let toward = n.map(|v| -v);
        let angle = (c.surface.normal[0] * toward[0]
            + c.surface.normal[1] * toward[1]
            + c.surface.normal[2] * toward[2])
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees();
        assert!(
            angle < 0.2,
            "tilt {tilt_deg}°: normal off by {angle}°: {c:?}"
        );
        assert!(
            (c.surface.offset_mm + 1200.0).abs() < 2.0,
            "tilt {tilt_deg}°: {c:?}"
        );
        assert!(
            (c.tilt_deg - angle_of(n)).abs() < 0.2,
            "tilt {tilt_deg}°: {c:?}"
        );
        // The box in front is not the surface; the planes stand in front of the wall.
        assert!(
            c.inliers < c.points * 9 / 10 && c.inliers > c.points * 3 / 4,
            "{c:?}"
        );
        assert!((c.touch.offset_mm - c.surface.offset_mm - opts.touch_mm).abs() < 1e-3);
        assert!((c.hover.offset_mm - c.surface.offset_mm - opts.hover_mm).abs() < 1e-3);
        // The file written reads back as tracker settings with those planes.
        let text = vts::calibrate::settings_toml(&c, "test");
        let cfg = vts::settings::apply_settings(
            &vts_tracker::TrackerConfig::default(),
            &text,
            "planes.toml",
        )
        .expect("the settings load");
        assert_eq!(
            cfg.touch.touch.normal,
            c.touch.normal.map(|v| (v * 1e6).round() / 1e6)
        );
        assert!((cfg.touch.hover.offset_mm - c.hover.offset_mm).abs() < 0.01);
        // With them the tracker sees no hand in the noisy wall and the box before it.
        let mut tracker = vts_tracker::Tracker::new(cfg, k, W, H).expect("tracker");
        for i in 0..frames.len() {
            let f = rec.frame(i).expect("frame");
            let out = tracker.process(&f).expect("process");
            assert!(out.hands.is_empty(), "tilt {tilt_deg}°: {:?}", out.hands);
        }
    }
}

fn angle_of(n: [f32; 3]) -> f32 {
    n[2].acos().to_degrees()
}

#[test]
fn a_scene_without_a_dominant_plane_is_refused_and_nothing_is_written() {
    let tmp = tempfile::tempdir().expect("tmp");
    let k = Intrinsics::from_hfov(W, H, 70.0);
    let mut s = 99u64;
    let rubble: Vec<u16> = (0..W * H)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            800 + (s % 1500) as u16
        })
        .collect();
    let dir = tmp.path().join("rec");
    recording(&dir, k, DepthKind::Z, &[rubble]);
    let out = tmp.path().join("planes.toml");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vts"))
        .args(["calibrate", "--timing", "fast", "--frames", "1", "--source"])
        .arg(format!("replay:{}", dir.display()))
        .arg("--out")
        .arg(&out)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("run vts");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("calibration refused") && err.contains("expected at least 30 %"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn the_azure_kinect_sill_gives_planes_a_tracker_reads() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/realdata/azure-kinect-mug");
    if !src.is_dir() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI: {} is absent",
            src.display()
        );
        let _ = writeln!(std::io::stderr(), "SKIPPED: {} is absent", src.display());
        return;
    }
    let tmp = tempfile::tempdir().expect("tmp");
    let frames = tmp.path().join("frames");
    std::fs::create_dir_all(&frames).expect("dir");
    std::fs::copy(src.join("depth.png"), frames.join("depth.png")).expect("copy");
    let vts = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_vts"))
            .args(args)
            .env("RUST_BACKTRACE", "0")
            .output()
            .expect("run vts")
    };
    let rec = tmp.path().join("rec");
    let s = |p: &Path| p.to_str().expect("utf-8").to_owned();
    // The annotations' reading of the Azure Kinect calibration, NFOV unbinned.
    let o = vts(&[
        "import",
        "png",
        &s(&frames),
        "--out",
        &s(&rec),
        "--unit-mm",
        "1",
        "--fx",
        "504.6",
        "--fy",
        "504.7",
        "--cx",
        "333.3",
        "--cy",
        "305.3",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = tmp.path().join("planes.toml");
    let source = format!("replay:{}", s(&rec));
    let calibrate_in = |roi: &[&str]| {
        let mut args = vec![
            "calibrate",
            "--timing",
            "fast",
            "--frames",
            "1",
            "--source",
            &source,
        ];
        args.extend_from_slice(roi);
        let out = s(&out);
        args.extend(["--out", &out]);
        vts(&args)
    };
    // The whole view holds a wall, the window, the mug and the sill: no plane dominates.
    let o = calibrate_in(&[]);
    assert!(
        !o.status.success() && !out.exists(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    // The region right of the mug is one surface.
    let sill = || calibrate_in(&["--roi", "330,380,280,90"]);
    let o = sill();
    let said = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rms: f32 = said
        .split("RMS ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|t| t.parse().ok())
        .expect("RMS in the report");
    assert!(rms < 4.0, "{said}");
    let text = std::fs::read_to_string(&out).expect("planes");
    let cfg =
        vts::settings::apply_settings(&vts_tracker::TrackerConfig::default(), &text, "planes.toml")
            .expect("the planes load as settings");
    assert!(cfg.touch.touch.faces_camera(), "{text}");
    assert!(
        cfg.touch.hover.axis_mm() < cfg.touch.touch.axis_mm(),
        "{text}"
    );
    // With them the real frame (no hand in it; the mug stands beside the region) has no hand.
    let tracks = tmp.path().join("tracks.jsonl");
    let o = vts(&[
        "track",
        &s(&rec),
        "--config",
        &s(&out),
        "--out",
        &s(&tracks),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("facing the camera"), "{said}");
    let line = std::fs::read_to_string(&tracks).expect("tracks");
    assert!(line.contains("\"hands\":[]"), "{line}");
    // Written by vts, so a second calibration may replace it.
    let o = sill();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
