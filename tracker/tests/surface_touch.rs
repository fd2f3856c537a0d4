//! Touch on a surface the camera looks at: a tilted wall 0.9 m away, a hand coming from
//! the camera's side, ray-cast from spheres (finger, palm, forearm) with depth noise.

use vts_camera::{DepthFrame, DepthKind, DepthSamples, Intrinsics};
use vts_tracker::segment::SegmentMethod;
use vts_tracker::{EventKind, Plane, Tracker, TrackerConfig};

const W: u32 = 320;
const H: u32 = 240;
const FINGER_R: f32 = 8.0;

fn norm(v: [f32; 3]) -> [f32; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|c| c / l)
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn add(a: [f32; 3], b: [f32; 3], k: f32) -> [f32; 3] {
    [a[0] + k * b[0], a[1] + k * b[1], a[2] + k * b[2]]
}

/// The wall, its normal toward the camera, tilted about 6° and 3°, 900 mm on the axis.
fn wall() -> Plane {
    let n = norm([0.1, -0.05, -1.0]);
    Plane {
        normal: n,
        offset_mm: n[2] * 900.0,
    }
}

fn intrinsics() -> Intrinsics {
    Intrinsics::from_hfov(W, H, 60.0)
}

/// Spheres (centre, radius) of a hand whose fingertip is `gap_mm` from the wall, the arm
/// rising toward the camera and the image's bottom.
fn hand(gap_mm: f32) -> Vec<([f32; 3], f32)> {
    let n = wall().normal;
    // A wall point right of and below the centre.
    let q0 = [60.0, 40.0, 0.0];
    let z = (wall().offset_mm - n[0] * q0[0] - n[1] * q0[1]) / n[2];
    let q = [q0[0], q0[1], z];
    let tip = add(q, n, gap_mm + FINGER_R);
    let axis = norm(add(n, [0.0, 1.0, 0.0], 0.7));
    let mut s: Vec<([f32; 3], f32)> = (0..8)
        .map(|k| (add(tip, axis, 10.0 * k as f32), FINGER_R))
        .collect();
    s.extend((0..4).map(|k| (add(tip, axis, 100.0 + 20.0 * k as f32), 35.0)));
    s.extend((0..10).map(|k| (add(tip, axis, 200.0 + 40.0 * k as f32), 40.0)));
    s
}

/// A frame of the wall and the hand; uniform noise of ±`noise_mm` from a hash.
fn frame(spheres: &[([f32; 3], f32)], noise_mm: f32, seq: u64) -> DepthFrame {
    let k = intrinsics();
    let wall = wall();
    let mut v = vec![0u16; (W * H) as usize];
    for y in 0..H {
        for x in 0..W {
            let r = [
                (x as f32 + 0.5 - k.cx) / k.fx,
                (y as f32 + 0.5 - k.cy) / k.fy,
                1.0,
            ];
            let mut z = wall.offset_mm / dot(wall.normal, r);
            let rr = dot(r, r);
            for &(c, rad) in spheres {
                let b = dot(r, c);
                let disc = b * b - rr * (dot(c, c) - rad * rad);
                if disc >= 0.0 {
                    z = z.min((b - disc.sqrt()) / rr);
                }
            }
            let i = (y * W + x) as usize;
            let h = (i as u64 ^ seq.wrapping_mul(0x9E37_79B9_7F4A_7C15))
                .wrapping_mul(0xBF58_476D_1CE4_E5B9);
            let u = ((h >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0;
            v[i] = (z + u * noise_mm).round() as u16;
        }
    }
    let mut f = DepthFrame::from_samples(
        W,
        H,
        vts_camera::DepthEncoding::Unit16 { unit_m: 0.001 },
        DepthKind::Z,
        DepthSamples::Unit16(v),
    )
    .expect("frame");
    f.sequence = seq;
    f.timestamp_s = seq as f64 / 30.0;
    f
}

/// The planes `vts calibrate` writes for this wall: touch 30 mm, hover 80 mm in front, the
/// band keeping samples down to 10 mm above the wall.
fn config() -> TrackerConfig {
    let mut cfg = TrackerConfig {
        segmentation: SegmentMethod::SurfaceBand,
        ..TrackerConfig::default()
    };
    cfg.surface_band.below_mm = 20.0;
    cfg.touch.touch = wall().shifted_toward_camera(30.0);
    cfg.touch.hover = wall().shifted_toward_camera(80.0);
    cfg
}

#[test]
fn a_finger_touching_a_tilted_wall_gives_one_touch_and_the_bare_wall_no_hand() {
    let mut tracker = Tracker::new(config(), intrinsics(), W, H).expect("tracker");
    let mut gaps: Vec<f32> = vec![f32::NAN; 5];
    gaps.extend((0..12).map(|k| 120.0 - 10.0 * k as f32));
    gaps.extend([0.0; 6]);
    gaps.extend((0..6).map(|k| 20.0 * k as f32));
    gaps.extend([f32::NAN; 3]);
    let mut kinds = vec![];
    let mut down_frame = None;
    for (seq, &gap) in gaps.iter().enumerate() {
        let spheres = if gap.is_nan() { vec![] } else { hand(gap) };
        let out = tracker
            .process(&frame(&spheres, 3.0, seq as u64))
            .expect("process");
        let measured = out.hands.iter().filter(|h| h.measured.is_some()).count();
        if gap.is_nan() {
            // (A track that lost its hand may coast a few frames, unmeasured.)
            assert_eq!(measured, 0, "frame {seq}: the bare wall gave a hand");
        } else if seq >= 6 {
            // A new track is confirmed on its second frame.
            assert_eq!(measured, 1, "frame {seq}, gap {gap} mm");
        }
        for e in &out.events {
            if e.kind == EventKind::TouchDown {
                down_frame = Some(seq);
            }
            if matches!(
                e.kind,
                EventKind::TouchDown | EventKind::TouchUp | EventKind::Click
            ) {
                kinds.push(e.kind);
            }
        }
    }
    assert_eq!(
        kinds,
        [EventKind::TouchDown, EventKind::TouchUp, EventKind::Click]
    );
    // The finger's top is 10 mm past the touch plane at frame 15 (5 mm past the
    // hysteresis: within the noise, the debounce waits) and 20 mm past it at frame 16,
    // beyond 3 standard deviations of its depth: the touch is taken then, not a frame later.
    assert_eq!(down_frame, Some(16));
}

#[test]
fn planes_facing_the_camera_need_the_surface_band_and_both_planes_facing_alike() {
    let mut cfg = config();
    cfg.segmentation = SegmentMethod::DepthStep;
    let e = cfg
        .validate()
        .expect_err("depth step on a surface")
        .to_string();
    assert!(
        e.contains("segmentation") && e.contains("surface_band"),
        "{e}"
    );
    let mut cfg = config();
    cfg.touch.hover = cfg.touch.hover.flipped();
    let e = cfg.validate().expect_err("mixed facing").to_string();
    assert!(e.contains("touch.touch") && e.contains("same way"), "{e}");
    let mut cfg = config();
    std::mem::swap(&mut cfg.touch.hover, &mut cfg.touch.touch);
    let e = cfg.validate().expect_err("hover beyond touch").to_string();
    assert!(e.contains("farther from the camera"), "{e}");
    config().validate().expect("the calibrated planes");
}
