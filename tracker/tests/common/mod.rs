//! Drawn test frames: a body slab and hands as discs nearer than it, in 16-bit mm z.
#![allow(dead_code)]

use vts_camera::{DepthEncoding, DepthFrame, DepthKind, DepthSamples, Intrinsics};
use vts_tracker::{Plane, Tracker, TrackerConfig};

/// A hand drawn as a disc of radius `r_px` at `(x, y)`, `z_mm` at its centre, rising
/// `dome_mm` toward the rim (so its nearest point is the centre).
#[derive(Debug, Clone, Copy)]
pub struct DrawnHand {
    pub x: f32,
    pub y: f32,
    pub r_px: f32,
    pub z_mm: f32,
    pub dome_mm: f32,
}

pub const MM: DepthEncoding = DepthEncoding::Unit16 { unit_m: 0.001 };

/// A `w × h` frame of z depths in whole millimetres (0: nothing measured), row by row.
pub fn mm_frame(w: u32, h: u32, v: Vec<u16>) -> DepthFrame {
    DepthFrame::from_samples(w, h, MM, DepthKind::Z, DepthSamples::Unit16(v)).expect("frame")
}

pub fn intrinsics(w: u32, h: u32) -> Intrinsics {
    Intrinsics::from_hfov(w, h, 44.0)
}

/// A `w × h` frame: a body slab at `body_mm` over the middle half of the columns and the
/// lower 80 % of the rows, the hands in front, nothing elsewhere.
pub fn drawn_frame(w: u32, h: u32, body_mm: f32, hands: &[DrawnHand], seq: u64) -> DepthFrame {
    let mut v = vec![0u16; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            if x > w / 4 && x < 3 * w / 4 && y > h / 5 {
                v[i] = body_mm as u16;
            }
            for hd in hands {
                let d = ((x as f32 - hd.x).powi(2) + (y as f32 - hd.y).powi(2)).sqrt();
                if d <= hd.r_px {
                    let z = hd.z_mm + hd.dome_mm * (d / hd.r_px).powi(2);
                    if v[i] == 0 || (z as u16) < v[i] {
                        v[i] = z as u16;
                    }
                }
            }
        }
    }
    let mut f = mm_frame(w, h, v);
    f.sequence = seq;
    f.timestamp_s = seq as f64 / 30.0;
    f
}

/// Fills the box `x0..x1 × y0..y1` (px) of a `w`-wide image with a depth that runs
/// linearly from `z0` at column `x0` to `z1` at column `x1 - 1`, mm.
pub fn ramp(
    v: &mut [u16],
    w: u32,
    (x0, x1): (u32, u32),
    (y0, y1): (u32, u32),
    (z0, z1): (f32, f32),
) {
    for y in y0..y1 {
        for x in x0..x1 {
            let t = (x - x0) as f32 / (x1 - x0 - 1) as f32;
            v[(y * w + x) as usize] = (z0 + t * (z1 - z0)) as u16;
        }
    }
}

/// The hand centroids (px) a tracker with `cfg` and intrinsics `k` finds in `frame`, its
/// hover and touch planes at `hover_mm` and `touch_mm` (z).
pub fn centroids(
    frame: &DepthFrame,
    k: Intrinsics,
    mut cfg: TrackerConfig,
    (hover_mm, touch_mm): (f32, f32),
) -> Vec<[f32; 2]> {
    cfg.touch.hover = Plane::at_z(hover_mm);
    cfg.touch.touch = Plane::at_z(touch_mm);
    let (w, h) = (frame.width(), frame.height());
    let mut t = Tracker::new(cfg, k, w, h).expect("tracker");
    t.detect(frame)
        .expect("detect")
        .iter()
        .map(|b| b.centroid_px)
        .collect()
}

/// The fingertips (px) the default settings with `max_hands` find in `frame`, left to right.
pub fn tips(frame: &DepthFrame, max_hands: usize) -> Vec<[f32; 2]> {
    let cfg = TrackerConfig {
        max_hands,
        ..TrackerConfig::default()
    };
    let (w, h) = (frame.width(), frame.height());
    let mut t = Tracker::new(cfg, intrinsics(w, h), w, h).expect("tracker");
    let mut tips: Vec<_> = t
        .detect(frame)
        .expect("detect")
        .iter()
        .map(|b| b.tip_px)
        .collect();
    tips.sort_by(|a, b| a[0].total_cmp(&b[0]));
    tips
}
