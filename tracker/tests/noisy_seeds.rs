//! A seed must stand out of the body by more than its own depth noise. A dark head far from
//! the camera (far-dark-skin: skin albedo 0.22 at 2.6 m) scatters by ±100 mm; the nearest
//! sample of its 3×3 median stands 80–140 mm out of the body by that noise alone, and the
//! head, bounded by the empty room and by dropout, was found as a hand on most frames.
//! The frame's amplitude gives each sample's noise ([`vts_tracker::noise`]): such a seed is
//! passed over, while a hand of the same dark skin held 150 mm in front of the body is found.

mod common;

use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use vts_camera::DepthFrame;
use vts_tracker::{Plane, Tracker, TrackerConfig};

const W: u32 = 320;
const H: u32 = 240;
const BODY_MM: f32 = 2500.0;

/// What a pixel sees: depth (mm), its noise σ (mm) and its amplitude.
fn surface(x: f32, y: f32, hand: bool) -> Option<(f32, f32, u16)> {
    // A hand of the same skin, 150 mm in front of the body (9 px: 57 mm at 2.35 m).
    if hand && (x - 120.0).powi(2) + (y - 150.0).powi(2) <= 81.0 {
        return Some((BODY_MM - 150.0, 60.0, 50));
    }
    // The head: 150 × 230 mm (an ellipse of 12 × 18 px at 6.3 mm a pixel), dark skin,
    // standing on a neck 100 mm broad, both at the body's depth.
    let head = ((x - 160.0) / 12.0).powi(2) + ((y - 62.0) / 18.0).powi(2) <= 1.0;
    let neck = (152.0..168.0).contains(&x) && (80.0..90.0).contains(&y);
    if head || neck {
        return Some((BODY_MM, 70.0, 40));
    }
    // The clothed body: three times as bright (clothing reflects 0.6–0.9).
    let body = (100.0..220.0).contains(&x) && y >= 90.0;
    body.then_some((BODY_MM, 25.0, 120))
}

fn frame(i: u64, hand: bool) -> DepthFrame {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(i);
    let mut normal = move || -> f32 { StandardNormal.sample(&mut rng) };
    let (mut depth, mut amp) = (Vec::new(), Vec::new());
    for y in 0..H {
        for x in 0..W {
            let (z, a) = match surface(x as f32, y as f32, hand) {
                Some((z, sd, a)) => ((z + sd * normal()).round() as u16, a),
                None => (0, 0),
            };
            depth.push(z);
            amp.push(a);
        }
    }
    let mut f = common::mm_frame(W, H, depth);
    f.set_amplitude(Some(amp)).expect("amplitude");
    f.sequence = i;
    f.timestamp_s = i as f64 / 30.0;
    f
}

/// Over 30 frames: how many find a hand on the head, and how many find the held hand.
fn found(seed_noise_sigmas: f32, hand: bool) -> (usize, usize) {
    let mut cfg = TrackerConfig::default();
    cfg.depth_step.seed_noise_sigmas = seed_noise_sigmas;
    // The planes in front of the user, the key reaching 0.8 m behind the hover plane.
    cfg.touch.hover = Plane::at_z(BODY_MM - 250.0);
    cfg.touch.touch = Plane::at_z(BODY_MM - 350.0);
    let mut t = Tracker::new(cfg, common::intrinsics(W, H), W, H).expect("tracker");
    let (mut on_head, mut on_hand) = (0, 0);
    for i in 0..30 {
        let blobs = t.detect(&frame(i, hand)).expect("detect");
        on_head += blobs.iter().any(|b| b.centroid_px[1] < 88.0) as usize;
        on_hand += blobs.iter().any(|b| {
            (b.centroid_px[0] - 120.0).abs() < 12.0 && (b.centroid_px[1] - 150.0).abs() < 12.0
        }) as usize;
    }
    (on_head, on_hand)
}

#[test]
fn without_the_noise_test_the_dark_head_is_a_hand() {
    // The trap is real: the seed margin alone lets the head's noise through.
    let (on_head, _) = found(0.0, false);
    assert!(on_head >= 10, "the head found on {on_head} of 30 frames");
}

#[test]
fn a_seed_within_its_noise_of_the_body_is_passed_over() {
    let (on_head, _) = found(TrackerConfig::default().depth_step.seed_noise_sigmas, false);
    assert_eq!(on_head, 0, "the head found on {on_head} of 30 frames");
}

#[test]
fn a_dark_hand_held_out_of_the_body_is_still_found() {
    let (on_head, on_hand) = found(TrackerConfig::default().depth_step.seed_noise_sigmas, true);
    assert_eq!(on_head, 0, "the head found on {on_head} of 30 frames");
    assert!(on_hand >= 28, "the hand found on {on_hand} of 30 frames");
}
