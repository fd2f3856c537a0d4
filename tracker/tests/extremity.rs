//! A hand that is not the nearest thing: drawn people at one depth, the arm stretched out
//! sideways. The hand at the arm's end is found, also when nothing is measured around the
//! person (a background beyond the camera's range); the head (too thick), the legs (cut by
//! the image border), a hand-shaped fragment that dropout cut off all round and a body cut
//! by the border and a hand reaching back behind the body are not. A desk edge nearer
//! than the hand along the image's bottom neither is a hand nor hides one.

mod common;

use common::mm_frame;
use vts_camera::{DepthFrame, Intrinsics};
use vts_tracker::TrackerConfig;

const W: u32 = 640;
const H: u32 = 480;
/// The person's depth, mm.
const Z: f32 = 2000.0;

fn k() -> Intrinsics {
    Intrinsics::from_hfov(W, H, 60.0)
}

/// Millimetres at the person's depth to pixels.
fn px(mm: f32) -> f32 {
    mm * k().fx / Z
}

/// What the person's right side shows.
#[derive(Clone, Copy, PartialEq)]
enum Arm {
    None,
    /// The arm stretched out sideways, the hand at its end.
    Out,
    /// The hand where `Out` has it, the arm not drawn (lost to dropout).
    HandOnly,
    /// As `Out`, but reaching back: the arm's depth rises evenly from the shoulder to
    /// [`BACK_MM`] behind the body at the hand.
    Back,
}

/// How far behind the body `Arm::Back` holds the hand, mm: farther than the shoulders'
/// plane (half a chest depth).
const BACK_MM: f32 = 250.0;

/// Draws a standing person at `x0` (torso's left edge, px) on `background` (mm, 0 = none).
fn person(x0: f32, arm: Arm, background: u16) -> DepthFrame {
    frame(person_samples(x0, arm, background))
}

fn frame(v: Vec<u16>) -> DepthFrame {
    mm_frame(W, H, v)
}

/// Sets the samples of the box (px) to `z` mm.
fn fill_box(v: &mut [u16], (x0, y0): (u32, u32), (w, h): (u32, u32), z: u16) {
    for y in y0..(y0 + h).min(H) {
        for x in x0..(x0 + w).min(W) {
            v[(y * W + x) as usize] = z;
        }
    }
}

/// The samples of [`person`].
fn person_samples(x0: f32, arm: Arm, background: u16) -> Vec<u16> {
    person_samples_from(x0, 15.0, arm, background)
}

/// [`person_samples`] with the head's top at row `top` (negative: cut by the image's top).
fn person_samples_from(x0: f32, top: f32, arm: Arm, background: u16) -> Vec<u16> {
    let mut v = vec![background; (W * H) as usize];
    // The arm's depth at column x: the body's, or rising toward the hand when reaching back.
    let reach_from = x0 + px(380.0);
    let slope = if arm == Arm::Back {
        BACK_MM / px(620.0)
    } else {
        0.0
    };
    let depth_at = |x: u32| Z + slope * (x as f32 - reach_from).max(0.0);
    let mut fill = |x: f32, y: f32, w: f32, h: f32| {
        for yy in (y.max(0.0) as u32)..((y + h).min(H as f32) as u32) {
            for xx in (x.max(0.0) as u32)..((x + w).min(W as f32) as u32) {
                v[(yy * W + xx) as usize] = depth_at(xx) as u16;
            }
        }
    };
    let (head, neck, torso_w, torso_h) = (px(170.0), px(60.0), px(380.0), px(600.0));
    let cx = x0 + torso_w / 2.0;
    // Head as a disc of 170 mm drawn row by row.
    let r = head / 2.0;
    for i in 0..(head as i32) {
        let dy = i as f32 - r;
        let half = (r * r - dy * dy).max(0.0).sqrt();
        fill(cx - half, top + i as f32, 2.0 * half, 1.0);
    }
    fill(cx - px(55.0), top + head, px(110.0), neck + 1.0);
    let shoulder = top + head + neck;
    fill(x0, shoulder, torso_w, torso_h);
    let hip = shoulder + torso_h;
    fill(x0 + px(30.0), hip, px(150.0), H as f32);
    fill(x0 + torso_w - px(180.0), hip, px(150.0), H as f32);
    if arm != Arm::None {
        let (arm_len, arm_w) = (px(620.0), px(110.0));
        let ay = shoulder + px(30.0);
        if arm != Arm::HandOnly {
            fill(x0 + torso_w, ay, arm_len, arm_w);
        }
        // Palm (90 mm) and four fingers (18 × 75 mm) at the arm's end.
        let palm_x = x0 + torso_w + arm_len;
        fill(palm_x, ay - px(10.0), px(90.0), px(100.0));
        for f in 0..4 {
            fill(
                palm_x + px(90.0),
                ay - px(5.0) + f as f32 * px(24.0),
                px(75.0),
                px(18.0),
            );
        }
    }
    v
}

