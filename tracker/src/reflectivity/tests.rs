//! The reflectivity test on frames built from A = ρ·cos⁴θ / r² (the inverse-square law and
//! the lens's falloff): a wrapped wall is rejected, real hands of any skin are kept.

use super::*;
use crate::label::Labeller;

const W: usize = 160;
const H: usize = 120;
/// A 20 MHz continuous-wave camera's unambiguous range, mm.
const RANGE_MM: f32 = 7494.8;

fn rays() -> PixelRays {
    let k = vts_camera::SensorProfile::cw20()
        .intrinsics
        .scaled(W as f32 / 176.0);
    let mut r = PixelRays::default();
    r.prepare(&k, W, H);
    r
}

/// Amplitude (arbitrary units) of a surface of reflectance `rho` whose light travelled
/// `true_r_mm`, seen at pixel (x, y).
fn amplitude(rays: &PixelRays, x: usize, y: usize, rho: f32, true_r_mm: f32) -> u16 {
    let [a, b, _] = rays.point_mm(x, y, 1.0);
    let cos = 1.0 / (1.0 + a * a + b * b).sqrt();
    (4.0e9 * rho * cos.powi(4) / (true_r_mm * true_r_mm)).round() as u16
}

struct Scene {
    depth: DepthImage,
    amp: Vec<u16>,
    mask: Image<u8>,
}

/// A wall of reflectance 0.8 at z = 2 m and a person (0.5) at 1.5 m over the middle third,
/// then a 14×14 patch at (px, py): z `patch_z_mm`, reflectance `rho`, its light from
/// `true_r_mm` (its own distance, or farther when wrapped).
fn scene(
    rays: &PixelRays,
    px: usize,
    py: usize,
    patch_z_mm: u16,
    rho: f32,
    wrapped: bool,
) -> Scene {
    let mut depth = DepthImage::new(W, H);
    let mut amp = vec![0u16; W * H];
    let mut mask = Image::new(W, H);
    for y in 0..H {
        for x in 0..W {
            let i = y * W + x;
            let in_patch = (px..px + 14).contains(&x) && (py..py + 14).contains(&y);
            let (z, r) = if in_patch {
                (patch_z_mm, rho)
            } else if (W / 3..2 * W / 3).contains(&x) {
                (1500, 0.5)
            } else {
                (2000, 0.8)
            };
            let [a, b, c] = rays.point_mm(x, y, z as f32);
            let reported = (a * a + b * b + c * c).sqrt();
            let true_r = if in_patch && wrapped {
                reported + RANGE_MM
            } else {
                reported
            };
            depth.data_mut()[i] = z;
            amp[i] = amplitude(rays, x, y, r, true_r);
            if in_patch {
                mask.data_mut()[i] = 1;
            }
        }
    }
    Scene { depth, amp, mask }
}

fn passes(s: &Scene, rays: &PixelRays, min_relative: f32, with_amp: bool) -> bool {
    let mut labeller = Labeller::default();
    labeller.label(&s.mask);
    let c = labeller.components()[0];
    let amp = with_amp.then_some(s.amp.as_slice());
    let mut test = Reflectivity::default();
    test.prepare(min_relative, &s.depth, amp, rays);
    let blob = test.passes(1, &c, labeller.labels(), &s.depth, amp, rays);
    // The per-pixel test agrees with the blob's on a uniform patch.
    let (x, y) = (c.bbox[0] as usize + 7, c.bbox[1] as usize + 7);
    let pixel = test.light(&s.depth, amp, rays).is_none_or(|l| l.lit(x, y));
    assert_eq!(blob, pixel, "blob and pixel tests disagree");
    blob
}

#[test]
fn a_wrapped_wall_is_rejected() {
    let r = rays();
    // A wall at 8.0 m reported at 0.5 m, in the middle and in a corner.
    for (x, y) in [(73, 53), (2, 2)] {
        let s = scene(&r, x, y, 500, 0.8, true);
        assert!(
            !passes(&s, &r, 0.1, true),
            "wrapped patch at ({x}, {y}) kept"
        );
    }
}

#[test]
fn real_hands_are_kept_whatever_the_skin_and_place() {
    let r = rays();
    for rho in [0.2, 0.35, 0.55] {
        for (x, y) in [(73, 53), (2, 2), (144, 104)] {
            for z in [400, 900, 1400] {
                let s = scene(&r, x, y, z, rho, false);
                assert!(
                    passes(&s, &r, 0.1, true),
                    "hand ρ {rho} at ({x}, {y}), {z} mm rejected"
                );
            }
        }
    }
}

#[test]
fn frames_without_amplitude_or_with_the_test_off_keep_everything() {
    let r = rays();
    let s = scene(&r, 73, 53, 500, 0.8, true);
    assert!(passes(&s, &r, 0.1, false));
    assert!(passes(&s, &r, 0.0, true));
}

#[test]
fn a_blob_that_returned_no_light_is_rejected() {
    let r = rays();
    let mut s = scene(&r, 73, 53, 500, 0.5, false);
    for (i, &m) in s.mask.data().iter().enumerate() {
        if m == 1 {
            s.amp[i] = 0;
        }
    }
    assert!(!passes(&s, &r, 0.1, true));
}
