//! A finger pointing at the camera: its tip stands out of the hand by more than the depth
//! step (the finger's side is seen edge-on), so it is a region of its own, too small for a
//! hand. The hand grown beside it takes it in, and the fingertip is read there; a speck of
//! noise as near is not taken for a fingertip. A far hand's fingertip, a few pixels broad
//! and parted from its palm by the mixed pixels at the finger's root, is taken in too.

mod common;

use vts_camera::DepthFrame;
use vts_tracker::{Plane, Tracker, TrackerConfig};

const W: u32 = 320;
const H: u32 = 240;
/// The palm's depth, mm.
const PALM_MM: u16 = 1000;
/// The fingertip's, mm: 60 mm nearer (more than the 40 mm depth step).
const TIP_MM: u16 = 940;

/// A body at 1.4 m, a palm (a disc of 22 px at 1 m) in front of it and, around
/// `(150, 110)`, something nearer: `near(dx, dy)` mm where it is there.
fn hand_with(near: impl Fn(i32, i32) -> Option<u16>) -> DepthFrame {
    let mut v = vec![0u16; (W * H) as usize];
    for y in 0..H as i32 {
        for x in 0..W as i32 {
            let i = (y as u32 * W + x as u32) as usize;
            if (60..260).contains(&x) && y > 48 {
                v[i] = 1400;
            }
            if (x - 160).pow(2) + (y - 115).pow(2) <= 22 * 22 {
                v[i] = PALM_MM;
            }
            if let Some(z) = near(x - 150, y - 110) {
                v[i] = z;
            }
        }
    }
    common::mm_frame(W, H, v)
}

fn tips(frame: &DepthFrame) -> Vec<([f32; 2], f32)> {
    tips_with(TrackerConfig::default(), frame)
}

/// The fingertips (pixels, depth mm) `cfg` finds in `frame`.
fn tips_with(cfg: TrackerConfig, frame: &DepthFrame) -> Vec<([f32; 2], f32)> {
    let mut t = Tracker::new(cfg, common::intrinsics(W, H), W, H).expect("tracker");
    t.detect(frame)
        .expect("detect")
        .iter()
        .map(|b| (b.tip_px, b.tip_mm[2]))
        .collect()
}

#[test]
fn a_fingertip_parted_by_a_step_is_the_hands_tip() {
    // A fingertip 18 mm across at 1 m: 4 px in radius, about 50 px.
    let found = tips(&hand_with(|dx, dy| {
        (dx * dx + dy * dy <= 16).then_some(TIP_MM)
    }));
    assert_eq!(found.len(), 1, "one hand: {found:?}");
    let (px, z) = found[0];
    assert!((z - TIP_MM as f32).abs() < 10.0, "tip depth {z}");
    assert!(
        (px[0] - 150.0).abs() < 2.0 && (px[1] - 110.0).abs() < 2.0,
        "{px:?}"
    );
}

#[test]
fn a_speck_of_noise_as_near_is_not_a_fingertip() {
    // 3 × 3 pixels: what the 3×3 median leaves of it is under `MIN_FINGERTIP_PX`.
    let found = tips(&hand_with(|dx, dy| {
        ((0..3).contains(&dx) && (0..3).contains(&dy)).then_some(TIP_MM)
    }));
    assert_eq!(found.len(), 1, "one hand: {found:?}");
    let (_, z) = found[0];
    assert!((z - PALM_MM as f32).abs() < 10.0, "tip depth {z}");
}

#[test]
fn the_fingertip_depth_is_its_apex_not_the_mean_of_the_band() {
    // A finger end-on: a hemisphere of 9 mm radius (3.8 px at 0.94 m) on a palm.
    // The pixels within `tip_band_mm` (15 mm) of the apex cover the whole dome, whose
    // mean (after the median) lies 2.8 mm behind the apex; the fingertip is read at it.
    let r_px = 9.0 * common::intrinsics(W, H).fx / 940.0;
    let found = tips(&hand_with(|dx, dy| {
        let d = ((dx * dx + dy * dy) as f32).sqrt() / r_px;
        (d <= 1.0).then(|| (TIP_MM as f32 + 9.0 * (1.0 - (1.0 - d * d).sqrt())) as u16)
    }));
    assert_eq!(found.len(), 1, "{found:?}");
    let z = found[0].1;
    assert!(
        (z - TIP_MM as f32).abs() < 1.0,
        "tip depth {z}, apex {TIP_MM}"
    );
}

