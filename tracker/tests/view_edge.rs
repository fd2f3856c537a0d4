//! A limb running out of the view through the camera's dark periphery is cut by the
//! image's edge, not ended there: an arm held out toward the left edge, its end 200 mm
//! nearer than the body, whose last few pixels before the edge measured nothing (a
//! time-of-flight camera's emitter and lens leave the periphery the darkest part of the
//! image) is no hand (elbow-out's elbow); the same arm ending well inside the view is one
//! (its round end is as a fist's).

mod common;

use common::{intrinsics, mm_frame};
use vts_camera::{DepthFrame, Intrinsics};
use vts_tracker::TrackerConfig;

const W: u32 = 320;
const H: u32 = 240;
/// The body's depth and the forearm's, mm.
const BODY_MM: u16 = 1500;
const ARM_MM: u16 = 1300;

fn k() -> Intrinsics {
    intrinsics(W, H)
}

/// Millimetres at the forearm's depth to pixels.
fn px(mm: f32) -> f32 {
    mm * k().fx / ARM_MM as f32
}

/// A torso at the image's middle and an arm 60 mm broad from it toward the left edge, its
/// depth falling evenly from the torso's to the forearm's at its round end `short_mm` from
/// the edge; nothing measured left of the end (the dark periphery), a wall at 2.8 m
/// elsewhere.
fn scene(short_mm: f32) -> DepthFrame {
    let mut v = vec![2800u16; (W * H) as usize];
    let (torso_x0, torso_x1) = (70, 220);
    for y in 40..H {
        for x in torso_x0..torso_x1 {
            v[(y * W + x) as usize] = BODY_MM;
        }
    }
    let (arm_y, r) = (100.0, px(30.0));
    let end_x = px(short_mm) + r;
    for y in 0..H {
        for x in 0..torso_x0 {
            let (fx, fy) = (x as f32, y as f32);
            let in_bar = fx >= end_x && (fy - arm_y).abs() <= r;
            let in_end = (fx - end_x).powi(2) + (fy - arm_y).powi(2) <= r * r;
            let i = (y * W + x) as usize;
            if in_bar || in_end {
                let along = ((fx - end_x) / (torso_x0 as f32 - end_x)).max(0.0);
                v[i] = ARM_MM + (along * (BODY_MM - ARM_MM) as f32) as u16;
            } else if fx < end_x && (fy - arm_y).abs() <= 2.0 * r {
                v[i] = 0;
            }
        }
    }
    mm_frame(W, H, v)
}

/// Hand centroids the default tracker reports, its planes at 1.1 / 1.0 m.
fn hands(frame: &DepthFrame) -> Vec<[f32; 2]> {
    common::centroids(frame, k(), TrackerConfig::default(), (1100.0, 1000.0))
}

#[test]
fn a_forearm_fading_out_just_short_of_the_images_edge_is_no_hand() {
    for short_mm in [8.0, 15.0, 22.0] {
        let found = hands(&scene(short_mm));
        assert!(found.is_empty(), "{short_mm} mm short: hands at {found:?}");
    }
}

#[test]
fn the_same_forearm_ending_well_inside_the_view_is_a_hand() {
    for short_mm in [60.0, 120.0] {
        let found = hands(&scene(short_mm));
        assert_eq!(found.len(), 1, "{short_mm} mm short: hands at {found:?}");
        assert!(
            found[0][0] < px(short_mm + 200.0),
            "{short_mm} mm: {found:?}"
        );
    }
}