/// Hand centroids the default tracker reports, planes at 1.6 / 1.5 m (key to 2.4 m).
fn hands(frame: &DepthFrame) -> Vec<[f32; 2]> {
    hands_with(frame, TrackerConfig::default())
}

/// Hand centroids the tracker with `cfg` reports, its planes at 1.6 / 1.5 m.
fn hands_with(frame: &DepthFrame, cfg: TrackerConfig) -> Vec<[f32; 2]> {
    common::centroids(frame, k(), cfg, (1600.0, 1500.0))
}

#[test]
fn a_hand_held_out_sideways_at_the_bodys_depth_is_found_and_nothing_else() {
    let x0 = 60.0;
    assert_one_hand_at_the_arms_end(&hands(&person(x0, Arm::Out, 3500)), x0);
}

fn assert_one_hand_at_the_arms_end(found: &[[f32; 2]], x0: f32) {
    assert_eq!(found.len(), 1, "hands at {found:?}");
    let palm_x = x0 + px(380.0) + px(620.0);
    let c = found[0];
    assert!(
        c[0] > palm_x - px(40.0) && c[0] < palm_x + px(200.0),
        "centroid {c:?}, palm from x = {palm_x}"
    );
}

#[test]
fn the_hand_is_found_when_nothing_is_measured_around_the_person() {
    // A background beyond the camera's range: the outline is dropout all round, but the
    // hand goes on into the arm (its wrist), which a fragment of dropout does not.
    assert_one_hand_at_the_arms_end(&hands(&person(60.0, Arm::Out, 0)), 60.0);
}

#[test]
fn an_open_hand_on_a_thin_wrist_is_found_when_nothing_is_measured_around_it() {
    // As above, the hand's fingers spread (four fingers 90 mm long, 16 mm apart, and a
    // thumb) at the end of a wrist 55 mm broad: the outline is long and the wrist a small
    // part of it (under a tenth), but the wrist is as broad as ever.
    let x0 = 60.0;
    let mut v = person_samples(x0, Arm::None, 0);
    let ay = 15.0 + px(170.0) + px(60.0) + px(30.0);
    let torso_end = x0 + px(380.0);
    let b = |mm: f32| px(mm) as u32;
    fill_box(
        &mut v,
        (torso_end as u32, ay as u32),
        (b(560.0), b(110.0)),
        Z as u16,
    );
    let wrist_x = torso_end as u32 + b(560.0);
    let wrist_y = ay as u32 + b(27.0);
    fill_box(&mut v, (wrist_x, wrist_y), (b(60.0), b(55.0)), Z as u16);
    let palm_x = wrist_x + b(60.0);
    let palm_y = wrist_y - b(20.0);
    fill_box(&mut v, (palm_x, palm_y), (b(90.0), b(95.0)), Z as u16);
    for f in 0..4 {
        let y = palm_y + f * b(34.0) - b(5.0);
        fill_box(&mut v, (palm_x + b(90.0), y), (b(90.0), b(18.0)), Z as u16);
    }
    fill_box(
        &mut v,
        (palm_x + b(10.0), palm_y - b(60.0)),
        (b(22.0), b(60.0)),
        Z as u16,
    );
    let found = hands(&frame(v));
    assert_eq!(found.len(), 1, "hands at {found:?}");
    let c = found[0];
    assert!(
        c[0] > palm_x as f32 - px(60.0) && c[0] < palm_x as f32 + px(200.0),
        "centroid {c:?}, palm from x = {palm_x}"
    );
}