#[test]
fn an_open_palm_tilted_back_has_its_fingertip_at_the_fingers_not_the_heel() {
    // A body at 1.4 m; an open hand facing the camera, fingers up: 90 mm broad, 170 mm from
    // the heel of the palm (at 1000 mm, its nearest point) to the fingertips (tilted back
    // to 1030 mm), and below it the forearm, 60 mm broad, going down and back.
    let k = common::intrinsics(W, H);
    let px = |mm: f32, z: f32| mm * k.fx / z;
    let (cx, heel_y) = (160.0, 140.0);
    let tip_y = heel_y - px(170.0, 1015.0);
    let mut v = vec![0u16; (W * H) as usize];
    for y in 0..H {
        for x in 0..W {
            let (fx, fy) = (x as f32, y as f32);
            let i = (y * W + x) as usize;
            if (60..260).contains(&x) && y > 48 {
                v[i] = 1400;
            }
            let up = (heel_y - fy) / (heel_y - tip_y); // 0 at the heel, 1 at the tips
            if (0.0..=1.0).contains(&up) && (fx - cx).abs() <= px(45.0, 1000.0) {
                v[i] = (1000.0 + 30.0 * up) as u16;
            }
            let down = (fy - heel_y) / px(100.0, 1000.0);
            if down > 0.0 && down < 2.5 && (fx - cx).abs() <= px(30.0, 1000.0) {
                v[i] = (1000.0 + 60.0 * down) as u16;
            }
        }
    }
    let frame = common::mm_frame(W, H, v);
    let found = tips(&frame);
    assert_eq!(found.len(), 1, "one hand: {found:?}");
    let (tip, z) = found[0];
    // Nearest the camera is the heel, 170 mm (about 66 px) below the fingertips.
    assert!(
        (tip[0] - cx).abs() < 3.0 && (tip[1] - tip_y).abs() < 3.0,
        "tip {tip:?}, the fingertips at ({cx}, {tip_y})"
    );
    assert!((z - 1030.0).abs() < 8.0, "tip depth {z}");
}

/// A hand 2.24 m away, pointing right (44° across 320 px: 5.6 mm a pixel): a body at
/// 2.45 m; the palm, 14 px square (78 mm) at 2.24 m; its forearm, 10 px broad, coming from
/// the left and back to 2.33 m; and, right of the palm beyond 2 columns of mixed pixels at
/// 2.27 m (the finger's root, where the camera mixes the finger with the body behind it),
/// the finger's last 4 × 3 px at `finger_mm`.
fn far_pointing_hand(finger_mm: u16) -> DepthFrame {
    let mut v = vec![0u16; (W * H) as usize];
    common::ramp(&mut v, W, (60, 260), (50, H), (2450.0, 2450.0));
    common::ramp(&mut v, W, (100, 150), (112, 122), (2330.0, 2245.0));
    common::ramp(&mut v, W, (150, 164), (110, 124), (2240.0, 2240.0));
    common::ramp(&mut v, W, (164, 166), (116, 119), (2270.0, 2270.0));
    common::ramp(
        &mut v,
        W,
        (166, 170),
        (116, 119),
        (finger_mm as f32, finger_mm as f32),
    );
    common::mm_frame(W, H, v)
}

fn far_tips(frame: &DepthFrame) -> Vec<([f32; 2], f32)> {
    let mut cfg = TrackerConfig::default();
    cfg.touch.hover = Plane::at_z(2250.0);
    cfg.touch.touch = Plane::at_z(2150.0);
    tips_with(cfg, frame)
}

#[test]
fn a_far_fingertip_parted_from_its_palm_by_mixed_pixels_is_the_hands_tip() {
    // 8 px after the median (under `MIN_FINGERTIP_PX`), 70 mm nearer than the mixed pixels
    // beside it and 40 mm nearer than the palm.
    let found = far_tips(&far_pointing_hand(2200));
    assert_eq!(found.len(), 1, "one hand: {found:?}");
    let (px, z) = found[0];
    assert!(px[0] > 166.0 && (px[1] - 117.0).abs() < 2.0, "tip {px:?}");
    assert!((z - 2200.0).abs() < 10.0, "tip depth {z}");
}

#[test]
fn a_far_speck_more_than_a_finger_in_front_of_the_palm_is_not_its_fingertip() {
    // 140 mm nearer than the palm: no finger reaches so far in front of it.
    let found = far_tips(&far_pointing_hand(2100));
    assert_eq!(found.len(), 1, "one hand: {found:?}");
    let (px, z) = found[0];
    assert!(px[0] < 166.0, "tip {px:?}");
    assert!(
        z > 2230.0,
        "tip depth {z}: on the palm's side, not the speck's 2100 mm"
    );
}