#[test]
fn a_face_cut_by_the_images_top_does_not_hide_the_hand_held_out() {
    // The head's top out of the image and the face 50 mm in front of the body (the neck
    // 25 mm): the face is the nearest thing, grown from there it reaches the image's edge,
    // and the rest of its surface within a band (the whole person, arm and hand) is passed
    // over by the nearest seeds. The hand at the arm's end is still an extremity.
    let (x0, top) = (60.0, -px(60.0));
    let mut v = person_samples_from(x0, top, Arm::Out, 3500);
    let neck_end = (top + px(170.0) + px(60.0)) as usize;
    for (i, z) in v.iter_mut().enumerate().take(neck_end * W as usize) {
        if *z == Z as u16 {
            let in_face = ((i / W as usize) as f32) < top + px(170.0);
            *z = if in_face { 1950 } else { 1975 };
        }
    }
    assert_one_hand_at_the_arms_end(&hands(&frame(v)), x0);
}

#[test]
fn the_same_person_without_the_arm_has_no_hand() {
    // The head is an extremity too: 170 mm is no hand.
    assert_eq!(
        hands(&person(60.0, Arm::None, 3500)),
        Vec::<[f32; 2]>::new()
    );
}

#[test]
fn a_hand_reaching_back_behind_the_body_is_not_a_hand_toward_the_planes() {
    // The same hand at the arm's end, but a quarter metre behind the body: an arm reaching
    // back (or an elbow), not a hand the user holds toward the touch planes.
    assert_eq!(
        hands(&person(60.0, Arm::Back, 3500)),
        Vec::<[f32; 2]>::new()
    );
}

#[test]
fn a_desk_edge_nearer_than_the_hand_along_the_image_bottom_does_not_hide_it() {
    // A desk top seen over its front edge across the whole image bottom, from 1.45 m at the
    // bottom row to 1.8 m 20 rows up: nearer than the hand, cut by the image's edge
    // everywhere and deeper than two bands, so that region by region its seeds would take
    // more attempts than there are. It is no hand, and the palm (90 mm square, fingers up)
    // held 0.15 m before the torso is found by the nearest seeds alone (the extremity
    // seeds, which would find it too, are off).
    let mut v = person_samples(200.0, Arm::None, 3500);
    for row in 0..20 {
        fill_box(&mut v, (0, H - 1 - row), (W, 1), 1450 + 18 * row as u16);
    }
    let (hx, hy, side) = (300, 200, px(90.0) as u32);
    fill_box(&mut v, (hx, hy), (side, side), 1850);
    for f in 0..4 {
        let fx = hx + f * px(24.0) as u32;
        fill_box(
            &mut v,
            (fx, hy - px(75.0) as u32),
            (px(18.0) as u32, px(75.0) as u32),
            1850,
        );
    }
    let mut cfg = TrackerConfig::default();
    cfg.depth_step.extremities = false;
    let found = hands_with(&frame(v), cfg);
    assert_eq!(found.len(), 1, "hands at {found:?}");
    let c = found[0];
    let mid = hx as f32 + side as f32 / 2.0;
    assert!(
        (c[0] - mid).abs() < px(60.0),
        "centroid {c:?}, palm at x = {mid}"
    );
}

#[test]
fn a_hand_shaped_fragment_cut_off_by_dropout_is_not_a_hand() {
    // Nothing measured around it nor between it and the body: a patch of a surface that
    // dropout cut out, its whole outline from missing samples.
    assert_eq!(
        hands(&person(60.0, Arm::HandOnly, 0)),
        Vec::<[f32; 2]>::new()
    );
}

#[test]
fn a_body_cut_by_the_image_border_has_no_hand() {
    assert_eq!(
        hands(&person(-px(250.0), Arm::None, 3500)),
        Vec::<[f32; 2]>::new()
    );
}

#[test]
fn a_surface_cut_off_by_the_keys_far_limit_is_not_a_hand() {
    // A hand-sized patch just inside the key's far limit (2.4 m), nothing else measured
    // nearer: the surface it belongs to goes on beyond the key, so its outline is the
    // key's, not a hand's. The same patch well inside the key is a hand.
    let patch = |z: u16| {
        let mut v = vec![3500u16; (W * H) as usize];
        let (x0, y0, side) = (300u32, 200u32, px(90.0) as u32);
        for y in y0..y0 + side {
            for x in x0..x0 + side {
                v[(y * W + x) as usize] = z;
            }
        }
        mm_frame(W, H, v)
    };
    assert_eq!(hands(&patch(2390)).len(), 0, "at the key's far limit");
    assert_eq!(hands(&patch(2000)).len(), 1, "inside the key");
}
